//! `ringtire demo`: the README's main job on the bundled GL073A tire. Builds the FMU, prints the
//! modal table at 0.8 MPa next to the paper's model comparison (ring vs beam, Table 2 columns),
//! runs a hammer FRF (modal model and time domain) and a cleat run, and writes report.md with
//! plots and CSV files into `--out`.

use std::fmt::Write as _;

use anyhow::{Result, bail};
use ringtire::modal_table::{Direction, Family, ModalRow, ModalTable, TableMeta};
use ringtire::{Frame, OperatingPoint, TireParams, WheelBc};
use ringtire_plot::{Chart, Series, Style};

use crate::args::{DemoArgs, ModesMethod, Scenario};
use crate::cmd::{closed, frf, modes, pack, simulate};
use crate::common;

fn family_freqs(rows: &[ModalRow], n: u32, family: Family) -> Option<f64> {
    rows.iter()
        .filter(|r| {
            r.n == Some(n) && r.family == Some(family) && r.direction == Direction::Standing
        })
        .map(|r| r.freq_hz)
        .next()
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |f| format!("{f:.2}"))
}

/// What every step of the tour shares: the bundled tire at p0, the output folder, the report
/// being written and the steps that failed.
struct Demo<'a> {
    args: &'a DemoArgs,
    out: &'a std::path::Path,
    params: TireParams,
    p0: f64,
    op: OperatingPoint,
    pb: indicatif::ProgressBar,
    md: String,
    failures: Vec<String>,
}

/// The modes request of the modal-table step: wheel fixed, fixed frame, n = 0..=8, the paper's
/// Table 2 beam values.
fn standing_request(model: ModesMethod) -> modes::ModesRequest {
    modes::ModesRequest {
        model,
        wheel: WheelBc::Fixed,
        frame: Frame::Fixed,
        harmonics: 8,
        beam_table2: true,
    }
}

pub fn run(a: &DemoArgs) -> Result<()> {
    common::ensure_dir(&a.out)?;
    let params = TireParams::gl073a();
    let p0 = params.pressure_law.reference_pressure_pa;
    let mut d = Demo {
        args: a,
        out: &a.out,
        params,
        p0,
        op: OperatingPoint {
            pressure_pa: p0,
            speed_mps: 0.0,
        },
        pb: common::progress(6, "demo"),
        md: String::new(),
        failures: Vec::new(),
    };
    let _ = writeln!(
        d.md,
        "# ringtire demo: GL073A 16.00R20 at {:.1} MPa\n",
        d.p0 / 1e6
    );
    let _ = writeln!(
        d.md,
        "Parameters: `TireParams::gl073a()` (= `data/tires/gl073a.toml`: Tables 1-3 of Appl. Sci. 2018, 8, 2064 \
         with the documented choices R_s = R, EA = E_sA_s = 1e10 N, modal damping 2 %). All units SI.\n"
    );

    fmu_step(&mut d);
    d.pb.inc(1);
    modal_table_step(&mut d)?;
    d.pb.inc(1);
    frf_step(&mut d)?;
    d.pb.inc(1);
    hammer_step(&mut d);
    d.pb.inc(1);
    cleat_step(&mut d);
    d.pb.inc(1);
    report_step(d)
}

/// Step 1: Builds the FMU (unless `--no-fmu`); a failed build is a failed step, not an abort.
fn fmu_step(d: &mut Demo) {
    // 1. FMU
    d.pb.set_message("FMU");
    let _ = writeln!(d.md, "## 1. FMU\n");
    if d.args.no_fmu {
        let _ = writeln!(
            d.md,
            "Skipped (`--no-fmu`). Build it with `ringtire pack`.\n"
        );
    } else {
        match pack::pack(&d.args.fmu, None, true) {
            Ok(so) => {
                let size = std::fs::metadata(&d.args.fmu).map(|m| m.len()).unwrap_or(0);
                let _ = writeln!(
                    d.md,
                    "Built `{}` ({size} bytes) from `{}`; FMI 2.0 Co-Simulation, model identifier `RingTire`, GUID `{}`.\n",
                    d.args.fmu.display(),
                    so.display(),
                    ringtire_fmi::GUID
                );
                println!("FMU: {} ({size} bytes)", d.args.fmu.display());
            }
            Err(e) => {
                let msg = format!("FMU build failed: {e:#}");
                eprintln!("warning: {msg}");
                let _ = writeln!(d.md, "**{msg}**\n");
                d.failures.push(msg);
            }
        }
    }
}

/// The markers of the demo's modal tables: the GL073A set written as `tire.toml` beside them,
/// fixed frame.
fn demo_table_meta() -> TableMeta {
    TableMeta {
        tire: Some("tire.toml".to_string()),
        frame: Some(Frame::Fixed),
        ..TableMeta::default()
    }
}

/// Step 2: The modal table at p0 (full, Eq. 39, beam) against the MODEL.md §7.1 reference, its plot,
/// and Eq. 39 vs pressure.
fn modal_table_step(d: &mut Demo) -> Result<()> {
    // 2. Modal table and the paper's comparison
    d.pb.set_message("modal table");
    let full = modes::compute(&d.params, &d.op, &standing_request(ModesMethod::Full))?;
    let cf = modes::compute(&d.params, &d.op, &standing_request(ModesMethod::ClosedForm))?;
    let beam = closed::beam_rows_with(&closed::beam_params(&d.params, d.p0, true), &d.op, 8);
    let mut full_table = ModalTable { rows: full.clone() };
    // the table is readable by fit and diagnose, as the one `modes` writes
    let cut = modes::keep_readable_band(&mut full_table);
    // The tables say what they are: the tire beside them, the frame of their frequencies.
    common::write_file(&d.out.join("tire.toml"), &d.params.to_toml_string())?;
    common::write_file(
        &d.out.join("modes.csv"),
        &full_table.to_csv_string_with(&demo_table_meta()),
    )?;

    let mut cmp = String::from(
        "| n | ring Eq. 39 f_n1 | ring full f_n1 | beam Eq. 1 f_n1 | ring Eq. 39 f_n2 | ring full f_n2 | beam Eq. 1 f_n2 | MODEL.md §7.1 f_n1 / f_n2 |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from(
        "n,ring_eq39_f1_Hz,ring_full_f1_Hz,beam_f1_Hz,ring_eq39_f2_Hz,ring_full_f2_Hz,beam_f2_Hz,reference_f1_Hz,reference_f2_Hz\n",
    );
    println!(
        "\nModal frequencies [Hz] at {:.1} MPa, wheel fixed, standing tire (fixed frame):",
        d.p0 / 1e6
    );
    println!(
        "{:>2} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} | {:>15}",
        "n", "Eq39 f1", "full f1", "beam f1", "Eq39 f2", "full f2", "beam f2", "MODEL.md §7.1"
    );
    let mut max_dev: f64 = 0.0;
    for n in 0..=8u32 {
        let c1 = family_freqs(&cf, n, Family::InPhase);
        let c2 = family_freqs(&cf, n, Family::AntiPhase);
        let f1 = family_freqs(&full, n, Family::InPhase);
        let f2 = family_freqs(&full, n, Family::AntiPhase);
        let b1 = family_freqs(&beam, n, Family::InPhase);
        let b2 = family_freqs(&beam, n, Family::AntiPhase);
        let (r1, r2) = crate::reference::EQ39_GL073A_0P8MPA[n as usize];
        for (got, want) in [(c1, r1), (c2, r2)] {
            if let Some(g) = got {
                max_dev = max_dev.max((g - want).abs());
            }
        }
        println!(
            "{n:>2} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} | {r1:>7.2} {r2:>7.2}",
            fmt_opt(c1),
            fmt_opt(f1),
            fmt_opt(b1),
            fmt_opt(c2),
            fmt_opt(f2),
            fmt_opt(b2)
        );
        let _ = writeln!(
            cmp,
            "| {n} | {} | {} | {} | {} | {} | {} | {r1:.2} / {r2:.2} |",
            fmt_opt(c1),
            fmt_opt(f1),
            fmt_opt(b1),
            fmt_opt(c2),
            fmt_opt(f2),
            fmt_opt(b2)
        );
        let o = |v: Option<f64>| v.map_or(String::new(), |f| f.to_string());
        let _ = writeln!(
            csv,
            "{n},{},{},{},{},{},{},{r1},{r2}",
            o(c1),
            o(f1),
            o(b1),
            o(c2),
            o(f2),
            o(b2)
        );
    }
    println!(
        "largest |Eq. 39 - MODEL.md §7.1 reference| = {max_dev:.4} Hz (reference printed to 0.01 Hz)"
    );
    common::write_file(&d.out.join("comparison.csv"), &csv)?;
    if max_dev > 0.006 {
        d.failures.push(format!(
            "Eq. 39 deviates from the MODEL.md §7.1 reference by {max_dev:.4} Hz"
        ));
    }

    modes_chart(d, &full, &cf, &beam)?;
    // Pressure dependence (Eq. 47, Table 3 as printed): family frequencies vs n per pressure.
    let mut sweep = ModalTable { rows: Vec::new() };
    for p in [0.3e6, 0.5e6, 0.8e6] {
        let o = OperatingPoint {
            pressure_pa: p,
            speed_mps: 0.0,
        };
        sweep.rows.extend(modes::compute(
            &d.params,
            &o,
            &standing_request(ModesMethod::ClosedForm),
        )?);
    }
    let pchart = modes::frequency_vs_n_chart(
        &sweep,
        "Eq. 39 vs pressure (Eq. 47, Table 3 as printed: erratum E20)",
    );
    ringtire_plot::save(&pchart, &d.out.join("modes_pressure"))?;
    common::write_file(
        &d.out.join("modes_pressure.csv"),
        &sweep.to_csv_string_with(&demo_table_meta()),
    )?;
    let _ = writeln!(
        d.md,
        "## 2. Modal table at {:.1} MPa: ring vs beam\n\n\
         Frequencies in Hz, fixed frame, wheel fixed, standing tire. *ring Eq. 39* = in-extensible closed form, \
         *ring full* = extensible per-harmonic eigen-analysis (EA = 1e10 N, 2 % modal damping; family 0 = \
         extensional/wheel modes omitted here, see `modes.csv`), *beam Eq. 1* = the earlier beam model with \
         the paper's beam-identified Table 2 values. Reference: the independent implementation of docs/MODEL.md \
         §7.1. Largest |Eq. 39 − reference| = {max_dev:.4} Hz.\n\n{cmp}\n\
         ![modes](modes.png)\n\n![pressure](modes_pressure.png)\n\n\
         Files: `modes.csv` (full model, modal-table format{}), `comparison.csv`, `modes_pressure.csv`, `tire.toml` (the tire the tables name).\n",
        d.p0 / 1e6,
        cut.map_or(String::new(), |c| format!("; {c}"))
    );

    Ok(())
}

/// The ring (full, Eq. 39) and beam family frequencies vs n at p0, `modes.png/svg`.
fn modes_chart(d: &Demo, full: &[ModalRow], cf: &[ModalRow], beam: &[ModalRow]) -> Result<()> {
    let mut chart = Chart::new(
        format!(
            "GL073A natural frequencies at {:.1} MPa (wheel fixed, standing)",
            d.p0 / 1e6
        ),
        "circumferential order n [-]",
        "natural frequency [Hz]",
    );
    let pts = |rows: &[ModalRow], fam: Family| -> Vec<(f64, f64)> {
        (0..=8u32)
            .filter_map(|n| family_freqs(rows, n, fam).map(|f| (n as f64, f)))
            .collect()
    };
    let curves: [(&str, &[ModalRow], Family, Style); 6] = [
        (
            "ring, full model, family 1 (in phase)",
            full,
            Family::InPhase,
            Style::LineAndPoints,
        ),
        (
            "ring, full model, family 2 (anti-phase)",
            full,
            Family::AntiPhase,
            Style::LineAndPoints,
        ),
        ("ring, Eq. 39, family 1", cf, Family::InPhase, Style::Points),
        (
            "ring, Eq. 39, family 2",
            cf,
            Family::AntiPhase,
            Style::Points,
        ),
        (
            "beam Eq. 1 (Table 2 beam values), family 1",
            beam,
            Family::InPhase,
            Style::Line,
        ),
        ("beam Eq. 1, family 2", beam, Family::AntiPhase, Style::Line),
    ];
    for (label, rows, fam, style) in curves {
        chart.series.push(Series::new(label, pts(rows, fam), style));
    }
    ringtire_plot::save(&chart, &d.out.join("modes"))?;

    Ok(())
}

/// Step 3: The hammer FRF of the modal model, `frf/`.
fn frf_step(d: &mut Demo) -> Result<()> {
    // 3. Hammer FRF from the modal model
    d.pb.set_message("FRF");
    let freq = frf::FrfRequest {
        pressure_pa: d.p0,
        speed_mps: 0.0,
        angles_deg: vec![0.0, 90.0, 180.0],
        drive_angle_deg: 0.0,
        fmin_hz: 1.0,
        fmax_hz: 300.0,
        df_hz: 0.25,
        wheel: WheelBc::Fixed,
        harmonics: 8,
    };
    let fr = frf::compute(&d.params, &freq)?;
    frf::write_outputs(
        &fr,
        &d.out.join("frf"),
        "GL073A belt receptance, radial drive at 0 deg",
    )?;
    let pk = frf::peaks(&fr.freqs_hz, &fr.h[0]);
    let pk_txt: Vec<String> = pk.iter().map(|f| format!("{f:.2}")).collect();
    println!(
        "\nFRF (drive and response at 0 deg) peaks [Hz]: {}",
        pk_txt.join(", ")
    );
    let _ = writeln!(
        d.md,
        "## 3. Hammer FRF (modal model)\n\nRadial unit force at φ = 0, radial belt receptance at 0°, 90°, 180°, \
         1-300 Hz, Δf = 0.25 Hz; vertical lines = family 1/2 modes. Driving-point peaks [Hz]: {}.\n\n\
         ![frf](frf/frf.png)\n\nFile: `frf/frf.csv`.\n",
        pk_txt.join(", ")
    );

    Ok(())
}

/// Step 4: The hammer test in the time domain (the FMU's engine), `hammer/`.
fn hammer_step(d: &mut Demo) {
    // 4. Hammer in the time domain (the FMU's engine)
    d.pb.set_message("hammer (time domain)");
    let hreq = simulate::SimRequest {
        impulse_ns: 1.0,
        ..demo_request(Scenario::Hammer, if d.args.quick { 0.5 } else { 1.0 }, 2e-4)
    };
    const TITLE: &str = "## 4. Hammer test in the time domain";
    if let Some(v) = simulated(d, &hreq, "hammer", TITLE) {
        let peaks = v["summary"]["peaks_Hz"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        let txt: Vec<String> = peaks
            .iter()
            .filter_map(|p| p.as_f64())
            .map(|f| format!("{f:.2}"))
            .collect();
        println!(
            "hammer (time domain, {} s) spectral peaks [Hz]: {}",
            hreq.duration_s,
            txt.join(", ")
        );
        let _ = writeln!(
            d.md,
            "{}\n\n1 N·s radial impulse (1 ms) at φ = 0 on the standing tire, \
                 hub fixed, no road contact, N = 16 harmonics, exact per-harmonic step (`ringtire-sim`, the FMU's \
                 engine), {} s record. Spectral peaks of u_r under the load [Hz]: {} — compare the modal table.\n\n\
                 ![hammer](hammer/hammer.png)\n\nFile: `hammer/hammer.csv`.\n",
            TITLE,
            hreq.duration_s,
            txt.join(", ")
        );
    }
}

/// Step 5: The cleat run, `cleat/`.
fn cleat_step(d: &mut Demo) {
    // 5. Cleat
    d.pb.set_message("cleat");
    let hreq = simulate::SimRequest {
        speed_mps: 5.0,
        deflections_m: vec![0.03],
        cleat_height_m: 0.02,
        ..demo_request(Scenario::Cleat, if d.args.quick { 0.6 } else { 1.0 }, 5e-4)
    };
    if let Some(v) = simulated(d, &hreq, "cleat", "## 5. Cleat run") {
        let s = &v["summary"];
        let fz0 = s["before"]["fz_mean_n"].as_f64().unwrap_or(f64::NAN);
        let fzmax = s["after"]["fz_max_n"].as_f64().unwrap_or(f64::NAN);
        let fzmin = s["after"]["fz_min_n"].as_f64().unwrap_or(f64::NAN);
        println!(
            "cleat (20 x 20 mm at 5 m/s, 30 mm deflection): Fz before {fz0:.0} N, during/after {fzmin:.0} .. {fzmax:.0} N"
        );
        let _ = writeln!(
            d.md,
            "## 5. Cleat run\n\nAxle held at 30 mm deflection (drum/cleat rig), rolling at 5 m/s over a 20 mm × 20 mm \
                 cleat reached at t = {:.2} s. Forces are those the tire exerts on the hub (Z up). Fz before the cleat \
                 {fz0:.0} N; during and after: {fzmin:.0} … {fzmax:.0} N.\n\n![cleat](cleat/cleat.png)\n\n\
                 File: `cleat/cleat.csv`.\n",
            simulate::cleat_time(&hreq)
        );
    }
}

/// A demo simulation request: standing, undeflected, no cleat or impulse, N = 16 harmonics.
fn demo_request(scenario: Scenario, duration_s: f64, dt_s: f64) -> simulate::SimRequest {
    simulate::SimRequest {
        scenario,
        speed_mps: 0.0,
        deflections_m: vec![0.0],
        cleat_height_m: 0.0,
        cleat_length_m: 0.02,
        impulse_ns: 0.0,
        duration_s,
        dt_s,
        harmonics: 16,
    }
}

/// Runs `req` and writes its outputs into `dir`; its JSON summary, or None with the failure
/// recorded (a failed step, not an abort) and written under the section `title`.
fn simulated(
    d: &mut Demo,
    req: &simulate::SimRequest,
    dir: &str,
    title: &str,
) -> Option<serde_json::Value> {
    match simulate::run_scenario(&d.params, req)
        .and_then(|t| simulate::write_outputs(&t, req, &d.out.join(dir)))
    {
        Ok(v) => Some(v),
        Err(e) => {
            d.failures.push(format!("{dir} simulation: {e:#}"));
            let _ = writeln!(d.md, "{title}\n\n**failed: {e:#}**\n");
            None
        }
    }
}

/// Step 6: `report.md`, the folder on stdout, and an error naming the failed steps.
fn report_step(mut d: Demo) -> Result<()> {
    let p0 = d.p0;
    // 6. Report
    d.pb.set_message("report");
    let _ = writeln!(
        d.md,
        "## Reproduce\n\n```\nringtire modes --model full --pressure {p0}\nringtire modes --model closed-form --pressure 0.3e6,0.5e6,0.8e6\n\
         ringtire modes --model beam\nringtire frf --angles-deg 0,90,180 --df-hz 0.25 --out frf\n\
         ringtire simulate hammer --out hammer\nringtire simulate cleat --speed-mps 5 --deflection-m 0.03 --out cleat\nringtire pack\n```\n"
    );
    if !d.failures.is_empty() {
        let _ = writeln!(d.md, "## Failed steps\n");
        for f in &d.failures {
            let _ = writeln!(d.md, "- {f}");
        }
    }
    common::write_file(&d.out.join("report.md"), &d.md)?;
    d.pb.inc(1);
    d.pb.finish_and_clear();
    let abs = std::fs::canonicalize(d.out).unwrap_or_else(|_| d.out.to_path_buf());
    println!("\ndemo output: {} (report.md, plots, CSV)", abs.display());
    if !d.failures.is_empty() {
        bail!(
            "demo finished with {} failed step(s): {}",
            d.failures.len(),
            d.failures.join("; ")
        );
    }
    Ok(())
}
