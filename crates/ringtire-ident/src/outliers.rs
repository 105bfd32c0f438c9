//! Gross outliers of a fit (a typing error, a mislabelled peak): rows whose relative frequency
//! residual lies far outside the spread of the others and unlike the same mode at the other
//! operating points. One screening for `ringtire fit` and the diagnosis's baseline, so that both
//! leave out the same rows.

/// Robust z (MAD-scales from the median) above which a residual is far outside the spread.
pub const OUTLIER_Z: f64 = 10.0;

/// Least |residual − median| of an outlier: no plausible frequency noise reaches 5 %.
pub const MIN_DEVIATION: f64 = 0.05;

/// At most one row in this many is left out; more outlying rows are a misfit of the model (or
/// wrong labels or units), kept so that the misfit shows.
pub const MAX_SHARE: usize = 20;

/// A row far outside the spread of the residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outlier {
    /// Index into the screened rows.
    pub index: usize,
    /// Its relative frequency residual.
    pub rel_error: f64,
    /// |residual − median| in MAD-scales.
    pub robust_z: f64,
}

/// Median and MAD-scale (1.4826·MAD, the σ of normal data) of the finite values of `v`; None
/// when there are none.
pub fn median_mad(v: &[f64]) -> Option<(f64, f64)> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let med = s[s.len() / 2];
    let mut dev: Vec<f64> = s.iter().map(|x| (x - med).abs()).collect();
    dev.sort_by(f64::total_cmp);
    Some((med, 1.4826 * dev[dev.len() / 2]))
}

/// Rows whose residual `res[i]` lies more than `z_threshold` MAD-scales from the median AND more
/// than [`MIN_DEVIATION`] from it, and that are isolated: the rows of the same mode key
/// (`keys[i]`, e.g. n, family, direction) deviate by less than a quarter as much in their median
/// (a physical effect, e.g. a soft hub lowering n = 1, moves the mode at every pressure).
pub fn screen<K: PartialEq>(keys: &[K], res: &[f64], z_threshold: f64) -> Vec<Outlier> {
    let Some((med, scale)) = median_mad(res) else {
        return Vec::new();
    };
    let scale = scale.max(1e-9);
    (0..res.len().min(keys.len()))
        .filter_map(|i| {
            let dev = (res[i] - med).abs();
            let z = dev / scale;
            if !(z > z_threshold && dev > MIN_DEVIATION) {
                return None;
            }
            let mut peers: Vec<f64> = (0..res.len().min(keys.len()))
                .filter(|&j| j != i && keys[j] == keys[i])
                .map(|j| (res[j] - med).abs())
                .collect();
            peers.sort_by(f64::total_cmp);
            let isolated = peers.get(peers.len() / 2).is_none_or(|&m| m < 0.25 * dev);
            isolated.then_some(Outlier {
                index: i,
                rel_error: res[i],
                robust_z: z,
            })
        })
        .collect()
}

/// Whether `outliers` of `rows` screened rows are few enough to leave out ([`MAX_SHARE`]).
pub fn few_enough(outliers: usize, rows: usize) -> bool {
    outliers * MAX_SHARE <= rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Residuals of normal-looking noise (a fixed ±0.2 % pattern) over 30 rows of 10 mode keys.
    fn noisy() -> (Vec<u32>, Vec<f64>) {
        let keys: Vec<u32> = (0..30).map(|i| i % 10).collect();
        let res = (0..30)
            .map(|i| 0.002 * ((i * 7 % 5) as f64 - 2.0) / 2.0)
            .collect();
        (keys, res)
    }

    #[test]
    fn median_mad_of_normal_scale() {
        // MAD of {-1, 0, 1} about 0 is 1: the scale is 1.4826.
        assert_eq!(median_mad(&[1.0, -1.0, 0.0]), Some((0.0, 1.4826)));
        assert_eq!(median_mad(&[f64::NAN]), None);
    }

    #[test]
    fn one_typo_is_found_and_nothing_else() {
        let (keys, mut res) = noisy();
        assert!(
            screen(&keys, &res, OUTLIER_Z).is_empty(),
            "noise is no outlier"
        );
        res[13] = 0.25; // a 25 % typo
        let o = screen(&keys, &res, OUTLIER_Z);
        assert_eq!(o.len(), 1);
        assert_eq!(o[0].index, 13);
        assert!(o[0].robust_z > OUTLIER_Z);
        assert!(few_enough(o.len(), res.len()));
    }

    #[test]
    fn a_mode_off_at_every_operating_point_is_physics_not_an_outlier() {
        let (keys, mut res) = noisy();
        // key 3 sits at rows 3, 13, 23: all 20 % low (a soft hub on n = 1, say)
        for i in [3, 13, 23] {
            res[i] = -0.2;
        }
        assert!(screen(&keys, &res, OUTLIER_Z).is_empty());
    }

    #[test]
    fn a_deviation_below_five_percent_is_never_an_outlier() {
        // exact data: MAD ~ 0, a 4 % row is z huge but within what a label cannot explain
        let keys: Vec<u32> = (0..30).collect();
        let mut res = vec![0.0; 30];
        res[5] = 0.04;
        assert!(screen(&keys, &res, OUTLIER_Z).is_empty());
        res[5] = 0.06;
        assert_eq!(screen(&keys, &res, OUTLIER_Z).len(), 1);
    }
}
