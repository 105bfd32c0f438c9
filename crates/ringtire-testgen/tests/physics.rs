//! The generator's model against the reference numbers of the corrected derivation (MODEL.md §7) and
//! against the physics of each effect.

use ringtire_testgen::ring::{
    CavitySpec, DefectSpec, Effects, FdMode, Grid, HubSpec, ModeKind, assemble, cavity_geometry,
    solve, sound_speed, staggered_weights,
};
use ringtire_testgen::{CaseOptions, Cause, TireSpec, generate};

/// (n, family) → one frequency per doublet, n = 1..8; panics unless every doublet is a pair.
fn ring_table(modes: &[FdMode]) -> Vec<(usize, u8, f64)> {
    let mut out = Vec::new();
    for n in 1..=8 {
        for fam in [1u8, 2] {
            // The lowest two: with a soft EA the extensional modes enter the band.
            let mut f: Vec<f64> = modes
                .iter()
                .filter(|m| m.n == n && m.kind == ModeKind::Ring { family: fam })
                .map(|m| m.freq_hz)
                .collect();
            f.truncate(2);
            assert_eq!(f.len(), 2, "n={n} family {fam}: {f:?}");
            out.push((n, fam, 0.5 * (f[0] + f[1])));
        }
    }
    out
}

fn gl073a_modes(p: f64, ea: f64, eff: &Effects) -> Vec<FdMode> {
    let mut t = TireSpec::gl073a();
    t.belt_ea_n = ea;
    t.side_ea_n = ea;
    solve(&assemble(&t, eff, p, &Grid::default()), 400.0)
}

/// Eq. 39 at 0.8 MPa (MODEL.md §7.1), printed to 0.01 Hz.
const EQ39_08MPA: [[f64; 2]; 8] = [
    [54.61, 170.59],
    [63.98, 180.01],
    [77.82, 184.87],
    [94.06, 189.18],
    [110.60, 194.68],
    [126.10, 202.53],
    [139.67, 213.67],
    [151.11, 228.44],
];
/// Eq. 39 at 0.3 MPa with Table 3 as printed (MODEL.md §7.4).
const EQ39_03MPA: [[f64; 2]; 8] = [
    [61.48, 193.82],
    [63.76, 209.08],
    [68.55, 214.71],
    [76.00, 217.75],
    [85.22, 220.24],
    [95.69, 222.93],
    [107.14, 226.22],
    [119.42, 230.41],
];

/// Staggered stencils: exact on odd polynomials up to their order, and the default (twelfth
/// order) differentiates harmonic 8 on 64 stations to 1e-6 (the symbol 2Σc_k sin((k+½)nh)/h vs n).
#[test]
fn staggered_stencils_are_exact_and_accurate() {
    for order in [2, 4, 6, 8, 12] {
        let c = staggered_weights(order);
        for deg in (1..=order - 1).step_by(2) {
            let d: f64 = c
                .iter()
                .enumerate()
                .map(|(k, ck)| 2.0 * ck * (k as f64 + 0.5).powi(deg as i32))
                .sum();
            let want = if deg == 1 { 1.0 } else { 0.0 };
            assert!((d - want).abs() < 1e-12, "order {order}, degree {deg}: {d}");
        }
    }
    let grid = Grid::default();
    let c = staggered_weights(grid.order);
    let h = 2.0 * std::f64::consts::PI / grid.stations as f64;
    let n = 8.0;
    let sym: f64 = c
        .iter()
        .enumerate()
        .map(|(k, ck)| 2.0 * ck * ((k as f64 + 0.5) * n * h).sin() / h)
        .sum();
    assert!((sym / n - 1.0).abs() < 1e-6, "{}", sym / n - 1.0);
}

/// With EA = E_sA_s = 1e10 N the extensible model is within 5e-5 of Eq. 39 (MODEL.md §7.2: 4.5e-5); the
/// printed table adds ≤ 0.005 Hz of rounding (≤ 9e-5 at 54.61 Hz): tolerance 1.5e-4 at both
/// pressures of MODEL.md §7.1 and MODEL.md §7.4. f_11, f_12 and f_81 are also checked by name.
#[test]
fn large_ea_limit_reproduces_the_closed_form() {
    for (p, table) in [(8e5, EQ39_08MPA), (3e5, EQ39_03MPA)] {
        let got = ring_table(&gl073a_modes(p, 1e10, &Effects::default()));
        for (n, fam, f) in got {
            let want = table[n - 1][fam as usize - 1];
            assert!(
                (f / want - 1.0).abs() < 1.5e-4,
                "p={p}: f_{n}{fam} = {f:.4} Hz, Eq. 39 {want}"
            );
        }
    }
    let got = ring_table(&gl073a_modes(8e5, 1e10, &Effects::default()));
    let f = |n: usize, fam: u8| got.iter().find(|g| g.0 == n && g.1 == fam).unwrap().2;
    assert!((f(1, 1) - 54.61).abs() < 0.01);
    assert!((f(1, 2) - 170.59).abs() < 0.02);
    assert!((f(8, 1) - 151.11).abs() < 0.02);
}

/// The extensibility error falls as 1/EA (MODEL.md §7.2: family 1 largest error 3.7e-2, 4.4e-3, 4.5e-4 at
/// EA = 1e7, 1e8, 1e9 N); each within 20 % (the table's reference is rounded to 0.01 Hz and the
/// family-1 maximum sits at a different n for each EA).
#[test]
fn extensibility_error_scales_as_one_over_ea() {
    for (ea, want) in [(1e7, 3.7e-2), (1e8, 4.4e-3), (1e9, 4.5e-4)] {
        let got = ring_table(&gl073a_modes(8e5, ea, &Effects::default()));
        let worst = got
            .iter()
            .filter(|g| g.1 == 1)
            .map(|g| (g.2 / EQ39_08MPA[g.0 - 1][0] - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(
            (worst / want - 1.0).abs() < 0.2,
            "EA = {ea:e}: largest family-1 error {worst:.3e}, MODEL.md §7.2 {want:.1e}"
        );
    }
}

/// Wheel on zero hub stiffness = a free wheel: MODEL.md §7.5 gives n = 1 at 76.28 and 181.57 Hz and the
/// torsional n = 0 pair at 55.61 and 251.43 Hz (m_w = 100 kg, I_w = 10 kg m², Eq. 39 otherwise;
/// ±0.02 Hz: rounding plus the 5e-5 extensibility). A very stiff hub gives the clamped wheel.
#[test]
fn hub_compliance_spans_clamped_to_free_wheel() {
    let free = Effects {
        hub: Some(HubSpec {
            k_trans_n_per_m: 0.0,
            k_rot_nm_per_rad: 0.0,
        }),
        ..Default::default()
    };
    // The rigid-body modes (0 Hz) are singular: a tiny hub spring keeps K positive definite
    // without moving the elastic modes.
    let almost_free = Effects {
        hub: Some(HubSpec {
            k_trans_n_per_m: 1.0,
            k_rot_nm_per_rad: 1.0,
        }),
        ..free
    };
    let modes = gl073a_modes(8e5, 1e10, &almost_free);
    let near = |f: f64| modes.iter().any(|m| (m.freq_hz - f).abs() < 0.02);
    for f in [76.28, 181.57, 55.61, 251.43] {
        assert!(
            near(f),
            "no mode at {f} Hz: {:?}",
            modes.iter().map(|m| m.freq_hz).take(12).collect::<Vec<_>>()
        );
    }
    let stiff = Effects {
        hub: Some(HubSpec {
            k_trans_n_per_m: 1e13,
            k_rot_nm_per_rad: 1e13,
        }),
        ..Default::default()
    };
    let a = ring_table(&gl073a_modes(8e5, 1e10, &stiff));
    let b = ring_table(&gl073a_modes(8e5, 1e10, &Effects::default()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x.2 / y.2 - 1.0).abs() < 1e-6, "{x:?} vs {y:?}");
    }
}

/// Uncoupled cavity (coupled width 0): the acoustic modes of the duct are c·n/(2πR_c) (to 1e-5:
/// the twelfth-order stencil on 64 stations); coupled, the structural modes move and the cavity
/// modes stay near the duct's (within 5 %).
#[test]
fn cavity_modes_sit_at_the_duct_resonances() {
    let tire = TireSpec::gl073a();
    let (rc, _) = cavity_geometry(&tire);
    let cav = CavitySpec {
        temperature_k: 293.15,
        coupled_width_m: 0.0,
    };
    let c = sound_speed(&cav);
    let eff = Effects {
        cavity: Some(cav),
        ..Default::default()
    };
    let modes = gl073a_modes(8e5, 1e10, &eff);
    for n in 1..=2 {
        let want = c * n as f64 / (2.0 * std::f64::consts::PI * rc);
        let got: Vec<&FdMode> = modes
            .iter()
            .filter(|m| m.kind == ModeKind::Cavity && m.n == n)
            .collect();
        assert_eq!(got.len(), 2, "cavity n={n}");
        for m in got {
            assert!(
                (m.freq_hz / want - 1.0).abs() < 1e-5,
                "{} vs {want}",
                m.freq_hz
            );
        }
    }
    let coupled = Effects {
        cavity: Some(CavitySpec {
            coupled_width_m: tire.belt_width_m,
            ..cav
        }),
        ..Default::default()
    };
    let modes_c = gl073a_modes(8e5, 1e10, &coupled);
    let want = c / (2.0 * std::f64::consts::PI * rc);
    assert!(
        modes_c.iter().any(|m| m.kind == ModeKind::Cavity
            && m.n == 1
            && (m.freq_hz / want - 1.0).abs() < 0.05)
    );
    let a = ring_table(&modes_c);
    let b = ring_table(&gl073a_modes(8e5, 1e10, &Effects::default()));
    let moved = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.2 / y.2 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        moved > 1e-3,
        "coupled cavity moved the ring modes by only {moved:.2e}"
    );
}

/// A local defect splits the doublets (the cos and sin modes see different mass), an
/// axisymmetric one does not.
#[test]
fn local_defect_splits_doublets() {
    let belt_mass = 2.0 * std::f64::consts::PI * 0.65 * 19.64;
    let split = |half_width: f64| {
        let eff = Effects {
            defect: Some(DefectSpec {
                angle_rad: 0.3,
                half_width_rad: half_width,
                extra_mass_kg: 0.03 * belt_mass,
                ei_factor: 1.0,
            }),
            ..Default::default()
        };
        let modes = gl073a_modes(8e5, 1e10, &eff);
        let f: Vec<f64> = modes
            .iter()
            .filter(|m| m.n == 2 && m.kind == ModeKind::Ring { family: 1 })
            .map(|m| m.freq_hz)
            .collect();
        assert_eq!(f.len(), 2);
        (f[1] - f[0]).abs() / f[0]
    };
    assert!(split(0.1) > 1e-3, "local: {}", split(0.1));
    assert!(
        split(std::f64::consts::PI) < 1e-9,
        "uniform: {}",
        split(std::f64::consts::PI)
    );
}

/// Pre-tension and the power law vanish at their neutral values (η = 0, γ = 1 is Eq. 47), and
/// the sidewall pre-tension stiffens: every ring frequency rises.
#[test]
fn pressure_effects_are_neutral_at_their_neutral_values() {
    let base = ring_table(&gl073a_modes(5e5, 1e10, &Effects::default()));
    for eff in [
        Effects {
            sidewall_tension_ratio: Some(0.0),
            ..Default::default()
        },
        Effects {
            stiffness_exponents: Some([1.0; 4]),
            ..Default::default()
        },
    ] {
        let got = ring_table(&gl073a_modes(5e5, 1e10, &eff));
        for (x, y) in got.iter().zip(&base) {
            assert!((x.2 / y.2 - 1.0).abs() < 1e-12);
        }
    }
    let tensioned = ring_table(&gl073a_modes(
        5e5,
        1e10,
        &Effects {
            sidewall_tension_ratio: Some(0.5),
            ..Default::default()
        },
    ));
    for (x, y) in tensioned.iter().zip(&base) {
        assert!(x.2 > y.2, "{x:?} vs {y:?}");
    }
}

/// Cases: the drawn detectability is reached (within 10 %, or the noise was lowered to its
/// 0.1 % floor), noise within 0.1-1 %, 4-6 pressures in 0.3-0.9 MPa, about 10 % of the rows
/// missing, extras unlabelled.
#[test]
fn cases_have_the_documented_magnitude_and_habits() {
    for cause in Cause::EFFECTS {
        let case = generate(7, cause, &CaseOptions::default());
        assert!(
            (0.001..=0.01).contains(&case.noise),
            "{cause:?} noise {}",
            case.noise
        );
        assert!(
            (0.9..=2.2).contains(&case.detectability) || case.noise == 0.001,
            "{cause:?}: t = {}",
            case.detectability
        );
        assert!((4..=6).contains(&case.pressures_pa.len()));
        assert!(case.pressures_pa.iter().all(|p| (3e5..=9e5).contains(p)));
        let structural = case.rows.iter().filter(|r| r.family.is_some()).count();
        // 16-32 rows per pressure before 10 % are dropped.
        assert!(
            structural >= 12 * case.pressures_pa.len(),
            "{cause:?}: {structural} rows"
        );
        assert!(
            case.rows
                .iter()
                .all(|r| r.family.is_some() || r.n.is_none() || case.habits.extras_with_n)
        );
    }
}
