//! `ringtire fit`: identify tire parameters from a measured modal table with
//! `ringtire_ident::fit` (the paper's GA, or DE + Levenberg-Marquardt). The table is refused
//! when a row cannot be a tire measurement; its `# tire:` and `# frame:` lines say which tire
//! and which frame the data are (`--params` / `--frame` otherwise).

use anyhow::{Context, Result, bail};
use ringtire::modal_table::{DEFAULT_MAX_SPEED_MPS, Limits};
use ringtire_ident::fit::{FitConfig, FitSpec, FreeParam, Method, ModelKind, Objective, fit_with};

use crate::args::{FitArgs, FitMethod, FitModel};
use crate::common;

/// Parses `SYMBOL:LOWER:UPPER[:log]`.
pub fn parse_free(s: &str) -> Result<FreeParam> {
    let parts: Vec<&str> = s.split(':').collect();
    if !(parts.len() == 3 || (parts.len() == 4 && parts[3] == "log")) {
        bail!("--free `{s}`: expected SYMBOL:LOWER:UPPER or SYMBOL:LOWER:UPPER:log");
    }
    let num = |t: &str, what: &str| -> Result<f64> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("--free `{s}`: {what} `{t}` is not a number"))
    };
    let (lo, hi) = (num(parts[1], "LOWER")?, num(parts[2], "UPPER")?);
    let log_scale = parts.len() == 4;
    if hi <= lo || (log_scale && lo <= 0.0) {
        bail!("--free `{s}`: need LOWER < UPPER (and LOWER > 0 with :log)");
    }
    Ok(FreeParam {
        symbol: parts[0].trim().to_string(),
        lower: lo,
        upper: hi,
        log_scale,
    })
}

pub fn run(a: &FitArgs) -> Result<()> {
    // Every check before any output: errors are one line, notes follow once all passed.
    let mut notes = Vec::new();
    let free = a
        .free
        .iter()
        .map(|s| parse_free(s))
        .collect::<Result<Vec<_>>>()?;
    for (k, f) in free.iter().enumerate() {
        if free[..k].iter().any(|g| g.symbol == f.symbol) {
            bail!("--free {}: the symbol is given twice", f.symbol);
        }
    }
    let limits = Limits {
        max_speed_mps: a.max_speed_mps.unwrap_or(DEFAULT_MAX_SPEED_MPS),
        max_n: a.harmonics as u32,
        ..Limits::default()
    };
    let file = common::read_plausible_table(&a.table, &limits, &mut notes)?;
    let frame = file.resolve_frame(common::frame_of(a.frame), "--frame")?;
    let table = &file.table;
    if table.rows.is_empty() {
        bail!("{}: the modal table has no rows", a.table.display());
    }
    let (base, _) = common::params_for_table(&a.p, Some(&file), &a.table, &mut notes)?;
    let mut spec = FitSpec::table1(&base).context("default free parameters")?;
    if !free.is_empty() {
        spec.free = free;
        for f in &spec.free {
            base.get_symbol(&f.symbol)
                .with_context(|| format!("--free {}", f.symbol))?;
        }
    }
    spec.method = match a.method {
        FitMethod::Ga => Method::Ga,
        FitMethod::DeLm => Method::DeLm,
    };
    spec.model = match a.model {
        FitModel::Ring => ModelKind::Ring,
        FitModel::Beam => ModelKind::Beam,
    };
    spec.seed = a.seed;
    spec.harmonics = a.harmonics;
    let cfg = FitConfig {
        frame,
        limits,
        ..FitConfig::default()
    };
    // The fit's own checks (row count, bounds) before the notes, so an error stays one line.
    Objective::new(&base, table, &spec, &cfg)
        .with_context(|| format!("fitting {}", a.table.display()))?;
    common::print_notes(&notes);
    // Generations of the chosen optimiser (ident's defaults: GA 1000, DE 120) for the bar.
    let gens = if spec.method == Method::Ga { 1000 } else { 120 };
    let pb = common::progress(gens, "fit");
    let cb = |g: usize, best: f64| {
        pb.set_position(g as u64);
        pb.set_message(format!("objective {best:.3e}"));
    };
    let r = fit_with(&base, table, &spec, &cfg, Some(&cb));
    pb.finish_and_clear();
    let r = r.with_context(|| format!("fitting {}", a.table.display()))?;
    if let Some(out) = &a.out {
        common::write_file(out, &r.params.to_toml_string())?;
        eprintln!("wrote {}", out.display());
    }
    if a.json {
        let vals: Vec<serde_json::Value> = r
            .values
            .iter()
            .map(|(s, v, sd)| serde_json::json!({"symbol": s, "value": v, "sigma": sd}))
            .collect();
        return common::print_json(&serde_json::json!({
            "values": vals, "unidentifiable": r.unidentifiable, "rms_rel_error": r.rms_rel_error,
            "max_rel_error": r.max_rel_error, "evaluations": r.evaluations, "objective": r.objective,
        }));
    }
    println!(
        "fitted parameters ({} rows of {}):",
        table.rows.len(),
        a.table.display()
    );
    for (s, v, sd) in &r.values {
        println!("  {s:<8} = {v:>14.6e}  +- {sd:.2e} (1 sigma)");
    }
    if !r.unidentifiable.is_empty() {
        println!(
            "not identifiable from these data: {}",
            r.unidentifiable.join(", ")
        );
    }
    println!(
        "frequency error: rms {:.3} %, max {:.3} % ({} model evaluations)",
        100.0 * r.rms_rel_error,
        100.0 * r.max_rel_error,
        r.evaluations
    );
    Ok(())
}
