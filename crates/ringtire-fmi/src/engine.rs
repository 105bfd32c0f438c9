//! The small engine interface the FMI layer drives, so the state machine can be tested against
//! any engine. The shipped FMU implements it for `ringtire_sim::TireSlave` (`crate::sim_engine`).

use crate::variables::{N_INPUTS, N_SENSORS};
use std::path::PathBuf;

/// Per-step inputs, SI units, indexed by `InputField as usize` (mirrors `ringtire_sim::SlaveInputs`).
pub type Inputs = [f64; N_INPUTS];

/// Per-sensor outputs (mirrors `ringtire_sim::SensorOutputs`): belt_ur (m), belt_ut (m),
/// belt_vr (m/s), belt_ar (m/s²), side_ur (m), side_ut (m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensor {
    pub belt_ur: f64,
    pub belt_ut: f64,
    pub belt_vr: f64,
    pub belt_ar: f64,
    pub side_ur: f64,
    pub side_ut: f64,
}

/// Outputs (mirrors `ringtire_sim::SlaveOutputs`). Hub forces are what the tyre exerts ON the
/// wheel centre, wheel-centre frame, X forward, Z up.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub fx_hub_n: f64,
    pub fz_hub_n: f64,
    pub my_hub_nm: f64,
    pub hub_x_m: f64,
    pub hub_z_m: f64,
    pub hub_vx_mps: f64,
    pub hub_vz_mps: f64,
    pub contact_length_m: f64,
    pub contact_center_m: f64,
    pub deflection_m: f64,
    pub total_energy_j: f64,
    pub effective_rolling_radius_m: f64,
    pub longitudinal_slip: f64,
    pub contact_point_x_m: f64,
    pub contact_point_z_m: f64,
    pub sensors: [Sensor; N_SENSORS],
}

/// The hub part of [`Outputs`] (same fields, same meaning): what a vehicle master reads every
/// communication step; always current after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HubOutputs {
    pub fx_hub_n: f64,
    pub fz_hub_n: f64,
    pub my_hub_nm: f64,
    pub hub_x_m: f64,
    pub hub_z_m: f64,
    pub hub_vx_mps: f64,
    pub hub_vz_mps: f64,
    pub deflection_m: f64,
}

impl Outputs {
    /// Overwrite the hub fields with `h`.
    pub fn set_hub(&mut self, h: &HubOutputs) {
        self.fx_hub_n = h.fx_hub_n;
        self.fz_hub_n = h.fz_hub_n;
        self.my_hub_nm = h.my_hub_nm;
        self.hub_x_m = h.hub_x_m;
        self.hub_z_m = h.hub_z_m;
        self.hub_vx_mps = h.hub_vx_mps;
        self.hub_vz_mps = h.hub_vz_mps;
        self.deflection_m = h.deflection_m;
    }
}

/// Everything fixed at initialisation (FMI `fixed` parameters), mirrors `ringtire_sim::SlaveConfig`.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup<P> {
    pub params: P,
    pub harmonics: i32,
    pub internal_step_s: f64,
    /// 0 = motion in, 1 = force in.
    pub hub_coupling: i32,
    pub contact_enabled: bool,
    pub tread_stiffness_n_per_m2: f64,
    pub tread_damping_ns_per_m2: f64,
    pub friction_mu: f64,
    pub slip_regularisation_mps: f64,
    pub window_half_angle_rad: f64,
    pub contact_points: i32,
    /// Resolved road profile file; `None` = flat road.
    pub road_file: Option<PathBuf>,
    pub sensor_angles_rad: [f64; N_SENSORS],
    pub belt_load_angle_rad: f64,
    /// Half-width of the belt load patch (rad), 0 = point load.
    pub belt_load_half_width_rad: f64,
    pub damping_enabled: bool,
}

/// An engine error: plain text that the FMI layer logs with the instance name.
pub type EngineError = String;

/// Why [`Engine::step`] failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The step was not taken (an input or the step itself was rejected); the engine is
    /// unchanged: fmi2Discard.
    Rejected(EngineError),
    /// The step ran away (a non-finite or unphysical state); the engine is back at the state
    /// of the step's start: fmi2Error.
    Diverged(EngineError),
}

/// Plausibility limits of the inputs (from the tire parameters): beyond them a step still runs
/// and returns fmi2Warning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputLimits {
    /// Belt radius R [m]: belt speed = |wheel_omega|·R.
    pub belt_radius_m: f64,
    /// Section height [m]: the largest meaningful deflection.
    pub section_height_m: f64,
    /// Rated speed [m/s].
    pub speed_rating_mps: f64,
}

/// What the FMI layer needs from a co-simulation engine.
pub trait Engine: Clone + Send + Sized + 'static {
    /// Tire parameter set (addressed by the paper's symbols).
    type Params: Clone + Send + 'static;
    /// Load a parameter file (TOML).
    /// Built-in default parameters (GL073A).
    fn default_params() -> Self::Params;
    fn load_params(path: &std::path::Path) -> Result<Self::Params, EngineError>;
    /// Parse parameters from TOML text (used by state deserialisation).
    fn params_from_str(text: &str) -> Result<Self::Params, EngineError>;
    /// Parameters as TOML text.
    fn params_to_string(p: &Self::Params) -> String;
    fn get_param(p: &Self::Params, symbol: &str) -> Result<f64, EngineError>;
    fn set_param(p: &mut Self::Params, symbol: &str, value: f64) -> Result<(), EngineError>;
    /// `Err` naming the valid range when `pressure_pa` [Pa] is outside the range in which the
    /// parameters' pressure law is usable. Default: every pressure is accepted.
    fn check_pressure(_p: &Self::Params, _pressure_pa: f64) -> Result<(), EngineError> {
        Ok(())
    }
    /// Plausibility limits of the inputs for these parameters. Default: none.
    fn input_limits(_p: &Self::Params) -> Option<InputLimits> {
        None
    }
    /// Build the engine at rest (t = 0) for the setup.
    fn build(setup: &Setup<Self::Params>) -> Result<Self, EngineError>;
    /// Advance from `t` by `h` from `inputs` at t with their rates `rates` (per second, from
    /// fmi2SetRealInputDerivatives; 0 = not given) over the step: the hub motion follows them
    /// (hub_z ramps with der(hub_z), else with hub_vz; hub_vz with der(hub_vz); hub_x with
    /// der(hub_x), else with hub_vx), every other input is held at the mean of its ramp.
    fn step(&mut self, inputs: &Inputs, rates: &Inputs, t: f64, h: f64) -> Result<(), StepError>;
    /// All outputs, consistent with the state at the end of the last step (the engine may
    /// evaluate the non-hub part here, on demand).
    fn outputs(&mut self) -> Outputs;
    /// The hub outputs at the end of the last step (cheap; equal to those of `outputs`).
    fn hub_outputs(&self) -> HubOutputs;
    /// Engine time, s.
    fn time(&self) -> f64;
    /// Versioned engine state (including its inputs).
    fn serialize(&self, out: &mut Vec<u8>);
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), EngineError>;
    /// Back to the state right after `build`.
    fn reset(&mut self);
}
