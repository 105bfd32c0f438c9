//! Where fmi2Instantiate + initialisation spend their time: each exported call timed separately
//! (median and min of `RUNS` fresh instances), plus the engine build alone and the first two
//! steps (a first step that costs much more than the second rebuilds what the build made).
//! Run: cargo run --release -p ringtire-fmi --bin bench_init [-- RUNS]
#![allow(unsafe_code)]

use ringtire::params::TireParams;
use ringtire_fmi::ffi::*;
use ringtire_fmi::instance::start_setup;
use ringtire_fmi::setup::slave_config;
use std::ffi::CString;
use std::time::Instant;

fn stats(name: &str, v: &mut [f64]) {
    v.sort_by(f64::total_cmp);
    let med = v[v.len() / 2];
    println!(
        "{name:<44} median {:>9.3} ms   min {:>9.3} ms",
        med * 1e3,
        v[0] * 1e3
    );
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let d = std::env::temp_dir().join("ringtire bench_init/resources");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("gl073a.toml"), TireParams::gl073a().to_toml_string()).unwrap();
    std::fs::copy(
        ringtire_fmi::pack::default_road_profile_path(),
        d.join("cleat.csv"),
    )
    .unwrap();
    let uri = CString::new(ringtire_fmi::resources::path_to_file_uri(&d)).unwrap();
    let guid = CString::new(ringtire_fmi::GUID).unwrap();
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let names = [
        "fmi2Instantiate",
        "fmi2SetupExperiment + EnterInitializationMode",
        "fmi2ExitInitializationMode (engine build)",
        "first fmi2DoStep (1 ms)",
        "second fmi2DoStep (1 ms)",
        "fmi2FreeInstance",
        "instantiate + initialise + free (total)",
    ];
    let mut t: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for _ in 0..runs {
        unsafe {
            let t0 = Instant::now();
            let c = fmi2Instantiate(
                c"bench".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            let t1 = Instant::now();
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            let t2 = Instant::now();
            assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
            let t3 = Instant::now();
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), fmi2OK);
            let t4 = Instant::now();
            assert_eq!(fmi2DoStep(c, 1e-3, 1e-3, 1), fmi2OK);
            let t5 = Instant::now();
            fmi2FreeInstance(c);
            let t6 = Instant::now();
            let s = |a: Instant, b: Instant| (b - a).as_secs_f64();
            t[0].push(s(t0, t1));
            t[1].push(s(t1, t2));
            t[2].push(s(t2, t3));
            t[3].push(s(t3, t4));
            t[4].push(s(t4, t5));
            t[5].push(s(t5, t6));
            t[6].push(s(t0, t3) + s(t5, t6));
        }
    }
    for (n, v) in names.iter().zip(t.iter_mut()) {
        stats(n, v);
    }
    // the engine build alone (what ExitInitializationMode does), and its parts
    let mut setup = start_setup(TireParams::gl073a());
    setup.road_file = Some(d.join("cleat.csv"));
    let mut cfg_t = Vec::new();
    let mut new_t = Vec::new();
    for _ in 0..runs {
        let a = Instant::now();
        let cfg = slave_config(&setup).unwrap();
        let b = Instant::now();
        let s = ringtire_sim::TireSlave::new(cfg).unwrap();
        let c = Instant::now();
        std::hint::black_box(&s);
        cfg_t.push((b - a).as_secs_f64());
        new_t.push((c - b).as_secs_f64());
    }
    stats("  slave_config (road profile read)", &mut cfg_t);
    stats("  TireSlave::new (N = 16)", &mut new_t);
    let mut toml_t = Vec::new();
    let text = std::fs::read_to_string(d.join("gl073a.toml")).unwrap();
    for _ in 0..runs {
        let a = Instant::now();
        std::hint::black_box(TireParams::from_toml_str(&text).unwrap());
        toml_t.push(a.elapsed().as_secs_f64());
    }
    stats("  tire TOML parse", &mut toml_t);
}
