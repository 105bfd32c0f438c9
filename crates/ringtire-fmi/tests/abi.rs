//! In-process tests of the exported FMI 2.0 CS functions (through the rlib): state machine,
//! misuse statuses and log lines, GUID, resource URIs, rollback and serialisation, threads.
#![allow(unsafe_code)]

mod common;
use common::*;
use ringtire_fmi::ffi::*;
use ringtire_fmi::instance::FmiState;

#[test]
fn inquiry_functions() {
    let s = |p: *const std::ffi::c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_str().unwrap();
    assert_eq!(s(fmi2GetVersion()), "2.0");
    assert_eq!(s(fmi2GetTypesPlatform()), "default");
}

#[test]
fn state_machine_and_misuse_give_errors_with_log_lines() {
    let res = resource_dir("sm");
    let f = Fmu::new("tyreFL", &res);
    // DoStep / GetReal before initialisation: wrong state.
    assert_eq!(f.step(0.0, 1e-3), fmi2Error);
    let l = f.last_line();
    assert!(l.starts_with("tyreFL|3|logStatusError|"), "{l}");
    assert!(
        l.contains("fmi2DoStep is not allowed in state Instantiated"),
        "{l}"
    );
    assert_eq!(unsafe { component_state(f.c) }, Some(FmiState::Error));
    // Reset recovers to Instantiated with start values.
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    assert_eq!(
        unsafe { component_state(f.c) },
        Some(FmiState::Instantiated)
    );
    // count 0 with NULL arrays is fine; NULL with count > 0 is an error.
    assert_eq!(
        unsafe { fmi2SetReal(f.c, std::ptr::null(), 0, std::ptr::null()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, std::ptr::null()) },
        fmi2Error
    );
    assert!(
        f.last_line().contains("argument vr is NULL"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };
    // Unknown value reference, NaN and Inf inputs.
    let bad = 9999u32;
    assert_eq!(unsafe { fmi2SetReal(f.c, &bad, 1, &1.0) }, fmi2Error);
    assert!(
        f.last_line().contains("unknown Real value reference 9999"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set("hub_z", f64::NAN), fmi2Error);
    assert!(
        f.last_line()
            .contains("hub_z (vr 2): value NaN is not finite"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set("hub_fz", f64::INFINITY), fmi2Error);
    unsafe { fmi2Reset(f.c) };
    // Outputs cannot be set; out-of-range enum.
    assert_eq!(f.set("Fz_hub", 1.0), fmi2Error);
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_int("hub_coupling", 7), fmi2Error);
    assert!(
        f.last_line().contains("outside [0, 1]"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };

    f.init(0.0, Some(0.01));
    assert_eq!(
        unsafe { component_state(f.c) },
        Some(FmiState::StepComplete)
    );
    // Fixed parameter after initialisation: error; tunable pressure: fine.
    assert_eq!(f.set("EI", 50.0), fmi2Error);
    assert!(
        f.last_line().contains("EI is a fixed parameter"),
        "{}",
        f.last_line()
    );
    let snap_reset = unsafe { fmi2Reset(f.c) };
    assert_eq!(snap_reset, fmi2OK);
    f.init(0.0, Some(0.01));
    assert_eq!(f.set("inflation_pressure", 7.0e5), fmi2OK);
    assert_eq!(f.step(0.0, 5e-3), fmi2OK);
    // Communication point that does not continue the last one (beyond float drift).
    assert_eq!(f.step(4e-3, 1e-3), fmi2Error);
    assert!(
        f.last_line().contains("does not continue the last one"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };
    f.init(0.0, Some(0.01));
    // Float drift is accepted: 0.1 + 0.2 style error.
    assert_eq!(f.step(0.0, 0.003), fmi2OK);
    assert_eq!(f.step(0.003 + 1e-15, 0.003), fmi2OK);
    // Past stopTime.
    assert_eq!(f.step(0.006 + 1e-15, 0.005), fmi2Error);
    assert!(
        f.last_line().contains("passes stopTime"),
        "{}",
        f.last_line()
    );
    unsafe { fmi2Reset(f.c) };
    f.init(0.0, None);
    // Status family: no async step.
    let mut st = fmi2OK;
    assert_eq!(
        unsafe { fmi2GetStatus(f.c, fmi2DoStepStatus, &mut st) },
        fmi2Discard
    );
    assert!(
        f.last_line().contains("no asynchronous step"),
        "{}",
        f.last_line()
    );
    let mut t = -1.0;
    assert_eq!(f.step(0.0, 2e-3), fmi2OK);
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert_eq!(t, 2e-3);
    let mut b = 7;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b) },
        fmi2OK
    );
    assert_eq!(b, fmi2False);
    let mut s: fmi2String = std::ptr::null();
    assert_eq!(
        unsafe { fmi2GetStringStatus(f.c, fmi2PendingStatus, &mut s) },
        fmi2Discard
    );
    let mut i = 0;
    assert_eq!(
        unsafe { fmi2GetIntegerStatus(f.c, fmi2DoStepStatus, &mut i) },
        fmi2Error
    );
    unsafe { fmi2Reset(f.c) };
    f.init(0.0, None);
    // No pending step to cancel.
    assert_eq!(unsafe { fmi2CancelStep(f.c) }, fmi2Error);
    unsafe { fmi2Reset(f.c) };
    f.init(0.0, None);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2Error);
    // NULL instance.
    assert_eq!(
        unsafe { fmi2DoStep(std::ptr::null_mut(), 0.0, 1e-3, 0) },
        fmi2Error
    );
    unsafe { fmi2FreeInstance(std::ptr::null_mut()) };
}

#[test]
fn wrong_guid_and_wrong_type_are_refused_with_env_and_name() {
    let res = resource_dir("guid");
    let uri = ringtire_fmi::resources::path_to_file_uri(&res);
    let (f, log) = Fmu::instantiate_with(
        "tyreRR",
        "{00000000-dead-beef-0000-000000000000}",
        Some(&uri),
    );
    assert!(f.is_none());
    let l = log.lock().unwrap().clone();
    // The line arrived through the environment pointer we passed, with our instance name.
    assert_eq!(l.len(), 1, "{l:?}");
    assert!(
        l[0].starts_with("tyreRR|3|logStatusError|fmi2Instantiate: GUID"),
        "{l:?}"
    );
    assert!(l[0].contains(ringtire_fmi::GUID));
    // Model Exchange is refused.
    let log2: Box<Log> = Box::new(std::sync::Mutex::new(Vec::new()));
    let cb = callbacks(&log2);
    let g = std::ffi::CString::new(ringtire_fmi::GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"me".as_ptr(),
            fmi2ModelExchange,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(log2.lock().unwrap()[0].contains("Co-Simulation only"));
    // Bad resource location.
    let (f, log) = Fmu::instantiate_with("x", ringtire_fmi::GUID, Some("http://example.com/r"));
    assert!(f.is_none());
    assert!(log.lock().unwrap()[0].contains("not a file URI"));
}

#[test]
fn resource_location_forms_and_string_overrides() {
    let res = resource_dir("uri");
    assert!(res.to_string_lossy().contains(' '));
    let enc = ringtire_fmi::resources::path_to_file_uri(&res);
    assert!(enc.contains("%20"));
    for uri in [
        enc.clone(),
        format!("{enc}/"),
        enc.replacen("file://", "file:", 1),
    ] {
        let (f, log) = Fmu::instantiate_with("u", ringtire_fmi::GUID, Some(&uri));
        let f = f.unwrap_or_else(|| panic!("{uri}: {:?}", log.lock().unwrap()));
        f.init(0.0, None);
        assert_eq!(f.get("R"), 0.65);
    }
    // tire_file override: a modified copy in resources/ changes the parameter read back.
    let mut p = ringtire::params::TireParams::gl073a();
    p.set_symbol("EI", 61.0).unwrap();
    std::fs::write(res.join("stiff belt.toml"), p.to_toml_string()).unwrap();
    let f = Fmu::new("o", &res);
    assert_eq!(f.set("zeta", 0.03), fmi2OK); // explicit set survives a later tire_file change
    assert_eq!(
        f.set_str("tire_file", "stiff belt.toml"),
        fmi2OK,
        "{:?}",
        f.lines()
    );
    assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
    f.init(0.0, None);
    assert_eq!(f.get("EI"), 61.0);
    assert_eq!(f.get("zeta"), 0.03);
    // A missing file is an error naming it.
    unsafe { fmi2Reset(f.c) };
    assert_eq!(f.set_str("tire_file", "nope.toml"), fmi2Error);
    assert!(f.last_line().contains("nope.toml"), "{}", f.last_line());
}

fn loaded(f: &Fmu) {
    assert_eq!(f.set("hub_z", -0.02), fmi2OK);
}

#[test]
fn rollback_and_serialization_continue_bit_identically() {
    let res = resource_dir("state");
    let f = Fmu::new("a", &res);
    f.init(0.0, None);
    loaded(&f);
    let outs = output_vrs();
    let h = 1e-3;
    for k in 0..10 {
        assert_eq!(f.step(k as f64 * h, h), fmi2OK);
    }
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2OK);
    let run = |f: &Fmu, k0: usize| -> Vec<Vec<f64>> {
        (k0..k0 + 10)
            .map(|k| {
                assert_eq!(f.step(k as f64 * h, h), fmi2OK, "{:?}", f.lines());
                f.get_many(&outs)
            })
            .collect()
    };
    let first = run(&f, 10);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    let again = run(&f, 10);
    assert_eq!(first, again, "rollback must continue bit-identically");
    assert!(first[9][1].abs() > 0.0, "Fz_hub must respond to the load");

    // Serialize the snapshot, load it into a second instance, continue there.
    let mut n = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut n) },
        fmi2OK
    );
    let mut buf = vec![0i8; n];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), n) },
        fmi2OK
    );
    let g = Fmu::new("b", &res);
    let mut s2: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, buf.as_ptr(), n, &mut s2) },
        fmi2OK,
        "{:?}",
        g.lines()
    );
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, s2) }, fmi2OK);
    let other = run(&g, 10);
    assert_eq!(
        first, other,
        "deserialized state must continue bit-identically"
    );

    // Truncated, corrupted and foreign buffers are rejected.
    let mut s3: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, buf.as_ptr(), n - 9, &mut s3) },
        fmi2Error
    );
    assert!(
        g.last_line().contains("serialized FMU state"),
        "{}",
        g.last_line()
    );
    let mut bad = buf.clone();
    bad[n / 2] ^= 0x55;
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, bad.as_ptr(), n, &mut s3) },
        fmi2Error
    );
    assert!(g.last_line().contains("checksum"), "{}", g.last_line());
    let foreign = [1i8; 64];
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, foreign.as_ptr(), 64, &mut s3) },
        fmi2Error
    );
    assert!(g.last_line().contains("bad magic"), "{}", g.last_line());
    // Another format version (bytes 8..12 of the header) is named, not misread.
    let mut newer = buf.clone();
    newer[8] = newer[8].wrapping_add(1);
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, newer.as_ptr(), n, &mut s3) },
        fmi2Error
    );
    assert!(g.last_line().contains("version"), "{}", g.last_line());
    // Bytes after the state, and a buffer shorter than the header.
    let mut longer = buf.clone();
    longer.push(0);
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, longer.as_ptr(), n + 1, &mut s3) },
        fmi2Error
    );
    assert!(g.last_line().contains("extended"), "{}", g.last_line());
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, buf.as_ptr(), 5, &mut s3) },
        fmi2Error
    );
    assert!(g.last_line().contains("header"), "{}", g.last_line());
    // A correct header and checksum over a payload that is not an FMU state (cut short):
    // the decoder refuses it rather than reading past the end or panicking.
    let payload: Vec<u8> = buf[28..n - 40].iter().map(|b| *b as u8).collect();
    let mut resealed: Vec<u8> = buf[..12].iter().map(|b| *b as u8).collect();
    resealed.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    resealed.extend_from_slice(&ringtire_sim::fnv1a(&payload).to_le_bytes());
    resealed.extend_from_slice(&payload);
    assert_eq!(
        unsafe {
            fmi2DeSerializeFMUstate(g.c, resealed.as_ptr() as *const i8, resealed.len(), &mut s3)
        },
        fmi2Error
    );
    assert!(
        g.last_line().contains("does not decode"),
        "{}",
        g.last_line()
    );
    assert!(s3.is_null());
    // A too-small buffer is an error, not an overflow.
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), n - 1) },
        fmi2Error
    );
    unsafe {
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(g.c, &mut s2), fmi2OK);
    }
}

#[test]
fn reset_restores_start_values() {
    let res = resource_dir("reset");
    let f = Fmu::new("r", &res);
    let starts: Vec<(String, f64)> = ringtire_fmi::variables::variables()
        .into_iter()
        .filter_map(|v| match v.start {
            ringtire_fmi::variables::Start::Real(x) => Some((v.name, x)),
            _ => None,
        })
        .collect();
    assert_eq!(f.set("hub_z", -0.01), fmi2OK);
    assert_eq!(f.set("EI", 55.0), fmi2OK);
    assert_eq!(f.set("sensor_angle[3]", 1.0), fmi2OK);
    assert_eq!(f.set_int("harmonics", 8), fmi2OK);
    f.init(0.0, None);
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    }
    for (n, x) in starts {
        assert_eq!(f.get(&n).to_bits(), x.to_bits(), "{n} after reset");
    }
    let mut k = 0;
    let r = vr("harmonics");
    assert_eq!(unsafe { fmi2GetInteger(f.c, &r, 1, &mut k) }, fmi2OK);
    assert_eq!(k, ringtire_fmi::variables::DEFAULT_HARMONICS);
}

#[test]
fn two_instances_on_two_threads_are_independent_and_deterministic() {
    let res = resource_dir("threads");
    let sim = move |p: f64| {
        let f = Fmu::new(&format!("p{p}"), &res);
        assert_eq!(f.set("inflation_pressure", p), fmi2OK);
        f.init(0.0, None);
        loaded(&f);
        let mut fz = Vec::new();
        for k in 0..50 {
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
            fz.push(f.get("Fz_hub"));
        }
        fz
    };
    let (sa, sb) = (sim.clone(), sim.clone());
    let a = std::thread::spawn(move || sa(8.0e5));
    let b = std::thread::spawn(move || sb(5.0e5));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert_eq!(a, sim(8.0e5), "threaded run equals a sequential run");
    assert_ne!(a, b, "the pressure changes the response");
}

#[test]
fn directional_derivative_matches_finite_differences_of_get_real() {
    let res = resource_dir("dd");
    let f = Fmu::new("d", &res);
    assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
    f.init(0.0, None);
    loaded(&f);
    for k in 0..20 {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let t = 20e-3;
    let unk = [vr("Fz_hub"), vr("Fx_hub"), vr("sensor[1].belt_ur")];
    for name in ["hub_z", "hub_vz", "hub_x"] {
        let known = [vr(name)];
        let mut dd = [f64::NAN; 3];
        let st = unsafe {
            fmi2GetDirectionalDerivative(
                f.c,
                unk.as_ptr(),
                3,
                known.as_ptr(),
                1,
                &1.0,
                dd.as_mut_ptr(),
            )
        };
        assert_eq!(st, fmi2OK, "{:?}", f.lines());
        // What fmi2GetReal returns after fmi2SetReal of the input, central differences (the
        // outputs are the last step's: both sides must be exactly 0)
        let u0 = f.get(name);
        let d = 1e-6;
        let probe = |u: f64| {
            assert_eq!(f.set(name, u), fmi2OK);
            f.get_many(&unk)
        };
        let (p, m) = (probe(u0 + d), probe(u0 - d));
        assert_eq!(f.set(name, u0), fmi2OK);
        for i in 0..3 {
            let fd = (p[i] - m[i]) / (2.0 * d);
            assert_eq!(dd[i], fd, "unknown {i} vs known {name}");
        }
    }
    // ... and the inputs act through the step (the zero above is not a missing response).
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut s) };
    let z0 = f.get("hub_z");
    let after = |z: f64| {
        unsafe { fmi2SetFMUstate(f.c, s) };
        assert_eq!(f.set("hub_z", z), fmi2OK);
        assert_eq!(f.step(t, 1e-3), fmi2OK);
        f.get("Fz_hub")
    };
    let (fp, fm) = (after(z0 + 1e-5), after(z0 - 1e-5));
    assert!(
        fm - fp > 1e3 * 2e-5,
        "Fz_hub after the step responds to hub_z: {fp} vs {fm}"
    );
    unsafe { fmi2FreeFMUstate(f.c, &mut s) };
    // Unknowns must be outputs, knowns inputs.
    let mut dd = [0.0; 3];
    let wrong = [vr("EI")];
    let st = unsafe {
        fmi2GetDirectionalDerivative(
            f.c,
            unk.as_ptr(),
            1,
            wrong.as_ptr(),
            1,
            &1.0,
            dd.as_mut_ptr(),
        )
    };
    assert_eq!(st, fmi2Error);
}

#[test]
fn input_derivatives_are_used_as_first_order_hold() {
    let res = resource_dir("foh");
    // The hub lowered on a ramp given by der(hub_z) over one 2 ms step (a) vs the same ramp as
    // two 1 ms steps (b, each from the ramp's value): the same path, so the same end state and
    // a's step mean of Fz_hub is the mean of b's two; without the derivative (c) the hub is held.
    let a = Fmu::new("a", &res);
    let b = Fmu::new("b", &res);
    let c = Fmu::new("c", &res);
    for f in [&a, &b, &c] {
        assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
        f.init(0.0, None);
        assert_eq!(f.set("hub_z", -0.01), fmi2OK);
    }
    let h = 2e-3;
    let rate = -1.0; // m/s
    let r = vr("hub_z");
    let ord = 1;
    let ramp = |f: &Fmu, z: f64| {
        assert_eq!(f.set("hub_z", z), fmi2OK);
        assert_eq!(
            unsafe { fmi2SetRealInputDerivatives(f.c, &r, 1, &ord, &rate) },
            fmi2OK
        );
    };
    ramp(&a, -0.01);
    assert_eq!(a.step(0.0, h), fmi2OK);
    ramp(&b, -0.01);
    assert_eq!(b.step(0.0, 0.5 * h), fmi2OK);
    let fz_b1 = b.get("Fz_hub");
    ramp(&b, -0.01 + 0.5 * h * rate);
    assert_eq!(b.step(0.5 * h, 0.5 * h), fmi2OK);
    let fz_b2 = b.get("Fz_hub");
    assert_eq!(c.step(0.0, h), fmi2OK);
    let fz_a = a.get("Fz_hub");
    // round-off of the sub-step times (1e-16 relative, amplified by the stiff hub rows)
    let tol = 1e-9 * fz_a.abs();
    assert!(
        (fz_a - 0.5 * (fz_b1 + fz_b2)).abs() <= tol,
        "{fz_a} vs {fz_b1}, {fz_b2}"
    );
    for name in [
        "hub_z_out",
        "deflection",
        "sensor[1].belt_ur",
        "sensor[1].side_ur",
    ] {
        let (va, vb) = (a.get(name), b.get(name));
        assert!(
            (va - vb).abs() <= 1e-9 * va.abs().max(1e-9),
            "{name}: {va} vs {vb}"
        );
    }
    assert!((a.get("hub_z_out") - (-0.01 + rate * h)).abs() < 1e-15);
    let fz_c = c.get("Fz_hub");
    assert!(
        fz_a - fz_c > 1e3,
        "the ramp lowers the hub by 2 mm: {fz_a} vs held {fz_c}"
    );
    // Order 2 is refused.
    let ord2 = 2;
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(a.c, &r, 1, &ord2, &rate) },
        fmi2Error
    );
    // Output derivatives are not provided (maxOutputDerivativeOrder = 0).
    let mut v = 0.0;
    let fz = vr("Fz_hub");
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(b.c, &fz, 1, &ord, &mut v) },
        fmi2Error
    );
}

/// The cdylib exports exactly the 34 fmi2 functions (checked with `nm -D --defined-only` when
/// binutils are installed; the version script is crates/ringtire-fmi/exports.map).
#[test]
fn cdylib_exports_only_fmi2_symbols() {
    let exe = std::env::current_exe().unwrap();
    let so = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("libringtire_fmi.so");
    if !so.is_file() {
        eprintln!("skipped: {} not built", so.display());
        return;
    }
    let Ok(out) = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
    else {
        eprintln!("skipped: nm not available");
        return;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let syms: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .collect();
    assert_eq!(syms.len(), 34, "{syms:?}");
    assert!(syms.iter().all(|s| s.starts_with("fmi2")), "{syms:?}");
}

/// A master that writes every parameter's start value back (some do) gets exactly the default
/// behaviour: extension symbols at their defaults do not switch extensions on.
#[test]
fn writing_back_all_start_values_changes_nothing() {
    let res = resource_dir("writeback");
    let run = |write_back: bool| {
        let f = Fmu::new("w", &res);
        if write_back {
            for v in ringtire_fmi::variables::variables() {
                if let (
                    ringtire_fmi::variables::Causality::Parameter,
                    ringtire_fmi::variables::Start::Real(x),
                ) = (v.causality, &v.start)
                {
                    assert_eq!(f.set(&v.name, *x), fmi2OK, "{}: {:?}", v.name, f.lines());
                }
            }
        }
        f.init(0.0, None);
        loaded(&f);
        (0..20)
            .map(|k| {
                assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
                f.get("Fz_hub")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(false), run(true));
}

/// The sensors, patch and energy are fetched from the engine only when read: an instance that
/// reads only the eight hub outputs every step (in a call of their own) and everything at a few
/// points, also right after restoring an FMU state taken while they were unread and after
/// deserialising that state into another instance, reports exactly what an instance reading
/// everything every step reports. Rolling, so every hub output moves.
#[test]
fn outputs_read_late_equal_outputs_read_every_step() {
    let res = resource_dir("late");
    let (every, late) = (Fmu::new("every", &res), Fmu::new("late", &res));
    let outs = output_vrs();
    let hub_names = [
        "Fx_hub",
        "Fz_hub",
        "My_hub",
        "hub_x_out",
        "hub_z_out",
        "hub_vx_out",
        "hub_vz_out",
        "deflection",
    ];
    let hub: Vec<u32> = hub_names.iter().map(|n| vr(n)).collect();
    let pos: Vec<usize> = hub
        .iter()
        .map(|v| outs.iter().position(|o| o == v).unwrap())
        .collect();
    let (h, v) = (1e-3, 8.0);
    let mut snap: fmi2FMUstate = std::ptr::null_mut();
    let mut at_snap = Vec::new();
    for f in [&every, &late] {
        f.init(0.0, None);
    }
    let mut seen = vec![std::collections::BTreeSet::new(); hub.len()];
    for k in 0..60 {
        let t = k as f64 * h;
        for f in [&every, &late] {
            assert_eq!(f.set("hub_x", v * t), fmi2OK);
            assert_eq!(f.set("hub_vx", v), fmi2OK);
            assert_eq!(f.set("wheel_omega", v / 0.6), fmi2OK);
            assert_eq!(
                f.set("hub_z", -0.02 * ((k + 1) as f64 / 30.0).min(1.0)),
                fmi2OK
            );
            assert_eq!(
                f.set("hub_vz", if k < 30 { -0.02 / 30e-3 } else { 0.0 }),
                fmi2OK
            );
            assert_eq!(f.step(t, h), fmi2OK);
        }
        let all = every.get_many(&outs);
        let hub_now = late.get_many(&hub);
        for (j, (&p, x)) in pos.iter().zip(&hub_now).enumerate() {
            assert_eq!(*x, all[p], "{} at step {k}", hub_names[j]);
            seen[j].insert(x.to_bits());
        }
        if k == 40 {
            assert_eq!(unsafe { fmi2GetFMUstate(late.c, &mut snap) }, fmi2OK);
            at_snap = all.clone();
        }
        if k % 13 == 7 || k == 59 {
            assert_eq!(late.get_many(&outs), all, "step {k}");
        }
    }
    for (j, s) in seen.iter().enumerate() {
        // hub_vx_out is the constant input speed; every other one moves while rolling in
        assert!(
            s.len() > 1 || hub_names[j] == "hub_vx_out",
            "{} never changed",
            hub_names[j]
        );
    }
    assert_eq!(unsafe { fmi2SetFMUstate(late.c, snap) }, fmi2OK);
    assert_eq!(late.get_many(&outs), at_snap, "after fmi2SetFMUstate");
    // serialised and loaded into the other instance: the same outputs before any step
    let mut n = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(late.c, snap, &mut n) },
        fmi2OK
    );
    let mut buf = vec![0i8; n];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(late.c, snap, buf.as_mut_ptr(), n) },
        fmi2OK
    );
    let mut s2: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(every.c, buf.as_ptr(), n, &mut s2) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(every.c, s2) }, fmi2OK);
    assert_eq!(every.get_many(&outs), at_snap, "after deserialisation");
    assert!(
        at_snap.iter().filter(|v| **v != 0.0).count() > 50,
        "outputs must respond"
    );
    unsafe {
        assert_eq!(fmi2FreeFMUstate(late.c, &mut snap), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(every.c, &mut s2), fmi2OK);
    }
}
