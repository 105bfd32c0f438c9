//! The noise level every test of the diagnosis judges against, and where it comes from.

use super::{DiagnoseOptions, rms};
use crate::stats;
use crate::table::{Direction, Measured, ModalRow, same};

/// The noise level the tests use and where it comes from.
pub(super) struct NoiseChoice {
    /// Relative 1-σ frequency noise.
    pub sigma: f64,
    /// Given, from the identification, or assumed (χ² tests); else estimated (F tests).
    pub known: bool,
    /// Degrees of freedom of an estimated σ² (infinite when known).
    pub dof: f64,
    pub source: String,
    pub roughness: Option<stats::RoughnessNoise>,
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

/// Fewest degrees of freedom of a replicate estimate that is preferred to the others: with 5 the
/// central 95 % of σ̂/σ is 0.41-1.60 (χ²₅); fewer leave the F tests almost without power.
pub const REPLICATE_MIN_DOF: usize = 5;

/// The scatter of replicated rows: σ² = Σ_groups Σ_rows (ln f − mean ln f)² / Σ_groups (k − 1).
#[derive(Clone, Copy, Debug)]
pub(super) struct ReplicateNoise {
    /// Relative 1-σ frequency noise.
    pub sigma: f64,
    /// Σ (k − 1): the χ² degrees of freedom of σ².
    pub dof: usize,
    /// Replicate groups (keys measured more often than they have modes).
    pub groups: usize,
}

/// Modes a key (n, family, direction) has at one operating point: one for n = 0 (a single
/// axisymmetric mode, which no irregularity splits) and for a travelling wave (direction ±1);
/// two for n ≥ 1 with direction 0 (the doublet at rest, or the unresolved forward/backward pair
/// at speed), whose rows are the two members, not replicates.
fn modes_of_key(r: &ModalRow) -> usize {
    if r.n == 0 || r.direction != Direction::Standing {
        1
    } else {
        2
    }
}

/// Replicate scatter of the structural rows: groups of rows with the same (pressure, speed, n,
/// family, direction) that hold more rows than the key has modes ([`modes_of_key`] = 1) are
/// repeated measurements of one mode, and their scatter about the group mean is measurement
/// noise whatever the model: a model error moves every replicate of a group alike. Keys with
/// two modes are left out (their rows may be the members of a split doublet, a physical
/// effect). None when there are no replicates.
pub(super) fn replicate_noise(structural: &[ModalRow]) -> Option<ReplicateNoise> {
    let mut seen = vec![false; structural.len()];
    let (mut ss, mut dof, mut groups) = (0.0, 0usize, 0usize);
    for i in 0..structural.len() {
        if seen[i] {
            continue;
        }
        let r = &structural[i];
        let group: Vec<usize> = (i..structural.len())
            .filter(|&j| {
                let q = &structural[j];
                same(q.pressure_pa, r.pressure_pa)
                    && same(q.speed_mps, r.speed_mps)
                    && (q.n, q.family, q.direction) == (r.n, r.family, r.direction)
            })
            .collect();
        for &j in &group {
            seen[j] = true;
        }
        if modes_of_key(r) != 1 || group.len() < 2 {
            continue;
        }
        let logs: Vec<f64> = group.iter().map(|&j| structural[j].freq_hz.ln()).collect();
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        ss += logs.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
        dof += group.len() - 1;
        groups += 1;
    }
    (dof > 0 && ss.is_finite()).then(|| ReplicateNoise {
        sigma: (ss / dof as f64).sqrt(),
        dof,
        groups,
    })
}

/// The noise level: `--noise` if given; else the scatter of replicated rows
/// ([`replicate_noise`], measurement noise a model error cannot reach, with its degrees of
/// freedom) when it has at least [`REPLICATE_MIN_DOF`]; else the rms of the per-row
/// identification uncertainties when every structural row has one; else the roughness estimate
/// of the baseline residuals ([`stats::roughness_noise`], robust to a smooth model error, with
/// its own degrees of freedom); else `opts.default_noise` (too few modes for an estimate).
/// Never below [`NOISE_FLOOR`] unless given; never the rms of the residuals, which would absorb
/// a model error.
pub(super) fn choose_noise(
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
    let replicates = replicate_noise(structural);
    if let Some(rep) = replicates {
        if rep.dof >= REPLICATE_MIN_DOF {
            if let Some(r) = rough
                && r.sigma > 2.0 * rep.sigma.max(NOISE_FLOOR)
            {
                warnings.push(format!(
                    "the residuals scatter from mode to mode by {} (roughness estimate), more than twice the scatter of the replicated rows {}: a misfit that is not smooth in n",
                    pct(r.sigma),
                    pct(rep.sigma)
                ));
            }
            return NoiseChoice {
                sigma: rep.sigma.max(NOISE_FLOOR),
                known: false,
                dof: rep.dof as f64,
                source: format!(
                    "replicates: scatter of {} repeatedly measured modes ({} dof) {} (floor {})",
                    rep.groups,
                    rep.dof,
                    pct(rep.sigma),
                    pct(NOISE_FLOOR)
                ),
                roughness: rough,
            };
        }
        warnings.push(format!(
            "{} replicated mode(s) give only {} degree(s) of freedom (fewer than {REPLICATE_MIN_DOF}): their scatter {} is not used as the noise",
            rep.groups,
            rep.dof,
            pct(rep.sigma)
        ));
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
