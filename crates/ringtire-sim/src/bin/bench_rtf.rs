//! Real-time factor of `TireSlave` and exact-step vs RK4-baseline speed-up.
//!
//! `cargo build --release -p ringtire-sim --bin bench_rtf && taskset -c 1 target/release/bench_rtf`
//! (one thread, pinned). For N = 8, 16, 32, 64 (or the N given as arguments): rolling at
//! 30 km/h, 15 mm deflection, contact active, 10 kHz internal rate, communication step 1 ms, the
//! hub outputs (Fx, Fz, My, hub motion) read after every step as a vehicle master does;
//! prints the best of 40 windows of 0.1 s simulated (and the median): wall time per simulated
//! second, RTF, µs per internal step, the useful flops per internal step (see [`flops`]) and
//! the achieved GFLOP/s, then the split into the marginal cost of one sub-step (10 ms
//! communication steps) and the fixed cost of one communication step (hub outputs, x = V z), and
//! the RTF when all outputs (sensors, patch, energy: evaluated on demand) are read every step. The
//! first line gives the kernel compilation used and this core's measured FMA throughput in
//! it. Then the RK4 reference (contact at every stage, step limited by ω_max·h ≤ 2.5, same
//! kernels) on the same model and the exact-step speed-up over it.
//! Options: `--kernels=baseline|avx2|avx512` (cap), `--no-rk4`, `--stations` (accuracy and
//! cost of the contact station count on the cleat run, against 256 stations).

use ringtire::params::TireParams;
use ringtire_sim::{Kernels, SlaveConfig, TireSlave};
use std::time::Instant;

fn setup(n: usize, k: Kernels) -> TireSlave {
    let mut cfg = SlaveConfig::default_for(TireParams::gl073a());
    cfg.harmonics = n;
    let mut s = TireSlave::new(cfg).expect("config");
    s.set_kernels(k);
    let v = 30.0 / 3.6;
    let mut t = 0.0;
    for k in 0..300 {
        roll(&mut s, t, v, -0.015 * ((k + 1) as f64 / 100.0).min(1.0));
        s.do_step(t, 1e-3).expect("step");
        t = s.time();
    }
    s
}

fn roll(s: &mut TireSlave, t: f64, v: f64, z: f64) {
    let i = s.inputs_mut();
    i.hub_x_m = v * t;
    i.hub_vx_mps = v;
    i.hub_z_m = z;
    i.wheel_omega_radps = v / 0.65;
}

/// Useful flops of one hot-path sub-step (padding lanes not counted): per block the gather of
/// the 6 belt rows of V giving u_r, u̇_r, w (n = 0: 3), the 2×2 rotations (3 per state) and
/// V⁻¹Γ0 f; the contact: the skip drift (3 K), the bound (3 per station), u_r, u̇_r and w at the
/// evaluated stations (2 flops per coefficient each, + 2 per coefficient for the Chebyshev trig
/// recurrence in the AVX-512 compilation; AVX2 reads the recurrence's values from a table and
/// the baseline from its sin/cos table), ~60 for pressure, slip and tanh at the contact stations,
/// and the projection of q_r, q_t.
fn flops(s: &mut TireSlave, n: usize, evaluated: f64) -> (f64, usize) {
    let mut f = 0.0;
    for b in 0..=n {
        let (_, d) = s.block_layout(b).unwrap_or((0, 0));
        let st = 2 * d;
        let ncol = if b <= 1 { d } else { 4 };
        let rows = if b == 0 { 3 } else { 6 };
        f += (3 * st + 2 * st * ncol + 2 * rows * st) as f64;
    }
    let kc = (2 * n + 1) as f64;
    let p = s.station_angles().len() as f64;
    let pc = s.station_pressures().iter().filter(|&&x| x > 0.0).count();
    let c = pc as f64;
    let per_coef = if s.kernels() == Kernels::Avx512 {
        8.0
    } else {
        6.0
    };
    f += 3.0 * kc + 3.0 * p + per_coef * evaluated * kc + 60.0 * c + 4.0 * c * kc;
    (f, pc)
}

fn main() {
    // optional arguments: the harmonic counts to run (default 8 16 32 64); `--no-rk4` skips the
    // baseline (for profiling one configuration)
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rk4 = !args.iter().any(|a| a == "--no-rk4");
    // `--kernels=baseline|avx2|avx512` caps the compilation used (default: the best available)
    let kernels = match args.iter().find_map(|a| a.strip_prefix("--kernels=")) {
        Some("baseline") => Kernels::Baseline,
        Some("avx2") => Kernels::Avx2Fma,
        Some("avx512") | None => Kernels::Avx512,
        Some(other) => {
            eprintln!("--kernels={other}: expected baseline, avx2 or avx512");
            std::process::exit(2);
        }
    };
    if args.iter().any(|a| a == "--stations") {
        station_study();
        return;
    }
    let mut ns: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if ns.is_empty() {
        ns = vec![8, 16, 32, 64];
    }
    let v = 30.0 / 3.6;
    let used = setup(8, kernels).kernels();
    let peak = (0..20)
        .map(|_| fma_peak_gflops(used, 200_000))
        .fold(0.0, f64::max);
    println!(
        "kernels: {used:?} (CPU supports up to {:?}); FMA throughput of this core in that compilation: {peak:.1} GFLOP/s",
        Kernels::available()
    );
    println!(
        "N   states  wall_per_sim_s[ms]  RTF     us/step  est_flop/step  GFLOP/s  contact_stations evaluated/substep"
    );
    let mut base16 = None;
    for &n in &ns {
        let mut s = setup(n, kernels);
        let mut t = s.time();
        let steps_per = (1e-3 / s.internal_step()).round();
        let e0 = s.station_evaluations();
        // best of many short windows (100 communication steps = 0.1 s simulated each): on a
        // shared machine the shortest window is the one least disturbed by other processes
        let (reps, win) = (40, 100);
        let mut times = Vec::with_capacity(reps);
        for _ in 0..reps {
            let t0 = Instant::now();
            for _ in 0..win {
                roll(&mut s, t, v, -0.015);
                s.do_step(t, 1e-3).expect("step");
                // what a vehicle master reads every communication step
                std::hint::black_box(s.hub_outputs());
                t = s.time();
            }
            times.push(t0.elapsed().as_secs_f64() * 1000.0 / win as f64);
        }
        times.sort_by(f64::total_cmp);
        let best = times[0];
        let median = times[reps / 2];
        // stations evaluated per internal sub-step (hot path only: the deferred outputs, which
        // evaluate all P stations, are not read in this loop)
        let evaluated = (s.station_evaluations() - e0) as f64 / ((reps * win) as f64 * steps_per);
        let (fl, pc) = flops(&mut s, n, evaluated);
        let us = best / (1000.0 * steps_per) * 1e6;
        println!(
            "{n:<3} {:<7} {:<19.2} {:<7.1} {:<8.3} {:<14.0} {:<8.2} {pc:<16} {evaluated:<6.1} of {} (modal blocks {}/{}; median window {:.3} us/step)",
            s.state().len(),
            best * 1e3,
            1.0 / best,
            us,
            fl,
            fl / (us * 1e3),
            s.station_angles().len(),
            s.modal_blocks(),
            n + 1,
            median / (1000.0 * steps_per) * 1e6
        );
        // split: marginal cost of one internal sub-step (communication step 10 ms) and the
        // fixed cost of one communication step (hub outputs, x = V z, inputs)
        let mut long = Vec::with_capacity(reps);
        let mut c = s.clone();
        let mut tc = c.time();
        for _ in 0..reps {
            let t0 = Instant::now();
            for _ in 0..win / 10 {
                roll(&mut c, tc, v, -0.015);
                c.do_step(tc, 1e-2).expect("step");
                tc = c.time();
            }
            long.push(t0.elapsed().as_secs_f64() * 1000.0 / win as f64);
        }
        long.sort_by(f64::total_cmp);
        // the same 1 ms loop reading all outputs (sensors, patch, energy) every step
        let mut all = Vec::with_capacity(reps);
        let mut a = s.clone();
        let mut ta = a.time();
        for _ in 0..reps {
            let t0 = Instant::now();
            for _ in 0..win {
                roll(&mut a, ta, v, -0.015);
                a.do_step(ta, 1e-3).expect("step");
                std::hint::black_box(a.outputs());
                ta = a.time();
            }
            all.push(t0.elapsed().as_secs_f64() * 1000.0 / win as f64);
        }
        all.sort_by(f64::total_cmp);
        let sub_us = long[0] / (1000.0 * steps_per) * 1e6;
        let comm_us = (best - long[0]) / 0.9 * 1e3;
        println!(
            "    split: {sub_us:.3} us per sub-step (10 ms communication steps) + {comm_us:.2} us per 1 ms communication step; reading all outputs (sensors, patch, energy) every step instead: RTF {:.1}, +{:.2} us per communication step",
            1.0 / all[0],
            (all[0] - best) * 1e3
        );
        if n == 16 && rk4 {
            base16 = Some((best, s.clone()));
        }
    }
    if let Some((exact_s, s)) = base16 {
        let mut r = s.clone();
        let nsub = ((1e-3 * r.omega_max() / 2.5).ceil() as usize).max(1);
        let sim = 0.05;
        let mut t = r.time();
        let t0 = Instant::now();
        for _ in 0..(sim / 1e-3) as usize {
            roll(&mut r, t, v, -0.015);
            r.do_step_reference(t, 1e-3, nsub).expect("rk4");
            t = r.time();
        }
        let rk_per_s = t0.elapsed().as_secs_f64() / sim;
        println!(
            "N = 16 RK4 baseline: omega_max = {:.3e} rad/s, h_rk4 = {:.3e} s ({nsub} RK4 steps per ms), {:.1} ms per simulated s; exact-step speed-up {:.1}x",
            r.omega_max(),
            1e-3 / nsub as f64,
            rk_per_s * 1e3,
            rk_per_s / exact_s
        );
        println!(
            "Fz exact {:.2} N vs RK4 {:.2} N after the same 50 ms",
            {
                let mut e = s.clone();
                let mut t = e.time();
                for _ in 0..50 {
                    roll(&mut e, t, v, -0.015);
                    e.do_step(t, 1e-3).expect("step");
                    t = e.time();
                }
                e.outputs().fz_hub_n
            },
            r.outputs().fz_hub_n
        );
    }
}

/// `--stations`: accuracy and cost of the contact station count P (window ±0.5 rad) on the
/// cleat run of the tests (N = 16, 15 mm, 10 × 20 mm cleat, 30 km/h), against P = 256: the
/// static Fz, the Fz peak and dip, the Fx swing (N) and the time per internal step.
fn station_study() {
    let v = 30.0 / 3.6;
    let lead = 0.5 * v + 0.6;
    let dur = (lead + 0.25) / v + 0.12;
    let run = |p: usize| {
        let mut cfg = SlaveConfig::default_for(TireParams::gl073a());
        cfg.contact.points = p;
        let t0 = Instant::now();
        let tab = ringtire_sim::scenarios::cleat(cfg, v, 0.015, 0.010, 0.020, lead, dur, 2e-4)
            .expect("cleat");
        let wall = t0.elapsed().as_secs_f64();
        let (fz, fx, tr) = (
            tab.column("fz_hub_n"),
            tab.column("fx_hub_n"),
            tab.column("travel_m"),
        );
        let i_set = tr.iter().position(|&s| s > lead - 0.6).unwrap_or(0);
        let i_in = tr.iter().position(|&s| s > lead - 0.25).unwrap_or(0);
        let i_out = tr.iter().position(|&s| s > lead + 0.25).unwrap_or(fz.len());
        let fz0 = fz[i_set..i_in].iter().sum::<f64>() / (i_in - i_set).max(1) as f64;
        let w = &fz[i_in..i_out];
        let x = &fx[i_in..i_out];
        let mx = |a: &[f64]| a.iter().cloned().fold(f64::MIN, f64::max);
        let mn = |a: &[f64]| a.iter().cloned().fold(f64::MAX, f64::min);
        ([fz0, mx(w), mn(w), mn(x), mx(x)], wall / (dur / 1e-4) * 1e6)
    };
    let (r256, _) = run(256);
    println!(
        "P    Fz0      Fz_max   Fz_min   Fx_min   Fx_max   max|diff| vs P=256 [N] (% of Fz0)  us/step(incl. 0.2 ms outputs)"
    );
    for p in [16usize, 24, 32, 48, 64, 128, 256] {
        let (r, us) = run(p);
        let d = r
            .iter()
            .zip(&r256)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "{p:<4} {:<8.1} {:<8.1} {:<8.1} {:<8.1} {:<8.1} {d:<8.1} ({:.2} %)                  {us:.2}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            100.0 * d / r256[0]
        );
    }
}

/// Measured multiply-add throughput of this core (GFLOP/s, 2 flops per FMA) for compilation
/// `k`: 12 independent register chains of `_mm256/_mm512_fmadd_pd` (baseline: scalar
/// `a·b + c` chains), `n` iterations. The reference the benchmark's efficiency is quoted
/// against.
fn fma_peak_gflops(k: Kernels, n: usize) -> f64 {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn avx2(n: usize, x: f64) -> f64 {
        use std::arch::x86_64::*;
        let (m, c) = (_mm256_set1_pd(x), _mm256_set1_pd(1e-9));
        let mut a = [_mm256_set1_pd(0.1); 12];
        for _ in 0..n {
            for v in a.iter_mut() {
                *v = _mm256_fmadd_pd(*v, m, c);
            }
        }
        let s = a
            .iter()
            .fold(_mm256_setzero_pd(), |s, v| _mm256_add_pd(s, *v));
        _mm256_cvtsd_f64(s)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn avx512(n: usize, x: f64) -> f64 {
        use std::arch::x86_64::*;
        let (m, c) = (_mm512_set1_pd(x), _mm512_set1_pd(1e-9));
        let mut a = [_mm512_set1_pd(0.1); 12];
        for _ in 0..n {
            for v in a.iter_mut() {
                *v = _mm512_fmadd_pd(*v, m, c);
            }
        }
        let s = a
            .iter()
            .fold(_mm512_setzero_pd(), |s, v| _mm512_add_pd(s, *v));
        _mm512_reduce_add_pd(s)
    }
    fn scalar(n: usize, x: f64) -> f64 {
        let mut a = [0.1; 12];
        for _ in 0..n {
            for v in a.iter_mut() {
                *v = *v * x + 1e-9;
            }
        }
        a.iter().sum()
    }
    let x = std::hint::black_box(0.999_999);
    let k = k.min(Kernels::available());
    let t0 = std::time::Instant::now();
    let (r, lanes) = match k {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `k` is capped at what the CPU reports (`Kernels::available`).
        Kernels::Avx512 => (unsafe { avx512(n, x) }, 8),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Kernels::Avx2Fma => (unsafe { avx2(n, x) }, 4),
        _ => (scalar(n, x), 1),
    };
    std::hint::black_box(r);
    (n * 12 * lanes * 2) as f64 / t0.elapsed().as_secs_f64() * 1e-9
}
