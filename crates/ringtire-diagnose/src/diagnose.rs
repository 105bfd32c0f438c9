//! The diagnosis: baseline fit, per-cause extended fits, held-out comparison, significance test,
//! greedy forward selection, gain with bootstrap uncertainty, and whether the misfit is
//! explained at all.
//!
//! Residuals: relative frequency residuals r = (f_pred − f_meas)/f_meas of the labelled
//! structural rows, then of the extra measured modes (family 0 or not assigned), matched as in
//! `fitting`. A gross outlier of the first baseline fit (`screen_outliers`) is left out with a
//! warning.
//!
//! Noise σ (`choose_noise`), never the rms of the residuals of a model under test (that would
//! absorb a model error): `--noise`; else the identification's per-mode uncertainty; else the
//! roughness of the baseline residuals along n ([`stats::roughness_noise`]: a smooth model error
//! cancels in second differences); else an assumed hammer-test repeatability.
//! - σ known: likelihood ratio Λ = (RSS_before − RSS_after)/σ² ~ χ²_q under "no effect"
//!   (q = number of added parameters);
//! - σ estimated (with ν degrees of freedom): F = [(RSS_before − RSS_after)/q]/σ² ~ F(q, ν).
//!
//! Verdict: a cause only when the extended model explains the data (goodness of fit and residual
//! trends within the noise, every extra mode matched); `none` when the baseline does; else
//! `unexplained`, with the reasons in `warnings`.
//!
//! A cause is significant when p < α/(number of candidates) (Bonferroni) AND the held-out gain
//! 1 − rms_after/rms_before exceeds `min_gain` with its bootstrap 5 % quantile above 0.
//!
//! Held-out data: with ≥ 3 pressures, leave-one-interior-pressure-out and an interleaved split of
//! modes, pooled (every row held out once per scheme; the bootstrap resamples rows); otherwise the
//! split of modes alone.
//!
//! Selection: greedy forward rounds, every remaining cause refitted on top of the accepted ones.
//! When no single cause passes, the pairs of causes whose in-sample test alone passes are fitted
//! jointly (both orders of the DE search) and tested as one nested model, each member also on top
//! of the other. A two-cause model is re-tested backwards: the first cause must still pass the
//! in-sample test on top of the second, else it is dropped.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::causes::{Cause, DataSummary, catalogue};
use crate::error::DiagnoseError;
use crate::fitting::{Budget, FitOut, FreeParam, Problem, fit, fit_profiled};
use crate::model::{ModelKind, TireModel};
use crate::report::*;
use crate::stats;
use crate::table::{Measured, ModalRow, UnassignedRow, same};

/// Options of [`diagnose`].
#[derive(Clone, Debug)]
pub struct DiagnoseOptions {
    /// Relative 1-σ frequency noise (e.g. 0.005); None: estimated from the baseline residuals.
    pub noise: Option<f64>,
    /// Family-wise significance level of the χ²/F test (Bonferroni-split over candidates).
    pub alpha: f64,
    /// Minimum held-out gain 1 − after/before for a finding.
    pub min_gain: f64,
    /// Seed of DE and bootstrap.
    pub seed: u64,
    /// Bootstrap resamples of the held-out gain.
    pub bootstrap: usize,
    /// At most this many findings (greedy forward selection rounds).
    pub max_findings: usize,
    /// Optimiser budgets.
    pub budget: Budget,
    /// Folds of the mode split when there are fewer than 3 pressures.
    pub mode_folds: usize,
    /// Relative 1-σ noise assumed when it is neither given nor estimable (too few modes per
    /// family and operating point for the roughness estimate): the repeatability of
    /// hammer-test frequencies, 0.2-0.5 %.
    pub default_noise: f64,
    /// A baseline residual this many MAD-scales from the median (and more than 5 % off, and
    /// unlike the same mode at the other operating points) is an outlier, left out with a warning.
    pub outlier_z: f64,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        Self {
            noise: None,
            alpha: 1e-3,
            min_gain: 0.15,
            seed: 1,
            bootstrap: 400,
            max_findings: 3,
            budget: Budget::default(),
            mode_folds: 4,
            default_noise: 0.003,
            outlier_z: 10.0,
        }
    }
}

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

fn summarize(rows: &[ModalRow], extras: &[UnassignedRow]) -> DataSummary {
    let has_doublets = rows.iter().enumerate().any(|(i, a)| {
        rows.iter().enumerate().any(|(j, b)| {
            j != i
                && same(a.pressure_pa, b.pressure_pa)
                && same(a.speed_mps, b.speed_mps)
                && (a.n, a.family, a.direction) == (b.n, b.family, b.direction)
        })
    });
    // An extra that is not labelled family 0 and lies next to a labelled row of its order may
    // be the other member of a split pair.
    let doublet_extra = extras.iter().any(|x| {
        x.family != Some(0)
            && rows.iter().any(|r| {
                same(r.pressure_pa, x.pressure_pa)
                    && same(r.speed_mps, x.speed_mps)
                    && x.n.is_none_or(|n| n == r.n)
                    && x.family.is_none_or(|f| f == r.family)
                    && ((r.freq_hz - x.freq_hz) / x.freq_hz).abs() < crate::fitting::EXTRA_WINDOW
            })
    });
    DataSummary {
        pressures: distinct_pressures(rows).len(),
        rows: rows.len(),
        has_doublets: has_doublets || doublet_extra,
        // An extra at n = 0 (or of unknown n) may be the wheel's torsion mode.
        has_n0: rows.iter().any(|r| r.n == 0) || extras.iter().any(|x| x.n.is_none_or(|n| n == 0)),
        has_n1: rows.iter().any(|r| r.n == 1),
        max_n: rows.iter().map(|r| r.n).max().unwrap_or(0),
    }
}

/// A structural row far outside the spread of the baseline residuals.
struct Outlier {
    /// Index into the structural rows.
    local: usize,
    rel_error: f64,
    robust_z: f64,
}

/// Rows whose baseline residual lies more than `opts.outlier_z` MAD-scales from the median AND
/// more than 5 % from it (no plausible noise level), and that are isolated: the rows of the
/// same mode key at the other operating points deviate by less than a quarter as much (a
/// physical effect, e.g. a soft hub lowering n = 1, moves the mode at every pressure).
fn screen_outliers(rows: &[ModalRow], res: &[f64], opts: &DiagnoseOptions) -> Vec<Outlier> {
    let Some((med, scale)) = stats::median_mad(res) else {
        return Vec::new();
    };
    let scale = scale.max(1e-9);
    (0..rows.len())
        .filter_map(|i| {
            let dev = (res[i] - med).abs();
            let z = dev / scale;
            if !(z > opts.outlier_z && dev > 0.05) {
                return None;
            }
            let r = &rows[i];
            let mut peers: Vec<f64> = (0..rows.len())
                .filter(|&j| {
                    j != i
                        && (rows[j].n, rows[j].family, rows[j].direction)
                            == (r.n, r.family, r.direction)
                })
                .map(|j| (res[j] - med).abs())
                .collect();
            peers.sort_by(f64::total_cmp);
            let isolated = peers.get(peers.len() / 2).is_none_or(|&m| m < 0.25 * dev);
            isolated.then_some(Outlier {
                local: i,
                rel_error: res[i],
                robust_z: z,
            })
        })
        .collect()
}

/// The noise level the tests use and where it comes from.
struct NoiseChoice {
    sigma: f64,
    known: bool,
    /// Degrees of freedom of an estimated σ² (infinite when known).
    dof: f64,
    source: String,
    roughness: Option<stats::RoughnessNoise>,
}

/// Lowest relative noise the diagnosis assumes for tyre modal frequencies: test-to-test
/// repeatability (temperature, mounting) is rarely better, and an identification's own
/// scatter (or a roughness estimate of nearly noise-free data) would otherwise turn every
/// numerical difference between two models into a "misfit".
pub const NOISE_FLOOR: f64 = 0.001;
/// Upper end of the plausible repeatability of hammer-test frequencies (0.2-0.5 %): an
/// estimate above it is reported with a warning.
pub const HAMMER_NOISE_MAX: f64 = 0.005;
/// An estimated noise above three times [`HAMMER_NOISE_MAX`] is no measurement scatter the
/// diagnosis can stand behind: the baseline is then never adequate (`none`); the data are
/// `unexplained` unless a cause explains them.
pub const NOISE_IMPLAUSIBLE: f64 = 3.0 * HAMMER_NOISE_MAX;

/// The noise level: `--noise` if given; else the rms of the per-row identification
/// uncertainties when every structural row has one; else the roughness estimate of the
/// baseline residuals ([`stats::roughness_noise`], robust to a smooth model error, with its own
/// degrees of freedom); else `opts.default_noise` (too few modes for an estimate). Never below
/// [`NOISE_FLOOR`] unless given; never the rms of the residuals, which would absorb a model error.
fn choose_noise(
    measured: &Measured,
    struct_index: &[usize],
    structural: &[ModalRow],
    res: &[f64],
    opts: &DiagnoseOptions,
    warnings: &mut Vec<String>,
) -> NoiseChoice {
    let rough = stats::roughness_noise(structural, res);
    let pct = |x: f64| format!("{:.3} %", 100.0 * x);
    if let Some(s) = opts.noise {
        if let Some(r) = rough
            && r.sigma > 2.0 * s
        {
            warnings.push(format!(
                "the residuals scatter from mode to mode by {} (roughness estimate), more than twice the given noise {}",
                pct(r.sigma),
                pct(s)
            ));
        }
        return NoiseChoice {
            sigma: s,
            known: true,
            dof: f64::INFINITY,
            source: "given".into(),
            roughness: rough,
        };
    }
    let ident: Option<Vec<f64>> = (!measured.freq_rel_sigma.is_empty())
        .then(|| {
            struct_index
                .iter()
                .map(|&i| measured.freq_rel_sigma[i])
                .collect::<Vec<f64>>()
        })
        .filter(|v| !v.is_empty() && v.iter().all(|s| s.is_finite()));
    if let Some(v) = ident {
        let s = rms(&v);
        return NoiseChoice {
            sigma: s.max(NOISE_FLOOR),
            known: true,
            dof: f64::INFINITY,
            source: format!(
                "identification uncertainty: rms of {} per-mode values {} (floor {})",
                v.len(),
                pct(s),
                pct(NOISE_FLOOR)
            ),
            roughness: rough,
        };
    }
    if let Some(r) = rough {
        if r.sigma > HAMMER_NOISE_MAX {
            warnings.push(format!(
                "estimated noise {} is above the plausible repeatability of hammer-test frequencies (0.2-0.5 %); if the data are better than that, pass --noise",
                pct(r.sigma)
            ));
        }
        return NoiseChoice {
            sigma: r.sigma.max(NOISE_FLOOR),
            known: false,
            dof: r.dof,
            source: format!(
                "estimated from the roughness of the baseline residuals along n ({} second differences, {} left out as localised misfit; {:.0} dof; floor {})",
                r.terms,
                r.trimmed,
                r.dof,
                pct(NOISE_FLOOR)
            ),
            roughness: rough,
        };
    }
    warnings.push(format!(
        "too few modes per family and operating point to estimate the noise: assuming {} (hammer-test repeatability); pass --noise to override",
        pct(opts.default_noise)
    ));
    NoiseChoice {
        sigma: opts.default_noise,
        known: true,
        dof: f64::INFINITY,
        source: "assumed (hammer-test repeatability)".into(),
        roughness: None,
    }
}

/// A fitted model state: full-data fit plus per-fold training fits.
#[derive(Clone)]
struct State {
    free: Vec<FreeParam>,
    full: FitOut,
    /// Held-out relative error of every structural row (None: no partner).
    heldout: Vec<Option<f64>>,
}

/// Held-out folds. With ≥ 3 pressures two schemes are pooled: leave-one-pressure-out over the
/// interior pressures (judges prediction at an unmeasured pressure) and the interleaved split of modes (judges interpolation over n
/// with every pressure in training, which a pressure-curvature term needs when only 3-4 pressures
/// exist). Every residual (labelled rows, then extras) is held out once per scheme; its held-out
/// errors sit at `scheme·N + index`.
struct Folds {
    scheme: String,
    /// Number of pooled schemes (1 or 2).
    schemes: usize,
    /// Residual indices (labelled rows, then extras at `rows.len() + e`) of each fold's held-out set, sorted.
    test: Vec<Vec<usize>>,
    /// Scheme of each fold.
    fold_scheme: Vec<usize>,
    train: Vec<Problem>,
}

fn distinct_pressures(rows: &[ModalRow]) -> Vec<f64> {
    let mut ps: Vec<f64> = Vec::new();
    for r in rows {
        if !ps.iter().any(|&p| same(p, r.pressure_pa)) {
            ps.push(r.pressure_pa);
        }
    }
    ps.sort_by(f64::total_cmp);
    ps
}

fn pressure_folds(rows: &[ModalRow], extras: &[UnassignedRow]) -> Vec<Vec<usize>> {
    let ps = distinct_pressures(rows);
    // Interior pressures only: the extended model claims to interpolate within the measured
    // range, not to extrapolate beyond it (a quadratic pressure law fitted to 3 of 4 pressures
    // and evaluated outside them judges the extrapolation, not the physics). The end pressures
    // are held out by the mode split.
    ps[1..ps.len() - 1]
        .iter()
        .map(|p| {
            (0..rows.len())
                .filter(|&i| same(rows[i].pressure_pa, *p))
                .chain(
                    (0..extras.len())
                        .filter(|&e| same(extras[e].pressure_pa, *p))
                        .map(|e| rows.len() + e),
                )
                .collect()
        })
        .collect()
}

fn mode_folds(rows: &[ModalRow], extras: &[UnassignedRow], k_modes: usize) -> Vec<Vec<usize>> {
    // Interleaved (Latin-square) split: fold = (rank of the mode key (family, n, direction) +
    // rank of the operating point) mod k. Every fold then holds every family, the whole n range
    // and every operating point, and no mode key or pressure is held out entirely; rows of one
    // doublet stay together. Extras: (their index + rank of the operating point) mod k.
    let k = k_modes.max(2);
    let mut keys: Vec<(u8, usize, i8)> =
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

fn make_folds(
    rows: &[ModalRow],
    extras: &[UnassignedRow],
    data: &DataSummary,
    k_modes: usize,
) -> Folds {
    let mut sets: Vec<Vec<Vec<usize>>> = Vec::new();
    let mut names = Vec::new();
    if data.pressures >= 3 {
        let t = pressure_folds(rows, extras);
        names.push(format!(
            "leave-one-pressure-out over the {} interior pressures",
            t.len()
        ));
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
                    .map(|i| rows[i])
                    .collect(),
                (0..extras.len())
                    .filter(|e| t.binary_search(&(ns + e)).is_err())
                    .map(|e| extras[e])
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

fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }
}

/// Held-out errors of every fold's training fit. Evaluated on the whole data set and read at
/// the fold's held-out indices, so an extra is matched only to a predicted mode that no
/// labelled row (held out or not) claims.
fn heldout_errors(folds: &Folds, fits: &[FitOut], full: &Problem) -> Vec<Option<f64>> {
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

/// Extended fit of one cause on top of `cur`.
#[allow(clippy::too_many_arguments)]
fn extend(
    cause: &dyn Cause,
    cur: &State,
    base: &TireModel,
    data: &DataSummary,
    full: &Problem,
    folds: &Folds,
    opts: &DiagnoseOptions,
    salt: u64,
) -> State {
    let own = cause.parameters(base, data);
    let mut free = cur.free.clone();
    free.extend(cause.extra_baseline(base, data));
    let q_de = own.len();
    free.extend(own);
    let e = cause.search_effort().max(1);
    let budget = Budget {
        de_population: opts.budget.de_population * e,
        de_generations: opts.budget.de_generations * (e + 1) / 2,
        ..opts.budget
    };
    let seed = opts.seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut m = cur.full.model.clone();
    cause.enable(&mut m);
    let full_fit = fit_profiled(&m, &free, full, q_de, cause.profile(), seed, budget);
    // Training folds: LM warm-started from the full-data extended optimum (the baseline folds are
    // warm-started from the full-data baseline optimum in the same way).
    let fold_fits: Vec<FitOut> = folds
        .train
        .par_iter()
        .map(|tr| fit(&full_fit.model, &free, tr, 0, seed, budget))
        .collect();
    let heldout = heldout_errors(folds, &fold_fits, full);
    State {
        free,
        full: full_fit,
        heldout,
    }
}

/// Paired held-out errors (rows predicted by both models).
fn paired(before: &[Option<f64>], after: &[Option<f64>]) -> (Vec<f64>, Vec<f64>) {
    before
        .iter()
        .zip(after)
        .filter_map(|(b, a)| Some(((*b)?, (*a)?)))
        .unzip()
}

/// Bootstrap of the held-out gain, resampling measured rows (a row's errors under both pooled
/// schemes stay together, as they are correlated). `before`/`after`: scheme-major, `rows` per scheme.
fn bootstrap_gain(
    before: &[Option<f64>],
    after: &[Option<f64>],
    rows: usize,
    n: usize,
    seed: u64,
) -> (f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Per row: summed squared errors over the entries both models predict.
    let mut b = vec![0.0; rows];
    let mut a = vec![0.0; rows];
    let mut any = false;
    for (k, (x, y)) in before.iter().zip(after).enumerate() {
        if let (Some(x), Some(y)) = (x, y) {
            b[k % rows.max(1)] += x * x;
            a[k % rows.max(1)] += y * y;
            any = true;
        }
    }
    let m = rows;
    if m == 0 || !any {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mut g: Vec<f64> = (0..n.max(20))
        .map(|_| {
            let (mut sb, mut sa) = (0.0, 0.0);
            for _ in 0..m {
                let i = rng.gen_range(0..m);
                sb += b[i];
                sa += a[i];
            }
            1.0 - (sa / sb.max(1e-300)).sqrt()
        })
        .collect();
    g.sort_by(f64::total_cmp);
    let mean = g.iter().sum::<f64>() / g.len() as f64;
    let sd = (g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (g.len() - 1) as f64).sqrt();
    let q = |p: f64| g[((p * (g.len() - 1) as f64).round() as usize).min(g.len() - 1)];
    (sd, q(0.05), q(0.95))
}

/// The significance test of one nested extension `st` against `cur`, and its held-out gain.
struct Judge<'a> {
    /// Relative 1-σ noise the tests use (never the residuals of the models being compared).
    noise: f64,
    /// The noise is known (given, identification uncertainty, or assumed): χ² tests; otherwise
    /// estimated with `noise_dof` degrees of freedom: F tests.
    known_noise: bool,
    noise_dof: f64,
    /// Residuals (labelled rows and extras).
    n: usize,
    opts: &'a DiagnoseOptions,
}

impl Judge<'_> {
    /// χ² (known noise) or F (estimated noise, its own degrees of freedom) test of `st` against
    /// `cur`, paired held-out gain with bootstrap interval; significant when p < `alpha` AND
    /// gain ≥ min_gain AND the gain's bootstrap 5 % quantile is above 0.
    fn judge(
        &self,
        name: &str,
        cur: &State,
        st: &State,
        alpha: f64,
        round: usize,
        boot_seed: u64,
    ) -> Candidate {
        let opts = self.opts;
        let q = st.free.len().saturating_sub(cur.free.len()).max(1);
        let drss = (cur.full.rss - st.full.rss).max(0.0);
        let (test, statistic, d1, d2, pval) = if self.known_noise {
            let lr = drss / (self.noise * self.noise);
            (
                "likelihood ratio (chi2, known noise)",
                lr,
                q as f64,
                f64::NAN,
                stats::chi2_sf(lr, q as f64),
            )
        } else {
            let d2 = self.noise_dof.max(1.0);
            let fstat = (drss / q as f64) / (self.noise * self.noise);
            (
                "F test (noise estimated from the residual roughness)",
                fstat,
                q as f64,
                d2,
                stats::f_sf(fstat, q as f64, d2),
            )
        };
        let (b, a) = paired(&cur.heldout, &st.heldout);
        let (before, after) = (rms(&b), rms(&a));
        let gain = 1.0 - after / before;
        let (gain_sd, g05, g95) =
            bootstrap_gain(&cur.heldout, &st.heldout, self.n, opts.bootstrap, boot_seed);
        let significant = pval < alpha && gain >= opts.min_gain && g05 > 0.0;
        let own: Vec<(String, f64)> = st
            .free
            .iter()
            .filter(|fp| !cur.free.iter().any(|c| c.symbol == fp.symbol))
            .map(|fp| {
                (
                    fp.symbol.clone(),
                    st.full.model.get_symbol(&fp.symbol).unwrap_or(f64::NAN),
                )
            })
            .collect();
        let text = format!(
            "{name}: in-sample RSS {:.4e} -> {:.4e} with {q} added parameter(s); {test} statistic {statistic:.2}, p = {pval:.2e} (threshold {alpha:.1e}); held-out rms {:.3}% -> {:.3}% (gain {:.2}, bootstrap 90% [{:.2}, {:.2}]; threshold {:.2})",
            cur.full.rss,
            st.full.rss,
            before * 100.0,
            after * 100.0,
            gain,
            g05,
            g95,
            opts.min_gain
        );
        Candidate {
            round,
            effect: name.into(),
            parameters: own,
            heldout_rms_rel_error_before: before,
            heldout_rms_rel_error_after: after,
            gain,
            gain_std: gain_sd,
            significant,
            evidence: Evidence {
                test: test.into(),
                statistic,
                dof1: d1,
                dof2: d2,
                p_value: pval,
                alpha,
                gain_threshold: opts.min_gain,
                gain_ci90: [g05, g95],
                rss_before: cur.full.rss,
                rss_after: st.full.rss,
                text,
            },
        }
    }
}

/// A finding from an accepted candidate; its parameters are the cause's own symbols.
fn finding(cause: &dyn Cause, c: &Candidate) -> Finding {
    Finding {
        effect: cause.name().into(),
        description: cause.description().into(),
        parameters: c.parameters.iter().cloned().collect(),
        heldout_rms_rel_error_before: c.heldout_rms_rel_error_before,
        heldout_rms_rel_error_after: c.heldout_rms_rel_error_after,
        gain: c.gain,
        gain_std: c.gain_std,
        evidence: c.evidence.clone(),
    }
}

/// Reorders the free parameters of a joint fit built as (base, b, a) into (base, a, b), where
/// `with_a` is the free list of "base + a" and `base` that of the base state.
fn reorder(mut st: State, with_a: &[FreeParam], base: &[FreeParam]) -> State {
    let a_syms: Vec<FreeParam> = with_a[base.len()..].to_vec();
    let mut free: Vec<FreeParam> = base.to_vec();
    free.extend(a_syms.iter().cloned());
    free.extend(
        st.free[base.len()..]
            .iter()
            .filter(|p| !a_syms.contains(p))
            .cloned(),
    );
    st.free = free;
    st
}

/// Runs the whole diagnosis. `base` supplies the fixed parameters and the start of the fit; its
/// `kind` selects the baseline (ring, or the beam of Eq. 1 for the paper's Fig. 14 case).
pub fn diagnose(
    measured: &Measured,
    base: &TireModel,
    opts: &DiagnoseOptions,
) -> Result<Report, DiagnoseError> {
    measured.validate()?;
    if let Some(s) = opts.noise
        && !(s.is_finite() && s > 0.0 && s < 0.5)
    {
        return Err(DiagnoseError::Option {
            option: "noise",
            reason: format!("{s} must be a relative 1-sigma in (0, 0.5)"),
        });
    }
    let mut warnings: Vec<String> = Vec::new();
    // Labelled structural rows (with their index in `measured.rows`) and extras: labelled
    // family-0 rows, then the unassigned rows.
    let mut struct_index: Vec<usize> = (0..measured.rows.len())
        .filter(|&i| measured.rows[i].family != 0)
        .collect();
    let extras: Vec<UnassignedRow> = measured
        .rows
        .iter()
        .filter(|r| r.family == 0)
        .map(|r| UnassignedRow {
            pressure_pa: r.pressure_pa,
            speed_mps: r.speed_mps,
            n: Some(r.n),
            family: Some(0),
            direction: r.direction,
            freq_hz: r.freq_hz,
            damping_ratio: r.damping_ratio,
        })
        .chain(measured.unassigned.iter().copied())
        .collect();
    let mut structural: Vec<ModalRow> = struct_index.iter().map(|&i| measured.rows[i]).collect();
    let mut data = summarize(&structural, &extras);
    let mut base = base.clone();
    // Every harmonic up to the highest measured one (validated ≤ MAX_HARMONIC above).
    base.harmonics = data
        .max_n
        .max(extras.iter().filter_map(|x| x.n).max().unwrap_or(0))
        .max(1);
    let mut free0 = baseline_free(&base, &data);
    let p = free0.len();
    if structural.len() < 2 {
        return Err(DiagnoseError::TooLittleData(format!(
            "{} structural mode(s) (family 1 or 2) measured; the baseline alone has {p} free parameters, so at least {} modes are needed",
            structural.len(),
            p + 4
        )));
    }
    if structural.len() < p + 4 {
        return Err(DiagnoseError::TooLittleData(format!(
            "{} structural modes at {} pressure(s) for {p} free baseline parameters; need at least {} modes (e.g. n = 1..8 of both families at one pressure) to fit and still hold data out",
            structural.len(),
            data.pressures,
            p + 4
        )));
    }
    let mut full = Problem::with_extras(structural.clone(), extras.clone());
    let mut b_full = fit(&base, &free0, &full, 0, opts.seed, opts.budget);

    // Gross outliers (a typing error, a mislabelled peak): far outside the spread of the
    // baseline residuals and unlike the rows of the same mode at the other operating points.
    // Left out with a warning (at most one in 20 rows; more is a misfit for the tests below).
    let outliers = screen_outliers(&structural, &b_full.residuals[..structural.len()], opts);
    let left_out = !outliers.is_empty() && outliers.len() * 20 <= structural.len();
    let outlier_rows: Vec<OutlierRow> = outliers
        .iter()
        .filter(|_| left_out)
        .map(|o| OutlierRow {
            measured_row: struct_index[o.local],
            row: structural[o.local],
            rel_error: o.rel_error,
            robust_z: o.robust_z,
        })
        .collect();
    if left_out {
        for o in &outlier_rows {
            warnings.push(format!(
                "measured row {} (p = {} Pa, n = {}, family {}, {} Hz) left out as an outlier: baseline residual {:+.3e}, robust z = {:.1}",
                o.measured_row, o.row.pressure_pa, o.row.n, o.row.family, o.row.freq_hz, o.rel_error, o.robust_z
            ));
        }
        struct_index.retain(|i| !outlier_rows.iter().any(|o| o.measured_row == *i));
        structural = struct_index.iter().map(|&i| measured.rows[i]).collect();
        data = summarize(&structural, &extras);
        free0 = baseline_free(&base, &data);
        if structural.len() < free0.len() + 4 {
            return Err(DiagnoseError::TooLittleData(format!(
                "{} structural modes left after {} outlier(s) for {} free baseline parameters",
                structural.len(),
                outlier_rows.len(),
                free0.len()
            )));
        }
        full = Problem::with_extras(structural.clone(), extras.clone());
        b_full = fit(&base, &free0, &full, 0, opts.seed, opts.budget);
    } else if !outliers.is_empty() {
        warnings.push(format!(
            "{} of {} rows lie far outside the spread of the baseline residuals (robust z > {}); too many to leave out as outliers, so they are kept: check the labels (n, family) and units",
            outliers.len(),
            structural.len(),
            opts.outlier_z
        ));
    }
    let p = free0.len();
    let folds = make_folds(&structural, &extras, &data, opts.mode_folds);
    for (k, tr) in folds.train.iter().enumerate() {
        if tr.rows.len() < p + 2 {
            return Err(DiagnoseError::TooLittleData(format!(
                "held-out fold {k} leaves {} training modes for {p} parameters",
                tr.rows.len()
            )));
        }
    }

    // Baseline: LM from the base parameters, then each fold from the full-data optimum.
    let b_folds: Vec<FitOut> = folds
        .train
        .par_iter()
        .map(|tr| fit(&b_full.model, &free0, tr, 0, opts.seed, opts.budget))
        .collect();
    let b_heldout = heldout_errors(&folds, &b_folds, &full);
    let baseline_state = State {
        free: free0.clone(),
        full: b_full,
        heldout: b_heldout,
    };

    let n = full.len();
    let ns = structural.len();
    let noise_est = choose_noise(
        measured,
        &struct_index,
        &structural,
        &baseline_state.full.residuals[..ns],
        opts,
        &mut warnings,
    );
    let noise = noise_est.sigma;
    let causes = catalogue();
    let applicable: Vec<usize> = (0..causes.len())
        .filter(|&i| causes[i].applies(&base, &data))
        .collect();
    let alpha_each = opts.alpha / applicable.len().max(1) as f64;
    let ctx = Judge {
        noise,
        known_noise: noise_est.known,
        noise_dof: noise_est.dof,
        n,
        opts,
    };

    let mut cur = baseline_state.clone();
    let mut accepted: Vec<usize> = Vec::new();
    let mut findings: Vec<Finding> = Vec::new();
    let mut candidates: Vec<Candidate> = Vec::new();
    // Round-0 fits (each cause alone on the baseline): reused by the joint-pair search and the
    // backward re-test of a two-cause model.
    let mut alone: Vec<(usize, State)> = Vec::new();
    let mut round = 0;
    while round < opts.max_findings.max(1) {
        let todo: Vec<usize> = applicable
            .iter()
            .copied()
            .filter(|i| !accepted.contains(i))
            .collect();
        if todo.is_empty() {
            break;
        }
        let states: Vec<State> = todo
            .par_iter()
            .map(|&ci| {
                extend(
                    causes[ci].as_ref(),
                    &cur,
                    &base,
                    &data,
                    &full,
                    &folds,
                    opts,
                    (round * 97 + ci + 1) as u64,
                )
            })
            .collect();
        let mut best: Option<(usize, f64)> = None;
        let mut round_cands = Vec::new();
        for (k, &ci) in todo.iter().enumerate() {
            let c = ctx.judge(
                causes[ci].name(),
                &cur,
                &states[k],
                alpha_each,
                round,
                opts.seed.wrapping_add(ci as u64),
            );
            if c.significant && best.is_none_or(|(_, g)| c.gain > g) {
                best = Some((k, c.gain));
            }
            round_cands.push(c);
        }
        if round == 0 {
            alone = todo.iter().copied().zip(states.iter().cloned()).collect();
        }
        if let Some((k, _)) = best {
            findings.push(finding(causes[todo[k]].as_ref(), &round_cands[k]));
            candidates.extend(round_cands);
            accepted.push(todo[k]);
            cur = states.into_iter().nth(k).expect("chosen state");
            round += 1;
            continue;
        }
        // No single cause passes both tests, but two may do so together: two effects that each
        // look like a baseline change (e.g. a pressure curvature and a pre-tension) can only be
        // told apart when both are fitted. Tried among the causes whose in-sample test alone is
        // significant, as a joint nested model (q = q_a + q_b) that must pass the same tests at a
        // Bonferroni level split over the pairs too, and in which each member must be significant
        // on top of the other (so no passenger joins a real effect).
        let promising: Vec<usize> = (0..todo.len())
            .filter(|&k| round_cands[k].evidence.p_value < alpha_each)
            .collect();
        candidates.extend(round_cands);
        if promising.len() < 2 || round + 2 > opts.max_findings {
            break;
        }
        let pairs: Vec<(usize, usize)> = promising
            .iter()
            .enumerate()
            .flat_map(|(i, &a)| promising[i + 1..].iter().map(move |&b| (a, b)))
            .collect();
        let alpha_pair = opts.alpha / (applicable.len() + pairs.len()).max(1) as f64;
        let joint: Vec<State> = pairs
            .par_iter()
            .map(|&(a, b)| {
                // Both orders (each member's DE on top of the other's fit); the better joint fit.
                let fwd = extend(
                    causes[todo[b]].as_ref(),
                    &states[a],
                    &base,
                    &data,
                    &full,
                    &folds,
                    opts,
                    (round * 97 + 50 + todo[b]) as u64,
                );
                let rev = extend(
                    causes[todo[a]].as_ref(),
                    &states[b],
                    &base,
                    &data,
                    &full,
                    &folds,
                    opts,
                    (round * 97 + 50 + todo[a]) as u64,
                );
                if rev.full.rss < fwd.full.rss {
                    // Keep the parameter order of `fwd` (a's, then b's) for reporting.
                    reorder(rev, &states[a].free, &cur.free)
                } else {
                    fwd
                }
            })
            .collect();
        let mut best_pair: Option<(usize, f64, [Candidate; 2])> = None;
        for (j, &(a, b)) in pairs.iter().enumerate() {
            let (na, nb) = (causes[todo[a]].name(), causes[todo[b]].name());
            let pair_name = format!("{na} + {nb} (joint)");
            let both = ctx.judge(
                &pair_name,
                &cur,
                &joint[j],
                alpha_pair,
                round,
                opts.seed ^ 0x5a5a,
            );
            // Marginal of a: the pair against b alone; of b: against a alone.
            let ma = ctx.judge(
                na,
                &states[b],
                &joint[j],
                alpha_each,
                round,
                opts.seed ^ 0xa1,
            );
            let mb = ctx.judge(
                nb,
                &states[a],
                &joint[j],
                alpha_each,
                round,
                opts.seed ^ 0xb2,
            );
            let marg_ok = |m: &Candidate| m.evidence.p_value < alpha_each && m.gain > 0.0;
            let ok = both.significant && marg_ok(&ma) && marg_ok(&mb);
            let gain = both.gain;
            candidates.push(Candidate {
                significant: ok,
                ..both
            });
            if ok && best_pair.as_ref().is_none_or(|(_, g, _)| gain > *g) {
                best_pair = Some((j, gain, [ma, mb]));
            }
        }
        let Some((j, _, mut margs)) = best_pair else {
            break;
        };
        let (a, b) = pairs[j];
        // Ranked by each member's own (marginal) held-out gain.
        let mut members = [(todo[a], 0usize), (todo[b], 1usize)];
        if margs[1].gain > margs[0].gain {
            members.swap(0, 1);
        }
        for &(ci, m) in &members {
            margs[m].evidence.text = format!(
                "{} (fitted jointly with the other cause of this round; on top of it)",
                margs[m].evidence.text
            );
            findings.push(finding(causes[ci].as_ref(), &margs[m]));
            accepted.push(ci);
        }
        cur = joint.into_iter().nth(j).expect("chosen pair");
        round += 2;
    }

    // Backward re-test of a two-cause model: the first cause must still be significant on top of
    // the second (it was chosen when the second was still missing and may have absorbed part of
    // it). Its own round-0 fit of the second alone is the reduced model.
    if accepted.len() == 2 {
        let (first, second) = (accepted[0], accepted[1]);
        if let Some((_, without)) = alone.iter().find(|(ci, _)| *ci == second) {
            let m = ctx.judge(
                causes[first].name(),
                without,
                &cur,
                alpha_each,
                round,
                opts.seed ^ 0xbac,
            );
            let keep = m.evidence.p_value < alpha_each && m.gain > 0.0;
            candidates.push(Candidate {
                evidence: Evidence {
                    text: format!(
                        "backward re-test of {} on top of {}: {}",
                        causes[first].name(),
                        causes[second].name(),
                        m.evidence.text
                    ),
                    ..m.evidence.clone()
                },
                significant: keep,
                ..m
            });
            // The second alone, as judged in round 0 against the baseline.
            let sec = candidates
                .iter()
                .find(|c| c.round == 0 && c.effect == causes[second].name())
                .cloned();
            if let (false, Some(c)) = (keep, sec.filter(|c| c.significant)) {
                // The first cause was a stand-in for the second, which is significant on its
                // own: keep the second alone. (If the second alone is not, neither model is
                // reducible and both findings stay.)
                findings.clear();
                findings.push(finding(causes[second].as_ref(), &c));
                accepted.remove(0);
                cur = without.clone();
            }
        }
    }

    let baseline = baseline_section(&baseline_state.full.model, &baseline_state, &full);
    let extended_rows = mode_rows(&cur.full.model, &full);

    // Is the misfit explained? Goodness of fit and residual trends of the baseline and of the
    // final model against the noise, and the extra measured modes left without a partner.
    let alpha_gof = opts.alpha / 2.0;
    let gof_base = goodness(&baseline_state.full, p, ns, &noise_est, alpha_gof);
    let trend_base = trend_test(
        &structural,
        &baseline_state.full.residuals[..ns],
        &noise_est,
        alpha_gof,
    );
    let gof_ext = goodness(&cur.full, cur.free.len(), ns, &noise_est, alpha_gof);
    let trend_ext = trend_test(
        &structural,
        &cur.full.residuals[..ns],
        &noise_est,
        alpha_gof,
    );
    let extra_modes = extra_section(&full, &baseline_state.full.model, &cur.full.model);
    // A row left out as an outlier is a measured mode the model does not explain either.
    // scatter far beyond a hammer test's is a misfit of its own, not noise to judge against
    let noise_implausible = !noise_est.known && noise_est.sigma > NOISE_IMPLAUSIBLE;
    if noise_implausible {
        warnings.push(format!(
            "the estimated noise {:.3} % is more than {:.1} %, beyond any hammer-test repeatability: the scatter is not explained (pass --noise if the data really are that noisy)",
            100.0 * noise_est.sigma,
            100.0 * NOISE_IMPLAUSIBLE
        ));
    }
    let base_misses = noise_implausible
        || gof_base.misfit
        || trend_base.misfit
        || extra_modes.unexplained_by_baseline > 0
        || !outlier_rows.is_empty();
    // (a cause that explains the data may still be the verdict: its signature, not the
    // scatter, raised the estimate; `none` needs a baseline within a plausible noise)
    let ext_misses = gof_ext.misfit || trend_ext.misfit || extra_modes.unexplained > 0;
    let explained = !findings.is_empty() && !ext_misses;
    let verdict = if explained {
        findings[0].effect.clone()
    } else if base_misses || !findings.is_empty() {
        "unexplained".to_string()
    } else {
        "none".to_string()
    };
    let why = |g: &Gof, t: &Gof, unmatched: usize, who: &str| {
        let mut v = Vec::new();
        if g.misfit {
            v.push(format!(
                "{who} misses the data beyond the noise: {}",
                g.text
            ));
        }
        if t.misfit {
            v.push(format!("{who} leaves a trend in the residuals: {}", t.text));
        }
        if unmatched > 0 {
            v.push(format!(
                "{who} has no mode for {unmatched} of the {} extra measured modes (family 0 or not assigned)",
                extra_modes.given
            ));
        }
        v
    };
    if verdict == "unexplained" {
        if findings.is_empty() {
            if !outlier_rows.is_empty() {
                warnings.push(format!(
                    "{} measured row(s) left out as outliers (above): the rest is within the noise, but no model explains those rows",
                    outlier_rows.len()
                ));
            }
            warnings.extend(why(
                &gof_base,
                &trend_base,
                extra_modes.unexplained_by_baseline,
                "the baseline",
            ));
            warnings.push("no cause of the catalogue explains it (none passes the significance and held-out tests)".into());
        } else {
            let names: Vec<&str> = findings.iter().map(|f| f.effect.as_str()).collect();
            warnings.extend(why(
                &gof_ext,
                &trend_ext,
                extra_modes.unexplained,
                &format!("the model extended by {}", names.join(" + ")),
            ));
            warnings.push(format!(
                "{} improve(s) the fit significantly but do(es) not explain the data: the misfit is not (only) a cause of the catalogue",
                names.join(" + ")
            ));
        }
    }
    let fitted: Vec<(String, f64)> = baseline_state
        .free
        .iter()
        .map(|fp| {
            (
                fp.symbol.clone(),
                baseline_state
                    .full
                    .model
                    .get_symbol(&fp.symbol)
                    .unwrap_or(f64::NAN),
            )
        })
        .collect();
    let (hb, ha) = paired(&baseline_state.heldout, &cur.heldout);
    Ok(Report {
        verdict,
        warnings,
        model: match base.kind {
            ModelKind::Ring => "ring".into(),
            ModelKind::Beam => "beam".into(),
        },
        tire: base.name.clone(),
        noise: NoiseInfo {
            rel_sigma: noise,
            source: noise_est.source.clone(),
            rows: n,
            baseline_parameters: p,
            known: noise_est.known,
            dof: noise_est.dof,
            roughness_rel_sigma: noise_est.roughness.map(|r| r.sigma),
        },
        heldout_scheme: folds.scheme.clone(),
        baseline: Baseline {
            fitted_parameters: fitted.into_iter().collect(),
            ..baseline
        },
        goodness_of_fit: GoodnessOfFit {
            baseline: gof_base,
            baseline_trend: trend_base,
            extended: gof_ext,
            extended_trend: trend_ext,
        },
        extra_modes,
        outliers: outlier_rows,
        findings,
        candidates,
        extended: Extended {
            effects: accepted
                .iter()
                .map(|&i| causes[i].name().to_string())
                .collect(),
            heldout_rms_rel_error_before: rms(&hb),
            heldout_rms_rel_error_after: rms(&ha),
            in_sample_rms_rel_error: rms(&cur.full.residuals),
            modes: extended_rows,
        },
        frf: crate::frf::compare(
            &baseline_state.full.model,
            &cur.full.model,
            &measured.frfs,
            &measured.rows,
        ),
        extended_model: cur.full.model.clone(),
        baseline_model: baseline_state.full.model.clone(),
        measured: measured.clone(),
    })
}

/// Goodness of fit of `fit` (with `params` free parameters) against the noise: χ² of RSS/σ²
/// on N − p dof (known noise) or F = [RSS/(N − p)]/σ² on (N − p, dof of σ²) (estimated).
/// A misfit is p < `alpha` AND an rms per dof above 1.2 σ (a 44 % excess variance: smaller
/// excesses are within what a noise level is known to).
fn goodness(
    fit: &FitOut,
    params: usize,
    structural: usize,
    noise: &NoiseChoice,
    alpha: f64,
) -> Gof {
    let n_res = fit.residuals.len();
    let dof1 = n_res.saturating_sub(params).max(1) as f64;
    let s2 = noise.sigma * noise.sigma;
    let (test, statistic, dof2, p_value) = if noise.known {
        let x = fit.rss / s2;
        ("chi2 of RSS/sigma^2", x, f64::NAN, stats::chi2_sf(x, dof1))
    } else {
        let f = fit.rss / dof1 / s2;
        (
            "F of (RSS/dof)/sigma^2",
            f,
            noise.dof,
            stats::f_sf(f, dof1, noise.dof),
        )
    };
    let ratio = (fit.rss / dof1).sqrt() / noise.sigma;
    let misfit = p_value < alpha && ratio > 1.2;
    Gof {
        test: test.into(),
        statistic,
        dof1,
        dof2,
        p_value,
        rms_over_noise: ratio,
        misfit,
        text: format!(
            "rms residual {:.3} % per dof over {structural} structural and {} extra modes = {ratio:.2} x the noise {:.3} %; {test} = {statistic:.1}, p = {p_value:.1e} (threshold {alpha:.1e})",
            100.0 * (fit.rss / dof1).sqrt(),
            n_res - structural,
            100.0 * noise.sigma
        ),
    }
}

/// Structure left in the structural residuals: their least-squares fit by, per family, a
/// constant, a linear and a quadratic term in n and a linear term in pressure (the trends a
/// missing effect leaves; white noise has none). Explained sum of squares / σ² ~ χ²_k (known
/// noise) or its mean over k in F(k, dof of σ²). A misfit is p < `alpha` AND the trend's rms
/// over the rows above 0.3 σ.
fn trend_test(rows: &[ModalRow], res: &[f64], noise: &NoiseChoice, alpha: f64) -> Gof {
    let mean_sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(1) as f64).sqrt();
        (m, if sd > 0.0 { sd } else { 1.0 })
    };
    let ns: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
    let ps: Vec<f64> = rows.iter().map(|r| r.pressure_pa).collect();
    let (nm, nsd) = mean_sd(&ns);
    let (pm, psd) = mean_sd(&ps);
    let several_p = distinct_pressures(rows).len() >= 2;
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for fam in [1u8, 2] {
        let idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].family == fam).collect();
        if idx.len() < 6 {
            continue;
        }
        let ind = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..rows.len())
                .map(|i| if rows[i].family == fam { f(i) } else { 0.0 })
                .collect()
        };
        cols.push(ind(&|_| 1.0));
        cols.push(ind(&|i| (ns[i] - nm) / nsd));
        cols.push(ind(&|i| ((ns[i] - nm) / nsd).powi(2)));
        if several_p {
            cols.push(ind(&|i| (ps[i] - pm) / psd));
        }
    }
    let k = cols.len();
    let s2 = noise.sigma * noise.sigma;
    let mut explained = 0.0;
    if k > 0 && rows.len() > k {
        let x = nalgebra::DMatrix::from_fn(rows.len(), k, |i, j| cols[j][i]);
        let y = nalgebra::DVector::from_column_slice(res);
        if let Ok(beta) = x.clone().svd(true, true).solve(&y, 1e-12) {
            explained = (&x * beta).norm_squared();
        }
    }
    let kf = k.max(1) as f64;
    let (test, statistic, dof2, p_value) = if k == 0 {
        ("trend (too few rows)", 0.0, f64::NAN, 1.0)
    } else if noise.known {
        let x = explained / s2;
        (
            "chi2 of the trend's sum of squares / sigma^2",
            x,
            f64::NAN,
            stats::chi2_sf(x, kf),
        )
    } else {
        let f = explained / kf / s2;
        (
            "F of the trend's mean square / sigma^2",
            f,
            noise.dof,
            stats::f_sf(f, kf, noise.dof),
        )
    };
    let trend_rms = (explained / rows.len().max(1) as f64).sqrt();
    let ratio = trend_rms / noise.sigma;
    let misfit = p_value < alpha && ratio > 0.3;
    Gof {
        test: test.into(),
        statistic,
        dof1: kf,
        dof2,
        p_value,
        rms_over_noise: ratio,
        misfit,
        text: format!(
            "trend in n and pressure ({k} terms) of rms {:.3} % = {ratio:.2} x the noise; {test} = {statistic:.1}, p = {p_value:.1e} (threshold {alpha:.1e})",
            100.0 * trend_rms
        ),
    }
}

/// Extra measured modes against the baseline and the final model.
fn extra_section(full: &Problem, baseline: &TireModel, extended: &TireModel) -> ExtraModes {
    let pb = full.extra_partners(&full.predict(baseline));
    let pe = full.extra_partners(&full.predict(extended));
    let modes: Vec<ExtraComparison> = full
        .extras
        .iter()
        .zip(pb.iter().zip(&pe))
        .map(|(x, (b, e))| ExtraComparison {
            pressure_pa: x.pressure_pa,
            speed_mps: x.speed_mps,
            n: x.n,
            family: x.family,
            direction: x.direction,
            freq_measured_hz: x.freq_hz,
            freq_baseline_hz: *b,
            freq_extended_hz: *e,
        })
        .collect();
    ExtraModes {
        given: modes.len(),
        matched_by_baseline: pb.iter().filter(|f| f.is_some()).count(),
        matched_by_extended: pe.iter().filter(|f| f.is_some()).count(),
        unexplained_by_baseline: pb.iter().filter(|f| f.is_none()).count(),
        unexplained: pe.iter().filter(|f| f.is_none()).count(),
        window_rel: crate::fitting::EXTRA_WINDOW,
        modes,
    }
}

fn mode_rows(model: &TireModel, prob: &Problem) -> Vec<ModeComparison> {
    let rows = &prob.rows;
    let preds = prob.predict(model);
    let partners = prob.partners(&preds);
    // Rayleigh damping ζ = α/(2ω) + βω/2 fitted by linear least squares to the measured damping.
    let damped: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.damping_ratio.is_finite())
        .map(|r| (2.0 * std::f64::consts::PI * r.freq_hz, r.damping_ratio))
        .collect();
    let (alpha, beta) = rayleigh_fit(&damped);
    rows.iter()
        .zip(partners)
        .map(|(r, f)| {
            let f = f.filter(|f| f.is_finite());
            let zeta = f.map(|f| {
                let w = 2.0 * std::f64::consts::PI * f;
                alpha / (2.0 * w) + beta * w / 2.0
            });
            ModeComparison {
                pressure_pa: r.pressure_pa,
                speed_mps: r.speed_mps,
                n: r.n,
                family: r.family,
                direction: r.direction,
                freq_measured_hz: r.freq_hz,
                freq_predicted_hz: f,
                rel_error: f.map(|f| (f - r.freq_hz) / r.freq_hz),
                damping_measured: r.damping_ratio,
                damping_predicted: zeta.filter(|z| z.is_finite()),
            }
        })
        .collect()
}

fn rayleigh_fit(d: &[(f64, f64)]) -> (f64, f64) {
    // Minimise Σ(α·a_i + β·b_i − ζ_i)² with a = 1/(2ω), b = ω/2.
    let (mut saa, mut sab, mut sbb, mut sa, mut sb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(w, z) in d {
        let (a, b) = (0.5 / w, 0.5 * w);
        saa += a * a;
        sab += a * b;
        sbb += b * b;
        sa += a * z;
        sb += b * z;
    }
    let det = saa * sbb - sab * sab;
    if d.len() < 2 || det.abs() < 1e-300 {
        return (f64::NAN, f64::NAN);
    }
    ((sa * sbb - sb * sab) / det, (saa * sb - sab * sa) / det)
}

fn baseline_section(model: &TireModel, st: &State, full: &Problem) -> Baseline {
    let modes = mode_rows(model, full);
    let errs: Vec<f64> = modes.iter().filter_map(|m| m.rel_error).collect();
    let preds = full.predict(model);
    let extra_f = full.extra_partners(&preds);
    let mut unmatched: Vec<ModalRow> = modes
        .iter()
        .zip(&full.rows)
        .filter(|(m, _)| m.rel_error.is_none())
        .map(|(_, r)| *r)
        .collect();
    // Labelled family-0 extras (wheel, cavity) without a partner (the unassigned ones are in
    // the report's `extra_modes`).
    for (x, f) in full.extras.iter().zip(&extra_f) {
        if let (None, Some(n), Some(family)) = (f, x.n, x.family) {
            unmatched.push(ModalRow {
                pressure_pa: x.pressure_pa,
                speed_mps: x.speed_mps,
                n,
                family,
                direction: x.direction,
                freq_hz: x.freq_hz,
                damping_ratio: x.damping_ratio,
            });
        }
    }
    let mut orphan = Vec::new();
    for (k, &(p, s)) in full.ops.iter().enumerate() {
        for m in &preds[k] {
            let partnered = full.rows.iter().any(|r| {
                same(r.pressure_pa, p)
                    && same(r.speed_mps, s)
                    && r.n == m.n
                    && r.family == m.family
                    && r.direction == m.direction
            }) || full.extras.iter().zip(&extra_f).any(|(x, f)| {
                same(x.pressure_pa, p) && same(x.speed_mps, s) && *f == Some(m.freq_hz)
            });
            if !partnered && m.freq_hz.is_finite() {
                orphan.push(ModalRow {
                    pressure_pa: p,
                    speed_mps: s,
                    n: m.n,
                    family: m.family,
                    direction: m.direction,
                    freq_hz: m.freq_hz,
                    damping_ratio: f64::NAN,
                });
            }
        }
    }
    let (b, _) = paired(&st.heldout, &st.heldout);
    Baseline {
        rms_rel_error: rms(&errs),
        max_rel_error: errs.iter().fold(0.0, |a: f64, &e| a.max(e.abs())),
        heldout_rms_rel_error: rms(&b),
        fitted_parameters: Default::default(),
        modes,
        unmatched_measured: unmatched,
        predicted_without_partner: orphan,
    }
}
