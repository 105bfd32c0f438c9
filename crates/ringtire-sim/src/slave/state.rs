//! The versioned binary state (FMU get/set/serialize FMU state) and the one sealed format every
//! ringtire state uses: a 28-byte header (8-byte magic, version u32, payload length u64, FNV-1a
//! u64 of the payload, all little endian) written by [`write_sealed`] and checked by
//! [`read_sealed`], then the payload: a serde value in bincode's standard encoding (f64 as its
//! 8 little-endian bytes, so a round trip is bit-exact).
//!
//! The engine's payload is [`EngineState`]: time, travel, the hub's frame offsets, the
//! matrices' operating point, N and coupling, the inputs, the hub's height and vertical speed at
//! the state, the step-mean hub forces reported for it, the physical state x, its modal
//! coordinates z and the tread deflection at the P contact stations.

use super::*;
use crate::linear::GS;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

const MAGIC: &[u8; 8] = b"RTSIMST\x01";

/// 2: the modal coordinates z follow x (bit-identical continuation after a restore);
/// 3: the hub's height and vertical speed at the state, the step-mean hub forces, and the tread
/// deflection after z; 4: the payload is the serde [`EngineState`] in the sealed format.
const VERSION: u32 = 4;

/// Bytes of the sealed header: magic, version, payload length, checksum.
const HEADER_BYTES: usize = 28;

/// Largest payload a sealed buffer may announce (bytes): far above any state (N = 64 with a
/// compliant hub is well under 1 MiB) and a bound on what a corrupt length can make us allocate.
const PAYLOAD_LIMIT_BYTES: usize = 1 << 26;

/// FNV-1a 64-bit of `bytes`: detects truncation and corruption (not a security measure).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn bincode_config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<PAYLOAD_LIMIT_BYTES>()
}

/// Append `value` sealed as `magic`, `version` to `out` (the one writer of every ringtire state
/// header). Only a value serde cannot encode fails, which the state types exclude.
pub fn write_sealed<T: Serialize>(
    magic: &[u8; 8],
    version: u32,
    value: &T,
    out: &mut Vec<u8>,
) -> Result<(), String> {
    let payload = bincode::serde::encode_to_vec(value, bincode_config())
        .map_err(|e| format!("cannot encode the state: {e}"))?;
    out.extend_from_slice(magic);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(())
}

/// The value sealed by [`write_sealed`] with `magic` and `version`. Foreign (bad magic),
/// other-version, truncated, over-long, corrupted (checksum) or undecodable buffers are an
/// `Err` saying which; never a panic.
pub fn read_sealed<T: DeserializeOwned>(
    magic: &[u8; 8],
    version: u32,
    bytes: &[u8],
) -> Result<T, String> {
    if bytes.len() < HEADER_BYTES {
        return Err(format!(
            "buffer of {} bytes is shorter than the {HEADER_BYTES}-byte header",
            bytes.len()
        ));
    }
    let (header, payload) = bytes.split_at(HEADER_BYTES);
    if &header[..8] != magic {
        return Err(format!("bad magic (expected \"{}\")", magic.escape_ascii()));
    }
    let word = |r: std::ops::Range<usize>| {
        let mut b = [0u8; 8];
        b[..r.len()].copy_from_slice(&header[r]);
        u64::from_le_bytes(b)
    };
    let found_version = word(8..12);
    if found_version != u64::from(version) {
        return Err(format!(
            "unsupported state version {found_version} (expected {version})"
        ));
    }
    let len = word(12..20);
    if len != payload.len() as u64 {
        return Err(format!(
            "payload is {} bytes, header says {len} (truncated or extended)",
            payload.len()
        ));
    }
    if fnv1a(payload) != word(20..28) {
        return Err("checksum mismatch (corrupted buffer)".to_string());
    }
    let (value, used) = bincode::serde::decode_from_slice(payload, bincode_config())
        .map_err(|e| format!("payload does not decode: {e}"))?;
    if used != payload.len() {
        return Err(format!("{} trailing payload bytes", payload.len() - used));
    }
    Ok(value)
}

/// Everything a [`TireSlave`] needs to continue bit for bit from a state (with the same
/// configuration); see [`TireSlave::snapshot_state`]. Units SI.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EngineState {
    time_s: f64,
    travel_m: f64,
    hub_x0_m: f64,
    hub_x_rel_m: f64,
    started: bool,
    /// Operating point of the matrices (Pa, rad/s).
    built_pressure_pa: f64,
    built_spin_radps: f64,
    harmonics: usize,
    coupling: HubCoupling,
    inputs: SlaveInputs,
    /// The hub's height and vertical speed at the state (m, m/s).
    hub_z_m: f64,
    hub_vz_mps: f64,
    /// The step-mean hub forces reported for the state (N, N, N·m): not recomputable from it.
    fx_hub_n: f64,
    fz_hub_n: f64,
    my_hub_nm: f64,
    /// Physical state vector x and its modal coordinates z (same layout).
    x: Vec<f64>,
    z: Vec<f64>,
    /// Tread deflection at the P contact stations.
    tread: Vec<f64>,
}

impl EngineState {
    /// Every f64 of the state.
    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        let i = &self.inputs;
        [
            self.time_s,
            self.travel_m,
            self.hub_x0_m,
            self.hub_x_rel_m,
            self.built_pressure_pa,
            self.built_spin_radps,
            self.hub_z_m,
            self.hub_vz_mps,
            self.fx_hub_n,
            self.fz_hub_n,
            self.my_hub_nm,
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
        ]
        .into_iter()
        .chain(self.x.iter().copied())
        .chain(self.z.iter().copied())
        .chain(self.tread.iter().copied())
    }
}

impl TireSlave {
    /// The state as a value (time, travel, inputs, state vector and its modal coordinates,
    /// matrices' operating point); [`TireSlave::restore_state`] continues from it bit for bit.
    pub fn snapshot_state(&self) -> EngineState {
        let x = if self.x_stale {
            // what `ensure_physical` would give (same compilation), without mutating self
            let mut x = self.x.clone();
            self.physical_into(&mut x);
            x
        } else {
            self.x.clone()
        };
        EngineState {
            time_s: self.time,
            travel_m: self.travel_m,
            hub_x0_m: self.hub_x0_m,
            hub_x_rel_m: self.hub_x_rel_m,
            started: self.started,
            built_pressure_pa: self.built_pressure_pa,
            built_spin_radps: self.built_spin_radps,
            harmonics: self.cfg.harmonics,
            coupling: self.cfg.coupling,
            inputs: self.inputs,
            hub_z_m: self.hub_z_now_m,
            hub_vz_mps: self.hub_vz_now_mps,
            fx_hub_n: self.outputs.fx_hub_n,
            fz_hub_n: self.outputs.fz_hub_n,
            my_hub_nm: self.outputs.my_hub_nm,
            x,
            z: self.modal_coordinates(),
            tread: self.tread.state(self.station_angle_rad.len()).to_vec(),
        }
    }

    /// The modal coordinates z of every block (x itself for a block without a modal form).
    fn modal_coordinates(&self) -> Vec<f64> {
        if self.z_valid {
            // the grouped blocks' coordinates live in their groups
            let mut z = self.z.clone();
            let (b0, nb) = (self.groups.first_block, self.groups.block_count);
            for (bi, b) in self.blocks.iter().enumerate().skip(b0).take(nb) {
                self.groups
                    .get_z(bi, &mut z[b.state_offset..b.state_offset + GS]);
            }
            z
        } else {
            let mut z = vec![0.0; self.x.len()];
            for b in &self.blocks {
                let r = b.state_offset..b.state_offset + 2 * b.dim;
                match &b.modal {
                    Some(m) => m.to_modal(&self.x[r.clone()], &mut z[r]),
                    None => z[r.clone()].copy_from_slice(&self.x[r]),
                }
            }
            z
        }
    }

    /// Continue from `s`, a state of a slave with the same harmonics and coupling (and station
    /// count). Rejects a mismatched or non-finite state and leaves `self` unchanged then.
    pub fn restore_state(&mut self, s: &EngineState) -> Result<(), SimError> {
        let reject = |message: String| Err(SimError::State { message });
        if s.harmonics != self.cfg.harmonics
            || s.coupling != self.cfg.coupling
            || s.x.len() != self.x.len()
        {
            return reject(format!(
                "state is for N = {}, coupling {:?}, {} states; this slave has N = {}, {:?}, {} states",
                s.harmonics,
                s.coupling,
                s.x.len(),
                self.cfg.harmonics,
                self.cfg.coupling,
                self.x.len()
            ));
        }
        let np = self.station_angle_rad.len();
        if s.z.len() != self.x.len() || s.tread.len() != np {
            return reject(format!(
                "state has {} modal coordinates and {} tread stations; this slave has {} and {np}",
                s.z.len(),
                s.tread.len(),
                self.x.len()
            ));
        }
        if s.values().any(|x| !x.is_finite()) {
            return reject("non-finite value in state".to_string());
        }
        if s.built_pressure_pa != self.built_pressure_pa
            || s.built_spin_radps != self.built_spin_radps
        {
            self.rebuild(s.built_pressure_pa, s.built_spin_radps)?;
        }
        self.time = s.time_s;
        self.travel_m = s.travel_m;
        self.hub_x0_m = s.hub_x0_m;
        self.hub_x_rel_m = s.hub_x_rel_m;
        self.started = s.started;
        self.inputs = s.inputs;
        self.x.copy_from_slice(&s.x);
        self.z.copy_from_slice(&s.z);
        self.tread.restore(&s.tread);
        self.hub_z_now_m = s.hub_z_m;
        self.hub_vz_now_mps = s.hub_vz_mps;
        self.load_group_z();
        self.z_valid = true;
        self.x_stale = false;
        self.const_forces_at_wx();
        self.refresh();
        // the hub forces reported for the state (step means, not recomputable from it)
        self.outputs.fx_hub_n = s.fx_hub_n;
        self.outputs.fz_hub_n = s.fz_hub_n;
        self.outputs.my_hub_nm = s.my_hub_nm;
        Ok(())
    }

    /// Append the sealed state ([`write_sealed`] of [`TireSlave::snapshot_state`], magic
    /// `RTSIMST\x01`, version 4) to `out`.
    pub fn serialize_state(&self, out: &mut Vec<u8>) {
        // EngineState holds only f64s, bools, a usize, an enum and Vecs: always encodable
        if let Err(e) = write_sealed(MAGIC, VERSION, &self.snapshot_state(), out) {
            unreachable!("{e}");
        }
    }

    /// Restore a state written by [`TireSlave::serialize_state`] of a slave with the same
    /// harmonics and coupling. Rejects foreign, truncated, corrupted or mismatched buffers and
    /// leaves `self` unchanged then.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let s: EngineState =
            read_sealed(MAGIC, VERSION, bytes).map_err(|message| SimError::State {
                message: format!("not a ringtire-sim state: {message}"),
            })?;
        self.restore_state(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: &[u8; 8] = b"TESTMAG\0";

    fn sealed(v: &(f64, Vec<f64>)) -> Vec<u8> {
        let mut b = Vec::new();
        write_sealed(M, 7, v, &mut b).unwrap();
        b
    }

    /// Reseal `payload` with a valid header, so only the payload's decoding can reject it.
    fn reseal(payload: &[u8]) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(M);
        b.extend_from_slice(&7u32.to_le_bytes());
        b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        b.extend_from_slice(&fnv1a(payload).to_le_bytes());
        b.extend_from_slice(payload);
        b
    }

    #[test]
    fn round_trip_is_bit_exact() {
        // values whose bits a decimal or lossy encoding would change
        let v = (
            f64::MIN_POSITIVE / 3.0,
            vec![-0.0, 0.1 + 0.2, 1e308, -7.5e-300],
        );
        let back: (f64, Vec<f64>) = read_sealed(M, 7, &sealed(&v)).unwrap();
        assert_eq!(back.0.to_bits(), v.0.to_bits());
        let bits = |x: &[f64]| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.1), bits(&v.1));
    }

    #[test]
    fn every_kind_of_bad_buffer_is_refused_with_its_reason() {
        let good = sealed(&(1.0, vec![2.0; 4]));
        let refuse = |b: &[u8]| read_sealed::<(f64, Vec<f64>)>(M, 7, b).unwrap_err();
        assert!(refuse(&good[..20]).contains("header"));
        assert!(refuse(&good[..good.len() - 1]).contains("truncated"));
        let mut longer = good.clone();
        longer.push(0);
        assert!(refuse(&longer).contains("truncated or extended"));
        let mut foreign = good.clone();
        foreign[0] = b'X';
        assert!(refuse(&foreign).contains("magic"));
        let other = read_sealed::<(f64, Vec<f64>)>(M, 8, &good).unwrap_err();
        assert!(other.contains("version 7 (expected 8)"), "{other}");
        let mut flipped = good.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(refuse(&flipped).contains("checksum"));
        // a valid header over a payload announcing 2^60 elements: refused by the limit, without
        // allocating
        let mut huge = 1.0f64.to_le_bytes().to_vec();
        huge.extend_from_slice(&[0xfd, 0, 0, 0, 0, 0, 0, 0, 0x10]);
        assert!(refuse(&reseal(&huge)).contains("does not decode"));
        // a valid header over a payload with bytes after the value
        let mut trailing = good[HEADER_BYTES..].to_vec();
        trailing.push(0);
        assert!(refuse(&reseal(&trailing)).contains("trailing"));
    }
}
