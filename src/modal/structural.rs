//! The fitters' fast path: undamped frequencies and labels without shapes, falling back to
//! [`super::modes`] where the fast solver does not apply.

use super::{C64, ModeKey, block_modes, fast};
use crate::harmonic::{DofKind, HarmonicBlock, ModelOptions, assemble, wheel_present};
use crate::params::{OperatingPoint, TireParams};
use nalgebra::DVector;

/// Frequency, label and structural energy share of one mode ([`structural_modes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructuralMode {
    /// n, family, direction and frequency as in [`structural_frequencies`].
    pub key: ModeKey,
    /// Share of the modal kinetic energy (diagonal of M, as the family classifier weighs it) in
    /// the belt and sidewall coordinates [-]: 1 without wheel or cavity DOFs, < 0.5 for a wheel
    /// or cavity mode (`Family::Other`).
    pub structural_fraction: f64,
}

/// Fast path for fitters: undamped frequencies and labels of all harmonics into `out` (cleared
/// first), sorted by (n, frequency) like [`modes`].
///
/// For the axisymmetric model with the wheel fixed and no cavity (the paper's model, extensible
/// or not) each harmonic is solved in real arithmetic: the phase change z = diag(1, i, 1, i)·z'
/// makes the complex form real symmetric, Ω = 0 is a symmetric eigenproblem and Ω ≠ 0 the
/// Hermitian-definite linearisation (K' ≻ 0) with fixed-size matrices and no heap use; families
/// are then labelled by order within each n and direction (f_n1 < f_n2 < extensional), which is
/// what the shape classifier of [`modes`] gives for these models (tested). In-extensible at
/// Ω = 0, the other models (hub compliance or wheel free, cavity, nonuniformity) are still real
/// symmetric problems of at most 4 coordinates per cos/sin member, solved with eigenvectors by
/// Jacobi rotations and labelled by the classifier's rules (tested against [`modes`]).
/// Otherwise (extensible with those models, Ω ≠ 0 with them, or K' not positive definite) the
/// harmonic goes through [`block_modes`] with damping switched off.
pub fn structural_frequencies(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    out: &mut Vec<ModeKey>,
) {
    out.clear();
    structural_impl(params, op, opts, &mut |k, _| out.push(k));
}

/// [`structural_frequencies`] with each mode's structural kinetic-energy share (for a fitter
/// that must tell structural from wheel/cavity modes quantitatively).
pub fn structural_modes(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    out: &mut Vec<StructuralMode>,
) {
    out.clear();
    structural_impl(params, op, opts, &mut |key, structural_fraction| {
        out.push(StructuralMode {
            key,
            structural_fraction,
        })
    });
}

fn structural_impl(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    push: &mut dyn FnMut(ModeKey, f64),
) {
    if params.validate().is_err() || op.validate().is_err() {
        return;
    }
    let simple = !wheel_present(params, opts)
        && params.extensions.cavity.is_none()
        && params.extensions.nonuniformity.is_none();
    let mut undamped: Option<TireParams> = None;
    let mut scratch: Vec<ModeKey> = Vec::with_capacity(8);
    for n in 0..=opts.harmonics {
        if simple {
            // scratch: a harmonic that falls back must not leave partial results behind
            scratch.clear();
            if fast::harmonic(params, op, opts, n, &mut scratch) {
                for &k in &scratch {
                    push(k, 1.0);
                }
                continue;
            }
        }
        if !simple && fast::inextensible_static(params, op, opts, n, push) {
            continue;
        }
        let p = match params.damping.model {
            crate::params::DampingModel::None => params,
            _ => &*undamped.get_or_insert_with(|| {
                let mut p = params.clone();
                p.damping.model = crate::params::DampingModel::None;
                p
            }),
        };
        let block = assemble(p, op, opts, n);
        if let Ok(ms) = block_modes(&block) {
            for m in &ms {
                push(
                    ModeKey {
                        n: m.n,
                        family: m.family,
                        direction: m.direction,
                        freq_hz: m.freq_hz,
                    },
                    structural_share(&block, &m.shape),
                );
            }
        }
    }
}

/// Share of Σ M_ii |shape_i|² in belt and sidewall coordinates (the weights of [`classify`]).
pub(super) fn structural_share(block: &HarmonicBlock, shape: &DVector<C64>) -> f64 {
    let (mut ring, mut tot) = (0.0, 0.0);
    for (i, d) in block.dofs.iter().enumerate() {
        let e = block.m[(i, i)] * shape[i].norm_sqr();
        tot += e;
        if matches!(
            d.kind,
            DofKind::BeltR | DofKind::BeltT | DofKind::SideR | DofKind::SideT
        ) {
            ring += e;
        }
    }
    if tot > 0.0 { ring / tot } else { 1.0 }
}
