//! Linear-part checks: exact step energy conservation, exact dissipation balance, RK4 order,
//! fixed vs rotating frame (MODEL.md §7.6), FFT of a hammer response vs the core's eigenfrequencies.
#![allow(clippy::needless_range_loop)]

use ringtire::params::{DampingModel, TireParams};
use ringtire_sim::blocks::BlockFrame;
use ringtire_sim::expm::ExpmScratch;
use ringtire_sim::linear::{ContinuousBlock, DiscreteBlock, quadratic_integral, rk4_step};
use ringtire_sim::{SlaveConfig, TireSlave, model};

fn undamped_cfg(n: usize) -> SlaveConfig {
    let mut cfg = SlaveConfig::default_for(TireParams::gl073a());
    cfg.harmonics = n;
    cfg.contact.enabled = false;
    cfg.damping_enabled = false;
    cfg
}

/// Undamped free response after a patch impulse: the fixed-frame Hamiltonian
/// ½q̇ᵀMq̇ + ½qᵀK̃q is an exact invariant of the exact step, standing (Ω = 0) and spinning at
/// 60 km/h (Ω ≠ 0, gyroscopic G̃ and K̃ with Ω G D, Ω² M D²). 10⁵ steps of 1e-4 s.
#[test]
fn undamped_energy_conserved_over_1e5_steps() {
    for omega in [0.0, 60.0 / 3.6 / 0.65] {
        let mut cfg = undamped_cfg(8);
        cfg.belt_load_half_width_rad = 0.05;
        let mut s = TireSlave::new(cfg).unwrap();
        s.inputs_mut().wheel_omega_radps = omega;
        s.inputs_mut().belt_load_radial_n = 1.0e4;
        s.do_step(0.0, 1e-4).unwrap();
        s.inputs_mut().belt_load_radial_n = 0.0;
        let mut t = s.time();
        s.do_step(t, 1e-4).unwrap();
        t = s.time();
        let e0 = s.outputs().total_energy_j;
        assert!(e0 > 1e-3, "impulse put energy in: {e0}");
        let mut worst: f64 = 0.0;
        for _ in 0..100_000 {
            s.do_step(t, 1e-4).unwrap();
            t = s.time();
            worst = worst.max((s.outputs().total_energy_j - e0).abs() / e0);
        }
        assert!(
            worst < 1e-10,
            "Ω = {omega}: relative energy drift {worst:e}"
        );
    }
}

fn block_of(n: usize, zeta: f64, frame: BlockFrame, omega: f64) -> ringtire_sim::blocks::PhysBlock {
    let mut p = TireParams::gl073a();
    p.damping.model = DampingModel::Modal;
    p.damping.zeta = zeta;
    let rc = model::ring_consts(&p, p.pressure_law.reference_pressure_pa, omega);
    model::block(&p, &rc, n, zeta > 0.0, frame)
}

fn ring_part(
    b: &ringtire_sim::blocks::PhysBlock,
) -> (
    nalgebra::DMatrix<f64>,
    nalgebra::DMatrix<f64>,
    nalgebra::DMatrix<f64>,
    nalgebra::DMatrix<f64>,
) {
    let d = model::ring_dim(b);
    let v = |m: &nalgebra::DMatrix<f64>| m.view((0, 0), (d, d)).into_owned();
    (v(&b.m), v(&b.g), v(&b.c), v(&b.k))
}

fn energy(m: &nalgebra::DMatrix<f64>, k: &nalgebra::DMatrix<f64>, x: &[f64]) -> f64 {
    let d = m.nrows();
    let q = nalgebra::DVector::from_column_slice(&x[..d]);
    let v = nalgebra::DVector::from_column_slice(&x[d..2 * d]);
    0.5 * (v.transpose() * m * &v)[0] + 0.5 * (q.transpose() * k * &q)[0]
}

/// With modal damping (ζ = 5 %, Ω = 0), E(t) + W_diss(t) = E(0), where the dissipated work
/// W = ∫ q̇ᵀCq̇ dt is integrated exactly per step with Van Loan's quadratic integral. Both sides
/// are exact, so the balance holds to round-off: tolerance 1e-9 of E0 over 2000 steps.
#[test]
fn damped_energy_plus_dissipation_balances() {
    for n in [0usize, 1, 2, 5] {
        let b = block_of(n, 0.05, BlockFrame::Fixed, 0.0);
        let (m, g, c, k) = ring_part(&b);
        let d = m.nrows();
        let cb = ContinuousBlock::new(&m, &(&g + &c), &k).unwrap();
        let h = 2e-4;
        let mut disc = DiscreteBlock::with_dim(d);
        let na = DiscreteBlock::aug_dim(d);
        disc.compute(&cb, h, &mut vec![0.0; na * na], &mut ExpmScratch::new(na))
            .unwrap();
        let s = 2 * d;
        let mut q = vec![0.0; s * s];
        for i in 0..d {
            for j in 0..d {
                q[(d + i) * s + d + j] = c[(i, j)];
            }
        }
        let w = quadratic_integral(&cb, &q, h).unwrap();
        let mut x = vec![0.0; s];
        x[d] = 1.0; // unit belt radial velocity, a hammer blow
        let e0 = energy(&m, &k, &x);
        let mut diss = 0.0;
        let mut xn = vec![0.0; s];
        let zero = vec![0.0; d];
        for _ in 0..2000 {
            for i in 0..s {
                for j in 0..s {
                    diss += x[i] * w[i * s + j] * x[j];
                }
            }
            disc.step(&x, &zero, None, d, &mut xn);
            std::mem::swap(&mut x, &mut xn);
        }
        let e = energy(&m, &k, &x);
        assert!(
            e < 0.5 * e0,
            "n = {n}: damping must remove energy ({e} of {e0})"
        );
        let bal = (e + diss - e0).abs() / e0;
        assert!(bal < 1e-9, "n = {n}: |E + W − E0|/E0 = {bal:e}");
    }
}

/// RK4 converges to the exact solution at order 4: damped free response of harmonic 3 over
/// 5 ms, h = 4, 2, 1 µs (ω_max·h < 2.8 for stability). The fitted log-log slope lies in
/// [3.6, 4.4]; the finest error is below 1e-6 of the response.
#[test]
fn rk4_converges_to_exact_at_order_four() {
    let b = block_of(3, 0.02, BlockFrame::Fixed, 20.0);
    let (m, g, c, k) = ring_part(&b);
    let d = m.nrows();
    let cb = ContinuousBlock::new(&m, &(&g + &c), &k).unwrap();
    let s = 2 * d;
    let t_end = 5e-3;
    let mut x0 = vec![0.0; s];
    x0[0] = 1e-3;
    x0[d + 2] = 0.5;
    // exact reference at t_end in one step
    let mut disc = DiscreteBlock::with_dim(d);
    let na = DiscreteBlock::aug_dim(d);
    disc.compute(
        &cb,
        t_end,
        &mut vec![0.0; na * na],
        &mut ExpmScratch::new(na),
    )
    .unwrap();
    let mut xe = vec![0.0; s];
    disc.step(&x0, &vec![0.0; d], None, d, &mut xe);
    let scale = xe.iter().take(d).fold(0.0f64, |a, v| a.max(v.abs()));
    let mut errs = Vec::new();
    let hs = [4e-6, 2e-6, 1e-6];
    for &h in &hs {
        let mut x = x0.clone();
        let n = (t_end / h).round() as usize;
        let mut fb = vec![0.0; d];
        let mut kk = vec![0.0; 5 * s];
        for i in 0..n {
            rk4_step(
                &cb,
                &mut x,
                i as f64 * h,
                h,
                |_, f| f.fill(0.0),
                &mut fb,
                &mut kk,
            );
        }
        let e = (0..d).map(|i| (x[i] - xe[i]).abs()).fold(0.0, f64::max);
        errs.push(e);
    }
    let slope1 = (errs[0] / errs[1]).log2();
    let slope2 = (errs[1] / errs[2]).log2();
    assert!(
        (3.6..4.4).contains(&slope1) && (3.6..4.4).contains(&slope2),
        "slopes {slope1}, {slope2}, errors {errs:?}"
    );
    assert!(
        errs[2] < 1e-6 * scale,
        "finest error {} vs {scale}",
        errs[2]
    );
}

/// Exactness of the first-order hold: a piecewise-linear force whose breakpoints lie on the
/// step grid is reproduced exactly, so steps of 1 ms and 0.1 ms agree to round-off (1e-10).
#[test]
fn first_order_hold_is_exact_for_ramps() {
    let b = block_of(2, 0.02, BlockFrame::Fixed, 0.0);
    let (m, g, c, k) = ring_part(&b);
    let d = m.nrows();
    let cb = ContinuousBlock::new(&m, &(&g + &c), &k).unwrap();
    let s = 2 * d;
    let force = |t: f64| {
        if t < 0.004 {
            250.0 * t
        } else {
            (1.0 - 250.0 * (t - 0.004)).max(0.0)
        }
    };
    let run = |h: f64| {
        let mut disc = DiscreteBlock::with_dim(d);
        let na = DiscreteBlock::aug_dim(d);
        disc.compute(&cb, h, &mut vec![0.0; na * na], &mut ExpmScratch::new(na))
            .unwrap();
        let mut x = vec![0.0; s];
        let mut xn = vec![0.0; s];
        let n = (0.01 / h).round() as usize;
        for i in 0..n {
            let mut f0 = vec![0.0; d];
            let mut f1 = vec![0.0; d];
            f0[0] = force(i as f64 * h);
            f1[0] = force((i + 1) as f64 * h);
            disc.step(&x, &f0, Some(&f1), d, &mut xn);
            std::mem::swap(&mut x, &mut xn);
        }
        x
    };
    let a = run(1e-3);
    let bb = run(1e-4);
    let scale = a.iter().take(d).fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..d {
        assert!(
            (a[i] - bb[i]).abs() < 1e-10 * scale,
            "coord {i}: {} vs {}",
            a[i],
            bb[i]
        );
    }
}

/// MODEL.md §7.6 frame consistency: the rotating-frame free response mapped by exp(−nΩtJ) equals the
/// fixed-frame solution (here from the TireSlave itself) to 1e-9 relative, n = 0..4, 60 km/h.
#[test]
fn fixed_and_rotating_frames_agree() {
    let v = 60.0 / 3.6;
    let r = 0.65;
    let wheel_omega = v / r;
    let om = -wheel_omega; // model spin (see slave docs)
    let nh = 4;
    let mut cfg = undamped_cfg(nh);
    cfg.damping_enabled = true;
    let p = cfg.params.clone();
    let mut s = TireSlave::new(cfg).unwrap();
    s.inputs_mut().wheel_omega_radps = wheel_omega;
    s.do_step(0.0, 1e-4).unwrap(); // builds the spinning matrices; state stays 0
    let rc = model::ring_consts(&p, p.pressure_law.reference_pressure_pa, om);
    let mut rot = Vec::new();
    for n in 0..=nh {
        let b = model::block(&p, &rc, n, true, BlockFrame::Rotating);
        let (m, g, c, k) = ring_part(&b);
        let d = m.nrows();
        let cb = ContinuousBlock::new(&m, &(&g + &c), &k).unwrap();
        // rotating initial condition q, q̇ = 0; fixed frame: q̃ = q, q̃̇ = q̇ − Ω D q
        let mut xr = vec![0.0; 2 * d];
        for i in 0..d {
            xr[i] = 1e-3 * ((i + n) as f64 * 0.7).sin();
        }
        let (xo, dd) = s.block_layout(n).unwrap();
        assert_eq!(dd, d);
        let dm = ringtire_sim::blocks::d_matrix(n, d);
        let q = nalgebra::DVector::from_column_slice(&xr[..d]);
        let dq = &dm * &q * om;
        let st = s.state_mut();
        for i in 0..d {
            st[xo + i] = xr[i];
            st[xo + d + i] = -dq[i];
        }
        rot.push((n, d, cb, xr));
    }
    let t1 = 0.05;
    let t0 = s.time();
    s.do_step(t0, t1).unwrap();
    for (n, d, cb, xr) in rot {
        let mut disc = DiscreteBlock::with_dim(d);
        let na = DiscreteBlock::aug_dim(d);
        disc.compute(&cb, t1, &mut vec![0.0; na * na], &mut ExpmScratch::new(na))
            .unwrap();
        let mut xe = vec![0.0; 2 * d];
        disc.step(&xr, &vec![0.0; d], None, d, &mut xe);
        // map q̃ = exp(−nΩtJ) q: per pair (a, b) -> (cos a + ... ) with exp(−αJ) = [[c, −s], [s, c]]
        let alpha = n as f64 * om * t1;
        let (sa, ca) = alpha.sin_cos();
        let (xo, _) = s.block_layout(n).unwrap();
        let fx = &s.state()[xo..xo + d];
        let scale = xe.iter().take(d).fold(0.0f64, |a, v| a.max(v.abs()));
        for pidx in 0..d / 2 {
            let (a, b) = (xe[2 * pidx], xe[2 * pidx + 1]);
            let (ma, mb) = if n == 0 {
                (a, b)
            } else {
                (ca * a - sa * b, sa * a + ca * b)
            };
            assert!(
                (fx[2 * pidx] - ma).abs() < 1e-9 * scale,
                "n={n} pair {pidx}: {} vs {ma}",
                fx[2 * pidx]
            );
            assert!(
                (fx[2 * pidx + 1] - mb).abs() < 1e-9 * scale,
                "n={n} pair {pidx}: {} vs {mb}",
                fx[2 * pidx + 1]
            );
        }
    }
}

/// FFT of a free hammer response (undamped, hub fixed, radial point impulse at φ = 0, belt u_r
/// at φ = 0, 4 s at 10 kHz, Δf = 0.25 Hz): every structural eigenfrequency below 300 Hz of the
/// core's `modal::modes` (n = 1..8, both families, fixed frame, wheel fixed) has a spectral local
/// maximum within one bin Δf of it, and the 16 largest peaks below 300 Hz are those modes.
#[test]
fn hammer_fft_peaks_at_core_eigenfrequencies() {
    use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
    use ringtire::params::OperatingPoint;
    use rustfft::{FftPlanner, num_complex::Complex};
    let nh = 8;
    let mut cfg = undamped_cfg(nh);
    cfg.belt_load_angle_rad = 0.0;
    let p = cfg.params.clone();
    let dt = 1e-4;
    let tab = ringtire_sim::scenarios::hammer(cfg, 1.0, dt, 4.0 - dt, dt).unwrap();
    // sensor 4 sits at φ = −π/2 + 4·π/8 = 0
    let sig = tab.column("ur_4");
    let nfft = sig.len() + 1;
    let mut buf: Vec<Complex<f64>> = sig.iter().map(|&v| Complex::new(v, 0.0)).collect();
    buf.push(Complex::new(0.0, 0.0));
    FftPlanner::new().plan_fft_forward(nfft).process(&mut buf);
    let df = 1.0 / (nfft as f64 * dt);
    assert!((df - 0.25).abs() < 1e-9);
    let amp: Vec<f64> = buf.iter().take(nfft / 2).map(|c| c.norm()).collect();
    let kmax = (300.0 / df) as usize;
    let mut peaks: Vec<(f64, f64)> = (2..kmax)
        .filter(|&k| amp[k] > amp[k - 1] && amp[k] >= amp[k + 1])
        .map(|k| (k as f64 * df, amp[k]))
        .collect();
    peaks.sort_by(|a, b| b.1.partial_cmp(&a.1).unwrap());
    let opts = ModelOptions {
        harmonics: nh,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: false,
    };
    let op = OperatingPoint {
        pressure_pa: p.pressure_law.reference_pressure_pa,
        speed_mps: 0.0,
    };
    let mut pred: Vec<f64> = ringtire::modal::modes(&p, &op, &opts)
        .iter()
        .filter(|m| m.n >= 1 && m.family.is_structural() && m.freq_hz < 300.0)
        .map(|m| m.freq_hz)
        .collect();
    pred.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pred.dedup_by(|a, b| (*a - *b).abs() < 1e-6); // cos/sin pairs at Ω = 0
    assert_eq!(pred.len(), 16, "core modes below 300 Hz: {pred:?}");
    for f in &pred {
        let ok = peaks.iter().any(|(fp, _)| (fp - f).abs() <= df);
        assert!(ok, "no spectral peak within {df} Hz of {f} Hz");
    }
    for (fp, _) in peaks.iter().take(16) {
        let ok = pred.iter().any(|f| (fp - f).abs() <= df);
        assert!(ok, "largest peak {fp} Hz is not an eigenfrequency {pred:?}");
    }
}

/// The engine's own block assembly equals the core's `harmonic::assemble` (fixed frame, wheel
/// free, 60 km/h, 0.6 MPa) for n = 0..4, entry by entry to 1e-9 of the largest entry: M, G, K
/// undamped, and the modal damping C of the clamped-wheel ring block.
#[test]
fn engine_blocks_match_core_assembly() {
    use ringtire::harmonic::{Frame, ModelOptions, WheelBc, assemble};
    use ringtire::params::OperatingPoint;
    let p = TireParams::gl073a();
    let v = 60.0 / 3.6;
    let r = p.geometry.belt_radius_m;
    let op = OperatingPoint {
        pressure_pa: 0.6e6,
        speed_mps: v,
    };
    let opts = ModelOptions {
        harmonics: 4,
        frame: Frame::Fixed,
        wheel: WheelBc::Free,
        inextensible: false,
    };
    let rc = model::ring_consts(&p, 0.6e6, v / r);
    let mut pu = p.clone();
    pu.damping.model = DampingModel::None;
    for n in 0..=4 {
        let core = assemble(&pu, &op, &opts, n);
        let mine_u = model::block(&pu, &rc, n, false, BlockFrame::Fixed);
        let mine = model::block(&p, &rc, n, true, BlockFrame::Fixed);
        // damping: the engine uses the core's model on the clamped-wheel ring block (the wheel
        // enters through the rigid-body map, see `model`), so compare that part.
        let fixed = ModelOptions {
            wheel: WheelBc::Fixed,
            ..opts
        };
        let core_c = assemble(&p, &op, &fixed, n).c;
        let d = core_c.nrows();
        let mine_c = mine.c.view((0, 0), (d, d)).into_owned();
        for (name, a, b) in [
            ("m", &core.m, &mine_u.m),
            ("g", &core.g, &mine_u.g),
            ("k", &core.k, &mine_u.k),
            ("c", &core_c, &mine_c),
        ] {
            assert_eq!(a.shape(), b.shape(), "n={n} {name} shape");
            let scale = a.abs().max().max(1e-30);
            let diff = (a - b).abs().max();
            assert!(
                diff <= 1e-9 * scale,
                "n={n} {name}: max diff {diff:e} of {scale:e}\ncore {a:.4e}\nmine {b:.4e}"
            );
        }
    }
}
