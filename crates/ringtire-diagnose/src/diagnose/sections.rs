//! The report's per-mode sections: measured against predicted modes, the baseline's unmatched
//! rows and orphan predictions, and the extra measured modes.

use super::rms;
use super::selection::State;
use super::significance::paired;
use crate::fitting::Problem;
use crate::model::TireModel;
use crate::report::{Baseline, ExtraComparison, ExtraModes, ModeComparison};
use crate::table::{ModalRow, same};

/// Extra measured modes against the baseline and the final model.
pub(super) fn extra_section(
    full: &Problem,
    baseline: &TireModel,
    extended: &TireModel,
) -> ExtraModes {
    let (preds_b, preds_e) = (full.predict(baseline), full.predict(extended));
    let (pb, pe) = (full.extra_partners(&preds_b), full.extra_partners(&preds_e));
    let without = |preds: &[Vec<crate::model::PredMode>]| {
        full.partners(preds)
            .iter()
            .filter(|f| !f.is_some_and(|f| f.is_finite()))
            .count()
    };
    let modes: Vec<ExtraComparison> = full
        .extras
        .iter()
        .zip(pb.iter().zip(&pe))
        .map(|(x, (b, e))| ExtraComparison {
            pressure_pa: x.pressure_pa,
            speed_mps: x.speed_mps,
            n: x.n(),
            family: x.family,
            direction: x.direction,
            freq_measured_hz: x.freq_hz,
            freq_baseline_hz: *b,
            freq_extended_hz: *e,
        })
        .collect();
    ExtraModes {
        given: modes.len(),
        matched_by_baseline: pb.iter().filter(|f| f.is_some()).count(),
        matched_by_extended: pe.iter().filter(|f| f.is_some()).count(),
        unexplained_by_baseline: pb.iter().filter(|f| f.is_none()).count(),
        unexplained: pe.iter().filter(|f| f.is_none()).count(),
        labelled_without_partner_baseline: without(&preds_b),
        labelled_without_partner: without(&preds_e),
        window_rel: crate::fitting::EXTRA_WINDOW,
        modes,
    }
}

pub(super) fn mode_rows(model: &TireModel, prob: &Problem) -> Vec<ModeComparison> {
    let rows = &prob.rows;
    let preds = prob.predict(model);
    let partners = prob.partners(&preds);
    // Rayleigh damping ζ = α/(2ω) + βω/2 fitted by linear least squares to the measured damping.
    let damped: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.damping_ratio.is_finite())
        .map(|r| (2.0 * std::f64::consts::PI * r.freq_hz, r.damping_ratio))
        .collect();
    let (alpha, beta) = rayleigh_fit(&damped);
    rows.iter()
        .zip(partners)
        .map(|(r, f)| {
            let f = f.filter(|f| f.is_finite());
            let zeta = f.map(|f| {
                let w = 2.0 * std::f64::consts::PI * f;
                alpha / (2.0 * w) + beta * w / 2.0
            });
            ModeComparison {
                pressure_pa: r.pressure_pa,
                speed_mps: r.speed_mps,
                n: r.n,
                family: r.family,
                direction: r.direction,
                freq_measured_hz: r.freq_hz,
                freq_predicted_hz: f,
                rel_error: f.map(|f| (f - r.freq_hz) / r.freq_hz),
                damping_measured: r.damping_ratio,
                damping_predicted: zeta.filter(|z| z.is_finite()),
            }
        })
        .collect()
}

fn rayleigh_fit(d: &[(f64, f64)]) -> (f64, f64) {
    // Minimise Σ(α·a_i + β·b_i − ζ_i)² with a = 1/(2ω), b = ω/2.
    let (mut saa, mut sab, mut sbb, mut sa, mut sb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(w, z) in d {
        let (a, b) = (0.5 / w, 0.5 * w);
        saa += a * a;
        sab += a * b;
        sbb += b * b;
        sa += a * z;
        sb += b * z;
    }
    let det = saa * sbb - sab * sab;
    if d.len() < 2 || det.abs() < 1e-300 {
        return (f64::NAN, f64::NAN);
    }
    ((sa * sbb - sb * sab) / det, (saa * sb - sab * sa) / det)
}

pub(super) fn baseline_section(model: &TireModel, st: &State, full: &Problem) -> Baseline {
    let modes = mode_rows(model, full);
    let errs: Vec<f64> = modes.iter().filter_map(|m| m.rel_error).collect();
    let preds = full.predict(model);
    let extra_f = full.extra_partners(&preds);
    let mut unmatched: Vec<ModalRow> = modes
        .iter()
        .zip(&full.rows)
        .filter(|(m, _)| m.rel_error.is_none())
        .map(|(_, r)| r.clone())
        .collect();
    // Labelled family-0 extras (wheel, cavity) without a partner (the unassigned ones are in
    // the report's `extra_modes`).
    for (x, f) in full.extras.iter().zip(&extra_f) {
        if f.is_none()
            && let Some(row) = ModalRow::from_core(&x.row, x.source.clone())
        {
            unmatched.push(row);
        }
    }
    let mut orphan = Vec::new();
    for (k, &(p, s)) in full.ops.iter().enumerate() {
        for m in &preds[k] {
            let partnered = full.rows.iter().any(|r| {
                same(r.pressure_pa, p)
                    && same(r.speed_mps, s)
                    && r.n == m.n
                    && r.family == m.family
                    && r.direction == m.direction
            }) || full.extras.iter().zip(&extra_f).any(|(x, f)| {
                same(x.pressure_pa, p) && same(x.speed_mps, s) && *f == Some(m.freq_hz)
            });
            if !partnered && m.freq_hz.is_finite() {
                orphan.push(ModalRow {
                    pressure_pa: p,
                    speed_mps: s,
                    n: m.n,
                    family: m.family,
                    direction: m.direction,
                    freq_hz: m.freq_hz,
                    damping_ratio: f64::NAN,
                    source: None,
                });
            }
        }
    }
    let (b, _) = paired(&st.heldout, &st.heldout);
    Baseline {
        rms_rel_error: rms(&errs),
        max_rel_error: errs.iter().fold(0.0, |a: f64, &e| a.max(e.abs())),
        heldout_rms_rel_error: rms(&b),
        fitted_parameters: Default::default(),
        modes,
        unmatched_measured: unmatched,
        predicted_without_partner: orphan,
    }
}
