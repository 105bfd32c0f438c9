//! Matching measured rows to predicted modes and the least-squares fit of free parameters.
//!
//! Residual of a measured structural row (family 1 or 2): the relative frequency error
//! r = (f_pred − f_meas)/f_meas. A row whose (n, family, direction) the model does not predict
//! (or predicts as NaN) gets the penalty [`MISSING_PENALTY`], so the residual vector keeps its
//! length and nested models stay comparable.
//!
//! A row with direction 0 (standing, or unresolved) at an operating point where the model predicts
//! only travelling waves of its (n, family) is compared with that forward/backward pair (the
//! direction-0 rule, [`direction_match`]).
//!
//! Doublets: several measured rows with the same (operating point, n, family, direction) are
//! ranked by frequency and paired with the predicted modes of that key in frequency order; a
//! single measured row facing a predicted doublet is compared with the doublet's mean (an
//! unresolved split). A degenerate (axisymmetric) prediction serves every measured row of its key.
//!
//! Extra modes (measured rows of family 0 or with an empty `n`/`family`: cavity and wheel/hub
//! peaks, the second member of a split doublet) are matched nearest relative frequency first,
//! one extra per predicted mode (two for a family-0 mode of n ≥ 1 at rest that no other mode of
//! its key lies near: the model lists the cos/sin pair of an axisymmetric wheel or cavity mode
//! once, and a table may write it as two rows), to the predicted modes that no labelled row claims (same `n` and `family`
//! where given; the same direction, except that an extra of direction 0, standing or not resolved,
//! may take a travelling mode: at speed a sensor ring that cannot tell the travel direction writes
//! 0, and the model has no standing mode there but n = 0; [`direction_match`]); an extra without
//! `n` takes a ring mode (family 1 or 2) only if a labelled row of its (n, family), or an extra of
//! its n, is at that operating point (the extra is then another member of an observed order);
//! family-0 modes (wheel, cavity) take any extra. A labelled row facing an unresolved doublet claims its nearer
//! member; when an extra takes the other member the labelled row is compared with its own member
//! instead of the doublet's mean. An extra with no free predicted mode within [`EXTRA_WINDOW`]
//! gets the residual [`EXTRA_WINDOW`] (the model does not have that mode): the squared residual
//! is continuous at the window's edge, and a model that predicts the mode lowers it.

use crate::model::{PredMode, TireModel};
use crate::optim;
use crate::table::{Direction, Family, ModalRow, UnassignedRow, same};

/// Relative-error penalty for a row the model cannot predict (100 %).
pub const MISSING_PENALTY: f64 = 1.0;

/// Largest relative distance at which an extra measured mode is matched to a free predicted
/// mode; also its residual when none is that close. 8 %: about the spacing of neighbouring
/// orders of one family (5-15 % at n ≥ 2), so an extra cannot borrow a far-away mode.
pub const EXTRA_WINDOW: f64 = 0.08;

/// A free parameter addressed by its symbol, with bounds: the identification's type.
pub use ringtire_ident::fit::FreeParam;

/// The rows of one fit (or one held-out set), pre-grouped by operating point and key.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Labelled structural rows (family 1 or 2).
    pub rows: Vec<ModalRow>,
    /// Extra measured modes (family 0 or not assigned), matched as described in the module doc.
    pub extras: Vec<UnassignedRow>,
    /// Distinct operating points (pressure Pa, speed m/s).
    pub ops: Vec<(f64, f64)>,
    row_op: Vec<usize>,
    extra_op: Vec<usize>,
    /// (rank within key, number of measured rows with that key).
    rank: Vec<(usize, usize)>,
}

/// One optional predicted frequency (Hz) per measured row.
type Partners = Vec<Option<f64>>;

fn op_index(ops: &mut Vec<(f64, f64)>, p: f64, v: f64) -> usize {
    match ops.iter().position(|&(a, b)| same(a, p) && same(b, v)) {
        Some(i) => i,
        None => {
            ops.push((p, v));
            ops.len() - 1
        }
    }
}

impl Problem {
    pub fn new(rows: Vec<ModalRow>) -> Self {
        Self::with_extras(rows, Vec::new())
    }

    /// Residual count: labelled rows, then extras.
    pub fn len(&self) -> usize {
        self.rows.len() + self.extras.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn with_extras(rows: Vec<ModalRow>, extras: Vec<UnassignedRow>) -> Self {
        let mut ops: Vec<(f64, f64)> = Vec::new();
        let row_op: Vec<usize> = rows
            .iter()
            .map(|r| op_index(&mut ops, r.pressure_pa, r.speed_mps))
            .collect();
        let extra_op: Vec<usize> = extras
            .iter()
            .map(|r| op_index(&mut ops, r.pressure_pa, r.speed_mps))
            .collect();
        let mut rank = vec![(0, 1); rows.len()];
        for i in 0..rows.len() {
            let peers: Vec<usize> = (0..rows.len())
                .filter(|&j| row_op[j] == row_op[i] && key(&rows[j]) == key(&rows[i]))
                .collect();
            let below = peers
                .iter()
                .filter(|&&j| (rows[j].freq_hz, j) < (rows[i].freq_hz, i))
                .count();
            rank[i] = (below, peers.len());
        }
        Self {
            rows,
            extras,
            ops,
            row_op,
            extra_op,
            rank,
        }
    }

    /// Predicted modes at every operating point.
    pub fn predict(&self, model: &TireModel) -> Vec<Vec<PredMode>> {
        model.modes_at(&self.ops)
    }

    /// Predicted partner frequency of every labelled row (None: no partner).
    pub fn partners(&self, preds: &[Vec<PredMode>]) -> Vec<Option<f64>> {
        self.assign(preds).0
    }

    /// Predicted partner frequency of every extra (None: no free mode within [`EXTRA_WINDOW`]).
    pub fn extra_partners(&self, preds: &[Vec<PredMode>]) -> Vec<Option<f64>> {
        self.assign(preds).1
    }

    /// Partners of the labelled rows and of the extras (module doc).
    fn assign(&self, preds: &[Vec<PredMode>]) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
        let (r, e, _) = self.assign_with_nearest(preds);
        (r, e)
    }

    /// [`Problem::assign`] plus, for every unmatched extra, the nearest predicted mode left free
    /// after the matching (any distance; None when there is none), for the optimiser's tail.
    fn assign_with_nearest(&self, preds: &[Vec<PredMode>]) -> (Partners, Partners, Partners) {
        let mut row_f: Vec<Option<f64>> = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| partner(r, self.rank[i], &preds[self.row_op[i]]))
            .collect();
        let mut extra_f = vec![None; self.extras.len()];
        let mut nearest = vec![None; self.extras.len()];
        if self.extras.is_empty() {
            return (row_f, extra_f, nearest);
        }
        for (k, pk) in preds.iter().enumerate() {
            let ex: Vec<usize> = (0..self.extras.len())
                .filter(|&e| self.extra_op[e] == k)
                .collect();
            if ex.is_empty() {
                continue;
            }
            // Extras a predicted mode can take: two for a family-0 mode (wheel, cavity) of
            // n >= 1 at rest with no other mode of its (n, family) within the window (an
            // axisymmetric model lists a cos/sin pair once, and a table may write the pair as
            // two rows), else one. A mode a labelled row claims takes none.
            let v_k = self.ops[k].1;
            let cap: Vec<u8> = (0..pk.len())
                .map(|j| {
                    let m = &pk[j];
                    let pair = m.family == Family::Other
                        && m.n >= 1
                        && m.direction == Direction::Standing
                        && v_k == 0.0
                        && !pk.iter().enumerate().any(|(i, q)| {
                            i != j
                                && (q.n, q.family, q.direction) == (m.n, m.family, m.direction)
                                && ((q.freq_hz - m.freq_hz) / m.freq_hz).abs() < EXTRA_WINDOW
                        });
                    if pair { 2 } else { 1 }
                })
                .collect();
            let mut taken = vec![0u8; pk.len()];
            let full = |taken: &[u8], j: usize| taken[j] >= cap[j];
            // (row, its claimed member, the other member) of rows facing an unresolved doublet.
            let mut halves: Vec<(usize, usize, usize)> = Vec::new();
            for (i, r) in self.rows.iter().enumerate() {
                if self.row_op[i] != k {
                    continue;
                }
                let mut key_modes: Vec<usize> = labelled_candidates(r, pk).collect();
                if key_modes.is_empty() {
                    continue;
                }
                key_modes.sort_by(|&a, &b| pk[a].freq_hz.total_cmp(&pk[b].freq_hz));
                let (rank, count) = self.rank[i];
                if count == 1 && key_modes.len() >= 2 {
                    let (a, b) = (key_modes[0], key_modes[1]);
                    let near = |j: usize| (pk[j].freq_hz - r.freq_hz).abs();
                    let (mine, other) = if near(a) <= near(b) { (a, b) } else { (b, a) };
                    taken[mine] = cap[mine];
                    halves.push((i, mine, other));
                } else {
                    let j = key_modes[rank.min(key_modes.len() - 1)];
                    taken[j] = cap[j];
                }
            }
            // (n, family) of the ring modes the table labels at this operating point (by a
            // labelled row, or by an extra's n). An extra
            // with its n given may be any mode of that n; one without n may be a family-0
            // (wheel, cavity) mode or the other member of a labelled pair, but not a ring mode
            // the table labels nowhere here (a peak whose order it could not tell is not a ring
            // shape it would have recognised, and matching it there would let the fit move an
            // otherwise unobserved mode onto any peak).
            // An extra with n given but no family observes both families of that n.
            let labelled: Vec<(usize, Family)> = (0..self.rows.len())
                .filter(|&i| self.row_op[i] == k)
                .map(|i| (self.rows[i].n, self.rows[i].family))
                .chain(
                    ex.iter()
                        .filter_map(|&e| self.extras[e].n())
                        .flat_map(|n| [(n, Family::InPhase), (n, Family::AntiPhase)]),
                )
                .collect();
            let fits = |x: &UnassignedRow, m: &PredMode| {
                m.freq_hz.is_finite()
                    && (m.family == Family::Other
                        || x.n().is_some()
                        || labelled.contains(&(m.n, m.family)))
                    && x.n().is_none_or(|n| n == m.n)
                    && x.family.is_none_or(|f| f == m.family)
                    // an extra may take either kind of match
                    && direction_match(x.direction, m.direction).is_some()
            };
            let mut cand: Vec<(f64, usize, usize)> = Vec::new();
            for &e in &ex {
                let x = &self.extras[e];
                for (j, m) in pk.iter().enumerate() {
                    if full(&taken, j) || !fits(x, m) {
                        continue;
                    }
                    let d = ((m.freq_hz - x.freq_hz) / x.freq_hz).abs();
                    if d < EXTRA_WINDOW {
                        cand.push((d, e, j));
                    }
                }
            }
            cand.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (_, e, j) in cand {
                if extra_f[e].is_none() && !full(&taken, j) {
                    taken[j] += 1;
                    extra_f[e] = Some(pk[j].freq_hz);
                }
            }
            for &e in &ex {
                if extra_f[e].is_some() {
                    continue;
                }
                let x = &self.extras[e];
                nearest[e] = pk
                    .iter()
                    .enumerate()
                    .filter(|(j, m)| !full(&taken, *j) && fits(x, m))
                    .map(|(_, m)| m.freq_hz)
                    .min_by(|a, b| (a - x.freq_hz).abs().total_cmp(&(b - x.freq_hz).abs()));
            }
            // A doublet resolved by an extra: the labelled row is compared with its own member.
            for (i, mine, other) in halves {
                if taken[other] > 0 {
                    row_f[i] = Some(pk[mine].freq_hz);
                }
            }
        }
        (row_f, extra_f, nearest)
    }

    /// The optimiser's residuals: [`Problem::residuals`], except that an unmatched extra gets
    /// W·(1 + 0.2·ln(d/W)) with d the relative distance to the nearest free predicted mode
    /// (capped at 10; W = [`EXTRA_WINDOW`]): continuous at the window's edge and sloped
    /// outside it, so DE and LM are drawn towards a mode that can take the extra. The reported
    /// RSS and every statistic use [`Problem::residuals`].
    pub fn residuals_for_search(&self, model: &TireModel, out: &mut Vec<f64>) {
        out.clear();
        let preds = self.predict(model);
        let (rf, ef, near) = self.assign_with_nearest(&preds);
        for (f, r) in rf.into_iter().zip(&self.rows) {
            out.push(match f {
                Some(f) if f.is_finite() => (f - r.freq_hz) / r.freq_hz,
                _ => MISSING_PENALTY,
            });
        }
        for ((f, nf), x) in ef.into_iter().zip(near).zip(&self.extras) {
            out.push(match (f, nf) {
                (Some(f), _) => (f - x.freq_hz) / x.freq_hz,
                (None, Some(nf)) => {
                    let d = ((nf - x.freq_hz) / x.freq_hz)
                        .abs()
                        .clamp(EXTRA_WINDOW, 10.0);
                    EXTRA_WINDOW * (1.0 + 0.2 * (d / EXTRA_WINDOW).ln())
                }
                (None, None) => EXTRA_WINDOW * (1.0 + 0.2 * (10.0 / EXTRA_WINDOW).ln()),
            });
        }
    }

    /// Relative residuals: labelled rows (penalty where no partner), then extras
    /// ([`EXTRA_WINDOW`] where no partner).
    pub fn residuals(&self, model: &TireModel, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.rel_errors(model)
                .into_iter()
                .map(|e| e.unwrap_or(MISSING_PENALTY)),
        );
    }

    /// Per-row relative error of the labelled rows (None where the model has no finite
    /// partner), then of the extras (always given: [`EXTRA_WINDOW`] where unmatched).
    pub fn rel_errors(&self, model: &TireModel) -> Vec<Option<f64>> {
        let preds = self.predict(model);
        let (rf, ef) = self.assign(&preds);
        let rel =
            |f: Option<f64>, meas: f64| f.filter(|f| f.is_finite()).map(|f| (f - meas) / meas);
        rf.into_iter()
            .zip(&self.rows)
            .map(|(f, r)| rel(f, r.freq_hz))
            .chain(
                ef.into_iter()
                    .zip(&self.extras)
                    .map(|(f, x)| Some(rel(f, x.freq_hz).unwrap_or(EXTRA_WINDOW))),
            )
            .collect()
    }
}

fn key(r: &ModalRow) -> (usize, Family, Direction) {
    (r.n, r.family, r.direction)
}

/// How a predicted mode's direction can stand for a measured row's: the direction-0 rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectionMatch {
    /// The same direction.
    Exact,
    /// The row is labelled standing (direction 0: standing, or not resolved: at speed a sensor
    /// ring that cannot tell the travel direction writes 0) and the mode travels.
    Unresolved,
}

/// The direction-0 rule: a predicted mode of direction `predicted` can partner a measured row
/// of direction `measured` when both are the same ([`DirectionMatch::Exact`]) or the row is
/// standing and the mode travels ([`DirectionMatch::Unresolved`]); a forward or backward row
/// never takes a mode of another direction. A labelled row takes an unresolved match only when
/// no exact mode of its (n, family) exists, i.e. the model predicts only the travelling pair
/// there (at speed every n ≥ 1 travels; n = 1 does not split in the fixed frame), see
/// [`labelled_candidates`]; an extra mode may take either.
pub fn direction_match(measured: Direction, predicted: Direction) -> Option<DirectionMatch> {
    if measured == predicted {
        Some(DirectionMatch::Exact)
    } else if measured == Direction::Standing {
        Some(DirectionMatch::Unresolved)
    } else {
        None
    }
}

/// Indices into `preds` of the modes that can partner the labelled row `r`: those of its n and
/// family with an exact direction match, or, when there is none, those with an unresolved one
/// ([`direction_match`]), in the order of `preds`.
pub fn labelled_candidates<'a>(
    r: &'a ModalRow,
    preds: &'a [PredMode],
) -> impl Iterator<Item = usize> + 'a {
    let same_order = move |m: &PredMode| m.n == r.n && m.family == r.family;
    let wanted = if preds
        .iter()
        .any(|m| same_order(m) && m.direction == r.direction)
    {
        DirectionMatch::Exact
    } else {
        DirectionMatch::Unresolved
    };
    preds
        .iter()
        .enumerate()
        .filter(move |(_, m)| {
            same_order(m) && direction_match(r.direction, m.direction) == Some(wanted)
        })
        .map(|(j, _)| j)
}

fn partner(r: &ModalRow, (rank, count): (usize, usize), preds: &[PredMode]) -> Option<f64> {
    // At most a few predicted modes share a key (doublet, wheel, cavity): a small stack buffer.
    let mut buf = [0.0f64; 8];
    let mut len = 0;
    for j in labelled_candidates(r, preds).take(buf.len()) {
        buf[len] = preds[j].freq_hz;
        len += 1;
    }
    let fs = &mut buf[..len];
    if fs.is_empty() {
        return None;
    }
    if r.family == Family::Other {
        // Wheel / cavity modes: nearest in frequency.
        return fs
            .iter()
            .copied()
            .min_by(|a, b| (a - r.freq_hz).abs().total_cmp(&(b - r.freq_hz).abs()));
    }
    fs.sort_by(f64::total_cmp);
    if count == 1 {
        let k = fs.len().min(2);
        Some(fs[..k].iter().sum::<f64>() / k as f64)
    } else {
        Some(fs[rank.min(fs.len() - 1)])
    }
}

/// Result of one fit.
#[derive(Clone, Debug)]
pub struct FitOut {
    pub model: TireModel,
    /// Sum of squared relative residuals.
    pub rss: f64,
    pub residuals: Vec<f64>,
    pub evaluations: usize,
}

/// Budgets of the optimisers.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub lm_iter: usize,
    pub de_population: usize,
    pub de_generations: usize,
    /// DE + LM passes of an extended fit (1 = a single pass).
    pub passes: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            lm_iter: 40,
            de_population: 14,
            de_generations: 22,
            passes: 1,
        }
    }
}

fn apply(model: &mut TireModel, free: &[FreeParam], z: &[f64]) {
    for (p, &zi) in free.iter().zip(z) {
        // Symbols come from the catalogue and are known; a failure would leave the value unchanged.
        let _ = model.set_symbol(&p.symbol, p.from_unit(zi));
    }
}

/// Fits `free` (all parameters) starting from `start`. When `de_count > 0`, the LAST `de_count`
/// entries of `free` are first searched by DE with the others held at `start` (seeded with the
/// starting point, so the nested "effect off" point is in the population), then LM refines all.
pub fn fit(
    start: &TireModel,
    free: &[FreeParam],
    prob: &Problem,
    de_count: usize,
    seed: u64,
    budget: Budget,
) -> FitOut {
    fit_profiled(start, free, prob, de_count, None, seed, budget)
}

/// [`fit`] plus an optional profile scan over one cause parameter: `profile = (index among the
/// last de_count entries, unit-box grid)`. At each grid value LM refits everything else (other
/// cause parameters from 0.3 of their range, since a coupling whose effect is quadratic has zero
/// gradient at 0); the best grid point is then released and polished. The better of this and the
/// DE + LM route of [`fit`] is returned.
pub fn fit_profiled(
    start: &TireModel,
    free: &[FreeParam],
    prob: &Problem,
    de_count: usize,
    profile: Option<(usize, Vec<f64>)>,
    seed: u64,
    budget: Budget,
) -> FitOut {
    let profile = profile.filter(|(k, g)| *k < de_count && !g.is_empty());
    let mut out = fit_pass(start, free, prob, de_count, seed, budget);
    if let Some((k, grid)) = profile {
        let off = free.len() - de_count;
        let held = off + k;
        let others: Vec<FreeParam> = free
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != held)
            .map(|(_, p)| p.clone())
            .collect();
        let short = Budget {
            lm_iter: 12,
            ..budget
        };
        let mut best: Option<FitOut> = None;
        let mut evals = 0;
        for &z in &grid {
            let mut m = start.clone();
            apply(&mut m, std::slice::from_ref(&free[held]), &[z]);
            for p in &free[off..] {
                if p.symbol != free[held].symbol {
                    apply(&mut m, std::slice::from_ref(p), &[0.3]);
                }
            }
            let f = fit_pass(&m, &others, prob, 0, seed, short);
            evals += f.evaluations;
            if best.as_ref().is_none_or(|b| f.rss < b.rss) {
                best = Some(f);
            }
        }
        if let Some(b) = best {
            let mut polished = fit_pass(&b.model, free, prob, 0, seed, budget);
            polished.evaluations += evals;
            if polished.rss < out.rss {
                polished.evaluations += out.evaluations;
                out = polished;
            } else {
                out.evaluations += polished.evaluations;
            }
        }
    }
    for pass in 1..budget.passes.max(1) {
        if de_count == 0 {
            break;
        }
        // Another pass: DE on the cause parameters again, now around the jointly refitted
        // baseline (the first DE saw a baseline that had absorbed part of the effect).
        let next = fit_pass(
            &out.model,
            free,
            prob,
            de_count,
            crate::diagnose::streams::Stream::FitPass { pass }.seed(seed),
            budget,
        );
        let evals = out.evaluations + next.evaluations;
        if next.rss < out.rss {
            out = next;
        }
        out.evaluations = evals;
    }
    out
}

fn fit_pass(
    start: &TireModel,
    free: &[FreeParam],
    prob: &Problem,
    de_count: usize,
    seed: u64,
    budget: Budget,
) -> FitOut {
    let m = prob.len();
    let mut z0: Vec<f64> = free
        .iter()
        .map(|p| p.to_unit(start.get_symbol(&p.symbol).unwrap_or(p.lower)))
        .collect();
    let mut evals = 0;
    if de_count > 0 && de_count <= free.len() {
        let off = free.len() - de_count;
        let fixed = z0.clone();
        let cost = |zc: &[f64]| {
            let mut model = start.clone();
            let mut z = fixed.clone();
            z[off..].copy_from_slice(zc);
            apply(&mut model, free, &z);
            let mut r = Vec::with_capacity(m);
            prob.residuals_for_search(&model, &mut r);
            r.iter().map(|v| v * v).sum::<f64>()
        };
        let (best, _, de_evals) = optim::differential_evolution(
            cost,
            de_count,
            &[fixed[off..].to_vec()],
            budget.de_population,
            budget.de_generations,
            seed,
        );
        evals += de_evals;
        z0[off..].copy_from_slice(&best);
    }
    let f = |z: &[f64], out: &mut [f64]| {
        let mut model = start.clone();
        apply(&mut model, free, z);
        let mut r = Vec::with_capacity(m);
        prob.residuals_for_search(&model, &mut r);
        out.copy_from_slice(&r);
    };
    // The ident LM counts rejected steps as iterations (the old private one retried up to 12
    // damping values within one): twice the budget keeps the accepted-step count comparable.
    let res = optim::levenberg_marquardt(f, m, &z0, 2 * budget.lm_iter);
    let mut model = start.clone();
    apply(&mut model, free, &res.x);
    let (rss, residuals) = if prob.extras.is_empty() {
        (2.0 * res.cost, res.residuals)
    } else {
        let mut r = Vec::with_capacity(m);
        prob.residuals(&model, &mut r);
        (r.iter().map(|v| v * v).sum(), r)
    };
    FitOut {
        model,
        rss,
        residuals,
        evaluations: evals + res.evaluations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::CoreRow;

    fn pred(direction: Direction, freq_hz: f64) -> PredMode {
        PredMode {
            n: 3,
            family: Family::InPhase,
            direction,
            freq_hz,
            structural_fraction: 1.0,
        }
    }

    fn row(direction: Direction, freq_hz: f64) -> ModalRow {
        ModalRow {
            pressure_pa: 8e5,
            speed_mps: 10.0,
            n: 3,
            family: Family::InPhase,
            direction,
            freq_hz,
            damping_ratio: f64::NAN,
            source: None,
        }
    }

    fn extra(direction: Direction, freq_hz: f64) -> UnassignedRow {
        UnassignedRow {
            row: CoreRow {
                pressure_pa: 8e5,
                speed_mps: 10.0,
                n: Some(3),
                family: None,
                direction,
                freq_hz,
                damping_ratio: None,
            },
            source: None,
        }
    }

    /// The rule itself: same direction exact, standing row and travelling mode unresolved, a
    /// travelling row never takes another direction.
    #[test]
    fn direction_match_table() {
        use Direction::*;
        for d in Direction::ALL {
            assert_eq!(direction_match(d, d), Some(DirectionMatch::Exact));
        }
        assert_eq!(
            direction_match(Standing, Forward),
            Some(DirectionMatch::Unresolved)
        );
        assert_eq!(
            direction_match(Standing, Backward),
            Some(DirectionMatch::Unresolved)
        );
        for (m, p) in [
            (Forward, Standing),
            (Forward, Backward),
            (Backward, Standing),
            (Backward, Forward),
        ] {
            assert_eq!(direction_match(m, p), None, "{m:?} {p:?}");
        }
    }

    /// A labelled standing row takes the standing mode of its key when there is one, and only
    /// otherwise the travelling pair (a single row facing two modes: their mean, exact sums of
    /// binary fractions).
    #[test]
    fn labelled_rows_fall_back_only_without_a_standing_mode() {
        let travelling = vec![
            pred(Direction::Backward, 95.0),
            pred(Direction::Forward, 110.0),
        ];
        let mut with_standing = travelling.clone();
        with_standing.push(pred(Direction::Standing, 100.0));
        let p = Problem::new(vec![row(Direction::Standing, 99.0)]);
        assert_eq!(p.partners(&[with_standing]), vec![Some(100.0)]);
        assert_eq!(p.partners(&[travelling]), vec![Some(102.5)]);
        // A forward row never takes the standing or the backward mode.
        let only_other = vec![
            pred(Direction::Standing, 100.0),
            pred(Direction::Backward, 95.0),
        ];
        let p = Problem::new(vec![row(Direction::Forward, 99.0)]);
        assert_eq!(p.partners(&[only_other]), vec![None]);
    }

    /// An extra labelled standing may take a travelling mode even where a standing mode of its
    /// order exists (here claimed by a labelled row); a forward extra may not take a standing one.
    #[test]
    fn extras_take_either_match() {
        let preds = vec![
            pred(Direction::Standing, 100.0),
            pred(Direction::Forward, 103.0),
        ];
        let p = Problem::with_extras(
            vec![row(Direction::Standing, 100.0)],
            vec![extra(Direction::Standing, 104.0)],
        );
        assert_eq!(p.partners(std::slice::from_ref(&preds)), vec![Some(100.0)]);
        assert_eq!(
            p.extra_partners(std::slice::from_ref(&preds)),
            vec![Some(103.0)]
        );
        let p = Problem::with_extras(Vec::new(), vec![extra(Direction::Forward, 101.0)]);
        let standing_only = vec![pred(Direction::Standing, 100.0)];
        assert_eq!(p.extra_partners(&[standing_only]), vec![None]);
    }
}
