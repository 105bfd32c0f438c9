//! The significance test of a nested extension (χ² with known noise, F with estimated noise)
//! and its held-out gain with a bootstrap interval.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::selection::State;
use super::streams::Stream;
use super::{DiagnoseOptions, rms};
use crate::report::{Candidate, Evidence};
use crate::stats;

/// Paired held-out errors (rows predicted by both models).
pub(super) fn paired(before: &[Option<f64>], after: &[Option<f64>]) -> (Vec<f64>, Vec<f64>) {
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
pub(super) struct Judge<'a> {
    /// Relative 1-σ noise the tests use (never the residuals of the models being compared).
    pub noise: f64,
    /// The noise is known (given, identification uncertainty, or assumed): χ² tests; otherwise
    /// estimated with `noise_dof` degrees of freedom: F tests.
    pub known_noise: bool,
    pub noise_dof: f64,
    /// Residuals (labelled rows and extras).
    pub n: usize,
    pub opts: &'a DiagnoseOptions,
}

impl Judge<'_> {
    /// χ² (known noise) or F (estimated noise, its own degrees of freedom) test of `st` against
    /// `cur`, paired held-out gain with bootstrap interval; significant when p < `alpha` AND
    /// gain ≥ min_gain AND the gain's bootstrap 5 % quantile is above 0. The bootstrap draws
    /// from `bootstrap`.
    pub fn judge(
        &self,
        name: &str,
        cur: &State,
        st: &State,
        alpha: f64,
        round: usize,
        bootstrap: Stream,
    ) -> Candidate {
        let opts = self.opts;
        let boot_seed = bootstrap.seed(opts.seed);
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
