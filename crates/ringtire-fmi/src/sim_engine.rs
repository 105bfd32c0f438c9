//! The shipped engine: [`Engine`] for `ringtire_sim::TireSlave` (the Sim contract of
//! docs/ARCHITECTURE.md). Field-by-field mapping only; no physics here.

use crate::engine::{Engine, EngineError, HubOutputs, Inputs, Outputs, Sensor, Setup, StepError};
use crate::variables::InputField as I;
use ringtire::params::TireParams;
use ringtire_sim::{
    ContactParams, HubCoupling, HubRates, Road, RoadProfile, SimError, SlaveConfig, SlaveInputs,
    TireSlave,
};

/// `ringtire_sim::TireSlave` behind the FMI layer. `Clone` is the FMU state snapshot.
#[derive(Clone)]
pub struct SimEngine {
    slave: TireSlave,
}

impl SimEngine {
    /// The wrapped slave (read-only), e.g. for comparisons in tests.
    pub fn slave(&self) -> &TireSlave {
        &self.slave
    }
}

/// The `SlaveConfig` the FMU builds from its fixed parameters (public so tests and the
/// reference generator drive `TireSlave` exactly as the FMU does).
pub fn slave_config(s: &Setup<TireParams>) -> Result<SlaveConfig, EngineError> {
    let mut cfg = SlaveConfig::default_for(s.params.clone());
    cfg.harmonics = usize::try_from(s.harmonics)
        .map_err(|_| format!("harmonics = {} must be >= 0", s.harmonics))?;
    cfg.internal_step_s = s.internal_step_s;
    cfg.coupling = match s.hub_coupling {
        0 => HubCoupling::MotionIn,
        1 => HubCoupling::ForceIn,
        k => {
            return Err(format!(
                "hub_coupling = {k}: must be 0 (motion in) or 1 (force in)"
            ));
        }
    };
    cfg.contact = ContactParams {
        enabled: s.contact_enabled,
        tread_stiffness_n_per_m2: s.tread_stiffness_n_per_m2,
        tread_damping_ns_per_m2: s.tread_damping_ns_per_m2,
        friction_mu: s.friction_mu,
        slip_regularisation_mps: s.slip_regularisation_mps,
        points: usize::try_from(s.contact_points)
            .map_err(|_| format!("contact_points = {} must be >= 0", s.contact_points))?,
        window_half_angle_rad: s.window_half_angle_rad,
        // the FMU exposes no tread shear parameter: the engine's default
        ..ContactParams::default()
    };
    cfg.road = match &s.road_file {
        None => Road::Flat,
        Some(p) => Road::Profile(
            RoadProfile::from_csv_file(p).map_err(|e| format!("road_profile_file: {e}"))?,
        ),
    };
    cfg.sensor_angles_rad = s.sensor_angles_rad;
    cfg.belt_load_angle_rad = s.belt_load_angle_rad;
    cfg.belt_load_half_width_rad = s.belt_load_half_width_rad;
    cfg.damping_enabled = s.damping_enabled;
    Ok(cfg)
}

/// FMU input vector → `SlaveInputs`.
pub fn slave_inputs(u: &Inputs) -> SlaveInputs {
    SlaveInputs {
        hub_x_m: u[I::HubX as usize],
        hub_z_m: u[I::HubZ as usize],
        hub_vx_mps: u[I::HubVx as usize],
        hub_vz_mps: u[I::HubVz as usize],
        wheel_omega_radps: u[I::WheelOmega as usize],
        hub_fx_n: u[I::HubFx as usize],
        hub_fz_n: u[I::HubFz as usize],
        hub_my_nm: u[I::HubMy as usize],
        belt_load_radial_n: u[I::BeltLoadRadial as usize],
        belt_load_tangential_n: u[I::BeltLoadTangential as usize],
        road_height_m: u[I::RoadHeight as usize],
        road_slope_rad: u[I::RoadSlope as usize],
        inflation_pressure_pa: u[I::InflationPressure as usize],
    }
}

impl Engine for SimEngine {
    type Params = TireParams;
    fn default_params() -> TireParams {
        TireParams::gl073a()
    }
    fn load_params(path: &std::path::Path) -> Result<TireParams, EngineError> {
        TireParams::from_toml_file(path).map_err(|e| e.to_string())
    }
    fn params_from_str(text: &str) -> Result<TireParams, EngineError> {
        TireParams::from_toml_str(text).map_err(|e| e.to_string())
    }
    fn params_to_string(p: &TireParams) -> String {
        p.to_toml_string()
    }
    fn get_param(p: &TireParams, symbol: &str) -> Result<f64, EngineError> {
        p.get_symbol(symbol).map_err(|e| e.to_string())
    }
    fn set_param(p: &mut TireParams, symbol: &str, value: f64) -> Result<(), EngineError> {
        p.set_symbol(symbol, value).map_err(|e| e.to_string())
    }
    fn check_pressure(p: &TireParams, pressure_pa: f64) -> Result<(), EngineError> {
        p.check_pressure(pressure_pa).map_err(|e| e.to_string())
    }
    fn input_limits(p: &TireParams) -> Option<crate::engine::InputLimits> {
        Some(crate::engine::InputLimits {
            belt_radius_m: p.geometry.belt_radius_m,
            section_height_m: p.limits.section_height_m,
            speed_rating_mps: p.limits.speed_rating_mps,
        })
    }
    fn build(s: &Setup<TireParams>) -> Result<Self, EngineError> {
        let slave = TireSlave::new(slave_config(s)?).map_err(|e| e.to_string())?;
        Ok(SimEngine { slave })
    }
    fn step(&mut self, u: &Inputs, rates: &Inputs, t: f64, h: f64) -> Result<(), StepError> {
        // the hub motion ramps in the engine (a first-order hold with hub_vz by default, with
        // the derivatives where given); every other input is held at the mean of its ramp over
        // the step, u + u'·h/2 (exact for the impulse of a load)
        let ramped = [I::HubX as usize, I::HubZ as usize, I::HubVz as usize];
        let mut held = *u;
        for (k, (x, r)) in held.iter_mut().zip(rates).enumerate() {
            if !ramped.contains(&k) {
                *x += r * 0.5 * h;
            }
        }
        let given = |k: I| Some(rates[k as usize]).filter(|r| *r != 0.0);
        self.slave.set_hub_rates(HubRates {
            hub_z_mps: given(I::HubZ),
            hub_vz_mps2: rates[I::HubVz as usize],
            hub_x_mps: given(I::HubX),
        });
        // a rejected step keeps the inputs of the state (a later FMU state save must not carry
        // the rejected ones)
        let prev = *self.slave.inputs();
        *self.slave.inputs_mut() = slave_inputs(&held);
        self.slave.do_step(t, h).map_err(|e| {
            *self.slave.inputs_mut() = prev;
            match e {
                SimError::Diverged { .. } => StepError::Diverged(e.to_string()),
                _ => StepError::Rejected(e.to_string()),
            }
        })
    }
    fn hub_outputs(&self) -> HubOutputs {
        let h = self.slave.hub_outputs();
        HubOutputs {
            fx_hub_n: h.fx_hub_n,
            fz_hub_n: h.fz_hub_n,
            my_hub_nm: h.my_hub_nm,
            hub_x_m: h.hub_x_m,
            hub_z_m: h.hub_z_m,
            hub_vx_mps: h.hub_vx_mps,
            hub_vz_mps: h.hub_vz_mps,
            deflection_m: h.deflection_m,
        }
    }
    fn outputs(&mut self) -> Outputs {
        let o = self.slave.outputs();
        let mut out = Outputs {
            fx_hub_n: o.fx_hub_n,
            fz_hub_n: o.fz_hub_n,
            my_hub_nm: o.my_hub_nm,
            hub_x_m: o.hub_x_m,
            hub_z_m: o.hub_z_m,
            hub_vx_mps: o.hub_vx_mps,
            hub_vz_mps: o.hub_vz_mps,
            contact_length_m: o.contact_length_m,
            contact_center_m: o.contact_center_m,
            deflection_m: o.deflection_m,
            total_energy_j: o.total_energy_j,
            effective_rolling_radius_m: o.effective_rolling_radius_m,
            longitudinal_slip: o.longitudinal_slip,
            contact_point_x_m: o.contact_point_x_m,
            contact_point_z_m: o.contact_point_z_m,
            sensors: [Sensor::default(); 16],
        };
        for (d, s) in out.sensors.iter_mut().zip(o.sensors.iter()) {
            *d = Sensor {
                belt_ur: s.belt_ur_m,
                belt_ut: s.belt_ut_m,
                belt_vr: s.belt_vr_mps,
                belt_ar: s.belt_ar_mps2,
                side_ur: s.side_ur_m,
                side_ut: s.side_ut_m,
            };
        }
        out
    }
    fn time(&self) -> f64 {
        self.slave.time()
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        self.slave.serialize_state(out);
    }
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), EngineError> {
        self.slave
            .deserialize_state(bytes)
            .map_err(|e| e.to_string())
    }
    fn reset(&mut self) {
        self.slave.reset();
    }
}
