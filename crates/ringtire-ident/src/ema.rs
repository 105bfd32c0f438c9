//! The experimental-modal-analysis pipeline: FRF set → poles (LSCE or LSCF) → stabilisation →
//! automatic selection → LSFD residues and shapes → labels → modal table.
//!
//! Selection ([`crate::stabilization::select_modes`]) tracks poles over the model orders with
//! their shapes: per order, the LSFD residues of that order's poles, compared by MAC. After
//! the LSFD residue fit of the selected poles, a mode whose receptance at its own frequency
//! does not stand `min_significance` times above the fit residual there is dropped (a pole
//! that models noise or leakage, not a resonance) and the residues are fitted again.
//!
//! Families: where both rings are measured the belt-sidewall phase decides
//! ([`crate::label`]). With one ring only, two modes of the same n and direction are family 1
//! (the lower) and family 2 (the higher); a lone mode takes the family whose frequencies it
//! continues monotonically in n (both families rise with n in the model, MODEL.md §7.1), and stays
//! unlabelled when both or neither fit ([`assign_families_by_frequency`]).

use crate::error::IdentError;
use crate::frf::{ChannelMeta, FrfSet, Ring};
use crate::label::{LabelOptions, ModeLabel, label_harmonic, label_shape};
use crate::lsce::{LsceOptions, OrderPoles, Pole, impulse_response, lsce_poles};
use crate::lscf::{lscf_poles, plscf_poles};
use crate::lsfd::{Residues, Shape, lsfd, shapes};
use crate::stabilization::{
    DiagramPoint, DropReason, DroppedPole, OrderShapes, SelectedPole, StabilityOptions, diagram,
    no_poles, select_modes,
};
use num_complex::Complex64;
use rayon::prelude::*;
use ringtire::modal_table::{Direction, Family, ModalRow, ModalTable};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Pole estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// Least-squares complex exponential (the paper's Eq. 18-29).
    #[default]
    Lsce,
    /// Least-squares complex frequency domain (common denominator).
    Lscf,
    /// Poly-reference LSCF (matrix denominator over the references).
    Plscf,
}

/// Options of [`identify`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmaOptions {
    pub estimator: Estimator,
    pub poles: LsceOptions,
    pub stability: StabilityOptions,
    pub label: LabelOptions,
    /// A mode's receptance at its own frequency must exceed the LSFD fit residual in its
    /// half-power band by this factor (default 3, see `significance`): a pole fitted to noise
    /// stands at about 1-3 times the residual it leaves, a resonance far above.
    #[serde(default = "default_min_significance")]
    pub min_significance: f64,
    /// A mode's receptance at its own frequency must be at least this fraction of the measured
    /// one there (default 0.05, see `significance`).
    #[serde(default = "default_min_contribution")]
    pub min_contribution: f64,
    /// Identify per circumferential wave number ([`identify_by_harmonics`]) instead of from all
    /// channels at once (default false).
    #[serde(default)]
    pub spatial_harmonics: bool,
    /// Highest model order of each wave number's identification (default 30, see
    /// [`identify_by_harmonics`]).
    #[serde(default = "default_harmonic_max_order")]
    pub harmonic_max_order: usize,
}

fn default_harmonic_max_order() -> usize {
    30
}

fn default_min_contribution() -> f64 {
    0.05
}

fn default_min_significance() -> f64 {
    3.0
}

impl Default for EmaOptions {
    fn default() -> Self {
        Self {
            estimator: Estimator::default(),
            poles: LsceOptions::default(),
            stability: StabilityOptions::default(),
            label: LabelOptions::default(),
            min_significance: default_min_significance(),
            min_contribution: default_min_contribution(),
            spatial_harmonics: false,
            harmonic_max_order: default_harmonic_max_order(),
        }
    }
}

/// Why an identified mode has no complete label.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnlabelledReason {
    /// No wave number explains the shape well enough (below `min_quality`).
    WaveNumber,
    /// n is known but the family is not (one ring measured and the frequency order ambiguous,
    /// or the travelling direction unresolved at speed).
    Family,
}

/// Counts of one operating point: what was found, labelled and dropped.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EmaSummary {
    #[serde(rename = "pressure_Pa")]
    pub pressure_pa: f64,
    pub speed_mps: f64,
    /// Modes in the table (selected and significant).
    pub found: usize,
    /// Modes with n and family.
    pub labelled: usize,
    /// Modes with n only / without n.
    pub unlabelled_family: usize,
    pub unlabelled_wave_number: usize,
    /// Pole chains dropped, by reason (chains shorter than the minimum are counted apart).
    pub dropped_too_few_orders: usize,
    pub dropped_not_in_top_orders: usize,
    pub dropped_out_of_band: usize,
    pub dropped_duplicate: usize,
    pub dropped_insignificant: usize,
    pub short_chains: usize,
    /// Model orders whose root finding failed.
    pub failed_orders: usize,
}

/// Everything the pipeline found at one operating point.
#[derive(Debug, Clone)]
pub struct EmaResult {
    pub orders: Vec<OrderPoles>,
    pub diagram: Vec<DiagramPoint>,
    pub selected: Vec<SelectedPole>,
    /// (contribution, signal-to-residual ratio) of each selected mode (see
    /// [`EmaOptions::min_significance`], [`EmaOptions::min_contribution`]).
    pub significance: Vec<(f64, f64)>,
    /// Chains not taken, with the reason.
    pub dropped: Vec<DroppedPole>,
    pub residues: Residues,
    pub shapes: Vec<Shape>,
    /// Label per selected pole (from its dominant shape).
    pub labels: Vec<ModeLabel>,
    /// Why a selected pole's row lacks n or family (None when fully labelled).
    pub unlabelled: Vec<Option<UnlabelledReason>>,
    /// Number of significant shapes per pole (2 = double mode).
    pub multiplicity: Vec<usize>,
    pub table: ModalTable,
    pub summary: EmaSummary,
}

/// Poles of all orders with the chosen estimator.
pub fn poles(set: &FrfSet, opts: &EmaOptions) -> Result<Vec<OrderPoles>, IdentError> {
    match opts.estimator {
        Estimator::Lsce => lsce_poles(&impulse_response(set)?, &opts.poles),
        Estimator::Lscf => lscf_poles(set, &opts.poles),
        Estimator::Plscf => plscf_poles(set, &opts.poles),
    }
}

/// Shapes of every order's poles: LSFD residues (receptance, all channels) of that order's
/// poles over the analysis band, on every k-th line so that about four lines per unknown remain
/// ([`decimated`]; a half-power bandwidth 2ζf of 1 % at 100 Hz still spans several lines). The frequency-domain fit is used rather than the IRF's Eq. 29
/// because an accelerance IRF carries a non-modal impulse at t = 0 that the time-domain fit
/// spreads over the poles; an order whose fit fails has no shapes (no MAC check there).
fn order_shapes(set: &FrfSet, orders: &[OrderPoles], f_lo: f64, f_hi: f64) -> OrderShapes {
    orders
        .par_iter()
        .map(|o| {
            if o.poles.is_empty() {
                return vec![];
            }
            match lsfd(
                &decimated(set, 4 * (2 * o.poles.len() + 4)),
                &o.poles,
                f_lo,
                f_hi,
            ) {
                Ok(res) => (0..o.poles.len())
                    .map(|r| res.a.iter().map(|c| c[r]).collect())
                    .collect(),
                Err(_) => vec![],
            }
        })
        .collect()
}

/// Every k-th line of a set, k such that at least `min_lines` lines remain.
fn decimated(set: &FrfSet, min_lines: usize) -> FrfSet {
    let k = (set.freq_hz.len() / min_lines.max(1)).max(1);
    if k == 1 {
        return set.clone();
    }
    FrfSet {
        freq_hz: set.freq_hz.iter().step_by(k).copied().collect(),
        channels: set.channels.clone(),
        data: set
            .data
            .iter()
            .map(|row| row.iter().step_by(k).copied().collect())
            .collect(),
    }
}

/// (contribution, signal-to-residual ratio) of each pole. Signal: ‖A_r/(iω_r−s_r) +
/// Ā_r/(iω_r−s̄_r)‖ over the channels, the mode's receptance at its own frequency.
/// Contribution: signal / ‖H(ω_r)‖, the measured receptance at the nearest line (≈ 1 for a
/// resonance, ≈ 0.5 for each of a close pair; a pole fitting leakage or the band edge of clean
/// data contributes almost nothing). Ratio: signal / rms over the channels of the LSFD fit
/// residual H − H_fit within the half-power band f_r(1 ± ζ_r) (at least ±3 lines): a resonance
/// stands far above what the fit leaves, a pole fitted to noise does not.
fn significance(set: &FrfSet, res: &Residues, f_lo: f64, f_hi: f64) -> Vec<(f64, f64)> {
    let lines: Vec<usize> = (0..set.freq_hz.len())
        .filter(|&k| set.freq_hz[k] > 0.0 && set.freq_hz[k] >= f_lo && set.freq_hz[k] <= f_hi)
        .collect();
    let df = set.df();
    res.poles
        .iter()
        .enumerate()
        .map(|(r, p)| {
            let w = 2.0 * PI * p.freq_hz;
            let iw = Complex64::new(0.0, w);
            let signal: f64 = res
                .a
                .iter()
                .map(|a| {
                    let a = a[r];
                    (a / (iw - p.s()) + a.conj() / (iw - p.s().conj())).norm_sqr()
                })
                .sum::<f64>()
                .sqrt();
            // The measured receptance at the line nearest f_r.
            let k0 = lines
                .iter()
                .copied()
                .min_by(|&a, &b| {
                    (set.freq_hz[a] - p.freq_hz)
                        .abs()
                        .total_cmp(&(set.freq_hz[b] - p.freq_hz).abs())
                })
                .unwrap_or(0);
            let iw0 = Complex64::new(0.0, 2.0 * PI * set.freq_hz[k0]);
            let measured: f64 = set
                .channels
                .iter()
                .enumerate()
                .map(|(c, ch)| (set.data[c][k0] / iw0.powi(ch.quantity.power())).norm_sqr())
                .sum::<f64>()
                .sqrt();
            let fraction = if measured > 0.0 {
                signal / measured
            } else {
                0.0
            };
            let half = (p.damping_ratio * p.freq_hz).max(3.0 * df);
            let (mut ss, mut m) = (0.0, 0usize);
            for &k in lines
                .iter()
                .filter(|&&k| (set.freq_hz[k] - p.freq_hz).abs() <= half)
            {
                let f = set.freq_hz[k];
                let iwk = Complex64::new(0.0, 2.0 * PI * f);
                for (c, ch) in set.channels.iter().enumerate() {
                    let kp = ch.quantity.power();
                    let fit = crate::lsfd::reconstruct(res, c, 0, f);
                    let meas = set.data[c][k] / iwk.powi(kp);
                    ss += (meas - fit).norm_sqr();
                }
                m += 1;
            }
            let noise = (ss / m.max(1) as f64).sqrt();
            let snr = if noise > 0.0 {
                signal / noise
            } else {
                f64::INFINITY
            };
            (fraction, snr)
        })
        .collect()
}

/// Splits a set into one set per operating point (pressure, speed), in order of appearance.
pub fn split_operating_points(set: &FrfSet) -> Vec<FrfSet> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
    let mut ops: Vec<(f64, f64)> = Vec::new();
    for c in &set.channels {
        if !ops
            .iter()
            .any(|&(p, v)| same(p, c.pressure_pa) && same(v, c.speed_mps))
        {
            ops.push((c.pressure_pa, c.speed_mps));
        }
    }
    ops.into_iter()
        .map(|(p, v)| {
            let idx: Vec<usize> = (0..set.channels.len())
                .filter(|&i| {
                    same(set.channels[i].pressure_pa, p) && same(set.channels[i].speed_mps, v)
                })
                .collect();
            FrfSet {
                freq_hz: set.freq_hz.clone(),
                channels: idx.iter().map(|&i| set.channels[i].clone()).collect(),
                data: idx.iter().map(|&i| set.data[i].clone()).collect(),
            }
        })
        .collect()
}

/// Identifies every operating point of `set` ([`split_operating_points`], then [`identify`]).
pub fn identify_all(set: &FrfSet, opts: &EmaOptions) -> Result<Vec<EmaResult>, IdentError> {
    set.validate().map_err(IdentError::Input)?;
    split_operating_points(set)
        .iter()
        .map(|s| {
            let (p, v) = (s.channels[0].pressure_pa, s.channels[0].speed_mps);
            identify_any(s, opts).map_err(|e| match e {
                IdentError::NoPoles(m) => IdentError::NoPoles(format!("at {p} Pa, {v} m/s: {m}")),
                other => other,
            })
        })
        .collect()
}

/// [`identify_by_harmonics`] when `opts.spatial_harmonics`, else [`identify`].
pub fn identify_any(set: &FrfSet, opts: &EmaOptions) -> Result<EmaResult, IdentError> {
    if opts.spatial_harmonics {
        identify_by_harmonics(set, opts)
    } else {
        identify(set, opts)
    }
}

/// Checks that a set holds one operating point; returns its (pressure, speed).
fn operating_point(set: &FrfSet) -> Result<(f64, f64), IdentError> {
    set.validate().map_err(IdentError::Input)?;
    let (p, v) = (set.channels[0].pressure_pa, set.channels[0].speed_mps);
    if let Some(c) = set
        .channels
        .iter()
        .find(|c| c.pressure_pa != p || c.speed_mps != v)
    {
        return Err(IdentError::Input(format!(
            "channel {} is at {} Pa, {} m/s but channel {} at {p} Pa, {v} m/s: use identify_all (one identification per operating point)",
            c.name, c.pressure_pa, c.speed_mps, set.channels[0].name
        )));
    }
    Ok((p, v))
}

/// Poles, diagram, selection, LSFD residues and significance of one set.
struct Fitted {
    orders: Vec<OrderPoles>,
    diagram: Vec<DiagramPoint>,
    selected: Vec<SelectedPole>,
    dropped: Vec<DroppedPole>,
    short_chains: usize,
    residues: Residues,
    significance: Vec<(f64, f64)>,
}

/// Poles of all orders, stabilisation, selection, LSFD residues of the selected poles; the
/// insignificant modes are dropped and the residues fitted again until all are significant.
fn fit_modes(set: &FrfSet, opts: &EmaOptions) -> Result<Fitted, IdentError> {
    let orders = poles(set, opts)?;
    let diagram = diagram(&orders, &opts.stability);
    let f_last = set.freq_hz[set.freq_hz.len() - 1];
    let f_hi = opts.poles.f_upper.unwrap_or(f_last).min(f_last);
    let f_lo = opts.poles.f_lower.max(set.freq_hz[0]);
    let shapes_by_order = (opts.stability.mac_min > 0.0)
        .then(|| order_shapes(set, &orders, opts.poles.f_lower, f_hi));
    let mut sel = select_modes(
        &orders,
        shapes_by_order.as_ref(),
        (f_lo, f_hi),
        &opts.stability,
    );
    if sel.selected.is_empty() {
        return Err(no_poles(&orders, &sel));
    }
    let mut selected = sel.selected.clone();
    let fit_hi = opts.poles.f_upper.unwrap_or(f64::INFINITY);
    let (residues, significance) = loop {
        let pl: Vec<Pole> = selected.iter().map(|s| s.pole).collect();
        let res = lsfd(set, &pl, opts.poles.f_lower, fit_hi)?;
        let sig = significance(set, &res, opts.poles.f_lower, fit_hi);
        let weak: Vec<usize> = (0..sig.len())
            .filter(|&r| sig[r].0 < opts.min_contribution || sig[r].1 < opts.min_significance)
            .collect();
        if weak.is_empty() || weak.len() == selected.len() {
            break (res, sig);
        }
        for &r in weak.iter().rev() {
            let s = selected.remove(r);
            sel.dropped.push(DroppedPole {
                pole: s.pole,
                orders: s.orders,
                orders_needed: 0,
                first_order: s.first_order,
                last_order: s.last_order,
                reason: DropReason::Insignificant,
            });
        }
    };
    Ok(Fitted {
        orders,
        diagram,
        selected,
        dropped: sel.dropped,
        short_chains: sel.short_chains,
        residues,
        significance,
    })
}

/// Runs the whole pipeline on one operating point (all channels must share pressure and speed;
/// [`identify_all`] splits a set that holds several).
pub fn identify(set: &FrfSet, opts: &EmaOptions) -> Result<EmaResult, IdentError> {
    let (_, v) = operating_point(set)?;
    let fitted = fit_modes(set, opts)?;
    let shapes = shapes(set, &fitted.residues, opts.label.double_mode_ratio);
    let labels: Vec<ModeLabel> = (0..fitted.selected.len())
        .map(|r| {
            let empty = Shape {
                pole: r,
                index: 0,
                relative_sv: 0.0,
                points: vec![],
                values: vec![],
            };
            let first = shapes.iter().find(|s| s.pole == r).unwrap_or(&empty);
            label_shape(first, v, &opts.label)
        })
        .collect();
    Ok(finish(set, fitted, shapes, labels))
}

/// The modal table, unlabelled reasons and summary of the fitted and labelled modes.
fn finish(
    set: &FrfSet,
    fitted: Fitted,
    shapes: Vec<Shape>,
    mut labels: Vec<ModeLabel>,
) -> EmaResult {
    let (p, v) = (set.channels[0].pressure_pa, set.channels[0].speed_mps);
    let Fitted {
        orders,
        diagram,
        selected,
        mut dropped,
        short_chains,
        residues,
        significance,
    } = fitted;
    dropped.sort_by(|a, b| a.pole.freq_hz.total_cmp(&b.pole.freq_hz));
    let multiplicity: Vec<usize> = (0..selected.len())
        .map(|r| shapes.iter().filter(|s| s.pole == r).count())
        .collect();
    let mut rows: Vec<ModalRow> = selected
        .iter()
        .zip(&labels)
        .map(|(sp, lab)| ModalRow {
            pressure_pa: p,
            speed_mps: v,
            n: lab.n.map(|n| n as u32),
            family: lab.family,
            direction: lab.direction,
            freq_hz: sp.pole.freq_hz,
            damping_ratio: Some(sp.pole.damping_ratio),
        })
        .collect();
    let both_rings = [Ring::Belt, Ring::Sidewall]
        .iter()
        .all(|ring| set.channels.iter().any(|c| c.response.ring == *ring));
    if !both_rings {
        assign_families_by_frequency(&mut rows, v != 0.0);
        for (row, lab) in rows.iter().zip(labels.iter_mut()) {
            lab.family = row.family;
        }
    }
    let unlabelled: Vec<Option<UnlabelledReason>> = rows
        .iter()
        .map(|r| match (r.n, r.family) {
            (None, _) => Some(UnlabelledReason::WaveNumber),
            (Some(_), None) => Some(UnlabelledReason::Family),
            _ => None,
        })
        .collect();
    let count = |why: DropReason| dropped.iter().filter(|d| d.reason == why).count();
    let summary = EmaSummary {
        pressure_pa: p,
        speed_mps: v,
        found: rows.len(),
        labelled: unlabelled.iter().filter(|u| u.is_none()).count(),
        unlabelled_family: unlabelled
            .iter()
            .filter(|u| **u == Some(UnlabelledReason::Family))
            .count(),
        unlabelled_wave_number: unlabelled
            .iter()
            .filter(|u| **u == Some(UnlabelledReason::WaveNumber))
            .count(),
        dropped_too_few_orders: count(DropReason::TooFewOrders),
        dropped_not_in_top_orders: count(DropReason::NotInTopOrders),
        dropped_out_of_band: count(DropReason::OutOfBand),
        dropped_duplicate: count(DropReason::Duplicate),
        dropped_insignificant: count(DropReason::Insignificant),
        short_chains,
        failed_orders: orders.iter().filter(|o| !o.converged).count(),
    };
    EmaResult {
        orders,
        diagram,
        selected,
        significance,
        dropped,
        residues,
        shapes,
        labels,
        unlabelled,
        multiplicity,
        table: ModalTable { rows },
        summary,
    }
}

/// Channels a spatial-harmonic projection combines: same ring, direction, reference and
/// quantity, at `angles_rad`.
struct RingGroup {
    ring: Ring,
    direction: crate::frf::Direction,
    channels: Vec<usize>,
    angles_rad: Vec<f64>,
    /// Highest wave number with both travelling waves unaliased: (distinct angles − 1)/2.
    n_cap: usize,
    /// An even number of distinct angles also resolves the standing wave of n_cap + 1 (its
    /// forward and backward waves coincide at the sensors).
    nyquist: bool,
    /// Least-squares projection onto [1, e^{−iφ}, e^{+iφ}, .., e^{−i n_cap φ}, e^{+i n_cap φ}]
    /// (and e^{i (n_cap+1) φ} with `nyquist`): columns × channels.
    projection: nalgebra::DMatrix<Complex64>,
}

impl RingGroup {
    fn holds(&self, n: usize) -> bool {
        n <= self.n_cap || (self.nyquist && n == self.n_cap + 1)
    }
    /// One wave only (n = 0 or the Nyquist n): no direction to tell.
    fn single_wave(&self, n: usize) -> bool {
        n == 0 || n > self.n_cap
    }
    fn n_top(&self) -> usize {
        self.n_cap + usize::from(self.nyquist)
    }
    /// Row of [`Self::projection`] of wave number n, forward (e^{−inφ}) or backward.
    fn row(&self, n: usize, forward: bool) -> usize {
        if n == 0 {
            0
        } else if n > self.n_cap {
            2 * self.n_cap + 1
        } else if forward {
            2 * n - 1
        } else {
            2 * n
        }
    }
}

fn ring_groups(set: &FrfSet) -> Vec<RingGroup> {
    let mut groups: Vec<RingGroup> = Vec::new();
    for (c, ch) in set.channels.iter().enumerate() {
        let same = |g: &RingGroup| {
            let first = &set.channels[g.channels[0]];
            g.ring == ch.response.ring
                && g.direction == ch.response.direction
                && first.reference == ch.reference
                && first.quantity == ch.quantity
        };
        let phi = ch.response.angle_deg.to_radians();
        match groups.iter_mut().find(|g| same(g)) {
            Some(g) => {
                g.channels.push(c);
                g.angles_rad.push(phi);
            }
            None => groups.push(RingGroup {
                ring: ch.response.ring,
                direction: ch.response.direction,
                channels: vec![c],
                angles_rad: vec![phi],
                n_cap: 0,
                nyquist: false,
                projection: nalgebra::DMatrix::zeros(0, 0),
            }),
        }
    }
    for g in groups.iter_mut() {
        let mut distinct: Vec<f64> = g
            .angles_rad
            .iter()
            .map(|a| a.to_degrees().rem_euclid(360.0))
            .collect();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        g.n_cap = distinct.len().saturating_sub(1) / 2;
        g.nyquist = distinct.len() >= 2 && distinct.len().is_multiple_of(2);
        let cols = 2 * g.n_cap + 1 + usize::from(g.nyquist);
        let b = nalgebra::DMatrix::<Complex64>::from_fn(g.angles_rad.len(), cols, |i, j| {
            let phi = g.angles_rad[i];
            match j {
                0 => Complex64::new(1.0, 0.0),
                _ if j > 2 * g.n_cap => Complex64::from_polar(1.0, (g.n_cap + 1) as f64 * phi),
                _ => {
                    let n = j.div_ceil(2) as f64;
                    let sign = if j % 2 == 1 { -1.0 } else { 1.0 };
                    Complex64::from_polar(1.0, sign * n * phi)
                }
            }
        });
        g.projection = b
            .pseudo_inverse(1e-10)
            .unwrap_or_else(|_| nalgebra::DMatrix::zeros(cols, g.angles_rad.len()));
    }
    groups
}

/// Identification per circumferential wave number (cyclic symmetry). At every line the FRFs of
/// each ring (same ring, direction, reference and quantity) are projected by least squares onto
/// the travelling waves e^{∓inφ} of every unaliased n (n ≤ (distinct angles − 1)/2, all n at
/// once, so a wave of one n does not leak into another on irregular spacing). On an
/// axisymmetric tyre a mode of wave number n lives in the projections of that n only, so each
/// n is identified on its own few channels (`fit_modes`, orders up to
/// `harmonic_max_order`: the n-th mode of each family and the out-of-band residue, not the
/// whole band's modes): modes of different n at the same frequency (the anti-phase family is
/// nearly n-independent) are no longer merged into one pole, and n is that of the projection.
/// Direction and family come from the projections' residues ([`label_harmonic`]: c₊ vs c₋, belt
/// vs sidewall). A pole found in several n (a tyre that is not axisymmetric) is one mode: it
/// is kept in the n where its residue is largest, and dropped as a duplicate elsewhere when the
/// two frequencies agree within three standard deviations of their scatter over the orders (at
/// least 1e-4 f; the damping is not compared: that of a weak copy is poorly determined). The label quality `n_quality` is the fraction of the projections' energy in the
/// mode's half-power band f(1 ± ζ) that the fit explains; a pole that explains less than
/// 1 − 1/`min_significance`² of it is dropped as insignificant.
pub fn identify_by_harmonics(set: &FrfSet, opts: &EmaOptions) -> Result<EmaResult, IdentError> {
    use crate::frf::Direction as Dir;
    let (_, v) = operating_point(set)?;
    let groups: Vec<RingGroup> = ring_groups(set)
        .into_iter()
        .filter(|g| g.n_top() >= 1)
        .collect();
    let n_top = groups
        .iter()
        .map(|g| g.n_top())
        .max()
        .unwrap_or(0)
        .min(opts.label.n_max);
    if groups.is_empty() {
        return Err(IdentError::Input(
            "spatial harmonics: no ring has responses at three or more distinct angles with one reference".into(),
        ));
    }
    let main_group = |dir: Dir, ring: Ring, n: usize| {
        groups
            .iter()
            .position(|g| g.ring == ring && g.direction == dir && g.holds(n))
    };
    let mut hopts = opts.clone();
    hopts.poles.max_order = opts.harmonic_max_order;
    hopts.poles.min_order = opts.poles.min_order.min(opts.harmonic_max_order);
    struct Candidate {
        n: usize,
        selected: SelectedPole,
        significance: (f64, f64),
        /// (group, c₊, c₋) of every group that holds n.
        coefficients: Vec<(usize, Complex64, Complex64)>,
        quality: f64,
        signal: f64,
    }
    let per_n: Vec<Result<(Vec<Candidate>, Fitted), IdentError>> = (0..=n_top)
        .into_par_iter()
        .map(|n| {
            // Projected channels of this n: (group, forward) per channel.
            let mut meta = Vec::new();
            let mut channels = Vec::new();
            let mut data = Vec::new();
            for (gi, g) in groups.iter().enumerate().filter(|(_, g)| g.holds(n)) {
                let dirs: &[bool] = if g.single_wave(n) {
                    &[true]
                } else {
                    &[true, false]
                };
                for &fw in dirs {
                    let row = g.projection.row(g.row(n, fw));
                    let first = &set.channels[g.channels[0]];
                    let values: Vec<Complex64> = (0..set.freq_hz.len())
                        .map(|k| {
                            g.channels
                                .iter()
                                .enumerate()
                                .map(|(i, &c)| row[i] * set.data[c][k])
                                .sum()
                        })
                        .collect();
                    channels.push(ChannelMeta {
                        name: format!(
                            "{:?} {:?} n={n} {}",
                            g.ring,
                            g.direction,
                            if fw { "e^-inphi" } else { "e^+inphi" }
                        ),
                        response: crate::frf::Point {
                            ring: g.ring,
                            direction: g.direction,
                            angle_deg: 0.0,
                        },
                        reference: first.reference,
                        quantity: first.quantity,
                        pressure_pa: first.pressure_pa,
                        speed_mps: first.speed_mps,
                    });
                    data.push(values);
                    meta.push((gi, fw));
                }
            }
            let hset = FrfSet {
                freq_hz: set.freq_hz.clone(),
                channels,
                data,
            };
            let fitted = match fit_modes(&hset, &hopts) {
                Ok(f) => f,
                Err(IdentError::NoPoles(_)) => {
                    return Ok((
                        vec![],
                        Fitted {
                            orders: vec![],
                            diagram: vec![],
                            selected: vec![],
                            dropped: vec![],
                            short_chains: 0,
                            residues: Residues {
                                poles: vec![],
                                a: vec![],
                                upper: vec![],
                                lower: vec![],
                                fit_error: vec![],
                            },
                            significance: vec![],
                        },
                    ));
                }
                Err(e) => return Err(e),
            };
            let mut out = Vec::new();
            for (r, sp) in fitted.selected.iter().enumerate() {
                let mut coefficients: Vec<(usize, Complex64, Complex64)> = Vec::new();
                for (c, &(gi, fw)) in meta.iter().enumerate() {
                    let a = fitted.residues.a[c][r];
                    match coefficients.iter_mut().find(|x| x.0 == gi) {
                        Some(x) => {
                            if fw {
                                x.1 = a
                            } else {
                                x.2 = a
                            }
                        }
                        None => coefficients.push(if fw {
                            (gi, a, Complex64::default())
                        } else {
                            (gi, Complex64::default(), a)
                        }),
                    }
                }
                for x in coefficients.iter_mut() {
                    if n == 0 {
                        // e^{0}: one constant; c₋ = c₊ marks it standing.
                        x.2 = x.1;
                    } else if groups[x.0].single_wave(n) {
                        // c (−1)^i = c/2 (e^{−inφ} + e^{inφ}) at the sensors: standing.
                        x.1 /= 2.0;
                        x.2 = x.1;
                    }
                }
                let signal = coefficients
                    .iter()
                    .map(|x| x.1.norm_sqr() + x.2.norm_sqr())
                    .sum::<f64>()
                    .sqrt();
                let quality = explained_fraction(&hset, &fitted.residues, sp.pole);
                out.push(Candidate {
                    n,
                    selected: sp.clone(),
                    significance: fitted.significance[r],
                    coefficients,
                    quality,
                    signal,
                });
            }
            Ok((out, fitted))
        })
        .collect();
    let mut candidates = Vec::new();
    let (mut orders, mut diagram_points, mut dropped, mut short_chains) =
        (Vec::new(), Vec::new(), Vec::new(), 0);
    for r in per_n {
        let (c, f) = r?;
        candidates.extend(c);
        orders.extend(f.orders);
        diagram_points.extend(f.diagram);
        dropped.extend(f.dropped);
        short_chains += f.short_chains;
    }
    // A mode must explain its own band: a residual of at most 1/min_significance of the
    // amplitude there (the significance rule of `identify`) leaves at most 1/min_significance²
    // of the energy unexplained. Poles below fit the noise of a projection that holds no mode
    // in that band (e.g. n = 0 of radial sensors: the breathing modes barely move radially).
    let min_explained = 1.0 - 1.0 / (opts.min_significance * opts.min_significance).max(1.0);
    candidates.retain(|c| {
        let keep = c.quality >= min_explained;
        if !keep {
            dropped.push(DroppedPole {
                pole: c.selected.pole,
                orders: c.selected.orders,
                orders_needed: 0,
                first_order: c.selected.first_order,
                last_order: c.selected.last_order,
                reason: DropReason::Insignificant,
            });
        }
        keep
    });
    // One pole found in several n: keep the strongest.
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| candidates[b].signal.total_cmp(&candidates[a].signal));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        let ci = &candidates[i];
        let same = kept.iter().any(|&k| {
            let ck = &candidates[k];
            let df = (ci.selected.pole.freq_hz - ck.selected.pole.freq_hz).abs();
            let tol = (3.0 * ci.selected.freq_std_hz.hypot(ck.selected.freq_std_hz))
                .max(1e-4 * ck.selected.pole.freq_hz);
            ck.n != ci.n && df <= tol
        });
        if same {
            dropped.push(DroppedPole {
                pole: ci.selected.pole,
                orders: ci.selected.orders,
                orders_needed: 0,
                first_order: ci.selected.first_order,
                last_order: ci.selected.last_order,
                reason: DropReason::Duplicate,
            });
        } else {
            kept.push(i);
        }
    }
    kept.sort_by(|&a, &b| {
        candidates[a]
            .selected
            .pole
            .freq_hz
            .total_cmp(&candidates[b].selected.pole.freq_hz)
    });
    if kept.is_empty() {
        return Err(IdentError::NoPoles(format!(
            "no pole is stable over enough model orders in any wave number 0..={n_top} ({} chains dropped)",
            dropped.len()
        )));
    }
    // Residues at the measured channels: each mode's travelling waves evaluated at the
    // channel angles (channels outside the groups, or beyond a group's n_cap, get 0).
    let poles_kept: Vec<Pole> = kept.iter().map(|&i| candidates[i].selected.pole).collect();
    let mut a = vec![vec![Complex64::default(); kept.len()]; set.channels.len()];
    for (r, &i) in kept.iter().enumerate() {
        let cand = &candidates[i];
        let nf = cand.n as f64;
        for &(gi, cp, cm) in &cand.coefficients {
            let g = &groups[gi];
            for (j, &c) in g.channels.iter().enumerate() {
                let phi = g.angles_rad[j];
                a[c][r] = if cand.n == 0 {
                    cp
                } else {
                    cp * Complex64::from_polar(1.0, -nf * phi)
                        + cm * Complex64::from_polar(1.0, nf * phi)
                };
            }
        }
    }
    let mut residues = Residues {
        poles: poles_kept,
        a,
        upper: vec![Complex64::default(); set.channels.len()],
        lower: vec![Complex64::default(); set.channels.len()],
        fit_error: vec![0.0; set.channels.len()],
    };
    for c in 0..set.channels.len() {
        let kp = set.channels[c].quantity.power();
        let (mut num, mut den) = (0.0, 0.0);
        for (k, &f) in set.freq_hz.iter().enumerate() {
            if f <= 0.0 || f < opts.poles.f_lower {
                continue;
            }
            let h = set.data[c][k];
            num += (h - crate::lsfd::reconstruct(&residues, c, kp, f)).norm_sqr();
            den += h.norm_sqr();
        }
        residues.fit_error[c] = (num / den.max(1e-300)).sqrt();
    }
    let labels: Vec<ModeLabel> = kept
        .iter()
        .map(|&i| {
            let cand = &candidates[i];
            let pick = |ring: Ring| {
                [Dir::Radial, Dir::Tangential]
                    .iter()
                    .find_map(|&d| main_group(d, ring, cand.n))
            };
            let coef = |gi: usize| {
                cand.coefficients
                    .iter()
                    .find(|x| x.0 == gi)
                    .map(|x| (x.1, x.2))
            };
            let belt = pick(Ring::Belt);
            let (main, side) = match belt {
                Some(b) => {
                    let d = groups[b].direction;
                    (
                        coef(b),
                        main_group(d, Ring::Sidewall, cand.n).and_then(coef),
                    )
                }
                None => (pick(Ring::Sidewall).and_then(coef), None),
            };
            match main {
                Some(m) => label_harmonic(cand.n, m, side, cand.quality, v, &opts.label),
                None => label_harmonic(
                    cand.n,
                    (Complex64::default(), Complex64::default()),
                    None,
                    0.0,
                    v,
                    &opts.label,
                ),
            }
        })
        .collect();
    let fitted = Fitted {
        orders,
        diagram: diagram_points,
        selected: kept
            .iter()
            .map(|&i| candidates[i].selected.clone())
            .collect(),
        dropped,
        short_chains,
        significance: kept.iter().map(|&i| candidates[i].significance).collect(),
        residues,
    };
    let shapes = shapes(set, &fitted.residues, opts.label.double_mode_ratio);
    Ok(finish(set, fitted, shapes, labels))
}

/// Fraction of the energy of a set's channels in the half-power band f(1 ± ζ) of `pole` (at
/// least ±3 lines) that the residue fit explains: 1 − Σ|H − H_fit|²/Σ|H|², at least 0.
fn explained_fraction(set: &FrfSet, res: &Residues, pole: Pole) -> f64 {
    let half = (pole.damping_ratio * pole.freq_hz).max(3.0 * set.df());
    let (mut num, mut den) = (0.0, 0.0);
    for (k, &f) in set.freq_hz.iter().enumerate() {
        if f <= 0.0 || (f - pole.freq_hz).abs() > half {
            continue;
        }
        for (c, ch) in set.channels.iter().enumerate() {
            let h = set.data[c][k];
            num += (h - crate::lsfd::reconstruct(res, c, ch.quantity.power(), f)).norm_sqr();
            den += h.norm_sqr();
        }
    }
    if den > 0.0 {
        (1.0 - num / den).max(0.0)
    } else {
        0.0
    }
}

/// Relative slack of the monotonicity test: family-2 frequencies of neighbouring n can lie
/// within 0.1 % of each other (sidewall-dominated, nearly n-independent), so a lone mode may
/// sit up to 1 % below its lower-n neighbour and still continue the family.
const MONOTONE_SLACK: f64 = 0.01;

/// Families from frequency order where only one ring is measured (see the module docs):
/// rows with n and without family get one when the evidence is unambiguous. `rotating`: rows
/// are grouped by direction; a standing n = 1 row (the degenerate pair) belongs to both
/// sequences, a row of n > 1 with direction 0 (unresolved, e.g. n = N/2 on N sensors) gets no
/// family: the sequence it continues is unknown.
///
/// 1. Exactly two rows of the same n and direction (resolved, or n = 1): the lower is family
///    1, the higher family 2.
/// 2. Anchor: the lowest row of the lowest n is family 1 (in the model the anti-phase family
///    lies above the whole lower in-phase range).
/// 3. Repeatedly, a lone row takes the family whose sequence in its direction it continues
///    monotonically in n (within `MONOTONE_SLACK`), with at least one row of that family on
///    another n as support, and whose order against the other family at the same n holds;
///    rows for which both or neither family fit stay unlabelled.
pub fn assign_families_by_frequency(rows: &mut [ModalRow], rotating: bool) {
    let open = |r: &ModalRow| r.n.is_some() && r.family.is_none();
    let idx: Vec<usize> = (0..rows.len()).filter(|&i| open(&rows[i])).collect();
    let mut fixed: Vec<(usize, Family)> = Vec::new();
    for &i in &idx {
        let (n, d) = (rows[i].n, rows[i].direction);
        if rotating && d == Direction::Standing && n != Some(1) {
            continue; // direction unresolved: up to four modes share (n, 0)
        }
        let group: Vec<usize> = idx
            .iter()
            .copied()
            .filter(|&j| rows[j].n == n && rows[j].direction == d)
            .collect();
        if group.len() == 2 {
            let (a, b) = (group[0], group[1]);
            let lower = if rows[a].freq_hz <= rows[b].freq_hz {
                a
            } else {
                b
            };
            fixed.push((
                i,
                if i == lower {
                    Family::InPhase
                } else {
                    Family::AntiPhase
                },
            ));
        }
    }
    for (i, f) in &fixed {
        rows[*i].family = Some(*f);
    }
    if let Some(nmin) = rows.iter().filter_map(|r| r.n).min() {
        let lowest = (0..rows.len())
            .filter(|&i| rows[i].n == Some(nmin))
            .min_by(|&a, &b| rows[a].freq_hz.total_cmp(&rows[b].freq_hz));
        if let Some(i) = lowest.filter(|&i| rows[i].family.is_none()) {
            rows[i].family = Some(Family::InPhase);
        }
    }
    for _ in 0..rows.len() {
        let known: Vec<(u32, Direction, Family, f64)> = rows
            .iter()
            .filter_map(|r| Some((r.n?, r.direction, r.family?, r.freq_hz)))
            .collect();
        // Known rows in the sequence of direction `dd`.
        let seq = |kd: Direction, dd: Direction| !rotating || kd == dd || kd == Direction::Standing;
        let fits = |n: u32, dd: Direction, f: f64, fam: Family| -> bool {
            let mut support = false;
            for &(kn, kd, kf, kfreq) in &known {
                if !seq(kd, dd) {
                    continue;
                }
                if kf == fam {
                    if kn < n {
                        if kfreq > f * (1.0 + MONOTONE_SLACK) {
                            return false;
                        }
                        support = true;
                    } else if kn > n {
                        if kfreq < f * (1.0 - MONOTONE_SLACK) {
                            return false;
                        }
                        support = true;
                    }
                } else if kn == n
                    && kd == dd
                    && ((fam == Family::InPhase && kfreq < f)
                        || (fam == Family::AntiPhase && kfreq > f))
                {
                    return false;
                }
            }
            support
        };
        let consistent = |n: u32, d: Direction, f: f64, fam: Family| -> bool {
            if rotating && d == Direction::Standing {
                [Direction::Backward, Direction::Forward]
                    .iter()
                    .any(|&dd| fits(n, dd, f, fam))
            } else {
                fits(n, d, f, fam)
            }
        };
        let mut assign = Vec::new();
        for i in (0..rows.len()).filter(|&i| open(&rows[i])) {
            let (n, d, f) = (rows[i].n.unwrap_or(0), rows[i].direction, rows[i].freq_hz);
            if rotating && d == Direction::Standing && n > 1 {
                continue; // unresolved direction: the sequence it continues is unknown
            }
            match (
                consistent(n, d, f, Family::InPhase),
                consistent(n, d, f, Family::AntiPhase),
            ) {
                (true, false) => assign.push((i, Family::InPhase)),
                (false, true) => assign.push((i, Family::AntiPhase)),
                _ => {}
            }
        }
        if assign.is_empty() {
            break;
        }
        for (i, f) in assign {
            rows[i].family = Some(f);
        }
    }
}
