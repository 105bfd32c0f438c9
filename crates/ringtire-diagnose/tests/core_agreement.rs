//! The diagnosis fits the core model, not a copy of it: `TireModel` is a parameter adapter and
//! `TireModel::modes` is the core's eigen-analysis. These tests pin that contract:
//! 1. `TireModel` ↔ `TireParams` round-trips every symbol of both tyres with every extension on;
//! 2. `TireModel::modes` (the core's fast path) equals `ringtire::modal::modes` (the full
//!    complex eigen-analysis) in labels and frequencies, for the baseline and every extension,
//!    standing and rolling;
//! 3. the extended model written as TOML (`to_params().to_toml_string()`, and `to_core_toml()`,
//!    the report's `extended_params.toml`, both tyres) loads in the core with the same frequencies;
//! 4. the second tyre is the core parameter file `data/tires/st_9_5r17_5.toml`.

use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::params::DampingModel;
use ringtire::{Direction, Family, OperatingPoint, TireParams};
use ringtire_diagnose::model::SYMBOLS;
use ringtire_diagnose::{ModelKind, TireModel};

/// Every extension of the catalogue alone, two combinations, and the neutral "enabled but off"
/// points the causes start their fits from.
fn extension_cases() -> Vec<(&'static str, Vec<(&'static str, f64)>)> {
    vec![
        ("baseline", vec![]),
        (
            "cavity",
            vec![
                ("cav_c", 343.0),
                ("cav_R", 0.45),
                ("cav_m", 0.5),
                ("cav_k", 3e5),
            ],
        ),
        ("cavity_off", vec![("cav_k", 0.0)]),
        (
            "cavity_gas",
            vec![("cav_gas", 1.0), ("cav_c", 330.0), ("cav_k", 1e6)],
        ),
        ("cavity_gas_off", vec![("cav_gas", 1.0), ("cav_k", 0.0)]),
        (
            "pressure_nonlinearity",
            vec![("AA2", 5e-6), ("BB2", -1e-6), ("CC2", 2e-6), ("DD2", 1e-6)],
        ),
        ("sidewall_pretension", vec![("eta_s", 0.3)]),
        ("nonuniformity", vec![("nu_m", 2.0), ("nu_k", 3e5)]),
        ("nonuniformity_mass", vec![("nu_m", 1.5)]),
        ("nonuniformity_off", vec![("nu_m", 0.0)]),
        ("hub_compliance", vec![("k_hub", 5e7), ("k_hub_rot", 2e6)]),
        ("hub_rigid", vec![("k_hub", 1e11), ("k_hub_rot", 1e10)]),
        ("cavity+hub", vec![("cav_k", 2e5), ("k_hub", 8e7)]),
        (
            "cavity+nonuniformity+pretension",
            vec![("cav_k", 1e5), ("nu_m", 1.0), ("eta_s", 0.2)],
        ),
    ]
}

fn with(base: &TireModel, set: &[(&str, f64)]) -> TireModel {
    let mut m = base.clone();
    for (s, v) in set {
        m.set_symbol(s, *v).unwrap();
    }
    m
}

fn core_modes(
    p: &TireParams,
    model: &TireModel,
    pressure: f64,
    speed: f64,
) -> Vec<(usize, Family, Direction, f64)> {
    let mut q = p.clone();
    q.damping.model = DampingModel::None;
    let opts = ModelOptions {
        harmonics: model.harmonics,
        frame: if speed != 0.0 {
            Frame::Fixed
        } else {
            Frame::Rotating
        },
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    ringtire::modal::modes(
        &q,
        &OperatingPoint {
            pressure_pa: pressure,
            speed_mps: speed,
        },
        &opts,
    )
    .iter()
    .map(|m| (m.n, m.family, m.direction, m.freq_hz))
    .collect()
}

/// Same labels, frequencies within `tol` relative; ties (a degenerate n = 1 pair in the fixed
/// frame, a doublet) may come in either order, so both lists are sorted by label first.
fn assert_same(
    ctx: &str,
    mine: &TireModel,
    core: &[(usize, Family, Direction, f64)],
    pressure: f64,
    speed: f64,
    tol: f64,
) {
    let mut a: Vec<(usize, Family, Direction, f64)> = mine
        .modes(pressure, speed)
        .iter()
        .map(|m| (m.n, m.family, m.direction, m.freq_hz))
        .collect();
    let mut b = core.to_vec();
    let key = |x: &(usize, Family, Direction, f64)| (x.0, x.1, x.2);
    a.sort_by(|x, y| key(x).cmp(&key(y)).then(x.3.total_cmp(&y.3)));
    b.sort_by(|x, y| key(x).cmp(&key(y)).then(x.3.total_cmp(&y.3)));
    assert_eq!(a.len(), b.len(), "{ctx}: diagnose {a:?}\ncore {b:?}");
    assert!(
        a.len() >= 2 * (mine.harmonics + 1),
        "{ctx}: too few modes {a:?}"
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(key(x), key(y), "{ctx}: {x:?} vs {y:?}");
        assert!(
            ((x.3 - y.3) / y.3).abs() < tol,
            "{ctx}: {x:?} vs core {y:?}"
        );
    }
}

#[test]
fn model_and_core_params_round_trip_every_symbol() {
    for base in [TireModel::gl073a(), TireModel::small_truck()] {
        let all: Vec<(&str, f64)> = extension_cases()
            .into_iter()
            .filter(|(name, _)| !name.ends_with("_off") && *name != "hub_rigid")
            .flat_map(|(_, set)| set)
            .collect();
        let m = with(&base, &all);
        let p = m.to_params().unwrap();
        for s in SYMBOLS.iter().map(|s| s.name) {
            assert_eq!(
                p.get_symbol(s).unwrap(),
                m.get_symbol(s).unwrap(),
                "{}: {s}",
                base.name
            );
        }
        // The geometry convention of the diagnosis: R_s = L1 = L2 = r_w = R.
        for s in ["R_s", "L1", "L2", "r_w"] {
            assert_eq!(p.get_symbol(s).unwrap(), m.r, "{}: {s}", base.name);
        }
        let back = TireModel::from_params(&p, &m.name).unwrap();
        assert_eq!(back, m, "{}", base.name);
        // The plain model enables no extension in the core either.
        let plain = base.to_params().unwrap();
        assert_eq!(
            plain.extensions,
            ringtire::extensions::Extensions::default()
        );
    }
}

/// The fast path's frequencies agree with the complex eigen-analysis to ~1e-12 for the
/// in-extensible blocks (both are backward-stable symmetric solvers of matrices whose
/// frequency range is < 10: ε·(f_max/f_min)² < 1e-13); 1e-9 leaves room for the complex solver's
/// Rayleigh-quotient refinement, and a wrong mapping or label shifts frequencies by ≥ 1e-4.
#[test]
fn model_modes_are_the_core_modes_for_every_extension() {
    for base in [TireModel::gl073a(), TireModel::small_truck()] {
        for (name, set) in extension_cases() {
            let m = with(&base, &set);
            let p = m.to_params().unwrap();
            for pressure in [3e5, 5.5e5, 8e5] {
                let core = core_modes(&p, &m, pressure, 0.0);
                let ctx = format!("{} {name} p={pressure}", base.name);
                assert_same(&ctx, &m, &core, pressure, 0.0, 1e-9);
            }
        }
    }
}

/// Rolling (fixed frame, MODEL.md §6): the plain model and the Eq. 47 variants go through the fast
/// Hermitian-definite linearisation, the others through the complex path in both.
#[test]
fn model_modes_are_the_core_modes_when_rolling() {
    let base = TireModel::gl073a();
    for (name, set) in extension_cases() {
        let m = with(&base, &set);
        let p = m.to_params().unwrap();
        for speed in [60.0 / 3.6, 25.0] {
            let core = core_modes(&p, &m, 6e5, speed);
            // 1e-8 as the core's own fast-path test (tests/fast_path.rs).
            assert_same(&format!("{name} v={speed}"), &m, &core, 6e5, speed, 1e-8);
        }
    }
}

/// The file the diagnosis writes is a core parameter file of the same model: parsed and
/// validated by `TireParams::from_toml_str`, it gives the same frequencies.
#[test]
fn extended_model_as_toml_loads_in_the_core_with_the_same_frequencies() {
    for base in [TireModel::gl073a(), TireModel::small_truck()] {
        for (name, set) in extension_cases() {
            let m = with(&base, &set);
            let loaded = TireParams::from_toml_str(&m.to_params().unwrap().to_toml_string())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            for pressure in [4e5, 7e5] {
                let core = core_modes(&loaded, &m, pressure, 0.0);
                assert_same(
                    &format!("{} {name} toml", base.name),
                    &m,
                    &core,
                    pressure,
                    0.0,
                    1e-9,
                );
            }
            // The parameter file for the FMU (the report's `extended_params.toml`): same model,
            // with the core's default damping.
            let file = TireParams::from_toml_str(&m.to_core_toml().unwrap()).unwrap();
            assert_eq!(file.damping, TireParams::gl073a().damping);
            for pressure in [5e5, 6e5] {
                let core = core_modes(&file, &m, pressure, 0.0);
                assert_same(
                    &format!("{} {name} core toml", base.name),
                    &m,
                    &core,
                    pressure,
                    0.0,
                    1e-9,
                );
            }
        }
    }
}

/// The beam of Eq. 1 is not a `TireParams` model: it has no core parameter file.
#[test]
fn beam_has_no_core_parameter_file() {
    let mut m = TireModel::gl073a();
    m.kind = ModelKind::Beam;
    assert!(m.to_core_toml().is_err());
}

/// The second tyre of the hidden-effect suite is the core parameter file in data/tires.
#[test]
fn small_truck_is_the_data_file() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tires/st_9_5r17_5.toml");
    let p = TireParams::from_toml_file(&path).unwrap();
    let t = TireModel::small_truck();
    let from_file = TireModel::from_params(&p, &t.name).unwrap();
    assert_eq!(from_file, t);
}
