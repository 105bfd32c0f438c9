//! Selection of the causes: greedy forward rounds, a joint fit of pairs when no single cause
//! passes, and the backward re-test of a two-cause model.

use rayon::prelude::*;

use super::DiagnoseOptions;
use super::folds::{Folds, heldout_errors};
use super::significance::Judge;
use super::streams::Stream;
use crate::causes::{Cause, DataSummary};
use crate::fitting::{Budget, FitOut, FreeParam, Problem, fit, fit_profiled};
use crate::model::TireModel;
use crate::report::{Candidate, Evidence, Finding};

/// A fitted model state: full-data fit plus per-fold training fits.
#[derive(Clone)]
pub(super) struct State {
    pub free: Vec<FreeParam>,
    pub full: FitOut,
    /// Held-out relative error of every residual, scheme-major (None: no partner).
    pub heldout: Vec<Option<f64>>,
}

impl State {
    /// The baseline state: each fold by LM from the full-data optimum `full_fit`.
    pub fn baseline(
        free: Vec<FreeParam>,
        full_fit: FitOut,
        full: &Problem,
        folds: &Folds,
        opts: &DiagnoseOptions,
    ) -> State {
        let seed = Stream::Baseline.seed(opts.seed);
        let fold_fits: Vec<FitOut> = folds
            .train
            .par_iter()
            .map(|tr| fit(&full_fit.model, &free, tr, 0, seed, opts.budget))
            .collect();
        let heldout = heldout_errors(folds, &fold_fits, full);
        State {
            free,
            full: full_fit,
            heldout,
        }
    }
}

/// The outcome of the selection.
pub(super) struct Selection {
    /// The final model state (baseline plus the accepted causes).
    pub cur: State,
    /// Catalogue indices of the accepted causes, in order.
    pub accepted: Vec<usize>,
    pub findings: Vec<Finding>,
    /// Every candidate judged, in order.
    pub candidates: Vec<Candidate>,
    /// The next round (rounds used so far).
    pub round: usize,
}

/// What every extended fit of the selection shares.
pub(super) struct Search<'a> {
    pub causes: &'a [Box<dyn Cause>],
    /// Catalogue indices of the causes that apply to the data.
    pub applicable: &'a [usize],
    pub base: &'a TireModel,
    pub data: &'a DataSummary,
    pub full: &'a Problem,
    pub folds: &'a Folds,
    pub opts: &'a DiagnoseOptions,
    pub judge: &'a Judge<'a>,
    /// Bonferroni level of one cause's test: α / (applicable causes).
    pub alpha_each: f64,
}

impl Search<'_> {
    /// Greedy forward selection from `baseline`, then the backward re-test.
    pub fn select(&self, baseline: &State) -> Selection {
        let mut sel = Selection {
            cur: baseline.clone(),
            accepted: Vec::new(),
            findings: Vec::new(),
            candidates: Vec::new(),
            round: 0,
        };
        // Round-0 fits (each cause alone on the baseline): reused by the joint-pair search and the
        // backward re-test of a two-cause model.
        let mut alone: Vec<(usize, State)> = Vec::new();
        while sel.round < self.opts.max_findings.max(1) {
            let todo: Vec<usize> = self
                .applicable
                .iter()
                .copied()
                .filter(|i| !sel.accepted.contains(i))
                .collect();
            if todo.is_empty() {
                break;
            }
            let states = self.extend_each(&sel.cur, &todo, sel.round);
            let (round_cands, best) = self.judge_each(&sel.cur, &todo, &states, sel.round);
            if sel.round == 0 {
                alone = todo.iter().copied().zip(states.iter().cloned()).collect();
            }
            if let Some(k) = best {
                sel.findings
                    .push(finding(self.causes[todo[k]].as_ref(), &round_cands[k]));
                sel.candidates.extend(round_cands);
                sel.accepted.push(todo[k]);
                sel.cur = states.into_iter().nth(k).expect("chosen state");
                sel.round += 1;
                continue;
            }
            // No single cause passes both tests, but two may do so together: two effects that each
            // look like a baseline change (e.g. a pressure curvature and a pre-tension) can only be
            // told apart when both are fitted. Tried among the causes whose in-sample test alone is
            // significant.
            let promising: Vec<usize> = (0..todo.len())
                .filter(|&k| round_cands[k].evidence.p_value < self.alpha_each)
                .collect();
            sel.candidates.extend(round_cands);
            if promising.len() < 2 || sel.round + 2 > self.opts.max_findings {
                break;
            }
            if !self.pair_round(&mut sel, &todo, &states, &promising) {
                break;
            }
        }
        self.backward_retest(&mut sel, &alone);
        sel
    }

    /// Every cause of `todo` (catalogue indices) fitted alone on top of `cur`.
    fn extend_each(&self, cur: &State, todo: &[usize], round: usize) -> Vec<State> {
        todo.par_iter()
            .map(|&cause| {
                self.extend(
                    self.causes[cause].as_ref(),
                    cur,
                    Stream::CauseSearch { round, cause },
                )
            })
            .collect()
    }

    /// The candidates of one round, and the index (into `todo`) of the significant one with the
    /// largest held-out gain.
    fn judge_each(
        &self,
        cur: &State,
        todo: &[usize],
        states: &[State],
        round: usize,
    ) -> (Vec<Candidate>, Option<usize>) {
        let mut best: Option<(usize, f64)> = None;
        let mut cands = Vec::new();
        for (k, &cause) in todo.iter().enumerate() {
            let c = self.judge.judge(
                self.causes[cause].name(),
                cur,
                &states[k],
                self.alpha_each,
                round,
                Stream::CauseBootstrap { cause },
            );
            if c.significant && best.is_none_or(|(_, g)| c.gain > g) {
                best = Some((k, c.gain));
            }
            cands.push(c);
        }
        (cands, best.map(|(k, _)| k))
    }

    /// The pairs of `promising` (indices into `todo`) fitted jointly, as one nested model
    /// (q = q_a + q_b) that must pass the same tests at a Bonferroni level split over the pairs
    /// too, and in which each member must be significant on top of the other (so no passenger
    /// joins a real effect). Accepts the best such pair into `sel`; false when none passes.
    fn pair_round(
        &self,
        sel: &mut Selection,
        todo: &[usize],
        states: &[State],
        promising: &[usize],
    ) -> bool {
        let causes = self.causes;
        let round = sel.round;
        let pairs: Vec<(usize, usize)> = promising
            .iter()
            .enumerate()
            .flat_map(|(i, &a)| promising[i + 1..].iter().map(move |&b| (a, b)))
            .collect();
        let alpha_pair = self.opts.alpha / (self.applicable.len() + pairs.len()).max(1) as f64;
        let joint: Vec<State> = pairs
            .par_iter()
            .map(|&(a, b)| {
                // Both orders (each member's DE on top of the other's fit); the better joint fit.
                let fwd = self.extend(
                    causes[todo[b]].as_ref(),
                    &states[a],
                    Stream::PairSearch {
                        round,
                        cause: todo[b],
                    },
                );
                let rev = self.extend(
                    causes[todo[a]].as_ref(),
                    &states[b],
                    Stream::PairSearch {
                        round,
                        cause: todo[a],
                    },
                );
                if rev.full.rss < fwd.full.rss {
                    // Keep the parameter order of `fwd` (a's, then b's) for reporting.
                    reorder(rev, &states[a].free, &sel.cur.free)
                } else {
                    fwd
                }
            })
            .collect();
        let mut best_pair: Option<(usize, f64, [Candidate; 2])> = None;
        for (j, &(a, b)) in pairs.iter().enumerate() {
            let (na, nb) = (causes[todo[a]].name(), causes[todo[b]].name());
            let pair_name = format!("{na} + {nb} (joint)");
            let both = self.judge.judge(
                &pair_name,
                &sel.cur,
                &joint[j],
                alpha_pair,
                round,
                Stream::PairBootstrap,
            );
            // Marginal of a: the pair against b alone; of b: against a alone.
            let ma = self.judge.judge(
                na,
                &states[b],
                &joint[j],
                self.alpha_each,
                round,
                Stream::PairFirstMarginal,
            );
            let mb = self.judge.judge(
                nb,
                &states[a],
                &joint[j],
                self.alpha_each,
                round,
                Stream::PairSecondMarginal,
            );
            let marg_ok = |m: &Candidate| m.evidence.p_value < self.alpha_each && m.gain > 0.0;
            let ok = both.significant && marg_ok(&ma) && marg_ok(&mb);
            let gain = both.gain;
            sel.candidates.push(Candidate {
                significant: ok,
                ..both
            });
            if ok && best_pair.as_ref().is_none_or(|(_, g, _)| gain > *g) {
                best_pair = Some((j, gain, [ma, mb]));
            }
        }
        let Some((j, _, mut margs)) = best_pair else {
            return false;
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
            sel.findings.push(finding(causes[ci].as_ref(), &margs[m]));
            sel.accepted.push(ci);
        }
        sel.cur = joint.into_iter().nth(j).expect("chosen pair");
        sel.round += 2;
        true
    }

    /// Backward re-test of a two-cause model: the first cause must still be significant on top
    /// of the second (it was chosen when the second was still missing and may have absorbed part
    /// of it). The round-0 fit of the second alone (`alone`) is the reduced model.
    fn backward_retest(&self, sel: &mut Selection, alone: &[(usize, State)]) {
        if sel.accepted.len() != 2 {
            return;
        }
        let causes = self.causes;
        let (first, second) = (sel.accepted[0], sel.accepted[1]);
        let Some((_, without)) = alone.iter().find(|(ci, _)| *ci == second) else {
            return;
        };
        let m = self.judge.judge(
            causes[first].name(),
            without,
            &sel.cur,
            self.alpha_each,
            sel.round,
            Stream::BackwardRetest,
        );
        let keep = m.evidence.p_value < self.alpha_each && m.gain > 0.0;
        sel.candidates.push(Candidate {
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
        let sec = sel
            .candidates
            .iter()
            .find(|c| c.round == 0 && c.effect == causes[second].name())
            .cloned();
        if let (false, Some(c)) = (keep, sec.filter(|c| c.significant)) {
            // The first cause was a stand-in for the second, which is significant on its own:
            // keep the second alone. (If the second alone is not, neither model is reducible and
            // both findings stay.)
            sel.findings.clear();
            sel.findings.push(finding(causes[second].as_ref(), &c));
            sel.accepted.remove(0);
            sel.cur = without.clone();
        }
    }

    /// Extended fit of one cause on top of `cur`: DE on the cause's own parameters (and profile
    /// scan), LM on all; then each training fold by LM from that optimum. Draws from `stream`.
    fn extend(&self, cause: &dyn Cause, cur: &State, stream: Stream) -> State {
        let (base, data, opts) = (self.base, self.data, self.opts);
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
        let seed = stream.seed(opts.seed);
        let mut m = cur.full.model.clone();
        cause.enable(&mut m);
        let full_fit = fit_profiled(&m, &free, self.full, q_de, cause.profile(), seed, budget);
        // Training folds: LM warm-started from the full-data extended optimum (the baseline folds
        // are warm-started from the full-data baseline optimum in the same way).
        let fold_fits: Vec<FitOut> = self
            .folds
            .train
            .par_iter()
            .map(|tr| fit(&full_fit.model, &free, tr, 0, seed, budget))
            .collect();
        let heldout = heldout_errors(self.folds, &fold_fits, self.full);
        State {
            free,
            full: full_fit,
            heldout,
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
