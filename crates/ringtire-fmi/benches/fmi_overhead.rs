//! FMI-layer cost: (a) the engine's own step (TireSlave, inputs set and outputs read as plain
//! structs), (b) the same step through fmi2SetReal(all inputs) + fmi2DoStep + fmi2GetReal(all
//! outputs), (c) the get/set alone, (d) instantiate + initialise (+ free).
//! Overhead per step = (b) − (a). Run: cargo bench -p ringtire-fmi --bench fmi_overhead
#![allow(unsafe_code)]

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use ringtire::params::TireParams;
use ringtire_fmi::ffi::*;
use ringtire_fmi::instance::start_setup;
use ringtire_fmi::setup::slave_config;
use ringtire_fmi::variables::{Causality, variables};
use ringtire_sim::TireSlave;
use std::ffi::CString;

fn resources() -> std::path::PathBuf {
    let d = std::env::temp_dir().join("ringtire fmi bench/resources");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("gl073a.toml"), TireParams::gl073a().to_toml_string()).unwrap();
    std::fs::copy(
        ringtire_fmi::pack::default_road_profile_path(),
        d.join("cleat.csv"),
    )
    .unwrap();
    d
}

fn instantiate(uri: &CString, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let guid = CString::new(ringtire_fmi::GUID).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            c"bench".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            uri.as_ptr(),
            cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        c
    }
}

fn bench(cr: &mut Criterion) {
    let res = resources();
    let uri = CString::new(ringtire_fmi::resources::path_to_file_uri(&res)).unwrap();
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let vars = variables();
    let in_vrs: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.vr)
        .collect();
    let out_vrs: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let mut in_vals = vec![0.0; in_vrs.len()];
    in_vals[1] = -0.02; // hub_z
    let mut out_vals = vec![0.0; out_vrs.len()];
    let mut setup = start_setup(TireParams::gl073a());
    setup.road_file = Some(res.join("cleat.csv"));
    let h = setup.internal_step_s; // one internal step per communication step: overhead is visible

    let mut g = cr.benchmark_group("fmi");
    {
        let mut slave = TireSlave::new(slave_config(&setup).unwrap()).unwrap();
        let u = ringtire_sim::SlaveInputs {
            hub_z_m: -0.02,
            inflation_pressure_pa: 8.0e5,
            ..Default::default()
        };
        g.bench_function("engine_step_plus_io_structs", |b| {
            b.iter(|| {
                *slave.inputs_mut() = *black_box(&u);
                let t = slave.time();
                slave.do_step(t, h).unwrap();
                black_box(slave.outputs().fz_hub_n);
            })
        });
    }
    {
        let c = instantiate(&uri, &cb);
        let mut t = 0.0;
        g.bench_function("fmi_set_all_inputs_do_step_get_all_outputs", |b| {
            b.iter(|| unsafe {
                fmi2SetReal(c, in_vrs.as_ptr(), in_vrs.len(), in_vals.as_ptr());
                assert_eq!(fmi2DoStep(c, t, h, 1), fmi2OK);
                t += h;
                fmi2GetReal(c, out_vrs.as_ptr(), out_vrs.len(), out_vals.as_mut_ptr());
                black_box(out_vals[1]);
            })
        });
        g.bench_function("fmi_set_all_inputs_get_all_outputs_only", |b| {
            b.iter(|| unsafe {
                fmi2SetReal(c, in_vrs.as_ptr(), in_vrs.len(), in_vals.as_ptr());
                fmi2GetReal(c, out_vrs.as_ptr(), out_vrs.len(), out_vals.as_mut_ptr());
                black_box(out_vals[1]);
            })
        });
        unsafe { fmi2FreeInstance(c) };
    }
    g.bench_function("instantiate_initialise_free", |b| {
        b.iter(|| {
            let c = instantiate(&uri, &cb);
            unsafe { fmi2FreeInstance(c) };
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
