//! `ringtire params check FILE` and `ringtire params default`.

use std::path::Path;

use anyhow::Result;
use ringtire::closed_form::eq39;
use ringtire::params::{SYMBOL_INFO, TireParams};

use crate::common;

/// Derived quantities printed by `params check` (also used by the demo report).
pub struct Derived {
    pub p0_pa: f64,
    pub sigma0a_n: f64,
    pub ei_over_r4: f64,
    pub esis_over_rs4: f64,
    pub k_at_p0: [f64; 4],
    pub eq39: Vec<ringtire::closed_form::Eq39>,
}

pub fn derived(p: &TireParams) -> Derived {
    let p0 = p.pressure_law.reference_pressure_pa;
    let g = &p.geometry;
    let k = p.sidewall_stiffness(p0);
    Derived {
        p0_pa: p0,
        // Eq. 8 at Ω = 0: belt pre-tension σ0A = p0·b·R [N].
        sigma0a_n: p0 * g.belt_width_m * g.belt_radius_m,
        ei_over_r4: p.belt.bending_stiffness_n_m2 / g.belt_radius_m.powi(4),
        esis_over_rs4: p.sidewall.bending_stiffness_n_m2 / g.sidewall_radius_m.powi(4),
        k_at_p0: [k.k_sr1, k.k_sr2, k.k_st1, k.k_st2],
        eq39: (0..=8).map(|n| eq39(p, p0, n)).collect(),
    }
}

pub fn check(file: &Path, set: &[(String, f64)], json: bool) -> Result<()> {
    let p = common::load_with(Some(file), set)?;
    let d = derived(&p);
    // The pressure law must keep every spring stiffness >= 0 over the usual 0.3-1.2 p0 range.
    let mut warnings = Vec::new();
    for frac in [0.3, 0.5, 1.2] {
        let pr = frac * d.p0_pa;
        let k = p.sidewall_stiffness(pr);
        for (name, v) in [
            ("k_sr1", k.k_sr1),
            ("k_sr2", k.k_sr2),
            ("k_st1", k.k_st1),
            ("k_st2", k.k_st2),
        ] {
            if v < 0.0 {
                warnings.push(format!(
                    "{name}({pr} Pa) = {v:.4e} N/m^2 < 0: Eq. 47 invalid at this pressure"
                ));
            }
        }
    }
    if json {
        let symbols: serde_json::Map<String, serde_json::Value> = TireParams::SYMBOLS
            .iter()
            .filter_map(|s| {
                p.get_symbol(s)
                    .ok()
                    .map(|v| (s.to_string(), serde_json::json!(v)))
            })
            .collect();
        let v = serde_json::json!({
            "file": file.display().to_string(),
            "valid": true,
            "symbols": symbols,
            "derived": {
                "p0_Pa": d.p0_pa,
                "sigma0A_N": d.sigma0a_n,
                "EI_over_R4_N_per_m2": d.ei_over_r4,
                "EsIs_over_Rs4_N_per_m2": d.esis_over_rs4,
                "k_sr1_at_p0_N_per_m2": d.k_at_p0[0],
                "k_sr2_at_p0_N_per_m2": d.k_at_p0[1],
                "k_st1_at_p0_N_per_m2": d.k_at_p0[2],
                "k_st2_at_p0_N_per_m2": d.k_at_p0[3],
                "eq39": d.eq39.iter().map(|e| serde_json::json!({
                    "n": e.n, "f1_Hz": e.f1_hz, "f2_Hz": e.f2_hz, "ratio1": e.ratio1, "ratio2": e.ratio2
                })).collect::<Vec<_>>(),
            },
            "warnings": warnings,
        });
        return common::print_json(&v);
    }
    println!("{}: valid", file.display());
    println!();
    println!("parameters (paper symbols, SI):");
    for info in SYMBOL_INFO {
        // Extension symbols are listed only when their extension is enabled in the file.
        let core = TireParams::SYMBOLS
            .iter()
            .position(|s| *s == info.name)
            .is_some_and(|i| i < 27);
        if !core && !extension_enabled(&p, info.name) {
            continue;
        }
        if let Ok(v) = p.get_symbol(info.name) {
            println!(
                "  {:<10} = {:>12.6e} {:<11} {}",
                info.name, v, info.unit, info.doc
            );
        }
    }
    println!();
    println!("derived quantities:");
    println!(
        "  sigma0A = p0 b R (Eq. 8, Omega = 0)   = {:.6e} N",
        d.sigma0a_n
    );
    println!(
        "  EI/R^4                               = {:.4} N/m^2",
        d.ei_over_r4
    );
    println!(
        "  EsIs/Rs^4 (what Eq. 39 sees, MODEL.md §8) = {:.4} N/m^2",
        d.esis_over_rs4
    );
    println!(
        "  sidewall springs at p0 = {} Pa (Eq. 47): k_sr1 = {:.4e}, k_sr2 = {:.4e}, k_st1 = {:.4e}, k_st2 = {:.4e} N/m^2",
        d.p0_pa, d.k_at_p0[0], d.k_at_p0[1], d.k_at_p0[2], d.k_at_p0[3]
    );
    println!(
        "  valid pressure range (every Eq. 47 spring keeps >= {:.0} % of its p0 value): {}",
        100.0 * ringtire::params::MIN_STIFFNESS_FRACTION,
        p.valid_pressure_range()
    );
    println!();
    println!("Eq. 39 at p0 (in-extensible, Omega = 0, wheel fixed):");
    println!(
        "  {:>2}  {:>10}  {:>10}  {:>8}  {:>8}",
        "n", "f_n1 [Hz]", "f_n2 [Hz]", "V/Vs(1)", "V/Vs(2)"
    );
    for e in &d.eq39 {
        println!(
            "  {:>2}  {:>10.2}  {:>10.2}  {:>8.2}  {:>8.2}",
            e.n, e.f1_hz, e.f2_hz, e.ratio1, e.ratio2
        );
    }
    for w in &warnings {
        println!("warning: {w}");
    }
    Ok(())
}

fn extension_enabled(p: &TireParams, symbol: &str) -> bool {
    let e = &p.extensions;
    match symbol {
        "AA2" | "BB2" | "CC2" | "DD2" => e.pressure_nonlinearity.is_some(),
        s if s.starts_with("cav_") => e.cavity.is_some(),
        "eta_s" => e.sidewall_pretension.is_some(),
        s if s.starts_with("nu_") => e.nonuniformity.is_some(),
        s if s.starts_with("k_hub") => e.hub_compliance.is_some(),
        _ => false,
    }
}

pub fn print_default() -> Result<()> {
    print!("{}", TireParams::gl073a().to_toml_string());
    Ok(())
}
