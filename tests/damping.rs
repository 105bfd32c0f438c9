//! Modal damping: every undamped Ω = 0 mode of every harmonic block gets exactly the ratio ζ of
//! the parameter file. C = MΦ diag(2ζω)ΦᵀM is diagonal in the undamped modes with entries 2ζω,
//! so each damped pole is ω(−ζ ± i√(1−ζ²)): a truth of the construction, checked here with
//! undamped modes from a different eigen-solver than the one that builds C.

use nalgebra::DMatrix;
use ringtire::harmonic::{ModelOptions, WheelBc, assemble};
use ringtire::{OperatingPoint, TireParams, modes};
use std::path::Path;

fn shipped(name: &str) -> TireParams {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/tires")
        .join(name);
    TireParams::from_toml_file(&p).unwrap()
}

/// Both shipped tires, at four pressures inside each tire's valid range.
const CASES: [(&str, [f64; 4]); 2] = [
    ("gl073a.toml", [0.2e6, 0.5e6, 0.8e6, 1.2e6]),
    ("example_truck_315.toml", [0.3e6, 0.6e6, 0.85e6, 1.4e6]),
];

/// Undamped modes (ω², Φ with ΦᵀMΦ = I) of (K, M) by nalgebra's implicit-QR `SymmetricEigen`,
/// each ω² recomputed as the Rayleigh quotient of its own column (the solver's eigenvalue order
/// need not match its columns) and the column's residual checked (it reaches 2e-10‖A‖ on these
/// blocks, so 1e-9).
fn undamped_modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let l = m.clone().cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let e = nalgebra::SymmetricEigen::new(a.clone());
    let anorm = a.amax();
    let mut lams = Vec::new();
    for j in 0..a.nrows() {
        let u = e.eigenvectors.column(j);
        let au = &a * u;
        let lam = u.dot(&au);
        assert!(
            (&au - u * lam).norm() < 1e-9 * anorm,
            "residual of column {j}: {} of {anorm} lam {lam}",
            (&au - u * lam).norm()
        );
        lams.push(lam);
    }
    (lams, li.transpose() * e.eigenvectors)
}

/// Every block n = 0..16 of both tires, wheel fixed and free: φᵢᵀCφᵢ / (2ωᵢ) = ζ to 1e-9
/// relative and φᵢᵀCφⱼ = 0 (i ≠ j) to 1e-9 of 2ζ√(ωᵢωⱼ). Round-off of the two eigen-solvers is
/// ~1e-13 here (ω² spans 1e3..1e11: ε‖A‖/ω²_min ≈ 1e-12); a mode given another mode's damping,
/// the failure this guards against, is off by the frequency ratio of two modes (≥ 1 %). Rigid-body
/// modes (ω² ≤ 1e-9 of the largest, wheel free) must get no damping: below 1e-5 of the lowest
/// flexible mode's 2ζω (the reference solver's zero-eigenvalue vector has a residual of up to
/// 1e-9‖A‖ and so carries a little of the stiff modes; measured up to 1e-6; a damped rigid mode
/// would be at ~1).
#[test]
fn damping_matrix_is_diagonal_with_2_zeta_omega_in_the_undamped_modes() {
    for (file, pressures) in CASES {
        let p = shipped(file);
        let zeta = p.damping.zeta;
        assert!(zeta > 0.0);
        for pressure_pa in pressures {
            for wheel in [WheelBc::Fixed, WheelBc::Free] {
                let opts = ModelOptions {
                    harmonics: 16,
                    wheel,
                    ..ModelOptions::default()
                };
                let op = OperatingPoint {
                    pressure_pa,
                    speed_mps: 0.0,
                };
                for n in 0..=16 {
                    let b = assemble(&p, &op, &opts, n);
                    let (lams, phi) = undamped_modes(&b.m, &b.k);
                    let lmax = lams.iter().fold(0.0f64, |a, &v| a.max(v));
                    let ct = phi.transpose() * &b.c * &phi;
                    let w: Vec<f64> = lams.iter().map(|l| l.max(0.0).sqrt()).collect();
                    // damping coefficient 2ζω of the lowest flexible mode
                    let c_low = 2.0
                        * zeta
                        * w.iter()
                            .copied()
                            .filter(|&v| v * v > 1e-9 * lmax)
                            .fold(f64::INFINITY, f64::min);
                    for i in 0..lams.len() {
                        let what = format!("{file} p = {pressure_pa} {wheel:?} n = {n} mode {i}");
                        if lams[i] <= 1e-9 * lmax {
                            assert!(
                                ct[(i, i)].abs() < 1e-5 * c_low,
                                "{what}: rigid mode damped {}",
                                ct[(i, i)] / c_low
                            );
                            continue;
                        }
                        let ratio = ct[(i, i)] / (2.0 * w[i]);
                        assert!((ratio / zeta - 1.0).abs() < 1e-9, "{what}: ζ = {ratio}");
                        for j in 0..lams.len() {
                            if j != i && lams[j] > 1e-9 * lmax {
                                let scale = 2.0 * zeta * (w[i] * w[j]).sqrt();
                                assert!(ct[(i, j)].abs() < 1e-9 * scale, "{what}: couples {j}");
                            }
                        }
                    }
                }
            }
        }
    }
}

/// What `ringtire modes` prints: the damped modes of the wheel-fixed model carry ζ to 1e-9
/// relative (the complex eigen-solve adds ~1e-12, measured 5e-12 at worst).
#[test]
fn damped_modes_of_the_fixed_wheel_model_carry_the_file_ratio() {
    for (file, pressures) in CASES {
        let p = shipped(file);
        let zeta = p.damping.zeta;
        for pressure_pa in pressures {
            let opts = ModelOptions {
                harmonics: 16,
                ..ModelOptions::default()
            };
            let op = OperatingPoint {
                pressure_pa,
                speed_mps: 0.0,
            };
            let ms = modes(&p, &op, &opts);
            assert_eq!(ms.len(), 17 * 4, "{file}");
            for m in &ms {
                assert!(
                    (m.damping_ratio / zeta - 1.0).abs() < 1e-9,
                    "{file} p = {pressure_pa} n = {} {} at {} Hz: ζ = {}",
                    m.n,
                    m.label,
                    m.freq_hz,
                    m.damping_ratio
                );
            }
        }
    }
}
