//! Named random streams. Every seeded draw of the diagnosis (DE searches, bootstraps), of the
//! fit's restarts and of the hidden-effect generator takes its seed from [`Stream::seed`]: the
//! run's base seed (`DiagnoseOptions::seed`, or a generated case's seed), the stream and its
//! index. A stream is reproducible on its own: adding a cause to the catalogue or a round to the
//! selection leaves the seeds of the others unchanged.
//!
//! The derivations below are part of the output: a different one changes the reports (the DE
//! searches and bootstraps draw differently), so they are fixed. The search salts of one round
//! lie in `1..=causes` and `PAIR_OFFSET..PAIR_OFFSET + causes`, rounds [`ROUND_STRIDE`] apart, so
//! two searches never share a salt for catalogues of fewer than [`PAIR_OFFSET`] − 1 causes; the
//! constant-xor bootstrap streams differ from the base seed by at least 95, far from the
//! additive ones (base + cause index).

/// Salt distance between two selection rounds of the DE-search streams (a prime above the
/// largest salt of one round).
pub const ROUND_STRIDE: u64 = 97;
/// Salt offset of a joint pair's searches within a round, above every single-cause salt.
pub const PAIR_OFFSET: u64 = 50;
/// Odd multiplier spreading a search salt over all 64 bits before the xor with the base seed
/// (2⁶⁴ divided by the golden ratio, rounded to odd), so nearby salts give unrelated seeds.
const SALT_SPREAD: u64 = 0x9E37_79B9_7F4A_7C15;
/// Odd multiplier (a full-period 64-bit LCG multiplier) and increment of a generated case's
/// stream, so consecutive case seeds give unrelated ChaCha streams.
const CASE_SPREAD: u64 = 0x2545_F491_4F6C_DD1D;
const CASE_INCREMENT: u64 = 17;
/// Seed distance between the restart passes of one fit (a prime: pass seeds never coincide with
/// the small additive offsets of the bootstrap streams for fewer than 7919 causes).
const PASS_STRIDE: u64 = 7919;

/// A random stream; `cause` is a catalogue index (`causes::catalogue()`), `round` a forward
/// selection round (0 = causes alone on the baseline).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// LM fits of the baseline (full data and training folds): the base seed itself. LM draws
    /// nothing, so sharing this seed with cause 0's bootstrap correlates nothing.
    Baseline,
    /// DE search of `cause` added alone to the current model in `round`, and its fold refits.
    CauseSearch { round: usize, cause: usize },
    /// DE search of `cause` added on top of the other member of a joint pair in `round`.
    PairSearch { round: usize, cause: usize },
    /// Bootstrap of the held-out gain of `cause` against the current model (every round).
    CauseBootstrap { cause: usize },
    /// Bootstrap of a joint pair's gain against the current model.
    PairBootstrap,
    /// Bootstrap of the first member's marginal gain in a joint pair (the pair against the
    /// second member alone).
    PairFirstMarginal,
    /// Bootstrap of the second member's marginal gain (the pair against the first alone).
    PairSecondMarginal,
    /// Bootstrap of the backward re-test of a two-cause model.
    BackwardRetest,
    /// Restart pass `pass` of one fit (`fitting::fit_profiled`), from that fit's seed.
    FitPass { pass: usize },
    /// The hidden-effect generator's draws (`synth::generate_with`), from the case seed.
    SynthCase,
}

impl Stream {
    /// The stream's seed for base seed `base`.
    pub fn seed(self, base: u64) -> u64 {
        let search = |salt: u64| base ^ salt.wrapping_mul(SALT_SPREAD);
        match self {
            Stream::Baseline => base,
            Stream::CauseSearch { round, cause } => {
                search(round as u64 * ROUND_STRIDE + cause as u64 + 1)
            }
            Stream::PairSearch { round, cause } => {
                search(round as u64 * ROUND_STRIDE + PAIR_OFFSET + cause as u64)
            }
            Stream::CauseBootstrap { cause } => base.wrapping_add(cause as u64),
            Stream::PairBootstrap => base ^ 0x5a5a,
            Stream::PairFirstMarginal => base ^ 0xa1,
            Stream::PairSecondMarginal => base ^ 0xb2,
            Stream::BackwardRetest => base ^ 0xbac,
            Stream::FitPass { pass } => base.wrapping_add(pass as u64 * PASS_STRIDE),
            Stream::SynthCase => base.wrapping_mul(CASE_SPREAD).wrapping_add(CASE_INCREMENT),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streams of one diagnosis run (every round and cause the selection can reach, every
    /// bootstrap) have pairwise distinct seeds, for several base seeds: two draws that share a
    /// seed would be correlated, e.g. a cause's DE search and another's.
    #[test]
    fn streams_of_one_run_are_distinct() {
        let causes = crate::causes::catalogue().len();
        assert!((causes as u64) < PAIR_OFFSET - 1);
        for base in [0u64, 1, 7, 0x5a5a, u64::MAX] {
            // (`Baseline` is left out: it draws nothing, see its doc.)
            let mut seeds: Vec<(u64, Stream)> = vec![
                Stream::PairBootstrap,
                Stream::PairFirstMarginal,
                Stream::PairSecondMarginal,
                Stream::BackwardRetest,
            ]
            .into_iter()
            .chain((0..causes).map(|cause| Stream::CauseBootstrap { cause }))
            .chain((0..4).flat_map(|round| {
                (0..causes).flat_map(move |cause| {
                    [
                        Stream::CauseSearch { round, cause },
                        Stream::PairSearch { round, cause },
                    ]
                })
            }))
            .map(|s| (s.seed(base), s))
            .collect();
            seeds.sort_by_key(|&(x, _)| x);
            for w in seeds.windows(2) {
                assert_ne!(w[0].0, w[1].0, "{:?} and {:?} share a seed", w[0].1, w[1].1);
            }
        }
    }
}
