//! The core's physical extensions reach the engine (its blocks come from
//! `ringtire::harmonic::assemble`), hub compliance included; the non-uniformity of a spinning tyre
//! (time-varying fixed-frame matrices) is rejected.

use ringtire::harmonic::{DofKind, Frame, ModelOptions, Trig, WheelBc, assemble};
use ringtire::params::{DampingModel, OperatingPoint, TireParams};
use ringtire_sim::blocks::Coord;
use ringtire_sim::{SlaveConfig, TireSlave};

fn undamped(p: TireParams, n: usize) -> SlaveConfig {
    let mut cfg = SlaveConfig::default_for(p);
    cfg.harmonics = n;
    cfg.contact.enabled = false;
    cfg.damping_enabled = false;
    cfg
}

fn spectrum(p: &TireParams, dt: f64) -> (f64, Vec<f64>) {
    use rustfft::{FftPlanner, num_complex::Complex};
    let mut cfg = undamped(p.clone(), 4);
    cfg.belt_load_angle_rad = 0.0;
    let tab = ringtire_sim::scenarios::hammer(cfg, 1.0, dt, 4.0 - dt, dt).unwrap();
    let sig = tab.column("ur_4"); // sensor 4 at φ = 0, under the load
    let nfft = sig.len() + 1;
    // Hann window: suppresses the leakage of the strong structural lines (undamped run), so a
    // weakly coupled line stands out
    let w = |i: usize| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / nfft as f64).cos();
    let mut buf: Vec<Complex<f64>> = sig
        .iter()
        .enumerate()
        .map(|(i, &v)| Complex::new(v * w(i), 0.0))
        .collect();
    buf.push(Complex::new(0.0, 0.0));
    FftPlanner::new().plan_fft_forward(nfft).process(&mut buf);
    let df = 1.0 / (nfft as f64 * dt);
    (df, buf.iter().take(nfft / 2).map(|c| c.norm()).collect())
}

/// Bin of a spectral local maximum within one bin (Δf = `df`) of `f_hz`, if any.
fn peak_near(amp: &[f64], df: f64, f_hz: f64) -> Option<usize> {
    let k0 = (f_hz / df).round() as usize;
    (k0 - 1..=k0 + 1).find(|&k| amp[k] > amp[k - 1] && amp[k] >= amp[k + 1])
}

/// The core's view of the hammer runs: n ≤ 2, fixed frame, wheel held, standing, at p0.
fn standing_hub_held(p: &TireParams) -> (ModelOptions, OperatingPoint) {
    let opts = ModelOptions {
        harmonics: 2,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: false,
    };
    let op = OperatingPoint {
        pressure_pa: p.pressure_law.reference_pressure_pa,
        speed_mps: 0.0,
    };
    (opts, op)
}

/// Cavity on (`cav_k` = 2e5 N/m²): the free hammer response of the belt (undamped, hub fixed,
/// Δf = 0.25 Hz, Hann window) has a spectral local maximum within one bin of each of the core's
/// cavity modes (n = 1, 2; `modal::modes`, label "cavity"), and there the amplitude is at least
/// 100× that of the same run without the cavity (measured ~10⁴: the line is the cavity's, not
/// the leakage of a structural line nearby).
#[test]
fn cavity_mode_appears_in_hammer_spectrum() {
    let mut base = TireParams::gl073a();
    base.damping.model = DampingModel::None;
    let mut p = base.clone();
    p.set_symbol("cav_k", 2e5).unwrap();
    let dt = 1e-4;
    let (df, amp) = spectrum(&p, dt);
    let (_, amp0) = spectrum(&base, dt);
    let (opts, op) = standing_hub_held(&p);
    let cav: Vec<f64> = ringtire::modal::modes(&p, &op, &opts)
        .iter()
        .filter(|m| m.n >= 1 && m.label.contains("cavity"))
        .map(|m| m.freq_hz)
        .collect();
    assert!(cav.len() >= 2, "core cavity modes {cav:?}");
    for f in cav {
        let k = peak_near(&amp, df, f)
            .unwrap_or_else(|| panic!("no spectral peak within {df} Hz of the cavity mode {f} Hz"));
        assert!(
            amp[k] > 100.0 * amp0[k],
            "cavity peak at {f} Hz: {} vs {} without cavity",
            amp[k],
            amp0[k]
        );
    }
}

/// Sidewall pre-tension on (η_s = 0.5): after a step at 60 km/h the engine integrates exactly the
/// core's fixed-frame M and K̃ (wheel free, undamped, same coordinates matched by label), entry by
/// entry to 1e-9 of the largest entry, for n = 0..4; and K̃ differs from the η_s = 0 one (the
/// extension is not lost on the way).
#[test]
fn sidewall_pretension_blocks_equal_core() {
    let mut p = TireParams::gl073a();
    p.damping.model = DampingModel::None;
    p.set_symbol("eta_s", 0.5).unwrap();
    let v = 60.0 / 3.6;
    let r = p.geometry.belt_radius_m;
    let run = |p: &TireParams| {
        let mut s = TireSlave::new(undamped(p.clone(), 4)).unwrap();
        s.inputs_mut().wheel_omega_radps = v / r;
        s.do_step(0.0, 1e-3).unwrap();
        s
    };
    let s = run(&p);
    let mut p0 = p.clone();
    p0.extensions.sidewall_pretension = None;
    let s0 = run(&p0);
    let op = OperatingPoint {
        pressure_pa: p.pressure_law.reference_pressure_pa,
        // forward rolling is a clockwise model spin (Ω = −wheel_omega)
        speed_mps: -v,
    };
    let opts = ModelOptions {
        harmonics: 4,
        frame: Frame::Fixed,
        wheel: WheelBc::Free,
        inextensible: false,
    };
    for n in 0..=4 {
        let core = assemble(&p, &op, &opts, n);
        let b = s.block_matrices(n).unwrap();
        let dim = b.coords.len();
        assert_eq!(dim, core.dofs.len(), "n={n}");
        let map: Vec<usize> = b
            .coords
            .iter()
            .map(|&(kind, sin)| {
                core.dofs
                    .iter()
                    .position(|d| {
                        let k = match d.kind {
                            DofKind::BeltR => Coord::BeltR,
                            DofKind::BeltT => Coord::BeltT,
                            DofKind::SideR => Coord::SideR,
                            DofKind::SideT => Coord::SideT,
                            DofKind::WheelX => Coord::WheelX,
                            DofKind::WheelY => Coord::WheelZ,
                            DofKind::WheelGamma => Coord::WheelGamma,
                            DofKind::Cavity => Coord::Cavity,
                        };
                        k == kind && (d.trig == Trig::Sin) == sin
                    })
                    .unwrap()
            })
            .collect();
        for (name, mine, theirs) in [("m", b.m, &core.m), ("k", b.k, &core.k)] {
            let scale = theirs.abs().max();
            for i in 0..dim {
                for j in 0..dim {
                    let d = (mine[i * dim + j] - theirs[(map[i], map[j])]).abs();
                    assert!(d <= 1e-9 * scale, "n={n} {name}[{i},{j}] differs by {d:e}");
                }
            }
        }
        let k0 = s0.block_matrices(n).unwrap().k;
        let dk =
            b.k.iter()
                .zip(k0)
                .map(|(a, c)| (a - c).abs())
                .fold(0.0, f64::max);
        let scale = core.k.abs().max();
        assert!(
            dk > 1e-6 * scale,
            "n={n}: pre-tension did not change K̃ ({dk:e})"
        );
    }
}

/// Hub compliance (`k_hub` = 2e6 N/m, `k_hub_rot` = 1e6 N·m/rad), motion in with the hub held
/// at 0: the rim now hangs on the hub springs, so the n = 1 modes of the free hammer response
/// move to the core's hub-compliant n = 1 frequencies (`modal::modes`, wheel fixed + hub
/// springs). Each core n = 1 mode below 300 Hz has a spectral local maximum within one bin
/// (Δf = 0.25 Hz), and the lowest one lies more than 4 bins from every rigid-hub n = 1 mode
/// (the check would fail if the springs were ignored).
#[test]
fn hub_compliance_modes_appear_in_hammer_spectrum() {
    let mut base = TireParams::gl073a();
    base.damping.model = DampingModel::None;
    let mut p = base.clone();
    p.set_symbol("k_hub", 2e6).unwrap();
    p.set_symbol("k_hub_rot", 1e6).unwrap();
    let dt = 1e-4;
    let (df, amp) = spectrum(&p, dt);
    let (opts, op) = standing_hub_held(&p);
    let n1 = |q: &TireParams| -> Vec<f64> {
        let mut f: Vec<f64> = ringtire::modal::modes(q, &op, &opts)
            .iter()
            .filter(|m| m.n == 1 && m.freq_hz < 300.0)
            .map(|m| m.freq_hz)
            .collect();
        f.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        f
    };
    let hub = n1(&p);
    let rigid = n1(&base);
    assert!(!hub.is_empty(), "no hub-compliant n = 1 mode below 300 Hz");
    let shift = rigid
        .iter()
        .map(|f| (f - hub[0]).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(
        shift > 4.0 * df,
        "lowest hub mode {} Hz too close to the rigid-hub modes {rigid:?}",
        hub[0]
    );
    for f in hub {
        assert!(
            peak_near(&amp, df, f).is_some(),
            "no spectral peak within {df} Hz of the hub-compliant n = 1 mode {f} Hz"
        );
    }
}

/// Static load through a compliant hub (`k_hub` = 1e6 N/m, of the order of the tyre's own
/// vertical stiffness): the hub spring and the tyre act in series. Lowering the hub by d gives a
/// load Fz_c with the rim lifted by Fz_c/k_hub, so a rigid-hub tyre lowered by d − Fz_c/k_hub
/// must carry the same load (to 0.5 %; measured 0.03 % after the 2 s hold, which the rim's bounce
/// on the soft hub spring needs: it is damped only through the tread and the ring damping). The compliant run also carries clearly less (< 80 %) than
/// the rigid one at the same d, and the undamped compliant hammer run conserves energy (1e-9).
#[test]
fn hub_compliance_acts_in_series_with_the_tyre() {
    use ringtire_sim::scenarios::static_deflection;
    let rigid = TireParams::gl073a();
    let mut soft = rigid.clone();
    let k_hub = 1e6;
    soft.set_symbol("k_hub", k_hub).unwrap();
    let mut cfg = SlaveConfig::default_for(soft.clone());
    cfg.harmonics = 8;
    let d = 0.03;
    let fz_c = static_deflection(cfg.clone(), &[d], 0.3, 2.0)
        .unwrap()
        .column("fz_hub_n")[0];
    cfg.params = rigid.clone();
    let fz_r = static_deflection(cfg.clone(), &[d], 0.3, 2.0)
        .unwrap()
        .column("fz_hub_n")[0];
    let fz_eq = static_deflection(cfg, &[d - fz_c / k_hub], 0.3, 2.0)
        .unwrap()
        .column("fz_hub_n")[0];
    assert!(
        fz_c > 1e3 && fz_c < 0.8 * fz_r,
        "Fz compliant {fz_c}, rigid {fz_r}"
    );
    assert!(
        (fz_eq - fz_c).abs() < 0.005 * fz_c,
        "series check: Fz compliant {fz_c} vs rigid at the tyre deflection {fz_eq}"
    );
    let mut hcfg = undamped(soft, 4);
    hcfg.damping_enabled = false;
    let e = ringtire_sim::scenarios::hammer(hcfg, 1.0, 1e-3, 0.5, 1e-3)
        .unwrap()
        .column("energy_j");
    let e0 = e[0];
    let drift = e.iter().map(|v| (v - e0).abs()).fold(0.0, f64::max);
    assert!(
        e0 > 0.0 && drift < 1e-9 * e0,
        "energy {e0} J drifts by {drift:e} J"
    );
}

/// A stiff hub tends to the rigid one. With `k_hub` = 1e10 N/m, or with only `k_hub_rot` set
/// (the translational stiffness then takes its 1e12 default), the hub is lowered smoothly to
/// 20 mm in 0.3 s and held 0.2 s in 1 ms communication steps:
/// - in the hold, Fz equals the rigid hub's to 0.2 % (series compliance Fz/k_hub ≤ 2 µm against
///   20 mm; measured 0.02 %);
/// - while the hub moves, the hub position is held over each step (zero-order hold, as an FMI
///   master gives it), so each step's jump Δz changes the rim's load by K̃_zz·Δz (K̃_zz: the
///   tyre's stiffness on the rim's vertical coordinate) and rings the nearly undamped
///   rim-on-hub mode with that force amplitude, whatever the hub stiffness. Fz stays within
///   2·K̃_zz·max Δz + 1 % of the rigid hub's (≈ 1.3 kN at 0.1 m/s and 1 ms here; with the old
///   absolute rim coordinate it grew with k_hub, to −33 MN at the 1e12 default).
///
/// A hub stiffness of 0 (which the core reads as a free rim; negative ones it refuses itself) is
/// refused, naming the field.
#[test]
fn stiff_hub_tends_to_the_rigid_hub() {
    let dt = 1e-3;
    let (tr, depth) = (0.3, 0.02);
    let z_at = |t: f64| -0.5 * depth * (1.0 - (std::f64::consts::PI * t.min(tr) / tr).cos());
    let run = |p: TireParams| -> (Vec<f64>, f64) {
        let mut cfg = SlaveConfig::default_for(p);
        cfg.harmonics = 8;
        let mut s = TireSlave::new(cfg).unwrap();
        let mut fz = Vec::new();
        for k in 0..500 {
            // half-cosine lowering with its velocity
            let t = (k + 1) as f64 * dt;
            s.inputs_mut().hub_z_m = z_at(t);
            s.inputs_mut().hub_vz_mps = (z_at(t + 1e-6) - z_at(t - 1e-6)) / 2e-6;
            s.do_step(k as f64 * dt, dt).unwrap();
            fz.push(s.outputs().fz_hub_n);
        }
        let b = s.block_matrices(1).unwrap();
        let iz = b
            .coords
            .iter()
            .position(|&(c, _)| c == Coord::WheelZ)
            .unwrap();
        (fz, b.k[iz * b.coords.len() + iz])
    };
    let (rigid, k_zz) = run(TireParams::gl073a());
    let scale = rigid[rigid.len() - 1];
    assert!(scale > 1e4, "rigid hub load {scale} N");
    let dz_max = (0..500)
        .map(|k| (z_at((k + 1) as f64 * dt) - z_at(k as f64 * dt)).abs())
        .fold(0.0, f64::max);
    let ramp_bound = 2.0 * k_zz * dz_max + 0.01 * scale;
    let mut stiff = TireParams::gl073a();
    stiff.set_symbol("k_hub", 1e10).unwrap();
    let mut rot_only = TireParams::gl073a();
    rot_only.set_symbol("k_hub_rot", 1e6).unwrap();
    for (name, p) in [("k_hub = 1e10", stiff), ("k_hub_rot only", rot_only)] {
        let (fz, _) = run(p);
        for (k, (a, b)) in fz.iter().zip(&rigid).enumerate() {
            let bound = if k >= 400 { 0.002 * scale } else { ramp_bound };
            assert!(
                (a - b).abs() <= bound,
                "{name}, step {k}: Fz {a} N vs rigid {b} N (bound {bound} N)"
            );
        }
    }
    for (sym, v) in [("k_hub", 0.0), ("k_hub_rot", 0.0)] {
        let mut p = TireParams::gl073a();
        p.set_symbol(sym, v).unwrap();
        match TireSlave::new(undamped(p, 4)) {
            Err(e) => assert!(e.to_string().contains(sym), "{sym}: {e}"),
            Ok(_) => panic!("{sym} = {v} accepted"),
        }
    }
}

/// Force in with a compliant hub: the hub is a massless point on the hub springs, so the rim's
/// motion is that of the rigid-hub run bit for bit and the reported hub position is offset by
/// exactly F/k_hub (here −20 kN / 1e6 N/m = −20 mm, to 1e-12 m).
#[test]
fn force_in_compliant_hub_offsets_the_hub_by_f_over_k() {
    use ringtire_sim::HubCoupling;
    let run = |p: TireParams| {
        let mut cfg = SlaveConfig::default_for(p);
        cfg.harmonics = 4;
        cfg.coupling = HubCoupling::ForceIn;
        let mut s = TireSlave::new(cfg).unwrap();
        for k in 0..200 {
            s.inputs_mut().hub_fz_n = -2e4 * ((k + 1) as f64 / 100.0).min(1.0);
            s.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        *s.outputs()
    };
    let rigid = run(TireParams::gl073a());
    let mut p = TireParams::gl073a();
    p.set_symbol("k_hub", 1e6).unwrap();
    let soft = run(p);
    assert_eq!(soft.fz_hub_n, rigid.fz_hub_n, "rim dynamics unchanged");
    let dz = soft.hub_z_m - rigid.hub_z_m;
    assert!((dz - (-2e4 / 1e6)).abs() < 1e-12, "hub offset {dz} m");
}

/// The non-uniformity is accepted standing and rejected, naming it, as soon as the wheel spins
/// (the point mass turns with the wheel: the fixed-frame matrices would be time-varying).
#[test]
fn spinning_nonuniformity_is_rejected_by_name() {
    let mut p = TireParams::gl073a();
    p.set_symbol("nu_m", 0.5).unwrap();
    let mut s = TireSlave::new(undamped(p, 4)).expect("standing non-uniform tyre");
    s.do_step(0.0, 1e-3).unwrap();
    s.inputs_mut().wheel_omega_radps = 10.0;
    let e = s.do_step(1e-3, 1e-3).unwrap_err();
    assert!(e.to_string().contains("nonuniformity"), "{e}");
}
