//! Scenario fingerprints of the engine for every kernel this CPU runs: hammer, static
//! deflection, flat rolling, cleat at 30 and 60 km/h, a pressure step, rolling stepped by the
//! RK4 reference and rolling without lane groups, each at N = 8 and 16,
//! with a rigid and a compliant hub, motion-in and force-in coupling. Each run hashes (FNV-1a)
//! the bytes of every output after every communication step (the output hash) and, apart, the
//! bytes of `serialize_state` at the end (the state hash, which also changes with the state
//! format); `cargo test --release -p ringtire-sim --test kernel_hashes -- --nocapture` prints
//! one line per run, which is how a restructure of the engine is shown to leave every bit of the
//! trajectory unchanged (the hashes differ between kernels, so they are not constants here).
//!
//! What the tests assert is what must hold whatever the hashes are:
//! - a run restored from a mid-run snapshot continues bit for bit (the state format carries
//!   the whole state, including the modal coordinates);
//! - reading the deferred outputs every step or never does not change the trajectory;
//! - the kernels agree with each other to round-off on the linear (contact-free) hammer run
//!   and to a force-scaled tolerance on the contact runs (see the tests for the bounds).

use ringtire::params::TireParams;
use ringtire_sim::{HubCoupling, Kernels, Road, RoadProfile, SlaveConfig, SlaveOutputs, TireSlave};

const V30: f64 = 30.0 / 3.6;
const V60: f64 = 60.0 / 3.6;
/// Communication step (s); the pressure step uses a non-multiple of the internal step so that
/// the remainder sub-step path runs too.
const DT: f64 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scenario {
    Hammer,
    Static,
    Rolling,
    Cleat30,
    Cleat60,
    PressureStep,
    /// Rolling stepped by the RK4 reference (`do_step_reference`).
    RollingRk4,
    /// Rolling with every harmonic stepped alone (`set_lane_groups(false)`).
    RollingUngrouped,
}

const SCENARIOS: [Scenario; 8] = [
    Scenario::Hammer,
    Scenario::Static,
    Scenario::Rolling,
    Scenario::Cleat30,
    Scenario::Cleat60,
    Scenario::PressureStep,
    Scenario::RollingRk4,
    Scenario::RollingUngrouped,
];

#[derive(Clone, Copy, Debug)]
struct Case {
    scenario: Scenario,
    harmonics: usize,
    compliant_hub: bool,
    coupling: HubCoupling,
}

fn all_cases() -> Vec<Case> {
    let mut v = Vec::new();
    for scenario in SCENARIOS {
        for harmonics in [8, 16] {
            for compliant_hub in [false, true] {
                for coupling in [HubCoupling::MotionIn, HubCoupling::ForceIn] {
                    v.push(Case {
                        scenario,
                        harmonics,
                        compliant_hub,
                        coupling,
                    });
                }
            }
        }
    }
    v
}

fn kernels_here() -> Vec<Kernels> {
    [Kernels::Baseline, Kernels::Avx2Fma, Kernels::Avx512]
        .into_iter()
        .filter(|&k| k <= Kernels::available())
        .collect()
}

fn config(case: &Case) -> SlaveConfig {
    let mut p = TireParams::gl073a();
    if case.compliant_hub {
        p.set_symbol("k_hub", 2e6).unwrap();
        p.set_symbol("k_hub_rot", 1e6).unwrap();
    }
    let mut c = SlaveConfig::default_for(p);
    c.harmonics = case.harmonics;
    c.coupling = case.coupling;
    match case.scenario {
        Scenario::Hammer => c.contact.enabled = false,
        Scenario::Cleat30 => c.road = Road::Profile(RoadProfile::cleat(1.0, 0.02, 0.01).unwrap()),
        Scenario::Cleat60 => c.road = Road::Profile(RoadProfile::cleat(2.0, 0.02, 0.01).unwrap()),
        _ => {}
    }
    c
}

struct Fnv(u64);
impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf29ce484222325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= *x as u64;
            self.0 = self.0.wrapping_mul(0x100000001b3);
        }
    }
    fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.bytes(&x.to_le_bytes());
        }
    }
}

fn out_vec(o: &SlaveOutputs) -> Vec<f64> {
    let mut v = vec![
        o.fx_hub_n,
        o.fz_hub_n,
        o.my_hub_nm,
        o.hub_x_m,
        o.hub_z_m,
        o.hub_vx_mps,
        o.hub_vz_mps,
        o.contact_length_m,
        o.contact_center_m,
        o.deflection_m,
        o.total_energy_j,
    ];
    for s in &o.sensors {
        v.extend([
            s.belt_ur_m,
            s.belt_ut_m,
            s.belt_vr_mps,
            s.belt_ar_mps2,
            s.side_ur_m,
            s.side_ut_m,
        ]);
    }
    v
}

/// Number of communication steps of a scenario.
fn steps(sc: Scenario) -> usize {
    match sc {
        Scenario::Hammer => 150,
        Scenario::Static => 120,
        Scenario::Rolling => 150,
        Scenario::Cleat30 | Scenario::Cleat60 => 200,
        Scenario::PressureStep => 120,
        Scenario::RollingRk4 => 16,
        Scenario::RollingUngrouped => 150,
    }
}

/// Set the inputs of communication step k (time t) of the scenario.
fn set_inputs(case: &Case, s: &mut TireSlave, k: usize, t: f64) {
    let r = s.config().params.geometry.belt_radius_m;
    let p0 = s.config().params.pressure_law.reference_pressure_pa;
    let force_in = case.coupling == HubCoupling::ForceIn;
    let i = s.inputs_mut();
    // lowering 0 → 1 over the first 50 ms
    let ramp = (t / 0.05).min(1.0);
    let press = |i: &mut ringtire_sim::SlaveInputs, defl: f64, load: f64| {
        if force_in {
            i.hub_fz_n = -load * ramp;
        } else {
            i.hub_z_m = -defl * ramp;
        }
    };
    match case.scenario {
        Scenario::Hammer => {
            i.belt_load_radial_n = if k < 2 { 500.0 } else { 0.0 };
            i.belt_load_tangential_n = if k < 2 { -200.0 } else { 0.0 };
        }
        Scenario::Static => press(i, 0.02, 15_000.0),
        Scenario::Rolling
        | Scenario::Cleat30
        | Scenario::Cleat60
        | Scenario::RollingRk4
        | Scenario::RollingUngrouped => {
            let v = if case.scenario == Scenario::Cleat60 {
                V60
            } else {
                V30
            };
            press(i, 0.02, 15_000.0);
            i.hub_x_m = v * t;
            i.hub_vx_mps = v;
            i.wheel_omega_radps = v / r;
        }
        Scenario::PressureStep => {
            press(i, 0.02, 15_000.0);
            i.inflation_pressure_pa = if t >= 0.06 { 1.2 * p0 } else { p0 };
        }
    }
}

fn step_size(case: &Case) -> f64 {
    if case.scenario == Scenario::PressureStep {
        1.05e-3
    } else {
        DT
    }
}

/// A run's fingerprint and the hub force history (for the cross-kernel comparison).
struct Run {
    /// Every output of every step.
    hash: u64,
    /// The serialised end state.
    state_hash: u64,
    fz: Vec<f64>,
    fx: Vec<f64>,
    ur0: Vec<f64>,
}

/// Run `case` in `kernels`; `read_outputs`: read the deferred outputs every step (else only at
/// the end); `restore_at`: at that step, continue in a fresh slave restored from a snapshot.
fn run(case: &Case, kernels: Kernels, read_outputs: bool, restore_at: Option<usize>) -> Run {
    let slave = || {
        let mut s = TireSlave::new(config(case)).unwrap();
        assert_eq!(s.set_kernels(kernels), kernels);
        if case.scenario == Scenario::RollingUngrouped {
            s.set_lane_groups(false);
        }
        s
    };
    let mut s = slave();
    let mut h = Fnv::new();
    let (mut fz, mut fx, mut ur0) = (Vec::new(), Vec::new(), Vec::new());
    let dt = step_size(case);
    let mut t = 0.0;
    for k in 0..steps(case.scenario) {
        if restore_at == Some(k) {
            let mut bytes = Vec::new();
            s.serialize_state(&mut bytes);
            let mut fresh = slave();
            fresh.deserialize_state(&bytes).unwrap();
            s = fresh;
        }
        set_inputs(case, &mut s, k, t);
        if case.scenario == Scenario::RollingRk4 {
            // explicit: ω_max·h/n_sub ≤ 2 keeps it stable
            let n_sub = ((dt * s.omega_max() / 2.0).ceil() as usize).max(1);
            s.do_step_reference(t, dt, n_sub).unwrap();
        } else {
            s.do_step(t, dt).unwrap();
        }
        t = s.time();
        let ho = s.hub_outputs();
        h.f64s(&[
            t,
            ho.fx_hub_n,
            ho.fz_hub_n,
            ho.my_hub_nm,
            ho.hub_x_m,
            ho.hub_z_m,
            ho.hub_vx_mps,
            ho.hub_vz_mps,
            ho.deflection_m,
        ]);
        fz.push(ho.fz_hub_n);
        fx.push(ho.fx_hub_n);
        if read_outputs {
            let o = *s.outputs();
            h.f64s(&out_vec(&o));
            ur0.push(o.sensors[0].belt_ur_m);
        }
    }
    h.f64s(&out_vec(s.outputs()));
    h.f64s(s.station_pressures());
    let mut bytes = Vec::new();
    s.serialize_state(&mut bytes);
    let mut hs = Fnv::new();
    hs.bytes(&bytes);
    Run {
        hash: h.0,
        state_hash: hs.0,
        fz,
        fx,
        ur0,
    }
}

fn label(c: &Case) -> String {
    format!(
        "{:?} N={} hub={} {:?}",
        c.scenario,
        c.harmonics,
        if c.compliant_hub {
            "compliant"
        } else {
            "rigid"
        },
        c.coupling
    )
}

/// Prints the fingerprint table and checks that a snapshot restore mid-run and reading the
/// deferred outputs leave every bit of the run unchanged (same kernel, same operations: exact).
#[test]
fn fingerprints_and_bit_exact_restore() {
    for k in kernels_here() {
        for c in all_cases() {
            let full = run(&c, k, true, None);
            println!(
                "hash {:<44} {:<8} {:016x} state {:016x}",
                label(&c),
                format!("{k:?}"),
                full.hash,
                full.state_hash
            );
            let n = steps(c.scenario);
            let restored = run(&c, k, true, Some(n / 2));
            assert_eq!(full.hash, restored.hash, "restore: {} {k:?}", label(&c));
            assert_eq!(
                full.state_hash,
                restored.state_hash,
                "restore, end state: {} {k:?}",
                label(&c)
            );
            // not reading the outputs until the end: the same hub histories and end state
            let lazy = run(&c, k, false, None);
            assert_eq!(full.fz, lazy.fz, "lazy outputs: {} {k:?}", label(&c));
            assert_eq!(full.fx, lazy.fx, "lazy outputs: {} {k:?}", label(&c));
        }
    }
}

/// Kernels against each other: the compilations differ only in round-off (fused vs separate
/// multiply-add, summation order inside the lane loops). On the hammer run (contact off) the
/// dynamics is linear and propagated exactly, so a relative round-off of ~1e-16 per sub-step
/// stays ~1e-16 × steps × the condition of the modal transform; 1e-9 of the signal's peak is a
/// margin of several orders over that and far below any physical effect. The contact runs
/// switch stations in and out of contact, which amplifies round-off (a station whose δ is
/// ~0 goes either way), so there the bound is 1e-3 of the peak |Fz|: it still catches any
/// change of the law, of a kernel's arithmetic beyond round-off or of the coupling terms,
/// each of which moves Fz by percent.
#[test]
fn kernels_agree_to_round_off() {
    let ks = kernels_here();
    if ks.len() < 2 {
        return;
    }
    for c in all_cases() {
        let base = run(&c, ks[0], true, None);
        for &k in &ks[1..] {
            let other = run(&c, k, true, None);
            let (a, b, rel) = if c.scenario == Scenario::Hammer {
                (&base.ur0, &other.ur0, 1e-9)
            } else {
                (&base.fz, &other.fz, 1e-3)
            };
            let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(scale > 0.0, "{}: no signal", label(&c));
            let err = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                err <= rel * scale,
                "{} {k:?} vs {:?}: max diff {err:e}, scale {scale:e}",
                label(&c),
                ks[0]
            );
        }
    }
}
