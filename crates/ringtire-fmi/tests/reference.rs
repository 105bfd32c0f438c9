//! Reference trajectories from the plain Rust step loop (`ringtire_sim::TireSlave` driven
//! directly, configured from the FMU's start values), committed in tests/data/ (baseline
//! kernels, machine independent) and reproduced by python/tests/test_fmu_simulate.py through the
//! packed FMU with fmpy (against this machine's run, written to target/ringtire-fmi-reference/).
//! Refresh: `RINGTIRE_REGEN=1 cargo test -p ringtire-fmi --test reference` (needed whenever the
//! engine's physics changes: the committed CSVs pin it). Every run also writes the current
//! results to target/ringtire-fmi-reference/, which the Python test prefers.

use ringtire::params::TireParams;
use ringtire_fmi::instance::start_setup;
use ringtire_fmi::setup::slave_config;
use ringtire_fmi::variables::DEFAULT_PRESSURE;
use ringtire_sim::{Kernels, SlaveInputs, SlaveOutputs, TireSlave};
use std::path::PathBuf;

/// Communication step of the reference (s).
const H: f64 = 1e-3;

/// (column name, output extractor).
type Column = (&'static str, fn(&SlaveOutputs) -> f64);

struct Scenario {
    name: &'static str,
    stop: f64,
    contact: bool,
    road: bool,
    inputs: fn(f64) -> SlaveInputs,
    outputs: &'static [Column],
}

fn base() -> SlaveInputs {
    SlaveInputs {
        inflation_pressure_pa: DEFAULT_PRESSURE,
        ..Default::default()
    }
}

/// Scenarios; the Python test builds the same inputs as fmpy input tables (see the docs there).
fn scenarios() -> Vec<Scenario> {
    vec![
        Scenario {
            name: "hammer",
            stop: 0.1,
            contact: false,
            road: false,
            // -1000 N (inward) at belt_load_angle = 0 during [0, 0.9 ms]; off from 0.95 ms.
            inputs: |t| SlaveInputs {
                belt_load_radial_n: if t < 0.9e-3 + 1e-12 { -1000.0 } else { 0.0 },
                ..base()
            },
            outputs: &[
                ("sensor[5].belt_ur", |o| o.sensors[4].belt_ur_m),
                ("sensor[5].belt_ar", |o| o.sensors[4].belt_ar_mps2),
                ("sensor[13].belt_ur", |o| o.sensors[12].belt_ur_m),
                ("Fx_hub", |o| o.fx_hub_n),
            ],
        },
        Scenario {
            name: "static",
            stop: 0.3,
            contact: true,
            road: false,
            inputs: |_| SlaveInputs {
                hub_z_m: -0.02,
                ..base()
            },
            outputs: &[
                ("Fz_hub", |o| o.fz_hub_n),
                ("deflection", |o| o.deflection_m),
                ("contact_length", |o| o.contact_length_m),
            ],
        },
        Scenario {
            name: "cleat",
            stop: 0.8,
            contact: true,
            road: true,
            inputs: |t| SlaveInputs {
                hub_z_m: -0.02,
                hub_x_m: 5.0 * t,
                hub_vx_mps: 5.0,
                wheel_omega_radps: 5.0 / 0.65,
                ..base()
            },
            outputs: &[
                ("Fx_hub", |o| o.fx_hub_n),
                ("Fz_hub", |o| o.fz_hub_n),
                ("My_hub", |o| o.my_hub_nm),
            ],
        },
    ]
}

/// The scenario in the step kernels `kernels` (capped at what this CPU has).
fn run(s: &Scenario, kernels: Kernels) -> Vec<Vec<f64>> {
    let mut setup = start_setup(TireParams::gl073a());
    setup.contact_enabled = s.contact;
    setup.road_file = s.road.then(ringtire_fmi::pack::default_road_profile_path);
    let mut slave = TireSlave::new(slave_config(&setup).unwrap()).unwrap();
    slave.set_kernels(kernels);
    let n = (s.stop / H).round() as usize;
    let mut rows = Vec::with_capacity(n);
    let row0 = |o: &SlaveOutputs| s.outputs.iter().map(|(_, f)| f(o)).collect::<Vec<_>>();
    let mut r = vec![0.0];
    r.extend(row0(slave.outputs()));
    rows.push(r);
    for k in 0..n {
        let t = k as f64 * H;
        *slave.inputs_mut() = (s.inputs)(t);
        slave
            .do_step(slave.time(), (k + 1) as f64 * H - slave.time())
            .unwrap();
        let mut r = vec![(k + 1) as f64 * H];
        r.extend(row0(slave.outputs()));
        rows.push(r);
    }
    rows
}

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/reference_{name}.csv"))
}

fn to_csv(s: &Scenario, rows: &[Vec<f64>]) -> String {
    let mut csv = String::from("time");
    for (n, _) in s.outputs {
        csv.push(',');
        csv.push_str(n);
    }
    csv.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    csv
}

/// The committed CSVs are computed with the baseline kernels (separate multiply and add, fixed
/// summation order), which every x86-64 CPU runs bit for bit alike (up to the system libm's
/// sin/cos in the station tables), so the comparison does not
/// depend on the machine: the vector kernels (fused multiply-add) differ at round-off, which
/// the tyre drop of `static` amplifies to ~6e-5 of range. The FMU runs the best kernels of the
/// CPU, so the file for the Python test is computed with those.
#[test]
fn reference_csvs_are_fresh() {
    for s in scenarios() {
        // The current Rust step loop's result, for python/tests/test_fmu_simulate.py (which
        // prefers it to the committed copy, so the FMU is compared with the engine it wraps).
        let csv = to_csv(&s, &run(&s, Kernels::available()));
        let fresh =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/ringtire-fmi-reference");
        std::fs::create_dir_all(&fresh).unwrap();
        std::fs::write(fresh.join(format!("reference_{}.csv", s.name)), &csv).unwrap();
        let rows = run(&s, Kernels::Baseline);
        let p = path(s.name);
        if std::env::var("RINGTIRE_REGEN").as_deref() == Ok("1") {
            std::fs::write(&p, to_csv(&s, &rows)).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&p).unwrap_or_else(|e| {
            panic!("{}: {e}; create it with RINGTIRE_REGEN=1 cargo test -p ringtire-fmi --test reference", p.display())
        });
        let old: Vec<Vec<f64>> = committed
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(old.len(), rows.len(), "{}: row count", s.name);
        for j in 1..rows[0].len() {
            let range = rows
                .iter()
                .map(|r| r[j].abs())
                .fold(0.0, f64::max)
                .max(1e-30);
            for (a, b) in rows.iter().zip(old.iter()) {
                // Same inputs: a numerically equivalent engine revision (FP reassociation,
                // amplified by contact stations switching) differs by ~1e-6 of the range; a
                // modelling change by far more.
                assert!(
                    (a[j] - b[j]).abs() <= 1e-5 * range,
                    "{} column {j} at t = {}: now {} vs committed {}; refresh with RINGTIRE_REGEN=1",
                    s.name,
                    a[0],
                    a[j],
                    b[j]
                );
            }
        }
        // physics sanity: the scenarios do something
        assert!(
            rows.iter().any(|r| r[1].abs() > 0.0),
            "{}: silent output",
            s.name
        );
    }
}
