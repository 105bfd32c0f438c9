//! The committed modelDescription.xml is the generated one; the table is valid; value references
//! of the contract variables never move; tire-parameter rows match the core's symbol table.

use ringtire::params::TireParams;
use ringtire_fmi::description::{render, structure, validate};
use ringtire_fmi::variables::{Binding, Causality, Start, TIRE_PARAMS, variables};

#[test]
fn committed_model_description_is_fresh() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../modelDescription/modelDescription.xml"
    );
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == ringtire_fmi::MODEL_DESCRIPTION,
        "modelDescription/modelDescription.xml is stale or missing. Refresh it with\n  \
         RINGTIRE_REGEN=1 cargo build -p ringtire-fmi\nand commit the result."
    );
    assert!(committed.contains(&format!("guid=\"{}\"", ringtire_fmi::GUID)));
}

#[test]
fn table_validates_and_guid_tracks_content() {
    let vars = variables();
    assert_eq!(validate(&vars), Vec::<String>::new());
    // A changed table renders differently, so its hash (the GUID) changes.
    let mut changed = vars.clone();
    changed[0].description.push('!');
    assert_ne!(render(&vars, "g", "0"), render(&changed, "g", "0"));
}

#[test]
fn validation_catches_each_problem_kind() {
    let mut v = variables();
    v[1].name = v[0].name.clone(); // duplicate name
    v[2].vr = v[3].vr; // duplicate vr
    v[4].unit = "furlong"; // undeclared unit
    let out = v
        .iter()
        .position(|x| x.causality == Causality::Output)
        .unwrap();
    v[out].start = Start::Real(1.0); // start on calculated
    let p = validate(&v);
    for needle in [
        "duplicate name",
        "duplicate value reference",
        "not declared",
        "initial=calculated",
    ] {
        assert!(
            p.iter().any(|m| m.contains(needle)),
            "missing '{needle}' in {p:#?}"
        );
    }
}

#[test]
fn contract_value_references_are_stable() {
    let vars = variables();
    let vr = |n: &str| vars.iter().find(|v| v.name == n).map(|v| v.vr);
    let pinned = [
        ("hub_x", 1),
        ("hub_z", 2),
        ("hub_vx", 3),
        ("hub_vz", 4),
        ("wheel_omega", 5),
        ("hub_fx", 6),
        ("hub_fz", 7),
        ("hub_my", 8),
        ("belt_load_radial", 9),
        ("belt_load_tangential", 10),
        ("road_height", 11),
        ("road_slope", 12),
        ("inflation_pressure", 20),
        ("internal_step", 21),
        ("belt_load_angle", 22),
        ("Fx_hub", 100),
        ("Fz_hub", 101),
        ("My_hub", 102),
        ("contact_length", 107),
        ("deflection", 109),
        ("sensor_angle[1]", 200),
        ("sensor_angle[16]", 215),
        ("sensor[1].belt_ur", 300),
        ("sensor[16].belt_ur", 315),
        ("sensor[1].belt_ar", 348),
        ("harmonics", 1000),
        ("hub_coupling", 1001),
        ("tire_file", 3000),
        ("road_profile_file", 3001),
    ];
    for (n, r) in pinned {
        assert_eq!(vr(n), Some(r), "value reference of {n}");
    }
    // Outputs list exactly the outputs.
    let s = structure(&vars);
    let n_out = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .count();
    assert_eq!(s.outputs.len(), n_out);
}

#[test]
fn tire_param_rows_match_core() {
    let core = TireParams::gl073a();
    let ours: Vec<&str> = TIRE_PARAMS.iter().map(|&(sym, _)| sym).collect();
    assert_eq!(
        ours,
        TireParams::SYMBOLS,
        "TIRE_PARAMS must list TireParams::SYMBOLS in order"
    );
    let mut bad = Vec::new();
    for v in variables() {
        let Binding::TireParam(sym) = v.binding else {
            continue;
        };
        let core_value = core.get_symbol(sym).expect("symbol known to the core");
        let info = ringtire::params::SYMBOL_INFO
            .iter()
            .find(|i| i.name == sym)
            .expect("symbol in SYMBOL_INFO");
        match v.start {
            Start::Real(x) if x.to_bits() == core_value.to_bits() => {}
            ref s => bad.push(format!("{sym}: start {s:?}, gl073a {core_value:?}")),
        }
        if Some(v.unit) != ringtire_fmi::variables::fmi_unit(info.unit) {
            bad.push(format!("{sym}: unit {}, core {}", v.unit, info.unit));
        }
        if v.description != info.doc {
            bad.push(format!("{sym}: description is not the core's"));
        }
    }
    assert!(
        bad.is_empty(),
        "tire parameter rows differ from the core: {bad:#?}"
    );
    // Every row is bound to its own symbol.
    for v in variables() {
        if let Binding::TireParam(s) = v.binding {
            assert_eq!(v.name, s);
        }
    }
}

/// The FMU's start values configure the engine exactly like `SlaveConfig::default_for` (except
/// the road: the FMU defaults to the shipped cleat profile).
#[test]
fn start_values_match_sim_defaults() {
    let p = TireParams::gl073a();
    let ours = ringtire_fmi::setup::slave_config(&ringtire_fmi::instance::start_setup(p.clone()))
        .expect("start values are a valid configuration");
    let sim = ringtire_sim::SlaveConfig::default_for(p);
    assert_eq!(ours.harmonics, sim.harmonics);
    assert_eq!(ours.internal_step_s, sim.internal_step_s);
    assert_eq!(ours.coupling, sim.coupling);
    assert_eq!(ours.contact, sim.contact);
    assert_eq!(ours.sensor_angles_rad, sim.sensor_angles_rad);
    assert_eq!(ours.belt_load_angle_rad, sim.belt_load_angle_rad);
    assert_eq!(ours.belt_load_half_width_rad, sim.belt_load_half_width_rad);
    assert_eq!(ours.damping_enabled, sim.damping_enabled);
    assert_eq!(
        ringtire_fmi::variables::DEFAULT_PRESSURE,
        TireParams::gl073a().pressure_law.reference_pressure_pa
    );
}

/// Descriptions cite only what the repository holds (docs/MODEL.md, its errata E1..E22, the
/// paper's equations): no pointer to an outside derivation document.
#[test]
fn descriptions_point_inside_the_repository() {
    for v in variables() {
        assert!(
            !v.description.contains("D section"),
            "{}: {}",
            v.name,
            v.description
        );
    }
}
