//! Benchmarks (run with `cargo run --release -p ringtire-ident --bin bench_lsce`):
//! LSCE and LSCF on 16 channels × 4096 lines, orders 1..=60, accuracy on the 16 GL073A modes;
//! Table-1 fit from 16 frequencies with DE+LM and with the paper's GA.

use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{ModeKey, structural_frequencies};
use ringtire::modal_table::{ModalRow, ModalTable};
use ringtire::params::{OperatingPoint, TireParams};
use ringtire_ident::ema::{EmaOptions, Estimator, identify, poles};
use ringtire_ident::fit::{FitSpec, Method, fit};
use ringtire_ident::frf::{Direction, Point, Quantity, Ring};
use ringtire_ident::lsce::LsceOptions;
use ringtire_ident::synth::{ring_points, synthesize};
use std::time::Instant;

fn main() {
    let p = TireParams::gl073a();
    let op = OperatingPoint {
        pressure_pa: 8e5,
        speed_mps: 0.0,
    };
    let mo = ModelOptions {
        harmonics: 8,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let mut truth: Vec<ModeKey> = Vec::new();
    structural_frequencies(&p, &op, &mo, &mut truth);
    truth.retain(|k| k.n >= 1 && k.family.is_structural());
    let freq: Vec<f64> = (1..=4096).map(|i| i as f64 * 400.0 / 4096.0).collect();
    let resp = ring_points(Ring::Belt, Direction::Radial, 16, 0.0);
    let set = synthesize(
        &p,
        &op,
        &mo,
        &freq,
        &resp,
        &[Point::belt_radial(0.0)],
        Quantity::Accelerance,
    )
    .unwrap();
    for est in [Estimator::Lsce, Estimator::Lscf] {
        let o = EmaOptions {
            estimator: est,
            poles: LsceOptions {
                max_order: 60,
                f_lower: 20.0,
                ..Default::default()
            },
            ..Default::default()
        };
        let reps = 5;
        let t = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(poles(&set, &o).unwrap());
        }
        let tp = t.elapsed().as_secs_f64() / reps as f64;
        let t = Instant::now();
        let r = identify(&set, &o).unwrap();
        let ti = t.elapsed().as_secs_f64();
        let mut worst: f64 = 0.0;
        let mut found = 0;
        for k in &truth {
            if let Some(s) = r.selected.iter().min_by(|a, b| {
                (a.pole.freq_hz - k.freq_hz)
                    .abs()
                    .total_cmp(&(b.pole.freq_hz - k.freq_hz).abs())
            }) {
                let e = (s.pole.freq_hz / k.freq_hz - 1.0).abs();
                if e < 1e-3 {
                    found += 1;
                }
                worst = worst.max(e);
            }
        }
        println!(
            "{est:?}: 16 ch x 4096 lines, orders 1..=60: poles {tp:.3} s (mean of {reps}), full pipeline {ti:.3} s; {found}/16 modes within 0.1 %, worst rel. freq error {worst:.2e}"
        );
    }
    let table = ModalTable {
        rows: truth
            .iter()
            .map(|k| ModalRow {
                pressure_pa: 8e5,
                speed_mps: 0.0,
                n: Some(k.n as u32),
                family: Some(k.family),
                direction: ringtire::Direction::Standing,
                freq_hz: k.freq_hz,
                damping_ratio: None,
            })
            .collect(),
    };
    for method in [Method::DeLm, Method::Ga] {
        let mut spec = FitSpec::table1(&p).unwrap();
        spec.method = method;
        let t = Instant::now();
        let r = fit(&p, &table, &spec, None).unwrap();
        println!(
            "fit {method:?}: 6 Table-1 unknowns from 16 frequencies: {:.3} s wall, {} evaluations, objective {:.3e}, max rel err {:.2e}",
            t.elapsed().as_secs_f64(),
            r.evaluations,
            r.objective,
            r.max_rel_error
        );
    }
}
