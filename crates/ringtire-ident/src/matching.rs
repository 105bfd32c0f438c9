//! Pairing measured modal-table rows with predicted modes.
//!
//! A measured row and a predicted mode are compatible when every label the row carries agrees:
//! the same n (if the row has one), the same family (if the row has one), and the same
//! direction — a measured direction 0 means "standing or not resolved" and is compatible with
//! any predicted direction (e.g. the degenerate n = 1 pair of a spinning tire in the fixed
//! frame, which has no split, MODEL.md §7.3).
//! Among compatible pairs the assignment is one-to-one and greedy by the smallest relative
//! frequency error |f_pred − f_meas|/f_meas, so each measured row gets the nearest free
//! prediction. The predicted modes are for one operating point: the caller selects the rows of
//! that pressure and speed (the fit does this per operating point).

use ringtire::modal::{Mode, ModeKey};
use ringtire::modal_table::{Direction, Family, ModalRow};

/// One measured row paired with one predicted mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchedPair {
    /// Index into the measured rows.
    pub measured: usize,
    /// Index into the predicted modes.
    pub predicted: usize,
    /// (f_pred − f_meas)/f_meas.
    pub rel_error: f64,
}

/// Result of [`match_modes`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatchResult {
    /// Pairs sorted by measured index.
    pub pairs: Vec<MatchedPair>,
    /// Measured rows without a compatible prediction.
    pub unmatched_measured: Vec<usize>,
    /// Predicted modes not paired with any row.
    pub unmatched_predicted: Vec<usize>,
}

/// What the matcher needs from a prediction.
pub trait PredictedMode {
    fn n(&self) -> usize;
    fn family(&self) -> Family;
    fn direction(&self) -> Direction;
    fn freq_hz(&self) -> f64;
}

impl PredictedMode for Mode {
    fn n(&self) -> usize {
        self.n
    }
    fn family(&self) -> Family {
        self.family
    }
    fn direction(&self) -> Direction {
        self.direction
    }
    fn freq_hz(&self) -> f64 {
        self.freq_hz
    }
}

impl PredictedMode for ModeKey {
    fn n(&self) -> usize {
        self.n
    }
    fn family(&self) -> Family {
        self.family
    }
    fn direction(&self) -> Direction {
        self.direction
    }
    fn freq_hz(&self) -> f64 {
        self.freq_hz
    }
}

fn compatible<P: PredictedMode>(row: &ModalRow, p: &P) -> bool {
    row.n.is_none_or(|n| n as usize == p.n())
        && row.family.is_none_or(|f| f == p.family())
        && (row.direction == Direction::Standing || row.direction == p.direction())
}

/// Pairs measured rows with predicted modes (see the module docs).
pub fn match_modes(measured: &[ModalRow], predicted: &[Mode]) -> MatchResult {
    match_generic(measured, predicted)
}

/// [`match_modes`] for the fitters' frequency-only fast path.
pub fn match_keys(measured: &[ModalRow], predicted: &[ModeKey]) -> MatchResult {
    match_generic(measured, predicted)
}

/// [`match_modes`] for any prediction type.
pub fn match_generic<P: PredictedMode>(measured: &[ModalRow], predicted: &[P]) -> MatchResult {
    let mut cand: Vec<(f64, usize, usize)> = Vec::new();
    for (i, row) in measured.iter().enumerate() {
        if !(row.freq_hz > 0.0) || !row.freq_hz.is_finite() {
            continue;
        }
        for (j, p) in predicted.iter().enumerate() {
            if compatible(row, p) && p.freq_hz().is_finite() {
                cand.push(((p.freq_hz() - row.freq_hz).abs() / row.freq_hz, i, j));
            }
        }
    }
    cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut used_m = vec![false; measured.len()];
    let mut used_p = vec![false; predicted.len()];
    let mut pairs = Vec::new();
    for (_, i, j) in cand {
        if !used_m[i] && !used_p[j] {
            used_m[i] = true;
            used_p[j] = true;
            let rel = (predicted[j].freq_hz() - measured[i].freq_hz) / measured[i].freq_hz;
            pairs.push(MatchedPair {
                measured: i,
                predicted: j,
                rel_error: rel,
            });
        }
    }
    pairs.sort_by_key(|p| p.measured);
    MatchResult {
        pairs,
        unmatched_measured: (0..measured.len()).filter(|&i| !used_m[i]).collect(),
        unmatched_predicted: (0..predicted.len()).filter(|&j| !used_p[j]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(n: Option<u32>, family: Option<u8>, f: f64) -> ModalRow {
        ModalRow {
            pressure_pa: 8e5,
            speed_mps: 0.0,
            n,
            family: family.and_then(Family::from_code),
            direction: Direction::Standing,
            freq_hz: f,
            damping_ratio: None,
        }
    }
    fn key(n: usize, family: Family, f: f64) -> ModeKey {
        ModeKey {
            n,
            family,
            direction: Direction::Standing,
            freq_hz: f,
        }
    }

    #[test]
    fn labels_then_nearest_frequency_one_to_one() {
        let pred = [
            key(1, Family::InPhase, 54.6),
            key(1, Family::AntiPhase, 170.6),
            key(2, Family::InPhase, 64.0),
            key(2, Family::AntiPhase, 180.0),
        ];
        let meas = [
            row(Some(2), Some(1), 65.0),  // -> 2
            row(Some(1), None, 168.0),    // n known, family unknown: nearest of n = 1 -> 1
            row(None, None, 55.0),        // no labels: nearest free -> 0
            row(Some(5), Some(1), 110.0), // nothing compatible
        ];
        let m = match_keys(&meas, &pred);
        let got: Vec<(usize, usize)> = m.pairs.iter().map(|p| (p.measured, p.predicted)).collect();
        assert_eq!(got, vec![(0, 2), (1, 1), (2, 0)]);
        assert_eq!(m.unmatched_measured, vec![3]);
        assert_eq!(m.unmatched_predicted, vec![3]);
        assert!((m.pairs[0].rel_error - (64.0 - 65.0) / 65.0).abs() < 1e-15);
    }
}
