//! From `ringtire::params::TireParams` to the engine's per-harmonic blocks (fixed frame, MODEL.md §6),
//! taken from the core's `ringtire::harmonic::assemble` (so its extensions reach the engine),
//! including the damping model of `params.damping`.
//!
//! Damping acts on the ring motion *relative to the wheel*: the clamped-wheel ring block gets
//! `C_rr` from the core's `ringtire::damping::damping_matrix` (Rayleigh `αM + βK₀`, or modal
//! `M Φ diag(2ζω) Φᵀ M` over the clamped modes at Ω = 0, K₀ the structural stiffness), and the wheel coordinates w enter through the rigid-body map `T = −K_rr⁻¹ K_rw`
//! (the ring shape that follows the wheel without straining the springs):
//! `C = [[C_rr, −C_rr T], [−Tᵀ C_rr, Tᵀ C_rr T]]`, so rigid motion of tyre and wheel together
//! is undamped. In the fixed frame the rotating-frame damping adds `Ω C D_n` to K̃ (MODEL.md §6).

use crate::blocks::{BlockFrame, Coord, PhysBlock, RingConsts, d_matrix};
use nalgebra::DMatrix;
use ringtire::harmonic::{
    Dof, DofKind, Frame, HarmonicBlock, ModelOptions, Trig, WheelBc, assemble,
};
use ringtire::params::{DampingModel, OperatingPoint, TireParams};

/// Ring constants at pressure `p` (Pa) and model spin `omega` (rad/s, + = counter-clockwise in φ).
pub fn ring_consts(params: &TireParams, pressure_pa: f64, omega: f64) -> RingConsts {
    let g = &params.geometry;
    let r = g.belt_radius_m;
    let rs = g.sidewall_radius_m;
    let chi = params.conventions.chi;
    let rho_b = params.belt.mass_per_length_kg_per_m * r;
    let rho_s = params.sidewall.mass_per_length_kg_per_m * rs;
    let pb = pressure_pa * g.belt_width_m;
    let sig0a = rho_b * omega * omega * r + pb * r; // σ0A = ρAΩ²R² + pbR (Eq. 8)
    let sigs = rho_s * omega * omega * rs; // σs0As = m_sΩ²R_s²
    let ea = params.belt.extensional_stiffness_n;
    let esas = params.sidewall.extensional_stiffness_n;
    let k = params.sidewall_stiffness(pressure_pa); // Eq. 47
    let l1 = params.l1_m();
    let l2 = params.l2_m();
    RingConsts {
        r,
        r_s: rs,
        rho_b,
        rho_s,
        a_b: (ea + chi * sig0a) / r,
        c_b: params.belt.bending_stiffness_n_m2 / r.powi(3),
        a_s: (esas + chi * sigs) / rs,
        c_s: params.sidewall.bending_stiffness_n_m2 / rs.powi(3),
        kap_r1: k.k_sr1 * l1,
        kap_t1: k.k_st1 * l1,
        kap_r2: k.k_sr2 * l2,
        kap_t2: k.k_st2 * l2,
        pb,
        chi,
        ea,
        esas,
        m_w: params.wheel.mass_kg,
        i_w: params.wheel.inertia_kg_m2,
        r_w: params.spring_radius_m(),
        omega,
        beta: 0.0,
        pressure_pa,
    }
}

/// Generalised coordinates of harmonic n as the engine orders them: the core's non-wheel
/// coordinates in the core's order (belt, sidewall, then extension coordinates such as the
/// cavity pair), then the wheel coordinates (n = 0: γ; n = 1: x, z).
pub fn layout(params: &TireParams, n: usize) -> (Vec<(Coord, bool)>, Vec<usize>) {
    let core = core_block(params, 0.0, 0.0, n, Frame::Rotating);
    let perm = permutation(&core.dofs);
    let coords = perm.iter().map(|&i| coord_of(core.dofs[i])).collect();
    (coords, perm)
}

fn coord_of(d: Dof) -> (Coord, bool) {
    let kind = match d.kind {
        DofKind::BeltR => Coord::BeltR,
        DofKind::BeltT => Coord::BeltT,
        DofKind::SideR => Coord::SideR,
        DofKind::SideT => Coord::SideT,
        DofKind::WheelX => Coord::WheelX,
        DofKind::WheelY => Coord::WheelZ,
        DofKind::WheelGamma => Coord::WheelGamma,
        DofKind::Cavity => Coord::Cavity,
    };
    (kind, d.trig == Trig::Sin)
}

fn is_wheel(d: &Dof) -> bool {
    matches!(
        d.kind,
        DofKind::WheelX | DofKind::WheelY | DofKind::WheelGamma
    )
}

/// Engine index i ← core index perm[i]: non-wheel coordinates first, wheel last.
fn permutation(dofs: &[Dof]) -> Vec<usize> {
    let mut p: Vec<usize> = (0..dofs.len()).filter(|&i| !is_wheel(&dofs[i])).collect();
    p.extend((0..dofs.len()).filter(|&i| is_wheel(&dofs[i])));
    p
}

/// The core's block, undamped, wheel free, no hub springs (the engine couples the hub through
/// its inputs), extensible rings.
fn core_block(params: &TireParams, p: f64, omega: f64, n: usize, frame: Frame) -> HarmonicBlock {
    let mut pu = params.clone();
    pu.damping.model = DampingModel::None;
    pu.extensions.hub_compliance = None;
    let op = OperatingPoint {
        pressure_pa: p,
        speed_mps: omega * params.geometry.belt_radius_m,
    };
    let opts = ModelOptions {
        harmonics: n.max(1),
        frame,
        wheel: WheelBc::Free,
        inextensible: false,
    };
    assemble(&pu, &op, &opts, n)
}

fn permuted(a: &DMatrix<f64>, perm: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(perm.len(), perm.len(), |i, j| a[(perm[i], perm[j])])
}

/// Harmonic n with the wheel coordinates included (n = 0: γ; n = 1: x, z), damping per
/// `params.damping` when `damping` is true, in the requested frame.
///
/// M, G and K come from the core's `ringtire::harmonic::assemble` (wheel free, undamped), so
/// every extension the core honours (cavity, sidewall pre-tension, non-uniformity, pressure law)
/// reaches the engine; only the coordinate order differs (wheel coordinates last, see
/// [`layout`]). Only `c.pressure_pa` and `c.omega` of `c` are read. The damping C is the core's
/// damping model on the clamped-wheel block plus the rigid-body wheel map of the module docs.
pub fn block(
    params: &TireParams,
    c: &RingConsts,
    n: usize,
    damping: bool,
    frame: BlockFrame,
) -> PhysBlock {
    let cf = match frame {
        BlockFrame::Rotating => Frame::Rotating,
        BlockFrame::Fixed => Frame::Fixed,
    };
    let core = core_block(params, c.pressure_pa, c.omega, n, cf);
    let perm = permutation(&core.dofs);
    let coords: Vec<(Coord, bool)> = perm.iter().map(|&i| coord_of(core.dofs[i])).collect();
    let m = permuted(&core.m, &perm);
    let g = permuted(&core.g, &perm);
    let mut k = permuted(&core.k, &perm);
    let dim = coords.len();
    let nr = core.dofs.iter().filter(|d| !is_wheel(d)).count();
    let cmat = if damping && params.damping.model != DampingModel::None {
        damping_matrix(params, c.pressure_pa, n, nr, &perm)
    } else {
        DMatrix::zeros(dim, dim)
    };
    if frame == BlockFrame::Fixed && c.omega != 0.0 {
        let d = d_matrix(n, dim);
        k += (&cmat * &d) * c.omega;
    }
    PhysBlock {
        n,
        coords,
        m,
        g,
        c: cmat,
        k,
    }
}

fn damping_matrix(
    params: &TireParams,
    p: f64,
    n: usize,
    nr: usize,
    perm: &[usize],
) -> DMatrix<f64> {
    // K0: rotating-frame structural stiffness at Ω = 0 (as the core's `damping` module).
    let b0 = core_block(params, p, 0.0, n, Frame::Rotating);
    let k0 = permuted(&b0.k, perm);
    let m0 = permuted(&b0.m, perm);
    let dim = k0.nrows();
    let krr = k0.view((0, 0), (nr, nr)).into_owned();
    let mrr = m0.view((0, 0), (nr, nr)).into_owned();
    // The core's damping model on the clamped-wheel block (as `assemble` with WheelBc::Fixed).
    let mut crr = ringtire::damping::damping_matrix(&params.damping, &mrr, &krr);
    if n > 0
        && params.extensions.nonuniformity.is_none()
        && params.damping.model == DampingModel::Modal
    {
        // as the core: project out the round-off of the arbitrary doublet basis, C = ½(C + JᵀCJ)
        let j = d_matrix(1, nr);
        crr = (&crr + j.transpose() * &crr * &j) * 0.5;
    }
    let mut cfull = DMatrix::zeros(dim, dim);
    cfull.view_mut((0, 0), (nr, nr)).copy_from(&crr);
    if dim > nr {
        let krw = k0.view((0, nr), (nr, dim - nr)).into_owned();
        let t = match krr.clone().lu().solve(&krw) {
            Some(x) => -x,
            None => DMatrix::zeros(nr, dim - nr),
        };
        let crw = -(&crr * &t);
        let cww = t.transpose() * &crr * &t;
        cfull.view_mut((0, nr), (nr, dim - nr)).copy_from(&crw);
        cfull
            .view_mut((nr, 0), (dim - nr, nr))
            .copy_from(&crw.transpose());
        cfull
            .view_mut((nr, nr), (dim - nr, dim - nr))
            .copy_from(&cww);
    }
    cfull
}

/// Number of ring (non-wheel) coordinates of a wheel-including block.
pub fn ring_dim(b: &PhysBlock) -> usize {
    b.coords
        .iter()
        .filter(|(k, _)| !matches!(k, Coord::WheelX | Coord::WheelZ | Coord::WheelGamma))
        .count()
}
