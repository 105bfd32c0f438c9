//! Each extension moves the modes the way its physics says.

use ringtire::Family;
use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{Mode, modes};
use ringtire::params::{DampingModel, OperatingPoint, TireParams};
use std::f64::consts::PI;

fn undamped() -> TireParams {
    let mut p = TireParams::gl073a();
    p.damping.model = DampingModel::None;
    p
}

fn opts(n: usize) -> ModelOptions {
    ModelOptions {
        harmonics: n,
        frame: Frame::Rotating,
        wheel: WheelBc::Fixed,
        inextensible: true,
    }
}

fn of(ms: &[Mode], n: usize, family: Family) -> Vec<f64> {
    ms.iter()
        .filter(|m| m.n == n && m.family == family)
        .map(|m| m.freq_hz)
        .collect()
}

#[test]
fn cavity_adds_one_mode_per_n_near_nc_over_2pi_r_and_is_pressure_independent() {
    let mut p = undamped();
    p.set_symbol("cav_k", 2e4).unwrap();
    let c = p.extensions.cavity.clone().unwrap();
    let op = OperatingPoint::nominal(&p);
    let ms = modes(&p, &op, &opts(4));
    let ms_low = modes(
        &p,
        &OperatingPoint {
            pressure_pa: 0.3e6,
            speed_mps: 0.0,
        },
        &opts(4),
    );
    for n in 1..=4 {
        let cav: Vec<&Mode> = ms
            .iter()
            .filter(|m| m.n == n && m.label.contains("cavity"))
            .collect();
        assert_eq!(cav.len(), 1, "n={n}");
        let f_ac = n as f64 * c.speed_of_sound_mps / (2.0 * PI * c.radius_m);
        // the coupling spring adds cav_k/cav_m to the acoustic ω²: ≤ 2 % here
        assert!(
            (cav[0].freq_hz / f_ac - 1.0).abs() < 0.02,
            "n={n}: {} vs {f_ac}",
            cav[0].freq_hz
        );
        let low = ms_low
            .iter()
            .find(|m| m.n == n && m.label.contains("cavity"))
            .unwrap();
        assert!(
            (low.freq_hz / cav[0].freq_hz - 1.0).abs() < 0.01,
            "cavity mode almost pressure independent"
        );
        assert_eq!(cav[0].family, Family::Other);
    }
    assert!(
        ms.iter().all(|m| m.n != 0 || !m.label.contains("cavity")),
        "no cavity mode at n = 0"
    );
}

#[test]
fn cavity_repels_structural_mode_of_same_n() {
    // tune the n = 2 acoustic line onto f_21 = 63.98 Hz: an avoided crossing must appear
    let base = undamped();
    let f21 = of(
        &modes(&base, &OperatingPoint::nominal(&base), &opts(2)),
        2,
        Family::InPhase,
    )[0];
    let r_cav = 0.455;
    let gap = |k: f64| -> f64 {
        let mut p = base.clone();
        p.set_symbol("cav_R", r_cav).unwrap();
        p.set_symbol("cav_m", 1.0).unwrap();
        p.set_symbol("cav_k", k).unwrap();
        // acoustic ω² = (2c/R)² + k/m placed on f21
        let w = 2.0 * PI * f21;
        p.set_symbol("cav_c", ((w * w - k / 1.0).sqrt()) * r_cav / 2.0)
            .unwrap();
        let ms = modes(&p, &OperatingPoint::nominal(&p), &opts(2));
        let mut near: Vec<f64> = ms
            .iter()
            .filter(|m| m.n == 2 && (m.freq_hz - f21).abs() < 10.0)
            .map(|m| m.freq_hz)
            .collect();
        near.sort_by(f64::total_cmp);
        assert_eq!(near.len(), 2, "{near:?}");
        assert!(
            near[0] < f21 && near[1] > f21,
            "modes pushed apart around {f21}: {near:?}"
        );
        near[1] - near[0]
    };
    let (g1, g4) = (gap(1e4), gap(4e4));
    assert!(g1 > 0.1, "avoided-crossing gap {g1}");
    // gap ∝ coupling stiffness at coincidence (first order): ×4 coupling, ×4 gap within 20 %
    assert!((g4 / g1 / 4.0 - 1.0).abs() < 0.2, "{g1} -> {g4}");
}

#[test]
fn nonuniformity_splits_doublets() {
    let base = undamped();
    let op = OperatingPoint::nominal(&base);
    let ms0 = modes(&base, &op, &opts(6));
    let mut p = base.clone();
    p.set_symbol("nu_m", 0.5).unwrap();
    p.set_symbol("nu_angle", 0.7).unwrap();
    let ms = modes(&p, &op, &opts(6));
    let mut pk = base.clone();
    pk.set_symbol("nu_k", 2e5).unwrap();
    let msk = modes(&pk, &op, &opts(6));
    // n = 1 of the in-extensible rings is a rigid translation: a point mass is seen isotropically
    // (|u(θ0)|² = c² + s²), so only the mass of the doublet changes, not its degeneracy.
    let f1 = of(&ms, 1, Family::InPhase);
    assert_eq!(f1.len(), 1);
    assert!(f1[0] < of(&ms0, 1, Family::InPhase)[0]);
    for n in 2..=6 {
        for fam in [Family::InPhase, Family::AntiPhase] {
            let f0 = of(&ms0, n, fam);
            assert_eq!(f0.len(), 1, "uniform tyre: one standing doublet");
            let f = of(&ms, n, fam);
            assert_eq!(f.len(), 2, "n={n} fam={fam}: split doublet {f:?}");
            assert!(f[1] - f[0] > 1e-4 * f0[0], "split n={n} fam={fam}: {f:?}");
            // added mass can only lower frequencies (Rayleigh), added stiffness only raise them
            assert!(
                f.iter().all(|&x| x <= f0[0] * (1.0 + 1e-12)),
                "{f:?} vs {f0:?}"
            );
            let fk = of(&msk, n, fam);
            assert_eq!(fk.len(), 2);
            assert!(fk.iter().all(|&x| x >= f0[0] * (1.0 - 1e-12)));
            // a radial point spring leaves the doublet member with a radial node there unchanged
            assert!(
                (fk[0] / f0[0] - 1.0).abs() < 1e-9,
                "n={n}: {fk:?} vs {f0:?}"
            );
        }
    }
}

#[test]
fn hub_compliance_changes_only_n0_and_n1() {
    let base = undamped();
    let op = OperatingPoint::nominal(&base);
    let fixed = modes(&base, &op, &opts(5));
    let mut soft = base.clone();
    soft.set_symbol("k_hub", 2e6).unwrap();
    soft.set_symbol("k_hub_rot", 2e5).unwrap();
    let ms = modes(&soft, &op, &opts(5));
    for n in 2..=5 {
        let (a, b): (Vec<f64>, Vec<f64>) = (
            fixed
                .iter()
                .filter(|m| m.n == n)
                .map(|m| m.freq_hz)
                .collect(),
            ms.iter().filter(|m| m.n == n).map(|m| m.freq_hz).collect(),
        );
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b.iter()) {
            assert!((x - y).abs() < 1e-10 * x, "n={n} changed: {x} -> {y}");
        }
    }
    for n in 0..=1 {
        // relaxing the hub lowers the lowest ring mode (Rayleigh) and adds one wheel DOF set
        let a = fixed
            .iter()
            .filter(|m| m.n == n)
            .map(|m| m.freq_hz)
            .fold(f64::INFINITY, f64::min);
        let b = ms
            .iter()
            .filter(|m| m.n == n)
            .map(|m| m.freq_hz)
            .fold(f64::INFINITY, f64::min);
        assert!(b < a * (1.0 - 1e-3), "n={n}: {a} -> {b}");
        assert_eq!(
            ms.iter().filter(|m| m.n == n).count(),
            fixed.iter().filter(|m| m.n == n).count() + 1
        );
    }
    // stiff hub recovers the fixed wheel
    let mut stiff = base.clone();
    stiff.set_symbol("k_hub", 1e12).unwrap();
    let st = modes(&stiff, &op, &opts(1));
    for n in 0..=1 {
        for fam in [Family::InPhase, Family::AntiPhase] {
            let a = of(&fixed, n, fam)[0];
            let b = of(&st, n, fam)[0];
            assert!((b / a - 1.0).abs() < 1e-4, "n={n} fam={fam}: {a} vs {b}");
        }
    }
}

/// Frequency change between 0.3 and 0.8 MPa of (n, family).
fn trend(p: &TireParams, n: usize, fam: Family) -> f64 {
    let lo = of(
        &modes(
            p,
            &OperatingPoint {
                pressure_pa: 0.3e6,
                speed_mps: 0.0,
            },
            &opts(n),
        ),
        n,
        fam,
    )[0];
    let hi = of(
        &modes(
            p,
            &OperatingPoint {
                pressure_pa: 0.8e6,
                speed_mps: 0.0,
            },
            &opts(n),
        ),
        n,
        fam,
    )[0];
    hi - lo
}

#[test]
fn sidewall_pretension_steepens_the_pressure_trend() {
    let base = undamped();
    let mut p = base.clone();
    p.set_symbol("eta_s", 0.5).unwrap();
    for n in 2..=6 {
        for fam in [Family::InPhase, Family::AntiPhase] {
            let (t0, t1) = (trend(&base, n, fam), trend(&p, n, fam));
            assert!(t1 > t0 + 0.05, "n={n} fam={fam}: {t0} -> {t1}");
        }
    }
    // at zero pressure the pre-tension vanishes (T_s ∝ p)
    let z = OperatingPoint {
        pressure_pa: 0.0,
        speed_mps: 0.0,
    };
    let (a, b) = (modes(&base, &z, &opts(4)), modes(&p, &z, &opts(4)));
    for (x, y) in a.iter().zip(b.iter()) {
        assert!((x.freq_hz - y.freq_hz).abs() < 1e-9 * x.freq_hz);
    }
}

#[test]
fn quadratic_pressure_law_changes_trend_but_not_p0() {
    let base = undamped();
    let mut p = base.clone();
    for s in ["AA2", "BB2", "CC2", "DD2"] {
        p.set_symbol(s, 1e-5).unwrap(); // +2.5e6 N/m² at |p − p0| = 0.5 MPa
    }
    let op0 = OperatingPoint::nominal(&base);
    let (a, b) = (modes(&base, &op0, &opts(6)), modes(&p, &op0, &opts(6)));
    for (x, y) in a.iter().zip(b.iter()) {
        assert_eq!(x.freq_hz, y.freq_hz, "identical at p0");
    }
    for n in 1..=6 {
        // stiffer at 0.3 MPa ⇒ smaller rise from 0.3 to 0.8 MPa
        assert!(
            trend(&p, n, Family::InPhase) < trend(&base, n, Family::InPhase) - 0.05,
            "n={n}"
        );
    }
}

/// Eigenvalues ω² of K φ = ω² M φ for a diagonal mass matrix (the blocks' masses are lumped).
fn omega_squared(m: &nalgebra::DMatrix<f64>, k: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let d = m.nrows();
    let a = nalgebra::DMatrix::from_fn(d, d, |i, j| k[(i, j)] / (m[(i, i)] * m[(j, j)]).sqrt());
    let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    w2
}

/// The gas form (`cav_gas` = 1) is the air of the torus as an adiabatic 1-D duct, written here a
/// second way: the air's own circumferential displacement ξ = X·sin nθ (no belt-radial
/// equivalent, no rescaled coordinate), density ρ = p_abs/(R_air·T), bulk modulus B = γ·p_abs,
/// section A at mean radius R_c, of which the width w of belt moves the wall, so per radian
/// ½ρA R_c ξ̇² and ½B/(A R_c)·(A ξ' + w R u_r)², integrated over the circumference. Added to the
/// core's structure without cavity, it must give the core's eigenvalues at every pressure: the
/// p_abs scaling of mass and coupling, c = √(B/ρ), and the coordinate change of `Cavity::terms`.
#[test]
fn gas_cavity_is_the_adiabatic_duct() {
    use ringtire::harmonic::{DofKind, Trig, assemble};
    let (gamma, r_air, temp_k) = (1.4f64, 287.05, 300.0);
    let (r_c, area, width) = (0.452, 0.35 * 0.396, 0.3);
    let p_atm = ringtire::extensions::ATMOSPHERIC_PRESSURE_PA;
    let base = undamped();
    let r = base.geometry.belt_radius_m;
    let p0 = base.pressure_law.reference_pressure_pa;
    let c = (gamma * r_air * temp_k).sqrt();
    let mut gas = base.clone();
    for (s, v) in [
        ("cav_gas", 1.0),
        ("cav_c", c),
        ("cav_R", r_c),
        ("cav_m", 0.7), // scales the acoustic coordinate only
        (
            "cav_k",
            gamma * (p0 + p_atm) * width * width * r / (area * r_c),
        ),
    ] {
        gas.set_symbol(s, v).unwrap();
    }
    let ext = ModelOptions {
        inextensible: false,
        ..opts(4)
    };
    for p in [0.3e6, 0.8e6, 1.1e6] {
        let op = OperatingPoint {
            pressure_pa: p,
            speed_mps: 0.0,
        };
        let (rho, bulk) = ((p + p_atm) / (r_air * temp_k), gamma * (p + p_atm));
        for n in 1..=4 {
            let nf = n as f64;
            let s = assemble(&base, &op, &ext, n);
            let d = s.m.nrows();
            let mut m = nalgebra::DMatrix::zeros(d + 2, d + 2);
            let mut k = nalgebra::DMatrix::zeros(d + 2, d + 2);
            m.view_mut((0, 0), (d, d)).copy_from(&s.m);
            k.view_mut((0, 0), (d, d)).copy_from(&s.k);
            for (x, trig) in [(d, Trig::Cos), (d + 1, Trig::Sin)] {
                let u = s
                    .dofs
                    .iter()
                    .position(|f| f.kind == DofKind::BeltR && f.trig == trig)
                    .unwrap();
                m[(x, x)] = PI * rho * area * r_c;
                k[(x, x)] = PI * bulk * area * nf * nf / r_c;
                k[(x, u)] = PI * bulk * nf * width * r / r_c;
                k[(u, x)] = k[(x, u)];
                k[(u, u)] += PI * bulk * width * width * r * r / (area * r_c);
            }
            let duct = omega_squared(&m, &k);
            let g = assemble(&gas, &op, &ext, n);
            let core = omega_squared(&g.m, &g.k);
            assert_eq!(duct.len(), core.len());
            // same matrices up to a congruence: a symmetric eigensolver's error is ~ε·‖A‖ per
            // eigenvalue (‖A‖ = the largest, an extensional mode ~1e6 times the lowest), so
            // 1e-12 of the largest plus 1e-9 relative for the rounding of the two assemblies
            let scale = duct.last().copied().unwrap();
            for (a, b) in duct.iter().zip(&core) {
                assert!(
                    (a - b).abs() < 1e-9 * a.abs() + 1e-12 * scale,
                    "p={p} n={n}: {a} vs {b}"
                );
            }
        }
    }
}

/// Without coupling, the gas form's cavity mode sits at n·c/(2πR_c) exactly, at every pressure
/// (an ideal gas's speed of sound does not depend on it), and it is labelled a cavity mode.
#[test]
fn gas_cavity_uncoupled_mode_at_nc_over_2pi_rc_at_every_pressure() {
    let mut p = undamped();
    for (s, v) in [("cav_gas", 1.0), ("cav_k", 0.0), ("cav_c", 343.0)] {
        p.set_symbol(s, v).unwrap();
    }
    let r_c = p.extensions.cavity.as_ref().unwrap().radius_m;
    for pressure in [0.2e6, 0.8e6, 1.2e6] {
        let op = OperatingPoint {
            pressure_pa: pressure,
            speed_mps: 0.0,
        };
        let ms = modes(&p, &op, &opts(4));
        for n in 1..=4 {
            let cav: Vec<f64> = ms
                .iter()
                .filter(|m| m.n == n && m.label.contains("cavity"))
                .map(|m| m.freq_hz)
                .collect();
            let f = n as f64 * 343.0 / (2.0 * PI * r_c);
            assert_eq!(cav.len(), 1, "n={n}");
            // uncoupled: the eigenvalue solver's rounding only
            assert!((cav[0] / f - 1.0).abs() < 1e-9, "{} vs {f}", cav[0]);
        }
    }
}
