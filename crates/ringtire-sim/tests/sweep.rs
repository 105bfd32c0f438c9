//! Settled static load-deflection and the pressure sweep (`ringtire_sim::sweep`).

use ringtire::TireParams;
use ringtire_sim::SlaveConfig;
use ringtire_sim::sweep::*;

fn truck() -> TireParams {
    TireParams::from_toml_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/tires/example_truck_315.toml"
    )))
    .unwrap()
}

fn cfg(p: TireParams) -> SlaveConfig {
    let mut c = SlaveConfig::default_for(p);
    c.harmonics = 8;
    c
}

/// The settled reading equals the static equilibrium of a long run (hub held 6 s after the same
/// ramp; the slowest mode, ≈ 35 Hz at ζ = 2 %, has decayed by e^{-26} there) to 2e-5 relative:
/// the criterion's 1e-5 on window means plus the residual ringing it allows.
#[test]
fn settled_static_force_equals_the_long_run_equilibrium() {
    let c = cfg(TireParams::gl073a());
    let crit = SettleCriterion::default();
    let got = settled_static(&c, 0.02, 0.2, 1e-3, &crit).unwrap();
    let long = SettleCriterion {
        window_s: 0.1,
        rel_tol: 0.0, // never met: runs to max_hold_s
        max_hold_s: 6.0,
    };
    let e = settled_static(&c, 0.02, 0.2, 1e-3, &long).unwrap_err();
    assert!(e.to_string().contains("did not settle"), "{e}");
    // the long run's equilibrium: hold 6 s, then the mean over 0.1 s
    let reference = settled_static(
        &c,
        0.02,
        0.2,
        1e-3,
        &SettleCriterion {
            window_s: 3.0,
            rel_tol: 1e-3,
            max_hold_s: 6.0,
        },
    )
    .unwrap();
    assert!(got.fz_hub_n > 1000.0, "{got:?}");
    assert!(
        (got.fz_hub_n / reference.fz_hub_n - 1.0).abs() < 2e-5,
        "settled {} vs long run {} (hold {} s)",
        got.fz_hub_n,
        reference.fz_hub_n,
        got.hold_s
    );
}

/// The free tire's simulated hub resonance is the modal model's n = 1 wheel mode: the peak of
/// the hub *velocity* response to a force on the wheel is at the undamped natural frequency
/// (mobility of a viscously damped mode peaks at ω_n), which is what the modal table reports for
/// modal damping; 0.5 % covers the neighbouring modes' tails and the Hann window's bias on a 2 s
/// record. The vertical and longitudinal blows excite the two halves of one axisymmetric
/// doublet: equal to 0.05 Hz.
#[test]
fn simulated_hub_resonance_is_the_modal_wheel_mode() {
    for p in [TireParams::gl073a(), truck()] {
        let c = cfg(p.clone());
        let p0 = p.pressure_law.reference_pressure_pa;
        let fm = modal_hub_frequency(&p, p0, 8).unwrap();
        let fv =
            simulated_hub_frequency(&c, HubDirection::Vertical, 2.0, 5e-4, 5.0, 300.0).unwrap();
        let fl =
            simulated_hub_frequency(&c, HubDirection::Longitudinal, 2.0, 5e-4, 5.0, 300.0).unwrap();
        assert!(
            (fv / fm - 1.0).abs() < 5e-3,
            "simulated {fv} Hz vs modal {fm} Hz"
        );
        assert!((fv - fl).abs() < 0.05, "vertical {fv} vs longitudinal {fl}");
    }
}

/// Truck tire (every Eq. 47 slope > 0): every spring and the belt pre-tension pbR rise with
/// pressure, so the static vertical stiffness and the hub resonance must rise monotonically;
/// GL073A (slopes < 0 as printed): the springs soften with pressure, so its hub mode (carried by
/// the sidewall springs) must fall. A pressure outside the valid range is an error naming it.
#[test]
fn pressure_sweep_follows_the_trends_of_the_law() {
    let set = SweepSettings {
        pressures_pa: vec![0.4e6, 0.8e6, 1.2e6],
        record_s: 1.0,
        ..SweepSettings::default()
    };
    let t = pressure_sweep(&cfg(truck()), &set).unwrap();
    for w in t.windows(2) {
        assert!(
            w[1].vertical_stiffness_n_per_m > w[0].vertical_stiffness_n_per_m,
            "{t:?}"
        );
        assert!(w[1].hub_modal_hz > w[0].hub_modal_hz, "{t:?}");
    }
    for x in &t {
        assert!(
            (x.hub_vertical_hz / x.hub_modal_hz - 1.0).abs() < 5e-3,
            "{x:?}"
        );
    }
    let g = pressure_sweep(&cfg(TireParams::gl073a()), &set).unwrap();
    for w in g.windows(2) {
        assert!(w[1].hub_modal_hz < w[0].hub_modal_hz, "{g:?}");
    }
    let bad = SweepSettings {
        pressures_pa: vec![2.0e6],
        ..SweepSettings::default()
    };
    let e = pressure_sweep(&cfg(TireParams::gl073a()), &bad).unwrap_err();
    assert!(e.to_string().contains("1.436500e6"), "{e}");
}

/// The engine itself refuses a step at a pressure outside the parameters' valid Eq. 47 range,
/// naming the range, and keeps its state.
#[test]
fn engine_refuses_a_pressure_outside_the_valid_range() {
    use ringtire::params::TireParams;
    use ringtire_sim::{SlaveConfig, TireSlave};
    let params = TireParams::gl073a();
    let range = params.valid_pressure_range();
    let mut tire = TireSlave::new(SlaveConfig::default_for(params)).unwrap();
    tire.inputs_mut().inflation_pressure_pa = 0.8e6;
    tire.do_step(0.0, 1e-3).unwrap();
    tire.inputs_mut().inflation_pressure_pa = range.max_pa * 1.05;
    let e = tire
        .do_step(1e-3, 1e-3)
        .expect_err("out of range")
        .to_string();
    assert!(
        e.contains("range") || e.contains("MPa") || e.contains("Pa"),
        "{e}"
    );
    assert_eq!(tire.time(), 1e-3);
}
