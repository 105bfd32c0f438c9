//! The engine's I/O types: configuration, inputs, outputs and the borrowed view of a block's
//! matrices. Units SI; frames and signs as in [`crate::slave`].

use crate::blocks::Coord;
use crate::contact::{ContactParams, Road};
use ringtire::params::TireParams;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the wheel centre is coupled to the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HubCoupling {
    /// Inputs hub_x, hub_z, hub_vx, hub_vz, wheel_omega → outputs Fx, Fz, My (STI/TYDEX style).
    MotionIn,
    /// Inputs hub_fx, hub_fz, hub_my act on the wheel mass (Eq. 17e-g) → outputs hub motion.
    ForceIn,
}

/// Complete configuration of a [`TireSlave`](super::TireSlave).
#[derive(Clone, Debug)]
pub struct SlaveConfig {
    /// Tyre parameters (core crate).
    pub params: TireParams,
    /// Highest harmonic N (blocks n = 0..=N).
    pub harmonics: usize,
    /// Upper bound of the internal sub-step (s); default 1e-4.
    pub internal_step_s: f64,
    /// Hub coupling convention.
    pub coupling: HubCoupling,
    /// Road contact.
    pub contact: ContactParams,
    /// Road.
    pub road: Road,
    /// Fixed-frame angles of the 16 sensors (rad).
    pub sensor_angles_rad: [f64; 16],
    /// Fixed-frame angle of the belt point load (rad).
    pub belt_load_angle_rad: f64,
    /// Use `params.damping` (false: undamped ring).
    pub damping_enabled: bool,
    /// Half-width of the belt load patch (rad); 0 = point load. A patch load weights harmonic n
    /// by sinc(nα) (MODEL.md §6), which makes hammer responses converge in N.
    pub belt_load_half_width_rad: f64,
    /// Rebuild the matrices when the pressure input moves by more than this (Pa).
    pub pressure_tolerance_pa: f64,
    /// Rebuild the matrices when the spin input moves by more than this (rad/s).
    pub spin_tolerance_radps: f64,
}

impl SlaveConfig {
    /// N = 16, h_int = 1e-4 s, motion-in, default contact, flat road, sensors every 22.5° from
    /// φ = −π/2, load at φ = 0 (point), damping on.
    pub fn default_for(params: TireParams) -> Self {
        let mut s = [0.0; 16];
        for (i, a) in s.iter_mut().enumerate() {
            *a = -0.5 * PI + i as f64 * PI / 8.0;
        }
        Self {
            params,
            harmonics: 16,
            internal_step_s: 1e-4,
            coupling: HubCoupling::MotionIn,
            contact: ContactParams::default(),
            road: Road::Flat,
            sensor_angles_rad: s,
            belt_load_angle_rad: 0.0,
            damping_enabled: true,
            belt_load_half_width_rad: 0.0,
            pressure_tolerance_pa: 100.0,
            spin_tolerance_radps: 1e-2,
        }
    }
}

/// Inputs, SI. Which ones are read depends on [`HubCoupling`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SlaveInputs {
    /// Wheel-centre forward position (m) (motion-in).
    pub hub_x_m: f64,
    /// Wheel-centre height above the touching position (m) (motion-in).
    pub hub_z_m: f64,
    /// Forward speed of the wheel centre (m/s); in force-in the speed of the carrier frame.
    pub hub_vx_mps: f64,
    /// Vertical wheel-centre speed (m/s) (motion-in).
    pub hub_vz_mps: f64,
    /// Spin about +Y (rad/s), > 0 rolling forward.
    pub wheel_omega_radps: f64,
    /// Force on the wheel mass along X (N) (force-in).
    pub hub_fx_n: f64,
    /// Force on the wheel mass along Z (N) (force-in).
    pub hub_fz_n: f64,
    /// Moment on the wheel about +Y (N·m) (force-in).
    pub hub_my_nm: f64,
    /// Belt point load, radial (outward +) (N).
    pub belt_load_radial_n: f64,
    /// Belt point load, tangential (counter-clockwise +) (N).
    pub belt_load_tangential_n: f64,
    /// Flat-road height (m).
    pub road_height_m: f64,
    /// Flat-road slope (rad), road rising forward.
    pub road_slope_rad: f64,
    /// Inflation pressure (Pa); changes Eq. 47 and the belt pre-tension.
    pub inflation_pressure_pa: f64,
}

/// One sensor's readings at its fixed-frame angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorOutputs {
    /// Belt radial displacement (m).
    pub belt_ur_m: f64,
    /// Belt tangential displacement (m).
    pub belt_ut_m: f64,
    /// Belt radial velocity (fixed-frame ∂/∂t) (m/s).
    pub belt_vr_mps: f64,
    /// Belt radial acceleration (m/s²).
    pub belt_ar_mps2: f64,
    /// Sidewall radial displacement (m).
    pub side_ur_m: f64,
    /// Sidewall tangential displacement (m).
    pub side_ut_m: f64,
}

/// Declares a struct whose first fields are the hub outputs (written down once here, shared by
/// [`HubOutputs`] and [`SlaveOutputs`]), followed by the fields given.
macro_rules! with_hub_fields {
    ($(#[$meta:meta])* pub struct $name:ident { $($(#[$fmeta:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        pub struct $name {
            /// Force of the tyre on the wheel centre along X (N).
            pub fx_hub_n: f64,
            /// Force of the tyre on the wheel centre along Z (N); > 0 under static load.
            pub fz_hub_n: f64,
            /// Moment of the tyre on the wheel about +Y (N·m).
            pub my_hub_nm: f64,
            /// Wheel-centre X (m).
            pub hub_x_m: f64,
            /// Wheel-centre Z (m).
            pub hub_z_m: f64,
            /// Wheel-centre X speed (m/s).
            pub hub_vx_mps: f64,
            /// Wheel-centre Z speed (m/s).
            pub hub_vz_mps: f64,
            /// Tyre deflection: road height under the centre minus hub z (m).
            pub deflection_m: f64,
            $($(#[$fmeta])* pub $field: $ty,)*
        }
    };
}

with_hub_fields! {
    /// The hub part of [`SlaveOutputs`] (same fields, same meaning), see
    /// [`TireSlave::hub_outputs`](super::TireSlave::hub_outputs).
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct HubOutputs {}
}

with_hub_fields! {
    /// Outputs at the end of the last step.
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct SlaveOutputs {
        /// Contact patch length along the belt (m), edges interpolated between stations.
        pub contact_length_m: f64,
        /// Pressure centroid X of the patch, forward of the wheel centre (m).
        pub contact_center_m: f64,
        /// Ring kinetic + elastic energy (fixed-frame Hamiltonian ½q̇ᵀMq̇ + ½qᵀK̃q) + tread energy
        /// (radial ½k_t δ² and shear ½f²/c_px) (J).
        pub total_energy_j: f64,
        /// Effective rolling radius r_e (m): the ratio hub_vx / wheel_omega at which Fx = 0 for the
        /// current load and speed, from the tread kinematics of the steady brush patch (the belt
        /// surface speed at the contact stations, weighted by how long the slip there acts on the
        /// patch, [`crate::tread`]); the belt radius R without contact.
        pub effective_rolling_radius_m: f64,
        /// Longitudinal slip κ = (ω r_e − v)/|v| (-), ω the wheel spin input, v = hub_vx; drive
        /// positive; |v| below [`SLIP_MIN_SPEED_MPS`] counts as that speed (standstill: κ = ω r_e/v_min).
        pub longitudinal_slip: f64,
        /// Contact point: pressure centroid of the road points under the contact stations, X forward
        /// of and Z relative to the wheel centre, fixed frame (m); both 0 without contact.
        pub contact_point_x_m: f64,
        pub contact_point_z_m: f64,
        /// The 16 sensors.
        pub sensors: [SensorOutputs; 16],
    }
}

impl SlaveOutputs {
    /// The hub part of the outputs.
    pub fn hub(&self) -> HubOutputs {
        HubOutputs {
            fx_hub_n: self.fx_hub_n,
            fz_hub_n: self.fz_hub_n,
            my_hub_nm: self.my_hub_nm,
            hub_x_m: self.hub_x_m,
            hub_z_m: self.hub_z_m,
            hub_vx_mps: self.hub_vx_mps,
            hub_vz_mps: self.hub_vz_mps,
            deflection_m: self.deflection_m,
        }
    }

    /// Overwrite the hub part of the outputs with `h`.
    pub fn set_hub(&mut self, h: &HubOutputs) {
        let HubOutputs {
            fx_hub_n,
            fz_hub_n,
            my_hub_nm,
            hub_x_m,
            hub_z_m,
            hub_vx_mps,
            hub_vz_mps,
            deflection_m,
        } = *h;
        (self.fx_hub_n, self.fz_hub_n, self.my_hub_nm) = (fx_hub_n, fz_hub_n, my_hub_nm);
        (self.hub_x_m, self.hub_z_m) = (hub_x_m, hub_z_m);
        (self.hub_vx_mps, self.hub_vz_mps) = (hub_vx_mps, hub_vz_mps);
        self.deflection_m = deflection_m;
    }
}

/// Speed below which [`SlaveOutputs::longitudinal_slip`] divides by this value instead of |v|
/// (m/s): the slip ratio has no finite limit at standstill.
pub const SLIP_MIN_SPEED_MPS: f64 = 0.1;

/// Borrowed view of one harmonic's matrices, see [`TireSlave::block_matrices`](super::TireSlave::block_matrices).
#[derive(Clone, Copy, Debug)]
pub struct BlockMatrices<'a> {
    /// Coordinate labels (kind, is-sin).
    pub coords: &'a [(Coord, bool)],
    /// Mass matrix, row-major.
    pub m: &'a [f64],
    /// Fixed-frame stiffness K̃, row-major.
    pub k: &'a [f64],
    /// Damping, row-major.
    pub c: &'a [f64],
}
