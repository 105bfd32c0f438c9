//! The noise level every test of the diagnosis judges against, and where it comes from.

use super::{DiagnoseOptions, rms};
use crate::stats;
use crate::table::{Measured, ModalRow};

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

/// The noise level: `--noise` if given; else the rms of the per-row identification
/// uncertainties when every structural row has one; else the roughness estimate of the
/// baseline residuals ([`stats::roughness_noise`], robust to a smooth model error, with its own
/// degrees of freedom); else `opts.default_noise` (too few modes for an estimate). Never below
/// [`NOISE_FLOOR`] unless given; never the rms of the residuals, which would absorb a model error.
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
