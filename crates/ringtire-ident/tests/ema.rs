//! LSCE/LSCF on FRFs synthesised from the core model (GL073A, modal damping ζ = 0.02).
mod common;

use common::*;
use ringtire::modal::{ModeKey, structural_frequencies};
use ringtire::params::{OperatingPoint, TireParams};
use ringtire::{Direction, Family};
use ringtire_ident::ema::{EmaOptions, Estimator, identify, identify_any};
use ringtire_ident::lsce::LsceOptions;
use ringtire_ident::synth::add_noise;

/// The 16 structural modes n = 1..8 of the model at `op` (fixed frame).
fn truth(p: &TireParams, op: &OperatingPoint) -> Vec<ModeKey> {
    let mut k = Vec::new();
    structural_frequencies(p, op, &model_options(), &mut k);
    k.retain(|m| m.n >= 1 && m.family.is_structural());
    k
}

fn opts(est: Estimator, max_order: usize) -> EmaOptions {
    EmaOptions {
        estimator: est,
        poles: LsceOptions {
            max_order,
            f_lower: 20.0,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Checks every true mode has an identified mode with the same labels within the tolerances.
fn check(r: &ringtire_ident::ema::EmaResult, want: &[ModeKey], ftol: f64, ztol: f64, zeta: f64) {
    for k in want {
        let hit = r
            .table
            .rows
            .iter()
            .filter(|row| {
                row.n == Some(k.n as u32)
                    && row.family == Some(k.family)
                    && row.direction == k.direction
            })
            .min_by(|a, b| {
                (a.freq_hz - k.freq_hz)
                    .abs()
                    .total_cmp(&(b.freq_hz - k.freq_hz).abs())
            })
            .unwrap_or_else(|| panic!("mode {k:?} not identified: {:?}", r.table.rows));
        let fe = (hit.freq_hz / k.freq_hz - 1.0).abs();
        let ze = (hit.damping_ratio.unwrap() / zeta - 1.0).abs();
        assert!(fe < ftol, "{k:?}: f {} rel err {fe:e}", hit.freq_hz);
        assert!(
            ze < ztol,
            "{k:?}: zeta {:?} rel err {ze:e}",
            hit.damping_ratio
        );
    }
}

// Tolerances: on exact model FRFs the only error is the FRF → IRF truncation (band limit),
// 1e-5 in f and 1 % in ζ; with noise the frequency error grows like noise·ζ (the half-power
// bandwidth sets the resolution), hence 0.1 % / 10 % at 1 % noise and 0.3 % / 25 % at 5 %.
// Family 2 n = 1..5 lies within 170-195 Hz (spacing 2.3-5.5 % against a 4 % half-power
// bandwidth at ζ = 0.02: modal overlap). At 1 % noise order 60 resolves all 16 modes; at 5 %
// noise that group is not resolved reliably (known limit), so only family 1 and family 2
// n >= 6 are required there.
#[test]
fn lsce_recovers_gl073a_modes_exact_and_noisy() {
    let p = TireParams::gl073a();
    let op = nominal();
    let want = truth(&p, &op);
    assert_eq!(want.len(), 16);
    let clean = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0]);
    check(
        &identify(&clean, &opts(Estimator::Lsce, 40)).unwrap(),
        &want,
        1e-5,
        1e-2,
        0.02,
    );
    let mut noisy = clean.clone();
    add_noise(&mut noisy, 0.01, 1);
    check(
        &identify(&noisy, &opts(Estimator::Lsce, 60)).unwrap(),
        &want,
        1e-3,
        0.10,
        0.02,
    );
    let mut noisy = clean.clone();
    add_noise(&mut noisy, 0.05, 2);
    let r = identify(&noisy, &opts(Estimator::Lsce, 60)).unwrap();
    let resolved: Vec<ModeKey> = want
        .iter()
        .copied()
        .filter(|k| k.family == Family::InPhase || k.n >= 6)
        .collect();
    check(&r, &resolved, 3e-3, 0.25, 0.02);
}

#[test]
fn lscf_recovers_gl073a_modes() {
    let p = TireParams::gl073a();
    let op = nominal();
    let set = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0]);
    check(
        &identify(&set, &opts(Estimator::Lscf, 40)).unwrap(),
        &truth(&p, &op),
        1e-3,
        0.05,
        0.02,
    );
}

#[test]
fn spinning_tire_forward_backward_split_and_direction_labels() {
    // 60 km/h: in the fixed frame each n >= 2 splits into a backward and a forward wave
    // (MODEL.md §7.3, e.g. n = 2 family 1: 59.27 / 69.07 Hz), giving closely spaced pairs such as
    // n = 3 backward 68.64 Hz next to n = 2 forward (0.4-0.6 % apart). Family 1 is checked:
    // frequency within 0.3 % of the undamped structural frequency (modal damping in the
    // rotating frame becomes partly circulatory in the fixed frame and moves |λ| by up to
    // 0.2 %; the fixed-frame damping ratios are no longer 0.02, so ζ is checked to 30 %).
    // The degenerate n = 1 pair (no fixed-frame split) is standing (direction 0).
    let p = TireParams::gl073a();
    let op = OperatingPoint {
        pressure_pa: 8e5,
        speed_mps: 60.0 / 3.6,
    };
    let mut want: Vec<ModeKey> = truth(&p, &op)
        .into_iter()
        .filter(|k| k.family == Family::InPhase)
        .collect();
    // n = 8 on 16 equally spaced sensors: e^{±i8φ} coincide, the direction is unobservable.
    want.iter_mut()
        .filter(|k| k.n == 1 || k.n == 8)
        .for_each(|k| k.direction = Direction::Standing);
    want.dedup_by(|a, b| a.n == b.n && a.family == b.family && a.direction == b.direction);
    assert!(
        want.iter().any(|k| k.direction == Direction::Forward)
            && want.iter().any(|k| k.direction == Direction::Backward)
    );
    let set = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0]);
    let mut o = opts(Estimator::Lsce, 50);
    o.poles.f_upper = Some(260.0);
    let r = identify(&set, &o).unwrap();
    // n = 7 forward (169.76 Hz) lies 0.5 % below the degenerate n = 1 family-2 pair (170.59 Hz,
    // both directions), a third of the half-power bandwidth: both poles are identified, but
    // their LSFD shapes mix and the n = 7 wave-number fit explains only about 60 % of its
    // shape, at the labelling threshold. Its frequency is required, its label is not.
    let (overlapped, clear): (Vec<ModeKey>, Vec<ModeKey>) = want
        .iter()
        .partition(|k| k.n == 7 && k.direction == Direction::Forward);
    check(&r, &clear, 3e-3, 0.3, 0.02);
    for k in overlapped {
        let best = r
            .selected
            .iter()
            .map(|s| (s.pole.freq_hz / k.freq_hz - 1.0).abs())
            .fold(f64::MAX, f64::min);
        assert!(best < 3e-3, "{k:?}: no pole within 0.3 % ({best:e})");
    }
    // and the n = 1 family-2 pair is found too (0.1 %: its pole moves with the overlap).
    assert!(
        r.selected
            .iter()
            .any(|s| (s.pole.freq_hz / 170.592 - 1.0).abs() < 1e-3)
    );
}

#[test]
fn two_references_reveal_double_modes_at_rest() {
    // At Ω = 0 every n >= 1 mode is double (cos and sin shapes). Excitation at 0° and at an
    // angle with |sin(n·100°)| >= 0.34 for n = 1..8 (100°) gives a residue matrix of rank 2.
    let p = TireParams::gl073a();
    let op = nominal();
    let set = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0, 100.0]);
    let r = identify(&set, &opts(Estimator::Lsce, 40)).unwrap();
    assert_eq!(r.selected.len(), 16);
    // n = 8: sin 8φ vanishes at all 16 sensors (22.5° apart), so only one shape is visible.
    for (m, lab) in r.multiplicity.iter().zip(&r.labels) {
        assert_eq!(*m, if lab.n == Some(8) { 1 } else { 2 }, "{lab:?}");
    }
    let second: Vec<_> = r.shapes.iter().filter(|s| s.index == 1).collect();
    assert_eq!(second.len(), 14);
}

#[test]
fn poly_reference_lscf_reduces_to_lscf_and_finds_modes_with_two_references() {
    use ringtire_ident::lscf::{lscf_poles, plscf_poles};
    let p = TireParams::gl073a();
    let op = nominal();
    // (a) One reference: the matrix form of degree 2n is the scalar LSCF of order n.
    let one = gl073a_frfs(&p, &op, &axis(400.0, 1024), &[0.0]);
    let o = |n| LsceOptions {
        max_order: n,
        min_order: n,
        f_lower: 20.0,
        ..Default::default()
    };
    let a = lscf_poles(&one, &o(20)).unwrap();
    let b = plscf_poles(&one, &o(40)).unwrap();
    // Compared on the well-determined family-1 poles (< 160 Hz): poles of the overlapping
    // family-2 group are ill-determined at this order and move with the factorisation.
    let lo = |v: &[ringtire_ident::lsce::Pole]| {
        v.iter()
            .copied()
            .filter(|p| p.freq_hz < 160.0)
            .collect::<Vec<_>>()
    };
    let (pa, pb) = (lo(&a[0].poles), lo(&b[0].poles));
    assert_eq!(pa.len(), pb.len());
    assert!(pa.len() >= 8);
    for (x, y) in pa.iter().zip(&pb) {
        // Same equations, different factorisations of an ill-conditioned normal matrix.
        assert!((x.freq_hz / y.freq_hz - 1.0).abs() < 1e-5, "{x:?} vs {y:?}");
    }
    // (b) Two references at rest (double modes). With unit weights on accelerances pLSCF is
    // less accurate than LSCE; family 1 n = 1..7 frequencies are required within 1e-3.
    let set = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0, 100.0]);
    let r = identify(&set, &opts(Estimator::Plscf, 45)).unwrap();
    for k in truth(&p, &op)
        .iter()
        .filter(|k| k.family == Family::InPhase && k.n <= 7)
    {
        let best = r
            .selected
            .iter()
            .map(|s| (s.pole.freq_hz / k.freq_hz - 1.0).abs())
            .fold(f64::MAX, f64::min);
        assert!(best < 1e-3, "{k:?}: {best:e}");
    }
}

fn harmonic_opts(max_order: usize) -> EmaOptions {
    EmaOptions {
        spatial_harmonics: true,
        harmonic_max_order: max_order,
        ..opts(Estimator::Lsce, max_order)
    }
}

// Identification per wave number: on the axisymmetric model each n lives in its own
// projection, so the family-2 cluster n = 1..5 (170-195 Hz, modal overlap) is no longer one
// problem. Clean FRFs: the same 1e-5 / 1 % as the global path (IRF truncation only), every
// true mode once and nothing else (the 16 radial sensors see no n = 0 motion of the
// in-extensible ring). At 5 % noise all 16 modes, with the global path's 5 % tolerances
// (0.3 % in f, 25 % in ζ), where the global path does not resolve that cluster.
#[test]
fn spatial_harmonics_resolve_every_mode_and_invent_none() {
    let p = TireParams::gl073a();
    let op = nominal();
    let want = truth(&p, &op);
    let clean = gl073a_frfs(&p, &op, &axis(400.0, 2048), &[0.0]);
    let r = identify_any(&clean, &harmonic_opts(30)).unwrap();
    check(&r, &want, 1e-5, 1e-2, 0.02);
    assert_eq!(r.table.rows.len(), want.len(), "{:?}", r.table.rows);
    let mut noisy = clean.clone();
    add_noise(&mut noisy, 0.05, 2);
    let r = identify_any(&noisy, &harmonic_opts(30)).unwrap();
    check(&r, &want, 3e-3, 0.25, 0.02);
}
