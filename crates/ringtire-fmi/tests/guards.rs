//! Validity guards of the exported FMI functions: an inflation pressure outside the valid range
//! of the current tire parameters is fmi2Error with a log line naming the range; finite but
//! implausible inputs (deflection beyond the section height, speed beyond the rating) run the
//! step and return fmi2Warning with a log line naming the input, its value and the limit.
#![allow(unsafe_code)]

mod common;
use common::*;
use ringtire::TireParams;
use ringtire_fmi::ffi::*;
use ringtire_fmi::instance::FmiState;

fn instantiated(tag: &str) -> Fmu {
    let res = resource_dir(tag);
    Fmu::new("tyre", &res)
}

fn exit_init(f: &Fmu) -> fmi2Status {
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        fmi2ExitInitializationMode(f.c)
    }
}

/// GL073A (Table 3 as printed): k_sθ1 keeps 10 % of its p0 value up to p0 + 0.9·1.087e6/1.537
/// = 1.4365 MPa, the core's range; 2 MPa (where the law has k_sθ1 < 0) is refused at
/// fmi2ExitInitializationMode, 1.4 MPa is accepted.
#[test]
fn pressure_outside_the_range_of_the_current_parameters_is_an_error_naming_it() {
    let range = TireParams::gl073a().valid_pressure_range();
    assert!((range.max_pa - 1.4365e6).abs() < 100.0, "{range}");
    let f = instantiated("guard_p");
    assert_eq!(f.set("inflation_pressure", 2.0e6), fmi2OK);
    assert_eq!(exit_init(&f), fmi2Error);
    let l = f.last_line();
    assert!(
        l.contains("logStatusError") && l.contains("inflation_pressure"),
        "{l}"
    );
    assert!(
        l.contains("2000000") && l.contains("1.436500e6") && l.contains("k_st1"),
        "{l}"
    );
    assert_eq!(unsafe { component_state(f.c) }, Some(FmiState::Error));

    // the same pressure with parameters whose range contains it (CC = AA = 0: k_sr2 limits at
    // p0 + 0.9·3.957e6/1.451 = 3.25 MPa) is accepted: the range is that of the current parameters
    let f = instantiated("guard_p2");
    assert_eq!(f.set("inflation_pressure", 2.0e6), fmi2OK);
    assert_eq!(f.set("CC", 0.0), fmi2OK);
    assert_eq!(f.set("AA", 0.0), fmi2OK);
    assert_eq!(exit_init(&f), fmi2OK, "{:?}", f.lines());

    // while stepping, the tunable pressure is checked when set
    let f = instantiated("guard_p3");
    f.init(0.0, None);
    assert_eq!(f.set("inflation_pressure", 1.4e6), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2OK, "{:?}", f.lines());
    assert_eq!(f.set("inflation_pressure", 1.6e6), fmi2Error);
    assert!(f.last_line().contains("1.436500e6"), "{}", f.last_line());
}

/// The declared min/max of `inflation_pressure` in the generated modelDescription.xml are the
/// core's range for the default tire (to the 17 significant digits of the XML).
#[test]
fn model_description_declares_the_core_pressure_range() {
    let range = TireParams::gl073a().valid_pressure_range();
    let (lo, hi) = ringtire_fmi::variables::default_pressure_range();
    assert_eq!(lo, range.min_pa);
    assert!((hi.unwrap() / range.max_pa - 1.0).abs() < 1e-15);
    assert_eq!(
        ringtire_fmi::variables::MIN_STIFFNESS_FRACTION,
        ringtire::params::MIN_STIFFNESS_FRACTION
    );
    let xml = ringtire_fmi::MODEL_DESCRIPTION;
    let at = xml.find("name=\"inflation_pressure\"").unwrap();
    let elem = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
    assert!(elem.contains("min=\"0.0\""), "{elem}");
    let max: f64 = elem
        .split("max=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(max, hi.unwrap());
}

/// Hub lowered 0.45 m below the rest height: more than the default section height 0.396 m. The
/// step runs (hub outputs are finite) and returns fmi2Warning naming `deflection`, its value and
/// `h_sec`; a normal deflection afterwards returns fmi2OK again.
#[test]
fn deflection_beyond_the_section_height_warns_and_steps() {
    let f = instantiated("guard_d");
    assert_eq!(f.set_str("road_profile_file", ""), fmi2OK);
    f.init(0.0, None);
    assert_eq!(f.set("hub_z", -0.03), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2OK, "{:?}", f.lines());
    assert_eq!(f.set("hub_z", -0.45), fmi2OK);
    assert_eq!(f.step(1e-3, 1e-3), fmi2Warning);
    let l = f.last_line();
    assert!(l.contains("logStatusWarning"), "{l}");
    assert!(
        l.contains("deflection 0.45") && l.contains("h_sec = 0.396"),
        "{l}"
    );
    assert!(f.get("Fz_hub").is_finite() && f.get("deflection") > 0.44);
    assert_eq!(
        unsafe { component_state(f.c) },
        Some(FmiState::StepComplete)
    );
    assert_eq!(f.set("hub_z", -0.03), fmi2OK);
    assert_eq!(f.step(2e-3, 1e-3), fmi2OK, "{:?}", f.lines());
}

/// wheel_omega·R and hub_vx beyond the rated 33.33 m/s (120 km/h): fmi2Warning naming each;
/// lowering `v_rated` by parameter moves the limit.
#[test]
fn speed_beyond_the_rating_warns_and_steps() {
    let f = instantiated("guard_v");
    assert_eq!(f.set_bool("contact_enabled", false), fmi2OK);
    assert_eq!(f.set("v_rated", 20.0), fmi2OK);
    f.init(0.0, None);
    let omega = 25.0 / 0.65; // 25 m/s belt speed
    assert_eq!(f.set("wheel_omega", omega), fmi2OK);
    assert_eq!(f.set("hub_vx", 25.0), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2Warning);
    let l = f.last_line();
    assert!(
        l.contains("wheel_omega 38.46") && l.contains("v_rated = 20 m/s"),
        "{l}"
    );
    assert!(l.contains("hub_vx 25 m/s"), "{l}");
    assert_eq!(f.set("wheel_omega", 15.0 / 0.65), fmi2OK);
    assert_eq!(f.set("hub_vx", 15.0), fmi2OK);
    assert_eq!(f.step(1e-3, 1e-3), fmi2OK, "{:?}", f.lines());
}
