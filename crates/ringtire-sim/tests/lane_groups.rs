//! The lane-wise group step (harmonics side by side in vector lanes) equals the per-block step:
//! bit for bit for a standing tyre (the groups keep every block's operation order), to
//! round-off when rolling (the slip rate w is gathered from spin-dependent rows of V there).

use ringtire::params::TireParams;
use ringtire_sim::{HubCoupling, Kernels, SlaveConfig, SlaveOutputs, TireSlave};

fn out_vec(o: &SlaveOutputs) -> Vec<f64> {
    let mut v = vec![
        o.fx_hub_n,
        o.fz_hub_n,
        o.my_hub_nm,
        o.contact_length_m,
        o.total_energy_j,
    ];
    for s in &o.sensors {
        v.extend([s.belt_ur_m, s.belt_vr_mps, s.belt_ar_mps2, s.side_ur_m]);
    }
    v
}

/// Outputs of `steps` communication steps of 1 ms (hub pushed 15 mm into the road, rolling at
/// `v` m/s), grouped or not.
fn run(n: usize, coupling: HubCoupling, v: f64, k: Kernels, groups: bool) -> Vec<Vec<f64>> {
    let mut cfg = SlaveConfig::default_for(TireParams::gl073a());
    cfg.harmonics = n;
    cfg.coupling = coupling;
    let mut s = TireSlave::new(cfg).unwrap();
    s.set_kernels(k);
    s.set_lane_groups(groups);
    if groups && coupling == HubCoupling::MotionIn {
        // n = 1 joins the wide group, n ≥ 2 the others
        assert_eq!(s.lane_grouped_blocks(), n, "N = {n}");
    }
    if !groups {
        assert_eq!(s.lane_grouped_blocks(), 0);
    }
    let mut rows = Vec::new();
    for k in 0..120 {
        let t = s.time();
        let i = s.inputs_mut();
        i.hub_x_m = v * t;
        i.hub_vx_mps = v;
        i.hub_z_m = -0.015 * ((k + 1) as f64 / 40.0).min(1.0);
        i.hub_fz_n = -4000.0;
        i.wheel_omega_radps = v / 0.65;
        s.do_step(t, 1e-3).unwrap();
        rows.push(out_vec(s.outputs()));
    }
    rows
}

#[test]
fn groups_match_blocks_alone() {
    for k in [Kernels::Baseline, Kernels::available()] {
        for n in [2, 9, 16] {
            for coupling in [HubCoupling::MotionIn, HubCoupling::ForceIn] {
                // standing: bit for bit
                let (a, b) = (
                    run(n, coupling, 0.0, k, true),
                    run(n, coupling, 0.0, k, false),
                );
                assert_eq!(a, b, "standing, N = {n}, {coupling:?}, {k:?}");
                // rolling: round-off, relative to each output's range
                let (a, b) = (
                    run(n, coupling, 8.0, k, true),
                    run(n, coupling, 8.0, k, false),
                );
                for j in 0..a[0].len() {
                    let range = a.iter().map(|r| r[j].abs()).fold(1e-30, f64::max);
                    for (ra, rb) in a.iter().zip(&b) {
                        assert!(
                            (ra[j] - rb[j]).abs() <= 1e-9 * range,
                            "rolling, N = {n}, {coupling:?}, {k:?}, output {j}: {} vs {}",
                            ra[j],
                            rb[j]
                        );
                    }
                }
            }
        }
    }
}
