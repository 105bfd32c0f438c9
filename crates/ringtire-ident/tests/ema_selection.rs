//! Pole selection on FRFs the core does not make: a receptance sum of modes with poles and
//! shapes chosen here (12 sensors on a ring, drive at sensor 0), including a close pair 2.3 %
//! apart at ζ = 2 % and a heavily damped mode (ζ = 3.7 %), with 0-3 % complex noise; and bounded
//! work on inputs that could make an unbalanced companion-matrix root finding iterate without end.

use num_complex::Complex64;
use ringtire_ident::ema::{EmaOptions, identify};
use ringtire_ident::error::IdentError;
use ringtire_ident::frf::{ChannelMeta, FrfSet, Point, Quantity};
use ringtire_ident::lsce::LsceOptions;
use ringtire_ident::synth::add_noise;
use std::f64::consts::PI;

/// (frequency Hz, damping ratio, wave number of the shape, shape phase rad).
const MODES: [(f64, f64, f64, f64); 8] = [
    (48.0, 0.015, 1.0, 0.0),
    (75.0, 0.02, 2.0, 0.3),
    (112.0, 0.037, 1.0, 1.1),
    (150.0, 0.02, 3.0, 0.2),
    (153.45, 0.02, 2.0, 0.9),
    (205.0, 0.015, 4.0, 0.5),
    (260.0, 0.02, 3.0, 0.7),
    (310.0, 0.012, 5.0, 0.1),
];

/// Accelerance of the sum of modes, 2048 lines to 400 Hz. Residue of mode r at sensor c:
/// A = ψ_c ψ_0 (−i ω_r/2)(150 Hz/f_r)² with ψ_c = cos(k θ_c + phase): unit modal mass, scaled
/// so that the accelerance peaks are of one order (a test engineer's FRFs show every mode).
fn sum_of_modes() -> FrfSet {
    let freq: Vec<f64> = (1..=2048).map(|k| k as f64 * 400.0 / 2048.0).collect();
    let nch = 12;
    let theta: Vec<f64> = (0..nch).map(|c| c as f64 * 2.0 * PI / nch as f64).collect();
    let mut data = vec![vec![Complex64::default(); freq.len()]; nch];
    for &(fr, z, k, ph) in &MODES {
        let wr = 2.0 * PI * fr;
        let s = Complex64::new(-z * wr, wr * (1.0 - z * z).sqrt());
        let psi: Vec<f64> = theta.iter().map(|t| (k * t + ph).cos()).collect();
        for c in 0..nch {
            let a = Complex64::new(0.0, -psi[c] * psi[0] * wr / 2.0) * (150.0 / fr).powi(2);
            for (j, f) in freq.iter().enumerate() {
                let iw = Complex64::new(0.0, 2.0 * PI * f);
                data[c][j] += (a / (iw - s) + a.conj() / (iw - s.conj())) * iw * iw;
            }
        }
    }
    FrfSet {
        channels: theta
            .iter()
            .enumerate()
            .map(|(c, t)| ChannelMeta {
                name: format!("c{c:02}"),
                response: Point::belt_radial(t.to_degrees()),
                reference: Point::belt_radial(0.0),
                quantity: Quantity::Accelerance,
                pressure_pa: 8e5,
                speed_mps: 0.0,
            })
            .collect(),
        data,
        freq_hz: freq,
    }
}

fn options() -> EmaOptions {
    EmaOptions {
        poles: LsceOptions {
            max_order: 60,
            f_lower: 20.0,
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn no_spurious_mode_close_pair_resolved_heavily_damped_mode_kept() {
    let clean = sum_of_modes();
    let mut mean_rel_std = Vec::new();
    for (noise, seed) in [(0.0, 0), (0.01, 11), (0.03, 12), (0.03, 13)] {
        let mut set = clean.clone();
        if noise > 0.0 {
            add_noise(&mut set, noise, seed);
        }
        let r = identify(&set, &options()).unwrap();
        let got: Vec<(f64, f64)> = r
            .selected
            .iter()
            .map(|s| (s.pole.freq_hz, s.pole.damping_ratio))
            .collect();
        // Exactly the eight modes: none invented (noise, band edge), none merged or dropped.
        assert_eq!(got.len(), MODES.len(), "noise {noise}: {got:?}");
        for (&(f, z, _, _), (fg, zg)) in MODES.iter().zip(&got) {
            // Frequency: the half-power bandwidth 2ζf sets the resolution; with 3 % noise the
            // error stays below 1e-3 (observed ≤ 3e-4). Damping within 10 % (observed ≤ 2 %).
            assert!((fg / f - 1.0).abs() < 1e-3, "noise {noise}: {fg} vs {f}");
            assert!((zg / z - 1.0).abs() < 0.10, "noise {noise}: ζ {zg} vs {z}");
        }
        let rel: f64 = r
            .selected
            .iter()
            .map(|s| s.freq_std_hz / s.pole.freq_hz)
            .sum::<f64>()
            / r.selected.len() as f64;
        assert!(
            r.selected
                .iter()
                .all(|s| s.freq_std_hz.is_finite() && s.damping_std.is_finite())
        );
        mean_rel_std.push(rel);
        // Every selected mode is accounted for in the summary.
        assert_eq!(r.summary.found, MODES.len());
    }
    // The scatter over the model orders grows with the noise: it measures the uncertainty.
    assert!(
        mean_rel_std[0] < mean_rel_std[1] && mean_rel_std[1] < mean_rel_std[2],
        "{mean_rel_std:?}"
    );
    // At 3 % noise the frequency errors are of the order of the reported scatter: the
    // uncertainty is not a gross under-estimate (within 10 σ; σ is the scatter over orders,
    // which are not independent fits, so a factor of a few is expected).
    let mut set = clean.clone();
    add_noise(&mut set, 0.03, 12);
    let r = identify(&set, &options()).unwrap();
    for (s, &(f, _, _, _)) in r.selected.iter().zip(&MODES) {
        assert!(
            (s.pole.freq_hz - f).abs() < 10.0 * s.freq_std_hz + 1e-5 * f,
            "{} ± {} vs {f}",
            s.pole.freq_hz,
            s.freq_std_hz
        );
    }
}

#[test]
fn outlier_sample_nan_and_huge_range_end_quickly() {
    // One outlier sample (1e8-2e9 against FRF values of order 1e3) in one channel.
    for outlier in [1e8, 2e9] {
        let mut set = sum_of_modes();
        set.data[3][700] = Complex64::new(outlier, -outlier);
        match identify(&set, &options()) {
            Ok(r) => assert!(r.selected.iter().all(|s| s.pole.freq_hz.is_finite())),
            Err(IdentError::NoPoles(_)) => {}
            Err(e) => panic!("unexpected error {e}"),
        }
    }
    // NaN: a clear input error, before any iteration.
    let mut set = sum_of_modes();
    set.data[0][10] = Complex64::new(f64::NAN, 0.0);
    assert!(matches!(
        identify(&set, &options()),
        Err(IdentError::Input(_))
    ));
    // Huge dynamic range: one channel 1e12 times the others.
    let mut set = sum_of_modes();
    set.data[5].iter_mut().for_each(|v| *v *= 1e12);
    match identify(&set, &options()) {
        Ok(r) => assert!(r.selected.iter().all(|s| s.pole.freq_hz.is_finite())),
        Err(IdentError::NoPoles(_)) => {}
        Err(e) => panic!("unexpected error {e}"),
    }
}
