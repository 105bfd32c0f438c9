//! Stabilisation diagram over model orders and automatic selection of stable poles.
//!
//! Diagram: a pole at order n is *stable* when the pole of order n−1 nearest in frequency lies
//! within `freq_tol` (relative) in frequency and `damping_tol` (relative) in damping.
//!
//! Selection ([`select_modes`]) tracks every pole through the orders as a *chain*: the poles of
//! order n are paired one-to-one with the chains that ended at orders n−3..n−1 (two orders
//! may be missing), nearest first, when the frequency is within `freq_tol`, the damping within
//! `chain_damping_tol` (relative) and, where per-order shapes are given, the shapes agree
//! (MAC ≥ `mac_min`) unless the pole did not move (within a tenth of both tolerances). One-to-one pairing keeps two close poles of one order in two chains,
//! and the MAC keeps a pole whose shape changed (two modes merged at a low order and split at a
//! higher one) out of the chain of either. A chain is a mode when
//! * it holds poles from at least `min_fraction` of the orders from its first one up to the
//!   highest, at least a tenth of all orders and at least [`MIN_ORDERS`]: not noise that lines
//!   up by chance;
//! * it is present in the top `top_fraction` of the orders: a pole that stops at a lower order
//!   was replaced (a merged pair that splits, a noise pole that moves);
//! * its frequency lies inside the analysis band [f_lower, f_upper]: a pole beyond the last
//!   line models the band edge, not a resonance;
//! * no longer chain with the same frequency (within `cluster_tol`) and the same shape
//!   (MAC ≥ `mac_min`) exists: that is the same mode found twice. Chains that differ in shape
//!   are kept apart, unless their frequencies differ by less than a tenth of the half-power
//!   bandwidth (|Δf| < 0.1 ζ f): one FRF set cannot separate such poles, they are one
//!   (degenerate) pole that the estimator split.
//!
//! The mode's frequency and damping are the medians over the chain's upper half (its highest
//! orders, where the model is richest); the sample standard deviations over the same members
//! are the identification uncertainty `freq_std_hz`, `damping_std`. Chains that fail are
//! returned with the reason ([`DropReason`]).

use crate::error::IdentError;
use crate::lsce::{OrderPoles, Pole};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Stability class of a pole in the diagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stability {
    /// Frequency and damping stable.
    Stable,
    /// Only the frequency is stable.
    Frequency,
    /// Neither (or the first order).
    Unstable,
}

/// One point of the stabilisation diagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiagramPoint {
    pub order: usize,
    pub pole: Pole,
    pub stability: Stability,
}

/// Tolerances of the diagram and of the automatic selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityOptions {
    /// Relative frequency tolerance between consecutive orders (default 0.5 %).
    pub freq_tol: f64,
    /// Relative damping tolerance between consecutive orders (default 5 %).
    pub damping_tol: f64,
    /// Relative frequency gap that separates clusters (default 0.3 %).
    pub cluster_tol: f64,
    /// Fraction of the orders from the chain's first appearance up to the highest order that
    /// must hold a member (default 0.3; at least `MIN_ORDERS`).
    pub min_fraction: f64,
    /// Relative damping tolerance between consecutive members of a chain (default 25 %: the
    /// damping of a noisy FRF scatters far more than its frequency).
    #[serde(default = "default_chain_damping_tol")]
    pub chain_damping_tol: f64,
    /// Minimum MAC between consecutive members of a chain that moved (see the module docs)
    /// and between two chains that are the same mode (default 0.8: per-order shapes carry the
    /// leakage of that order's computational poles; MAC of one clean mode between orders
    /// scatters within 0.85-1).
    #[serde(default = "default_mac_min")]
    pub mac_min: f64,
    /// A chain must hold a pole in this top fraction of the orders (default 0.2, at least two
    /// orders).
    #[serde(default = "default_top_fraction")]
    pub top_fraction: f64,
}

fn default_chain_damping_tol() -> f64 {
    0.25
}
fn default_mac_min() -> f64 {
    0.8
}
fn default_top_fraction() -> f64 {
    0.2
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            freq_tol: 0.005,
            damping_tol: 0.05,
            cluster_tol: 0.003,
            min_fraction: 0.3,
            chain_damping_tol: default_chain_damping_tol(),
            mac_min: default_mac_min(),
            top_fraction: default_top_fraction(),
        }
    }
}

/// Classifies every pole against the previous order.
pub fn diagram(orders: &[OrderPoles], opts: &StabilityOptions) -> Vec<DiagramPoint> {
    let mut out = Vec::new();
    for (i, op) in orders.iter().enumerate() {
        for p in &op.poles {
            let stability = if i == 0 {
                Stability::Unstable
            } else {
                let prev = &orders[i - 1].poles;
                match prev.iter().min_by(|a, b| {
                    (a.freq_hz - p.freq_hz)
                        .abs()
                        .total_cmp(&(b.freq_hz - p.freq_hz).abs())
                }) {
                    Some(q) if (q.freq_hz - p.freq_hz).abs() <= opts.freq_tol * p.freq_hz => {
                        if (q.damping_ratio - p.damping_ratio).abs()
                            <= opts.damping_tol * p.damping_ratio
                        {
                            Stability::Stable
                        } else {
                            Stability::Frequency
                        }
                    }
                    _ => Stability::Unstable,
                }
            };
            out.push(DiagramPoint {
                order: op.order,
                pole: *p,
                stability,
            });
        }
    }
    out
}

/// A selected physical pole with the evidence for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectedPole {
    pub pole: Pole,
    /// Number of distinct orders with a member.
    pub orders: usize,
    /// Relative spread (max−min)/f of the member frequencies.
    pub freq_spread: f64,
    /// Sample standard deviation of the frequency over the chain's upper half (Hz).
    pub freq_std_hz: f64,
    /// Sample standard deviation of the damping ratio over the same members.
    pub damping_std: f64,
    /// Lowest and highest model order of the chain.
    pub first_order: usize,
    pub last_order: usize,
}

/// Why a chain of poles is not a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DropReason {
    /// Too few orders hold a member.
    TooFewOrders,
    /// Absent from the highest orders: replaced by other poles there.
    NotInTopOrders,
    /// Median frequency outside the analysis band.
    OutOfBand,
    /// Same frequency and shape as a longer chain.
    Duplicate,
    /// Its contribution to the FRFs at its own frequency is below the significance limit
    /// (decided by [`crate::ema::identify`] after the residue fit).
    Insignificant,
}

impl DropReason {
    /// Short human-readable reason.
    pub fn describe(self) -> &'static str {
        match self {
            DropReason::TooFewOrders => "stable in too few model orders",
            DropReason::NotInTopOrders => "absent from the highest model orders (replaced)",
            DropReason::OutOfBand => "outside the analysis band",
            DropReason::Duplicate => "same frequency and shape as a longer chain",
            DropReason::Insignificant => "contribution to the FRFs below the significance limit",
        }
    }
}

/// A chain that was not accepted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DroppedPole {
    pub pole: Pole,
    pub orders: usize,
    /// Orders the chain would have needed ([`DropReason::TooFewOrders`]).
    pub orders_needed: usize,
    pub first_order: usize,
    pub last_order: usize,
    pub reason: DropReason,
}

/// Result of [`select_modes`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Selection {
    pub selected: Vec<SelectedPole>,
    /// Chains of at least [`MIN_ORDERS`] orders that were not accepted (shorter ones are
    /// counted in `short_chains` only: they are the bulk of the noise poles).
    pub dropped: Vec<DroppedPole>,
    /// Number of chains shorter than [`MIN_ORDERS`].
    pub short_chains: usize,
}

/// A chain needs members from at least this many distinct orders.
pub const MIN_ORDERS: usize = 5;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn sample_std(v: &[f64]) -> f64 {
    let n = v.len();
    if n < 2 {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / n as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
}

/// Per-order pole shapes for the MAC checks: `shapes[i][k]` is the shape (complex residues
/// over the channels) of pole k of `orders[i]`; an empty inner vector means "no shapes".
pub type OrderShapes = Vec<Vec<Vec<Complex64>>>;

struct Chain {
    /// (order index, pole index) members, ascending in order.
    members: Vec<(usize, usize)>,
}

/// Automatic pole selection by chains over the model orders (see the module docs).
/// `band_hz` = (f_lower, f_upper) of the analysis; `shapes` (same layout as `orders`) enables
/// the MAC checks.
pub fn select_modes(
    orders: &[OrderPoles],
    shapes: Option<&OrderShapes>,
    band_hz: (f64, f64),
    opts: &StabilityOptions,
) -> Selection {
    let chains = link_chains(orders, shapes, opts);
    let mut out = Selection::default();
    let accepted = judge_chains(&chains, orders, band_hz, opts, &mut out);
    out.selected = drop_duplicates(accepted, shapes, opts, &mut out.dropped);
    out.selected
        .sort_by(|a, b| a.pole.freq_hz.total_cmp(&b.pole.freq_hz));
    out.dropped
        .sort_by(|a, b| a.pole.freq_hz.total_cmp(&b.pole.freq_hz));
    out
}

/// The shape of pole k of `orders[i]`, if `shapes` holds a non-empty one.
fn shape_of(shapes: Option<&OrderShapes>, i: usize, k: usize) -> Option<&Vec<Complex64>> {
    shapes
        .and_then(|s| s.get(i))
        .and_then(|o| o.get(k))
        .filter(|v| !v.is_empty())
}

/// Whether the shapes of two (order index, pole index) poles agree (MAC ≥ `mac_min`); true
/// when either has no shape.
fn shapes_agree(
    shapes: Option<&OrderShapes>,
    a: (usize, usize),
    b: (usize, usize),
    mac_min: f64,
) -> bool {
    match (shape_of(shapes, a.0, a.1), shape_of(shapes, b.0, b.1)) {
        (Some(x), Some(y)) => crate::lsfd::mac(x, y) >= mac_min,
        _ => true,
    }
}

/// Links the poles of successive orders into chains: each order's poles continue the chains
/// that ended at most three orders before (cheapest link first, one pole per chain), the
/// others start chains of their own.
fn link_chains(
    orders: &[OrderPoles],
    shapes: Option<&OrderShapes>,
    opts: &StabilityOptions,
) -> Vec<Chain> {
    let mut chains: Vec<Chain> = Vec::new();
    for (i, op) in orders.iter().enumerate() {
        // Candidate links (cost, chain, pole) to chains that ended at i−3..i−1.
        let mut cand: Vec<(f64, usize, usize)> = Vec::new();
        for (ci, ch) in chains.iter().enumerate() {
            let &(li, lk) = ch.members.last().expect("chains are never empty");
            if li + 3 < i || li >= i {
                continue;
            }
            let q = orders[li].poles[lk];
            for (k, p) in op.poles.iter().enumerate() {
                let df = (p.freq_hz - q.freq_hz).abs() / p.freq_hz;
                let dz = (p.damping_ratio - q.damping_ratio).abs() / p.damping_ratio;
                // A pole that did not move (1/10 of both tolerances) continues its chain
                // whatever its shape estimate does: the residues of one mode are perturbed by
                // the computational poles of the order, its pole is not.
                let unmoved = df <= 0.1 * opts.freq_tol && dz <= 0.1 * opts.chain_damping_tol;
                if df <= opts.freq_tol
                    && dz <= opts.chain_damping_tol
                    && (unmoved || shapes_agree(shapes, (li, lk), (i, k), opts.mac_min))
                {
                    // Frequency first; a skipped order costs a little more.
                    let gap = (i - li - 1) as f64 * opts.freq_tol;
                    cand.push((df + 0.1 * dz * opts.freq_tol + gap, ci, k));
                }
            }
        }
        cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut chain_used = vec![false; chains.len()];
        let mut pole_used = vec![false; op.poles.len()];
        for (_, ci, k) in cand {
            if !chain_used[ci] && !pole_used[k] {
                chain_used[ci] = true;
                pole_used[k] = true;
                chains[ci].members.push((i, k));
            }
        }
        for (k, used) in pole_used.iter().enumerate() {
            if !used {
                chains.push(Chain {
                    members: vec![(i, k)],
                });
            }
        }
    }
    chains
}

/// A chain that passed [`judge_chains`], before the duplicate check.
struct Accepted {
    sel: SelectedPole,
    /// Order index of its last member.
    last_idx: usize,
    /// (order index, pole index) of the member whose shape stands for the chain.
    rep: (usize, usize),
}

/// Estimates each chain's pole from the upper half of its members and accepts it, or drops it
/// into `out.dropped` (too few orders, absent from the top orders, out of band); chains
/// shorter than [`MIN_ORDERS`] are only counted in `out.short_chains`.
fn judge_chains(
    chains: &[Chain],
    orders: &[OrderPoles],
    band_hz: (f64, f64),
    opts: &StabilityOptions,
    out: &mut Selection,
) -> Vec<Accepted> {
    let m = orders.len();
    let top = ((opts.top_fraction * m as f64).ceil() as usize).clamp(2.min(m), m.max(1));
    let (f_lo, f_hi) = band_hz;
    let mut accepted: Vec<Accepted> = Vec::new();
    for ch in chains {
        let n = ch.members.len();
        if n < MIN_ORDERS {
            out.short_chains += 1;
            continue;
        }
        let first = ch.members[0].0;
        let last = ch.members[n - 1].0;
        // The upper half of the chain (at least MIN_ORDERS members) gives the estimate.
        let upper = &ch.members[n.saturating_sub((n / 2).max(MIN_ORDERS))..];
        let fs: Vec<f64> = upper
            .iter()
            .map(|&(i, k)| orders[i].poles[k].freq_hz)
            .collect();
        let zs: Vec<f64> = upper
            .iter()
            .map(|&(i, k)| orders[i].poles[k].damping_ratio)
            .collect();
        let all_f: Vec<f64> = ch
            .members
            .iter()
            .map(|&(i, k)| orders[i].poles[k].freq_hz)
            .collect();
        let (fm, zm) = (median(&mut fs.clone()), median(&mut zs.clone()));
        let spread = (all_f.iter().cloned().fold(f64::MIN, f64::max)
            - all_f.iter().cloned().fold(f64::MAX, f64::min))
            / fm;
        // Counted from the chain's first order (a mode needs a model order above the number
        // of modes below it to appear at all), and at least a tenth of all orders: noise
        // poles line up over a few of the highest orders.
        let need = ((opts.min_fraction * (m - first) as f64).ceil() as usize)
            .max(m.div_ceil(10))
            .max(MIN_ORDERS);
        let pole = Pole::from_freq_damping(fm, zm);
        let reason = if n < need {
            Some(DropReason::TooFewOrders)
        } else if last + top < m {
            Some(DropReason::NotInTopOrders)
        } else if !(fm >= f_lo && fm <= f_hi) {
            Some(DropReason::OutOfBand)
        } else {
            None
        };
        let (first_order, last_order) = (orders[first].order, orders[last].order);
        match reason {
            Some(reason) => out.dropped.push(DroppedPole {
                pole,
                orders: n,
                orders_needed: need,
                first_order,
                last_order,
                reason,
            }),
            None => accepted.push(Accepted {
                sel: SelectedPole {
                    pole,
                    orders: n,
                    freq_spread: spread,
                    freq_std_hz: sample_std(&fs),
                    damping_std: sample_std(&zs),
                    first_order,
                    last_order,
                },
                last_idx: last,
                rep: *upper.last().expect("upper half is not empty"),
            }),
        }
    }
    accepted
}

/// Keeps, longest chain first, the accepted chains that are not a duplicate of a kept one
/// (unresolved in frequency, or within `cluster_tol` with agreeing shapes); the duplicates
/// go to `dropped`.
fn drop_duplicates(
    mut accepted: Vec<Accepted>,
    shapes: Option<&OrderShapes>,
    opts: &StabilityOptions,
    dropped: &mut Vec<DroppedPole>,
) -> Vec<SelectedPole> {
    accepted.sort_by(|a, b| {
        b.sel
            .orders
            .cmp(&a.sel.orders)
            .then(b.last_idx.cmp(&a.last_idx))
    });
    let mut kept: Vec<Accepted> = Vec::new();
    for c in accepted {
        let dup = kept.iter().any(|k| {
            let df = (k.sel.pole.freq_hz - c.sel.pole.freq_hz).abs();
            let f = c.sel.pole.freq_hz;
            let unresolved = df < 0.1 * c.sel.pole.damping_ratio.min(k.sel.pole.damping_ratio) * f;
            unresolved
                || (df <= opts.cluster_tol * f && shapes_agree(shapes, k.rep, c.rep, opts.mac_min))
        });
        if dup {
            dropped.push(DroppedPole {
                pole: c.sel.pole,
                orders: c.sel.orders,
                orders_needed: 0,
                first_order: c.sel.first_order,
                last_order: c.sel.last_order,
                reason: DropReason::Duplicate,
            });
        } else {
            kept.push(c);
        }
    }
    kept.into_iter().map(|c| c.sel).collect()
}

/// [`select_modes`] without shapes over the whole band: the selected poles, or an error when
/// none is found.
pub fn select_poles(
    orders: &[OrderPoles],
    opts: &StabilityOptions,
) -> Result<Vec<SelectedPole>, IdentError> {
    let sel = select_modes(orders, None, (0.0, f64::INFINITY), opts);
    if sel.selected.is_empty() {
        return Err(no_poles(orders, &sel));
    }
    Ok(sel.selected)
}

/// The error when no chain became a mode.
pub fn no_poles(orders: &[OrderPoles], sel: &Selection) -> IdentError {
    let failed = orders.iter().filter(|o| !o.converged).count();
    IdentError::NoPoles(format!(
        "no pole is stable over enough model orders ({} orders, {} of them failed; {} chains dropped, {} shorter than {MIN_ORDERS} orders)",
        orders.len(),
        failed,
        sel.dropped.len(),
        sel.short_chains
    ))
}
