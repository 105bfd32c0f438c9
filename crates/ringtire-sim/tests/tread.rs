//! The brush tread in the engine: slip stiffness on a quasi-static drum against the brush
//! closed form, saturation at μF_z, free rolling at the reported effective rolling radius, a
//! quiet standing tyre, and the tread state in serialise/restore and reset.

use ringtire::params::TireParams;
use ringtire_sim::{SlaveConfig, TireSlave};

const R: f64 = 0.65;
const Z_LOAD: f64 = -0.02;
const SETTLE_M: f64 = 4.0;

fn cfg(shear: Option<f64>) -> SlaveConfig {
    let mut c = SlaveConfig::default_for(TireParams::gl073a());
    c.harmonics = 12;
    if let Some(k) = shear {
        c.contact.tread_shear_stiffness_n_per_m3 = k;
    }
    c
}

/// Motion-in rolling: hub at x = v t, loaded by `Z_LOAD` (ramped over the first 0.1 s from the
/// slave's start), wheel spin `omega`; runs `dur` s in 1 ms communication steps.
fn roll(s: &mut TireSlave, v: f64, omega: f64, dur: f64) {
    let n = (dur / 1e-3).round() as usize;
    for _ in 0..n {
        let t = s.time();
        let i = s.inputs_mut();
        i.hub_x_m = v * t;
        i.hub_vx_mps = v;
        i.hub_z_m = Z_LOAD * ((t + 1e-3) / 0.1).min(1.0);
        i.wheel_omega_radps = omega;
        s.do_step(t, 1e-3).unwrap();
    }
}

/// Mean Fx, Fz over the last `dur` s of rolling at `omega` (1 ms steps).
fn mean_forces(s: &mut TireSlave, v: f64, omega: f64, dur: f64) -> (f64, f64) {
    let n = (dur / 1e-3).round() as usize;
    let (mut fx, mut fz) = (0.0, 0.0);
    for _ in 0..n {
        roll(s, v, omega, 1e-3);
        let h = s.hub_outputs();
        fx += h.fx_hub_n;
        fz += h.fz_hub_n;
    }
    (fx / n as f64, fz / n as f64)
}

/// A slave rolling freely at v: loaded at ω = v/R, then twice set to ω = v/r_e with the
/// reported `effective_rolling_radius_m`; returns it with r_e.
fn free_rolling(c: SlaveConfig, v: f64) -> (TireSlave, f64) {
    let mut s = TireSlave::new(c).unwrap();
    roll(&mut s, v, v / R, 0.25);
    let mut re = s.outputs().effective_rolling_radius_m;
    for _ in 0..2 {
        roll(&mut s, v, v / re, 0.1);
        re = s.outputs().effective_rolling_radius_m;
    }
    (s, re)
}

/// Slip stiffness dFx/dκ (N) by central difference at κ = ±`dk` about free rolling, the load
/// Fz (N) and the half patch length a (m).
fn slip_stiffness(c: SlaveConfig, v: f64, dk: f64) -> (f64, f64, f64) {
    let (base, re) = free_rolling(c, v);
    let a = 0.5 * base.clone().outputs().contact_length_m;
    let mut f = [0.0; 2];
    let mut fz = 0.0;
    for (k, sign) in [1.0f64, -1.0].iter().enumerate() {
        let mut s = base.clone();
        let omega = (1.0 + sign * dk) * v / re;
        // settle over SETTLE_M of travel: the carcass' longitudinal compliance gives the force
        // a relaxation length of the order of a metre
        roll(&mut s, v, omega, SETTLE_M / v);
        let (fx, z) = mean_forces(&mut s, v, omega, 0.02);
        f[k] = fx;
        fz = z;
    }
    ((f[0] - f[1]) / (2.0 * dk), fz, a)
}

/// Quasi-static drum: the slip stiffness of the simulated tyre against the brush model's
/// C_Fκ = 2·c_px·a² (c_px = k_px·b, a from the reported patch length).
///
/// With the carcass made longitudinally stiff (sidewall tangential springs × 100) the tyre is
/// the brush model itself: C within 5 % of the closed form at two tread stiffnesses, and doubling
/// k_px doubles C within 3 %. The 5 %: the closed form is for a straight patch with a uniform
/// transport speed; here the patch is an arc (chord vs arc θ²/6 ≈ 0.5 %), elements are carried
/// at the belt speed, whose mean over the patch is below the road speed by the rolling radius'
/// offset from R (≈ 0.5 %), a is the penetration's zero crossing between stations 10 mm apart
/// (≈ 1.5 % in a²) and the friction limit cuts the deflection at the trailing edge.
///
/// With the default carcass its longitudinal compliance acts in series with the tread, so C can
/// only be lower: between 85 % and 100 % of the closed form. The slip stiffness at 30 and 60 km/h
/// agrees within 1 % (the closed form has no speed in it; the forces are read after 4 m of
/// travel, several relaxation lengths), and at the default tread it is a heavy-truck value,
/// 10-20·F_z.
#[test]
fn slip_stiffness_matches_brush_closed_form() {
    let b = TireParams::gl073a().geometry.belt_width_m;
    let k0 = cfg(None).contact.tread_shear_stiffness_n_per_m3;
    let run = |k: f64, v: f64, carcass: f64| {
        let mut c = cfg(Some(k));
        c.params.springs.k_st1_n_per_m2 *= carcass;
        c.params.springs.k_st2_n_per_m2 *= carcass;
        let (cs, fz, a) = slip_stiffness(c, v, 2e-4);
        let closed = 2.0 * k * b * a * a;
        eprintln!(
            "k_px {k:.3e} N/m³, carcass ×{carcass}, v {:.1} km/h: C = {cs:.4e} N = {:.2}·Fz (Fz {fz:.0} N, a {a:.4} m), brush 2·c_px·a² = {closed:.4e} N, ratio {:.4}",
            v * 3.6,
            cs / fz,
            cs / closed
        );
        (cs, fz, cs / closed)
    };
    let (v30, v60) = (30.0 / 3.6, 60.0 / 3.6);
    let (c1, _, r1) = run(k0, v30, 100.0);
    let (c2, _, r2) = run(2.0 * k0, v30, 100.0);
    assert!(
        (r1 - 1.0).abs() < 0.05 && (r2 - 1.0).abs() < 0.05,
        "brush: {r1}, {r2}"
    );
    assert!(
        (c2 / c1 - 2.0).abs() < 0.06,
        "stiffness scaling: {c1} vs {c2}"
    );
    let (c30, fz, q30) = run(k0, v30, 1.0);
    let (c60, _, q60) = run(k0, v60, 1.0);
    assert!(
        q30 > 0.85 && q30 <= 1.0 && q60 > 0.85 && q60 <= 1.0,
        "carcass in series: {q30}, {q60}"
    );
    assert!((c60 / c30 - 1.0).abs() < 0.01, "speed: {c30} vs {c60}");
    let ratio = c30 / fz;
    assert!(ratio > 10.0 && ratio < 20.0, "C/Fz = {ratio}");
}

/// Large slip: the whole patch slides and |Fx| saturates at μ·Fz (drive and brake). Tolerance
/// 3 %: Fz is the vertical resultant of the pressure on the curved patch (cos θ ≤ 1 weights it,
/// ≈ 0.5 % at the patch ends' θ ≈ 0.15 rad) and the pressure's own X component is not friction.
#[test]
fn saturation_at_mu_fz() {
    let v = 30.0 / 3.6;
    let c = cfg(None);
    let mu = c.contact.friction_mu;
    let (base, re) = free_rolling(c, v);
    for kappa in [0.3f64, -0.3] {
        let mut s = base.clone();
        let omega = (1.0 + kappa) * v / re;
        roll(&mut s, v, omega, 0.1);
        let (fx, fz) = mean_forces(&mut s, v, omega, 0.02);
        eprintln!("κ = {kappa}: Fx = {fx:.0} N, μFz = {:.0} N", mu * fz);
        assert!(
            (fx.abs() / (mu * fz) - 1.0).abs() < 0.03 && fx.signum() == kappa.signum(),
            "κ = {kappa}: Fx = {fx}, μFz = {}",
            mu * fz
        );
    }
}

/// Free rolling at the reported effective rolling radius: |Fx| < 2 % Fz at 30 and 60 km/h; the
/// reported radius agrees with a bisection on Ω for Fx = 0 within 0.05 % (with the slip
/// stiffness ≈ 15·Fz, 2 % Fz is a slip of 0.13 %). It lies between the loaded radius R − δ and R,
/// as for radial tyres (published R − δ/3 … R − δ/4); here R − δ/8 … R − δ/2 is asserted, since
/// the radius follows from the patch, R − a²/(6R) for a belt that keeps its length (checked within
/// 15 %: the weights are linear in x only between the patch ends), and part of this model's hub
/// deflection δ is sidewall compression, so its patch is shorter than a tyre's of the same δ. The
/// reported slip is ≈ 0 there and (Ω r_e − v)/v at 1 % drive.
#[test]
fn free_rolling_at_effective_rolling_radius() {
    for v in [30.0 / 3.6, 60.0 / 3.6] {
        let (mut s, re) = free_rolling(cfg(None), v);
        let (fx, fz) = mean_forces(&mut s, v, v / re, 0.02);
        let o = *s.outputs();
        let d = o.deflection_m;
        let a = 0.5 * o.contact_length_m;
        eprintln!(
            "v {:.1} km/h: r_e = {re:.5} m (R − {:.3}·δ, δ = {d:.4} m), Fx = {fx:.1} N = {:.3} % Fz, slip {:.2e}, contact point ({:.4}, {:.4}) m",
            v * 3.6,
            (R - re) / d,
            100.0 * fx / fz,
            o.longitudinal_slip,
            o.contact_point_x_m,
            o.contact_point_z_m
        );
        assert!(fx.abs() < 0.02 * fz, "v {v}: Fx = {fx}, Fz = {fz}");
        assert!(re > R - d / 2.0 && re < R - d / 8.0, "r_e = {re}, δ = {d}");
        let kin = a * a / (6.0 * R);
        assert!(
            ((R - re) / kin - 1.0).abs() < 0.15,
            "R − r_e = {}, a²/6R = {kin}",
            R - re
        );
        assert!(
            o.longitudinal_slip.abs() < 1e-3,
            "slip {}",
            o.longitudinal_slip
        );
        // the contact point: below the centre by the loaded radius (flat road at height 0, so
        // exactly R − δ), inside the central half of the patch, and at the pressure centroid
        // `contact_center_m` (measured in the translating frame on the belt radius R: < 3 % of a
        // apart by the road point's (R − gap) scaling) seen from the wheel centre, which moves
        // with hub_vx over the step and so stays at the frame's origin
        assert!(
            (o.contact_point_z_m + (R - d)).abs() < 1e-9
                && o.contact_point_x_m.abs() < 0.25 * a
                && (o.contact_point_x_m - o.contact_center_m).abs() < 0.03 * a,
            "contact point ({}, {}), pressure centroid {}, a {a}",
            o.contact_point_x_m,
            o.contact_point_z_m,
            o.contact_center_m
        );
        // bisection on Ω for Fx = 0 (Fx grows with Ω)
        let (mut lo, mut hi) = (0.99 * v / re, 1.01 * v / re);
        for _ in 0..14 {
            let mid = 0.5 * (lo + hi);
            let mut t = s.clone();
            roll(&mut t, v, mid, 0.06);
            let (fx, _) = mean_forces(&mut t, v, mid, 0.01);
            if fx > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let r_bis = v / (0.5 * (lo + hi));
        eprintln!("  bisection r = {r_bis:.5} m, reported {re:.5} m");
        assert!(
            (r_bis - re).abs() < 5e-4 * re,
            "bisection {r_bis} vs reported {re}"
        );
        // 1 % drive: the reported slip is (Ω r_e − v)/v
        let mut t = s.clone();
        roll(&mut t, v, 1.01 * v / re, 0.05);
        let o = *t.outputs();
        let expect = 1.01 * o.effective_rolling_radius_m / re - 1.0;
        assert!(
            (o.longitudinal_slip - expect).abs() < 1e-9 && (expect - 0.01).abs() < 1e-3,
            "slip {} vs {expect}",
            o.longitudinal_slip
        );
    }
}

/// A standing tyre under load (Ω = 0, v = 0): after settling, Fx and My are zero (the loading
/// is symmetric, so the tread shear it locks in is antisymmetric about the contact centre)
/// within 1e-6 of Fz and 1e-6 of Fz·R, and they do not alternate from one internal step to the
/// next: each is constant within 1e-8 of Fz over 200 consecutive steps of h_int (an explicitly
/// sampled stiff friction law would alternate in sign every step). What remains is the decay of
/// the loading's ring vibration and round-off.
#[test]
fn standing_tyre_is_quiet() {
    let mut s = TireSlave::new(cfg(None)).unwrap();
    roll(&mut s, 0.0, 0.0, 0.6);
    let h = s.internal_step();
    let (mut fxs, mut mys) = (Vec::new(), Vec::new());
    let mut fz = 0.0;
    for _ in 0..200 {
        let t = s.time();
        s.do_step(t, h).unwrap();
        let o = s.hub_outputs();
        fxs.push(o.fx_hub_n);
        mys.push(o.my_hub_nm);
        fz = o.fz_hub_n;
    }
    let fmax = fxs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mmax = mys.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dfx = fxs
        .windows(2)
        .fold(0.0f64, |m, w| m.max((w[1] - w[0]).abs()));
    let dmy = mys
        .windows(2)
        .fold(0.0f64, |m, w| m.max((w[1] - w[0]).abs()));
    eprintln!(
        "Fz {fz:.0} N: |Fx| ≤ {fmax:.3e} N, |My| ≤ {mmax:.3e} N·m, step-to-step ΔFx ≤ {dfx:.3e}, ΔMy ≤ {dmy:.3e}"
    );
    assert!(fz > 1e4, "loaded: {fz}");
    assert!(
        fmax < 1e-6 * fz && mmax < 1e-6 * fz * R,
        "Fx {fmax}, My {mmax}"
    );
    assert!(
        dfx < 1e-8 * fz && dmy < 1e-8 * fz * R,
        "ΔFx {dfx}, ΔMy {dmy}"
    );
}

/// The tread deflection is part of the state: a fresh slave restored from a buffer written while
/// braking at 3 % (tread deflected over the whole patch; restoring without it would start the
/// patch undeflected and Fx would differ from the first step on) continues bit-identically, and
/// `reset` clears it (a reset slave repeats a fresh one's run exactly).
#[test]
fn tread_state_serialises_bit_identically() {
    let v = 60.0 / 3.6;
    let mut s = TireSlave::new(cfg(None)).unwrap();
    roll(&mut s, v, 0.97 * v / R, 0.2);
    let mut buf = Vec::new();
    s.serialize_state(&mut buf);
    let mut a = s.clone();
    let mut b = TireSlave::new(cfg(None)).unwrap();
    b.deserialize_state(&buf).unwrap();
    assert_eq!(a.outputs(), b.outputs());
    for _ in 0..50 {
        roll(&mut a, v, 0.97 * v / R, 1e-3);
        roll(&mut b, v, 0.97 * v / R, 1e-3);
        assert_eq!(a.outputs(), b.outputs());
    }
    // reset clears the tread: a reset slave repeats a fresh one's run exactly
    let mut fresh = TireSlave::new(cfg(None)).unwrap();
    a.reset();
    for _ in 0..30 {
        roll(&mut a, v, 0.97 * v / R, 1e-3);
        roll(&mut fresh, v, 0.97 * v / R, 1e-3);
        assert_eq!(a.outputs(), fresh.outputs());
    }
}

/// Rolling backwards mirrors forwards: at v = −30 km/h and ω = v/r_e with the reported radius the
/// tyre rolls freely (|Fx| < 2 % Fz), and r_e equals the forward one within 0.05 % (the patch is
/// symmetric; only the transport direction through it is reversed).
#[test]
fn reverse_rolling_mirrors_forward() {
    let v = -30.0 / 3.6;
    let (mut s, re) = free_rolling(cfg(None), v);
    let (fx, fz) = mean_forces(&mut s, v, v / re, 0.02);
    let (_, re_fwd) = free_rolling(cfg(None), -v);
    eprintln!("reverse: r_e = {re:.5} m (forward {re_fwd:.5}), Fx = {fx:.1} N of Fz {fz:.0} N");
    assert!(fx.abs() < 0.02 * fz, "Fx = {fx}, Fz = {fz}");
    assert!((re / re_fwd - 1.0).abs() < 5e-4, "{re} vs {re_fwd}");
}
