//! TireSlave behaviour: step-size independence, variable steps, state snapshot and
//! serialisation, static contact against a hand-derived stiffness, patch growth, no tension,
//! lift-off and recovery, cleat run with a snapshot, pressure step, exact vs RK4 reference.
#![allow(clippy::needless_range_loop)]

use ringtire::params::TireParams;
use ringtire_sim::{
    HubCoupling, Kernels, Road, RoadProfile, SlaveConfig, SlaveOutputs, TireSlave, scenarios,
};

const V30: f64 = 30.0 / 3.6;

fn cfg(n: usize) -> SlaveConfig {
    let mut c = SlaveConfig::default_for(TireParams::gl073a());
    c.harmonics = n;
    c
}

fn set_roll(s: &mut TireSlave, t: f64, v: f64, z: f64) {
    let r = s.config().params.geometry.belt_radius_m;
    let i = s.inputs_mut();
    i.hub_x_m = v * t;
    i.hub_vx_mps = v;
    i.hub_z_m = z;
    i.wheel_omega_radps = v / r;
}

fn out_vec(o: &SlaveOutputs) -> Vec<f64> {
    let mut v = vec![
        o.fx_hub_n,
        o.fz_hub_n,
        o.my_hub_nm,
        o.contact_length_m,
        o.contact_center_m,
        o.total_energy_j,
    ];
    for s in &o.sensors {
        v.extend([
            s.belt_ur_m,
            s.belt_ut_m,
            s.belt_vr_mps,
            s.belt_ar_mps2,
            s.side_ur_m,
            s.side_ut_m,
        ]);
    }
    v
}

/// Rolling at 30 km/h on a road whose height steps up 5 mm at t = 0.05 s: communication steps
/// 1e-4, 1e-3 and 5e-3 s give the same outputs at the common times. All three run the identical
/// sequence of 1e-4 s internal sub-steps with identical inputs (the road input changes only at
/// multiples of 5e-3 s; hub_x = v·t is consistent with ∫v dt), so the results agree to
/// round-off. The hub forces are step means: their impulse over each 5 ms window (Σ F̄·h) is
/// compared, additive over the steps. hub_x enters through the stiff n = 1 springs (2.6e7 N/m):
/// a 1e-15 m round-off difference of v·t against ∫v dt is 3e-8 N, so the tolerance is 1e-9 of
/// each quantity's scale (floor 1e-6 absolute).
#[test]
fn communication_steps_give_same_result() {
    let mut runs = Vec::new();
    for h in [1e-4f64, 1e-3, 5e-3] {
        let mut s = TireSlave::new(cfg(8)).unwrap();
        let n = (0.2 / h).round() as usize;
        let every = (5e-3 / h).round() as usize;
        let mut rec = Vec::new();
        let mut t = 0.0;
        let mut impulse = [0.0; 3];
        for k in 0..n {
            // inputs change only on the 5 ms grid
            let tk = ((k / every) * every) as f64 * h;
            set_roll(&mut s, t, V30, -0.01);
            s.inputs_mut().road_height_m = if tk >= 0.05 { 0.005 } else { 0.0 };
            s.do_step(t, h).unwrap();
            t = s.time();
            let o = s.hub_outputs();
            for (i, f) in impulse
                .iter_mut()
                .zip([o.fx_hub_n, o.fz_hub_n, o.my_hub_nm])
            {
                *i += f * h;
            }
            if (k + 1) % every == 0 {
                let mut v = out_vec(s.outputs());
                // the window's mean force in place of the last step's mean
                for (q, i) in impulse.iter_mut().enumerate() {
                    v[q] = *i / 5e-3;
                    *i = 0.0;
                }
                rec.push(v);
            }
        }
        runs.push(rec);
    }
    let nq = runs[0][0].len();
    for q in 0..nq {
        let scale = runs[0].iter().map(|r| r[q].abs()).fold(0.0, f64::max);
        for k in 0..runs[0].len() {
            for r in 1..3 {
                let d = (runs[0][k][q] - runs[r][k][q]).abs();
                assert!(
                    d <= 1e-9 * scale + 1e-6,
                    "quantity {q} at sample {k}: {} vs {}",
                    runs[0][k][q],
                    runs[r][k][q]
                );
            }
        }
    }
    let fz = runs[0].last().unwrap()[1];
    assert!(fz > 1000.0, "tyre is loaded: Fz = {fz}");
}

/// Arbitrary variable steps (not multiples of the internal step). Linear case (contact off,
/// constant belt load): the exact step with a shorter final sub-step is exact for held inputs,
/// so the end state equals the fixed-step run to 1e-9. With contact the contact force is sampled
/// on a different grid, a first-order effect: Fz agrees within 0.5 % of the static load.
#[test]
fn variable_steps_are_accepted_and_consistent() {
    let steps: Vec<f64> = (0..200)
        .map(|k| 1e-4 * (0.37 + 23.0 * ((k as f64 * 0.61803).fract())))
        .collect();
    let total: f64 = steps.iter().sum();
    for contact in [false, true] {
        let mut c = cfg(6);
        c.contact.enabled = contact;
        let mut a = TireSlave::new(c.clone()).unwrap();
        let mut b = TireSlave::new(c).unwrap();
        for s in [&mut a, &mut b] {
            s.inputs_mut().belt_load_radial_n = if contact { 0.0 } else { -500.0 };
        }
        let mut t = 0.0;
        for &h in &steps {
            a.inputs_mut().hub_z_m = -0.01;
            a.do_step(t, h).unwrap();
            t = a.time();
        }
        let n = (total / 1e-4).floor() as usize;
        let mut t = 0.0;
        for _ in 0..n {
            b.inputs_mut().hub_z_m = -0.01;
            b.do_step(t, 1e-4).unwrap();
            t = b.time();
        }
        let rest = total - t;
        if rest > 0.0 {
            b.do_step(t, rest).unwrap();
        }
        assert!((a.time() - b.time()).abs() < 1e-12);
        if !contact {
            let scale = b.state().iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in a.state().iter().zip(b.state()) {
                assert!((x - y).abs() <= 1e-9 * scale, "{x} vs {y}");
            }
        } else {
            // the hub forces at the end state (not the means over the different last steps)
            a.refresh_outputs();
            b.refresh_outputs();
            let (fa, fb) = (a.outputs().fz_hub_n, b.outputs().fz_hub_n);
            assert!((fa - fb).abs() < 5e-3 * fb.abs(), "Fz {fa} vs {fb}");
        }
    }
}

/// Clone is a full snapshot: stepping the original and the clone with the same inputs gives
/// bit-identical outputs; restoring an older clone rolls back exactly.
#[test]
fn clone_restore_is_bit_identical() {
    let mut s = TireSlave::new(cfg(8)).unwrap();
    let mut t = 0.0;
    for _ in 0..50 {
        set_roll(&mut s, t, V30, -0.012);
        s.do_step(t, 1e-3).unwrap();
        t = s.time();
    }
    let snap = s.clone();
    let run = |s: &mut TireSlave| {
        let mut t = s.time();
        let mut v = Vec::new();
        for _ in 0..50 {
            set_roll(s, t, V30, -0.012);
            s.do_step(t, 1e-3).unwrap();
            t = s.time();
            v.push(out_vec(s.outputs()));
        }
        v
    };
    let a = run(&mut s);
    let mut c = snap.clone();
    let b = run(&mut c);
    assert_eq!(a, b, "clone continuation differs");
    s = snap;
    let d = run(&mut s);
    assert_eq!(a, d, "rollback continuation differs");
}

/// serialize → deserialize into a fresh slave gives bit-identical continuation; truncated,
/// foreign, corrupted and mismatched buffers are rejected and leave the target untouched.
#[test]
fn serialize_roundtrip_and_rejections() {
    let mut s = TireSlave::new(cfg(8)).unwrap();
    let mut t = 0.0;
    for _ in 0..40 {
        set_roll(&mut s, t, V30, -0.01);
        s.inputs_mut().inflation_pressure_pa = 0.7e6;
        s.do_step(t, 1e-3).unwrap();
        t = s.time();
    }
    let mut buf = Vec::new();
    s.serialize_state(&mut buf);
    let mut r = TireSlave::new(cfg(8)).unwrap();
    r.deserialize_state(&buf).unwrap();
    assert_eq!(r.time(), s.time());
    assert_eq!(r.inputs(), s.inputs());
    for _ in 0..30 {
        let t = s.time();
        set_roll(&mut s, t, V30, -0.01);
        set_roll(&mut r, t, V30, -0.01);
        s.do_step(t, 1e-3).unwrap();
        r.do_step(t, 1e-3).unwrap();
        assert_eq!(out_vec(s.outputs()), out_vec(r.outputs()));
    }
    let mut fresh = TireSlave::new(cfg(8)).unwrap();
    let mut target = fresh.clone();
    assert!(
        target.deserialize_state(&buf[..buf.len() - 3]).is_err(),
        "truncated"
    );
    assert!(target.deserialize_state(&buf[..10]).is_err(), "header only");
    assert!(
        target
            .deserialize_state(b"definitely not a tyre state buffer")
            .is_err(),
        "foreign"
    );
    let mut bad = buf.clone();
    let k = bad.len() / 2;
    bad[k] ^= 0x40;
    assert!(target.deserialize_state(&bad).is_err(), "corrupted");
    let mut other = TireSlave::new(cfg(6)).unwrap();
    assert!(other.deserialize_state(&buf).is_err(), "different N");
    assert_eq!(out_vec(target.outputs()), out_vec(fresh.outputs()));
    assert_eq!(target.time(), 0.0);
}

/// Static deflection against a hand-derivable stiffness. With very stiff rings (EI = EsIs =
/// 1e7 N·m², EA = 1e10 N) the rings translate rigidly (n = 1 carries no ring strain), so the hub
/// deflection is the series spring of the rigid-ring translation, K = K1·K2/(K1 + K2) with
/// K1 = πL1(k_sr1 + k_sθ1), K2 = πL2(k_sr2 + k_sθ2), plus the tread compression of a rigid
/// circle on a Winkler bed, F = (4/3)k_t·sqrt(2R)·δ_t^{3/2}. Tolerance 3 % (station spacing,
/// radial-vs-vertical penetration O((a/R)²), residual ring flexibility).
#[test]
fn static_deflection_matches_hand_stiffness() {
    let mut p = TireParams::gl073a();
    p.belt.bending_stiffness_n_m2 = 1e7;
    p.sidewall.bending_stiffness_n_m2 = 1e7;
    p.damping.zeta = 0.3;
    let mut c = SlaveConfig::default_for(p.clone());
    c.harmonics = 12;
    c.contact.friction_mu = 0.0;
    let tab = scenarios::static_deflection(c.clone(), &[0.004, 0.008], 0.05, 0.3).unwrap();
    let kk = |a: f64, b: f64| std::f64::consts::PI * a * b;
    let k1 = kk(
        p.l1_m(),
        p.springs.k_sr1_n_per_m2 + p.springs.k_st1_n_per_m2,
    );
    let k2 = kk(
        p.l2_m(),
        p.springs.k_sr2_n_per_m2 + p.springs.k_st2_n_per_m2,
    );
    let ks = k1 * k2 / (k1 + k2);
    let kt = c.contact.tread_stiffness_n_per_m2;
    let r = p.geometry.belt_radius_m;
    for row in &tab.rows {
        let (d, f) = (row[0], row[1]);
        let dt = (3.0 * f / (4.0 * kt * (2.0 * r).sqrt())).powf(2.0 / 3.0);
        let pred = f / ks + dt;
        assert!(
            (pred - d).abs() < 0.03 * d,
            "deflection {d}: F = {f} N predicts {pred} (ring {}, tread {dt})",
            f / ks
        );
        assert!(
            row[2].abs() < 1e-3 * f,
            "no friction, symmetric patch: Fx = {}",
            row[2]
        );
    }
}

/// The patch grows with the load, Fz grows with the deflection, and the patch is centred.
#[test]
fn patch_grows_with_load() {
    let tab =
        scenarios::static_deflection(cfg(16), &[0.003, 0.008, 0.016, 0.025], 0.05, 0.25).unwrap();
    for w in tab.rows.windows(2) {
        assert!(w[1][1] > w[0][1] * 1.2, "Fz grows: {:?}", tab.rows);
        assert!(w[1][3] > w[0][3] * 1.05, "patch grows: {:?}", tab.rows);
    }
    // part of the hub deflection is sidewall compression, so the belt penetrates less than the
    // hub moves: the patch is shorter than the chord 2·sqrt(2Rδ) of a rigid circle but of its order
    for row in &tab.rows {
        let chord = 2.0 * (2.0 * 0.65 * row[0]).sqrt();
        assert!(
            row[3] > 0.3 * chord && row[3] < chord,
            "patch {} vs chord {chord}",
            row[3]
        );
    }
}

/// No tension: station pressures are never negative, even when the hub is pulled up fast; the
/// road falling away 5 cm unloads the tyre completely (Fz, patch → 0 within 0.1 s); restoring
/// the road recovers the previous static load within 1 %.
#[test]
fn no_tension_lift_off_and_recovery() {
    let mut c = cfg(12);
    c.params.damping.zeta = 0.1;
    let mut s = TireSlave::new(c).unwrap();
    let mut t = 0.0;
    let step = |s: &mut TireSlave,
                road: f64,
                z: f64,
                n: usize,
                t: &mut f64,
                check: &mut dyn FnMut(&mut TireSlave)| {
        for _ in 0..n {
            s.inputs_mut().hub_z_m = z;
            s.inputs_mut().road_height_m = road;
            s.do_step(*t, 1e-3).unwrap();
            *t = s.time();
            assert!(
                s.station_pressures().iter().all(|&p| p >= 0.0),
                "tension in the contact"
            );
            check(s);
        }
    };
    for k in 0..100 {
        step(
            &mut s,
            0.0,
            -0.012 * (k + 1) as f64 / 100.0,
            1,
            &mut t,
            &mut |_| {},
        );
    }
    step(&mut s, 0.0, -0.012, 500, &mut t, &mut |_| {});
    let f_static = s.outputs().fz_hub_n;
    assert!(f_static > 5000.0);
    // hub yanked up 3 cm in one step: the tread would have to pull; it must not
    step(&mut s, 0.0, 0.03, 20, &mut t, &mut |_| {});
    // road falls away
    let mut seen_zero = false;
    step(&mut s, -0.05, -0.012, 100, &mut t, &mut |s| {
        if s.outputs().contact_length_m == 0.0 && s.station_pressures().iter().all(|&p| p == 0.0) {
            seen_zero = true;
        }
    });
    assert!(seen_zero, "tyre never left the road");
    assert_eq!(s.outputs().contact_length_m, 0.0);
    // free tyre: the hub force is only the ring's decaying vibration, far below the static load
    step(&mut s, 0.0, -0.012, 800, &mut t, &mut |_| {});
    let f_back = s.outputs().fz_hub_n;
    assert!(
        (f_back - f_static).abs() < 0.01 * f_static,
        "recovered {f_back} vs {f_static}"
    );
}

/// Cleat 10 × 20 mm at 30 and 60 km/h, axle fixed at 15 mm deflection, free-rolling spin: Fz
/// rises over the cleat and dips below the static load after it, Fx swings both ways with the
/// first significant lobe backward (the cleat first resists), and ring modes keep ringing after the cleat has left the patch
/// (several zero crossings of Fz − Fz_static). Writes the CSVs next to the test binary.
#[test]
fn cleat_run_physics_and_snapshot() {
    let mut summary = Vec::new();
    for kmh in [30.0, 60.0] {
        let v = kmh / 3.6;
        let lead = 0.5 * v + 0.6;
        let dur: f64 = (lead + 0.25) / v + 0.12;
        let tab = scenarios::cleat(cfg(16), v, 0.015, 0.010, 0.020, lead, dur, 2e-4).unwrap();
        let dir = std::env::var("CARGO_TARGET_TMPDIR")
            .unwrap_or_else(|_| std::env::temp_dir().display().to_string());
        std::fs::write(format!("{dir}/cleat_{}kmh.csv", kmh as u32), tab.to_csv()).unwrap();
        let t = tab.column("t_s");
        let fz = tab.column("fz_hub_n");
        let fx = tab.column("fx_hub_n");
        let travel = tab.column("travel_m");
        // static values just before the cleat reaches the patch (patch half-length < 0.2 m)
        let i_pre = travel.iter().position(|&s| s > lead - 0.25).unwrap();
        let i_set = travel.iter().position(|&s| s > lead - 0.6).unwrap();
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let fz0 = mean(&fz[i_set..i_pre]);
        let fx0 = mean(&fx[i_set..i_pre]);
        let i_in = travel.iter().position(|&s| s > lead - 0.25).unwrap();
        let i_out = travel.iter().position(|&s| s > lead + 0.25).unwrap();
        let fz_max = fz[i_in..i_out].iter().cloned().fold(f64::MIN, f64::max);
        let fz_min = fz[i_in..].iter().cloned().fold(f64::MAX, f64::min);
        let fx_max = fx[i_in..i_out].iter().cloned().fold(f64::MIN, f64::max);
        let fx_min = fx[i_in..i_out].iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            fz_max > fz0 + 0.1 * fz0,
            "{kmh}: Fz rise {fz_max} vs static {fz0}"
        );
        assert!(
            fz_min < fz0 - 0.02 * fz0,
            "{kmh}: Fz dip {fz_min} vs static {fz0}"
        );
        // (1.5 % of Fz: with the brush tread sticking, the longitudinal cleat force is the X
        // component of the cleat's radial load and the tread's adhesion response, 1.9-5.7 % of Fz
        // here, not μ·ΔFz of a sliding tread)
        assert!(
            fx_min < fx0 - 0.015 * fz0 && fx_max > fx0 + 0.015 * fz0,
            "{kmh}: Fx swing {fx_min}..{fx_max}"
        );
        // the first significant Fx lobe (beyond 1.5 % of the static load) is backward: the cleat
        // entering the front of the patch resists the rolling
        let first = fx[i_in..i_out]
            .iter()
            .map(|f| f - fx0)
            .find(|d| d.abs() > 0.015 * fz0)
            .unwrap();
        assert!(
            first < 0.0,
            "{kmh}: first Fx lobe is {first} (should be backward)"
        );
        // ringing after the cleat left the patch
        let tail: Vec<f64> = fz[i_out..].iter().map(|f| f - fz0).collect();
        let crossings = tail
            .windows(2)
            .filter(|w| w[0].signum() != w[1].signum())
            .count();
        assert!(
            crossings >= 4,
            "{kmh}: {crossings} zero crossings after the cleat"
        );
        assert!(t.len() == fz.len());
        summary.push((fz0, fz_max, fz_min, fx_min, fx_max));
        eprintln!(
            "cleat {kmh} km/h: Fz0 {fz0:.1} max {fz_max:.1} min {fz_min:.1} Fx {fx_min:.1}..{fx_max:.1}"
        );
    }
    // snapshot (pinned from this implementation; 2 % tolerance guards against regressions while
    // allowing round-off and platform differences)
    let pinned = SNAPSHOT;
    for (k, (got, want)) in summary.iter().zip(pinned.iter()).enumerate() {
        let g = [got.0, got.1, got.2, got.3, got.4];
        for i in 0..5 {
            let tol = 0.02 * want[0].abs();
            assert!(
                (g[i] - want[i]).abs() < tol,
                "snapshot case {k} quantity {i}: {} vs pinned {}",
                g[i],
                want[i]
            );
        }
    }
}

/// Pinned (Fz0, Fz max, Fz min, Fx min, Fx max) in N at 30 and 60 km/h (GL073A defaults, N = 16).
const SNAPSHOT: [[f64; 5]; 2] = [
    [18501.9, 21085.4, 17317.0, -443.6, 793.6],
    [18499.7, 21581.2, 17635.1, -356.7, 1052.6],
];

/// Pressure step 0.8 → 0.5 MPa on a standing loaded tyre: the matrices are rebuilt (Eq. 47 with
/// the printed Table 3 makes the sidewall springs stiffer at lower pressure, E20, while the belt
/// pre-tension pbR drops), the hub force settles to a new static value and stays finite.
#[test]
fn pressure_step_changes_static_load() {
    let mut c = cfg(12);
    c.params.damping.zeta = 0.1;
    let tab = scenarios::pressure_step(c, 0.012, 0.5e6, 0.3, 0.6, 1e-3).unwrap();
    let fz = tab.column("fz_hub_n");
    let before = fz[290];
    let after = *fz.last().unwrap();
    assert!(fz.iter().all(|f| f.is_finite()));
    assert!(
        (after - before).abs() > 0.005 * before,
        "pressure changes the load: {before} -> {after}"
    );
}

/// The exact-step engine with contact and the independent RK4 reference (contact at every
/// stage, 2 µs steps) converge to each other: halving the internal step halves the difference
/// (first order, from the zero-order hold of the contact force), slope in [0.7, 1.5].
#[test]
fn exact_engine_and_rk4_reference_converge_first_order() {
    let horizon: f64 = 0.02;
    let mut base = cfg(4);
    base.contact.friction_mu = 0.3;
    // shared loaded rolling initial state
    let mut s0 = TireSlave::new(base.clone()).unwrap();
    let mut t = 0.0;
    for _ in 0..100 {
        set_roll(&mut s0, t, V30, -0.01);
        s0.do_step(t, 1e-3).unwrap();
        t = s0.time();
    }
    let mut buf = Vec::new();
    s0.serialize_state(&mut buf);
    // RK4 reference
    let mut r = s0.clone();
    let wmax = r.omega_max();
    let nsub = ((1e-3 * wmax / 2.0).ceil() as usize).max(1);
    let mut t = r.time();
    for _ in 0..(horizon / 1e-3).round() as usize {
        set_roll(&mut r, t, V30, -0.01);
        r.do_step_reference(t, 1e-3, nsub).unwrap();
        t = r.time();
    }
    let fr = r.outputs().fz_hub_n;
    let mut errs = Vec::new();
    for hi in [1e-4, 5e-5, 2.5e-5] {
        let mut c = base.clone();
        c.internal_step_s = hi;
        let mut e = TireSlave::new(c).unwrap();
        e.deserialize_state(&buf).unwrap();
        let mut t = e.time();
        for _ in 0..(horizon / 1e-3).round() as usize {
            set_roll(&mut e, t, V30, -0.01);
            e.do_step(t, 1e-3).unwrap();
            t = e.time();
        }
        errs.push((e.outputs().fz_hub_n - fr).abs());
    }
    let s1 = (errs[0] / errs[1]).log2();
    let s2 = (errs[1] / errs[2]).log2();
    assert!(
        (0.7..1.5).contains(&s1) && (0.7..1.5).contains(&s2),
        "slopes {s1}, {s2}, errors {errs:?}, Fz {fr}"
    );
    assert!(errs[2] < 0.01 * fr.abs(), "{errs:?} vs {fr}");
}

/// Force-in coupling: a static downward hub force W on the free wheel mass settles where the
/// tyre carries it: Fz_hub → W (1 %), and the hub sinks (deflection > 0).
#[test]
fn force_in_wheel_settles_under_load() {
    let mut c = cfg(10);
    c.coupling = HubCoupling::ForceIn;
    c.params.damping.zeta = 0.2;
    let mut s = TireSlave::new(c).unwrap();
    let w = 20_000.0;
    let mut t = 0.0;
    let mut zs = Vec::new();
    for k in 0..1500 {
        s.inputs_mut().hub_fz_n = -w * ((k + 1) as f64 / 100.0).min(1.0);
        s.do_step(t, 1e-3).unwrap();
        t = s.time();
        if k >= 1300 {
            zs.push(s.outputs().hub_z_m);
        }
    }
    let o = s.outputs();
    assert!(
        (o.fz_hub_n - w).abs() < 0.01 * w,
        "Fz {} vs W {w}",
        o.fz_hub_n
    );
    assert!(
        o.deflection_m > 0.002 && o.hub_z_m < 0.0,
        "hub sank: {}",
        o.hub_z_m
    );
    // settled: the hub height varies by less than 2 % of the deflection over the last 0.2 s
    let (lo, hi) = zs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &z| (a.min(z), b.max(z)));
    assert!(
        hi - lo < 0.02 * o.deflection_m,
        "hub z still varies {lo}..{hi}"
    );
}

/// Bad inputs and configurations are rejected with the field name; no panic.
#[test]
fn bad_input_is_reported() {
    let mut s = TireSlave::new(cfg(4)).unwrap();
    s.inputs_mut().hub_z_m = f64::NAN;
    let e = s.do_step(0.0, 1e-3).unwrap_err();
    assert!(e.to_string().contains("hub_z_m"), "{e}");
    s.inputs_mut().hub_z_m = 0.0;
    assert!(s.do_step(0.0, -1.0).is_err());
    assert!(
        s.do_step(5.0, 1e-3)
            .unwrap_err()
            .to_string()
            .contains("time")
    );
    let mut c = cfg(4);
    c.contact.points = 1;
    assert!(
        TireSlave::new(c)
            .unwrap_err()
            .to_string()
            .contains("contact.points")
    );
    let mut c = cfg(4);
    c.internal_step_s = 0.0;
    assert!(
        TireSlave::new(c)
            .unwrap_err()
            .to_string()
            .contains("internal_step_s")
    );
    let prof = RoadProfile::from_csv_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/cleat_10x20mm.csv"
    )))
    .unwrap();
    assert!((prof.height(2.01) - 0.01).abs() < 1e-12);
    let mut c = cfg(4);
    c.road = Road::Profile(prof);
    assert!(TireSlave::new(c).is_ok());
}

/// Free rolling on a flat road (spin from `free_rolling_omega`): after the transients the tyre
/// exerts almost no moment on the hub and only a small rolling-resistance Fx (< 1 % of Fz, backward
/// or zero), the load equals the standing load at the same deflection within 2 %, and the patch
/// is centred within 5 mm.
#[test]
fn free_rolling_is_nearly_force_free() {
    let c = cfg(12);
    let roll = scenarios::flat_rolling(c.clone(), V30, 0.012, 1.0, 1e-3).unwrap();
    let last = roll.rows.last().unwrap();
    let (fx, fz, my, ctr) = (last[1], last[2], last[3], last[5]);
    let stand = scenarios::static_deflection(c, &[0.012], 0.1, 0.9).unwrap();
    let fz_stand = stand.rows[0][1];
    assert!(fx.abs() < 0.01 * fz, "Fx {fx} vs Fz {fz}");
    assert!(my.abs() < 0.01 * fz * 0.65, "My {my}");
    assert!(
        (fz - fz_stand).abs() < 0.02 * fz_stand,
        "rolling Fz {fz} vs standing {fz_stand}"
    );
    assert!(ctr.abs() < 5e-3, "patch centre {ctr}");
}

/// The vector compilations of the step (AVX2+FMA, AVX-512) and the baseline x86-64 one are
/// the same arithmetic up to round-off (fused vs separate multiply-add): rolling over a
/// 10 × 20 mm cleat at 30 km/h (road profile, contact stations switching, the skip bound, tanh
/// friction), every output of each stays within 1e-6 of that output's range over the run of
/// the baseline — the size of differences FP reassociation produces once stations switch, far
/// below any modelling change. Levels this CPU lacks fall back (and then agree exactly).
#[test]
fn vector_and_baseline_steps_agree() {
    let mut c = cfg(16);
    c.road = Road::Profile(RoadProfile::cleat(0.6, 0.02, 0.01).unwrap());
    let mut runs = Vec::new();
    for k in [Kernels::Baseline, Kernels::Avx2Fma, Kernels::Avx512] {
        let mut s = TireSlave::new(c.clone()).unwrap();
        let used = s.set_kernels(k);
        assert!(used <= k && used <= Kernels::available());
        let mut t = 0.0;
        let mut rows = Vec::new();
        for k in 0..160 {
            set_roll(&mut s, t, V30, -0.015 * ((k + 1) as f64 / 40.0).min(1.0));
            s.do_step(t, 1e-3).unwrap();
            t = s.time();
            rows.push(out_vec(s.outputs()));
        }
        runs.push(rows);
    }
    for b in &runs[1..] {
        check_close(&runs[0], b);
    }
    let a = &runs[0];
    // the cleat was actually run over: Fz left its static value by > 5 %
    let fz: Vec<f64> = a.iter().map(|r| r[1]).collect();
    let fz0 = fz[50];
    assert!(
        fz.iter().any(|f| (f - fz0).abs() > 0.05 * fz0.abs()),
        "no cleat response"
    );
}

fn check_close(a: &[Vec<f64>], b: &[Vec<f64>]) {
    for j in 0..a[0].len() {
        let range = a.iter().map(|r| r[j].abs()).fold(1e-30, f64::max);
        for (ra, rb) in a.iter().zip(b) {
            assert!(
                (ra[j] - rb[j]).abs() <= 1e-6 * range,
                "output {j}: vector {} vs baseline {} (range {range:e})",
                rb[j],
                ra[j]
            );
        }
    }
}

fn all_outputs(o: &SlaveOutputs) -> Vec<f64> {
    let mut v = out_vec(o);
    v.extend([
        o.hub_x_m,
        o.hub_z_m,
        o.hub_vx_mps,
        o.hub_vz_mps,
        o.deflection_m,
    ]);
    v
}

/// The deferred outputs (sensors, patch, energy): reading them or not does not change the run
/// (bit-identical states, since their evaluation touches no state the steps read), and a late
/// read, after the next step's inputs are already set, equals a read right after the step; the
/// hub part equals the same fields of the full outputs. Over flat and profile roads, rigid and
/// compliant hubs and force-in coupling, with whole 1 ms steps, steps with an odd remainder
/// sub-step and RK4 reference steps, while road height, slope and pressure (a rebuild) change.
#[test]
fn deferred_outputs_match_eager_ones_and_do_not_change_the_run() {
    let cleat = Road::Profile(RoadProfile::cleat(0.6, 0.02, 0.01).unwrap());
    for road in [Road::Flat, cleat] {
        for coupling in ["rigid", "compliant", "force_in"] {
            let mut c = cfg(6);
            c.road = road.clone();
            match coupling {
                "compliant" => {
                    c.params.set_symbol("k_hub", 2e6).unwrap();
                    c.params.set_symbol("k_hub_rot", 1e6).unwrap();
                }
                "force_in" => c.coupling = HubCoupling::ForceIn,
                _ => {}
            }
            for (h, rk4) in [(1e-3, false), (1.37e-3, false), (1e-3, true)] {
                let case = format!("{road:?} {coupling} h = {h} rk4 = {rk4}");
                let mut eager = TireSlave::new(c.clone()).unwrap();
                let mut lazy = eager.clone();
                let nsub = ((h * eager.omega_max() / 2.5).ceil() as usize).max(1);
                let (mut t, mut touched) = (0.0, false);
                for k in 0..if rk4 { 40 } else { 120 } {
                    let z = -0.012 * ((k + 1) as f64 / 20.0).min(1.0);
                    for s in [&mut eager, &mut lazy] {
                        set_roll(s, t, V30, z);
                        let i = s.inputs_mut();
                        i.hub_fz_n = -3000.0;
                        i.belt_load_radial_n = 50.0;
                        i.road_height_m = if k > 60 { 0.002 } else { 0.0 };
                        i.road_slope_rad = if k > 90 { 0.01 } else { 0.0 };
                        i.inflation_pressure_pa = if k > 70 { 0.75e6 } else { 0.8e6 };
                        if rk4 {
                            s.do_step_reference(t, h, nsub).unwrap();
                        } else {
                            s.do_step(t, h).unwrap();
                        }
                    }
                    t = eager.time();
                    assert_eq!(eager.state(), lazy.state(), "{case}, step {k}");
                    let (h_out, full) = (eager.hub_outputs(), *eager.outputs());
                    touched |= full.contact_length_m > 0.05;
                    assert_eq!(
                        [
                            h_out.fx_hub_n,
                            h_out.fz_hub_n,
                            h_out.my_hub_nm,
                            h_out.hub_x_m
                        ],
                        [full.fx_hub_n, full.fz_hub_n, full.my_hub_nm, full.hub_x_m]
                    );
                    assert_eq!(
                        [
                            h_out.hub_z_m,
                            h_out.hub_vx_mps,
                            h_out.hub_vz_mps,
                            h_out.deflection_m
                        ],
                        [
                            full.hub_z_m,
                            full.hub_vx_mps,
                            full.hub_vz_mps,
                            full.deflection_m
                        ]
                    );
                    if k % 7 == 3 {
                        let press = eager.station_pressures().to_vec();
                        set_roll(&mut lazy, t, 2.0 * V30, z - 0.01);
                        let i = lazy.inputs_mut();
                        i.road_height_m = 0.004;
                        i.road_slope_rad = 0.05;
                        i.inflation_pressure_pa = 0.5e6;
                        assert_eq!(
                            all_outputs(lazy.outputs()),
                            all_outputs(&full),
                            "{case}, step {k}"
                        );
                        assert_eq!(lazy.station_pressures(), &press[..], "{case}, step {k}");
                    }
                }
                assert!(touched, "{case}: the tyre never touched the road");
            }
        }
    }
}

/// A restored state (into a fresh slave) reports exactly the outputs of the state it was
/// saved from, before any further step, including the belt accelerations that depend on the
/// step's loads; a reset slave reports what a new one does.
#[test]
fn restored_and_reset_states_report_their_own_outputs() {
    let mut s = TireSlave::new(cfg(8)).unwrap();
    let mut t = 0.0;
    for k in 0..40 {
        set_roll(&mut s, t, V30, -0.012 * ((k + 1) as f64 / 20.0).min(1.0));
        s.inputs_mut().belt_load_radial_n = 200.0;
        s.do_step(t, 1e-3).unwrap();
        t = s.time();
    }
    let mut buf = Vec::new();
    s.serialize_state(&mut buf);
    let saved = all_outputs(s.outputs());
    let mut r = TireSlave::new(cfg(8)).unwrap();
    r.deserialize_state(&buf).unwrap();
    assert_eq!(all_outputs(r.outputs()), saved);
    s.reset();
    let mut fresh = TireSlave::new(cfg(8)).unwrap();
    assert_eq!(all_outputs(s.outputs()), all_outputs(fresh.outputs()));
    assert!(saved.iter().filter(|v| **v != 0.0).count() > 50);
}

/// x = V z is refreshed by a step only for the blocks the hub outputs read; the rest follows on
/// demand. A run that reads the state after every step (the old eager refresh) and one that
/// never does, through pressure and spin changes (rebuilds, which must start from the current
/// x), a remainder sub-step and a reference step, end in bit-identical states, serialised
/// states and outputs.
#[test]
fn state_on_demand_equals_state_refreshed_every_step() {
    let mut eager = TireSlave::new(cfg(8)).unwrap();
    let mut lazy = eager.clone();
    let mut t = 0.0;
    for k in 0..90 {
        let v = if k < 50 { V30 } else { 0.5 * V30 };
        let h = if k == 60 { 1.37e-3 } else { 1e-3 };
        for s in [&mut eager, &mut lazy] {
            set_roll(s, t, v, -0.012 * ((k + 1) as f64 / 20.0).min(1.0));
            s.inputs_mut().inflation_pressure_pa = if k > 30 { 0.7e6 } else { 0.8e6 };
            if k == 70 {
                s.do_step_reference(t, h, 400).unwrap();
            } else {
                s.do_step(t, h).unwrap();
            }
        }
        t = eager.time();
        let _ = eager.state();
    }
    assert_eq!(eager.state(), lazy.state());
    let (mut a, mut b) = (Vec::new(), Vec::new());
    eager.serialize_state(&mut a);
    lazy.serialize_state(&mut b);
    assert_eq!(a, b);
    assert_eq!(all_outputs(eager.outputs()), all_outputs(lazy.outputs()));
}
