//! Types of the per-harmonic blocks (MODEL.md §5.2, MODEL.md §5.3, MODEL.md §6): the coordinate labels, the frame, the
//! lumped ring constants of an operating point and the M, G, C, K container [`PhysBlock`], plus
//! the fixed-frame derivative map D_n. The matrices themselves come from the core's
//! `ringtire::harmonic::assemble` through [`crate::model::block`]. Everything is per radian of the
//! Lagrangian (MODEL.md §1): generalised forces are virtual work per generalised coordinate, e.g. a radial
//! point force F at angle φ0 gives F·[cos nφ0, sin nφ0] on (ur_c, ur_s) (MODEL.md §5.1).

use nalgebra::DMatrix;

/// What a generalised coordinate is. Pairs are `(cos nφ, sin nφ)` coefficients; n = 0 has one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coord {
    /// Belt radial displacement u_r (m).
    BeltR,
    /// Belt tangential displacement u_θ (m), positive counter-clockwise.
    BeltT,
    /// Sidewall radial displacement u_sr (m).
    SideR,
    /// Sidewall tangential displacement u_sθ (m).
    SideT,
    /// Wheel centre displacement along fixed X (rotating x* in the rotating frame) (m).
    WheelX,
    /// Wheel centre displacement along fixed Z (paper's y) (m).
    WheelZ,
    /// Extra wheel rotation γ (rad), counter-clockwise (about −Y).
    WheelGamma,
    /// Cavity acoustic coordinate a (m, belt-radial equivalent), core extension.
    Cavity,
}

/// Frame of the generalised coordinates (MODEL.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlockFrame {
    /// Material angle θ (co-rotating with the wheel).
    Rotating,
    /// Fixed angle φ = θ + Ωt.
    Fixed,
}

/// Lumped constants of the Lagrangian per radian (MODEL.md §5.2 abbreviations) at one operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingConsts {
    /// Belt radius R (m).
    pub r: f64,
    /// Sidewall radius R_s (m).
    pub r_s: f64,
    /// Belt mass per radian ρ_b = ρA·R (kg/rad).
    pub rho_b: f64,
    /// Sidewall mass per radian ρ_s = m_s·R_s (kg/rad).
    pub rho_s: f64,
    /// Belt membrane stiffness a_b = (EA + χσ0A)/R (N/m per rad).
    pub a_b: f64,
    /// Belt bending c_b = EI/R³ (N/m per rad).
    pub c_b: f64,
    /// Sidewall membrane a_s = (E_sA_s + χσs0As)/R_s.
    pub a_s: f64,
    /// Sidewall bending c_s = E_sI_s/R_s³.
    pub c_s: f64,
    /// Spring constants per radian κ = k·L (N/m per rad): belt–sidewall radial, tangential.
    pub kap_r1: f64,
    /// κ_t1 = k_sθ1·L1.
    pub kap_t1: f64,
    /// κ_r2 = k_sr2·L2 (sidewall–wheel radial).
    pub kap_r2: f64,
    /// κ_t2 = k_sθ2·L2.
    pub kap_t2: f64,
    /// Inflation pressure times belt width p·b (N/m).
    pub pb: f64,
    /// Strain convention χ (0 = printed Eq. 17, 1 = Eq. 7), MODEL.md §1.
    pub chi: f64,
    /// EA (N) and E_sA_s (N), needed for the n = 0 terms.
    pub ea: f64,
    /// E_sA_s (N).
    pub esas: f64,
    /// Wheel mass m_w (kg) and inertia I_w (kg·m²).
    pub m_w: f64,
    /// I_w (kg·m²).
    pub i_w: f64,
    /// Radius r_w at which k_sθ2 acts on the wheel (m).
    pub r_w: f64,
    /// Spin Ω of the model frame (rad/s), positive counter-clockwise in φ.
    pub omega: f64,
    /// Stiffness-proportional damping β (s): C = β·K(Ω = 0). Zero disables damping.
    pub beta: f64,
    /// Inflation pressure these constants were built for (Pa).
    pub pressure_pa: f64,
}

/// One harmonic block with its coordinates; matrices are square of size `coords.len()`.
#[derive(Clone, Debug)]
pub struct PhysBlock {
    /// Harmonic number n.
    pub n: usize,
    /// Coordinates with their trig part (true = sin).
    pub coords: Vec<(Coord, bool)>,
    /// Mass matrix (kg).
    pub m: DMatrix<f64>,
    /// Gyroscopic matrix, skew (kg/s).
    pub g: DMatrix<f64>,
    /// Damping matrix, symmetric (kg/s).
    pub c: DMatrix<f64>,
    /// Stiffness (N/m); in the fixed frame including Ω G D and Ω² M D² and Ω C D (MODEL.md §6).
    pub k: DMatrix<f64>,
}

impl PhysBlock {
    /// Number of generalised coordinates.
    pub fn dim(&self) -> usize {
        self.coords.len()
    }
    /// Index of a coordinate (kind, is-sin).
    pub fn index(&self, kind: Coord, sin: bool) -> Option<usize> {
        self.coords.iter().position(|&(k, s)| k == kind && s == sin)
    }
}

fn set_pair(m: &mut DMatrix<f64>, i: usize, j: usize, alpha: f64, beta: f64) {
    // 2×2 block αI + βJ at (i, j), J = [[0, 1], [−1, 0]].
    m[(i, j)] += alpha;
    m[(i + 1, j + 1)] += alpha;
    m[(i, j + 1)] += beta;
    m[(i + 1, j)] -= beta;
}

/// D_n = blockdiag(nJ) over all (c, s) pairs (zero for n = 0).
pub fn d_matrix(n: usize, dim: usize) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(dim, dim);
    if n > 0 {
        for p in 0..dim / 2 {
            set_pair(&mut d, 2 * p, 2 * p, 0.0, n as f64);
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model;
    use ringtire::params::TireParams;

    /// The engine's blocks (`model::block`, the production path) of the standard tyre at the
    /// reference pressure, rolling (Ω = 25.6 rad/s), undamped.
    fn fixed_block(n: usize) -> (PhysBlock, RingConsts) {
        let p = TireParams::gl073a();
        let rc = model::ring_consts(&p, p.pressure_law.reference_pressure_pa, 25.641);
        (model::block(&p, &rc, n, false, BlockFrame::Fixed), rc)
    }

    /// MODEL.md §6: undamped, the fixed-frame K̃ = K + Ω G D + Ω² M D² stays symmetric and G̃ skew
    /// (to 1e-12 of their largest entry: sums of a few products of entries of that size).
    #[test]
    fn fixed_frame_keeps_symmetry_and_skew() {
        for n in 0..5 {
            let (b, _) = fixed_block(n);
            let ks = (&b.k - b.k.transpose()).abs().max();
            let gs = (&b.g + b.g.transpose()).abs().max();
            assert!(ks <= 1e-12 * b.k.abs().max(), "n={n} K asym {ks}");
            assert!(
                gs <= 1e-12 * b.g.abs().max().max(1.0),
                "n={n} G not skew {gs}"
            );
        }
    }

    /// MODEL.md §6: for the wheel (n = 1, x and z), G̃ = 0 and K̃ = π(κ_r2 + κ_t2) I: the spinning
    /// sidewall springs act on the axle like a plain isotropic spring (1e-9 relative).
    #[test]
    fn fixed_frame_wheel_is_plain_axle() {
        let (b, c) = fixed_block(1);
        let w = b.index(Coord::WheelX, false).unwrap();
        assert_eq!(b.index(Coord::WheelZ, false), Some(w + 1));
        let kw = std::f64::consts::PI * (c.kap_r2 + c.kap_t2);
        assert!(
            (b.k[(w, w)] - kw).abs() < 1e-9 * kw,
            "{} vs {kw}",
            b.k[(w, w)]
        );
        assert!((b.k[(w + 1, w + 1)] - kw).abs() < 1e-9 * kw);
        assert!(b.k[(w, w + 1)].abs() < 1e-9 * kw);
        assert!(b.g[(w, w + 1)].abs() < 1e-9);
    }
}
