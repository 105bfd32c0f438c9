//! FRF input and output of the diagnosis: the identification of measured FRF sets into a modal
//! table ([`measured_from_frfs`], through `ringtire-ident`), the radial point receptance of the
//! modal model at belt angle 0 (drive and response at the same point, at the irregularity when
//! there is one) for FRF overlays and synthetic FRFs, and the measured-vs-model FRF error
//! ([`compare`]).
//!
//! H(ω) = Σ_n g_n · [(K_n(1 + 2iζ) − ω²M_n)⁻¹]₀₀ with g_n the radial gain of the harmonic
//! (n²/(πR) for the ring: u_r = −u_θ' in-extensible). Structural damping with loss factor 2ζ,
//! ζ = median measured damping ratio (0.03 if none is given). Unit: m/N.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::DiagnoseError;
use crate::model::TireModel;
use crate::table::{Frf, Measured, ModalRow};

/// Damping ratio used for the FRF: the median of the finite measured ones, else 0.03.
pub fn damping_for(rows: &[ModalRow]) -> f64 {
    let mut z: Vec<f64> = rows
        .iter()
        .map(|r| r.damping_ratio)
        .filter(|z| z.is_finite() && *z > 0.0)
        .collect();
    if z.is_empty() {
        return 0.03;
    }
    z.sort_by(f64::total_cmp);
    z[z.len() / 2]
}

/// |H(f)| in m/N at pressure `p_pa` for every frequency of `freq_hz`.
pub fn point_receptance(
    model: &TireModel,
    p_pa: f64,
    freq_hz: &[f64],
    rows: &[ModalRow],
) -> Vec<f64> {
    let zeta = damping_for(rows);
    let systems: Vec<_> = (0..=model.harmonics)
        .flat_map(|n| model.systems(n, p_pa))
        .filter(|s| s.radial_gain > 0.0)
        .collect();
    freq_hz
        .iter()
        .map(|&f| {
            let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
            let mut h = Complex::new(0.0, 0.0);
            for s in &systems {
                let d = s.m.len();
                let a = DMatrix::from_fn(d, d, |i, j| {
                    let k = Complex::new(s.k[i][j], 2.0 * zeta * s.k[i][j]);
                    if i == j {
                        k - Complex::new(w2 * s.m[i], 0.0)
                    } else {
                        k
                    }
                });
                let mut e0 = DVector::from_element(d, Complex::new(0.0, 0.0));
                e0[0] = Complex::new(1.0, 0.0);
                if let Some(x) = a.lu().solve(&e0) {
                    h += x[0] * s.radial_gain;
                }
            }
            h.norm()
        })
        .collect()
}

/// Measured vs model FRF agreement (report.json `frf`): over every measured point FRF and every
/// line f > 0, the rms of log10(|H_model|/|H_measured|) (0 = identical; 0.1 ≈ 26 % amplitude
/// error), for the baseline and the extended model, both with the same damping ratio.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrfComparison {
    pub baseline_rms_log10_error: f64,
    pub extended_rms_log10_error: f64,
    /// Damping ratio of both model FRFs ([`damping_for`]).
    pub damping_ratio: f64,
    /// Number of FRF lines compared.
    pub lines: usize,
}

fn rms_log10(model: &TireModel, frfs: &[Frf], rows: &[ModalRow]) -> (f64, usize) {
    let (mut s, mut m) = (0.0, 0usize);
    for f in frfs {
        let h = point_receptance(model, f.pressure_pa, &f.freq_hz, rows);
        for ((&fr, &hm), &hp) in f.freq_hz.iter().zip(&f.magnitude).zip(&h) {
            if fr > 0.0 && hm > 0.0 && hp > 0.0 && hm.is_finite() && hp.is_finite() {
                s += (hp / hm).log10().powi(2);
                m += 1;
            }
        }
    }
    ((s / m.max(1) as f64).sqrt(), m)
}

/// Compares the measured point FRFs with both models; None without FRFs.
pub fn compare(
    baseline: &TireModel,
    extended: &TireModel,
    frfs: &[Frf],
    rows: &[ModalRow],
) -> Option<FrfComparison> {
    if frfs.is_empty() {
        return None;
    }
    let (b, lines) = rms_log10(baseline, frfs, rows);
    let (e, _) = rms_log10(extended, frfs, rows);
    (lines > 0).then(|| FrfComparison {
        baseline_rms_log10_error: b,
        extended_rms_log10_error: e,
        damping_ratio: damping_for(rows),
        lines,
    })
}

/// What [`measured_from_frfs`] did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrfIdentification {
    /// Operating points (pressure, speed) identified separately.
    pub operating_points: usize,
    /// Modes identified (selected by the stabilisation and significant).
    pub poles: usize,
    /// Labelled (n, family known) modes kept for the diagnosis.
    pub labelled: usize,
    /// Modes dropped because their shape could not be labelled (n or family unknown).
    pub unlabelled: usize,
    /// Pole chains the selection rejected (too few orders, replaced, out of band, duplicate,
    /// insignificant), summed over the operating points.
    pub dropped_chains: usize,
    /// Relative 1-σ identification uncertainty of the kept frequencies: the rms over the
    /// labelled modes of freq_std_hz / freq_hz (scatter of each mode's poles over the model
    /// orders, `ringtire_ident::stabilization::SelectedPole::freq_std_hz`).
    pub freq_rel_std: f64,
    /// Per operating point: found / labelled / dropped (`ringtire_ident::ema::EmaSummary`).
    pub summaries: Vec<ringtire_ident::ema::EmaSummary>,
}

impl FrfIdentification {
    /// Relative frequency noise of the FRF-derived table: the test-to-test `repeatability`
    /// (independent of the identification) and the identification uncertainty
    /// [`Self::freq_rel_std`] added in quadrature.
    pub fn table_noise(&self, repeatability: f64) -> f64 {
        repeatability.hypot(self.freq_rel_std)
    }
}

/// FRF input: every operating point of `sets` through the identification module
/// (`ringtire_ident::ema::identify_any`: per operating point; LSCE / LSCF / pLSCF poles, stabilisation, LSFD shapes,
/// labels) into a modal table, plus the belt-radial drive-point FRF of each standing operating
/// point (converted to receptance |H|/ω^k, m/N) for the measured-vs-model overlays. Unlabelled
/// modes are dropped and counted (the diagnosis compares labelled modes). Each row carries its
/// identification uncertainty (`Measured::freq_rel_sigma`: the scatter of the mode's poles over
/// the model orders relative to its frequency), the noise the diagnosis uses when none is given. Rows are sorted by
/// pressure, speed and frequency, the FRFs by pressure: the result does not depend on how the
/// operating points are spread over files (one file per pressure or one file with all).
pub fn measured_from_frfs(
    sets: &[ringtire_ident::frf::FrfSet],
    opts: &ringtire_ident::ema::EmaOptions,
) -> Result<(Measured, FrfIdentification), DiagnoseError> {
    use ringtire_ident::frf::{Direction, Ring};
    let bad = |reason: String| DiagnoseError::Parse {
        file: "FRF set".into(),
        line: 0,
        reason,
    };
    let mut table = ringtire::modal_table::ModalTable { rows: Vec::new() };
    let mut frfs = Vec::new();
    let mut info = FrfIdentification {
        operating_points: 0,
        poles: 0,
        labelled: 0,
        unlabelled: 0,
        dropped_chains: 0,
        freq_rel_std: 0.0,
        summaries: Vec::new(),
    };
    let mut rel_var_sum = 0.0;
    // Relative 1-σ frequency uncertainty of each row of `table`.
    let mut rel_sigma: Vec<f64> = Vec::new();
    for set in sets {
        set.validate().map_err(bad)?;
        for sub in ringtire_ident::ema::split_operating_points(set) {
            let (p, v) = (sub.channels[0].pressure_pa, sub.channels[0].speed_mps);
            let r = ringtire_ident::ema::identify_any(&sub, opts)
                .map_err(|e| bad(format!("identification at {p} Pa, {v} m/s failed: {e}")))?;
            info.operating_points += 1;
            info.poles += r.table.rows.len();
            info.dropped_chains += r.dropped.len();
            for (row, sp) in r.table.rows.iter().zip(&r.selected) {
                if row.n.is_some() && row.family.is_some() {
                    info.labelled += 1;
                    let rel = sp.freq_std_hz / sp.pole.freq_hz;
                    rel_var_sum += rel * rel;
                    table.rows.push(row.clone());
                    rel_sigma.push(rel);
                } else {
                    info.unlabelled += 1;
                }
            }
            info.summaries.push(r.summary.clone());
            let drive = sub.channels.iter().position(|c| {
                c.response == c.reference
                    && c.response.ring == Ring::Belt
                    && c.response.direction == Direction::Radial
            });
            if let (Some(c), true) = (drive, v == 0.0) {
                let k = sub.channels[c].quantity.power();
                let (freq_hz, magnitude): (Vec<f64>, Vec<f64>) = sub
                    .freq_hz
                    .iter()
                    .zip(&sub.data[c])
                    .filter(|(f, _)| **f > 0.0)
                    .map(|(&f, h)| (f, h.norm() / (2.0 * std::f64::consts::PI * f).powi(k)))
                    .unzip();
                frfs.push(Frf {
                    pressure_pa: p,
                    freq_hz,
                    magnitude,
                });
            }
        }
    }
    if info.labelled > 0 {
        info.freq_rel_std = (rel_var_sum / info.labelled as f64).sqrt();
    }
    let mut order: Vec<usize> = (0..table.rows.len()).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (&table.rows[i], &table.rows[j]);
        a.pressure_pa
            .total_cmp(&b.pressure_pa)
            .then(a.speed_mps.total_cmp(&b.speed_mps))
            .then(a.freq_hz.total_cmp(&b.freq_hz))
    });
    table.rows = order.iter().map(|&i| table.rows[i].clone()).collect();
    let rel_sigma: Vec<f64> = order.iter().map(|&i| rel_sigma[i]).collect();
    frfs.sort_by(|a, b| a.pressure_pa.total_cmp(&b.pressure_pa));
    let mut measured = Measured::from_table(&table, "FRF identification", "")?;
    measured.frfs = frfs;
    // Every kept row is labelled, so the measured rows are the table's rows in order.
    if measured.rows.len() == rel_sigma.len() {
        measured.freq_rel_sigma = rel_sigma;
    }
    Ok((measured, info))
}
