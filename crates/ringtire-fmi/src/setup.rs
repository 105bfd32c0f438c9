//! What the FMU fixes at initialisation (its `fixed` parameters) and how it configures the
//! engine from them: [`Setup`], its start values from the variable table, and [`slave_config`],
//! the one mapping to `ringtire_sim::SlaveConfig`.

use crate::resources::ResourceDir;
use crate::variables::{Binding, ConfigField, InputField, N_SENSORS, Start};
use ringtire::params::TireParams;
use ringtire_sim::{ContactParams, HubCoupling, Road, RoadProfile, SlaveConfig, SlaveInputs};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Everything fixed at initialisation, as the FMI variables hold it (integers as the master set
/// them; [`slave_config`] checks and converts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// Tire parameters: the tire file's, with the master's overrides applied.
    #[serde(with = "params_as_toml")]
    pub params: TireParams,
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
    /// Resolved road profile file; `None` = flat road (resolved again when the engine is built,
    /// so not part of a saved state).
    #[serde(skip)]
    pub road_file: Option<PathBuf>,
    pub sensor_angles_rad: [f64; N_SENSORS],
    pub belt_load_angle_rad: f64,
    /// Half-width of the belt load patch (rad), 0 = point load.
    pub belt_load_half_width_rad: f64,
    pub damping_enabled: bool,
}

/// The tire parameters in a saved state as their TOML text (the core's own format, which
/// validates them on reading; f64 round-trip exactly through it).
mod params_as_toml {
    use ringtire::params::TireParams;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(p: &TireParams, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&p.to_toml_string())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<TireParams, D::Error> {
        let text = String::deserialize(d)?;
        TireParams::from_toml_str(&text)
            .map_err(|e| serde::de::Error::custom(format!("parameters: {e}")))
    }
}

/// The setup given by the start values of the table (what a fresh instance uses).
pub fn start_setup(params: TireParams) -> Setup {
    let mut s = Setup {
        params,
        harmonics: 0,
        internal_step_s: 0.0,
        hub_coupling: 0,
        contact_enabled: true,
        tread_stiffness_n_per_m2: 0.0,
        tread_damping_ns_per_m2: 0.0,
        friction_mu: 0.0,
        slip_regularisation_mps: 0.0,
        window_half_angle_rad: 0.0,
        contact_points: 0,
        road_file: None,
        sensor_angles_rad: [0.0; N_SENSORS],
        belt_load_angle_rad: 0.0,
        belt_load_half_width_rad: 0.0,
        damping_enabled: true,
    };
    for v in &crate::instance::table().vars {
        match (v.binding, &v.start) {
            (Binding::SensorAngle(i), Start::Real(x)) => s.sensor_angles_rad[i] = *x,
            (Binding::Config(f), st) => {
                let _ = apply_config(&mut s, f, st);
            }
            _ => {}
        }
    }
    s
}

/// The inputs given by the start values of the table.
pub fn start_inputs() -> SlaveInputs {
    let mut u = SlaveInputs::default();
    for v in &crate::instance::table().vars {
        if let (Binding::Input(f), Start::Real(x)) = (v.binding, &v.start) {
            *input_mut(&mut u, f) = *x;
        }
    }
    u
}

/// The engine input an FMU input variable sets.
pub fn input_mut(u: &mut SlaveInputs, f: InputField) -> &mut f64 {
    use InputField as I;
    match f {
        I::HubX => &mut u.hub_x_m,
        I::HubZ => &mut u.hub_z_m,
        I::HubVx => &mut u.hub_vx_mps,
        I::HubVz => &mut u.hub_vz_mps,
        I::WheelOmega => &mut u.wheel_omega_radps,
        I::HubFx => &mut u.hub_fx_n,
        I::HubFz => &mut u.hub_fz_n,
        I::HubMy => &mut u.hub_my_nm,
        I::BeltLoadRadial => &mut u.belt_load_radial_n,
        I::BeltLoadTangential => &mut u.belt_load_tangential_n,
        I::RoadHeight => &mut u.road_height_m,
        I::RoadSlope => &mut u.road_slope_rad,
        I::InflationPressure => &mut u.inflation_pressure_pa,
    }
}

/// The value of the engine input an FMU input variable sets.
pub fn input(u: &SlaveInputs, f: InputField) -> f64 {
    let mut u = *u;
    *input_mut(&mut u, f)
}

/// Write one config value into the setup; Err names the expected type.
pub fn apply_config(s: &mut Setup, f: ConfigField, v: &Start) -> Result<(), &'static str> {
    use ConfigField as C;
    match (f, v) {
        (C::InternalStep, Start::Real(x)) => s.internal_step_s = *x,
        (C::BeltLoadAngle, Start::Real(x)) => s.belt_load_angle_rad = *x,
        (C::BeltLoadHalfWidth, Start::Real(x)) => s.belt_load_half_width_rad = *x,
        (C::ContactTreadStiffness, Start::Real(x)) => s.tread_stiffness_n_per_m2 = *x,
        (C::ContactTreadDamping, Start::Real(x)) => s.tread_damping_ns_per_m2 = *x,
        (C::ContactFrictionMu, Start::Real(x)) => s.friction_mu = *x,
        (C::ContactSlipRegularisation, Start::Real(x)) => s.slip_regularisation_mps = *x,
        (C::ContactWindowHalfAngle, Start::Real(x)) => s.window_half_angle_rad = *x,
        (C::Harmonics, Start::Integer(k)) => s.harmonics = *k,
        (C::HubCoupling, Start::Integer(k)) => s.hub_coupling = *k,
        (C::ContactPoints, Start::Integer(k)) => s.contact_points = *k,
        (C::ContactEnabled, Start::Boolean(b)) => s.contact_enabled = *b,
        (C::DampingEnabled, Start::Boolean(b)) => s.damping_enabled = *b,
        (C::TireFile | C::RoadProfileFile, Start::String(_)) => {}
        _ => return Err("type mismatch"),
    }
    Ok(())
}

/// A Real config value of the setup (NaN for a non-Real field).
pub fn config_real(s: &Setup, f: ConfigField) -> f64 {
    use ConfigField as C;
    match f {
        C::InternalStep => s.internal_step_s,
        C::BeltLoadAngle => s.belt_load_angle_rad,
        C::BeltLoadHalfWidth => s.belt_load_half_width_rad,
        C::ContactTreadStiffness => s.tread_stiffness_n_per_m2,
        C::ContactTreadDamping => s.tread_damping_ns_per_m2,
        C::ContactFrictionMu => s.friction_mu,
        C::ContactSlipRegularisation => s.slip_regularisation_mps,
        C::ContactWindowHalfAngle => s.window_half_angle_rad,
        _ => f64::NAN,
    }
}

/// The `SlaveConfig` the FMU builds from its fixed parameters (public so tests and the
/// reference generator drive `TireSlave` exactly as the FMU does).
pub fn slave_config(s: &Setup) -> Result<SlaveConfig, String> {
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

/// Default parameters: `resources/<DEFAULT_TIRE_FILE>` when a resource location was given,
/// else the built-in GL073A set (the same values).
pub fn default_params(res: Option<&ResourceDir>) -> Result<TireParams, String> {
    let Some(r) = res else {
        return Ok(TireParams::gl073a());
    };
    let path = r.path.join(crate::variables::DEFAULT_TIRE_FILE);
    TireParams::from_toml_file(&path)
        .map_err(|e| format!("default tire file \"{}\": {e}", path.display()))
}
