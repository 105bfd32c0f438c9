//! Master-style scenarios through the exported functions: communication-step independence and a
//! quarter-car loop (motion in / force out) that settles to the static load and rolls over the cleat.
#![allow(unsafe_code)]

mod common;
use common::*;
use ringtire_fmi::ffi::*;

/// Static loading then rolling at constant inputs: a 1 kHz master and a 100 Hz master see the
/// same forces over the common 10 ms grid, because inputs are held over each communication step
/// and the FMU sub-steps internally with min(remaining, internal_step). The hub forces are step
/// means, so the 1 kHz master's mean over each 10 ms window (its impulse / 10 ms) is compared.
#[test]
fn communication_step_1khz_equals_100hz_at_common_times() {
    let res = resource_dir("rate");
    let run = |h: f64| {
        let f = Fmu::new("rate", &res);
        f.init(0.0, Some(0.4));
        let mut out = Vec::new();
        let mut impulse = [0.0; 3];
        let n = (0.4 / h).round() as usize;
        let per = (0.01 / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            // Speed piecewise constant on the 10 ms grid (load at 0, rolling from 0.1 s); the
            // position is the exact integral of that speed, sampled at each communication point.
            let tk = (t / 0.01 + 1e-9).floor() * 0.01;
            let v = if tk >= 0.1 - 1e-12 { 5.0 } else { 0.0 };
            f.set("hub_z", -0.02);
            f.set("hub_vx", v);
            f.set(
                "hub_x",
                if t >= 0.1 - 1e-12 {
                    5.0 * (t - 0.1)
                } else {
                    0.0
                },
            );
            f.set("wheel_omega", v / 0.65);
            assert_eq!(f.step(t, h), fmi2OK, "{:?}", f.lines());
            for (i, name) in impulse.iter_mut().zip(["Fx_hub", "Fz_hub", "My_hub"]) {
                *i += f.get(name) * h;
            }
            if (k + 1) % per == 0 {
                out.push(impulse.map(|i| i / 0.01));
                impulse = [0.0; 3];
            }
        }
        out
    };
    let fast = run(1e-3);
    let slow = run(1e-2);
    assert_eq!(fast.len(), slow.len());
    let fz_scale = slow.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
    assert!(fz_scale > 1e3, "the tyre is loaded: max Fz {fz_scale}");
    for (i, (a, b)) in fast.iter().zip(slow.iter()).enumerate() {
        for j in 0..3 {
            // Same exact-discretisation sub-steps in both runs; only rounding differs.
            assert!(
                (a[j] - b[j]).abs() <= 1e-9 * fz_scale,
                "t = {} s, output {j}: 1 kHz {} vs 100 Hz {}",
                (i + 1) as f64 * 0.01,
                a[j],
                b[j]
            );
        }
    }
}

/// Quarter car: body mass m on the tyre (motion in: hub_z, hub_vz, hub_x, hub_vx, wheel_omega;
/// force out: Fz_hub), explicit coupling at 1 kHz with a body damper. Settles to m·g, rolls over
/// the 10 mm cleat at 2 m of travel and settles again, with no instability.
#[test]
fn quarter_car_settles_to_static_load_and_rolls_over_cleat() {
    let res = resource_dir("qcar");
    let f = Fmu::new("qcar", &res);
    f.init(0.0, None);
    let (m, g) = (2000.0f64, 9.81f64);
    let load = m * g;
    let h = 1e-3;
    let (mut z, mut vz, mut x) = (0.0f64, 0.0f64, 0.0f64);
    let c_body = 2.0 * 0.5 * (3.0e6 * m).sqrt(); // damper to ground for settling
    let mut fz = 0.0;
    let mut t = 0.0;
    let mut peak: f64 = 0.0;
    let mut history = Vec::new();
    let total = 2.5f64;
    let roll_start = 1.0;
    let v_roll = 5.0;
    let n = (total / h).round() as usize;
    for k in 0..n {
        let v = if t >= roll_start { v_roll } else { 0.0 };
        f.set("hub_z", z);
        f.set("hub_vz", vz);
        f.set("hub_x", x);
        f.set("hub_vx", v);
        f.set("wheel_omega", v / 0.65);
        assert_eq!(f.step(t, h), fmi2OK, "{:?}", f.lines());
        fz = f.get("Fz_hub");
        assert!(fz.is_finite());
        // body: m z'' = Fz_hub - m g - c vz (semi-implicit Euler)
        let a = (fz - load - c_body * vz) / m;
        vz += a * h;
        z += vz * h;
        x += v * h;
        t = (k + 1) as f64 * h;
        if t > roll_start {
            peak = peak.max((fz - load).abs());
        }
        history.push((t, x, fz));
        if (t - roll_start).abs() < 0.5 * h {
            // settled at rest: within 0.5 % of the static load
            assert!(
                (fz - load).abs() < 5e-3 * load,
                "static Fz {fz} vs m g {load}"
            );
            assert!(z < 0.0, "the tyre is compressed: hub_z {z}");
        }
    }
    // The cleat at 2 m is reached at t = 1.4 s: the force must react, stay bounded, then decay.
    assert!(x > 2.5, "rolled past the cleat: x = {x}");
    assert!(
        peak > 0.05 * load,
        "the cleat excites the tyre: peak {peak}"
    );
    assert!(peak < 5.0 * load, "bounded response: peak {peak}");
    let late: Vec<f64> = history
        .iter()
        .filter(|r| r.0 > total - 0.2)
        .map(|r| r.2)
        .collect();
    let dev = late.iter().map(|v| (v - load).abs()).fold(0.0, f64::max);
    assert!(
        dev < 0.1 * load,
        "settles again after the cleat: {dev} N deviation, final {fz}"
    );
}

/// Force in: a constant downward force on the wheel mass (hub_fz < 0) with road contact; the
/// wheel sinks until the tyre carries it, the hub motion outputs settle (velocity ≈ 0) and the
/// tyre's force on the hub balances the applied one.
#[test]
fn force_in_mode_settles_under_a_hub_load() {
    let res = resource_dir("forcein");
    let f = Fmu::new("forcein", &res);
    assert_eq!(f.set_int("hub_coupling", 1), fmi2OK);
    assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
    f.init(0.0, None);
    let load = 2.0e4;
    let h = 1e-3;
    let mut last = (0.0, 0.0, 0.0);
    // Smooth (half-cosine) load ramp over 1 s, then 0.5 s hold: the lightly damped
    // wheel-on-tyre bounce mode (~10 Hz) is barely excited, so the end state is quasi-static.
    for k in 0..1500 {
        let t = k as f64 * h;
        let ramp = if t < 1.0 {
            0.5 * (1.0 - (std::f64::consts::PI * t).cos())
        } else {
            1.0
        };
        assert_eq!(f.set("hub_fz", -load * ramp), fmi2OK);
        assert_eq!(f.step(k as f64 * h, h), fmi2OK, "{:?}", f.lines());
        last = (f.get("hub_z_out"), f.get("hub_vz_out"), f.get("Fz_hub"));
        assert!(last.0.is_finite() && last.1.is_finite());
        if k % 100 == 99 && std::env::var("RT_DEBUG").is_ok() {
            eprintln!("{k} {:?}", last);
        }
    }
    let (z, vz, fz) = last;
    assert!(z < -1e-3, "the loaded wheel sinks: hub_z_out = {z}");
    assert!(vz.abs() < 0.02, "settled: hub_vz_out = {vz}");
    assert!(
        (fz - load).abs() < 0.05 * load,
        "tyre carries the load: Fz_hub = {fz}"
    );
}

/// The `hub_compliance` extension is a model feature of the FMU, not only of the fitter: with
/// `k_hub` = 1e6 N/m set as a parameter (the order of the tyre's own vertical stiffness), the
/// hub spring acts in series with the tyre (secant stiffness ≈ 1.5 MN/m at 30 mm), so the same
/// 30 mm hub lowering carries 0.3-0.8 of the rigid-hub load: series secant k_t·k_h/(k_t + k_h)
/// ≈ 0.4 k_t, lowered a little more by the contact's progressive stiffness at the smaller tyre
/// deflection (the sim's own test checks the series law to 0.5 %).
#[test]
fn hub_compliance_parameter_softens_the_static_load() {
    let res = resource_dir("hubc");
    let run = |k_hub: Option<f64>| {
        let f = Fmu::new("hubc", &res);
        assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
        if let Some(k) = k_hub {
            assert_eq!(f.set("k_hub", k), fmi2OK, "{:?}", f.lines());
        }
        f.init(0.0, None);
        let h = 1e-3;
        for k in 0..1500 {
            let ramp = ((k + 1) as f64 / 300.0).min(1.0);
            assert_eq!(f.set("hub_z", -0.03 * ramp), fmi2OK);
            assert_eq!(f.step(k as f64 * h, h), fmi2OK, "{:?}", f.lines());
        }
        f.get("Fz_hub")
    };
    let rigid = run(None);
    let soft = run(Some(1e6));
    assert!(rigid > 1e4, "rigid hub carries the load: {rigid}");
    assert!(
        soft < 0.8 * rigid && soft > 0.3 * rigid,
        "compliant hub {soft} N vs rigid {rigid} N"
    );
}
