//! Benchmark: full diagnosis of a 6-pressure × 16-mode table over the whole catalogue.
//! Target ≤ 10 s wall. Run: `cargo run --release -p ringtire-diagnose --bin bench_diagnose`.
//! With the argument `large`: one diagnosis of a 1000-row table (25 pressures × n = 1..20 × 2
//! families), which shows how the work grows with the number of pressures.

use std::time::Instant;

use ringtire_diagnose::synth::{Hidden, generate};
use ringtire_diagnose::table::{Direction, Family};
use ringtire_diagnose::{DiagnoseOptions, Measured, ModalRow, diagnose};

/// The table of `case`'s truth at `pressures` for n = 1..=`n_max`, both families, with a
/// deterministic ±0.4 % pattern in place of noise.
fn table(case: &ringtire_diagnose::synth::SynthCase, pressures: &[f64], n_max: usize) -> Measured {
    let mut truth = case.truth.clone();
    truth.harmonics = truth.harmonics.max(n_max);
    let mut rows: Vec<ModalRow> = Vec::new();
    for &p in pressures {
        for m in truth.modes(p, 0.0) {
            if m.family != Family::Other && m.n >= 1 && m.n <= n_max {
                rows.push(ModalRow {
                    pressure_pa: p,
                    speed_mps: 0.0,
                    n: m.n,
                    family: m.family,
                    direction: Direction::Standing,
                    freq_hz: m.freq_hz
                        * (1.0
                            + 0.004
                                * (((m.n * 7 + m.family.code() as usize * 3) % 5) as f64 - 2.0)
                                / 2.0),
                    damping_ratio: 0.02,
                    source: None,
                });
            }
        }
    }
    Measured::from_rows(rows)
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("large") {
        let mut case = generate(
            1000,
            &Hidden::Given(vec!["sidewall_pretension".into()]),
            Some(false),
        );
        let pressures: Vec<f64> = (0..25).map(|i| 3e5 + 2.5e4 * i as f64).collect();
        case.measured = table(&case, &pressures, 20);
        let t0 = Instant::now();
        let rep =
            diagnose(&case.measured, &case.base, &DiagnoseOptions::default()).expect("diagnosis");
        println!(
            "bench_diagnose large: {} rows at {} pressures, {} candidates, verdict {}, held-out scheme {}: wall {:.3} s, threads {}",
            case.measured.rows.len(),
            pressures.len(),
            rep.candidates.len(),
            rep.verdict,
            rep.heldout_scheme,
            t0.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        );
        return;
    }
    let reps = 3;
    let mut walls = Vec::new();
    for rep in 0..reps {
        // Seeded hidden-effect case, restricted to 6 pressures × n = 1..8 × 2 families = 96 rows.
        let mut case = generate(
            1000 + rep,
            &Hidden::Given(vec!["sidewall_pretension".into()]),
            Some(false),
        );
        let grid = [3e5, 4e5, 5e5, 6e5, 7e5, 8e5];
        case.measured = table(&case, &grid, 8);
        let t0 = Instant::now();
        let rep_out =
            diagnose(&case.measured, &case.base, &DiagnoseOptions::default()).expect("diagnosis");
        let wall = t0.elapsed().as_secs_f64();
        println!(
            "rep {rep}: {} rows, {} candidates, verdict {}, wall {:.3} s",
            case.measured.rows.len(),
            rep_out.candidates.len(),
            rep_out.verdict,
            wall
        );
        walls.push(wall);
    }
    walls.sort_by(f64::total_cmp);
    println!(
        "bench_diagnose: 6 pressures x 16 modes, whole catalogue: median wall {:.3} s (target <= 10 s), threads {}",
        walls[reps as usize / 2],
        rayon::current_num_threads()
    );
}
