//! Shared fixtures: GL073A model options, synthetic FRF sets, named tolerances.
#![allow(dead_code)]

use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{ModeKey, structural_frequencies};
use ringtire::modal_table::{ModalRow, ModalTable};
use ringtire::params::{OperatingPoint, TireParams};
use ringtire_ident::frf::{Direction, FrfSet, Point, Quantity, Ring};
use ringtire_ident::synth::{ring_points, synthesize};

/// In-extensible, wheel fixed, fixed frame, N = 8: the paper's Eq. 39 setting (MODEL.md §7.1).
pub fn model_options() -> ModelOptions {
    ModelOptions {
        harmonics: 8,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    }
}

/// Frequency lines 0..=fmax with `lines`+1 points.
pub fn axis(fmax: f64, lines: usize) -> Vec<f64> {
    (0..=lines)
        .map(|k| k as f64 * fmax / lines as f64)
        .collect()
}

/// 16 belt-radial and 16 sidewall-radial sensors, belt-radial excitation at `refs` angles.
pub fn gl073a_frfs(p: &TireParams, op: &OperatingPoint, freq: &[f64], refs: &[f64]) -> FrfSet {
    let mut resp = ring_points(Ring::Belt, Direction::Radial, 16, 0.0);
    resp.extend(ring_points(Ring::Sidewall, Direction::Radial, 16, 0.0));
    let refs: Vec<Point> = refs.iter().map(|a| Point::belt_radial(*a)).collect();
    synthesize(
        p,
        op,
        &model_options(),
        freq,
        &resp,
        &refs,
        Quantity::Accelerance,
    )
    .unwrap()
}

/// Structural modes n = 1..=8 (the 16 measured in the paper) as modal-table rows.
pub fn model_table(p: &TireParams, ops: &[OperatingPoint]) -> ModalTable {
    let mut rows = Vec::new();
    for op in ops {
        let mut keys: Vec<ModeKey> = Vec::new();
        structural_frequencies(p, op, &model_options(), &mut keys);
        for k in keys.iter().filter(|k| k.n >= 1 && k.family.is_structural()) {
            rows.push(ModalRow {
                pressure_pa: op.pressure_pa,
                speed_mps: op.speed_mps,
                n: Some(k.n as u32),
                family: Some(k.family),
                direction: k.direction,
                freq_hz: k.freq_hz,
                damping_ratio: None,
            });
        }
    }
    ModalTable { rows }
}

pub fn nominal() -> OperatingPoint {
    OperatingPoint {
        pressure_pa: 8e5,
        speed_mps: 0.0,
    }
}
