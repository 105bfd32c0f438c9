//! Cost of a communication step vs how the master forms its time.
//!
//! `cargo build --release -p ringtire-sim --bin bench_comm_time && target/release/bench_comm_time`
//! (optionally `taskset -c 1`). A communication step h that is not a multiple of the internal
//! step (default 0.75 ms against 0.1 ms) ends with a shorter remainder sub-step whose matrices
//! are cached. A master that forms its communication points as t = k·h passes steps
//! (k+1)·h − k·h that differ from h, and from each other, by round-off; one that accumulates
//! t += h passes h itself. Both must cost the same. Rolling at 30 km/h, 15 mm deflection, N = 16,
//! hub outputs read after every step; prints the best of 7 alternating windows of 0.3 s of
//! simulated time per variant (wall time per simulated second) and the ratio k·h / (t += h).
//! Arguments: `[h_s]` (communication step, s).

use ringtire::params::TireParams;
use ringtire_sim::{SlaveConfig, TireSlave};
use std::hint::black_box;
use std::time::Instant;

const SPEED_MPS: f64 = 30.0 / 3.6;

fn settled() -> TireSlave {
    let mut s = TireSlave::new(SlaveConfig::default_for(TireParams::gl073a())).expect("config");
    let mut t = 0.0;
    for k in 0..200 {
        roll(&mut s, t, -0.015 * ((k + 1) as f64 / 100.0).min(1.0));
        s.do_step(t, 1e-3).expect("step");
        t = s.time();
    }
    s
}

fn roll(s: &mut TireSlave, t: f64, z: f64) {
    let i = s.inputs_mut();
    i.hub_x_m = SPEED_MPS * t;
    i.hub_vx_mps = SPEED_MPS;
    i.hub_z_m = z;
    i.wheel_omega_radps = SPEED_MPS / 0.65;
}

/// Wall seconds per simulated second over `steps` communication steps of `h` from `s0`; the
/// master's time is t = t0 + k·h (`multiply`) or accumulated t += h.
fn window(s0: &TireSlave, h: f64, steps: usize, multiply: bool) -> f64 {
    let mut s = s0.clone();
    let t0 = s.time();
    let mut t = t0;
    let start = Instant::now();
    for k in 0..steps {
        roll(&mut s, t, -0.015);
        let (from, to) = if multiply {
            (t0 + k as f64 * h, t0 + (k + 1) as f64 * h)
        } else {
            (t, t + h)
        };
        s.do_step(from, to - from).expect("step");
        black_box(s.hub_outputs().fz_hub_n);
        t = to;
    }
    start.elapsed().as_secs_f64() / (steps as f64 * h)
}

fn main() {
    let h: f64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("h_s: a number"))
        .unwrap_or(0.75e-3);
    let s0 = settled();
    let steps = (0.3 / h).round() as usize;
    let (mut best_add, mut best_mul) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        best_add = best_add.min(window(&s0, h, steps, false));
        best_mul = best_mul.min(window(&s0, h, steps, true));
    }
    println!(
        "h = {:.3} ms, internal step {:.3} ms: t += h {:.4} s/s, t = k*h {:.4} s/s, ratio k*h / (t += h) = {:.2}",
        h * 1e3,
        s0.internal_step() * 1e3,
        best_add,
        best_mul,
        best_mul / best_add
    );
}
