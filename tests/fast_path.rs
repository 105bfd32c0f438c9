//! The fitters' fast path gives the same frequencies and labels as the full eigen-analysis.

use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{ModeKey, modes, structural_frequencies};
use ringtire::params::{DampingModel, OperatingPoint, TireParams};
use ringtire::{Direction, Family};

fn compare(p: &TireParams, op: &OperatingPoint, opts: &ModelOptions) {
    let mut q = p.clone();
    q.damping.model = DampingModel::None;
    let full: Vec<ModeKey> = modes(&q, op, opts)
        .iter()
        .map(|m| ModeKey {
            n: m.n,
            family: m.family,
            direction: m.direction,
            freq_hz: m.freq_hz,
        })
        .collect();
    let mut fast = Vec::new();
    // the fast path ignores damping: pass the damped parameter set on purpose
    structural_frequencies(p, op, opts, &mut fast);
    // ties (n = 1 in the fixed frame has no split) may come in either order: sort by labels
    let key = |m: &ModeKey| (m.n, m.family, m.direction);
    let mut full = full;
    full.sort_by(|a, b| key(a).cmp(&key(b)).then(a.freq_hz.total_cmp(&b.freq_hz)));
    fast.sort_by(|a, b| key(a).cmp(&key(b)).then(a.freq_hz.total_cmp(&b.freq_hz)));
    assert_eq!(
        full.len(),
        fast.len(),
        "{op:?} {opts:?}\nfull {full:?}\nfast {fast:?}"
    );
    for (a, b) in full.iter().zip(fast.iter()) {
        assert_eq!(
            (a.n, a.family, a.direction),
            (b.n, b.family, b.direction),
            "{op:?} {opts:?}: {a:?} vs {b:?}"
        );
        assert!(
            ((a.freq_hz - b.freq_hz) / a.freq_hz).abs() < 1e-8,
            "{op:?} {opts:?}: {a:?} vs {b:?}"
        );
    }
}

#[test]
fn fast_path_equals_modes() {
    let p = TireParams::gl073a();
    let mut p2 = p.clone();
    p2.set_symbol("eta_s", 0.3).unwrap();
    p2.set_symbol("AA2", 2e-6).unwrap();
    for params in [&p, &p2] {
        for speed in [0.0, 60.0 / 3.6, 30.0] {
            for pressure in [0.3e6, 0.8e6] {
                let op = OperatingPoint {
                    pressure_pa: pressure,
                    speed_mps: speed,
                };
                for frame in [Frame::Rotating, Frame::Fixed] {
                    for inextensible in [false, true] {
                        for wheel in [WheelBc::Fixed, WheelBc::Free] {
                            compare(
                                params,
                                &op,
                                &ModelOptions {
                                    harmonics: 16,
                                    frame,
                                    wheel,
                                    inextensible,
                                },
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn fast_path_rejects_invalid_input_without_panicking() {
    let mut p = TireParams::gl073a();
    p.belt.mass_per_length_kg_per_m = f64::NAN;
    let mut out = vec![ModeKey {
        n: 0,
        family: Family::Other,
        direction: Direction::Standing,
        freq_hz: 1.0,
    }];
    structural_frequencies(
        &p,
        &OperatingPoint::nominal(&TireParams::gl073a()),
        &ModelOptions::default(),
        &mut out,
    );
    assert!(out.is_empty());
}
