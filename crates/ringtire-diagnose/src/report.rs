//! The diagnosis report: `report.json` (contract keys: `verdict`, `baseline.rms_rel_error`,
//! `baseline.max_rel_error`, `findings[]` with `effect`, `parameters`, `heldout_rms_rel_error_before`,
//! `heldout_rms_rel_error_after`, `gain`, `evidence`), `report.md`, plots and `extended_params.toml`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::error::DiagnoseError;
use crate::model::{ModelKind, TireModel};
use crate::table::{Direction, Family, Measured, ModalRow, row_name};

/// Goodness of fit of a model, or the residual-trend test, against the noise.
#[derive(Clone, Debug, Serialize)]
pub struct Gof {
    pub test: String,
    pub statistic: f64,
    pub dof1: f64,
    /// NaN (null in JSON) for a χ² test.
    pub dof2: f64,
    pub p_value: f64,
    /// rms residual per degree of freedom (trend: rms of the fitted trend) over the noise σ.
    pub rms_over_noise: f64,
    /// The model misses the data beyond the noise (significant and not negligible).
    pub misfit: bool,
    pub text: String,
}

/// Is the misfit explained? Baseline and final (extended) model against the noise.
#[derive(Clone, Debug, Serialize)]
pub struct GoodnessOfFit {
    pub baseline: Gof,
    pub baseline_trend: Gof,
    pub extended: Gof,
    pub extended_trend: Gof,
}

/// One extra measured mode (family 0, or n/family not assigned) and its partners.
#[derive(Clone, Debug, Serialize)]
pub struct ExtraComparison {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    /// null: not assigned in the table.
    pub n: Option<usize>,
    pub family: Option<Family>,
    pub direction: Direction,
    pub freq_measured_hz: f64,
    /// Matched predicted mode of the baseline / of the final model (null: none free within the window).
    pub freq_baseline_hz: Option<f64>,
    pub freq_extended_hz: Option<f64>,
}

/// The extra measured modes: how many the models explain.
#[derive(Clone, Debug, Serialize)]
pub struct ExtraModes {
    /// Extra modes in the data.
    pub given: usize,
    pub matched_by_baseline: usize,
    pub matched_by_extended: usize,
    pub unexplained_by_baseline: usize,
    /// Left without a partner by the final model.
    pub unexplained: usize,
    /// Labelled structural rows (family 1 or 2, listed in `baseline.modes` with a null
    /// prediction) for which the baseline / the final model has no mode: measured modes left
    /// unexplained as well, counted here so that the counts and the verdict agree.
    pub labelled_without_partner_baseline: usize,
    pub labelled_without_partner: usize,
    /// Matching window (relative frequency distance).
    pub window_rel: f64,
    pub modes: Vec<ExtraComparison>,
}

/// A measured row left out of the diagnosis as an outlier.
#[derive(Clone, Debug, Serialize)]
pub struct OutlierRow {
    /// Index into the measured (labelled) rows.
    pub measured_row: usize,
    pub row: ModalRow,
    /// Its relative residual under the first baseline fit.
    pub rel_error: f64,
    /// |residual − median| / (1.4826·MAD).
    pub robust_z: f64,
}

/// Measured vs predicted, one row per measured structural mode.
#[derive(Clone, Debug, Serialize)]
pub struct ModeComparison {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    pub n: usize,
    pub family: Family,
    pub direction: Direction,
    pub freq_measured_hz: f64,
    pub freq_predicted_hz: Option<f64>,
    /// (predicted − measured)/measured.
    pub rel_error: Option<f64>,
    pub damping_measured: f64,
    /// Rayleigh damping fitted to the measured damping ratios, at the predicted frequency.
    pub damping_predicted: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Baseline {
    /// In-sample rms relative frequency error of the fitted baseline.
    pub rms_rel_error: f64,
    pub max_rel_error: f64,
    pub heldout_rms_rel_error: f64,
    pub fitted_parameters: BTreeMap<String, f64>,
    pub modes: Vec<ModeComparison>,
    pub unmatched_measured: Vec<ModalRow>,
    pub predicted_without_partner: Vec<ModalRow>,
}

/// Why a finding was accepted (or a candidate rejected).
#[derive(Clone, Debug, Serialize)]
pub struct Evidence {
    pub test: String,
    pub statistic: f64,
    pub dof1: f64,
    /// NaN (null in JSON) for the χ² test.
    pub dof2: f64,
    pub p_value: f64,
    pub alpha: f64,
    pub gain_threshold: f64,
    /// Bootstrap 5 % and 95 % quantiles of the held-out gain.
    pub gain_ci90: [f64; 2],
    pub rss_before: f64,
    pub rss_after: f64,
    pub text: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Finding {
    pub effect: String,
    pub description: String,
    pub parameters: BTreeMap<String, f64>,
    pub heldout_rms_rel_error_before: f64,
    pub heldout_rms_rel_error_after: f64,
    pub gain: f64,
    /// Bootstrap standard deviation of the gain (resampling held-out modes, seeded).
    pub gain_std: f64,
    pub evidence: Evidence,
}

/// Every candidate tried, in every greedy round.
#[derive(Clone, Debug, Serialize)]
pub struct Candidate {
    pub round: usize,
    pub effect: String,
    pub parameters: Vec<(String, f64)>,
    pub heldout_rms_rel_error_before: f64,
    pub heldout_rms_rel_error_after: f64,
    pub gain: f64,
    pub gain_std: f64,
    pub significant: bool,
    pub evidence: Evidence,
}

#[derive(Clone, Debug, Serialize)]
pub struct NoiseInfo {
    /// Relative 1-σ frequency noise used by the tests.
    pub rel_sigma: f64,
    pub source: String,
    pub rows: usize,
    pub baseline_parameters: usize,
    /// σ is known (given, identification uncertainty, assumed): χ² tests; else F tests.
    pub known: bool,
    /// Degrees of freedom of an estimated σ² (null when known).
    pub dof: f64,
    /// The roughness estimate of the baseline residuals, when there are enough modes for it.
    pub roughness_rel_sigma: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Extended {
    pub effects: Vec<String>,
    /// Held-out rms of the baseline and of the final extended model (same rows).
    pub heldout_rms_rel_error_before: f64,
    pub heldout_rms_rel_error_after: f64,
    pub in_sample_rms_rel_error: f64,
    pub modes: Vec<ModeComparison>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Name of the first (strongest) finding when the extended model explains the data; "none"
    /// when the baseline is within the noise; "unexplained" when the baseline misses the data
    /// beyond the noise and no cause of the catalogue explains it.
    pub verdict: String,
    /// Why the verdict is not clean: misfit left, outliers left out, noise assumptions.
    pub warnings: Vec<String>,
    pub model: String,
    pub tire: String,
    pub noise: NoiseInfo,
    pub heldout_scheme: String,
    pub baseline: Baseline,
    pub goodness_of_fit: GoodnessOfFit,
    pub extra_modes: ExtraModes,
    pub outliers: Vec<OutlierRow>,
    /// Ranked in greedy forward-selection order: each was the largest significant held-out gain
    /// of its round, on top of the findings before it.
    pub findings: Vec<Finding>,
    pub candidates: Vec<Candidate>,
    pub extended: Extended,
    /// For FRF input: measured point FRFs against the baseline and the extended model.
    pub frf: Option<crate::frf::FrfComparison>,
    #[serde(skip)]
    pub extended_model: TireModel,
    #[serde(skip)]
    pub baseline_model: TireModel,
    #[serde(skip)]
    pub measured: Measured,
}

fn io(path: &Path, e: impl std::fmt::Display) -> DiagnoseError {
    DiagnoseError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

impl Report {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Writes DIR/report.json, DIR/report.md, DIR/extended_params.toml and the plots
    /// (DIR/freq_vs_n.{png,svg}, DIR/error_vs_pressure.{png,svg}, DIR/frf_overlay.{png,svg} for FRF input).
    pub fn write(&self, dir: &Path) -> Result<Vec<std::path::PathBuf>, DiagnoseError> {
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let mut files = Vec::new();
        let mut put = |name: &str, text: String| -> Result<(), DiagnoseError> {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| io(&p, e))?;
            files.push(p);
            Ok(())
        };
        put("report.json", self.to_json())?;
        put("report.md", self.to_markdown())?;
        // The core's parameter file (loadable by `ringtire::TireParams::from_toml_file` and the FMU)
        // when the model maps onto it (ring baseline); this crate's own by-symbol file always.
        match self.extended_model.to_core_toml() {
            Ok(t) => put("extended_params.toml", t)?,
            Err(e) => put(
                "extended_params.toml",
                format!(
                    "# not convertible to ringtire::TireParams: {e}\n{}",
                    self.extended_model.to_toml_string()
                ),
            )?,
        }
        put(
            "extended_params.diagnose.toml",
            self.extended_model.to_toml_string(),
        )?;
        files.extend(crate::plots::write_plots(self, dir)?);
        Ok(files)
    }

    /// The report as Markdown (`report.md`), section by section.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        self.md_verdict(&mut s);
        self.md_baseline(&mut s);
        self.md_extras_and_outliers(&mut s);
        self.md_findings(&mut s);
        self.md_candidates(&mut s);
        self.md_extended(&mut s);
        s
    }

    /// Title, verdict and warnings.
    fn md_verdict(&self, s: &mut String) {
        s.push_str(&format!(
            "# Diagnosis of {} ({} baseline)\n\n",
            self.tire, self.model
        ));
        s.push_str(&format!("**Verdict: `{}`**\n\n", self.verdict));
        if self.verdict == "unexplained" {
            s.push_str("The baseline misses the data beyond the noise and no cause of the catalogue explains the misfit: the data need physics (or a check) this tool does not have.\n\n");
        }
        if !self.warnings.is_empty() {
            s.push_str("Warnings:\n\n");
            for w in &self.warnings {
                s.push_str(&format!("- {w}\n"));
            }
            s.push('\n');
        }
    }

    /// What the baseline gets wrong: its errors, its largest ones, and the tests against the
    /// noise.
    fn md_baseline(&self, s: &mut String) {
        s.push_str("## What the baseline gets wrong\n\n");
        s.push_str(&format!(
            "The fitted {} model misses the measured frequencies by {} rms (worst {}) in-sample and {} on held-out data ({}). The noise level is {} ({}).\n\n",
            self.model,
            pct(self.baseline.rms_rel_error),
            pct(self.baseline.max_rel_error),
            pct(self.baseline.heldout_rms_rel_error),
            self.heldout_scheme,
            pct(self.noise.rel_sigma),
            self.noise.source
        ));
        let mut worst: Vec<&ModeComparison> = self
            .baseline
            .modes
            .iter()
            .filter(|m| m.rel_error.is_some())
            .collect();
        worst.sort_by(|a, b| {
            b.rel_error
                .unwrap_or(0.0)
                .abs()
                .total_cmp(&a.rel_error.unwrap_or(0.0).abs())
        });
        s.push_str("Largest errors:\n\n| p [MPa] | n | family | dir | measured [Hz] | predicted [Hz] | error |\n|---|---|---|---|---|---|---|\n");
        for m in worst.iter().take(8) {
            s.push_str(&format!(
                "| {:.2} | {} | {} | {} | {:.2} | {:.2} | {:+.2} % |\n",
                m.pressure_pa / 1e6,
                m.n,
                m.family,
                m.direction,
                m.freq_measured_hz,
                m.freq_predicted_hz.unwrap_or(f64::NAN),
                100.0 * m.rel_error.unwrap_or(f64::NAN)
            ));
        }
        s.push_str(&format!(
            "\nUnmatched measured modes: {}. Predicted modes without a measured partner: {}.\n\n",
            self.baseline.unmatched_measured.len(),
            self.baseline.predicted_without_partner.len()
        ));
        let g = &self.goodness_of_fit;
        s.push_str(&format!(
            "Against the noise: baseline {}; {}. Final model {}; {}.\n\n",
            g.baseline.text, g.baseline_trend.text, g.extended.text, g.extended_trend.text
        ));
    }

    /// The extra measured modes and the rows left out as outliers.
    fn md_extras_and_outliers(&self, s: &mut String) {
        let x = &self.extra_modes;
        if x.given > 0 {
            s.push_str(&format!(
                "Extra measured modes (family 0 or not assigned in the table): {}; matched (within {:.0} %) by the baseline {}, by the final model {}; unexplained {}.\n\n",
                x.given,
                100.0 * x.window_rel,
                x.matched_by_baseline,
                x.matched_by_extended,
                x.unexplained
            ));
            s.push_str("| p [MPa] | n | family | measured [Hz] | baseline [Hz] | final [Hz] |\n|---|---|---|---|---|---|\n");
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |f| format!("{f:.2}"));
            for m in &x.modes {
                s.push_str(&format!(
                    "| {:.2} | {} | {} | {:.2} | {} | {} |\n",
                    m.pressure_pa / 1e6,
                    m.n.map_or("".to_string(), |n| n.to_string()),
                    m.family.map_or("".to_string(), |f| f.to_string()),
                    m.freq_measured_hz,
                    opt(m.freq_baseline_hz),
                    opt(m.freq_extended_hz)
                ));
            }
            s.push('\n');
        }
        if !self.outliers.is_empty() {
            s.push_str(&format!(
                "Rows left out as outliers: {}.\n\n",
                self.outliers
                    .iter()
                    .map(|o| format!(
                        "{} ({} Hz)",
                        row_name(o.row.source.as_ref(), "measured row", o.measured_row),
                        o.row.freq_hz
                    ))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }

    /// The named causes with their evidence and parameters.
    fn md_findings(&self, s: &mut String) {
        s.push_str("## Named causes\n\n");
        if self.findings.is_empty() {
            if self.verdict == "none" {
                s.push_str("No candidate beats the noise, and the baseline is within the noise (goodness of fit and residual trends above): the baseline model is adequate for this data.\n\n");
            } else {
                s.push_str("No candidate passes the significance and held-out tests, yet the baseline is not within the noise (see the warnings): the misfit is unexplained.\n\n");
            }
        }
        for (i, f) in self.findings.iter().enumerate() {
            s.push_str(&format!(
                "### {}. `{}`\n\n{}.\n\n",
                i + 1,
                f.effect,
                f.description
            ));
            s.push_str(&format!("Evidence: {}.\n\n", f.evidence.text));
            s.push_str("Fitted extension parameters:\n\n");
            for (k, v) in &f.parameters {
                s.push_str(&format!("- `{k}` = {v:.6e}\n"));
            }
            s.push_str(&format!(
                "\nHeld-out rms error {} → {}: gain {:.2} ± {:.2} (bootstrap).\n\n",
                pct(f.heldout_rms_rel_error_before),
                pct(f.heldout_rms_rel_error_after),
                f.gain,
                f.gain_std
            ));
        }
    }

    /// Every candidate of every round.
    fn md_candidates(&self, s: &mut String) {
        s.push_str("## All candidates\n\n| round | effect | held-out before | after | gain | p | significant |\n|---|---|---|---|---|---|---|\n");
        for c in &self.candidates {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {:.2} | {:.1e} | {} |\n",
                c.round + 1,
                c.effect,
                pct(c.heldout_rms_rel_error_before),
                pct(c.heldout_rms_rel_error_after),
                c.gain,
                c.evidence.p_value,
                if c.significant { "yes" } else { "no" }
            ));
        }
    }

    /// The extended model and the FRF comparison.
    fn md_extended(&self, s: &mut String) {
        s.push_str(&format!(
            "\n## Extended model\n\nEffects added: {}. Held-out rms error {} (baseline) → {} (extended). Parameters: `extended_params.toml`. Plots: `freq_vs_n.svg`, `error_vs_pressure.svg`{}.\n",
            if self.extended.effects.is_empty() { "none".to_string() } else { self.extended.effects.join(", ") },
            pct(self.extended.heldout_rms_rel_error_before),
            pct(self.extended.heldout_rms_rel_error_after),
            if self.measured.frfs.is_empty() { "" } else { ", `frf_overlay.svg`" }
        ));
        if let Some(f) = &self.frf {
            s.push_str(&format!(
                "\n## FRF\n\nMeasured point FRFs against the models ({} lines, damping ratio {:.3}): rms log10 amplitude error {:.3} (baseline) → {:.3} (extended). Overlay: `frf_overlay.svg`.\n",
                f.lines, f.damping_ratio, f.baseline_rms_log10_error, f.extended_rms_log10_error
            ));
        }
    }
}

/// A relative value in percent with two decimals; `n/a` when there is none (e.g. the rms of no
/// matched row).
fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.2} %", 100.0 * x)
    } else {
        "n/a".into()
    }
}

impl TireModel {
    /// TOML with every parameter in use, by symbol (`[parameters]`) plus `model` and `name`.
    pub fn to_toml_string(&self) -> String {
        let mut s = String::from(
            "# ringtire parameters by TireParams symbol (SI units); written by ringtire-diagnose\n",
        );
        s.push_str(&format!(
            "name = {:?}\nmodel = \"{}\"\nharmonics = {}\n\n[parameters]\n",
            self.name,
            match self.kind {
                ModelKind::Ring => "ring",
                ModelKind::Beam => "beam",
            },
            self.harmonics
        ));
        for (k, v) in self.symbol_map() {
            s.push_str(&format!("{k} = {v:e}\n"));
        }
        s
    }

    /// Reads [`TireModel::to_toml_string`] output on top of `self` (unknown keys are errors).
    pub fn from_toml_str(text: &str, defaults: &TireModel) -> Result<TireModel, DiagnoseError> {
        let v: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| DiagnoseError::Parse {
                file: "parameter TOML".into(),
                line: 0,
                reason: e.to_string(),
            })?;
        let mut m = defaults.clone();
        for (k, val) in &v {
            match (k.as_str(), val) {
                ("name", toml::Value::String(s)) => m.name = s.clone(),
                ("model", toml::Value::String(s)) => {
                    m.kind = match s.as_str() {
                        "ring" => ModelKind::Ring,
                        "beam" => ModelKind::Beam,
                        _ => {
                            return Err(DiagnoseError::Param {
                                symbol: "model".into(),
                                reason: format!("'{s}' is not ring|beam"),
                            });
                        }
                    }
                }
                ("harmonics", toml::Value::Integer(h)) if *h >= 1 && *h <= 64 => {
                    m.harmonics = *h as usize
                }
                ("parameters", toml::Value::Table(t)) => {
                    for (sym, x) in t {
                        let x = x
                            .as_float()
                            .or_else(|| x.as_integer().map(|i| i as f64))
                            .ok_or_else(|| DiagnoseError::Param {
                                symbol: sym.clone(),
                                reason: "value must be a number".into(),
                            })?;
                        m.set_symbol(sym, x)?;
                    }
                }
                _ => {
                    return Err(DiagnoseError::Param {
                        symbol: k.clone(),
                        reason: "unknown or ill-typed key".into(),
                    });
                }
            }
        }
        Ok(m)
    }
}
