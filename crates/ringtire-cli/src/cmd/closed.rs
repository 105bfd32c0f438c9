//! Rows of the analytical models for `modes --model closed-form|beam` and the demo's comparison.

use anyhow::Result;

use crate::common;
use ringtire::beam::BeamParams;
use ringtire::closed_form::{eq39, rotating};
use ringtire::modal_table::{Direction, Family, ModalRow};
use ringtire::{Frame, OperatingPoint, TireParams, WheelBc};

use super::modes::ModesRequest;

fn row(op: &OperatingPoint, n: usize, family: Family, direction: Direction, f: f64) -> ModalRow {
    // The closed forms are conservative: no damping ratio is computed (empty CSV field).
    ModalRow {
        pressure_pa: op.pressure_pa,
        speed_mps: op.speed_mps,
        n: Some(n as u32),
        family: Some(family),
        direction,
        freq_hz: f,
        damping_ratio: None,
    }
}

/// Eq. 39 (Ω = 0) and its rotating form (MODEL.md §4) for n = 0..=N. Assumptions A1-A3 of MODEL.md §4:
/// in-extensible rings, wheel fixed.
///
/// Direction labels follow the modal table (+1 travels with +θ, −1 against it) in the requested
/// frame. The closed form gives each branch as a signed frequency of the wave it was derived for:
/// backward ∝ e^{i(ωt+nθ)}, forward ∝ e^{i(ωt−nθ)}. A negative ω is the same real motion as the
/// wave of the other direction at |ω| (e^{i(−|ω|t−nθ)} is the conjugate of e^{i(|ω|t+nθ)}), so it
/// is reported as that: see [`signed_branch`]. In the rotating frame, ω_f = [−2nΩ + √((1+n²)²ω0² +
/// n²(n²−1)²Ω²)]/(1+n²) is negative only for n = 1 above the critical spin Ω = ω0 (for n ≥ 2,
/// (n²−1)² ≥ 9 > 4 keeps the root above 2nΩ): ω_f = ω0 − Ω there, the pattern that travels with
/// the spin below Ω = ω0 falls behind the ring above it, and both n = 1 waves travel backward
/// relative to the ring, at Ω − ω0 and Ω + ω0. In the fixed frame the backward branch ω_b − nΩ
/// turns negative above the standing-wave speed and is then a forward wave in space. A branch at
/// exactly zero frequency (Ω at the critical spin) is a static, rigid-like root and is skipped,
/// as the full model skips zero roots.
pub fn closed_form_rows(
    params: &TireParams,
    op: &OperatingPoint,
    req: &ModesRequest,
) -> Result<Vec<ModalRow>> {
    if req.wheel != WheelBc::Fixed {
        common::usage_bail!(
            "--model closed-form assumes the wheel fixed (Eq. 34, assumption A3): use --model full for --wheel free"
        );
    }
    params.validate()?;
    op.validate()?;
    let omega = op.omega(params);
    let mut rows = Vec::new();
    for n in 0..=req.harmonics {
        let e = eq39(params, op.pressure_pa, n);
        for (fam, f0) in [(Family::InPhase, e.f1_hz), (Family::AntiPhase, e.f2_hz)] {
            if !(f0.is_finite() && f0 > 0.0) {
                continue; // rigid-body root (e.g. a zero stiffness): the full model skips it too
            }
            if omega == 0.0 || n == 0 {
                rows.push(row(op, n, fam, Direction::Standing, f0));
                continue;
            }
            let r = rotating(f0, n, omega);
            let (fwd, bwd) = match req.frame {
                Frame::Fixed => (r.fixed_forward_hz, r.fixed_backward_hz),
                Frame::Rotating => (r.rot_forward_hz, r.rot_backward_hz),
            };
            for (direction, f) in [(Direction::Backward, bwd), (Direction::Forward, fwd)] {
                if let Some((d, f)) = signed_branch(direction, f) {
                    rows.push(row(op, n, fam, d, f));
                }
            }
        }
    }
    rows.sort_by_key(|r| (r.n, r.freq_hz.to_bits()));
    Ok(rows)
}

/// (direction, |f|) of a branch derived for `direction` with signed frequency `f_hz` [Hz]: a
/// negative frequency is the opposite-direction wave at |f| (complex conjugate); `None` at 0.
pub fn signed_branch(direction: Direction, f_hz: f64) -> Option<(Direction, f64)> {
    if f_hz > 0.0 {
        Some((direction, f_hz))
    } else if f_hz < 0.0 {
        Some((direction.reversed(), -f_hz))
    } else {
        None
    }
}

/// Beam parameters: the paper's Table 2 beam column when `table2`, else mapped from `params`
/// (R, R_s, b, ρA, m_s, EI, E_sI_s, k_r1 = k_sr1(p), k_r2 = k_sr2(p)).
pub fn beam_params(params: &TireParams, pressure_pa: f64, table2: bool) -> BeamParams {
    if table2 {
        let mut b = BeamParams::table2();
        b.pressure_pa = pressure_pa;
        return b;
    }
    let k = params.sidewall_stiffness(pressure_pa);
    BeamParams {
        radius_m: params.geometry.belt_radius_m,
        sidewall_radius_m: params.geometry.sidewall_radius_m,
        belt_width_m: params.geometry.belt_width_m,
        belt_mass_kg_per_m: params.belt.mass_per_length_kg_per_m,
        sidewall_mass_kg_per_m: params.sidewall.mass_per_length_kg_per_m,
        ei_n_m2: params.belt.bending_stiffness_n_m2,
        es_is_n_m2: params.sidewall.bending_stiffness_n_m2,
        k_r1_n_per_m2: k.k_sr1,
        k_r2_n_per_m2: k.k_sr2,
        pressure_pa,
    }
}

/// Eq. 1 beam model (radial only, Ω = 0, wheel fixed), n = 1..=N.
pub fn beam_rows_with(beam: &BeamParams, op: &OperatingPoint, harmonics: usize) -> Vec<ModalRow> {
    let mut rows = Vec::new();
    for n in 1..=harmonics {
        let (f1, f2) = beam.frequencies(n);
        for (fam, f) in [(Family::InPhase, f1), (Family::AntiPhase, f2)] {
            if f.is_finite() && f > 0.0 {
                rows.push(row(op, n, fam, Direction::Standing, f));
            }
        }
    }
    rows
}

pub fn beam_rows(
    params: &TireParams,
    op: &OperatingPoint,
    req: &ModesRequest,
) -> Result<Vec<ModalRow>> {
    if req.wheel != WheelBc::Fixed {
        common::usage_bail!("--model beam has no wheel (Eq. 1): use --model full for --wheel free");
    }
    if op.speed_mps != 0.0 {
        common::usage_bail!(
            "--model beam is a non-rotating model (Eq. 1): use --speed 0 or --model full|closed-form"
        );
    }
    params.validate()?;
    op.validate()?;
    let beam = beam_params(params, op.pressure_pa, req.beam_table2);
    Ok(beam_rows_with(&beam, op, req.harmonics))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::ModesMethod;
    use ringtire::ModelOptions;

    fn truck() -> TireParams {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/tires/example_truck_315.toml");
        TireParams::from_toml_file(&p).unwrap()
    }

    /// Rotating frame, above and below the n = 1 critical spin (truck tire: f_11 = 59.4 Hz,
    /// Ω_c = 2π·59.4 rad/s, V_c = Ω_c·R = 187 m/s), and in the fixed frame: every closed-form
    /// row is non-negative and has a full-model mode (wheel fixed, same frame, undamped) of the
    /// same n, family and direction within 0.5 % of f0 (the Ω = 0 frequency). The two models
    /// differ by the extensibility (EA = 1e10, ~1e-4) and by what MODEL.md §4 neglects of the sidewall's
    /// rotation, measured ≤ 0.04 % of f0 here; a sign or label error is off by 2|f| or has no
    /// partner of that direction.
    #[test]
    fn closed_form_rows_match_the_full_model_in_both_frames_above_the_critical_speed() {
        let mut p = truck();
        p.damping.model = ringtire::params::DampingModel::None;
        let f11 = eq39(&p, 0.85e6, 1).f1_hz;
        let v_crit = 2.0 * std::f64::consts::PI * f11 * p.geometry.belt_radius_m;
        assert!((150.0..200.0).contains(&v_crit), "V_c = {v_crit}");
        for frame in [Frame::Rotating, Frame::Fixed] {
            for speed in [0.5 * v_crit, 1.04 * v_crit] {
                let op = OperatingPoint {
                    pressure_pa: 0.85e6,
                    speed_mps: speed,
                };
                let req = ModesRequest {
                    model: ModesMethod::ClosedForm,
                    wheel: WheelBc::Fixed,
                    frame,
                    harmonics: 6,
                    beam_table2: false,
                };
                let rows = closed_form_rows(&p, &op, &req).unwrap();
                let opts = ModelOptions {
                    harmonics: 6,
                    frame,
                    ..ModelOptions::default()
                };
                let full = ringtire::modes(&p, &op, &opts);
                for r in &rows {
                    assert!(r.freq_hz > 0.0, "{frame:?} {speed}: {r:?}");
                    let (n, fam) = (r.n.unwrap() as usize, r.family.unwrap());
                    let f0 = if fam == Family::InPhase {
                        eq39(&p, 0.85e6, n).f1_hz
                    } else {
                        eq39(&p, 0.85e6, n).f2_hz
                    };
                    let best = full
                        .iter()
                        .filter(|m| m.n == n && m.family == fam && m.direction == r.direction)
                        .map(|m| (m.freq_hz - r.freq_hz).abs())
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        best < 5e-3 * f0,
                        "{frame:?} V = {speed}: {r:?}, nearest full {best} Hz"
                    );
                }
                if frame == Frame::Rotating && speed > v_crit {
                    // both n = 1, family 1 waves travel backward relative to the ring
                    let n1: Vec<_> = rows
                        .iter()
                        .filter(|r| r.n == Some(1) && r.family == Some(Family::InPhase))
                        .collect();
                    assert_eq!(n1.len(), 2);
                    assert!(
                        n1.iter().all(|r| r.direction == Direction::Backward),
                        "{n1:?}"
                    );
                    let omega = speed / p.geometry.belt_radius_m / (2.0 * std::f64::consts::PI);
                    // n = 1 exactly: ω = Ω ∓ ω0
                    assert!((n1[0].freq_hz - (omega - f11)).abs() < 1e-9 * omega);
                    assert!((n1[1].freq_hz - (omega + f11)).abs() < 1e-9 * omega);
                }
            }
        }
    }

    #[test]
    fn negative_branch_is_the_opposite_wave() {
        use Direction::{Backward, Forward};
        assert_eq!(signed_branch(Forward, -2.5), Some((Backward, 2.5)));
        assert_eq!(signed_branch(Backward, -2.5), Some((Forward, 2.5)));
        assert_eq!(signed_branch(Forward, 3.0), Some((Forward, 3.0)));
        assert_eq!(signed_branch(Forward, 0.0), None);
    }
}
