//! `ringtire simulate hammer|static|rolling|cleat|pressure-sweep`: time-domain runs of
//! `ringtire_sim::TireSlave` (scenarios of `ringtire_sim::scenarios`, the settled static runs and
//! the sweep of `ringtire_sim::sweep`) at the parameter file's reference pressure p0, or at the
//! `--pressure` list for the sweep. Writes `<scenario>.csv` and plots into `--out`; `--json`
//! prints a summary.

use std::path::Path;

use anyhow::{Context, Result};
use ringtire::TireParams;
use ringtire_plot::{Chart, Series, Style};
use ringtire_sim::SlaveConfig;
use ringtire_sim::scenarios::{self, Table};
use ringtire_sim::sweep::{self, SettleCriterion, SweepSettings};

use crate::args::{Scenario, SimulateArgs};
use crate::common;

/// Settings of one run, with the defaults documented in `--help`.
#[derive(Clone, Debug)]
pub struct SimRequest {
    pub scenario: Scenario,
    pub speed_mps: f64,
    pub deflections_m: Vec<f64>,
    pub cleat_height_m: f64,
    pub cleat_length_m: f64,
    pub impulse_ns: f64,
    pub duration_s: f64,
    pub dt_s: f64,
    pub harmonics: usize,
}

impl SimRequest {
    pub fn from_args(a: &SimulateArgs) -> Self {
        let s = a.scenario;
        let deflections = if !a.deflection_m.is_empty() {
            a.deflection_m.clone()
        } else if s == Scenario::Static {
            vec![0.01, 0.02, 0.03, 0.04]
        } else {
            vec![0.03]
        };
        Self {
            scenario: s,
            speed_mps: a.speed_mps.unwrap_or(5.0),
            deflections_m: deflections,
            cleat_height_m: a.cleat_height_m.unwrap_or(0.02),
            cleat_length_m: a.cleat_length_m.unwrap_or(0.02),
            impulse_ns: a.impulse_ns.unwrap_or(1.0),
            duration_s: a.duration_s.unwrap_or(1.0),
            dt_s: a
                .dt_s
                .unwrap_or(if s == Scenario::Hammer { 2e-4 } else { 5e-4 }),
            harmonics: a.harmonics.unwrap_or(16),
        }
    }

    fn validate(&self) -> Result<()> {
        common::check_range("--duration-s", self.duration_s, 1e-3, 60.0)?;
        common::check_range("--dt-s", self.dt_s, 1e-6, 0.1)?;
        if self.duration_s / self.dt_s > 2.0e6 {
            common::usage_bail!(
                "--duration-s / --dt-s = {:.0} output steps: at most 2e6",
                self.duration_s / self.dt_s
            );
        }
        common::check_range("--speed-mps", self.speed_mps, 0.0, 100.0)?;
        for &d in &self.deflections_m {
            common::check_range("--deflection-m", d, 0.0, 0.2)?;
        }
        common::check_range("--cleat-height-m", self.cleat_height_m, 0.0, 0.2)?;
        common::check_range("--cleat-length-m", self.cleat_length_m, 1e-3, 2.0)?;
        common::check_range("--impulse-ns", self.impulse_ns, -1e4, 1e4)?;
        if self.harmonics == 0 || self.harmonics > 64 {
            common::usage_bail!("--harmonics = {}: must be within 1..=64", self.harmonics);
        }
        Ok(())
    }
}

/// Runs the scenario and returns its table (columns carry units).
pub fn run_scenario(params: &TireParams, r: &SimRequest) -> Result<Table> {
    r.validate()?;
    let mut cfg = SlaveConfig::default_for(params.clone());
    cfg.harmonics = r.harmonics;
    let d = r.deflections_m[0];
    let t = match r.scenario {
        // 1 ms half-sine-like rectangular pulse: flat spectrum to ~500 Hz.
        Scenario::Hammer => scenarios::hammer(cfg, r.impulse_ns, 1e-3, r.duration_s, r.dt_s),
        Scenario::Static => static_table(&cfg, &r.deflections_m),
        Scenario::PressureSweep => {
            return sweep_table(&cfg, &SweepSettings::default())
                .with_context(|| format!("simulation `{}`", name(r.scenario)));
        }
        Scenario::Rolling => scenarios::flat_rolling(cfg, r.speed_mps, d, r.duration_s, r.dt_s),
        // The tire settles on the flat road before the wheel centre passes the cleat at t_c.
        Scenario::Cleat => {
            let lead = r.speed_mps * cleat_time(r);
            scenarios::cleat(
                cfg,
                r.speed_mps,
                d,
                r.cleat_height_m,
                r.cleat_length_m,
                lead,
                r.duration_s,
                r.dt_s,
            )
        }
    };
    t.with_context(|| format!("simulation `{}`", name(r.scenario)))
}

/// Static load-deflection: each deflection lowered with a half-cosine ramp of 0.2 s and held
/// until Fz has settled (`ringtire_sim::sweep::SettleCriterion::default()`: window means of 0.05 s
/// agreeing to 1e-5). Columns as `scenarios::static_deflection`.
fn static_table(cfg: &SlaveConfig, deflections_m: &[f64]) -> Result<Table, ringtire_sim::SimError> {
    let crit = SettleCriterion::default();
    let mut rows = Vec::with_capacity(deflections_m.len());
    for &d in deflections_m {
        let s = sweep::settled_static(cfg, d, 0.2, 1e-3, &crit)?;
        rows.push(vec![
            s.deflection_m,
            s.fz_hub_n,
            s.fx_hub_n,
            s.contact_length_m,
            s.energy_j,
        ]);
    }
    Ok(Table {
        columns: [
            "deflection_m",
            "fz_hub_n",
            "fx_hub_n",
            "contact_length_m",
            "energy_j",
        ]
        .iter()
        .map(|c| c.to_string())
        .collect(),
        rows,
    })
}

/// Columns of `pressure_sweep.csv`.
pub const SWEEP_COLUMNS: [&str; 7] = [
    "pressure_Pa",
    "vertical_stiffness_N_per_m",
    "fz_hub_N_at_d1",
    "fz_hub_N_at_d2",
    "hub_vertical_Hz",
    "hub_longitudinal_Hz",
    "hub_modal_Hz",
];

/// The pressure sweep as a table with [`SWEEP_COLUMNS`].
pub fn sweep_table(cfg: &SlaveConfig, set: &SweepSettings) -> Result<Table> {
    let pts = sweep::pressure_sweep(cfg, set)?;
    Ok(Table {
        columns: SWEEP_COLUMNS.iter().map(|c| c.to_string()).collect(),
        rows: pts
            .iter()
            .map(|p| {
                vec![
                    p.pressure_pa,
                    p.vertical_stiffness_n_per_m,
                    p.fz_hub_n[0],
                    p.fz_hub_n[1],
                    p.hub_vertical_hz,
                    p.hub_longitudinal_hz,
                    p.hub_modal_hz,
                ]
            })
            .collect(),
    })
}

/// `ringtire simulate pressure-sweep`: checks every `--pressure` against the tire's valid range
/// (error naming the range), runs the sweep, writes `pressure_sweep.csv` and the plot.
fn run_sweep(params: &TireParams, a: &SimulateArgs) -> Result<()> {
    let mut set = SweepSettings::default();
    if !a.pressure.is_empty() {
        set.pressures_pa = a.pressure.clone();
    }
    for &p in &set.pressures_pa {
        common::check_range("--pressure (Pa)", p, 0.0, 1.0e8)?;
        crate::cmd::modes::check_pressure_in_law_range("--pressure", params, p)?;
    }
    match a.deflection_m.as_slice() {
        [] => {}
        [d1, d2] if d2 > d1 => {
            common::check_range("--deflection-m", *d1, 0.0, 0.2)?;
            common::check_range("--deflection-m", *d2, 0.0, 0.2)?;
            set.deflections_m = [*d1, *d2];
        }
        d => common::usage_bail!(
            "--deflection-m = {d:?}: pressure-sweep needs two increasing deflections d1,d2 (m)"
        ),
    }
    let mut cfg = SlaveConfig::default_for(params.clone());
    if let Some(n) = a.harmonics {
        cfg.harmonics = n;
    }
    let sp = common::spinner("simulating pressure-sweep");
    let t = sweep_table(&cfg, &set);
    sp.finish_and_clear();
    let t = t?;
    common::ensure_dir(&a.out)?;
    common::write_file(&a.out.join("pressure_sweep.csv"), &t.to_csv())?;
    let p_mpa: Vec<f64> = t.column("pressure_Pa").iter().map(|p| p / 1e6).collect();
    let pts = |c: &str| -> Vec<(f64, f64)> { p_mpa.iter().copied().zip(t.column(c)).collect() };
    let mut c1 = Chart::new(
        format!(
            "vertical stiffness on a flat road ({:.0}-{:.0} mm secant)",
            set.deflections_m[0] * 1e3,
            set.deflections_m[1] * 1e3
        ),
        "inflation pressure [MPa]",
        "k_z [N/m]",
    );
    c1.series.push(Series::new(
        "simulated, settled static",
        pts("vertical_stiffness_N_per_m"),
        Style::LineAndPoints,
    ));
    let mut c2 = Chart::new(
        "first hub resonance of the free tire",
        "inflation pressure [MPa]",
        "frequency [Hz]",
    );
    c2.series.push(Series::new(
        "simulated, vertical blow",
        pts("hub_vertical_Hz"),
        Style::LineAndPoints,
    ));
    c2.series.push(Series::new(
        "simulated, longitudinal blow",
        pts("hub_longitudinal_Hz"),
        Style::LineAndPoints,
    ));
    c2.series.push(Series::new(
        "modal model (wheel free, n = 1)",
        pts("hub_modal_Hz"),
        Style::Line,
    ));
    ringtire_plot::save_grid(&[c1, c2], 1, &a.out.join("pressure_sweep"))?;
    if a.json {
        common::print_json(&serde_json::json!({
            "scenario": "pressure-sweep", "dir": a.out.display().to_string(),
            "files": ["pressure_sweep.csv", "pressure_sweep.png", "pressure_sweep.svg"],
            "columns": SWEEP_COLUMNS, "rows": t.rows,
        }))
    } else {
        eprintln!(
            "wrote {}/pressure_sweep.csv, .png, .svg ({} pressures)",
            a.out.display(),
            t.rows.len()
        );
        Ok(())
    }
}

/// Time t_c [s] at which the wheel centre passes the cleat's leading edge: half the run.
pub fn cleat_time(r: &SimRequest) -> f64 {
    0.5 * r.duration_s
}

pub fn name(s: Scenario) -> &'static str {
    match s {
        Scenario::Hammer => "hammer",
        Scenario::Static => "static",
        Scenario::Rolling => "rolling",
        Scenario::Cleat => "cleat",
        Scenario::PressureSweep => "pressure_sweep",
    }
}

/// Hann-windowed DFT magnitude of `x` sampled at `dt`, on `f = 0, df, .., fmax` (direct sum:
/// arbitrary resolution without an FFT dependency; ~1e6 terms for a 1 s record).
pub fn spectrum(x: &[f64], dt: f64, df: f64, fmax: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
        .map(|h| h * dt)
        .collect();
    let nf = (fmax / df).floor() as usize;
    (0..=nf)
        .map(|k| {
            let f = k as f64 * df;
            let (mut re, mut im) = (0.0, 0.0);
            let dphi = 2.0 * std::f64::consts::PI * f * dt;
            let (c, s) = (dphi.cos(), dphi.sin());
            let (mut cr, mut ci) = (1.0f64, 0.0f64);
            for i in 0..n {
                re += x[i] * w[i] * cr;
                im -= x[i] * w[i] * ci;
                let t = cr * c - ci * s;
                ci = cr * s + ci * c;
                cr = t;
            }
            (f, (re * re + im * im).sqrt())
        })
        .collect()
}

/// Local maxima above `rel` × the global maximum, ascending in frequency.
pub fn spectral_peaks(sp: &[(f64, f64)], rel: f64) -> Vec<f64> {
    let max = sp.iter().map(|p| p.1).fold(0.0, f64::max);
    (1..sp.len().saturating_sub(1))
        .filter(|&i| sp[i].1 > sp[i - 1].1 && sp[i].1 >= sp[i + 1].1 && sp[i].1 >= rel * max)
        .map(|i| sp[i].0)
        .collect()
}

fn series(t: &Table, x: &str, y: &str, label: &str) -> Series {
    let xs = t.column(x);
    let ys = t.column(y);
    Series::new(label, xs.into_iter().zip(ys).collect(), Style::Line)
}

/// Writes CSV + plots, returns the JSON summary.
pub fn write_outputs(t: &Table, r: &SimRequest, dir: &Path) -> Result<serde_json::Value> {
    common::ensure_dir(dir)?;
    let stem = name(r.scenario);
    common::write_file(&dir.join(format!("{stem}.csv")), &t.to_csv())?;
    let plot = dir.join(stem);
    let summary = match r.scenario {
        Scenario::Hammer => hammer_outputs(t, r, &plot)?,
        Scenario::Static => static_outputs(t, &plot)?,
        Scenario::PressureSweep => sweep_outputs(t, &plot)?,
        Scenario::Rolling | Scenario::Cleat => rolling_outputs(t, r, &plot)?,
    };
    let files = [
        format!("{stem}.csv"),
        format!("{stem}.png"),
        format!("{stem}.svg"),
    ];
    Ok(
        serde_json::json!({ "scenario": stem, "dir": dir.display().to_string(), "files": files, "summary": summary }),
    )
}

/// Hammer: displacements at 0/90/180 deg and the spectrum under the load (`plot`.png/svg); the
/// summary's spectral peaks and the energy at the start and end.
fn hammer_outputs(t: &Table, r: &SimRequest, plot: &Path) -> Result<serde_json::Value> {
    // Sensor 4 sits at φ = 0, under the load (sensors every 22.5° from the contact at −90°).
    let ur = t.column("ur_4");
    let sp = spectrum(&ur, r.dt_s, 0.25, 300.0);
    let mut c1 = Chart::new("hammer: belt radial displacement", "time [s]", "u_r [m]");
    for (i, deg) in [(4, 0.0), (8, 90.0), (12, 180.0)] {
        c1.series.push(series(
            t,
            "t_s",
            &format!("ur_{i}"),
            &format!("sensor at {deg} deg"),
        ));
    }
    let mut c2 = Chart::new(
        "spectrum of u_r under the load",
        "frequency [Hz]",
        "|U_r| [m s]",
    );
    c2.log_y = true;
    c2.series
        .push(Series::new("u_r(0 deg)", sp.clone(), Style::Line));
    ringtire_plot::save_grid(&[c1, c2], 1, plot)?;
    let e = t.column("energy_j");
    Ok(serde_json::json!({
        "peaks_Hz": spectral_peaks(&sp, 0.02),
        "energy_start_J": e.first(), "energy_end_J": e.last(),
    }))
}

/// Static: the load-deflection curve (`plot`.png/svg) and its columns.
fn static_outputs(t: &Table, plot: &Path) -> Result<serde_json::Value> {
    let mut c = Chart::new(
        "static load-deflection",
        "hub deflection [m]",
        "F_z on the hub [N]",
    );
    c.series.push(Series::new(
        "Fz_hub",
        t.column("deflection_m")
            .into_iter()
            .zip(t.column("fz_hub_n"))
            .collect(),
        Style::LineAndPoints,
    ));
    ringtire_plot::save(&c, plot)?;
    Ok(serde_json::json!({
        "deflection_m": t.column("deflection_m"), "fz_hub_n": t.column("fz_hub_n"),
        "contact_length_m": t.column("contact_length_m"),
    }))
}

/// Pressure sweep: vertical stiffness vs pressure (`plot`.png/svg) and the whole table.
fn sweep_outputs(t: &Table, plot: &Path) -> Result<serde_json::Value> {
    let p_mpa: Vec<f64> = t.column("pressure_Pa").iter().map(|p| p / 1e6).collect();
    let mut c = Chart::new(
        "vertical stiffness vs pressure",
        "inflation pressure [MPa]",
        "k_z [N/m]",
    );
    c.series.push(Series::new(
        "simulated, settled static",
        p_mpa
            .iter()
            .copied()
            .zip(t.column("vertical_stiffness_N_per_m"))
            .collect(),
        Style::LineAndPoints,
    ));
    ringtire_plot::save(&c, plot)?;
    Ok(serde_json::json!({ "columns": t.columns, "rows": t.rows }))
}

/// Rolling and cleat: hub forces and contact length vs time (`plot`.png/svg); the summary's
/// force statistics before and after the cleat (rolling: the first and second half).
fn rolling_outputs(t: &Table, r: &SimRequest, plot: &Path) -> Result<serde_json::Value> {
    let mut c1 = Chart::new(
        format!("{}: hub forces ({} m/s)", name(r.scenario), r.speed_mps),
        "time [s]",
        "force on hub [N]",
    );
    c1.series.push(series(t, "t_s", "fz_hub_n", "Fz_hub"));
    c1.series.push(series(t, "t_s", "fx_hub_n", "Fx_hub"));
    let mut c2 = Chart::new("", "time [s]", "contact length [m]");
    c2.series
        .push(series(t, "t_s", "contact_length_m", "contact length"));
    let tt = t.column("t_s");
    let fz = t.column("fz_hub_n");
    let fx = t.column("fx_hub_n");
    // Windows: "before" = settled rolling, after the 0.1 s lowering ramp; "after" = the cleat
    // passage (rolling: the second half of the run).
    let tc = if r.scenario == Scenario::Cleat {
        cleat_time(r)
    } else {
        0.5 * r.duration_s
    };
    let win = |lo: f64, hi: f64| -> Vec<usize> {
        (0..tt.len())
            .filter(|&i| tt[i] >= lo && tt[i] < hi)
            .collect()
    };
    let before = win(0.6 * tc, 0.85 * tc);
    let after = win(0.85 * tc, f64::INFINITY);
    let mean =
        |v: &[f64], ix: &[usize]| ix.iter().map(|&i| v[i]).sum::<f64>() / ix.len().max(1) as f64;
    let max = |v: &[f64], ix: &[usize]| ix.iter().map(|&i| v[i]).fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64], ix: &[usize]| ix.iter().map(|&i| v[i]).fold(f64::INFINITY, f64::min);
    if r.scenario == Scenario::Cleat {
        let x = r.speed_mps * tc;
        c1.vlines.push((tc, format!("cleat at x = {x:.2} m")));
    }
    ringtire_plot::save_grid(&[c1, c2], 1, plot)?;
    Ok(serde_json::json!({
        "t_cleat_s": if r.scenario == Scenario::Cleat { Some(tc) } else { None },
        "before": { "fz_mean_n": mean(&fz, &before), "fx_mean_n": mean(&fx, &before),
                    "fz_min_n": min(&fz, &before), "fz_max_n": max(&fz, &before) },
        "after": { "fz_min_n": min(&fz, &after), "fz_max_n": max(&fz, &after),
                   "fx_min_n": min(&fx, &after), "fx_max_n": max(&fx, &after) },
        "fz_final_n": fz.last(),
    }))
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    let params = common::load_params(&a.p)?;
    if a.scenario == Scenario::PressureSweep {
        return run_sweep(&params, a);
    }
    if !a.pressure.is_empty() {
        common::usage_bail!(
            "--pressure is an option of pressure-sweep only (the other scenarios run at p0)"
        );
    }
    let req = SimRequest::from_args(a);
    let sp = common::spinner(&format!("simulating {}", name(a.scenario)));
    let t = run_scenario(&params, &req);
    sp.finish_and_clear();
    let t = t?;
    let v = write_outputs(&t, &req, &a.out)?;
    if a.json {
        common::print_json(&v)
    } else {
        eprintln!(
            "wrote {}/{}.csv, .png, .svg ({} rows)",
            a.out.display(),
            name(a.scenario),
            t.rows.len()
        );
        Ok(())
    }
}
