//! The diagnosis on data it did not write: cases from `ringtire-testgen` (a finite-difference,
//! extensible ring-on-ring model with the effects built from their own physics, other tyres, other
//! labelling habits, noise not told to the tool), given to the public pipeline as text: the
//! modal-table CSV through `Measured::from_csv_str`, the nominal tyre through the core's
//! `TireParams::from_toml_str`, the FRFs as UFF58 through `ringtire_ident::io::uff::parse_uff`
//! and `ema` → `diagnose`.
//!
//! Targets: every cause named in ≥ 95 % of its cases, no cause on null data. The full tables run
//! with `--ignored` (they print the hit rate per cause); the non-ignored tests check what must
//! already hold: the format contracts, agreement of the two formulations on the nominal tyres,
//! no panic, and no false cause on null data.
//!
//! Full tables: `cargo test --release -p ringtire-diagnose --test independent -- --ignored
//! --nocapture` (env `RINGTIRE_INDEPENDENT_SEEDS` = seeds per cause of the modal-table table,
//! default 20; the FRF table runs a fifth of them, from seed 100; `RINGTIRE_INDEPENDENT_CAUSES`
//! = comma-separated cause names to run only those; `RINGTIRE_INDEPENDENT_FIRST_SEED` = first
//! seed). Each missed case prints its
//! seed, tyre, noise, detectability t, rows and, for FRF input, the rms difference of the
//! identified frequencies from the generator's noise-free ones (large values: mislabelled
//! modes).

use std::collections::BTreeMap;

use rayon::prelude::*;
use ringtire::TireParams;
use ringtire::modal_table::ModalTable;
use ringtire_diagnose::frf::measured_from_frfs;
use ringtire_diagnose::{DiagnoseOptions, Measured, TireModel, diagnose};
use ringtire_ident::ema::{EmaOptions, Estimator};
use ringtire_ident::lsce::LsceOptions;
use ringtire_testgen::frf::{hammer_test, to_uff58};
use ringtire_testgen::{Case, CaseOptions, Cause, TireSpec, generate};

/// What the diagnosis said about one case.
#[derive(Clone, Debug)]
enum Outcome {
    /// Verdict, the named effects, and what was diagnosed (rows; for FRF input also the rms
    /// relative difference of the identified frequencies from the generator's noise-free ones).
    Verdict(String, Vec<String>, String),
    /// The pipeline refused the input or failed (message).
    Error(String),
}

impl Outcome {
    fn hit(&self, cause: Cause) -> bool {
        match self {
            Outcome::Verdict(v, f, _) if cause == Cause::Null => v == "none" && f.is_empty(),
            Outcome::Verdict(v, _, _) => v == cause.name(),
            Outcome::Error(_) => false,
        }
    }
    fn label(&self) -> String {
        match self {
            Outcome::Verdict(v, _, _) => v.clone(),
            Outcome::Error(e) => format!("error: {}", e.chars().take(90).collect::<String>()),
        }
    }
}

fn nominal_model(case: &Case) -> Result<TireModel, String> {
    let params = TireParams::from_toml_str(&case.nominal_toml)
        .map_err(|e| format!("nominal TOML refused: {e}"))?;
    TireModel::from_params(&params, &case.nominal.name)
        .map_err(|e| format!("nominal tyre refused: {e}"))
}

fn options(case: &Case) -> DiagnoseOptions {
    DiagnoseOptions {
        noise: None,
        seed: case.seed,
        ..Default::default()
    }
}

/// Modal-table input: CSV text → public reader → diagnose.
fn run_table(case: &Case) -> Outcome {
    let r = (|| {
        let base = nominal_model(case)?;
        let measured =
            Measured::from_csv_str(&case.csv, "testgen.csv").map_err(|e| e.to_string())?;
        let rep = diagnose(&measured, &base, &options(case)).map_err(|e| e.to_string())?;
        Ok((rep, format!("{} rows", measured.rows.len())))
    })();
    match r {
        Ok((rep, info)) => Outcome::Verdict(
            rep.verdict.clone(),
            rep.findings.iter().map(|f| f.effect.clone()).collect(),
            info,
        ),
        Err(e) => Outcome::Error(e),
    }
}

/// rms relative difference of labelled identified rows from the nearest noise-free ring mode of
/// the same (n, family) of the generator's true model at that pressure.
fn identification_scatter(case: &Case, measured: &Measured) -> f64 {
    use ringtire_testgen::ModeKind;
    let mut d = Vec::new();
    for r in &measured.rows {
        let Some(pi) = case
            .pressures_pa
            .iter()
            .position(|p| (p - r.pressure_pa).abs() < 1.0)
        else {
            continue;
        };
        let nearest = case.modes[pi]
            .1
            .iter()
            .filter(|m| {
                m.n == r.n
                    && m.kind
                        == ModeKind::Ring {
                            family: r.family.code(),
                        }
            })
            .map(|m| r.freq_hz / m.freq_hz - 1.0)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()));
        if let Some(x) = nearest {
            d.push(x);
        }
    }
    (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
}

/// Hammer test of the FRF cases: 32 radial sensors per ring (orders up to 15 unaliased: the
/// generator's rings have every order, and family 1 reaches n = 10-12 below 300 Hz), lines
/// 0-300 Hz every 0.2 Hz (family 2 up to n = 8 lies below 240 Hz), 0.5 % complex noise.
const SENSORS_PER_RING: usize = 32;
const FRF_BAND_HZ: f64 = 300.0;
const FRF_LINE_HZ: f64 = 0.2;
const FRF_NOISE: f64 = 0.005;
/// LSCE order: the band holds about 30 modes per pressure, so 2 × 40 poles.
const LSCE_MAX_ORDER: usize = 80;

/// FRF input: UFF58 text → `parse_uff` → LSCE identification → diagnose.
fn run_frf(case: &Case) -> Outcome {
    let r = (|| {
        let base = nominal_model(case)?;
        let frf = hammer_test(case, SENSORS_PER_RING, FRF_BAND_HZ, FRF_LINE_HZ, FRF_NOISE);
        let uff = to_uff58(&frf);
        let set = ringtire_ident::io::uff::parse_uff(uff.as_bytes(), "testgen.uff", None)
            .map_err(|e| format!("UFF refused: {e}"))?;
        let ema = EmaOptions {
            estimator: Estimator::Lsce,
            poles: LsceOptions {
                max_order: LSCE_MAX_ORDER,
                f_lower: 20.0,
                ..Default::default()
            },
            spatial_harmonics: true,
            ..Default::default()
        };
        let (measured, _) = measured_from_frfs(&[set], &ema).map_err(|e| e.to_string())?;
        let rep = diagnose(&measured, &base, &options(case)).map_err(|e| e.to_string())?;
        let scatter = identification_scatter(case, &measured);
        Ok((
            rep,
            format!(
                "{} rows, identified vs true rms {scatter:.4}",
                measured.rows.len()
            ),
        ))
    })();
    match r {
        Ok((rep, info)) => Outcome::Verdict(
            rep.verdict.clone(),
            rep.findings.iter().map(|f| f.effect.clone()).collect(),
            info,
        ),
        Err(e) => Outcome::Error(e),
    }
}

fn all_causes() -> Vec<Cause> {
    std::iter::once(Cause::Null).chain(Cause::EFFECTS).collect()
}

/// The causes of the hit tables: all, or those named in `RINGTIRE_INDEPENDENT_CAUSES`
/// (comma-separated cause names, e.g. `cavity,hub_compliance`).
fn table_causes() -> Vec<Cause> {
    match std::env::var("RINGTIRE_INDEPENDENT_CAUSES") {
        Ok(list) if !list.trim().is_empty() => {
            let wanted: Vec<&str> = list.split(',').map(str::trim).collect();
            let causes: Vec<Cause> = all_causes()
                .into_iter()
                .filter(|c| wanted.contains(&c.name()))
                .collect();
            assert!(
                !causes.is_empty(),
                "RINGTIRE_INDEPENDENT_CAUSES={list} names no cause of {:?}",
                all_causes().iter().map(|c| c.name()).collect::<Vec<_>>()
            );
            causes
        }
        _ => all_causes(),
    }
}

/// Runs `seeds` cases per cause through `run`, prints the table, returns (cause, hits, total)
/// and the misses.
fn hit_table(
    seeds: u64,
    first_seed: u64,
    run: fn(&Case) -> Outcome,
    title: &str,
) -> (Vec<(Cause, usize, usize)>, Vec<String>) {
    let jobs: Vec<(Cause, u64)> = table_causes()
        .into_iter()
        .flat_map(|c| (first_seed..first_seed + seeds).map(move |s| (c, s)))
        .collect();
    let results: Vec<(Cause, u64, String, f64, f64, Outcome)> = jobs
        .par_iter()
        .map(|&(cause, seed)| {
            let case = generate(seed, cause, &CaseOptions::default());
            let out = run(&case);
            (
                cause,
                seed,
                case.nominal.name.clone(),
                case.noise,
                case.detectability,
                out,
            )
        })
        .collect();
    let mut table = Vec::new();
    let mut misses = Vec::new();
    println!("{title}: cause, hits/cases, verdicts");
    for cause in table_causes() {
        let mine: Vec<_> = results.iter().filter(|r| r.0 == cause).collect();
        let hits = mine.iter().filter(|r| r.5.hit(cause)).count();
        let mut verdicts: BTreeMap<String, usize> = BTreeMap::new();
        for r in &mine {
            *verdicts.entry(r.5.label()).or_default() += 1;
            if !r.5.hit(cause) {
                let rows = match &r.5 {
                    Outcome::Verdict(_, _, info) => format!(", {info}"),
                    Outcome::Error(_) => String::new(),
                };
                misses.push(format!(
                    "{} seed {} ({}, noise {:.4}, t {:.2}{rows}): {}",
                    cause.name(),
                    r.1,
                    r.2,
                    r.3,
                    r.4,
                    r.5.label()
                ));
            }
        }
        println!(
            "  {:<22} {:>3}/{:<3} {:?}",
            cause.name(),
            hits,
            mine.len(),
            verdicts
        );
        table.push((cause, hits, mine.len()));
    }
    (table, misses)
}

fn assert_targets(table: &[(Cause, usize, usize)], misses: &[String]) {
    for m in misses {
        println!("miss: {m}");
    }
    for &(cause, hits, total) in table {
        if cause == Cause::Null {
            assert_eq!(
                hits,
                total,
                "false cause or error on null data:\n{}",
                misses.join("\n")
            );
        } else {
            // ≥ 95 % of the cases of each cause.
            assert!(
                hits as f64 >= 0.95 * total as f64,
                "{}: {hits}/{total} < 95 %:\n{}",
                cause.name(),
                misses.join("\n")
            );
        }
    }
}

fn seeds_from_env(default: u64) -> u64 {
    std::env::var("RINGTIRE_INDEPENDENT_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// First seed of a hit table: `RINGTIRE_INDEPENDENT_FIRST_SEED`, else `default` (a development
/// run on other seeds than the reported table keeps the table a test of what was not tuned on).
fn first_seed_from_env(default: u64) -> u64 {
    std::env::var("RINGTIRE_INDEPENDENT_FIRST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore = "the diagnosis does not meet the targets on independent data yet (see the printed table)"]
fn independent_cases_meet_the_hit_rate_targets() {
    let (table, misses) = hit_table(
        seeds_from_env(20),
        first_seed_from_env(0),
        run_table,
        "modal-table input",
    );
    assert_targets(&table, &misses);
}

#[test]
#[ignore = "the diagnosis does not meet the targets on independent FRF data yet (see the printed table)"]
fn independent_frf_cases_meet_the_hit_rate_targets() {
    let (table, misses) = hit_table(
        seeds_from_env(20) / 5,
        first_seed_from_env(100),
        run_frf,
        "FRF input (UFF58)",
    );
    assert_targets(&table, &misses);
}

/// The generator's ring modes (n = 1..8, families 1 and 2) of the nominal tyre at one pressure:
/// (n, family, frequency), one entry per doublet.
fn generator_modes(tire: &TireSpec, p: f64) -> Vec<(usize, u8, f64)> {
    use ringtire_testgen::ring::{Effects, Grid, ModeKind, assemble, solve};
    let modes = solve(
        &assemble(tire, &Effects::default(), p, &Grid::default()),
        400.0,
    );
    let mut out: Vec<(usize, u8, f64)> = Vec::new();
    for m in modes {
        if let ModeKind::Ring { family } = m.kind
            && (1..=8).contains(&m.n)
            && !out.iter().any(|o| o.0 == m.n && o.1 == family)
        {
            out.push((m.n, family, m.freq_hz));
        }
    }
    out
}

/// The two formulations agree on the nominal tyres: the generator's finite-difference extensible
/// model (EA = 1e10 N) and the diagnosis' model (the core's in-extensible harmonic expansion),
/// reached through the TOML file the generator writes. Tolerance 1e-4 relative: the extensible
/// ring differs from Eq. 39 by ≈ 5e-5 at EA = 1e10 N (MODEL.md §7.2), the eighth-order differences by
/// < 1e-6; 1e-4 is a tenth of the smallest noise the cases carry, so null data are null.
#[test]
fn nominal_tyres_parse_and_the_two_formulations_agree() {
    let mut worst = 0.0f64;
    for tire in TireSpec::all() {
        let params = TireParams::from_toml_str(&tire.to_core_toml())
            .unwrap_or_else(|e| panic!("{}: {e}", tire.name));
        let model = TireModel::from_params(&params, &tire.name).unwrap();
        for p in [3e5, 6e5, 9e5] {
            let fd = generator_modes(&tire, p);
            assert_eq!(fd.len(), 16, "{} at {p} Pa: {fd:?}", tire.name);
            let core = model.modes(p, 0.0);
            for (n, fam, f) in fd {
                let c = core
                    .iter()
                    .find(|m| m.n == n && m.family.code() == fam)
                    .unwrap_or_else(|| panic!("{}: no core mode n={n} family {fam}", tire.name));
                let rel = f / c.freq_hz - 1.0;
                worst = worst.max(rel.abs());
                assert!(
                    rel.abs() < 1e-4,
                    "{} at {p} Pa, n={n} family {fam}: generator {f:.5} Hz, core {:.5} Hz ({rel:.2e})",
                    tire.name,
                    c.freq_hz
                );
            }
        }
    }
    println!("largest relative difference generator vs core: {worst:.2e}");
}

/// The CSV text of every kind of case is a valid modal table for the core's reader (empty `n`,
/// `family` and damping fields included) and carries the generator's rows (frequencies printed
/// to 1e-6 Hz); a table whose rows are all labelled is also read by the diagnosis' reader.
#[test]
fn generated_tables_follow_the_modal_table_format() {
    for cause in all_causes() {
        let case = generate(0, cause, &CaseOptions::default());
        let table = ModalTable::from_csv_str(&case.csv, "testgen.csv")
            .unwrap_or_else(|e| panic!("{}: {e}", cause.name()));
        assert_eq!(table.rows.len(), case.rows.len());
        for (t, g) in table.rows.iter().zip(&case.rows) {
            assert_eq!(t.pressure_pa, g.pressure_pa);
            assert_eq!(t.speed_mps, 0.0);
            assert_eq!(t.direction, ringtire::Direction::Standing);
            assert_eq!(t.n.map(|n| n as usize), g.n);
            assert_eq!(t.family.map(|f| f.code()), g.family);
            assert!((t.freq_hz - g.freq_hz).abs() <= 5e-7);
            match (t.damping_ratio, g.damping_ratio) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 5e-6),
                (None, None) => {}
                other => panic!("damping {other:?}"),
            }
        }
        if case
            .rows
            .iter()
            .all(|r| r.family.is_some() && r.n.is_some())
        {
            let m = Measured::from_csv_str(&case.csv, "testgen.csv").unwrap();
            assert_eq!(m.rows.len(), case.rows.len());
        }
    }
}

/// UFF58 written by the generator is read by the identification module's reader: every channel,
/// its pressure, ring, radial direction, angle and quantity, and the data to the 13 significant
/// digits of E20.12.
#[test]
fn generated_uff58_is_read_by_the_ident_reader() {
    use ringtire_ident::frf::{Direction, Quantity, Ring};
    let case = generate(3, Cause::Null, &CaseOptions::default());
    let frf = hammer_test(&case, 4, 300.0, 0.5, 0.0);
    let set = ringtire_ident::io::uff::parse_uff(to_uff58(&frf).as_bytes(), "t.uff", None).unwrap();
    assert_eq!(set.channels.len(), frf.channels.len());
    assert_eq!(set.channels.len(), 8 * case.pressures_pa.len());
    assert_eq!(set.freq_hz.len(), frf.freq_hz.len());
    let h = 360.0 / frf.stations as f64;
    for (c, g) in set.channels.iter().zip(&frf.channels) {
        assert_eq!(c.pressure_pa, g.pressure_pa);
        assert_eq!(c.quantity, Quantity::Receptance);
        assert_eq!(c.response.direction, Direction::Radial);
        let ring = match g.response.ring {
            ringtire_testgen::frf::SensorRing::Belt => Ring::Belt,
            ringtire_testgen::frf::SensorRing::Sidewall => Ring::Sidewall,
        };
        assert_eq!(c.response.ring, ring);
        assert_eq!(c.reference.ring, Ring::Belt);
        let want = g.response.station as f64 * h;
        let got = c.response.angle_deg.rem_euclid(360.0);
        assert!((got - want).abs() < 1e-3, "angle {got} vs {want}");
    }
    for (d, g) in set.data.iter().zip(&frf.channels) {
        let scale = g.data.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (a, b) in d.iter().zip(&g.data) {
            assert!((a - b).norm() <= 1e-11 * scale.max(a.norm()));
        }
    }
}

/// What must already hold on independent data: one case of every cause goes through the whole
/// pipeline without a panic (a refusal or a wrong verdict is counted by the ignored tables, not
/// here), and null data (fully labelled: no extras) are read and get no cause, for three seeds.
#[test]
fn every_kind_of_case_runs_and_null_data_gets_no_cause() {
    let jobs: Vec<(Cause, u64)> = all_causes()
        .into_iter()
        .map(|c| (c, 0))
        .chain([(Cause::Null, 1), (Cause::Null, 2)])
        .collect();
    let results: Vec<(Cause, u64, Outcome)> = jobs
        .into_par_iter()
        .map(|(cause, seed)| {
            let case = generate(seed, cause, &CaseOptions::default());
            (cause, seed, run_table(&case))
        })
        .collect();
    for (cause, seed, out) in &results {
        println!("{} seed {seed}: {}", cause.name(), out.label());
    }
    for (cause, seed, out) in results.iter().filter(|r| r.0 == Cause::Null) {
        assert!(out.hit(*cause), "null data seed {seed}: {}", out.label());
    }
}

/// The generator's two truck tyres are also shipped as parameter files of the core's format
/// (`crates/ringtire-testgen/tires/`, written by `testgen --tires`), so the CLI can be given the
/// nominal tyre of a generated case; the files read by the core's loader carry the generator's
/// values exactly (shortest round-trip numbers).
#[test]
fn shipped_truck_tyre_files_carry_the_generator_values() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../ringtire-testgen/tires");
    for tire in [TireSpec::truck_315_80r22_5(), TireSpec::truck_12r22_5()] {
        let path = dir.join(format!("{}.toml", tire.file_stem()));
        let p = TireParams::from_toml_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let [k1, k2, k3, k4] = tire.springs_n_per_m2;
        let [aa, bb, cc, dd] = tire.pressure_coefs;
        for (sym, want) in [
            ("R", tire.radius_m),
            ("R_s", tire.radius_m),
            ("b", tire.belt_width_m),
            ("rhoA", tire.belt_mass_per_length),
            ("m_s", tire.side_mass_per_length),
            ("EI", tire.belt_ei_nm2),
            ("EsIs", tire.side_ei_nm2),
            ("EA", tire.belt_ea_n),
            ("k_sr1", k1),
            ("k_sr2", k2),
            ("k_st1", k3),
            ("k_st2", k4),
            ("p0", tire.reference_pressure_pa),
            ("AA", aa),
            ("BB", bb),
            ("CC", cc),
            ("DD", dd),
            ("m_w", tire.wheel_mass_kg),
            ("I_w", tire.wheel_inertia_kg_m2),
        ] {
            assert_eq!(
                p.get_symbol(sym).unwrap(),
                want,
                "{}: {sym}",
                path.display()
            );
        }
    }
}
