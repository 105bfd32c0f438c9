//! The versioned binary state (FMU get/set/serialize FMU state): magic `RTSIMST\x01`,
//! version, payload length, FNV-1a checksum, then the payload as little-endian f64: 28 header
//! values (time, travel, hub x0, hub x offset, started, pressure and spin of the matrices, N,
//! coupling, state length, the 13 inputs, hub z and vz at the state, the hub forces Fx, Fz, My
//! reported for it), x, the modal coordinates z, then the tread deflection at the P contact
//! stations.

use super::*;
use crate::linear::GS;

const MAGIC: &[u8; 8] = b"RTSIMST\x01";

/// 2: the modal coordinates z follow x (bit-identical continuation after a restore);
/// 3: the hub's height and vertical speed at the state, the step-mean hub forces, and the tread
/// deflection after z.
const VERSION: u32 = 3;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

impl TireSlave {
    /// Append the versioned state (time, travel, inputs, state vector and its modal
    /// coordinates, matrices' operating point) to `out`: magic, version, payload length, FNV-1a checksum, payload (little endian).
    pub fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut payload: Vec<f64> = Vec::with_capacity(self.x.len() + 32);
        let i = &self.inputs;
        payload.extend_from_slice(&[
            self.time,
            self.travel_m,
            self.hub_x0_m,
            self.hub_x_rel_m,
            if self.started { 1.0 } else { 0.0 },
            self.built_pressure_pa,
            self.built_spin_radps,
            self.cfg.harmonics as f64,
            if self.cfg.coupling == HubCoupling::ForceIn {
                1.0
            } else {
                0.0
            },
            self.x.len() as f64,
            i.hub_x_m,
            i.hub_z_m,
            i.hub_vx_mps,
            i.hub_vz_mps,
            i.wheel_omega_radps,
            i.hub_fx_n,
            i.hub_fz_n,
            i.hub_my_nm,
            i.belt_load_radial_n,
            i.belt_load_tangential_n,
            i.road_height_m,
            i.road_slope_rad,
            i.inflation_pressure_pa,
            self.hub_z_now_m,
            self.hub_vz_now_mps,
            self.outputs.fx_hub_n,
            self.outputs.fz_hub_n,
            self.outputs.my_hub_nm,
        ]);
        if self.x_stale {
            // what `ensure_physical` would give (same compilation), without mutating self
            let mut x = self.x.clone();
            self.physical_into(&mut x);
            payload.extend_from_slice(&x);
        } else {
            payload.extend_from_slice(&self.x);
        }
        if self.z_valid {
            // the grouped blocks' coordinates live in their groups
            let mut z = self.z.clone();
            let (b0, nb) = (self.groups.first_block, self.groups.block_count);
            for (bi, b) in self.blocks.iter().enumerate().skip(b0).take(nb) {
                self.groups
                    .get_z(bi, &mut z[b.state_offset..b.state_offset + GS]);
            }
            payload.extend_from_slice(&z);
        } else {
            let mut z = vec![0.0; self.x.len()];
            for b in &self.blocks {
                let r = b.state_offset..b.state_offset + 2 * b.dim;
                match &b.modal {
                    Some(m) => m.to_modal(&self.x[r.clone()], &mut z[r]),
                    None => z[r.clone()].copy_from_slice(&self.x[r]),
                }
            }
            payload.extend_from_slice(&z);
        }
        // the tread deflection at the P stations
        payload.extend_from_slice(self.tread.state(self.station_angle_rad.len()));
        let bytes: Vec<u8> = payload.iter().flat_map(|v| v.to_le_bytes()).collect();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&bytes).to_le_bytes());
        out.extend_from_slice(&bytes);
    }

    /// Restore a state written by [`TireSlave::serialize_state`] of a slave with the same
    /// harmonics and coupling. Rejects foreign, truncated, corrupted or mismatched buffers and
    /// leaves `self` unchanged then.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let err = |m: &str| {
            Err(SimError::State {
                message: m.to_string(),
            })
        };
        if bytes.len() < 28 {
            return err("buffer shorter than the 28-byte header");
        }
        if &bytes[..8] != MAGIC {
            return err("not a ringtire-sim state (bad magic)");
        }
        let ver = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or([0; 4]));
        if ver != VERSION {
            return Err(SimError::State {
                message: format!("unsupported state version {ver} (expected {VERSION})"),
            });
        }
        let len = u64::from_le_bytes(bytes[12..20].try_into().unwrap_or([0; 8])) as usize;
        let sum = u64::from_le_bytes(bytes[20..28].try_into().unwrap_or([0; 8]));
        let body = &bytes[28..];
        if body.len() != len {
            return Err(SimError::State {
                message: format!("payload is {} bytes, header says {len}", body.len()),
            });
        }
        if !len.is_multiple_of(8) || fnv1a(body) != sum {
            return err("checksum mismatch (corrupted buffer)");
        }
        let v: Vec<f64> = body
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        const HDR: usize = 28;
        if v.len() < HDR {
            return err("payload too short");
        }
        let force_in = self.cfg.coupling == HubCoupling::ForceIn;
        if v[7] != self.cfg.harmonics as f64
            || v[8] != if force_in { 1.0 } else { 0.0 }
            || v[9] != self.x.len() as f64
        {
            return Err(SimError::State {
                message: format!(
                    "state is for N = {}, coupling {}, {} states; this slave has N = {}, {} states",
                    v[7],
                    if v[8] == 1.0 { "ForceIn" } else { "MotionIn" },
                    v[9],
                    self.cfg.harmonics,
                    self.x.len()
                ),
            });
        }
        let np = self.station_angle_rad.len();
        if v.len() != HDR + 2 * self.x.len() + np {
            return err("state vector length does not match");
        }
        if v.iter().any(|x| !x.is_finite()) {
            return err("non-finite value in state");
        }
        let (p, om) = (v[5], v[6]);
        if p != self.built_pressure_pa || om != self.built_spin_radps {
            self.rebuild(p, om)?;
        }
        self.time = v[0];
        self.travel_m = v[1];
        self.hub_x0_m = v[2];
        self.hub_x_rel_m = v[3];
        self.started = v[4] != 0.0;
        self.inputs = SlaveInputs {
            hub_x_m: v[10],
            hub_z_m: v[11],
            hub_vx_mps: v[12],
            hub_vz_mps: v[13],
            wheel_omega_radps: v[14],
            hub_fx_n: v[15],
            hub_fz_n: v[16],
            hub_my_nm: v[17],
            belt_load_radial_n: v[18],
            belt_load_tangential_n: v[19],
            road_height_m: v[20],
            road_slope_rad: v[21],
            inflation_pressure_pa: v[22],
        };
        let nx = self.x.len();
        self.x.copy_from_slice(&v[HDR..HDR + nx]);
        self.z.copy_from_slice(&v[HDR + nx..HDR + 2 * nx]);
        self.tread.restore(&v[HDR + 2 * nx..]);
        self.hub_z_now_m = v[23];
        self.hub_vz_now_mps = v[24];
        self.load_group_z();
        self.z_valid = true;
        self.x_stale = false;
        self.const_forces_at_wx();
        self.refresh();
        // the hub forces reported for the state (step means, not recomputable from it)
        self.outputs.fx_hub_n = v[25];
        self.outputs.fz_hub_n = v[26];
        self.outputs.my_hub_nm = v[27];
        Ok(())
    }
}
