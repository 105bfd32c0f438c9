//! FRF and damping models.

use nalgebra::DMatrix;
use num_complex::Complex;
use ringtire::Family;
use ringtire::frf::{Excitation, FrfKind, FrfModel, ResponsePoint};
use ringtire::harmonic::{
    DofKind, Frame, ModelOptions, WheelBc, assemble, belt_load_vector, output_row,
};
use ringtire::modal::modes;
use ringtire::params::{DampingModel, OperatingPoint, TireParams};
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// Reference: Σ_n row·(K − ω²M + iω(G + C))⁻¹·Q by direct complex solves.
fn direct(
    p: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    load: &Excitation,
    out: &ResponsePoint,
    f: f64,
) -> C64 {
    let w = 2.0 * PI * f;
    let mut h = C64::new(0.0, 0.0);
    for n in 0..=opts.harmonics {
        let b = assemble(p, op, opts, n);
        let q = belt_load_vector(
            &b,
            load.radial,
            load.tangential,
            load.angle_rad,
            load.half_width_rad,
        );
        let r = output_row(&b, out.kind, out.angle_rad);
        let dim = b.m.nrows();
        let a = DMatrix::<C64>::from_fn(dim, dim, |i, j| {
            C64::new(
                b.k[(i, j)] - w * w * b.m[(i, j)],
                w * (b.g[(i, j)] + b.c[(i, j)]),
            )
        });
        let x = a.lu().solve(&q.map(|v| C64::new(v, 0.0))).unwrap();
        h += r.iter().zip(x.iter()).map(|(r, x)| *x * *r).sum::<C64>();
    }
    h
}

const LOAD: Excitation = Excitation {
    radial: 1.0,
    tangential: 0.0,
    angle_rad: -PI / 2.0,
    half_width_rad: 0.1,
};

#[test]
fn modal_frf_equals_direct_solution() {
    let p = TireParams::gl073a(); // modal damping 2 %
    let outs = [
        ResponsePoint {
            kind: DofKind::BeltR,
            angle_rad: -PI / 2.0,
        },
        ResponsePoint {
            kind: DofKind::BeltT,
            angle_rad: 0.3,
        },
        ResponsePoint {
            kind: DofKind::SideR,
            angle_rad: 2.0,
        },
    ];
    for (speed, frame) in [
        (0.0, Frame::Rotating),
        (60.0 / 3.6, Frame::Fixed),
        (60.0 / 3.6, Frame::Rotating),
    ] {
        let op = OperatingPoint {
            pressure_pa: 0.8e6,
            speed_mps: speed,
        };
        let opts = ModelOptions {
            harmonics: 8,
            frame,
            wheel: WheelBc::Fixed,
            inextensible: false,
        };
        let model = FrfModel::new(&p, &op, &opts, &LOAD, &outs).unwrap();
        let freqs = [5.0, 57.3, 100.0, 171.0, 250.0];
        let h = model.eval(&freqs, FrfKind::Receptance);
        for (c, o) in outs.iter().enumerate() {
            for (l, &f) in freqs.iter().enumerate() {
                let want = direct(&p, &op, &opts, &LOAD, o, f);
                assert!(
                    (h[c][l] - want).norm() <= 1e-7 * want.norm(),
                    "{frame:?} v={speed} ch{c} f={f}: {} vs {want}",
                    h[c][l]
                );
            }
        }
    }
}

#[test]
fn frf_kinds_static_limit_and_reciprocity() {
    let p = TireParams::gl073a();
    let op = OperatingPoint::nominal(&p);
    let opts = ModelOptions {
        harmonics: 10,
        ..ModelOptions::default()
    };
    let a = ResponsePoint {
        kind: DofKind::BeltR,
        angle_rad: 0.4,
    };
    let model = FrfModel::new(
        &p,
        &op,
        &opts,
        &Excitation {
            angle_rad: 1.3,
            ..LOAD
        },
        &[a],
    )
    .unwrap();
    let f = [80.0];
    let (r, m, acc) = (
        model.eval(&f, FrfKind::Receptance)[0][0],
        model.eval(&f, FrfKind::Mobility)[0][0],
        model.eval(&f, FrfKind::Accelerance)[0][0],
    );
    let iw = C64::new(0.0, 2.0 * PI * 80.0);
    assert!(
        (m - r * iw).norm() < 1e-12 * m.norm() && (acc - r * iw * iw).norm() < 1e-12 * acc.norm()
    );
    // reciprocity at Ω = 0 (symmetric M, C, K): swap load and response points
    let model2 = FrfModel::new(
        &p,
        &op,
        &opts,
        &Excitation {
            angle_rad: 0.4,
            ..LOAD
        },
        &[ResponsePoint {
            angle_rad: 1.3,
            ..a
        }],
    )
    .unwrap();
    let r2 = model2.eval(&f, FrfKind::Receptance)[0][0];
    assert!((r - r2).norm() < 1e-9 * r.norm(), "{r} vs {r2}");
    // static limit: real, positive for a co-located radial point load, equals Σ row·K⁻¹·Q
    let colo = FrfModel::new(
        &p,
        &op,
        &opts,
        &Excitation {
            angle_rad: 0.4,
            ..LOAD
        },
        &[a],
    )
    .unwrap();
    let h0 = colo.eval(&[0.0], FrfKind::Receptance)[0][0];
    let mut stat = 0.0;
    for n in 0..=10 {
        let b = assemble(&p, &op, &opts, n);
        let q = belt_load_vector(&b, 1.0, 0.0, 0.4, 0.1);
        let x = b.k.clone().lu().solve(&q).unwrap();
        stat += output_row(&b, DofKind::BeltR, 0.4).dot(&x);
    }
    assert!(
        stat > 0.0 && (h0.re - stat).abs() < 1e-8 * stat && h0.im.abs() < 1e-8 * stat,
        "{h0} vs {stat}"
    );
}

#[test]
fn frf_peaks_at_the_modes() {
    let mut p = TireParams::gl073a();
    p.set_symbol("zeta", 0.005).unwrap();
    let op = OperatingPoint::nominal(&p);
    let opts = ModelOptions {
        harmonics: 6,
        inextensible: true,
        ..ModelOptions::default()
    };
    // point at n = 3 antinode: response of the radial belt at the load point
    let model = FrfModel::new(
        &p,
        &op,
        &opts,
        &Excitation {
            half_width_rad: 0.0,
            angle_rad: 0.0,
            ..LOAD
        },
        &[ResponsePoint {
            kind: DofKind::BeltR,
            angle_rad: 0.0,
        }],
    )
    .unwrap();
    let f3 = modes(&p, &op, &opts)
        .into_iter()
        .find(|m| m.n == 3 && m.family == Family::InPhase)
        .unwrap()
        .freq_hz;
    let lines: Vec<f64> = (0..401).map(|i| f3 - 2.0 + 0.01 * i as f64).collect();
    let h = &model.eval(&lines, FrfKind::Receptance)[0];
    let (imax, _) = h
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .unwrap();
    // peak of a lightly damped mode at f√(1−2ζ²) ≈ f within one line
    assert!(
        (lines[imax] - f3).abs() <= 0.011,
        "peak {} vs mode {f3}",
        lines[imax]
    );
}

#[test]
fn modal_damping_gives_the_prescribed_ratio() {
    let p = TireParams::gl073a(); // ζ = 0.02
    let mut u = p.clone();
    u.damping.model = DampingModel::None;
    let op = OperatingPoint::nominal(&p);
    for inextensible in [false, true] {
        let opts = ModelOptions {
            harmonics: 8,
            inextensible,
            ..ModelOptions::default()
        };
        let (d, un) = (modes(&p, &op, &opts), modes(&u, &op, &opts));
        assert_eq!(d.len(), un.len());
        for (a, b) in d.iter().zip(un.iter()) {
            assert!(
                (a.damping_ratio - 0.02).abs() < 1e-8,
                "{}: ζ = {}",
                a.label,
                a.damping_ratio
            );
            // |λ| = ω_n for modal damping
            assert!((a.freq_hz / b.freq_hz - 1.0).abs() < 1e-8, "{}", a.label);
            assert!(b.damping_ratio.abs() < 1e-9);
        }
    }
}

#[test]
fn rayleigh_damping_ratio_is_alpha_over_2w_plus_beta_w_over_2() {
    let mut p = TireParams::gl073a();
    p.set_symbol("alpha_R", 2.0).unwrap();
    p.set_symbol("beta_R", 2e-5).unwrap();
    let op = OperatingPoint::nominal(&p);
    let opts = ModelOptions {
        harmonics: 8,
        inextensible: true,
        ..ModelOptions::default()
    };
    for m in modes(&p, &op, &opts) {
        let w = 2.0 * PI * m.freq_hz;
        let want = 2.0 / (2.0 * w) + 2e-5 * w / 2.0;
        assert!(
            (m.damping_ratio - want).abs() < 1e-9,
            "{}: {} vs {want}",
            m.label,
            m.damping_ratio
        );
    }
}

#[test]
fn damped_fixed_frame_is_rotating_frame_shifted_by_n_omega() {
    let p = TireParams::gl073a();
    let op = OperatingPoint {
        pressure_pa: 0.8e6,
        speed_mps: 60.0 / 3.6,
    };
    let w = op.omega(&p);
    let rot = ModelOptions {
        harmonics: 6,
        ..ModelOptions::default()
    };
    let fix = ModelOptions {
        frame: Frame::Fixed,
        ..rot
    };
    let lam = |m: &ringtire::Mode| {
        let mag = 2.0 * PI * m.freq_hz;
        C64::new(
            -m.damping_ratio * mag,
            f64::from(m.direction.code()) * mag * (1.0 - m.damping_ratio.powi(2)).sqrt(),
        )
    };
    let fixed = modes(&p, &op, &fix);
    for m in modes(&p, &op, &rot).iter().filter(|m| m.n >= 2) {
        let want = lam(m) + C64::new(0.0, m.n as f64 * w);
        let best = fixed
            .iter()
            .filter(|x| x.n == m.n)
            .map(|x| (lam(x) - want).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-7 * want.norm(),
            "{}: no fixed-frame partner ({best:e})",
            m.label
        );
    }
}
