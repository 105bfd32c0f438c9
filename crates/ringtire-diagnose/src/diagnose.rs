//! The diagnosis: baseline fit, per-cause extended fits, held-out comparison, significance test,
//! greedy forward selection, gain with bootstrap uncertainty.
//!
//! Statistics (all on relative frequency residuals r = (f_pred − f_meas)/f_meas):
//! - noise known (σ from `--noise`): likelihood ratio Λ = (RSS_before − RSS_after)/σ² ~ χ²_q under
//!   "no effect" (q = number of added parameters);
//! - noise unknown: F = [(RSS_before − RSS_after)/q] / [RSS_after/(N − p − q)] ~ F(q, N − p − q),
//!   the noise then being estimated from the residuals with their degrees of freedom.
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
use crate::table::{Measured, ModalRow, same};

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

fn summarize(rows: &[ModalRow]) -> DataSummary {
    let prob = Problem::new(rows.to_vec());
    let mut pressures: Vec<f64> = Vec::new();
    for r in rows {
        if !pressures.iter().any(|&p| same(p, r.pressure_pa)) {
            pressures.push(r.pressure_pa);
        }
    }
    let has_doublets = rows.iter().enumerate().any(|(i, a)| {
        rows.iter().enumerate().any(|(j, b)| {
            j != i
                && same(a.pressure_pa, b.pressure_pa)
                && same(a.speed_mps, b.speed_mps)
                && (a.n, a.family, a.direction) == (b.n, b.family, b.direction)
        })
    });
    let _ = prob;
    DataSummary {
        pressures: pressures.len(),
        rows: rows.len(),
        has_doublets,
        has_n0: rows.iter().any(|r| r.n == 0),
        has_n1: rows.iter().any(|r| r.n == 1),
        max_n: rows.iter().map(|r| r.n).max().unwrap_or(0),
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
/// exist). Every row is then held out once per scheme; its held-out errors sit at `scheme·N + row`.
struct Folds {
    scheme: String,
    /// Number of pooled schemes (1 or 2).
    schemes: usize,
    /// Row indices of each fold's held-out set.
    test: Vec<Vec<usize>>,
    /// Scheme of each fold.
    fold_scheme: Vec<usize>,
    train: Vec<Problem>,
    test_prob: Vec<Problem>,
}

fn pressure_folds(rows: &[ModalRow]) -> Vec<Vec<usize>> {
    let mut ps: Vec<f64> = Vec::new();
    for r in rows {
        if !ps.iter().any(|&p| same(p, r.pressure_pa)) {
            ps.push(r.pressure_pa);
        }
    }
    ps.sort_by(f64::total_cmp);
    // Interior pressures only: the extended model claims to interpolate within the measured
    // range, not to extrapolate beyond it (a quadratic pressure law fitted to 3 of 4 pressures
    // and evaluated outside them judges the extrapolation, not the physics). The end pressures
    // are held out by the mode split.
    ps[1..ps.len() - 1]
        .iter()
        .map(|p| {
            (0..rows.len())
                .filter(|&i| same(rows[i].pressure_pa, *p))
                .collect()
        })
        .collect()
}

fn mode_folds(rows: &[ModalRow], k_modes: usize) -> Vec<Vec<usize>> {
    // Interleaved (Latin-square) split: fold = (rank of the mode key (family, n, direction) +
    // rank of the operating point) mod k. Every fold then holds every family, the whole n range
    // and every operating point, and no mode key or pressure is held out entirely; rows of one
    // doublet stay together.
    let k = k_modes.max(2);
    let mut keys: Vec<(u8, usize, i8)> =
        rows.iter().map(|r| (r.family, r.n, r.direction)).collect();
    keys.sort();
    keys.dedup();
    let mut ops: Vec<(f64, f64)> = Vec::new();
    for r in rows {
        if !ops
            .iter()
            .any(|&(p, v)| same(p, r.pressure_pa) && same(v, r.speed_mps))
        {
            ops.push((r.pressure_pa, r.speed_mps));
        }
    }
    ops.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut test = vec![Vec::new(); k];
    for (i, r) in rows.iter().enumerate() {
        let kr = keys
            .binary_search(&(r.family, r.n, r.direction))
            .unwrap_or(0);
        let or = ops
            .iter()
            .position(|&(p, v)| same(p, r.pressure_pa) && same(v, r.speed_mps))
            .unwrap_or(0);
        test[(kr + or) % k].push(i);
    }
    test.retain(|t| !t.is_empty());
    test
}

fn make_folds(rows: &[ModalRow], data: &DataSummary, k_modes: usize) -> Folds {
    let mut sets: Vec<Vec<Vec<usize>>> = Vec::new();
    let mut names = Vec::new();
    if data.pressures >= 3 {
        let t = pressure_folds(rows);
        names.push(format!(
            "leave-one-pressure-out over the {} interior pressures",
            t.len()
        ));
        sets.push(t);
    }
    let t = mode_folds(rows, k_modes);
    names.push(format!("split of modes ({} interleaved folds)", t.len()));
    sets.push(t);
    let schemes = sets.len();
    let mut test = Vec::new();
    let mut fold_scheme = Vec::new();
    for (s, set) in sets.into_iter().enumerate() {
        for t in set {
            test.push(t);
            fold_scheme.push(s);
        }
    }
    let train = test
        .iter()
        .map(|t| {
            Problem::new(
                (0..rows.len())
                    .filter(|i| !t.contains(i))
                    .map(|i| rows[i])
                    .collect(),
            )
        })
        .collect();
    let test_prob = test
        .iter()
        .map(|t| Problem::new(t.iter().map(|&i| rows[i]).collect()))
        .collect();
    Folds {
        scheme: names.join(" + "),
        schemes,
        test,
        fold_scheme,
        train,
        test_prob,
    }
}

fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }
}

fn heldout_errors(folds: &Folds, fits: &[FitOut], n_rows: usize) -> Vec<Option<f64>> {
    let mut out = vec![None; folds.schemes * n_rows];
    for (k, t) in folds.test.iter().enumerate() {
        let e = folds.test_prob[k].rel_errors(&fits[k].model);
        let off = folds.fold_scheme[k] * n_rows;
        for (j, &i) in t.iter().enumerate() {
            out[off + i] = e[j];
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
    let heldout = heldout_errors(folds, &fold_fits, full.rows.len());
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
    noise: f64,
    known_noise: bool,
    /// Structural rows.
    n: usize,
    opts: &'a DiagnoseOptions,
}

impl Judge<'_> {
    /// χ² (known noise) or F (estimated noise) test of `st` against `cur`, paired held-out gain
    /// with bootstrap interval; significant when p < `alpha` AND gain ≥ min_gain AND the gain's
    /// bootstrap 5 % quantile is above 0.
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
        let p_now = cur.free.len();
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
            let d2 = self.n.saturating_sub(p_now + q).max(1) as f64;
            let fstat = (drss / q as f64) / (st.full.rss / d2).max(1e-300);
            (
                "F test (noise estimated)",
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
    let structural: Vec<ModalRow> = measured
        .rows
        .iter()
        .copied()
        .filter(|r| r.family != 0)
        .collect();
    let other: Vec<ModalRow> = measured
        .rows
        .iter()
        .copied()
        .filter(|r| r.family == 0)
        .collect();
    let data = summarize(&structural);
    let mut base = base.clone();
    base.harmonics = data.max_n.max(1);
    let free0 = baseline_free(&base, &data);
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
    let full = Problem::new(structural.clone());
    let folds = make_folds(&structural, &data, opts.mode_folds);
    for (k, tr) in folds.train.iter().enumerate() {
        if tr.rows.len() < p + 2 {
            return Err(DiagnoseError::TooLittleData(format!(
                "held-out fold {k} leaves {} training modes for {p} parameters",
                tr.rows.len()
            )));
        }
    }

    // Baseline: LM from the base parameters, then each fold from the full-data optimum.
    let b_full = fit(&base, &free0, &full, 0, opts.seed, opts.budget);
    let b_folds: Vec<FitOut> = folds
        .train
        .par_iter()
        .map(|tr| fit(&b_full.model, &free0, tr, 0, opts.seed, opts.budget))
        .collect();
    let b_heldout = heldout_errors(&folds, &b_folds, structural.len());
    let baseline_state = State {
        free: free0.clone(),
        full: b_full,
        heldout: b_heldout,
    };

    let n = structural.len();
    let dof = n.saturating_sub(p).max(1);
    let (noise, noise_source) = match opts.noise {
        Some(s) => (s, "given".to_string()),
        None => (
            (baseline_state.full.rss / dof as f64).sqrt(),
            format!("estimated from baseline residuals, {dof} dof"),
        ),
    };

    let causes = catalogue();
    let applicable: Vec<usize> = (0..causes.len())
        .filter(|&i| causes[i].applies(&base, &data))
        .collect();
    let alpha_each = opts.alpha / applicable.len().max(1) as f64;
    let ctx = Judge {
        noise,
        known_noise: opts.noise.is_some(),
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

    let baseline = baseline_section(
        &baseline_state.full.model,
        &structural,
        &other,
        &baseline_state,
        &full,
    );
    let extended_rows = mode_rows(&cur.full.model, &structural);
    let verdict = findings
        .first()
        .map_or("none".to_string(), |f| f.effect.clone());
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
        model: match base.kind {
            ModelKind::Ring => "ring".into(),
            ModelKind::Beam => "beam".into(),
        },
        tire: base.name.clone(),
        noise: NoiseInfo {
            rel_sigma: noise,
            source: noise_source,
            rows: n,
            baseline_parameters: p,
        },
        heldout_scheme: folds.scheme.clone(),
        baseline: Baseline {
            fitted_parameters: fitted.into_iter().collect(),
            ..baseline
        },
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

fn mode_rows(model: &TireModel, rows: &[ModalRow]) -> Vec<ModeComparison> {
    let prob = Problem::new(rows.to_vec());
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

fn baseline_section(
    model: &TireModel,
    rows: &[ModalRow],
    other: &[ModalRow],
    st: &State,
    full: &Problem,
) -> Baseline {
    let modes = mode_rows(model, rows);
    let errs: Vec<f64> = modes.iter().filter_map(|m| m.rel_error).collect();
    let preds = full.predict(model);
    let mut unmatched: Vec<ModalRow> = modes
        .iter()
        .zip(rows)
        .filter(|(m, _)| m.rel_error.is_none())
        .map(|(_, r)| *r)
        .collect();
    // Family-0 measured rows (wheel, cavity peaks): matched to a family-0 prediction within 5 %.
    for r in other {
        let hit = full
            .ops
            .iter()
            .position(|&(p, s)| same(p, r.pressure_pa) && same(s, r.speed_mps))
            .map(|k| {
                preds[k].iter().any(|m| {
                    m.n == r.n
                        && m.family == 0
                        && ((m.freq_hz - r.freq_hz) / r.freq_hz).abs() < 0.05
                })
            })
            .unwrap_or(false);
        if !hit {
            unmatched.push(*r);
        }
    }
    let mut orphan = Vec::new();
    for (k, &(p, s)) in full.ops.iter().enumerate() {
        for m in &preds[k] {
            let partnered = rows.iter().chain(other).any(|r| {
                same(r.pressure_pa, p)
                    && same(r.speed_mps, s)
                    && r.n == m.n
                    && r.family == m.family
                    && r.direction == m.direction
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
