//! The baseline: its free parameters, its first fit, and the gross outliers of that fit.

use super::DiagnoseOptions;
use super::data::Rows;
use super::streams::Stream;
use crate::causes::DataSummary;
use crate::error::DiagnoseError;
use crate::fitting::{FitOut, FreeParam, Problem, fit};
use crate::model::{ModelKind, TireModel};
use crate::report::OutlierRow;
use crate::table::{Measured, ModalRow, row_name};
use ringtire_ident::outliers::{Outlier, few_enough, screen};

/// Eq. 47 coefficient bounds: at most ±90 % change of the spring over 0.5 MPa.
pub(crate) fn law_params(base: &TireModel, which: &[&str]) -> Vec<FreeParam> {
    which
        .iter()
        .map(|&s| {
            let k = match s {
                "AA" => base.k_sr1,
                "BB" => base.k_sr2,
                "CC" => base.k_st1,
                _ => base.k_st2,
            };
            let c = 0.9 * k.abs().max(1e5) / 5e5;
            FreeParam::linear(s, -c, c)
        })
        .collect()
}

/// Baseline free parameters: the Table-1 unknowns (log-scale, ×/÷ 5 around the base value) and,
/// with several pressures, the Eq. 47 coefficients.
pub fn baseline_free(base: &TireModel, data: &DataSummary) -> Vec<FreeParam> {
    let syms: &[&str] = match base.kind {
        ModelKind::Ring => &["EI", "EsIs", "k_sr1", "k_sr2", "k_st1", "k_st2"],
        ModelKind::Beam => &["EI", "EsIs", "k_sr1", "k_sr2"],
    };
    let mut v: Vec<FreeParam> = syms
        .iter()
        .map(|&s| {
            let x = base.get_symbol(s).unwrap_or(1.0).abs().max(1e-6);
            FreeParam::log(s, x / 5.0, x * 5.0)
        })
        .collect();
    if data.pressures >= 2 {
        let law: &[&str] = match base.kind {
            ModelKind::Ring => &["AA", "BB", "CC", "DD"],
            ModelKind::Beam => &["AA", "BB"],
        };
        v.extend(law_params(base, law));
    }
    v
}

/// Rows whose baseline residual lies more than `opts.outlier_z` MAD-scales from the median AND
/// more than 5 % from it, and that are isolated from the same mode key at the other operating
/// points: the screening `ringtire fit` uses too (`ringtire_ident::outliers::screen`).
fn screen_outliers(rows: &[ModalRow], res: &[f64], opts: &DiagnoseOptions) -> Vec<Outlier> {
    let keys: Vec<_> = rows.iter().map(|r| (r.n, r.family, r.direction)).collect();
    screen(&keys, res, opts.outlier_z)
}

/// The baseline fitted to the full data, after the outlier screening.
pub(super) struct BaselineFit {
    /// The rows the diagnosis uses (without the outliers left out).
    pub rows: Rows,
    pub free: Vec<FreeParam>,
    /// The full-data problem of `rows`.
    pub full: Problem,
    pub fit: FitOut,
    /// Rows left out as outliers.
    pub outliers: Vec<OutlierRow>,
}

/// LM from the base parameters; then gross outliers (a typing error, a mislabelled peak: far
/// outside the spread of the baseline residuals and unlike the rows of the same mode at the
/// other operating points) are left out with a warning and the baseline refitted. At most one
/// in 20 rows is left out; more is a misfit for the tests, kept with a warning.
pub(super) fn fit_baseline(
    measured: &Measured,
    rows: Rows,
    base: &TireModel,
    opts: &DiagnoseOptions,
    warnings: &mut Vec<String>,
) -> Result<BaselineFit, DiagnoseError> {
    let free = baseline_free(base, &rows.data);
    rows.check_enough(free.len())?;
    let full = Problem::with_extras(rows.structural.clone(), rows.extras.clone());
    let seed = Stream::Baseline.seed(opts.seed);
    let first = fit(base, &free, &full, 0, seed, opts.budget);
    let ns = rows.structural.len();
    // A row the model has no mode for is not an outlier of the residuals (its penalty is no
    // measured error): it stays, counted as a labelled row without partner.
    let partnered: Vec<bool> = full
        .partners(&full.predict(&first.model))
        .iter()
        .map(|f| f.is_some_and(f64::is_finite))
        .collect();
    let mut outliers = screen_outliers(&rows.structural, &first.residuals[..ns], opts);
    outliers.retain(|o| partnered[o.index]);
    let too_many = !few_enough(outliers.len(), ns);
    if !outliers.is_empty() && too_many {
        warnings.push(format!(
            "{} of {} rows lie far outside the spread of the baseline residuals (robust z > {}); too many to leave out as outliers, so they are kept: check the labels (n, family) and units",
            outliers.len(),
            ns,
            opts.outlier_z
        ));
    }
    if outliers.is_empty() || too_many {
        return Ok(BaselineFit {
            rows,
            free,
            full,
            fit: first,
            outliers: Vec::new(),
        });
    }
    let outlier_rows: Vec<OutlierRow> = outliers
        .iter()
        .map(|o| OutlierRow {
            measured_row: rows.struct_index[o.index],
            row: rows.structural[o.index].clone(),
            rel_error: o.rel_error,
            robust_z: o.robust_z,
        })
        .collect();
    for o in &outlier_rows {
        warnings.push(format!(
            "{} (p = {} Pa, n = {}, family {}, {} Hz) left out as an outlier: baseline residual {:+.3e}, robust z = {:.1}",
            row_name(o.row.source.as_ref(), "measured row", o.measured_row),
            o.row.pressure_pa, o.row.n, o.row.family, o.row.freq_hz, o.rel_error, o.robust_z
        ));
    }
    let left: Vec<usize> = outlier_rows.iter().map(|o| o.measured_row).collect();
    let rows = rows.without(measured, &left);
    let free = baseline_free(base, &rows.data);
    if rows.structural.len() < free.len() + 4 {
        return Err(DiagnoseError::TooLittleData(format!(
            "{} structural modes left after {} outlier(s) for {} free baseline parameters",
            rows.structural.len(),
            outlier_rows.len(),
            free.len()
        )));
    }
    let full = Problem::with_extras(rows.structural.clone(), rows.extras.clone());
    let fit = fit(base, &free, &full, 0, seed, opts.budget);
    Ok(BaselineFit {
        rows,
        free,
        full,
        fit,
        outliers: outlier_rows,
    })
}
