//! FRF input spread over files: one UFF file per pressure and one UFF file holding all
//! pressures give the same modal table and the same diagnosis report; the shipped 60 km/h
//! example (belt-radial sensors only, rotating) is labelled well enough to diagnose.

mod frf_sets;

use frf_sets::synthetic_frf_sets;
use ringtire::params::{DampingModel, TireParams};
use ringtire_diagnose::frf::measured_from_frfs;
use ringtire_diagnose::{DiagnoseOptions, TireModel, diagnose};
use ringtire_ident::ema::EmaOptions;
use ringtire_ident::frf::FrfSet;
use ringtire_ident::io::{parse_uff, write_uff_ascii};

fn ema_options() -> EmaOptions {
    let mut o = EmaOptions::default();
    o.poles.f_lower = 20.0;
    o
}

#[test]
fn one_multi_pressure_uff_equals_a_directory_of_per_pressure_files() {
    let mut params = TireParams::gl073a();
    params.damping.model = DampingModel::Modal;
    params.damping.zeta = 0.02;
    let per_pressure = synthetic_frf_sets(&params, &[6e5, 8e5, 1e6], 0.005, 40);
    // Through the UFF writer and reader, as files on disk would go: one text per pressure,
    // and one text with every channel of every pressure (its ID lines carry the pressure).
    let files: Vec<FrfSet> = per_pressure
        .iter()
        .map(|s| parse_uff(write_uff_ascii(s).as_bytes(), "p.uff", None).unwrap())
        .collect();
    let mut all = per_pressure[0].clone();
    for s in &per_pressure[1..] {
        all.channels.extend(s.channels.iter().cloned());
        all.data.extend(s.data.iter().cloned());
    }
    let one = parse_uff(write_uff_ascii(&all).as_bytes(), "all.uff", None).unwrap();
    assert_eq!(one.channels.len(), 3 * 32);
    let (m_dir, i_dir) = measured_from_frfs(&files, &ema_options()).unwrap();
    let (m_one, i_one) = measured_from_frfs(&[one], &ema_options()).unwrap();
    assert_eq!(i_one.operating_points, 3);
    assert_eq!(i_dir.operating_points, 3);
    // The same identification on the same channels: bit-identical tables.
    assert_eq!(m_dir.rows, m_one.rows);
    assert!(m_one.rows.len() >= 3 * 12, "{} rows", m_one.rows.len());
    let base = TireModel::from_params(&TireParams::gl073a(), "GL073A").unwrap();
    let o = DiagnoseOptions {
        noise: Some(i_one.table_noise(0.002)),
        ..DiagnoseOptions::default()
    };
    let a = diagnose(&m_dir, &base, &o).unwrap();
    let b = diagnose(&m_one, &base, &o).unwrap();
    assert_eq!(a.to_json(), b.to_json());
}

#[test]
fn shipped_60kmh_example_is_labelled_and_diagnosed() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/examples/gl073a_0p8MPa_60kmh.uff"
    );
    let set = ringtire_ident::io::read_uff(std::path::Path::new(path)).unwrap();
    let (m, info) = measured_from_frfs(&[set], &ema_options()).unwrap();
    // 16 belt-radial sensors, no sidewall: families come from the frequency order. The file
    // holds 30 distinct frequencies (32 modes, n = 1 degenerate); at least 12 must be labelled.
    assert!(info.labelled >= 12, "{info:?}");
    // Every labelled row matches a model mode of its labels within 1 % (the file is the
    // model's FRF): no mislabelled family or direction.
    let truth = ringtire::modal_table::ModalTable::from_csv_file(std::path::Path::new(
        &path.replace(".uff", "_modes.csv"),
    ))
    .unwrap();
    for r in &m.rows {
        let best = truth
            .rows
            .iter()
            .filter(|t| {
                t.n == Some(r.n as u32)
                    && t.family == Some(r.family)
                    && (r.direction == ringtire::Direction::Standing || t.direction == r.direction)
            })
            .map(|t| (t.freq_hz / r.freq_hz - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 0.01,
            "row {r:?}: nearest same-label mode {best:e} off"
        );
    }
    let base = TireModel::from_params(&TireParams::gl073a(), "GL073A").unwrap();
    // Judged as the CLI does FRF input: 0.2 % repeatability and the identification scatter.
    let o = DiagnoseOptions {
        noise: Some(info.table_noise(0.002)),
        ..DiagnoseOptions::default()
    };
    let rep = diagnose(&m, &base, &o).unwrap();
    // The example is the baseline model's own FRF: nothing to explain.
    assert_eq!(rep.verdict, "none", "{:?}", rep.verdict);
}
