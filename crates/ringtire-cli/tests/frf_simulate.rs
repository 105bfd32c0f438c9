//! `ringtire frf` and `ringtire simulate` on the bundled GL073A tire: FRF peaks and hammer
//! spectra sit on the modal frequencies of docs/MODEL.md §7.1; static load grows with deflection.

mod common;
use common::*;

/// MODEL.md §7.1 family-1 and family-2 frequencies at 0.8 MPa, n = 1..8.
const F1: [f64; 8] = [54.61, 63.98, 77.82, 94.06, 110.60, 126.10, 139.67, 151.11];
const F2: [f64; 8] = [
    170.59, 180.01, 184.87, 189.18, 194.68, 202.53, 213.67, 228.44,
];

fn nearest(peaks: &[f64], f: f64) -> f64 {
    peaks
        .iter()
        .copied()
        .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
        .unwrap()
}

#[test]
fn frf_peaks_sit_on_modal_frequencies_at_light_damping() {
    // ζ = 0.2 %: half-power bandwidth 2ζf ≤ 0.9 Hz, well below the 5 Hz spacing of family 2, so
    // neighbour overlap shifts a peak by < 0.06 Hz; plus the 0.005 Hz rounding of the reference.
    let v = ok_json(&[
        "frf",
        "--zeta",
        "0.002",
        "--df-hz",
        "0.02",
        "--angles-deg",
        "0",
        "--fmax-hz",
        "240",
        "--json",
    ]);
    let peaks: Vec<f64> = f64s(&v["channels"][0]["peaks_Hz"]);
    for f in F1.iter().chain(F2.iter()) {
        let p = nearest(&peaks, *f);
        assert!((p - f).abs() < 0.08, "peak {p} for mode {f}");
    }
    // Static limit: at 1 Hz the driving-point receptance is real and positive (compliance, m/N).
    let h0 = &v["channels"][0]["first_line"];
    let (re, im) = (
        h0["re_m_per_N"].as_f64().unwrap(),
        h0["im_m_per_N"].as_f64().unwrap(),
    );
    assert!(
        re > 1e-8 && re < 1e-4 && im.abs() < 0.01 * re,
        "H(1 Hz) = {re} + {im}i"
    );
}

#[test]
fn frf_csv_and_plots_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    ok(&["frf", "--angles-deg", "0,90", "--df-hz", "1", "--out", d]);
    let csv = std::fs::read_to_string(dir.path().join("frf.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "freq_Hz,angle_deg,re_m_per_N,im_m_per_N,mag_m_per_N,phase_deg"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 300, "1..300 Hz at 1 Hz for two angles");
    for r in &rows {
        assert!(
            (r[4] - r[2].hypot(r[3])).abs() <= 1e-9 * r[4].max(1e-30),
            "mag = |re + i im|"
        );
    }
    for ext in ["png", "svg"] {
        assert!(dir.path().join(format!("frf.{ext}")).is_file());
    }
}

#[test]
fn frf_bad_inputs() {
    fails(
        &["frf", "--fmin-hz", "100", "--fmax-hz", "50"],
        2,
        &["--fmax-hz"],
    );
    fails(&["frf", "--df-hz", "0"], 2, &["--df-hz"]);
    fails(&["frf", "--zeta", "1.5"], 2, &["zeta"]);
    fails(&["frf", "--angles-deg", "x"], 2, &["--angles-deg"]);
}

#[test]
fn simulate_hammer_spectrum_matches_modes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let v = ok_json(&[
        "simulate",
        "hammer",
        "--duration-s",
        "1",
        "--out",
        d,
        "--json",
    ]);
    let peaks: Vec<f64> = f64s(&v["summary"]["peaks_Hz"]);
    // 1 s Hann-windowed record: resolution ~1 Hz; MODEL.md §7.6 finds the peaks within 0.12 Hz on 4 s.
    for f in &F1[..7] {
        let p = nearest(&peaks, *f);
        assert!((p - f).abs() < 0.6, "spectral peak {p} for mode {f}");
    }
    // Damping (2 % modal) dissipates: energy at the end far below the start.
    let e0 = v["summary"]["energy_start_J"].as_f64().unwrap();
    let e1 = v["summary"]["energy_end_J"].as_f64().unwrap();
    assert!(e0 > 0.0 && e1 < 1e-3 * e0, "{e0} -> {e1}");
    let csv = std::fs::read_to_string(dir.path().join("hammer.csv")).unwrap();
    assert!(csv.starts_with("t_s,ur_0,"));
    assert_eq!(csv.lines().count(), 1 + 5000, "1 s at 2e-4 s");
}

#[test]
fn simulate_static_load_grows_with_deflection() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let v = ok_json(&[
        "simulate",
        "static",
        "--deflection-m",
        "0.01,0.02,0.03",
        "--out",
        d,
        "--json",
    ]);
    let fz: Vec<f64> = f64s(&v["summary"]["fz_hub_n"]);
    let cl: Vec<f64> = f64s(&v["summary"]["contact_length_m"]);
    // Fz > 0: the tire pushes the hub up (ARCHITECTURE sign convention); stiffening with deflection.
    assert!(fz[0] > 0.0 && fz[1] > fz[0] && fz[2] > fz[1], "{fz:?}");
    assert!(
        fz[2] - fz[1] > fz[1] - fz[0],
        "progressive: contact patch grows"
    );
    assert!(cl[0] > 0.0 && cl[2] > cl[0] && cl[2] < 1.0, "{cl:?}");
}

#[test]
fn simulate_cleat_raises_vertical_force() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let v = ok_json(&[
        "simulate",
        "cleat",
        "--speed-mps",
        "5",
        "--duration-s",
        "0.8",
        "--out",
        d,
        "--json",
    ]);
    let s = &v["summary"];
    let before = s["before"]["fz_mean_n"].as_f64().unwrap();
    let peak = s["after"]["fz_max_n"].as_f64().unwrap();
    assert!(before > 1e4, "loaded: {before}");
    // A 20 mm cleat under a ~45 kN tire adds at least a few hundred N.
    assert!(peak > before + 500.0, "peak {peak} vs before {before}");
    assert!(dir.path().join("cleat.png").is_file() && dir.path().join("cleat.csv").is_file());
}

#[test]
fn simulate_bad_inputs() {
    fails(&["simulate", "hammer", "--dt-s", "-1"], 2, &["--dt-s"]);
    fails(
        &["simulate", "static", "--deflection-m", "5"],
        2,
        &["--deflection-m"],
    );
    fails(
        &["simulate", "cleat", "--harmonics", "0"],
        2,
        &["--harmonics"],
    );
    fails(&["simulate", "bounce"], 2, &["bounce"]);
}

/// pressure-sweep: a --pressure outside the tire's valid range is a usage error (exit 2) naming the range; a
/// short sweep writes the CSV with its documented columns, the free tire's simulated hub
/// resonance equal to the modal model's (0.5 %, see ringtire-sim's sweep tests) and, for GL073A
/// as printed (springs soften with pressure), a hub resonance that falls with pressure.
#[test]
fn simulate_pressure_sweep_writes_the_table_and_checks_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    fails(
        &[
            "simulate",
            "pressure-sweep",
            "--pressure",
            "0.8e6,2e6",
            "--out",
            out,
        ],
        2,
        &["--pressure", "2000000", "1.436500e6"],
    );
    ok(&[
        "simulate",
        "pressure-sweep",
        "--pressure",
        "0.4e6,1.2e6",
        "--harmonics",
        "8",
        "--out",
        out,
    ]);
    let csv = std::fs::read_to_string(dir.path().join("pressure_sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "pressure_Pa,vertical_stiffness_N_per_m,fz_hub_N_at_d1,fz_hub_N_at_d2,hub_vertical_Hz,hub_longitudinal_Hz,hub_modal_Hz"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert!(r[1] > 0.0 && r[3] > r[2], "{r:?}");
        assert!((r[4] / r[6] - 1.0).abs() < 5e-3, "{r:?}");
    }
    assert!(rows[1][6] < rows[0][6], "{rows:?}");
    assert!(dir.path().join("pressure_sweep.png").is_file());
}
