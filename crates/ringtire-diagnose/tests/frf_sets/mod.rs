//! Synthetic FRF sets for the FRF-input tests.

use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::params::{OperatingPoint, TireParams};
use ringtire_ident::frf::{Direction, FrfSet, Point, Quantity, Ring};
use ringtire_ident::synth::{add_noise, ring_points, synthesize};

/// Point accelerance FRF sets of `params` at rest at each of `pressures` (fixed wheel,
/// inextensible ring, n ≤ 8), with relative complex noise `noise` (× channel rms) seeded
/// `seed + index`. 0-400 Hz in 2048 steps covers n = 1..8 of both families; 16 belt + 16
/// sidewall radial sensors resolve n ≤ 7 unaliased (the labeller's wave-number fit); the drive
/// point is the belt at 0°.
pub fn synthetic_frf_sets(
    params: &TireParams,
    pressures: &[f64],
    noise: f64,
    seed: u64,
) -> Vec<FrfSet> {
    let opts = ModelOptions {
        harmonics: 8,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let freq: Vec<f64> = (0..=2048).map(|k| k as f64 * 400.0 / 2048.0).collect();
    let mut resp = ring_points(Ring::Belt, Direction::Radial, 16, 0.0);
    resp.extend(ring_points(Ring::Sidewall, Direction::Radial, 16, 0.0));
    pressures
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let op = OperatingPoint {
                pressure_pa: p,
                speed_mps: 0.0,
            };
            let mut s = synthesize(
                params,
                &op,
                &opts,
                &freq,
                &resp,
                &[Point::belt_radial(0.0)],
                Quantity::Accelerance,
            )
            .unwrap();
            add_noise(&mut s, noise, seed + i as u64);
            s
        })
        .collect()
}
