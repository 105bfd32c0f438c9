//! Oracle tests against docs/MODEL.md §7 (MODEL.md §7.x tables).

use ringtire::closed_form::{eq39, rotating};
use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{Mode, modes};
use ringtire::params::{DampingModel, OperatingPoint, TireParams};
use ringtire::{Direction, Family};

/// MODEL.md §7.1: (n, f_n1, f_n2, V/Vs 1, V/Vs 2), printed to 0.01 Hz / 0.01.
const D71: [(usize, f64, f64, f64, f64); 9] = [
    (0, 35.26, 160.37, 8.83, -0.06),
    (1, 54.61, 170.59, 2.29, -0.22),
    (2, 63.98, 180.01, 1.57, -0.32),
    (3, 77.82, 184.87, 1.32, -0.39),
    (4, 94.06, 189.18, 1.12, -0.45),
    (5, 110.60, 194.68, 0.92, -0.55),
    (6, 126.10, 202.53, 0.72, -0.70),
    (7, 139.67, 213.67, 0.55, -0.93),
    (8, 151.11, 228.44, 0.41, -1.24),
];

fn undamped() -> TireParams {
    let mut p = TireParams::gl073a();
    p.damping.model = DampingModel::None;
    p
}

fn fam(ms: &[Mode], n: usize, family: Family, direction: Direction) -> Vec<f64> {
    ms.iter()
        .filter(|m| m.n == n && m.family == family && m.direction == direction)
        .map(|m| m.freq_hz)
        .collect()
}

#[test]
fn eq39_reproduces_d71_to_0_01_hz() {
    let p = TireParams::gl073a();
    for &(n, f1, f2, r1, r2) in &D71 {
        let e = eq39(&p, 0.8e6, n);
        // table is rounded to 0.01: allow half a unit plus float noise
        assert!(
            (e.f1_hz - f1).abs() <= 0.005 + 1e-9,
            "n={n} f1 {} vs {f1}",
            e.f1_hz
        );
        assert!(
            (e.f2_hz - f2).abs() <= 0.005 + 1e-9,
            "n={n} f2 {} vs {f2}",
            e.f2_hz
        );
        assert!(
            (e.ratio1 - r1).abs() <= 0.005 + 1e-9,
            "n={n} r1 {}",
            e.ratio1
        );
        assert!(
            (e.ratio2 - r2).abs() <= 0.005 + 1e-9,
            "n={n} r2 {}",
            e.ratio2
        );
    }
}

#[test]
fn inextensible_full_model_equals_eq39() {
    let p = undamped();
    let opts = ModelOptions {
        harmonics: 8,
        frame: Frame::Rotating,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let ms = modes(&p, &OperatingPoint::nominal(&p), &opts);
    for n in 0..=8 {
        let e = eq39(&p, 0.8e6, n);
        let f1 = fam(&ms, n, Family::InPhase, Direction::Standing);
        let f2 = fam(&ms, n, Family::AntiPhase, Direction::Standing);
        assert_eq!(f1.len(), 1, "n={n} family 1: {f1:?}");
        assert_eq!(f2.len(), 1, "n={n} family 2: {f2:?}");
        assert!(
            ((f1[0] - e.f1_hz) / e.f1_hz).abs() < 1e-9,
            "n={n}: {} vs {}",
            f1[0],
            e.f1_hz
        );
        assert!(
            ((f2[0] - e.f2_hz) / e.f2_hz).abs() < 1e-9,
            "n={n}: {} vs {}",
            f2[0],
            e.f2_hz
        );
    }
}

#[test]
fn rotating_60kmh_matches_closed_form_both_frames() {
    let p = undamped();
    let v = 60.0 / 3.6;
    let op = OperatingPoint {
        pressure_pa: 0.8e6,
        speed_mps: v,
    };
    let omega = v / 0.65;
    for frame in [Frame::Rotating, Frame::Fixed] {
        let opts = ModelOptions {
            harmonics: 8,
            frame,
            wheel: WheelBc::Fixed,
            inextensible: true,
        };
        let ms = modes(&p, &op, &opts);
        for n in 1..=8 {
            let e = eq39(&p, 0.8e6, n);
            for (family, f0) in [(Family::InPhase, e.f1_hz), (Family::AntiPhase, e.f2_hz)] {
                let cf = rotating(f0, n, omega);
                let (b, f) = match frame {
                    Frame::Rotating => (cf.rot_backward_hz, cf.rot_forward_hz),
                    Frame::Fixed => (cf.fixed_backward_hz, cf.fixed_forward_hz),
                };
                let fw = fam(&ms, n, family, Direction::Forward);
                let bw = fam(&ms, n, family, Direction::Backward);
                assert_eq!(fw.len(), 1, "{frame:?} n={n} fam={family} fwd {fw:?}");
                assert_eq!(bw.len(), 1, "{frame:?} n={n} fam={family} bwd {bw:?}");
                assert!(
                    ((fw[0] - f) / f).abs() < 1e-6,
                    "{frame:?} n={n} fam={family}: {} vs {f}",
                    fw[0]
                );
                assert!(
                    ((bw[0] - b) / b).abs() < 1e-6,
                    "{frame:?} n={n} fam={family}: {} vs {b}",
                    bw[0]
                );
            }
        }
    }
}

#[test]
fn shipped_gl073a_file_loads_back_equal() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/tires/gl073a.toml");
    let p = TireParams::from_toml_file(&path).expect("data/tires/gl073a.toml must load");
    assert_eq!(p, TireParams::gl073a());
    let again = TireParams::from_toml_str(&p.to_toml_string()).unwrap();
    assert_eq!(again, p);
}

/// MODEL.md §7.4, Table 3 as printed: f_n1 and f_n2 for n = 1..8 at p = 0.3..0.7 MPa.
const D74_PRINTED_F1: [[f64; 8]; 5] = [
    [61.48, 63.76, 68.55, 76.00, 85.22, 95.69, 107.14, 119.42],
    [60.27, 63.83, 70.50, 80.04, 91.26, 103.52, 116.44, 129.79],
    [58.99, 63.88, 72.41, 83.85, 96.80, 110.46, 124.35, 138.16],
    [57.63, 63.93, 74.26, 87.45, 101.86, 116.55, 130.92, 144.54],
    [56.17, 63.96, 76.06, 90.85, 106.47, 121.79, 136.06, 148.86],
];
const D74_PRINTED_F2: [[f64; 8]; 5] = [
    [
        193.82, 209.08, 214.71, 217.75, 220.24, 222.93, 226.22, 230.41,
    ],
    [
        189.37, 203.59, 209.08, 212.31, 215.20, 218.52, 222.71, 228.12,
    ],
    [
        184.83, 197.95, 203.30, 206.74, 210.10, 214.19, 219.53, 226.56,
    ],
    [
        180.19, 192.15, 197.35, 201.03, 204.96, 210.02, 216.84, 225.97,
    ],
    [
        175.45, 186.18, 191.21, 195.18, 199.81, 206.09, 214.82, 226.56,
    ],
];
/// MODEL.md §7.4, sign-flipped variant.
const D74_FLIPPED_F1: [[f64; 8]; 5] = [
    [43.89, 50.81, 58.15, 67.57, 78.27, 89.65, 101.35, 113.10],
    [46.60, 53.99, 62.86, 74.00, 86.24, 98.83, 111.23, 123.06],
    [48.95, 56.82, 67.08, 79.70, 93.23, 106.75, 119.58, 131.33],
    [51.03, 59.39, 70.92, 84.86, 99.51, 113.79, 126.92, 138.55],
    [52.90, 61.76, 74.49, 89.62, 105.26, 120.19, 133.55, 145.08],
];
const D74_FLIPPED_F2: [[f64; 8]; 5] = [
    [
        144.54, 144.80, 145.90, 147.35, 149.47, 152.64, 157.26, 163.77,
    ],
    [
        150.00, 152.40, 154.37, 156.44, 159.26, 163.35, 169.31, 177.62,
    ],
    [
        155.33, 159.69, 162.47, 165.14, 168.64, 173.71, 181.02, 191.12,
    ],
    [
        160.54, 166.71, 170.23, 173.47, 177.66, 183.68, 192.33, 204.11,
    ],
    [
        165.63, 173.47, 177.69, 181.48, 186.33, 193.28, 203.21, 216.54,
    ],
];
const PRESSURES: [f64; 5] = [0.3e6, 0.4e6, 0.5e6, 0.6e6, 0.7e6];

fn flipped() -> TireParams {
    let mut p = TireParams::gl073a();
    for s in ["AA", "BB", "CC", "DD"] {
        let v = p.get_symbol(s).unwrap();
        p.set_symbol(s, -v).unwrap();
    }
    p
}

#[test]
fn pressure_tables_d74_printed_and_flipped_to_0_01_hz() {
    for (p, t1, t2) in [
        (TireParams::gl073a(), &D74_PRINTED_F1, &D74_PRINTED_F2),
        (flipped(), &D74_FLIPPED_F1, &D74_FLIPPED_F2),
    ] {
        for (i, &pr) in PRESSURES.iter().enumerate() {
            for n in 1..=8 {
                let e = eq39(&p, pr, n);
                assert!(
                    (e.f1_hz - t1[i][n - 1]).abs() <= 0.005 + 1e-9,
                    "p={pr} n={n}: {} vs {}",
                    e.f1_hz,
                    t1[i][n - 1]
                );
                assert!(
                    (e.f2_hz - t2[i][n - 1]).abs() <= 0.005 + 1e-9,
                    "p={pr} n={n}: {} vs {}",
                    e.f2_hz,
                    t2[i][n - 1]
                );
            }
        }
    }
    // printed stiffness row of MODEL.md §7.4 at 0.3 MPa
    let k = TireParams::gl073a().sidewall_stiffness(0.3e6);
    assert!((k.k_sr1 - 1.0296e7).abs() < 0.00005e7 + 1.0);
    assert!((k.k_st2 - 9.6250e6).abs() < 0.00005e6 + 1.0);
}

#[test]
fn full_inextensible_model_matches_eq39_at_every_pressure() {
    let mut p = flipped();
    p.damping.model = DampingModel::None;
    let opts = ModelOptions {
        harmonics: 8,
        frame: Frame::Rotating,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    for &pr in &PRESSURES {
        let ms = modes(
            &p,
            &OperatingPoint {
                pressure_pa: pr,
                speed_mps: 0.0,
            },
            &opts,
        );
        for n in 0..=8 {
            let e = eq39(&p, pr, n);
            let f1 = fam(&ms, n, Family::InPhase, Direction::Standing)[0];
            let f2 = fam(&ms, n, Family::AntiPhase, Direction::Standing)[0];
            assert!(
                ((f1 - e.f1_hz) / e.f1_hz).abs() < 1e-9 && ((f2 - e.f2_hz) / e.f2_hz).abs() < 1e-9,
                "p={pr} n={n}"
            );
        }
    }
}

fn max_err_vs_eq39(p: &TireParams, family: Family) -> f64 {
    let opts = ModelOptions {
        harmonics: 8,
        frame: Frame::Rotating,
        wheel: WheelBc::Fixed,
        inextensible: false,
    };
    let ms = modes(p, &OperatingPoint::nominal(p), &opts);
    (1..=8)
        .map(|n| {
            let e = eq39(p, 0.8e6, n);
            let f = fam(&ms, n, family, Direction::Standing);
            assert_eq!(f.len(), 1, "n={n} family {family}: {f:?}");
            let r = if family == Family::InPhase {
                e.f1_hz
            } else {
                e.f2_hz
            };
            ((f[0] - r) / r).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn extensible_model_converges_to_eq39_as_1_over_ea() {
    // MODEL.md §7.2 (2 significant figures): EA -> (family 1, family 2) largest relative error, n = 1..8
    let table = [
        (1e8, 4.4e-3, 1.3e-3),
        (1e10, 4.5e-5, 1.2e-5),
        (1e12, 4.5e-7, 1.2e-7),
    ];
    let mut prev: Option<(f64, f64)> = None;
    for (ea, e1, e2) in table {
        let mut p = undamped();
        p.set_symbol("EA", ea).unwrap();
        p.set_symbol("EsAs", ea).unwrap();
        let (m1, m2) = (
            max_err_vs_eq39(&p, Family::InPhase),
            max_err_vs_eq39(&p, Family::AntiPhase),
        );
        // 2-digit table values: ±3 % covers rounding (half a unit in the 2nd digit is ≤ 1.2 %)
        assert!(
            (m1 / e1 - 1.0).abs() < 0.03,
            "EA={ea}: family 1 error {m1:e} vs {e1:e}"
        );
        assert!(
            (m2 / e2 - 1.0).abs() < 0.05,
            "EA={ea}: family 2 error {m2:e} vs {e2:e}"
        );
        if let Some((p1, _)) = prev {
            // ∝ 1/EA: two decades of EA, two decades of error (within 15 %)
            assert!(
                (p1 / m1 / 100.0 - 1.0).abs() < 0.15,
                "1/EA scaling: {p1:e} -> {m1:e}"
            );
        }
        prev = Some((m1, m2));
    }
}

#[test]
fn chi_convention_is_immaterial_at_large_ea() {
    // MODEL.md §7.2: χ = 0 vs χ = 1 at EA = 1e8 N differ by at most 2.2e-6 (relative)
    let opts = ModelOptions {
        harmonics: 8,
        ..ModelOptions::default()
    };
    let mut p1 = undamped();
    p1.set_symbol("EA", 1e8).unwrap();
    p1.set_symbol("EsAs", 1e8).unwrap();
    let mut p0 = p1.clone();
    p0.set_symbol("chi", 0.0).unwrap();
    let op = OperatingPoint::nominal(&p1);
    let (a, b) = (modes(&p1, &op, &opts), modes(&p0, &op, &opts));
    let mut worst = 0.0f64;
    for (x, y) in a
        .iter()
        .zip(b.iter())
        .filter(|(x, _)| x.family.is_structural())
    {
        assert_eq!((x.n, x.family), (y.n, y.family));
        worst = worst.max(((x.freq_hz - y.freq_hz) / x.freq_hz).abs());
    }
    assert!(worst > 1e-7 && worst < 2.3e-6, "chi difference {worst:e}");
}

#[test]
fn rotating_extensible_ea_1e12_close_to_reduction() {
    // MODEL.md §7.2: at 60 km/h, EA = 1e12 vs the exact reduction: largest difference 4.8e-7
    let mut p = undamped();
    p.set_symbol("EA", 1e12).unwrap();
    p.set_symbol("EsAs", 1e12).unwrap();
    let op = OperatingPoint {
        pressure_pa: 0.8e6,
        speed_mps: 60.0 / 3.6,
    };
    let full = ModelOptions {
        harmonics: 8,
        ..ModelOptions::default()
    };
    let red = ModelOptions {
        inextensible: true,
        ..full
    };
    let a: Vec<Mode> = modes(&p, &op, &full)
        .into_iter()
        .filter(|m| m.family.is_structural() && m.n >= 1)
        .collect();
    let b: Vec<Mode> = modes(&p, &op, &red)
        .into_iter()
        .filter(|m| m.n >= 1)
        .collect();
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(b.iter()) {
        assert_eq!((x.n, x.family, x.direction), (y.n, y.family, y.direction));
        worst = worst.max(((x.freq_hz - y.freq_hz) / y.freq_hz).abs());
    }
    assert!(worst < 6e-7, "{worst:e}");
}

#[test]
fn wheel_free_table_d75() {
    let p = undamped();
    let opts = ModelOptions {
        harmonics: 3,
        frame: Frame::Rotating,
        wheel: WheelBc::Free,
        inextensible: true,
    };
    let fixed = ModelOptions {
        wheel: WheelBc::Fixed,
        ..opts
    };
    let op = OperatingPoint::nominal(&p);
    let ms = modes(&p, &op, &opts);
    let freqs = |n: usize, ms: &[Mode]| -> Vec<f64> {
        ms.iter().filter(|m| m.n == n).map(|m| m.freq_hz).collect()
    };
    // rigid rotation (n = 0) and translation (n = 1) are skipped as zero modes
    for (n, want) in [(0usize, [55.61, 251.43]), (1, [76.28, 181.57])] {
        let f = freqs(n, &ms);
        assert_eq!(f.len(), 2, "n={n}: {f:?}");
        for (a, b) in f.iter().zip(want.iter()) {
            assert!((a - b).abs() <= 0.005 + 1e-9, "n={n}: {a} vs {b}");
        }
    }
    // n >= 2 unchanged
    let mf = modes(&p, &op, &fixed);
    for n in 2..=3 {
        let (a, b) = (freqs(n, &ms), freqs(n, &mf));
        for (x, y) in a.iter().zip(b.iter()) {
            assert!((x - y).abs() < 1e-9 * y);
        }
    }
}

#[test]
fn spinning_tension_only_rings_d76() {
    // EI = k = p = 0, Ω = 20 rad/s, fixed frame: {0, 2nΩ(n²−1)/(n²+1)} exactly
    let mut p = undamped();
    for s in [
        "EI", "EsIs", "k_sr1", "k_sr2", "k_st1", "k_st2", "AA", "BB", "CC", "DD",
    ] {
        p.set_symbol(s, 0.0).unwrap();
    }
    let omega = 20.0;
    let op = OperatingPoint {
        pressure_pa: 0.0,
        speed_mps: omega * 0.65,
    };
    let opts = ModelOptions {
        harmonics: 6,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let ms = modes(&p, &op, &opts);
    for n in 2..=6usize {
        let nf = n as f64;
        let want =
            2.0 * nf * omega * (nf * nf - 1.0) / (nf * nf + 1.0) / (2.0 * std::f64::consts::PI);
        let got: Vec<&Mode> = ms.iter().filter(|m| m.n == n).collect();
        // one forward wave per ring; the backward waves stand in space (0 Hz, skipped)
        assert_eq!(
            got.len(),
            2,
            "n={n}: {:?}",
            got.iter().map(|m| m.freq_hz).collect::<Vec<_>>()
        );
        for m in got {
            assert_eq!(m.direction, Direction::Forward);
            assert!(
                ((m.freq_hz - want) / want).abs() < 1e-9,
                "n={n}: {} vs {want}",
                m.freq_hz
            );
        }
    }
    assert!(ms.iter().all(|m| m.n >= 2), "n = 0, 1 have only zero modes");
}

/// MODEL.md §7.3 (60 km/h, in-extensible, wheel fixed): (n, family, rot bwd, rot fwd, fixed bwd, fixed fwd) [Hz].
const D73: [(usize, Family, f64, f64, f64, f64); 16] = [
    (1, Family::InPhase, 58.69, 50.52, 54.61, 54.61),
    (1, Family::AntiPhase, 174.67, 166.51, 170.59, 170.59),
    (2, Family::InPhase, 67.43, 60.90, 59.27, 69.07),
    (2, Family::AntiPhase, 183.34, 176.81, 175.18, 184.97),
    (3, Family::InPhase, 80.88, 75.98, 68.64, 88.23),
    (3, Family::AntiPhase, 187.58, 182.68, 175.34, 194.93),
    (4, Family::InPhase, 97.08, 93.24, 80.75, 109.56),
    (4, Family::AntiPhase, 191.65, 187.81, 175.33, 204.13),
    (5, Family::InPhase, 113.76, 110.62, 93.36, 131.02),
    (5, Family::AntiPhase, 197.16, 194.02, 176.75, 214.42),
    (6, Family::InPhase, 129.53, 126.88, 105.04, 151.37),
    (6, Family::AntiPhase, 205.18, 202.53, 180.69, 227.01),
    (7, Family::InPhase, 143.48, 141.19, 114.91, 169.76),
    (7, Family::AntiPhase, 216.57, 214.28, 188.00, 242.85),
    (8, Family::InPhase, 155.39, 153.38, 122.75, 186.03),
    (8, Family::AntiPhase, 231.63, 229.62, 198.98, 262.26),
];

#[test]
fn rotation_table_d73_and_exact_splits() {
    let p = undamped();
    let v = 60.0 / 3.6;
    let omega = v / 0.65;
    let op = OperatingPoint {
        pressure_pa: 0.8e6,
        speed_mps: v,
    };
    let rot = modes(
        &p,
        &op,
        &ModelOptions {
            harmonics: 8,
            frame: Frame::Rotating,
            wheel: WheelBc::Fixed,
            inextensible: true,
        },
    );
    let fix = modes(
        &p,
        &op,
        &ModelOptions {
            harmonics: 8,
            frame: Frame::Fixed,
            wheel: WheelBc::Fixed,
            inextensible: true,
        },
    );
    for &(n, family, rb, rf, fb, ff) in &D73 {
        let one = |ms: &[Mode], d: Direction| fam(ms, n, family, d)[0];
        let (grb, grf, gfb, gff) = (
            one(&rot, Direction::Backward),
            one(&rot, Direction::Forward),
            one(&fix, Direction::Backward),
            one(&fix, Direction::Forward),
        );
        for (g, w) in [(grb, rb), (grf, rf), (gfb, fb), (gff, ff)] {
            assert!(
                (g - w).abs() <= 0.005 + 1e-9,
                "n={n} fam={family}: {g} vs table {w}"
            );
        }
        let nf = n as f64;
        let split_rot = 4.0 * nf * omega / (1.0 + nf * nf) / (2.0 * std::f64::consts::PI);
        let split_fix =
            2.0 * nf * omega * (nf * nf - 1.0) / (nf * nf + 1.0) / (2.0 * std::f64::consts::PI);
        assert!(
            ((grb - grf) - split_rot).abs() <= 1e-6 * split_rot,
            "rotating split n={n}"
        );
        if n == 1 {
            assert!(
                (gff - gfb).abs() < 1e-9 * gff,
                "no fixed-frame split at n = 1"
            );
        } else {
            assert!(
                ((gff - gfb) - split_fix).abs() <= 1e-6 * split_fix,
                "fixed split n={n}"
            );
        }
    }
}
