//! Parameter identification against a modal table (the paper's Sections 5 and 6.2).
//!
//! Free parameters are addressed by `TireParams` symbols (extension symbols included). The
//! optimisers work on transformed coordinates x = log10(value) (log-scale parameters) or
//! x = value, inside the box of the bounds.
//!
//! Residuals (one per measured row, all operating points of the table): r_i = w_f
//! (f_pred − f_meas)/f_meas, the paper's relative frequency error, plus, when
//! `damping_weight > 0` and the row has a damping ratio, w_ζ (ζ_pred − ζ_meas)/ζ_meas. A row
//! without a compatible predicted mode gets the residual `UNMATCHED_PENALTY` (100 % error).
//! Objective = mean of r_i² (for the GA and DE); LM minimises ½|r|² (same minimiser).
//!
//! Methods: [`Method::Ga`] (the paper's GA, population 20, 1000 generations, gap 0.9,
//! crossover 0.7, mutation 0.1) and [`Method::DeLm`] (differential evolution, then
//! Levenberg-Marquardt polish on the residual vector).
//!
//! Before anything is fitted, the table is checked (`ModalTable::check_plausible` with
//! [`FitConfig::limits`], n capped at the model's N), the free symbols must be distinct and the
//! table must have at least one row more than there are free parameters (s² below needs m > p).
//!
//! Uncertainty: with J the Jacobian of r in x at the optimum and s² = |r|²/(m − p), the
//! covariance of x is s² (JᵀJ)⁺ (SVD pseudo-inverse); σ_value = |dvalue/dx| σ_x.
//! Correlations from the same covariance. A parameter is *unidentifiable* when it has a weight
//! above 0.3 in a right singular vector of the column-scaled J whose singular value is below 1e-6
//! of the largest, or when |correlation| > 0.999 with another parameter (e.g. R_s and E_sI_s
//! enter Eq. 39 only as E_sI_s/R_s⁴, MODEL.md §8).

use crate::matching::match_keys;
use crate::optim::{
    Bounds, DeOptions, GaOptions, LmOptions, differential_evolution, genetic_algorithm,
    levenberg_marquardt,
};
use nalgebra::DMatrix;
use ringtire::beam::BeamParams;
use ringtire::error::TableError;
use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{ModeKey, modes, structural_frequencies};
use ringtire::modal_table::{Limits, MAX_HARMONICS, ModalRow, ModalTable};
use ringtire::params::{OperatingPoint, TireParams};
use ringtire::{Direction, Family};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};
use thiserror::Error;

/// Residual of a measured row the model cannot pair (a relative error of 100 %).
pub const UNMATCHED_PENALTY: f64 = 1.0;

/// Iteration cap of the Jacobian's SVD (a p-column matrix needs a few sweeps per value).
const SVD_MAX_ITERATIONS: usize = 10_000;

/// Table 1's unknowns (the default free parameters).
pub const TABLE1_UNKNOWNS: [&str; 6] = ["k_sr1", "k_sr2", "k_st1", "k_st2", "EI", "EsIs"];

/// One free parameter of a fit, addressed by its symbol, with bounds: the type of this crate's
/// fit and of the diagnosis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeParam {
    /// `TireParams` symbol, e.g. `"k_sr1"`.
    pub symbol: String,
    /// Lower bound (SI units of the symbol).
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Optimise log10(value) (bounds must then be > 0).
    pub log_scale: bool,
}

impl FreeParam {
    /// Log-scale bounds one decade wide centred (geometrically) on the value in `base`:
    /// [v/√10, v·√10].
    pub fn decade_around(base: &TireParams, symbol: &str) -> Result<Self, FitError> {
        let v = base
            .get_symbol(symbol)
            .map_err(|e| FitError::Param(e.to_string()))?;
        if !(v > 0.0) {
            return Err(FitError::Bounds(format!(
                "{symbol} = {v}: log-scale bounds need a positive value"
            )));
        }
        let s = 10f64.sqrt();
        Ok(Self {
            symbol: symbol.into(),
            lower: v / s,
            upper: v * s,
            log_scale: true,
        })
    }
    /// Linear bounds.
    pub fn linear(symbol: &str, lower: f64, upper: f64) -> Self {
        Self {
            symbol: symbol.into(),
            lower,
            upper,
            log_scale: false,
        }
    }
    /// Log-scale bounds (both must be > 0).
    pub fn log(symbol: &str, lower: f64, upper: f64) -> Self {
        Self {
            symbol: symbol.into(),
            lower,
            upper,
            log_scale: true,
        }
    }
    /// Physical value → coordinate in the unit box [0, 1] (linear or logarithmic in the value,
    /// as `log_scale` says), clamped to the bounds.
    pub fn to_unit(&self, x: f64) -> f64 {
        let z = if self.log_scale {
            (x.max(self.lower) / self.lower).ln() / (self.upper / self.lower).ln()
        } else {
            (x - self.lower) / (self.upper - self.lower)
        };
        z.clamp(0.0, 1.0)
    }
    /// Unit-box coordinate → physical value (the inverse of [`FreeParam::to_unit`] inside the
    /// bounds).
    pub fn from_unit(&self, z: f64) -> f64 {
        if self.log_scale {
            self.lower * (self.upper / self.lower).powf(z)
        } else {
            self.lower + z * (self.upper - self.lower)
        }
    }
    fn x_of(&self, v: f64) -> f64 {
        if self.log_scale { v.log10() } else { v }
    }
    fn value_of(&self, x: f64) -> f64 {
        if self.log_scale { 10f64.powf(x) } else { x }
    }
    /// d value / d x.
    fn dvdx(&self, x: f64) -> f64 {
        if self.log_scale {
            10f64.powf(x) * std::f64::consts::LN_10
        } else {
            1.0
        }
    }
}

/// Which structural model predicts the frequencies: of this crate's fit and of the diagnosis.
/// Serialised as `ring` / `beam`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Flexible ring on the elastic continuous sidewall ring (the paper's model; in-extensible
    /// in the diagnosis, Eq. 39).
    #[default]
    Ring,
    /// The earlier flexible-beam model (Eq. 1, `ringtire::beam`): radial only, no k_st's, no
    /// rotation.
    Beam,
}

/// Optimisation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The paper's GA (Section 5).
    Ga,
    /// Differential evolution then Levenberg-Marquardt.
    #[default]
    DeLm,
}

/// What to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    pub free: Vec<FreeParam>,
    pub model: ModelKind,
    pub method: Method,
    pub seed: u64,
    /// Highest harmonic N of the model (n = 0..=N).
    pub harmonics: usize,
}

impl FitSpec {
    /// Table 1's six unknowns, a decade around `base`, ring model, DE+LM, N = 8.
    pub fn table1(base: &TireParams) -> Result<Self, FitError> {
        let free = TABLE1_UNKNOWNS
            .iter()
            .map(|s| FreeParam::decade_around(base, s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            free,
            model: ModelKind::Ring,
            method: Method::DeLm,
            seed: 1,
            harmonics: 8,
        })
    }
    /// The pressure coefficients AA-DD of Eq. 47 (Section 6.2), linear bounds ±`range`.
    pub fn pressure_coefficients(range: f64) -> Self {
        let free = ["AA", "BB", "CC", "DD"]
            .iter()
            .map(|s| FreeParam::linear(s, -range, range))
            .collect();
        Self {
            free,
            model: ModelKind::Ring,
            method: Method::DeLm,
            seed: 1,
            harmonics: 8,
        }
    }
}

/// Further settings of [`fit_with`]; [`fit`] uses the defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct FitConfig {
    /// Weight of the relative damping residuals (0 = frequencies only).
    pub damping_weight: f64,
    /// Paper GA settings (Method::Ga); its seed is replaced by `FitSpec::seed`.
    pub ga: GaOptions,
    /// DE settings (Method::DeLm); its seed is replaced by `FitSpec::seed`.
    pub de: DeOptions,
    /// LM polish settings.
    pub lm: LmOptions,
    /// Frame and wheel condition of the predictions (harmonics come from `FitSpec`). Default:
    /// fixed frame (sensors on the ground), wheel fixed, in-extensible (Eq. 39, MODEL.md §5.4).
    pub frame: Frame,
    pub wheel: WheelBc,
    pub inextensible: bool,
    /// Plausibility limits of the measured rows (`max_n` is further capped at the model's N).
    pub limits: Limits,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            damping_weight: 0.0,
            ga: GaOptions::default(),
            de: DeOptions {
                population: 24,
                generations: 120,
                f: 0.7,
                cr: 0.9,
                seed: 1,
                tol: 1e-6,
            },
            lm: LmOptions::default(),
            frame: Frame::Fixed,
            wheel: WheelBc::Fixed,
            inextensible: true,
            limits: Limits::default(),
        }
    }
}

/// Result of a fit.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// `base` with the fitted values set.
    pub params: TireParams,
    /// (symbol, value, 1-σ) in SI units.
    pub values: Vec<(String, f64, f64)>,
    /// Correlation matrix of the free parameters (order of `FitSpec::free`).
    pub correlation: DMatrix<f64>,
    /// Symbols the data cannot identify (see the module docs).
    pub unidentifiable: Vec<String>,
    /// RMS of the relative frequency errors over the matched rows.
    pub rms_rel_error: f64,
    /// Largest |relative frequency error| over the matched rows.
    pub max_rel_error: f64,
    /// Model evaluations (residual vectors) of all stages.
    pub evaluations: usize,
    /// Final objective: mean of the squared (weighted) residuals.
    pub objective: f64,
}

/// Fit errors.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FitError {
    #[error("modal table has no usable rows (need freq_Hz > 0)")]
    EmptyTable,
    #[error("bad bounds: {0}")]
    Bounds(String),
    #[error("parameter: {0}")]
    Param(String),
    #[error("the fitted model pairs none of the measured rows (check n, family, direction labels)")]
    NoMatch,
    /// The table holds a row that cannot be a tire measurement.
    #[error(transparent)]
    Table(#[from] TableError),
    /// Fewer usable rows than the fit needs.
    #[error(
        "the modal table has {rows} usable row(s); fitting {free} free parameter(s) needs at least {needed} \
(one more than the free parameters, for the residual variance of the uncertainties)"
    )]
    TooFewRows {
        rows: usize,
        free: usize,
        needed: usize,
    },
    /// A symbol named twice among the free parameters.
    #[error("free parameter `{0}` is given twice")]
    DuplicateFree(String),
    /// The model's highest harmonic is above [`MAX_HARMONICS`].
    #[error("harmonics = {0}: at most {MAX_HARMONICS}")]
    Harmonics(usize),
    /// The uncertainty analysis met non-finite numbers or did not converge.
    #[error("uncertainty analysis: {0}")]
    Numerics(String),
}

/// The objective: parameters → predictions → residuals. Counts its evaluations.
pub struct Objective<'a> {
    base: &'a TireParams,
    rows: Vec<ModalRow>,
    /// Distinct operating points and the row indices of each.
    groups: Vec<(OperatingPoint, Vec<usize>)>,
    free: &'a [FreeParam],
    model: ModelKind,
    opts: ModelOptions,
    damping_weight: f64,
    evaluations: AtomicUsize,
}

impl<'a> Objective<'a> {
    pub fn new(
        base: &'a TireParams,
        table: &ModalTable,
        spec: &'a FitSpec,
        cfg: &FitConfig,
    ) -> Result<Self, FitError> {
        if spec.harmonics > MAX_HARMONICS {
            return Err(FitError::Harmonics(spec.harmonics));
        }
        let limits = Limits {
            max_n: cfg.limits.max_n.min(spec.harmonics as u32),
            ..cfg.limits.clone()
        };
        table.check_plausible(&limits)?;
        for (k, fp) in spec.free.iter().enumerate() {
            if spec.free[..k].iter().any(|q| q.symbol == fp.symbol) {
                return Err(FitError::DuplicateFree(fp.symbol.clone()));
            }
        }
        let rows: Vec<ModalRow> = table
            .rows
            .iter()
            .filter(|r| r.freq_hz > 0.0 && r.freq_hz.is_finite())
            .cloned()
            .collect();
        if rows.is_empty() {
            return Err(FitError::EmptyTable);
        }
        let needed = spec.free.len() + 1;
        if rows.len() < needed {
            return Err(FitError::TooFewRows {
                rows: rows.len(),
                free: spec.free.len(),
                needed,
            });
        }
        let mut groups: Vec<(OperatingPoint, Vec<usize>)> = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            match groups
                .iter_mut()
                .find(|(op, _)| op.pressure_pa == r.pressure_pa && op.speed_mps == r.speed_mps)
            {
                Some(g) => g.1.push(i),
                None => groups.push((
                    OperatingPoint {
                        pressure_pa: r.pressure_pa,
                        speed_mps: r.speed_mps,
                    },
                    vec![i],
                )),
            }
        }
        for fp in &spec.free {
            base.get_symbol(&fp.symbol)
                .map_err(|e| FitError::Param(e.to_string()))?;
            if !(fp.lower <= fp.upper) || !fp.lower.is_finite() || !fp.upper.is_finite() {
                return Err(FitError::Bounds(format!(
                    "{}: [{}, {}]",
                    fp.symbol, fp.lower, fp.upper
                )));
            }
            if fp.log_scale && !(fp.lower > 0.0) {
                return Err(FitError::Bounds(format!(
                    "{}: log-scale needs lower > 0, got {}",
                    fp.symbol, fp.lower
                )));
            }
        }
        Ok(Self {
            base,
            rows,
            groups,
            free: &spec.free,
            model: spec.model,
            opts: ModelOptions {
                harmonics: spec.harmonics,
                frame: cfg.frame,
                wheel: cfg.wheel,
                inextensible: cfg.inextensible,
            },
            damping_weight: cfg.damping_weight,
            evaluations: AtomicUsize::new(0),
        })
    }

    /// Box of the transformed coordinates.
    pub fn bounds(&self) -> Bounds {
        Bounds {
            lower: self.free.iter().map(|f| f.x_of(f.lower)).collect(),
            upper: self.free.iter().map(|f| f.x_of(f.upper)).collect(),
        }
    }

    /// Parameters at transformed point x (None if `set_symbol` rejects a value).
    pub fn params_at(&self, x: &[f64]) -> Option<TireParams> {
        let mut p = self.base.clone();
        for (fp, xi) in self.free.iter().zip(x) {
            p.set_symbol(&fp.symbol, fp.value_of(*xi)).ok()?;
        }
        Some(p)
    }

    /// Number of residuals.
    pub fn n_residuals(&self) -> usize {
        self.rows.len()
            + if self.damping_weight > 0.0 {
                self.rows
                    .iter()
                    .filter(|r| r.damping_ratio.is_some_and(|d| d > 0.0))
                    .count()
            } else {
                0
            }
    }

    /// Number of model evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    fn predict(&self, p: &TireParams, op: &OperatingPoint, out: &mut Vec<ModeKey>) {
        match self.model {
            ModelKind::Ring => structural_frequencies(p, op, &self.opts, out),
            ModelKind::Beam => {
                out.clear();
                let ks = p.sidewall_stiffness(op.pressure_pa);
                let g = |s: &str| p.get_symbol(s).unwrap_or(f64::NAN);
                let beam = BeamParams {
                    radius_m: g("R"),
                    sidewall_radius_m: g("R_s"),
                    belt_width_m: g("b"),
                    belt_mass_kg_per_m: g("rhoA"),
                    sidewall_mass_kg_per_m: g("m_s"),
                    ei_n_m2: g("EI"),
                    es_is_n_m2: g("EsIs"),
                    k_r1_n_per_m2: ks.k_sr1,
                    k_r2_n_per_m2: ks.k_sr2,
                    pressure_pa: op.pressure_pa,
                };
                for n in 0..=self.opts.harmonics {
                    let (f1, f2) = beam.frequencies(n);
                    // The beam has no rotation effects: it predicts every direction alike.
                    for direction in Direction::ALL {
                        out.push(ModeKey {
                            n,
                            family: Family::InPhase,
                            direction,
                            freq_hz: f1,
                        });
                        out.push(ModeKey {
                            n,
                            family: Family::AntiPhase,
                            direction,
                            freq_hz: f2,
                        });
                    }
                }
            }
        }
    }

    /// Residual vector at transformed point x (written into `r`, length `n_residuals`),
    /// and the relative frequency errors of the matched rows (None = unmatched).
    pub fn residuals(&self, x: &[f64], r: &mut [f64]) -> Vec<Option<f64>> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let mut rel = vec![None; self.rows.len()];
        r.iter_mut().for_each(|v| *v = UNMATCHED_PENALTY);
        let Some(p) = self.params_at(x) else {
            return rel;
        };
        let mut keys = Vec::new();
        let mut damp_idx = self.rows.len();
        let mut damp_slot = vec![usize::MAX; self.rows.len()];
        if self.damping_weight > 0.0 {
            for (i, row) in self.rows.iter().enumerate() {
                if row.damping_ratio.is_some_and(|d| d > 0.0) {
                    damp_slot[i] = damp_idx;
                    damp_idx += 1;
                }
            }
        }
        for (op, idx) in &self.groups {
            self.predict(&p, op, &mut keys);
            let sub: Vec<ModalRow> = idx.iter().map(|&i| self.rows[i].clone()).collect();
            let m = match_keys(&sub, &keys);
            let full_modes = if self.damping_weight > 0.0 && self.model == ModelKind::Ring {
                Some(modes(&p, op, &self.opts))
            } else {
                None
            };
            for pair in &m.pairs {
                let i = idx[pair.measured];
                r[i] = pair.rel_error;
                rel[i] = Some(pair.rel_error);
                if damp_slot[i] != usize::MAX {
                    let zm = self.rows[i].damping_ratio.unwrap_or(1.0);
                    let k = keys[pair.predicted];
                    let zp = full_modes
                        .as_ref()
                        .and_then(|ms| {
                            ms.iter()
                                .filter(|md| {
                                    md.n == k.n
                                        && md.family == k.family
                                        && md.direction == k.direction
                                })
                                .min_by(|a, b| {
                                    (a.freq_hz - k.freq_hz)
                                        .abs()
                                        .total_cmp(&(b.freq_hz - k.freq_hz).abs())
                                })
                                .map(|md| md.damping_ratio)
                        })
                        .unwrap_or(0.0);
                    r[damp_slot[i]] = self.damping_weight * (zp - zm) / zm;
                }
            }
        }
        rel
    }

    /// Mean of the squared residuals.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let mut r = vec![0.0; self.n_residuals()];
        self.residuals(x, &mut r);
        r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64
    }
}

/// Fits with the default [`FitConfig`].
pub fn fit(
    base: &TireParams,
    table: &ModalTable,
    spec: &FitSpec,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> Result<FitResult, FitError> {
    fit_with(base, table, spec, &FitConfig::default(), progress)
}

/// Fits `spec.free` of `base` to `table` (see the module docs).
pub fn fit_with(
    base: &TireParams,
    table: &ModalTable,
    spec: &FitSpec,
    cfg: &FitConfig,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> Result<FitResult, FitError> {
    let obj = Objective::new(base, table, spec, cfg)?;
    let bounds = obj.bounds();
    let nres = obj.n_residuals();
    let f = |x: &[f64]| obj.objective(x);
    let x_best = match spec.method {
        Method::Ga => {
            let o = GaOptions {
                seed: spec.seed,
                ..cfg.ga.clone()
            };
            genetic_algorithm(f, &bounds, &o, progress).x
        }
        Method::DeLm => {
            let o = DeOptions {
                seed: spec.seed,
                ..cfg.de.clone()
            };
            let de = differential_evolution(f, &bounds, &o, progress);
            let lm = levenberg_marquardt(
                |x: &[f64], r: &mut [f64]| {
                    obj.residuals(x, r);
                },
                nres,
                &de.x,
                &bounds,
                &cfg.lm,
            );
            let lm_obj = 2.0 * lm.cost / nres as f64;
            if lm_obj <= de.f { lm.x } else { de.x }
        }
    };
    summarize(&obj, &x_best, cfg)
}

/// Uncertainty, correlation and error summary at x.
fn summarize(obj: &Objective, x: &[f64], cfg: &FitConfig) -> Result<FitResult, FitError> {
    let nres = obj.n_residuals();
    let bounds = obj.bounds();
    // Jacobian from a zero-iteration LM call (forward differences, parallel columns).
    let lm0 = levenberg_marquardt(
        |x: &[f64], r: &mut [f64]| {
            obj.residuals(x, r);
        },
        nres,
        x,
        &bounds,
        &LmOptions {
            max_iter: 0,
            ..cfg.lm.clone()
        },
    );
    let mut r = vec![0.0; nres];
    let rel = obj.residuals(x, &mut r);
    let p = x.len();
    let j = &lm0.jacobian;
    if !j.iter().chain(&r).all(|v| v.is_finite()) {
        return Err(FitError::Numerics(
            "non-finite residuals or Jacobian at the optimum".into(),
        ));
    }
    let ss: f64 = r.iter().map(|v| v * v).sum();
    let dof = nres.saturating_sub(p);
    let s2 = if dof > 0 { ss / dof as f64 } else { f64::NAN };
    // Column-scaled SVD for identifiability and the pseudo-inverse.
    let colnorm: Vec<f64> = (0..p).map(|k| j.column(k).norm().max(1e-300)).collect();
    let js = DMatrix::from_fn(nres, p, |i, k| j[(i, k)] / colnorm[k]);
    // Bounded: a matrix the iteration cannot reduce is an error, not a hang.
    let svd = js
        .try_svd(false, true, f64::EPSILON, SVD_MAX_ITERATIONS)
        .ok_or_else(|| {
            FitError::Numerics(format!(
                "SVD of the Jacobian did not converge in {SVD_MAX_ITERATIONS} iterations"
            ))
        })?;
    let smax = svd.singular_values.max();
    let mut unident = vec![false; p];
    let mut cov_s = DMatrix::<f64>::zeros(p, p);
    if let Some(vt) = &svd.v_t {
        for (k, &sv) in svd.singular_values.iter().enumerate() {
            let row = vt.row(k);
            if sv <= 1e-6 * smax {
                for q in 0..p {
                    if row[q].abs() > 0.3 {
                        unident[q] = true;
                    }
                }
                continue;
            }
            cov_s += row.transpose() * row / (sv * sv);
        }
    }
    let mut cov = DMatrix::from_fn(p, p, |a, b| cov_s[(a, b)] / (colnorm[a] * colnorm[b]) * s2);
    for a in 0..p {
        if unident[a] {
            cov[(a, a)] = f64::INFINITY;
        }
    }
    let corr = DMatrix::from_fn(p, p, |a, b| {
        if a == b {
            1.0
        } else {
            let d = (cov[(a, a)] * cov[(b, b)]).sqrt();
            if d > 0.0 && d.is_finite() {
                cov[(a, b)] / d
            } else {
                0.0
            }
        }
    });
    for a in 0..p {
        for b in 0..p {
            if a != b && corr[(a, b)].abs() > 0.999 {
                unident[a] = true;
            }
        }
    }
    let params = obj
        .params_at(x)
        .ok_or_else(|| FitError::Param("fitted point rejected".into()))?;
    let values = obj
        .free
        .iter()
        .zip(x)
        .enumerate()
        .map(|(k, (fp, xi))| {
            let sigma = fp.dvdx(*xi).abs() * cov[(k, k)].sqrt();
            (fp.symbol.clone(), fp.value_of(*xi), sigma)
        })
        .collect();
    let matched: Vec<f64> = rel.iter().flatten().copied().collect();
    if matched.is_empty() {
        return Err(FitError::NoMatch);
    }
    let rms = (matched.iter().map(|v| v * v).sum::<f64>() / matched.len() as f64).sqrt();
    let maxe = matched.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    Ok(FitResult {
        params,
        values,
        correlation: corr,
        unidentifiable: obj
            .free
            .iter()
            .zip(&unident)
            .filter(|(_, u)| **u)
            .map(|(f, _)| f.symbol.clone())
            .collect(),
        rms_rel_error: rms,
        max_rel_error: maxe,
        evaluations: obj.evaluations(),
        objective: ss / nres as f64,
    })
}
