//! FRFs of the core model for twin experiments and tests: per harmonic n,
//! q(ω) = [K − ω²M + iω(G + C)]⁻¹ Q with the belt load vector Q of the reference point, and the
//! response u(φ) = output_row(kind, φ)·q, summed over n = 0..=N. This is the exact FRF of the
//! assembled model (`ringtire::harmonic`, MODEL.md §5-6), not a modal truncation.
//!
//! Private adapter: the core's `frf` module was not available when this crate was written; it
//! uses only `harmonic::{assemble, belt_load_vector, output_row}` from the core contract.

use crate::frf::{ChannelMeta, Direction, FrfSet, Point, Quantity, Ring};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use ringtire::harmonic::{DofKind, ModelOptions, assemble, belt_load_vector, output_row};
use ringtire::params::{OperatingPoint, TireParams};
use std::f64::consts::PI;

fn kind_of(p: &Point) -> DofKind {
    match (p.ring, p.direction) {
        (Ring::Belt, Direction::Radial) => DofKind::BeltR,
        (Ring::Belt, Direction::Tangential) => DofKind::BeltT,
        (Ring::Sidewall, Direction::Radial) => DofKind::SideR,
        (Ring::Sidewall, Direction::Tangential) => DofKind::SideT,
    }
}

/// FRFs of `responses` to a unit force at the belt point `reference` on the lines `freq_hz`.
/// Channels are named `<b|s><r|t><angle>_<ref angle>`. A sidewall reference is rejected.
pub fn synthesize(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    freq_hz: &[f64],
    responses: &[Point],
    references: &[Point],
    quantity: Quantity,
) -> Result<FrfSet, String> {
    params.validate().map_err(|e| e.to_string())?;
    if references.iter().any(|r| r.ring != Ring::Belt) {
        return Err("synthesize: only belt excitation points are supported".into());
    }
    let mut data =
        vec![vec![Complex64::new(0.0, 0.0); freq_hz.len()]; responses.len() * references.len()];
    for n in 0..=opts.harmonics {
        let b = assemble(params, op, opts, n);
        let dim = b.m.nrows();
        let loads: Vec<DVector<f64>> = references
            .iter()
            .map(|r| {
                let (fr, ft) = match r.direction {
                    Direction::Radial => (1.0, 0.0),
                    Direction::Tangential => (0.0, 1.0),
                };
                belt_load_vector(&b, fr, ft, r.angle_deg.to_radians(), 0.0)
            })
            .collect();
        let rows: Vec<DVector<f64>> = responses
            .iter()
            .map(|p| output_row(&b, kind_of(p), p.angle_deg.to_radians()))
            .collect();
        for (k, f) in freq_hz.iter().enumerate() {
            let w = 2.0 * PI * f;
            let d = DMatrix::from_fn(dim, dim, |i, j| {
                Complex64::new(
                    b.k[(i, j)] - w * w * b.m[(i, j)],
                    w * (b.g[(i, j)] + b.c[(i, j)]),
                )
            });
            let lu = d.lu();
            for (jr, load) in loads.iter().enumerate() {
                let rhs = load.map(|v| Complex64::new(v, 0.0));
                let Some(q) = lu.solve(&rhs) else { continue };
                for (ir, row) in rows.iter().enumerate() {
                    let u: Complex64 = row.iter().zip(q.iter()).map(|(a, b)| b * *a).sum();
                    data[jr * responses.len() + ir][k] += u;
                }
            }
        }
    }
    let mut channels = Vec::new();
    for r in references {
        for p in responses {
            let ring = if p.ring == Ring::Belt { 'b' } else { 's' };
            let dir = if p.direction == Direction::Radial {
                'r'
            } else {
                't'
            };
            channels.push(ChannelMeta {
                name: format!(
                    "{ring}{dir}{:03}_{:03}",
                    p.angle_deg.round() as i64,
                    r.angle_deg.round() as i64
                ),
                response: *p,
                reference: *r,
                quantity,
                pressure_pa: op.pressure_pa,
                speed_mps: op.speed_mps,
            });
        }
    }
    let kp = quantity.power();
    for row in data.iter_mut() {
        for (k, v) in row.iter_mut().enumerate() {
            *v *= Complex64::new(0.0, 2.0 * PI * freq_hz[k]).powi(kp);
        }
    }
    Ok(FrfSet {
        freq_hz: freq_hz.to_vec(),
        channels,
        data,
    })
}

/// `count` equally spaced angles from `start_deg` on one ring and direction.
pub fn ring_points(ring: Ring, direction: Direction, count: usize, start_deg: f64) -> Vec<Point> {
    (0..count)
        .map(|i| Point {
            ring,
            direction,
            angle_deg: start_deg + 360.0 * i as f64 / count as f64,
        })
        .collect()
}

/// Adds complex Gaussian noise of relative level `level` (× the channel's RMS magnitude),
/// seeded (ChaCha8), Box-Muller.
pub fn add_noise(set: &mut FrfSet, level: f64, seed: u64) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for row in set.data.iter_mut() {
        let rms = (row.iter().map(|v| v.norm_sqr()).sum::<f64>() / row.len().max(1) as f64).sqrt();
        for v in row.iter_mut() {
            let (u1, u2): (f64, f64) = (rng.r#gen::<f64>().max(1e-300), rng.r#gen());
            let r = (-2.0 * u1.ln()).sqrt() * level * rms / std::f64::consts::SQRT_2;
            *v += Complex64::from_polar(r, 2.0 * PI * u2);
        }
    }
}
