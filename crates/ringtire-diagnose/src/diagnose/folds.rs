//! Held-out folds: which residuals each training fit leaves out, and the held-out errors.

use super::data::distinct_pressures;
use crate::causes::DataSummary;
use crate::error::DiagnoseError;
use crate::fitting::{FitOut, Problem};
use crate::table::{Direction, Family, ModalRow, UnassignedRow, same};

/// Held-out folds. With ≥ 3 pressures two schemes are pooled: leave-one-pressure-out over the
/// interior pressures (judges prediction at an unmeasured pressure) and the interleaved split of modes (judges interpolation over n
/// with every pressure in training, which a pressure-curvature term needs when only 3-4 pressures
/// exist). Every residual (labelled rows, then extras) is held out once per scheme; its held-out
/// errors sit at `scheme·N + index`.
pub(super) struct Folds {
    /// The schemes in words, for the report.
    pub scheme: String,
    /// Number of pooled schemes (1 or 2).
    pub schemes: usize,
    /// Residual indices (labelled rows, then extras at `rows.len() + e`) of each fold's held-out set, sorted.
    pub test: Vec<Vec<usize>>,
    /// Scheme of each fold.
    pub fold_scheme: Vec<usize>,
    /// Training problem of each fold.
    pub train: Vec<Problem>,
}

fn pressure_folds(rows: &[ModalRow], extras: &[UnassignedRow]) -> Vec<Vec<usize>> {
    let ps = distinct_pressures(rows);
    // Interior pressures only: the extended model claims to interpolate within the measured
    // range, not to extrapolate beyond it (a quadratic pressure law fitted to 3 of 4 pressures
    // and evaluated outside them judges the extrapolation, not the physics). The end pressures
    // are held out by the mode split.
    // More interior pressures than MAX_PRESSURE_FOLDS are grouped, interleaved by rank.
    let interior = &ps[1..ps.len() - 1];
    let groups = interior.len().min(MAX_PRESSURE_FOLDS);
    (0..groups)
        .map(|g| {
            let held = |p: f64| {
                interior
                    .iter()
                    .position(|&q| same(q, p))
                    .is_some_and(|i| i % groups == g)
            };
            (0..rows.len())
                .filter(|&i| held(rows[i].pressure_pa))
                .chain(
                    (0..extras.len())
                        .filter(|&e| held(extras[e].pressure_pa))
                        .map(|e| rows.len() + e),
                )
                .collect()
        })
        .collect()
}

/// Most folds of the pressure scheme. Each candidate cause costs one training fit per fold, so
/// a table of many pressures would multiply the work without a better judgement: with the
/// interior pressures interleaved into this many groups every held-out pressure still has
/// training pressures on both sides (neighbouring ranks fall in different groups), and each
/// training fit keeps at least 3/4 of the interior pressures (the mode split's 4 folds keep the
/// same share).
const MAX_PRESSURE_FOLDS: usize = 4;

fn mode_folds(rows: &[ModalRow], extras: &[UnassignedRow], k_modes: usize) -> Vec<Vec<usize>> {
    // Interleaved (Latin-square) split: fold = (rank of the mode key (family, n, direction) +
    // rank of the operating point) mod k. Every fold then holds every family, the whole n range
    // and every operating point, and no mode key or pressure is held out entirely; rows of one
    // doublet stay together. Extras: (their index + rank of the operating point) mod k.
    let k = k_modes.max(2);
    let mut keys: Vec<(Family, usize, Direction)> =
        rows.iter().map(|r| (r.family, r.n, r.direction)).collect();
    keys.sort();
    keys.dedup();
    let mut ops: Vec<(f64, f64)> = Vec::new();
    for (p, v) in rows
        .iter()
        .map(|r| (r.pressure_pa, r.speed_mps))
        .chain(extras.iter().map(|r| (r.pressure_pa, r.speed_mps)))
    {
        if !ops.iter().any(|&(a, b)| same(a, p) && same(b, v)) {
            ops.push((p, v));
        }
    }
    ops.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let op_rank = |p: f64, v: f64| {
        ops.iter()
            .position(|&(a, b)| same(a, p) && same(b, v))
            .unwrap_or(0)
    };
    let mut test = vec![Vec::new(); k];
    for (i, r) in rows.iter().enumerate() {
        let kr = keys
            .binary_search(&(r.family, r.n, r.direction))
            .unwrap_or(0);
        test[(kr + op_rank(r.pressure_pa, r.speed_mps)) % k].push(i);
    }
    for (e, x) in extras.iter().enumerate() {
        test[(e + op_rank(x.pressure_pa, x.speed_mps)) % k].push(rows.len() + e);
    }
    test.retain(|t| !t.is_empty());
    test
}

pub(super) fn make_folds(
    rows: &[ModalRow],
    extras: &[UnassignedRow],
    data: &DataSummary,
    k_modes: usize,
) -> Folds {
    let mut sets: Vec<Vec<Vec<usize>>> = Vec::new();
    let mut names = Vec::new();
    if data.pressures >= 3 {
        let t = pressure_folds(rows, extras);
        let interior = data.pressures - 2;
        names.push(if t.len() == interior {
            format!("leave-one-pressure-out over the {interior} interior pressures")
        } else {
            format!(
                "leave-pressures-out over the {interior} interior pressures ({} interleaved groups)",
                t.len()
            )
        });
        sets.push(t);
    }
    let t = mode_folds(rows, extras, k_modes);
    names.push(format!("split of modes ({} interleaved folds)", t.len()));
    sets.push(t);
    let schemes = sets.len();
    let mut test = Vec::new();
    let mut fold_scheme = Vec::new();
    for (s, set) in sets.into_iter().enumerate() {
        for mut t in set {
            t.sort_unstable();
            test.push(t);
            fold_scheme.push(s);
        }
    }
    let ns = rows.len();
    let train = test
        .iter()
        .map(|t| {
            Problem::with_extras(
                (0..ns)
                    .filter(|i| t.binary_search(i).is_err())
                    .map(|i| rows[i].clone())
                    .collect(),
                (0..extras.len())
                    .filter(|e| t.binary_search(&(ns + e)).is_err())
                    .map(|e| extras[e].clone())
                    .collect(),
            )
        })
        .collect();
    Folds {
        scheme: names.join(" + "),
        schemes,
        test,
        fold_scheme,
        train,
    }
}

impl Folds {
    /// Errors unless every training fold keeps 2 more rows than the `params` it fits.
    pub fn check_training_size(&self, params: usize) -> Result<(), DiagnoseError> {
        for (k, tr) in self.train.iter().enumerate() {
            if tr.rows.len() < params + 2 {
                return Err(DiagnoseError::TooLittleData(format!(
                    "held-out fold {k} leaves {} training modes for {params} parameters",
                    tr.rows.len()
                )));
            }
        }
        Ok(())
    }
}

/// Held-out errors of every fold's training fit. Evaluated on the whole data set and read at
/// the fold's held-out indices, so an extra is matched only to a predicted mode that no
/// labelled row (held out or not) claims.
pub(super) fn heldout_errors(folds: &Folds, fits: &[FitOut], full: &Problem) -> Vec<Option<f64>> {
    let n = full.len();
    let mut out = vec![None; folds.schemes * n];
    for (k, t) in folds.test.iter().enumerate() {
        let e = full.rel_errors(&fits[k].model);
        let off = folds.fold_scheme[k] * n;
        for &i in t {
            out[off + i] = e[i];
        }
    }
    out
}
