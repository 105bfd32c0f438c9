//! `ringtire fit`: identify tire parameters from a measured modal table with
//! `ringtire_ident::fit` (the paper's GA, or DE + Levenberg-Marquardt). The table is refused
//! when a row cannot be a tire measurement; its `# tire:` and `# frame:` lines say which tire
//! and which frame the data are (`--params` / `--frame` otherwise).

use anyhow::{Context, Result, bail};
use ringtire::TireParams;
use ringtire::modal_table::{Limits, TableFile};
use ringtire_ident::fit::{FitConfig, FitSpec, FreeParam, Method, ModelKind, Objective, fit_with};
use ringtire_ident::outliers;

use crate::args::{FitArgs, FitMethod, FitModel};
use crate::common;

/// Parses `SYMBOL:LOWER:UPPER[:log]`.
pub fn parse_free(s: &str) -> Result<FreeParam> {
    let parts: Vec<&str> = s.split(':').collect();
    if !(parts.len() == 3 || (parts.len() == 4 && parts[3] == "log")) {
        common::usage_bail!("--free `{s}`: expected SYMBOL:LOWER:UPPER or SYMBOL:LOWER:UPPER:log");
    }
    let num = |t: &str, what: &str| -> Result<f64> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| common::usage(format!("--free `{s}`: {what} `{t}` is not a number")))
    };
    let (lo, hi) = (num(parts[1], "LOWER")?, num(parts[2], "UPPER")?);
    let log_scale = parts.len() == 4;
    if hi <= lo || (log_scale && lo <= 0.0) {
        common::usage_bail!("--free `{s}`: need LOWER < UPPER (and LOWER > 0 with :log)");
    }
    Ok(FreeParam {
        symbol: parts[0].trim().to_string(),
        lower: lo,
        upper: hi,
        log_scale,
    })
}

/// A fitted value within this fraction of a bound is set by the bound, not by the data.
const AT_BOUND_REL: f64 = 0.01;

/// `warning: ...` lines for the fitted values that end within [`AT_BOUND_REL`] of their bound
/// (relative to the bound; to the bound interval when the bound is 0).
fn bound_warnings(free: &[FreeParam], values: &[(String, f64, f64)]) -> Vec<String> {
    let mut w = Vec::new();
    for (f, (sym, v, _)) in free.iter().zip(values) {
        for (side, b) in [("lower", f.lower), ("upper", f.upper)] {
            let scale = if b != 0.0 { b.abs() } else { f.upper - f.lower };
            if (v - b).abs() <= AT_BOUND_REL * scale {
                w.push(format!(
                    "{sym} = {v:.6e} ends within 1 % of its {side} bound {b:e}: the bound, not the data, determines it (widen --free {sym}:LO:HI)"
                ));
            }
        }
    }
    w
}

/// The relative frequency error of every row of `file` under the fitted parameters (None:
/// the row is not used, or the model pairs no mode with it), in file order.
fn fitted_errors(
    fitted: &TireParams,
    file: &TableFile,
    spec: &FitSpec,
    cfg: &FitConfig,
) -> Result<Vec<Option<f64>>> {
    let at_fit = FitSpec {
        free: Vec::new(),
        ..spec.clone()
    };
    let obj = Objective::new(fitted, &file.table, &at_fit, cfg)?;
    let mut r = vec![0.0; obj.n_residuals()];
    let rel = obj.residuals(&[], &mut r);
    // The objective keeps the rows with a positive, finite frequency, in file order.
    let mut rel = rel.into_iter();
    Ok(file
        .table
        .rows
        .iter()
        .map(|row| {
            if row.freq_hz > 0.0 && row.freq_hz.is_finite() {
                rel.next().flatten()
            } else {
                None
            }
        })
        .collect())
}

/// What a row is, for messages: `file:line: the row at F Hz (n N, family F, direction D)`.
fn describe_row(file: &TableFile, i: usize) -> String {
    let row = &file.table.rows[i];
    format!(
        "{}:{}: the row at {} Hz (n {}, family {}, direction {})",
        file.file,
        file.lines.get(i).copied().unwrap_or(0),
        row.freq_hz,
        row.n.map_or("?".into(), |n| n.to_string()),
        row.family.map_or("?".into(), |f| f.to_string()),
        row.direction
    )
}

/// `warning: ...` lines for the measured rows the fitted model pairs with no mode (they do not
/// enter the frequency errors; each costs the objective a 100 % residual), naming `file:line`.
fn unmatched_warnings(errors: &[Option<f64>], file: &TableFile) -> Vec<String> {
    let used = |i: usize| {
        let f = file.table.rows[i].freq_hz;
        f > 0.0 && f.is_finite()
    };
    (0..errors.len())
        .filter(|&i| used(i) && errors[i].is_none())
        .map(|i| {
            format!(
                "{} stays unmatched by the fitted model: it is left out of the frequency errors",
                describe_row(file, i)
            )
        })
        .collect()
}

/// The gross outliers of the fit, screened as the diagnosis screens its baseline
/// (`ringtire_ident::outliers`): the rows to leave out (indices into `file`) with a warning
/// each, or none and one warning when they are too many to be outliers (a misfit).
fn outlier_rows(errors: &[Option<f64>], file: &TableFile) -> (Vec<usize>, Vec<String>) {
    let matched: Vec<usize> = (0..errors.len()).filter(|&i| errors[i].is_some()).collect();
    let res: Vec<f64> = matched.iter().filter_map(|&i| errors[i]).collect();
    let keys: Vec<_> = matched
        .iter()
        .map(|&i| {
            let r = &file.table.rows[i];
            (r.n, r.family, r.direction)
        })
        .collect();
    let found = outliers::screen(&keys, &res, outliers::OUTLIER_Z);
    if found.is_empty() {
        return (Vec::new(), Vec::new());
    }
    if !outliers::few_enough(found.len(), res.len()) {
        return (
            Vec::new(),
            vec![format!(
                "{} of {} matched rows of {} lie far outside the spread of the fitted residuals (robust z > {}); too many to leave out as outliers, so they are kept: check the labels (n, family) and units",
                found.len(),
                res.len(),
                file.file,
                outliers::OUTLIER_Z
            )],
        );
    }
    let rows = found.iter().map(|o| matched[o.index]).collect();
    let warnings = found
        .iter()
        .map(|o| {
            format!(
                "{} left out as an outlier: fitted residual {:+.3e}, robust z = {:.1}; the parameters are refitted without it",
                describe_row(file, matched[o.index]),
                o.rel_error,
                o.robust_z
            )
        })
        .collect();
    (rows, warnings)
}

/// `file` without the rows `drop` (indices), lines kept with their rows.
fn without_rows(file: &TableFile, drop: &[usize]) -> TableFile {
    let keep = |i: &usize| !drop.contains(i);
    let mut t = file.clone();
    t.table.rows = (0..file.table.rows.len())
        .filter(keep)
        .map(|i| file.table.rows[i].clone())
        .collect();
    t.lines = (0..file.lines.len())
        .filter(keep)
        .map(|i| file.lines[i])
        .collect();
    t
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
            common::usage_bail!("--free {}: the symbol is given twice", f.symbol);
        }
    }
    let file = TableFile::from_csv_file(&a.table)?;
    let frame = file.resolve_frame(common::frame_of(a.frame), "--frame")?;
    let (base, _) = common::params_for_table(&a.p, Some(&file), &a.table, &mut notes)?;
    let limits = Limits {
        max_speed_mps: a.max_speed_mps.unwrap_or(base.limits.speed_rating_mps),
        max_n: a.harmonics as u32,
        ..Limits::default()
    };
    // the table's warnings before the tire's note, as they are found
    let tire_notes = std::mem::take(&mut notes);
    let w = file.check_plausible(&limits)?;
    notes.extend(w.iter().map(|w| format!("warning: {w}")));
    notes.extend(tire_notes);
    let table = &file.table;
    if table.rows.is_empty() {
        bail!("{}: the modal table has no rows", a.table.display());
    }
    let mut spec = FitSpec::table1(&base).context("default free parameters")?;
    if !free.is_empty() {
        spec.free = free;
        for f in &spec.free {
            base.get_symbol(&f.symbol)
                .map_err(|e| common::usage(format!("--free {}: {e}", f.symbol)))?;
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
    let run_fit = |table: &ringtire::modal_table::ModalTable, what: &str| {
        let pb = common::progress(gens, what);
        let cb = |g: usize, best: f64| {
            pb.set_position(g as u64);
            pb.set_message(format!("objective {best:.3e}"));
        };
        let r = fit_with(&base, table, &spec, &cfg, Some(&cb));
        pb.finish_and_clear();
        r.with_context(|| format!("fitting {}", a.table.display()))
    };
    let mut r = run_fit(table, "fit")?;
    let pairing = || {
        format!(
            "pairing the rows of {} with the fitted model",
            a.table.display()
        )
    };
    // A gross outlier is left out with a warning and the fit repeated, as in `diagnose`.
    let errors = fitted_errors(&r.params, &file, &spec, &cfg).with_context(pairing)?;
    let (left_out, mut warnings) = outlier_rows(&errors, &file);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut file = file;
    if !left_out.is_empty() {
        file = without_rows(&file, &left_out);
        Objective::new(&base, &file.table, &spec, &cfg).with_context(|| {
            format!(
                "fitting {} without its {} outlier row(s)",
                a.table.display(),
                left_out.len()
            )
        })?;
        let first_evaluations = r.evaluations;
        r = run_fit(&file.table, "refit")?;
        r.evaluations += first_evaluations;
    }
    let errors = fitted_errors(&r.params, &file, &spec, &cfg).with_context(pairing)?;
    let new_warnings: Vec<String> = unmatched_warnings(&errors, &file)
        .into_iter()
        .chain(bound_warnings(&spec.free, &r.values))
        .collect();
    for w in &new_warnings {
        eprintln!("warning: {w}");
    }
    warnings.extend(new_warnings);
    let table = &file.table;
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
            "warnings": warnings,
        }));
    }
    let left_out_note = match left_out.len() {
        0 => String::new(),
        k => format!(", {k} outlier row(s) left out"),
    };
    println!(
        "fitted parameters ({} rows of {}{left_out_note}):",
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
