//! Parameter files, validation and symbols.

use proptest::prelude::*;
use ringtire::ParamError;
use ringtire::params::{SYMBOL_INFO, SymbolInfo, TireParams, symbol_info};

fn err_text(toml: &str) -> String {
    TireParams::from_toml_str(toml)
        .expect_err("must be rejected")
        .to_string()
}

fn base() -> String {
    TireParams::gl073a().to_toml_string()
}

#[test]
fn bad_values_are_rejected_naming_the_field() {
    let t = base().replace(
        "mass_per_length_kg_per_m = 19.64",
        "mass_per_length_kg_per_m = -19.64",
    );
    assert!(
        err_text(&t).contains("belt.mass_per_length_kg_per_m"),
        "{}",
        err_text(&t)
    );
    let t = base().replace("belt_radius_m = 0.65", "belt_radius_m = 0.0");
    assert!(err_text(&t).contains("geometry.belt_radius_m"));
    let t = base().replace(
        "bending_stiffness_n_m2 = 38.479",
        "bending_stiffness_n_m2 = nan",
    );
    assert!(err_text(&t).contains("sidewall.bending_stiffness_n_m2"));
    let t = base().replace("zeta = 0.02", "zeta = 1.5");
    assert!(err_text(&t).contains("damping.zeta"));
}

#[test]
fn unknown_and_missing_keys_are_rejected_naming_the_key() {
    let t = base().replace("[belt]\n", "[belt]\nbogus_key = 1.0\n");
    let e = err_text(&t);
    assert!(e.contains("bogus_key"), "{e}");
    assert!(e.contains("line"), "toml error carries the position: {e}");
    let t = base().replace("chi = 1.0\n", "");
    assert!(err_text(&t).contains("chi"));
    let t = base().replace("model = \"modal\"", "model = \"viscous\"");
    assert!(err_text(&t).contains("viscous") || err_text(&t).contains("model"));
    let t = format!(
        "{}\n[extensions.cavity]\nspeed_of_sound_mps = 343.0\n",
        base()
    );
    assert!(err_text(&t).contains("radius_m"), "{}", err_text(&t)); // missing field in an extension
}

#[test]
fn file_errors_name_the_file() {
    let e = TireParams::from_toml_file(std::path::Path::new("/nonexistent/tire.toml")).unwrap_err();
    assert!(matches!(e, ParamError::Io { .. }) && e.to_string().contains("/nonexistent/tire.toml"));
}

#[test]
fn symbols_table_is_complete_and_round_trips() {
    assert_eq!(TireParams::SYMBOLS.len(), SYMBOL_INFO.len());
    for (s, info) in TireParams::SYMBOLS.iter().zip(SYMBOL_INFO) {
        assert_eq!(*s, info.name);
        assert!(!info.unit.is_empty() && !info.doc.is_empty());
        let mut p = TireParams::gl073a();
        let v = p.get_symbol(s).unwrap();
        // a valid nearby value for every symbol (positive ones scaled, angles shifted)
        let nv = if *s == "chi" || *s == "zeta" {
            0.5 * v.max(0.01)
        } else if *s == "cav_gas" {
            1.0 // a switch: 0 or 1
        } else if v == 0.0 {
            0.25
        } else {
            v * 1.1
        };
        p.set_symbol(s, nv).unwrap_or_else(|e| panic!("{s}: {e}"));
        assert_eq!(p.get_symbol(s).unwrap(), nv, "{s}");
        // the changed parameter set survives TOML
        assert_eq!(
            TireParams::from_toml_str(&p.to_toml_string()).unwrap(),
            p,
            "{s}"
        );
    }
    for s in [
        "R", "R_s", "b", "rhoA", "m_s", "EI", "EsIs", "EA", "EsAs", "k_sr1", "k_sr2", "k_st1",
        "k_st2", "p0", "AA", "BB", "CC", "DD", "m_w", "I_w",
    ] {
        assert!(TireParams::SYMBOLS.contains(&s), "{s}");
    }
}

/// Lookups by name find the table's own entry, and the defaults are the paper's GL073A values
/// (Tables 1-3, exact decimal constants, so compared exactly).
#[test]
fn symbol_lookup_and_defaults_are_the_tables() {
    for info in SYMBOL_INFO {
        assert_eq!(symbol_info(info.name), Some(info));
        assert_eq!(SymbolInfo::named(info.name), info);
        assert!(info.default_value().is_ok(), "{}", info.name);
    }
    assert_eq!(symbol_info("not_a_symbol"), None);
    const EI: &SymbolInfo = SymbolInfo::named("EI");
    assert_eq!(EI.unit, "N m^2");
    for (s, paper) in [
        ("R", 0.65),
        ("b", 0.35),
        ("rhoA", 19.64),
        ("EI", 48.670),
        ("EsIs", 38.479),
        ("k_sr1", 7.111e6),
        ("k_sr2", 3.957e6),
        ("k_st1", 1.087e6),
        ("k_st2", 9.003e6),
        ("p0", 0.8e6),
        ("AA", -6.371),
        ("BB", -1.451),
    ] {
        assert_eq!(
            symbol_info(s).unwrap().default_value().unwrap(),
            paper,
            "{s}"
        );
    }
}

#[test]
fn set_symbol_rejects_bad_values_and_keeps_state() {
    let mut p = TireParams::gl073a();
    let before = p.clone();
    let e = p.set_symbol("rhoA", -1.0).unwrap_err();
    assert!(
        e.to_string().contains("rhoA") && e.to_string().contains("belt.mass_per_length_kg_per_m"),
        "{e}"
    );
    assert!(p.set_symbol("R", f64::NAN).is_err());
    assert!(matches!(
        p.set_symbol("nope", 1.0),
        Err(ParamError::UnknownSymbol(_))
    ));
    assert_eq!(p, before);
}

#[test]
fn extension_symbols_enable_their_extension_with_neutral_defaults() {
    let mut p = TireParams::gl073a();
    assert!(p.extensions.cavity.is_none());
    assert_eq!(p.get_symbol("cav_c").unwrap(), 343.0); // reading does not enable
    assert!(p.extensions.cavity.is_none());
    p.set_symbol("cav_k", 1e4).unwrap();
    let c = p.extensions.cavity.as_ref().unwrap();
    assert_eq!((c.speed_of_sound_mps, c.coupling_n_per_m2), (343.0, 1e4));
    // the cavity form is a switch: absent = 0 (fixed resonator) and not written back, so
    // parameter files without it read and write as before; anything but 0 or 1 names the field
    assert_eq!(c.gas_law, 0.0);
    assert!(!p.to_toml_string().contains("gas_law"));
    let e = p.set_symbol("cav_gas", 0.5).unwrap_err().to_string();
    assert!(e.contains("extensions.cavity.gas_law"), "{e}");
    let mut g = p.clone();
    g.set_symbol("cav_gas", 1.0).unwrap();
    assert!(g.to_toml_string().contains("gas_law = 1.0"));
    assert_eq!(TireParams::from_toml_str(&g.to_toml_string()).unwrap(), g);
    p.set_symbol("BB2", 1e-7).unwrap();
    assert!(p.extensions.pressure_nonlinearity.is_some());
    assert!(matches!(
        p.pressure_law(),
        ringtire::params::PressureLaw::Quadratic { .. }
    ));
    p.set_symbol("alpha_R", 2.0).unwrap();
    assert_eq!(p.damping.model, ringtire::params::DampingModel::Rayleigh);
}

#[test]
fn pressure_law_linear_and_quadratic() {
    let mut p = TireParams::gl073a();
    let k = p.sidewall_stiffness(0.5e6);
    assert!((k.k_sr1 - (7.111e6 + (-0.3e6) * -6.371)).abs() < 1e-6);
    assert_eq!(p.sidewall_stiffness(0.8e6).k_st2, 9.003e6);
    p.set_symbol("DD2", 2e-6).unwrap();
    let kq = p.sidewall_stiffness(0.5e6);
    assert!((kq.k_st2 - (9.003e6 + 0.3e6 * 1.244 + 0.09e12 * 2e-6)).abs() < 1e-6);
    assert_eq!(
        p.sidewall_stiffness(0.8e6).k_st2,
        9.003e6,
        "quadratic term vanishes at p0"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn arbitrary_toml_text_never_panics(s in "\\PC{0,400}") {
        let _ = TireParams::from_toml_str(&s);
    }

    #[test]
    fn mutated_parameter_file_never_panics(line in 0usize..60, value in prop_oneof![
        Just("nan".to_string()), Just("-inf".to_string()), Just("\"x\"".to_string()), Just("[1, 2]".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")), any::<i64>().prop_map(|v| v.to_string())]) {
        let text = base();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let i = line % lines.len();
        if let Some(eq) = lines[i].find(" = ") {
            lines[i] = format!("{} = {}", &lines[i][..eq], value);
        }
        if let Ok(p) = TireParams::from_toml_str(&lines.join("\n")) {
            prop_assert!(p.validate().is_ok());
        }
    }

    #[test]
    fn set_symbol_any_value_never_panics(idx in 0usize..64, v in any::<f64>()) {
        let mut p = TireParams::gl073a();
        let s = TireParams::SYMBOLS[idx % TireParams::SYMBOLS.len()];
        if p.set_symbol(s, v).is_ok() {
            prop_assert!(p.validate().is_ok());
            prop_assert_eq!(p.get_symbol(s).unwrap(), v);
            // and the model evaluates without panicking
            let _ = ringtire::modal::try_modes(&p, &ringtire::OperatingPoint::nominal(&p),
                &ringtire::ModelOptions { harmonics: 2, ..Default::default() });
        }
    }
}

/// The paper defines L1 = R and L2 = r_w = R_s (E6, Eq. 17g): changing R and R_s by symbol must give
/// the same model as the same tire written out in full, while an explicitly set length stays.
#[test]
fn derived_lengths_follow_r_and_r_s_unless_set() {
    use ringtire::harmonic::{ModelOptions, WheelBc};
    use ringtire::modal::modes;
    use ringtire::params::OperatingPoint;

    let mut by_symbol = TireParams::gl073a();
    by_symbol.set_symbol("R", 0.52).unwrap();
    by_symbol.set_symbol("R_s", 0.47).unwrap();
    assert_eq!(by_symbol.l1_m(), 0.52);
    assert_eq!(by_symbol.l2_m(), 0.47);
    assert_eq!(by_symbol.spring_radius_m(), 0.47);

    let mut in_full = TireParams::gl073a();
    in_full.geometry.belt_radius_m = 0.52;
    in_full.geometry.sidewall_radius_m = 0.47;
    in_full.conventions.l1_m = Some(0.52);
    in_full.conventions.l2_m = Some(0.47);
    in_full.wheel.spring_radius_m = Some(0.47);

    let op = OperatingPoint {
        pressure_pa: 0.8e6,
        speed_mps: 0.0,
    };
    let opts = ModelOptions {
        wheel: WheelBc::Free,
        ..ModelOptions::default()
    };
    let a = modes(&by_symbol, &op, &opts);
    let b = modes(&in_full, &op, &opts);
    assert!(!a.is_empty() && a.len() == b.len());
    for (x, y) in a.iter().zip(&b) {
        // the same matrices are assembled from the same numbers: equal to round-off
        assert!(
            (x.freq_hz - y.freq_hz).abs() <= 1e-9 * y.freq_hz.max(1.0),
            "{x:?} vs {y:?}"
        );
    }

    // a length set explicitly is kept when R changes, and survives a TOML round trip
    let mut explicit = TireParams::gl073a();
    explicit.set_symbol("L1", 0.6).unwrap();
    explicit.set_symbol("R", 0.55).unwrap();
    assert_eq!(explicit.l1_m(), 0.6);
    assert_eq!(explicit.l2_m(), 0.65);
    let back = TireParams::from_toml_str(&explicit.to_toml_string()).unwrap();
    assert_eq!(back, explicit);
    // a file that leaves the keys out follows its own radii
    let text = TireParams::gl073a()
        .to_toml_string()
        .replace("belt_radius_m = 0.65", "belt_radius_m = 0.6");
    let p = TireParams::from_toml_str(&text).unwrap();
    assert_eq!(p.l1_m(), 0.6);
    assert_eq!(p.l2_m(), p.geometry.sidewall_radius_m);
}

/// Valid pressure range of Eq. 47: its ends are where the limiting spring reaches exactly
/// MIN_STIFFNESS_FRACTION of its p0 value (hand-solved from the linear law), every spring is
/// above that floor inside and the limiting one below it just outside.
#[test]
fn valid_pressure_range_is_where_every_spring_keeps_its_floor() {
    use ringtire::params::MIN_STIFFNESS_FRACTION as F;
    let p = TireParams::gl073a();
    let r = p.valid_pressure_range();
    // Table 3 as printed: all slopes < 0, k_sθ1 = 1.087e6 − 1.537(p − 0.8e6) limits the top
    let want_max = 0.8e6 + (1.0 - F) * 1.087e6 / 1.537;
    assert!((r.max_pa / want_max - 1.0).abs() < 1e-12, "{r}");
    assert_eq!(r.max_limited_by, "k_st1");
    assert_eq!(r.min_pa, 0.0);
    // the FMU's pressure sweep 0.2-1.4 MPa lies inside, 1.51 MPa (k_sθ1 = 0) does not
    assert!(r.contains(0.2e6) && r.contains(1.4e6) && !r.contains(1.51e6));
    let base = p.sidewall_stiffness(0.8e6);
    let floor = |s: ringtire::params::SidewallStiffness| {
        [
            s.k_sr1 / base.k_sr1,
            s.k_sr2 / base.k_sr2,
            s.k_st1 / base.k_st1,
            s.k_st2 / base.k_st2,
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
    };
    for i in 0..=100 {
        let pr = r.min_pa + (r.max_pa - r.min_pa) * i as f64 / 100.0;
        assert!(floor(p.sidewall_stiffness(pr)) >= F * (1.0 - 1e-12), "{pr}");
    }
    assert!(floor(p.sidewall_stiffness(r.max_pa * 1.001)) < F);
    assert!(
        p.check_pressure(2e6)
            .unwrap_err()
            .to_string()
            .contains("1.436")
    );
    assert!(p.check_pressure(0.8e6).is_ok() && p.check_pressure(-1.0).is_err());

    // the truck file: positive slopes, k_sθ1 = 0.72e6 + (p − 0.85e6) limits the bottom
    let t = TireParams::from_toml_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/tires/example_truck_315.toml"
    )))
    .unwrap();
    let rt = t.valid_pressure_range();
    assert!(
        (rt.min_pa - (0.85e6 - (1.0 - F) * 0.72e6)).abs() < 1e-6,
        "{rt}"
    );
    assert_eq!(rt.min_limited_by, "k_st1");
    assert_eq!(rt.max_pa, f64::INFINITY);
}

/// With the quadratic law (pressure_nonlinearity) the range is bounded by the root of the
/// quadratic: k_sr1 = K + a·dp + a2·dp² with a2 < 0 falls to F·K on both sides of p0; the ends
/// are checked by evaluating the law there (exactly F·K to 1e-9).
#[test]
fn valid_pressure_range_follows_the_quadratic_law() {
    use ringtire::params::MIN_STIFFNESS_FRACTION as F;
    let mut p = TireParams::gl073a();
    p.pressure_law.aa = 0.0;
    p.pressure_law.bb = 0.0;
    p.pressure_law.cc = 0.0;
    p.pressure_law.dd = 0.0;
    p.set_symbol("AA2", -2e-5).unwrap(); // k_sr1 = 7.111e6 − 2e-5·dp²
    let r = p.valid_pressure_range();
    let k = 7.111e6;
    let half = ((1.0 - F) * k / 2e-5).sqrt(); // 0.5657 MPa either side of p0
    assert!((r.max_pa - (0.8e6 + half)).abs() < 1e-6 * half, "{r}");
    assert!((r.min_pa - (0.8e6 - half)).abs() < 1e-6 * half, "{r}");
    for end in [r.min_pa, r.max_pa] {
        let s = p.sidewall_stiffness(end);
        assert!((s.k_sr1 / k - F).abs() < 1e-9, "{}", s.k_sr1 / k);
    }
    // convex (a2 > 0) with no real root: unbounded by that spring
    p.set_symbol("AA2", 2e-5).unwrap();
    let r = p.valid_pressure_range();
    assert_eq!((r.min_pa, r.max_pa), (0.0, f64::INFINITY));
}
