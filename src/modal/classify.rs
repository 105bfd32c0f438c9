//! Family and kind of a mode from its shape (the labels of [`super::Mode`]).

use super::C64;
use crate::harmonic::{DofKind, HarmonicBlock, Trig};
use crate::mode_class::Family;
use nalgebra::DVector;

/// Family and optional special kind of a mode from its real-coordinate shape.
pub(crate) fn classify(
    block: &HarmonicBlock,
    shape: &DVector<C64>,
) -> (Family, Option<&'static str>) {
    // kinetic-energy shares (diagonal of M)
    let mut e_ring = 0.0;
    let mut e_wheel = 0.0;
    let mut e_cav = 0.0;
    for (i, d) in block.dofs.iter().enumerate() {
        let e = block.m[(i, i)] * shape[i].norm_sqr();
        match d.kind {
            DofKind::WheelX | DofKind::WheelY | DofKind::WheelGamma => e_wheel += e,
            DofKind::Cavity => e_cav += e,
            _ => e_ring += e,
        }
    }
    let tot = e_ring + e_wheel + e_cav;
    if e_cav > 0.5 * tot {
        return (Family::Other, Some("cavity"));
    }
    if e_wheel > 0.5 * tot {
        return (Family::Other, Some("wheel"));
    }
    let full = match &block.reduction {
        Some(t) => t.map(|v| C64::new(v, 0.0)) * shape,
        None => shape.clone(),
    };
    // per field: (cos, sin) complex amplitudes
    let mut f = [[C64::new(0.0, 0.0); 2]; 4];
    for (i, d) in block.full_dofs.iter().enumerate() {
        let idx = match d.kind {
            DofKind::BeltR => 0,
            DofKind::BeltT => 1,
            DofKind::SideR => 2,
            DofKind::SideT => 3,
            _ => continue,
        };
        let slot = if d.trig == Trig::Sin { 1 } else { 0 };
        f[idx][slot] = full[i];
    }
    let nf = block.n as f64;
    // extension e = u_r + u_θ' ; u_θ' on (c, s) = n·(s, −c)
    let ext = |r: usize, t: usize| -> (f64, f64) {
        let e0 = f[r][0] + f[t][1] * nf;
        let e1 = f[r][1] - f[t][0] * nf;
        let num = e0.norm_sqr() + e1.norm_sqr();
        let den = f[r][0].norm_sqr()
            + f[r][1].norm_sqr()
            + (f[t][0].norm_sqr() + f[t][1].norm_sqr()) * (nf * nf).max(1.0);
        (num, den)
    };
    let (nb, db) = ext(0, 1);
    let (ns, ds) = ext(2, 3);
    if nb + ns > 0.5 * (db + ds) {
        return (Family::Other, Some("extensional"));
    }
    let mut ip = 0.0;
    for x in 0..2 {
        for (b, sd) in f[x].iter().zip(f[x + 2].iter()) {
            ip += (b.conj() * sd).re;
        }
    }
    let family = if ip >= 0.0 {
        Family::InPhase
    } else {
        Family::AntiPhase
    };
    (family, None)
}
