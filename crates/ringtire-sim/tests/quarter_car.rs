//! A vehicle master couples the tyre by motion in, force out, as a ride simulation does: a
//! quarter car (sprung 3000 kg, unsprung 400 kg, suspension 300 kN/m and 20 kN·s/m) whose
//! unsprung mass is the wheel centre; the master integrates its two masses by RK4 with the
//! tyre's Fz_hub held over each communication step and hands hub_z, hub_vz to the tyre.
//! GL073A at 0.8 MPa (N = 16), flat road and the bundled 10 × 20 mm cleat, 30 and 60 km/h,
//! communication steps 0.25 … 5 ms, Gauss-Seidel in both orders.
//!
//! Each run: the hub is lowered smoothly onto the road with the car held (0.25 s), the car is
//! released at its static position, the cleat's leading edge is reached at t = 0.6 s, the run
//! ends at 0.95 s.

use ringtire::params::TireParams;
use ringtire_sim::scenarios::free_rolling_omega;
use ringtire_sim::{Road, RoadProfile, SlaveConfig, TireSlave};
use std::path::Path;

const M_SPRUNG_KG: f64 = 3000.0;
const M_UNSPRUNG_KG: f64 = 400.0;
const K_SUSP_N_PER_M: f64 = 300e3;
const C_SUSP_NS_PER_M: f64 = 20e3;
const G_MPS2: f64 = 9.81;
const WEIGHT_N: f64 = (M_SPRUNG_KG + M_UNSPRUNG_KG) * G_MPS2;
/// Car held until here (s), cleat's leading edge under the wheel centre at T_CLEAT, end T_END.
const T_RELEASE: f64 = 0.25;
const T_CLEAT: f64 = 0.6;
const T_END: f64 = 0.95;
/// Leading edge of the bundled cleat (m of travel), see data/cleat_10x20mm.csv.
const CLEAT_AT_M: f64 = 2.0;
const STEPS_S: [f64; 5] = [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3];

/// Heights (m) and speeds (m/s) of the two masses; z_u is the wheel centre (hub_z).
#[derive(Clone, Copy, Debug)]
struct Car {
    z_s: f64,
    v_s: f64,
    z_u: f64,
    v_u: f64,
}

impl Car {
    /// Accelerations with the tyre force `fz` on the unsprung mass; the spring is preloaded by
    /// the sprung weight at z_s = z_u.
    fn rates(&self, fz: f64) -> [f64; 4] {
        let susp = K_SUSP_N_PER_M * (self.z_s - self.z_u) + C_SUSP_NS_PER_M * (self.v_s - self.v_u);
        [
            self.v_s,
            -susp / M_SPRUNG_KG,
            self.v_u,
            (susp - M_SPRUNG_KG * G_MPS2 + fz - M_UNSPRUNG_KG * G_MPS2) / M_UNSPRUNG_KG,
        ]
    }

    fn rk4(&self, fz: f64, h: f64) -> Car {
        let add = |c: &Car, d: &[f64; 4], s: f64| Car {
            z_s: c.z_s + s * d[0],
            v_s: c.v_s + s * d[1],
            z_u: c.z_u + s * d[2],
            v_u: c.v_u + s * d[3],
        };
        let k1 = self.rates(fz);
        let k2 = add(self, &k1, 0.5 * h).rates(fz);
        let k3 = add(self, &k2, 0.5 * h).rates(fz);
        let k4 = add(self, &k3, h).rates(fz);
        let mut d = [0.0; 4];
        for i in 0..4 {
            d[i] = (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
        }
        add(self, &d, h)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Order {
    /// tyre steps with the car's state at t, then the car with the tyre's force
    TyreFirst,
    /// car steps with the last force, then the tyre with the car's state at t + h
    CarFirst,
}

fn cleat_road() -> Road {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cleat_10x20mm.csv");
    Road::Profile(RoadProfile::from_csv_file(&p).expect("bundled cleat profile"))
}

fn config(road: Road) -> SlaveConfig {
    let mut c = SlaveConfig::default_for(TireParams::gl073a());
    c.road = road;
    c
}

/// Smooth 0 → 1 over `ramp` (half cosine).
fn smooth(t: f64, ramp: f64) -> f64 {
    if t >= ramp {
        1.0
    } else {
        0.5 - 0.5 * (std::f64::consts::PI * t / ramp).cos()
    }
}

/// Operating point of one speed: free-rolling spin and the hub height at which the rolling
/// tyre carries the car's weight (secant on the mean Fz of the hub-held tyre, 1 ms steps).
struct Op {
    speed_mps: f64,
    omega_radps: f64,
    z_static_m: f64,
}

fn operating_point(speed_mps: f64) -> Op {
    let omega = free_rolling_omega(&config(Road::Flat), speed_mps, 0.015).expect("spin");
    let fz_at = |z: f64| -> f64 {
        let mut s = TireSlave::new(config(Road::Flat)).unwrap();
        let (h, mut acc, mut n) = (1e-3, 0.0, 0);
        for k in 0..500 {
            let t = k as f64 * h;
            let i = s.inputs_mut();
            i.hub_x_m = speed_mps * t;
            i.hub_vx_mps = speed_mps;
            i.wheel_omega_radps = omega;
            i.hub_z_m = z * smooth(t, 0.2);
            s.do_step(s.time(), h).unwrap();
            if k >= 400 {
                acc += s.hub_outputs().fz_hub_n;
                n += 1;
            }
        }
        acc / n as f64
    };
    let (mut za, mut zb) = (-0.012, -0.018);
    let (mut fa, mut fb) = (fz_at(za) - WEIGHT_N, fz_at(zb) - WEIGHT_N);
    for _ in 0..4 {
        let zn = zb - fb * (zb - za) / (fb - fa);
        (za, fa) = (zb, fb);
        zb = zn;
        fb = fz_at(zb) - WEIGHT_N;
        if fb.abs() < 1e-4 * WEIGHT_N {
            break;
        }
    }
    Op {
        speed_mps,
        omega_radps: omega,
        z_static_m: zb,
    }
}

/// One coupled run: Ok((t, Fz) per step) or Err(the engine's message).
fn run(op: &Op, road: Road, h: f64, order: Order) -> Result<Vec<(f64, f64)>, String> {
    let mut s = TireSlave::new(config(road)).map_err(|e| e.to_string())?;
    let x_start = CLEAT_AT_M - op.speed_mps * T_CLEAT;
    let mut car = Car {
        z_s: op.z_static_m,
        v_s: 0.0,
        z_u: op.z_static_m,
        v_u: 0.0,
    };
    let mut fz = WEIGHT_N;
    let steps = (T_END / h).round() as usize;
    let mut out = Vec::with_capacity(steps);
    let tyre = |s: &mut TireSlave, car: &Car, k: usize| -> Result<f64, String> {
        let t = k as f64 * h;
        let i = s.inputs_mut();
        i.hub_x_m = x_start + op.speed_mps * t;
        i.hub_vx_mps = op.speed_mps;
        i.wheel_omega_radps = op.omega_radps;
        i.hub_z_m = car.z_u;
        i.hub_vz_mps = car.v_u;
        // the master forms its time as k·h (its steps differ from h by round-off)
        s.do_step(t, (k + 1) as f64 * h - t)
            .map_err(|e| e.to_string())?;
        Ok(s.hub_outputs().fz_hub_n)
    };
    for k in 0..steps {
        let t = k as f64 * h;
        if t + 0.5 * h < T_RELEASE {
            // car held at its static position while the hub is lowered onto the road
            let held = Car {
                z_u: op.z_static_m * smooth(t, 0.2),
                v_u: 0.0,
                ..car
            };
            fz = tyre(&mut s, &held, k)?;
        } else {
            match order {
                Order::TyreFirst => {
                    fz = tyre(&mut s, &car, k)?;
                    car = car.rk4(fz, h);
                }
                Order::CarFirst => {
                    car = car.rk4(fz, h);
                    fz = tyre(&mut s, &car, k)?;
                }
            }
        }
        out.push(((k + 1) as f64 * h, fz));
    }
    Ok(out)
}

fn mean_in(tr: &[(f64, f64)], a: f64, b: f64) -> f64 {
    let v: Vec<f64> = tr
        .iter()
        .filter(|(t, _)| *t > a && *t <= b)
        .map(|p| p.1)
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

fn max_in(tr: &[(f64, f64)], a: f64, b: f64) -> f64 {
    tr.iter()
        .filter(|(t, _)| *t > a && *t <= b)
        .fold(f64::NEG_INFINITY, |m, p| m.max(p.1))
}

/// Largest |Fz − W| in (a, b].
fn swing_in(tr: &[(f64, f64)], a: f64, b: f64) -> f64 {
    tr.iter()
        .filter(|(t, _)| *t > a && *t <= b)
        .fold(0.0f64, |m, p| m.max((p.1 - WEIGHT_N).abs()))
}

/// Bounded, decaying and back at the weight: the largest |Fz| after the release stays within
/// 3 W (the cleat adds ~10 % of W at these speeds; a diverging coupling reaches 1e6-1e98 N);
/// the swing |Fz − W| over the last 0.1 s is below half of that in the 0.1 s after the cleat
/// (the wheel hop, ~10 Hz at ζ ≈ 0.4, decays by e⁻⁵ in 0.2 s and the sprung motion, ~1.6 Hz at
/// ζ ≈ 0.3, by 0.55; a coupling that feeds energy in grows instead); the mean over the last 0.1 s is within 3 % of W.
fn assert_stable(tr: &[(f64, f64)], what: &str) {
    let (after, last) = (
        swing_in(tr, T_CLEAT, T_CLEAT + 0.1),
        swing_in(tr, T_END - 0.1, T_END),
    );
    assert!(
        last <= 0.5 * after.max(0.002 * WEIGHT_N),
        "{what}: swing |Fz - W| {last:.1} N over the last 0.1 s vs {after:.1} N after the cleat"
    );
    let worst = tr
        .iter()
        .filter(|(t, _)| *t > T_RELEASE)
        .fold(0.0f64, |m, p| m.max(p.1.abs()));
    assert!(
        tr.iter().all(|p| p.1.is_finite()) && worst < 3.0 * WEIGHT_N,
        "{what}: |Fz| reached {worst:.4e} N (weight {WEIGHT_N:.0} N)"
    );
    let end = mean_in(tr, T_END - 0.1, T_END);
    assert!(
        (end / WEIGHT_N - 1.0).abs() < 0.03,
        "{what}: mean Fz over the last 0.1 s {end:.1} N vs weight {WEIGHT_N:.1} N"
    );
}

#[test]
fn quarter_car_is_stable_and_converges_at_common_step_sizes() {
    for speed_kmh in [30.0, 60.0] {
        let op = operating_point(speed_kmh / 3.6);
        println!(
            "{speed_kmh} km/h: free-rolling spin {:.4} rad/s, static hub z {:.5} m",
            op.omega_radps, op.z_static_m
        );
        println!("  order      h_ms  static_Fz/W-1  cleat_peak_N  peak-W_N");
        let mut peaks = Vec::new();
        for &h in &STEPS_S {
            // both orders are the same sequence of exchanges, shifted by one step: the second
            // only where the step is coarse enough for that shift to matter
            let orders: &[Order] = if h >= 1e-3 {
                &[Order::TyreFirst, Order::CarFirst]
            } else {
                &[Order::TyreFirst]
            };
            for &order in orders {
                let what = format!("{speed_kmh} km/h, h = {} ms, {order:?}", h * 1e3);
                let flat = run(&op, Road::Flat, h, order);
                let cleat = run(&op, cleat_road(), h, order);
                let (flat, cleat) = match (flat, cleat) {
                    (Ok(f), Ok(c)) => (f, c),
                    (f, c) => {
                        // refused: allowed only above 2 ms, and the message names the step
                        let m = f.err().or(c.err()).unwrap();
                        println!("  {order:?} {:5.2} refused: {m}", h * 1e3);
                        assert!(h > 2.0e-3, "{what}: refused: {m}");
                        assert!(
                            m.contains("step"),
                            "{what}: message must name the step: {m}"
                        );
                        continue;
                    }
                };
                // static: the rolling tyre carries the weight (the car released at its static
                // position, found to 1e-4 W: any bias of the coupled force shows here)
                let stat = mean_in(&flat, T_CLEAT - 0.2, T_CLEAT) / WEIGHT_N - 1.0;
                assert!(stat.abs() < 0.005, "{what}: static Fz/W - 1 = {stat:.5}");
                assert_stable(&flat, &format!("{what}, flat"));
                let peak = max_in(&cleat, T_CLEAT - 0.05, T_END);
                println!(
                    "  {order:?} {:5.2}  {stat:+.5}  {peak:.1}  {:.1}  swing after cleat {:.1} N, at the end {:.1} N",
                    h * 1e3,
                    peak - WEIGHT_N,
                    swing_in(&cleat, T_CLEAT, T_CLEAT + 0.1),
                    swing_in(&cleat, T_END - 0.1, T_END)
                );
                assert_stable(&cleat, &format!("{what}, cleat"));
                if order == Order::TyreFirst && h <= 2.0e-3 {
                    peaks.push((h, peak - WEIGHT_N));
                }
            }
        }
        // convergence of the cleat's dynamic load (peak − W) with the step: the coupling error
        // is first order in h (force held over the step, hub motion ramped), so the deviation from the
        // finest step at 2 ms is larger than at 0.5 ms, and at ≤ 1 ms within 5 % of the dynamic load.
        let fine = peaks[0].1;
        let dev = |i: usize| (peaks[i].1 - fine).abs();
        println!(
            "  cleat dynamic load vs 0.25 ms: {:?}",
            (1..peaks.len())
                .map(|i| (peaks[i].0 * 1e3, dev(i)))
                .collect::<Vec<_>>()
        );
        assert!(
            fine > 0.02 * WEIGHT_N,
            "the cleat must load the tyre: {fine:.1} N"
        );
        assert!(
            dev(3) > dev(1),
            "deviation at 2 ms {} vs at 0.5 ms {}",
            dev(3),
            dev(1)
        );
        for (i, (h, p)) in peaks.iter().enumerate().take(3).skip(1) {
            assert!(
                dev(i) < 0.05 * fine,
                "h = {} ms: dynamic load {p} vs {fine}",
                h * 1e3
            );
        }
    }
}

/// A master that applies the tyre's force one step late (Jacobi: car and tyre both step from
/// the state at t) at 5 ms over the cleat: the extra step of delay on the stiff tyre is a
/// negative damping the suspension cannot absorb, and the loop runs away (the coupling, not the
/// tyre: no engine can fix a master's delay). The engine must refuse the step with
/// `SimError::Diverged` naming the step and the bound, and stay at the state of that step's
/// start (bit-identical to a clone taken before it, and stepping on from there as the clone
/// does).
#[test]
fn runaway_is_refused_and_rolled_back() {
    let op = operating_point(30.0 / 3.6);
    let h = 5e-3;
    let mut s = TireSlave::new(config(cleat_road())).unwrap();
    let x_start = CLEAT_AT_M - op.speed_mps * T_CLEAT;
    let mut car = Car {
        z_s: op.z_static_m,
        v_s: 0.0,
        z_u: op.z_static_m,
        v_u: 0.0,
    };
    let mut fz = WEIGHT_N;
    for k in 0..(3.0 / h) as usize {
        let t = k as f64 * h;
        let held = t + 0.5 * h < T_RELEASE;
        let hub = if held {
            Car {
                z_u: op.z_static_m * smooth(t, 0.2),
                v_u: 0.0,
                ..car
            }
        } else {
            car
        };
        let i = s.inputs_mut();
        i.hub_x_m = x_start + op.speed_mps * t;
        i.hub_vx_mps = op.speed_mps;
        i.wheel_omega_radps = op.omega_radps;
        i.hub_z_m = hub.z_u;
        i.hub_vz_mps = hub.v_u;
        let mut before = s.clone();
        match s.do_step(t, h) {
            Ok(()) => {
                if !held {
                    car = car.rk4(fz, h);
                }
                fz = s.hub_outputs().fz_hub_n;
            }
            Err(e) => {
                let m = e.to_string();
                println!("refused at t = {t} s: {m}");
                assert!(matches!(e, ringtire_sim::SimError::Diverged { .. }), "{m}");
                assert!(
                    m.contains(&format!("step from t = {t} s")) && m.contains("exceeds"),
                    "{m}"
                );
                assert_eq!(s.time(), before.time());
                assert_eq!(s.hub_outputs(), before.hub_outputs());
                assert_eq!(s.state(), before.state());
                // both continue alike (a shorter step from the kept state: the same result,
                // refused or not, and the same outputs)
                let (ra, rb) = (s.do_step(t, 1e-3), before.do_step(t, 1e-3));
                assert_eq!(ra, rb);
                assert_eq!(s.time(), before.time());
                assert_eq!(s.hub_outputs(), before.hub_outputs());
                return;
            }
        }
    }
    panic!("the Jacobi loop at 5 ms did not run away within 3 s (last Fz {fz:.4e} N)");
}
