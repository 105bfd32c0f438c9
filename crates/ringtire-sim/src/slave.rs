//! The co-simulation engine [`TireSlave`]: exact per-harmonic steps in the fixed frame, road
//! contact as a nonlinear feedback, hub coupling, sensors and a versioned state.
//!
//! # Step rule
//! `do_step(t, h)` holds the inputs constant over `[t, t + h]` (zero-order hold, as an FMI
//! master does) and advances in internal sub-steps of `h_int`:
//! `h_int = min(internal_step_s, 0.2/ω_c, 0.2·ρA/c_t)` with `ω_c = sqrt(k_t/ρA)` the frequency of
//! the belt on the tread springs. The linear ring dynamics is integrated exactly (any h is
//! stable, every retained mode up to ω_max is propagated exactly), so the only step limit comes
//! from the explicitly sampled contact force: its loop gain per step is ≈ (ω_c h)²/2 for slow
//! modes and ≤ 2k_t/(ρA ω_m²) for fast ones, both small under this rule. `ω_max·h_int` of the
//! highest retained mode is reported by [`TireSlave::omega_max_h`]; values above 1 only mean the
//! contact force is not sampled finely enough to follow that mode (the mode itself stays exact).
//!
//! If h is not a multiple of `h_int`, the last sub-step is shorter; its matrices are computed
//! into a preallocated cache (no allocation) and reused while the same remainder recurs.
//! Matrices are rebuilt (this allocates) only when the pressure input moves by more than
//! `pressure_tolerance_pa` or the spin by more than `spin_tolerance_radps`.
//!
//! # Frames and signs
//! X forward, Z up, φ counter-clockwise from +X (towards +Z), contact at φ = −π/2.
//! `wheel_omega_radps > 0` is forward rolling (spin about +Y, ISO), which is a clockwise model
//! spin: Ω = −wheel_omega in D§6. The fixed frame translates with the wheel centre's forward
//! travel `s = ∫ hub_vx dt` (its acceleration is not fed back as an inertial load: a known
//! simplification, error ≈ ring mass × longitudinal acceleration in Fx). Hub z is measured from
//! the position at which the unloaded tyre touches a road of height 0.
//! Outputs `fx_hub_n`, `fz_hub_n`, `my_hub_nm` are what the tyre exerts ON the wheel centre.
//!
//! # Kernels
//! The step (exact and RK4 reference) and the output evaluation run in the best compilation
//! the CPU supports ([`Kernels`], runtime detection; the binary itself targets baseline
//! x86-64, so the FMU stays portable). Results of the compilations differ at round-off level;
//! scenarios that amplify round-off (a tyre dropped onto the road: stations switching with
//! damping) differ accordingly between machines with and without AVX2/FMA.
//!
//! # Outputs on demand
//! A step computes only what a vehicle master reads every communication step: the hub forces,
//! hub motion and deflection ([`TireSlave::hub_outputs`], from the n = 0, 1 blocks, with x = V z
//! refreshed for those blocks only). The sensors, the contact patch and the energy need a full
//! contact evaluation at all stations (about one more sub-step) and are evaluated by
//! [`TireSlave::outputs`] on its first call after a step, with the inputs that step used (a
//! caller may already have set the next ones); x = V z of the other blocks likewise
//! ([`TireSlave::state`], serialisation, a rebuild). Neither changes the trajectory: reading or
//! not gives bit-identical runs (tests/slave.rs).
//!
//! # Compliant hub (`hub_compliance` extension)
//! With `k_hub`/`k_hub_rot` set, the rim is not held rigidly (Eq. 34 relaxed): in motion-in mode
//! the rim's offset from the prescribed hub, e = rim − hub (n = 1: x, z) and γ (n = 0), is
//! integrated; the hub motion drives ring and rim through K̃ and C as with a rigid hub, the hub
//! springs act on e alone (so k_hub → ∞ tends to the rigid hub), and the hub forces are the spring
//! forces `k_hub·e`, `My = −k_hub_rot·γ`. The hub's acceleration is not fed to the rim's inertia
//! (error ≈ m_w·a_hub, as for the frame acceleration above). The hub position is held over each
//! communication step, so each step's jump Δz rings the nearly undamped rim-on-hub mode with a
//! force amplitude ≈ K̃_zz·Δz (the tyre's stiffness on the rim), whatever k_hub: small
//! communication steps keep that noise small while the hub moves fast. In force-in mode the hub is a massless point
//! on those springs: the loads pass to the rim unchanged and the reported hub position is offset
//! by F/k_hub.

use crate::blocks::{BlockFrame, Coord};
use crate::contact::{ContactParams, Road};
use crate::error::SimError;
use crate::expm::ExpmScratch;
use crate::kern;
use crate::kern::Aligned;
use crate::linear::{
    self, ContinuousBlock, DiscreteBlock, GC, GL, GR, GS, GTAB, GTAB_W, GW, ModalBlock, dot4, gidx,
};
use crate::model;
use ringtire::params::TireParams;
use std::f64::consts::PI;

/// How the wheel centre is coupled to the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HubCoupling {
    /// Inputs hub_x, hub_z, hub_vx, hub_vz, wheel_omega → outputs Fx, Fz, My (STI/TYDEX style).
    MotionIn,
    /// Inputs hub_fx, hub_fz, hub_my act on the wheel mass (Eq. 17e-g) → outputs hub motion.
    ForceIn,
}

/// Complete configuration of a [`TireSlave`].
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
    /// by sinc(nα) (D§6), which makes hammer responses converge in N.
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
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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

/// The hub part of [`SlaveOutputs`] (same fields, same meaning), see
/// [`TireSlave::hub_outputs`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HubOutputs {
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
}

/// Outputs at the end of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlaveOutputs {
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
    /// Contact patch length along the belt (m), edges interpolated between stations.
    pub contact_length_m: f64,
    /// Pressure centroid X of the patch, forward of the wheel centre (m).
    pub contact_center_m: f64,
    /// Tyre deflection: road height under the centre minus hub z (m).
    pub deflection_m: f64,
    /// Ring kinetic + elastic energy (fixed-frame Hamiltonian ½q̇ᵀMq̇ + ½qᵀK̃q) + tread energy (J).
    pub total_energy_j: f64,
    /// The 16 sensors.
    pub sensors: [SensorOutputs; 16],
}

/// Borrowed view of one harmonic's matrices, see [`TireSlave::block_matrices`].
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

#[derive(Clone, Debug)]
struct Block {
    n: usize,
    /// integrated coordinates
    d: usize,
    /// ring coordinates (first `nr` of the wheel-including block)
    nr: usize,
    /// wheel coordinates of the wheel-including block (n=0: 1, n=1: 2, else 0), stored after
    /// the nr ring coordinates (which include extension coordinates such as the cavity pair)
    nw: usize,
    /// indices, from the coordinate labels, of belt u_r, u_θ, sidewall u_sr, u_sθ (cos, sin);
    /// n = 0 uses the even entries
    ix: [usize; 8],
    /// labels of the wheel-including block's coordinates (ring first, wheel last)
    coords: Vec<(Coord, bool)>,
    xo: usize,
    fo: usize,
    ncol: usize,
    cont: ContinuousBlock,
    disc: DiscreteBlock,
    odd: DiscreteBlock,
    /// modal form of `disc` (None: defective or ill-conditioned, the dense step is used)
    modal: Option<ModalBlock>,
    /// rows of V giving belt ur, ut (cos, sin) and their rates from z, for the contact gather
    grow: [usize; 8],
    /// those 8 rows of V (dense blocks: of the identity) stored by columns, `gv8[k·8 + i]`
    /// (n = 0: odd rows zero), for the one-pass gather [`kern::gather8`]
    gv8: Aligned,
    /// full wheel-including block, row-major (nr+nw)²: K̃, C, M, for couplings / outputs / energy
    kf: Vec<f64>,
    cf: Vec<f64>,
    mf: Vec<f64>,
}

/// The harmonics n ≥ 1 (or n ≥ 2) as lane-wise groups of eight for the hot-path sub-step (one
/// block per vector lane, see [`linear::group_step`]): built by `rebuild` when the blocks n ≥ 2
/// are all modal with 8 coordinates, the belt loads on coordinates 0..4 and no other input (else
/// `nb = 0`, every block steps alone). n = 1 joins as lane 0 of a wide first group (8 input
/// columns: the hub loads on all its coordinates, summed in the same order as alone) when it is
/// such a block too (rigidly held wheel, no extension coordinates).
#[derive(Clone, Debug)]
struct Groups {
    /// grouping allowed (`TireSlave::set_lane_groups`)
    on: bool,
    /// blocks b0..b0 + nb are grouped; group g holds blocks b0 + 8g + lane
    b0: usize,
    nb: usize,
    /// group 0 is wide ([`GW`] input columns, [`GTAB_W`] table entries; b0 = 1)
    wide: bool,
    /// [`GTAB`] table entries per group (the wide one first)
    tab: Aligned,
    /// modal coordinates of the grouped blocks, per group `[j·8 + lane]` (padding lanes 0);
    /// the only copy (their slices of `TireSlave::z` are stale)
    z: Aligned,
    /// the communication step's constant loads on the input coordinates c (u_r cos, sin, u_θ cos,
    /// sin, then the wide group's others), per group `[c·8 + lane]`, [`GW`] columns
    fc: Vec<f64>,
    /// Ω (rad/s, model spin) the w rows of the tables were built for (NaN: not built)
    w_om: f64,
    /// a_ur, a_vr, a_w of the grouped harmonics hold the gather of the current `z` (done by the
    /// previous sub-step with the state in registers); cleared whenever z, the rows or those
    /// vectors change otherwise
    fresh: bool,
}

impl Groups {
    fn count(&self) -> usize {
        self.nb.div_ceil(GL)
    }

    /// Range of group g's table in `tab`.
    #[inline(always)]
    fn tab_range(&self, g: usize) -> std::ops::Range<usize> {
        let (w, e) = if self.wide { (1, GTAB_W) } else { (0, 0) };
        if g < w {
            0..e
        } else {
            e + (g - w) * GTAB..e + (g - w + 1) * GTAB
        }
    }

    /// (group, lane) of block `bi` if it is grouped.
    #[inline(always)]
    fn lane(&self, bi: usize) -> Option<(usize, usize)> {
        (bi >= self.b0 && bi < self.b0 + self.nb)
            .then(|| ((bi - self.b0) / GL, (bi - self.b0) % GL))
    }

    /// Modal coordinates of grouped block `bi` into `out` (GS long).
    fn get_z(&self, bi: usize, out: &mut [f64]) {
        if let Some((g, l)) = self.lane(bi) {
            let z = &self.z.get()[g * GS * GL..(g + 1) * GS * GL];
            for (j, o) in out[..GS].iter_mut().enumerate() {
                *o = z[j * GL + l];
            }
        }
    }

    /// Set the modal coordinates of grouped block `bi` from `v` (GS long).
    fn set_z(&mut self, bi: usize, v: &[f64]) {
        if let Some((g, l)) = self.lane(bi) {
            let z = &mut self.z.get_mut()[g * GS * GL..(g + 1) * GS * GL];
            for (j, x) in v[..GS].iter().enumerate() {
                z[j * GL + l] = *x;
            }
        }
    }
}

/// Co-simulation slave. `Clone` is the complete state snapshot (FMU get/set state).
#[derive(Clone, Debug)]
pub struct TireSlave {
    cfg: SlaveConfig,
    inputs: SlaveInputs,
    outputs: SlaveOutputs,
    /// sensors, patch and energy in `outputs` belong to an earlier state: evaluated on demand
    detail_stale: bool,
    /// the inputs the current state was reached with (for the deferred output evaluation)
    out_inputs: SlaveInputs,
    time: f64,
    h_int: f64,
    omega_max: f64,
    /// Pressure and model spin the matrices were built for.
    p_cur: f64,
    om_cur: f64,
    blocks: Vec<Block>,
    x: Vec<f64>,
    xn: Vec<f64>,
    /// per block: modal coordinates z = V⁻¹x (modal blocks) or x itself (dense blocks); the
    /// exact sub-steps advance z, and x = V z is refreshed at the end of every `do_step`
    z: Vec<f64>,
    zn: Vec<f64>,
    /// z belongs to the current x and matrices
    z_valid: bool,
    /// x of the blocks n ≥ 2 is behind z (z is the truth): a step refreshes only the blocks the
    /// hub outputs read (n = 0, 1); [`TireSlave::ensure_physical`] does the rest on demand
    x_stale: bool,
    /// harmonics n ≥ 1 (or ≥ 2) in lane-wise groups (hot path)
    grp: Groups,
    f: Vec<f64>,
    fconst: Vec<f64>,
    /// bits of the inputs `fconst` holds except the hub motion (belt loads, hub forces and
    /// torque); None: recompute all (new blocks or groups)
    fconst_key: Option<[u64; 5]>,
    /// `fconst` of block n = 1's rows before the motion-in wheel terms (valid with `fconst_key`)
    fbase: Vec<f64>,
    /// travelled distance s (m) and the latched initial hub x (m)
    travel: f64,
    x0: f64,
    /// prescribed hub x relative to the translating frame over the current step (m)
    wx: f64,
    started: bool,
    odd_h: f64,
    // contact tables: P stations × K = 2N+1 coefficients
    kc: usize,
    /// K padded with zeros to a multiple of [`kern::LANES`]: stride of `trig` and length of the
    /// belt coefficient vectors a_ur, a_vr, a_ut, a_vt, a_w, q_r, q_t
    kp: usize,
    phi: Vec<f64>,
    sinp: Vec<f64>,
    /// 1/sin φ_j (no division in the station loop)
    inv_sinp: Vec<f64>,
    cosp: Vec<f64>,
    w: Vec<f64>,
    trig: Aligned,
    /// the same table by harmonic rows (`tt[k·pp + j]`, row length pp = P + 16, zero padded);
    /// AVX-512 reads only its cos φ, sin φ rows (u_r, u̇_r, w by recurrence, 16 or 24 stations
    /// per pass), the baseline all of it
    tt: Aligned,
    /// the recurrence's trig values in the layout of `tt` (AVX2: u_r, u̇_r, w from this table,
    /// the same bits as the recurrence)
    tr: Aligned,
    pp: usize,
    /// sensor trig rows by harmonic: `sens_tt[k·16 + i]` (16 sensors = two 8-lane passes)
    sens_tt: Vec<f64>,
    /// [1, cos φ_L, sin φ_L, cos 2φ_L, …] at the belt-load angle
    load_trig: Vec<f64>,
    // gathered coefficients (length kc): belt ur, vr, ut, vt, side ur, ut, belt ar
    a_ur: Vec<f64>,
    a_vr: Vec<f64>,
    a_ut: Vec<f64>,
    a_vt: Vec<f64>,
    a_sr: Vec<f64>,
    a_st: Vec<f64>,
    a_ar: Vec<f64>,
    q_r: Vec<f64>,
    q_t: Vec<f64>,
    /// a_vt + Ω D a_ut: coefficients of u̇_t + Ω ∂u_t/∂φ (one dot per station for the slip)
    a_w: Vec<f64>,
    /// contact skip cache (hot path only): u_r at each station when last evaluated, the drift
    /// counter then, the running drift Σ Σ_k |Δa_ur,k| (a bound on any |Δu_r(φ)|), a_ur then
    ur_last: Vec<f64>,
    drift_at: Vec<f64>,
    drift: f64,
    a_ur_prev: Vec<f64>,
    /// δ (m) and pressure (N/m) per station. This and the other per-station vectors (sinp,
    /// cosp, w, gap, …) are pp long: stations j ≥ P are padding for the 16-station passes
    /// (gap = δ = −∞, weight 0: never candidates, never in contact)
    delta: Vec<f64>,
    press: Vec<f64>,
    /// per station: road gap R + (R − h_j)/sin φ_j and road slope h'(X_j) of this evaluation
    gap: Vec<f64>,
    dhs: Vec<f64>,
    /// (road height, slope) bits the flat-road gaps were computed for (None: not computed)
    flat_key: Option<(u64, u64)>,
    /// station loads per unit length along e_r, e_θ times the weight (N), and the tread
    /// energy ½k_t δ² times the weight (J), of this evaluation (pp long)
    c_qr: Vec<f64>,
    c_qt: Vec<f64>,
    c_en: Vec<f64>,
    /// road-profile segment cursor (a search hint only; results do not depend on it)
    road_hint: usize,
    /// instantiation the steps run in; never above [`Kernels::available`] (checked in `new`
    /// and `set_kernels`), which is what makes the `unsafe` calls of the `#[target_feature]`
    /// functions sound
    kernels: Kernels,
    acc: Vec<f64>,
    /// RK4 reference scratch: x0, k1..k4
    rk: Vec<f64>,
    aug: Vec<f64>,
    scratch: ExpmScratch,
    /// tread energy ½k_t δ² of the last contact evaluation off the hot path (J; 0 after a
    /// hot-path one): read only by the detail outputs, which evaluate the contact first
    contact_energy: f64,
    station_eval_count: u64,
    /// use the contact skip bound on the hot path (switchable for the equivalence test)
    skip_enabled: bool,
}

const MAGIC: &[u8; 8] = b"RTSIMST\x01";
/// Largest wheel-including block: 8 ring + 2 cavity + 2 wheel coordinates (n = 1).
const MAX_DIM: usize = 16;
/// 2: the modal coordinates z follow x (bit-identical continuation after a restore).
const VERSION: u32 = 2;

/// Which compilation of the step kernels runs (see the [`crate::slave`] docs, "Kernels"). All
/// give the same arithmetic up to round-off (fused vs separate multiply-add, vector widths).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kernels {
    /// Baseline x86-64 (SSE2) or the target's default; separate multiply and add.
    Baseline,
    /// AVX2 + FMA (4 f64 lanes, fused multiply-add).
    Avx2Fma,
    /// AVX-512F + AVX2 + FMA (8 f64 lanes).
    Avx512,
}

impl Kernels {
    /// The best compilation this CPU supports (runtime detection, cached by std).
    pub fn available() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx2") && has!("fma") {
                return if has!("avx512f") {
                    Kernels::Avx512
                } else {
                    Kernels::Avx2Fma
                };
            }
        }
        Kernels::Baseline
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Constants of the station law for one contact evaluation (SI units; `om` = −wheel spin,
/// `dr` = the drift bound at this evaluation).
#[derive(Clone, Copy)]
struct Law {
    kt: f64,
    ct: f64,
    mu: f64,
    ireg: f64,
    om: f64,
    vframe: f64,
    r: f64,
    dr: f64,
}

/// Disjoint borrows of the per-station vectors (pp long) and the belt coefficients (kc long)
/// for the station passes of `contact_forces`.
struct Stations<'a> {
    delta: &'a mut [f64],
    press: &'a mut [f64],
    ur_last: &'a mut [f64],
    drift_at: &'a mut [f64],
    c_qr: &'a mut [f64],
    c_qt: &'a mut [f64],
    c_en: &'a mut [f64],
    gap: &'a [f64],
    dhs: &'a [f64],
    inv_sinp: &'a [f64],
    sinp: &'a [f64],
    cosp: &'a [f64],
    wt: &'a [f64],
    tt: &'a [f64],
    tr: &'a [f64],
    pp: usize,
    a_ur: &'a [f64],
    a_vr: &'a [f64],
    a_w: &'a [f64],
    law: Law,
}

impl Stations<'_> {
    /// One branch-free pass over the W stations j0..j0 + W (W a multiple of 8, j0 + W ≤ pp):
    /// u_r, u̇_r and w, then the bound cache, δ, pressure, slip, tanh and the station loads
    /// (selects, no branches; lanes that are not candidates keep their state). AVX-512: trig
    /// values by recurrence from the table's cos φ, sin φ rows; AVX2: the same values from
    /// `tr`, 8 stations per lane loop; baseline: from the table (its results are the
    /// committed reference; same per-station sums either way, and the same for any W).
    /// Returns the number of candidates evaluated.
    #[inline(always)]
    fn pass<const F: bool, const W: usize>(&mut self, j0: usize, wide: bool, modal: bool) -> u64 {
        let (tt, pp) = (self.tt, self.pp);
        let (a_ur, a_vr, a_w) = (self.a_ur, self.a_vr, self.a_w);
        let (c1, s1) = (&tt[pp..2 * pp], &tt[2 * pp..3 * pp]);
        if F && !wide {
            // AVX2: trig values from the table, 8 stations at a time straight into their lane
            // loop (no pass's results held in registers across the next one)
            let mut evaluated = 0;
            for h in 0..W / kern::LANES {
                let j = j0 + h * kern::LANES;
                let (u, v, wv) = kern::trig_tab8::<F>(self.tr, pp, j, a_ur, a_vr, a_w);
                evaluated += self.loads::<F, { kern::LANES }, true>(j, &u, &v, &wv, modal);
            }
            return evaluated;
        }
        let (u, v, wv) = if F {
            kern::trig_eval_wide::<F, W>(c1, s1, j0, a_ur, a_vr, a_w)
        } else {
            let (mut u, mut v, mut wv) = ([0.0; W], [0.0; W], [0.0; W]);
            for h in 0..W / kern::LANES {
                let (o, s) = (j0 + h * kern::LANES, h * kern::LANES..(h + 1) * kern::LANES);
                u[s.clone()].copy_from_slice(&kern::col8::<F>(tt, pp, o, a_ur));
                let (vh, wh) = kern::col8x2::<F>(tt, pp, o, a_vr, a_w);
                v[s.clone()].copy_from_slice(&vh);
                wv[s].copy_from_slice(&wh);
            }
            (u, v, wv)
        };
        self.loads::<F, W, false>(j0, &u, &v, &wv, modal)
    }

    /// The lane loop at the W stations j0..j0 + W given u_r, u̇_r and w there (`S`: tanh in a
    /// loop of its own, see [`lanes`]).
    #[inline(always)]
    fn loads<const F: bool, const W: usize, const S: bool>(
        &mut self,
        j0: usize,
        u: &[f64; W],
        v: &[f64; W],
        wv: &[f64; W],
        modal: bool,
    ) -> u64 {
        // fixed-length views (no bounds checks in the lane loop, which vectorises)
        let s = j0..j0 + W;
        let dl: &mut [f64; W] = (&mut self.delta[s.clone()]).try_into().unwrap();
        let pr: &mut [f64; W] = (&mut self.press[s.clone()]).try_into().unwrap();
        let ul: &mut [f64; W] = (&mut self.ur_last[s.clone()]).try_into().unwrap();
        let da: &mut [f64; W] = (&mut self.drift_at[s.clone()]).try_into().unwrap();
        let qr: &mut [f64; W] = (&mut self.c_qr[s.clone()]).try_into().unwrap();
        let qt: &mut [f64; W] = (&mut self.c_qt[s.clone()]).try_into().unwrap();
        let en: &mut [f64; W] = (&mut self.c_en[s.clone()]).try_into().unwrap();
        let g: &[f64; W] = self.gap[s.clone()].try_into().unwrap();
        let dh: &[f64; W] = self.dhs[s.clone()].try_into().unwrap();
        let is: &[f64; W] = self.inv_sinp[s.clone()].try_into().unwrap();
        let sp: &[f64; W] = self.sinp[s.clone()].try_into().unwrap();
        let cp: &[f64; W] = self.cosp[s.clone()].try_into().unwrap();
        let ww: &[f64; W] = self.wt[s].try_into().unwrap();
        lanes::<F, W, S>(
            u, v, wv, dl, pr, ul, da, qr, qt, en, g, dh, is, sp, cp, ww, self.law, modal,
        )
    }
}

/// First index and last index + 1 of the entries > 0 of `d` (length a multiple of 8; None if
/// there are none): whole 8-entry chunks skipped by a vectorised max, a scalar search only
/// inside the first and the last chunk that holds one.
#[inline(always)]
fn positive_range(d: &[f64]) -> Option<(usize, usize)> {
    // max by select (`maxpd`; a NaN entry is skipped, not positive); a fn, not a closure, as
    // the kernels' rule is
    #[inline(always)]
    fn any(ch: &[f64]) -> bool {
        let mut m = [f64::NEG_INFINITY; kern::LANES];
        for (i, x) in ch.iter().enumerate() {
            let k = i % kern::LANES;
            m[k] = if *x > m[k] { *x } else { m[k] };
        }
        m.iter().any(|&x| x > 0.0)
    }
    debug_assert!(
        d.len().is_multiple_of(kern::LANES),
        "length {} not padded",
        d.len()
    );
    let l = kern::LANES;
    let cf = d.chunks_exact(l).position(any)?;
    let lo = l * cf + d[l * cf..].iter().position(|&x| x > 0.0)?;
    let cb = d.chunks_exact(l).rposition(any)?;
    let hi = l * cb + 1 + d[l * cb..l * cb + l].iter().rposition(|&x| x > 0.0)?;
    Some((lo, hi))
}

/// The lane loop of [`Stations::pass`]. A function of its own so that the arrays are
/// parameters: `&mut` parameters are `noalias` for LLVM (struct fields are not), otherwise
/// the vectorised loop starts with runtime overlap checks of every pair of its 16 arrays
/// (~8 % of the sub-step).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lanes<const F: bool, const W: usize, const S: bool>(
    u: &[f64; W],
    v: &[f64; W],
    wv: &[f64; W],
    dl: &mut [f64; W],
    pr: &mut [f64; W],
    ul: &mut [f64; W],
    da: &mut [f64; W],
    qr: &mut [f64; W],
    qt: &mut [f64; W],
    en: &mut [f64; W],
    g: &[f64; W],
    dh: &[f64; W],
    is: &[f64; W],
    sp: &[f64; W],
    cp: &[f64; W],
    ww: &[f64; W],
    law: Law,
    modal: bool,
) -> u64 {
    let Law {
        kt,
        ct,
        mu,
        ireg,
        om,
        vframe,
        r,
        dr,
    } = law;
    let mut evaluated = 0u64;
    // baseline: tanh and the loads in lane loops of their own (only then does its
    // tanh vectorise); AVX-512: all in one loop (measured faster); AVX2 (`S`, 8 stations):
    // split as the baseline (measured slightly faster: the short tanh loop's chains overlap)
    let (mut xs, mut ps) = ([0.0; W], [0.0; W]);
    for i in 0..W {
        let c = dl[i] > 0.0;
        evaluated += c as u64;
        let ur = u[i];
        if modal {
            // the bound chains along hot-path states only (a_ur_prev is one of them)
            ul[i] = if c { ur } else { ul[i] };
            da[i] = if c { dr } else { da[i] };
        }
        let d = if c { ur + g[i] } else { dl[i] };
        dl[i] = d;
        // no `if` around the expensive parts (LLVM would turn it into a branch and
        // the loop would stay scalar): off-contact stations get p = 0 by a 0/1
        // factor (exact for the others), hence zero loads; δ⁺ zeroes the energy
        let on = (d > 0.0) as u8 as f64;
        let vr = v[i];
        // δ̇ at the fixed station: u̇_r − ḣ/sinφ, ḣ = h'(X)·v (road moving under the tyre)
        let ddelta = vr - dh[i] * vframe * is[i];
        let p = (kt * d + ct * ddelta).max(0.0) * on;
        pr[i] = p;
        let dp = d.max(0.0);
        en[i] = 0.5 * kt * dp * dp * ww[i];
        let vslip = vframe - sp[i] * (om * (r + ur) + wv[i]) + cp[i] * vr;
        if F && !S {
            // friction saturation tanh(v_slip/v_reg) and the loads
            let fr = -mu * p * kern::tanh::<F>(vslip * ireg);
            qr[i] = (-p + fr * cp[i]) * ww[i];
            qt[i] = (-fr * sp[i]) * ww[i];
        } else {
            (xs[i], ps[i]) = (vslip * ireg, p);
        }
    }
    if !F || S {
        let mut th = [0.0; W];
        for i in 0..W {
            th[i] = kern::tanh::<F>(xs[i]);
        }
        for i in 0..W {
            let (p, fr) = (ps[i], -mu * ps[i] * th[i]);
            qr[i] = (-p + fr * cp[i]) * ww[i];
            qt[i] = (-fr * sp[i]) * ww[i];
        }
    }
    evaluated
}

impl TireSlave {
    /// Build the slave at rest (t = 0, q = 0) with the inputs at their defaults and the pressure
    /// at the reference pressure p0 of the parameters.
    pub fn new(cfg: SlaveConfig) -> Result<Self, SimError> {
        cfg.params.validate().map_err(|e| SimError::Model {
            message: e.to_string(),
        })?;
        cfg.contact.validate()?;
        if let Some(h) = &cfg.params.extensions.hub_compliance {
            for (field, v) in [
                (
                    "params.extensions.hub_compliance.k_hub",
                    h.translational_n_per_m,
                ),
                (
                    "params.extensions.hub_compliance.k_hub_rot",
                    h.rotational_nm_per_rad,
                ),
            ] {
                // 0 would leave the rim free (and divide by zero in force-in mode)
                if !(v.is_finite() && v > 0.0) {
                    return Err(SimError::Config {
                        field,
                        value: format!("{v}: a hub stiffness must be finite and > 0"),
                    });
                }
            }
        }
        if cfg.harmonics < 1 || cfg.harmonics > 256 {
            return Err(SimError::Config {
                field: "harmonics",
                value: cfg.harmonics.to_string(),
            });
        }
        if !(cfg.internal_step_s.is_finite()
            && cfg.internal_step_s > 0.0
            && cfg.internal_step_s <= 0.1)
        {
            return Err(SimError::Config {
                field: "internal_step_s",
                value: cfg.internal_step_s.to_string(),
            });
        }
        for (field, v) in [
            ("belt_load_angle_rad", cfg.belt_load_angle_rad),
            ("belt_load_half_width_rad", cfg.belt_load_half_width_rad),
            ("pressure_tolerance_pa", cfg.pressure_tolerance_pa),
            ("spin_tolerance_radps", cfg.spin_tolerance_radps),
        ] {
            if !v.is_finite() || (field != "belt_load_angle_rad" && v < 0.0) {
                return Err(SimError::Config {
                    field,
                    value: v.to_string(),
                });
            }
        }
        if cfg.sensor_angles_rad.iter().any(|a| !a.is_finite()) {
            return Err(SimError::Config {
                field: "sensor_angles_rad",
                value: format!("{:?}", cfg.sensor_angles_rad),
            });
        }
        let nh = cfg.harmonics;
        let force_in = cfg.coupling == HubCoupling::ForceIn;
        // the wheel coordinates are integrated when the wheel is free (force in) or held by the
        // compliant hub (motion in with `hub_compliance`)
        let wheel_dynamic = force_in || cfg.params.extensions.hub_compliance.is_some();
        let mut blocks = Vec::with_capacity(nh + 1);
        let (mut xo, mut fo) = (0, 0);
        let mut maxaug = 0;
        for n in 0..=nh {
            let (coords, _) = model::layout(&cfg.params, n);
            let coords_v = coords.clone();
            let nw = coords
                .iter()
                .filter(|(k, _)| matches!(k, Coord::WheelX | Coord::WheelZ | Coord::WheelGamma))
                .count();
            let nr = coords.len() - nw;
            let mut ix = [0usize; 8];
            for (slot, (kind, sin)) in [
                (Coord::BeltR, false),
                (Coord::BeltR, true),
                (Coord::BeltT, false),
                (Coord::BeltT, true),
                (Coord::SideR, false),
                (Coord::SideR, true),
                (Coord::SideT, false),
                (Coord::SideT, true),
            ]
            .into_iter()
            .enumerate()
            {
                if n == 0 && sin {
                    continue;
                }
                ix[slot] = coords
                    .iter()
                    .position(|&c| c == (kind, sin))
                    .ok_or_else(|| SimError::Model {
                        message: format!("harmonic {n} has no {kind:?} coordinate"),
                    })?;
            }
            let d = if wheel_dynamic { nr + nw } else { nr };
            // inputs: n ≤ 1 take wheel-spring and hub loads on every coordinate; n ≥ 2 only the
            // belt loads, on the first 4 coordinates (checked)
            let ncol = if n <= 1 {
                d
            } else {
                ix[..4].iter().max().map_or(0, |&m| m + 1)
            };
            maxaug = maxaug.max(DiscreteBlock::aug_dim(d));
            let nf = nr + nw;
            if nf > MAX_DIM {
                return Err(SimError::Model {
                    message: format!(
                        "harmonic {n} has {nf} coordinates, the engine supports {MAX_DIM}"
                    ),
                });
            }
            blocks.push(Block {
                n,
                d,
                nr,
                nw,
                ix,
                coords: coords_v,
                xo,
                fo,
                ncol,
                cont: ContinuousBlock {
                    d,
                    a: vec![0.0; 4 * d * d],
                    b: vec![0.0; 2 * d * d],
                },
                disc: DiscreteBlock::with_dim(d),
                odd: DiscreteBlock::with_dim(d),
                modal: None,
                grow: [
                    ix[0],
                    ix[1],
                    ix[2],
                    ix[3],
                    d + ix[0],
                    d + ix[1],
                    d + ix[2],
                    d + ix[3],
                ],
                gv8: Aligned::zeros(16 * d),
                kf: vec![0.0; nf * nf],
                cf: vec![0.0; nf * nf],
                mf: vec![0.0; nf * nf],
            });
            xo += 2 * d;
            fo += d;
        }
        let p = cfg.contact.points;
        let kc = 2 * nh + 1;
        let r = cfg.params.geometry.belt_radius_m;
        let aw = cfg.contact.window_half_angle_rad;
        let dphi = 2.0 * aw / (p - 1) as f64;
        let mut phi = vec![0.0; p];
        let mut w = vec![0.0; p];
        for j in 0..p {
            phi[j] = -0.5 * PI - aw + j as f64 * dphi;
            w[j] = r * dphi * if j == 0 || j == p - 1 { 0.5 } else { 1.0 };
        }
        let trig_row = |a: f64, out: &mut [f64], dout: Option<&mut [f64]>| {
            out[0] = 1.0;
            for n in 1..=nh {
                let (s, c) = (n as f64 * a).sin_cos();
                out[2 * n - 1] = c;
                out[2 * n] = s;
            }
            if let Some(dout) = dout {
                dout[0] = 0.0;
                for n in 1..=nh {
                    let (s, c) = (n as f64 * a).sin_cos();
                    dout[2 * n - 1] = -(n as f64) * s;
                    dout[2 * n] = n as f64 * c;
                }
            }
        };
        let kp = kern::padded(kc);
        let mut trig = vec![0.0; p * kp];
        for j in 0..p {
            trig_row(phi[j], &mut trig[j * kp..j * kp + kc], None);
        }
        let pp = p + 2 * kern::LANES;
        let mut tt = vec![0.0; kc * pp];
        for j in 0..p {
            for k in 0..kc {
                tt[k * pp + j] = trig[j * kp + k];
            }
        }
        let mut sens_trig = vec![0.0; 16 * kc];
        for (i, &a) in cfg.sensor_angles_rad.iter().enumerate() {
            trig_row(a, &mut sens_trig[i * kc..(i + 1) * kc], None);
        }
        let mut sens_tt = vec![0.0; kc * 16];
        for i in 0..16 {
            for k in 0..kc {
                sens_tt[k * 16 + i] = sens_trig[i * kc + k];
            }
        }
        let mut load_trig = vec![0.0; kc];
        trig_row(cfg.belt_load_angle_rad, &mut load_trig, None);
        // station tables padded to pp (16-station passes); padding stations weigh 0
        let pad = |v: Vec<f64>| -> Vec<f64> {
            let mut v = v;
            v.resize(pp, 0.0);
            v
        };
        let sinp: Vec<f64> = phi.iter().map(|a| a.sin()).collect();
        let inv_sinp = pad(sinp.iter().map(|s| 1.0 / s).collect());
        let sinp = pad(sinp);
        let cosp = pad(phi.iter().map(|a| a.cos()).collect());
        let w = pad(w);
        // padding stations: gap = δ = −∞ (never candidates, never in contact)
        let mut ur_last = vec![f64::INFINITY; p];
        ur_last.resize(pp, 0.0);
        let mut gap = vec![0.0; p];
        gap.resize(pp, f64::NEG_INFINITY);
        let mut delta = vec![0.0; p];
        delta.resize(pp, f64::NEG_INFINITY);
        let p0 = cfg.params.pressure_law.reference_pressure_pa;
        let inputs = SlaveInputs {
            inflation_pressure_pa: p0,
            ..Default::default()
        };
        let mut s = Self {
            inputs,
            outputs: SlaveOutputs::default(),
            detail_stale: true,
            out_inputs: SlaveInputs::default(),
            time: 0.0,
            h_int: cfg.internal_step_s,
            omega_max: 0.0,
            p_cur: p0,
            om_cur: 0.0,
            x: vec![0.0; xo],
            xn: vec![0.0; xo],
            z: vec![0.0; xo],
            zn: vec![0.0; xo],
            z_valid: false,
            x_stale: false,
            grp: {
                let ng = nh.div_ceil(GL);
                Groups {
                    on: true,
                    b0: 2,
                    nb: 0,
                    wide: false,
                    tab: Aligned::zeros(ng * GTAB + GTAB_W - GTAB),
                    z: Aligned::zeros(ng * GS * GL),
                    fc: vec![0.0; ng * GW * GL],
                    w_om: f64::NAN,
                    fresh: false,
                }
            },
            f: vec![0.0; fo],
            fconst: vec![0.0; fo],
            fconst_key: None,
            fbase: vec![0.0; fo],
            travel: 0.0,
            x0: 0.0,
            wx: 0.0,
            started: false,
            odd_h: f64::NAN,
            kc,
            kp,
            phi,
            sinp,
            inv_sinp,
            cosp,
            w,
            trig: Aligned::from_slice(&trig),
            tt: Aligned::from_slice(&tt),
            tr: Aligned::from_slice(&kern::trig_rec_rows(
                &tt[pp..2 * pp],
                &tt[2 * pp..3 * pp],
                kc,
                pp,
            )),
            pp,
            sens_tt,
            load_trig,
            a_ur: vec![0.0; kp],
            a_vr: vec![0.0; kp],
            a_ut: vec![0.0; kp],
            a_vt: vec![0.0; kp],
            a_sr: vec![0.0; kc],
            a_st: vec![0.0; kc],
            a_ar: vec![0.0; kc],
            q_r: vec![0.0; kp],
            q_t: vec![0.0; kp],
            a_w: vec![0.0; kp],
            ur_last,
            drift_at: vec![0.0; pp],
            drift: 0.0,
            a_ur_prev: vec![0.0; kp],
            delta,
            press: vec![0.0; pp],
            gap,
            flat_key: None,
            dhs: vec![0.0; pp],
            c_qr: vec![0.0; pp],
            c_qt: vec![0.0; pp],
            c_en: vec![0.0; pp],
            road_hint: 0,
            kernels: Kernels::available(),
            acc: vec![0.0; xo],
            rk: vec![0.0; 5 * xo],
            aug: vec![0.0; maxaug * maxaug],
            scratch: ExpmScratch::new(maxaug),
            contact_energy: 0.0,
            station_eval_count: 0,
            skip_enabled: true,
            blocks,
            cfg,
        };
        s.h_int = s.step_rule();
        s.rebuild(p0, 0.0)?;
        s.refresh();
        Ok(s)
    }

    fn step_rule(&self) -> f64 {
        let c = &self.cfg.contact;
        let rho_a = self.cfg.params.belt.mass_per_length_kg_per_m;
        let mut h = self.cfg.internal_step_s;
        if c.enabled {
            if c.tread_stiffness_n_per_m2 > 0.0 {
                h = h.min(0.2 / (c.tread_stiffness_n_per_m2 / rho_a).sqrt());
            }
            if c.tread_damping_ns_per_m2 > 0.0 {
                h = h.min(0.2 * rho_a / c.tread_damping_ns_per_m2);
            }
        }
        h
    }

    /// (Re)build all block matrices for pressure `p` (Pa) and model spin `om` (rad/s).
    fn rebuild(&mut self, p: f64, om: f64) -> Result<(), SimError> {
        self.fconst_key = None;
        // x is the state that carries over to the new matrices (z is re-derived from it)
        self.ensure_physical();
        let params = &self.cfg.params;
        if params.extensions.nonuniformity.is_some() && om != 0.0 {
            // The point mass turns with the wheel: the fixed-frame matrices would be time-varying
            // (the core freezes the mass at t = 0, exact only at Ω = 0).
            return Err(SimError::Model {
                message: format!(
                    "extension `nonuniformity` is supported only for a standing tyre \
                     (wheel_omega_radps = 0), got spin {} rad/s",
                    -om
                ),
            });
        }
        let rc = model::ring_consts(params, p, om);
        let force_in = self.cfg.coupling == HubCoupling::ForceIn;
        let hub = self.hub_springs();
        let mut wmax: f64 = 0.0;
        for b in self.blocks.iter_mut() {
            let pb = model::block(
                params,
                &rc,
                b.n,
                self.cfg.damping_enabled,
                BlockFrame::Fixed,
            );
            let nf = b.nr + b.nw;
            debug_assert_eq!(pb.dim(), nf);
            for i in 0..nf {
                for j in 0..nf {
                    b.kf[i * nf + j] = pb.k[(i, j)];
                    b.cf[i * nf + j] = pb.c[(i, j)];
                    b.mf[i * nf + j] = pb.m[(i, j)];
                }
            }
            let d = b.d;
            let gc = &pb.g + &pb.c;
            let (m, gc, k) = if force_in {
                (pb.m.clone(), gc, pb.k.clone())
            } else if let Some((k_hub, k_rot)) = hub {
                // motion in, compliant hub: the wheel hangs on the hub springs (the core's
                // `hub_compliance` terms; the prescribed hub motion enters as a force)
                let mut k = pb.k.clone();
                match b.n {
                    0 => k[(b.nr, b.nr)] += k_rot,
                    1 => {
                        k[(b.nr, b.nr)] += k_hub;
                        k[(b.nr + 1, b.nr + 1)] += k_hub;
                    }
                    _ => {}
                }
                (pb.m.clone(), gc, k)
            } else {
                (
                    pb.m.view((0, 0), (d, d)).into_owned(),
                    gc.view((0, 0), (d, d)).into_owned(),
                    pb.k.view((0, 0), (d, d)).into_owned(),
                )
            };
            // ω_max estimate: largest eigenvalue of L⁻¹ K_sym L⁻ᵀ, M = L Lᵀ (M is not diagonal
            // with the non-uniformity extension).
            let mk = DMatrixExt::sym_scaled(&m, &k).ok_or_else(|| SimError::Numerics {
                message: format!("mass matrix not positive definite, harmonic {}", b.n),
            })?;
            let ev = nalgebra::SymmetricEigen::new(mk).eigenvalues;
            wmax = wmax.max(ev.iter().fold(0.0f64, |a, &l| a.max(l)).sqrt());
            b.cont = ContinuousBlock::new(&m, &gc, &k).ok_or_else(|| SimError::Numerics {
                message: format!("singular mass matrix, harmonic {}", b.n),
            })?;
            b.disc
                .compute(&b.cont, self.h_int, &mut self.aug, &mut self.scratch)
                .map_err(|e| SimError::Numerics {
                    message: format!("expm harmonic {}: {e:?}", b.n),
                })?;
            b.modal = ModalBlock::new(&b.cont, &b.disc, b.ncol, Some((&m, &k)));
            let s = 2 * d;
            let gv8 = b.gv8.get_mut();
            gv8.fill(0.0);
            for (i, &row) in b.grow.iter().enumerate() {
                if b.n == 0 && i % 2 == 1 {
                    continue;
                }
                for k in 0..s {
                    gv8[k * 8 + i] = match &b.modal {
                        Some(md) => md.row(row)[k],
                        None => f64::from(k == row),
                    };
                }
            }
        }
        self.build_groups();
        self.z_valid = false;
        self.omega_max = wmax;
        self.p_cur = p;
        self.om_cur = om;
        self.odd_h = f64::NAN;
        Ok(())
    }

    /// Lane-wise group tables from the blocks n ≥ 2 (or no groups, see [`Groups`]).
    fn build_groups(&mut self) {
        self.fconst_key = None;
        let g = &mut self.grp;
        // a lane: a modal block of 16 states, the belt loads on coordinates 0..4 (then the table's
        // columns are in coordinate order, as the block's own step sums them), and no other
        // input (n ≥ 2) or at most 8 (n = 1, the wide group)
        let belt = |b: &Block| b.modal.is_some() && 2 * b.d == GS && b.ix[..GC] == [0, 1, 2, 3];
        let nbk = self.blocks.len();
        let ok = g.on && nbk > 2 && self.blocks[2..].iter().all(|b| belt(b) && b.ncol == GC);
        g.wide = ok && belt(&self.blocks[1]) && self.blocks[1].ncol <= GW;
        g.b0 = if g.wide { 1 } else { 2 };
        g.nb = if ok { nbk - g.b0 } else { 0 };
        // w rows: built by `const_forces` from the spin input
        g.w_om = f64::NAN;
        g.fresh = false;
        if !ok {
            return;
        }
        let rest = &self.blocks[g.b0..];
        g.tab.get_mut().fill(0.0);
        for (k, b) in rest.iter().enumerate() {
            let (r, l) = (g.tab_range(k / GL), k % GL);
            let nc = if g.wide && k < GL { GW } else { GC };
            let t = &mut g.tab.get_mut()[r];
            let Some(m) = &b.modal else { continue };
            let (ea, eb, g0t) = m.step_tables();
            let gv8 = b.gv8.get();
            for j in 0..GS {
                t[gidx(nc, 0, j, l)] = ea[j];
                t[gidx(nc, 1, j, l)] = eb[j];
                // input column c = coordinate c
                for c in 0..b.ncol {
                    t[gidx(nc, 2 + c, j, l)] = g0t[c * GS + j];
                }
                // u_r and u̇_r rows (cos, sin); the w rows follow the spin
                for (r, src) in [0, 1, 4, 5].into_iter().enumerate() {
                    t[gidx(nc, 2 + nc + r, j, l)] = gv8[j * 8 + src];
                }
            }
        }
    }

    /// Hub springs `(k_hub N/m, k_hub_rot N·m/rad)` of the `hub_compliance` extension, when the
    /// coupling is motion in (the rim hangs on them from the prescribed hub); `None` otherwise.
    /// In force-in mode the hub is a massless point: the applied loads pass straight to the rim
    /// and the springs only offset the reported hub position (see `update_hub_outputs`).
    fn hub_springs(&self) -> Option<(f64, f64)> {
        match (
            &self.cfg.params.extensions.hub_compliance,
            self.cfg.coupling,
        ) {
            (Some(h), HubCoupling::MotionIn) => {
                Some((h.translational_n_per_m, h.rotational_nm_per_rad))
            }
            _ => None,
        }
    }

    /// Mutable access to the inputs (held constant over the next `do_step`).
    pub fn inputs_mut(&mut self) -> &mut SlaveInputs {
        &mut self.inputs
    }

    /// Current inputs.
    pub fn inputs(&self) -> &SlaveInputs {
        &self.inputs
    }

    /// All outputs, consistent with the state at the end of the last step and the inputs held
    /// over it. The sensors, the contact patch and the energy are evaluated here, on the first
    /// call after a step (about the cost of one contact evaluation); the hub part is already
    /// current, see [`TireSlave::hub_outputs`].
    pub fn outputs(&mut self) -> &SlaveOutputs {
        if self.detail_stale {
            self.refresh_detail();
        }
        &self.outputs
    }

    /// The hub forces and motion and the deflection at the end of the last step: what a
    /// vehicle master reads every communication step. Always current (computed by every step
    /// from the wheel rows of harmonics 0 and 1, no contact evaluation); equal to the same
    /// fields of [`TireSlave::outputs`].
    pub fn hub_outputs(&self) -> HubOutputs {
        let o = &self.outputs;
        HubOutputs {
            fx_hub_n: o.fx_hub_n,
            fz_hub_n: o.fz_hub_n,
            my_hub_nm: o.my_hub_nm,
            hub_x_m: o.hub_x_m,
            hub_z_m: o.hub_z_m,
            hub_vx_mps: o.hub_vx_mps,
            hub_vz_mps: o.hub_vz_mps,
            deflection_m: o.deflection_m,
        }
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Configuration.
    pub fn config(&self) -> &SlaveConfig {
        &self.cfg
    }

    /// Internal sub-step actually used (s), after the step rule.
    pub fn internal_step(&self) -> f64 {
        self.h_int
    }

    /// ω_max·h_int of the highest retained mode (rad) — a diagnostic, see the module docs.
    pub fn omega_max_h(&self) -> f64 {
        self.omega_max * self.h_int
    }

    /// Highest undamped angular frequency of the blocks (rad/s).
    pub fn omega_max(&self) -> f64 {
        self.omega_max
    }

    /// The raw state vector: per harmonic n = 0..=N, `[q; q̇]` of the block (fixed frame).
    pub fn state(&mut self) -> &[f64] {
        self.ensure_physical();
        &self.x
    }

    /// Mutable raw state (for tests and initial conditions); outputs refresh on the next step
    /// or on [`TireSlave::refresh_outputs`].
    pub fn state_mut(&mut self) -> &mut [f64] {
        // the outputs stay those of the state before the edit
        if self.detail_stale {
            self.refresh_detail();
        }
        self.ensure_physical();
        self.z_valid = false;
        &mut self.x
    }

    /// Recompute the outputs from the current state and inputs.
    pub fn refresh_outputs(&mut self) {
        self.refresh();
    }

    /// Offsets `(state offset, coordinate count)` of harmonic n in [`TireSlave::state`].
    pub fn block_layout(&self, n: usize) -> Option<(usize, usize)> {
        self.blocks.get(n).map(|b| (b.xo, b.d))
    }

    /// The matrices harmonic n is currently integrated with (fixed frame, at the pressure and
    /// spin of the last rebuild), over the wheel-including coordinates `coords` (ring and
    /// extension coordinates first, wheel last): M (kg), K̃ (N/m, incl. Ω G D, Ω² M D², Ω C D),
    /// C (N·s/m), row-major `coords.len()²`.
    pub fn block_matrices(&self, n: usize) -> Option<BlockMatrices<'_>> {
        self.blocks.get(n).map(|b| BlockMatrices {
            coords: &b.coords,
            m: &b.mf,
            k: &b.kf,
            c: &b.cf,
        })
    }

    /// Normal pressure per unit belt length at each contact station at the current state (N/m)
    /// (evaluated with the deferred outputs, see [`TireSlave::outputs`]).
    pub fn station_pressures(&mut self) -> &[f64] {
        if self.detail_stale {
            self.refresh_detail();
        }
        &self.press[..self.phi.len()]
    }

    /// Fixed-frame angles of the contact stations (rad).
    pub fn station_angles(&self) -> &[f64] {
        &self.phi
    }

    /// Number of harmonic blocks stepped in modal form (the others, e.g. the rigid-body wheel
    /// blocks of force-in coupling, which are defective, use the dense exact step).
    pub fn modal_blocks(&self) -> usize {
        self.blocks.iter().filter(|b| b.modal.is_some()).count()
    }

    /// Switch the conservative contact skip off (every station evaluated every sub-step) or on
    /// (default). Results are identical either way; for tests and benchmarks.
    pub fn set_contact_skip(&mut self, on: bool) {
        self.skip_enabled = on;
    }

    /// Step the harmonics in lane-wise groups (default, where the blocks allow it) or each block
    /// alone. Same results up to round-off (bit for bit with the spin input 0); for tests and
    /// benchmarks. The modal coordinates are recomputed from x at the next step (round-off),
    /// so switch before the first step for a bit-exact comparison.
    pub fn set_lane_groups(&mut self, on: bool) {
        self.grp.on = on;
        self.build_groups();
        self.z_valid = false;
    }

    /// Blocks stepped in lane-wise groups (see [`TireSlave::set_lane_groups`]).
    pub fn lane_grouped_blocks(&self) -> usize {
        self.grp.nb
    }

    /// Total number of contact stations whose u_r was evaluated so far (stations skipped by the
    /// no-contact bound are not counted; diagnostic for benchmarks).
    pub fn station_evaluations(&self) -> u64 {
        self.station_eval_count
    }

    /// Back to t = 0, at rest, inputs at their initial values; the configuration is kept.
    pub fn reset(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
        self.z_valid = false;
        self.x_stale = false;
        self.time = 0.0;
        self.travel = 0.0;
        self.x0 = 0.0;
        self.wx = 0.0;
        self.started = false;
        self.inputs = SlaveInputs {
            inflation_pressure_pa: self.cfg.params.pressure_law.reference_pressure_pa,
            ..Default::default()
        };
        let p0 = self.inputs.inflation_pressure_pa;
        if p0 != self.p_cur || self.om_cur != 0.0 {
            // Parameters were validated at construction; the rebuild cannot fail then.
            let _ = self.rebuild(p0, 0.0);
        }
        self.const_forces_at_wx();
        self.refresh();
    }

    fn check_inputs(&self) -> Result<(), SimError> {
        let i = &self.inputs;
        let all = [
            ("hub_x_m", i.hub_x_m),
            ("hub_z_m", i.hub_z_m),
            ("hub_vx_mps", i.hub_vx_mps),
            ("hub_vz_mps", i.hub_vz_mps),
            ("wheel_omega_radps", i.wheel_omega_radps),
            ("hub_fx_n", i.hub_fx_n),
            ("hub_fz_n", i.hub_fz_n),
            ("hub_my_nm", i.hub_my_nm),
            ("belt_load_radial_n", i.belt_load_radial_n),
            ("belt_load_tangential_n", i.belt_load_tangential_n),
            ("road_height_m", i.road_height_m),
            ("road_slope_rad", i.road_slope_rad),
            ("inflation_pressure_pa", i.inflation_pressure_pa),
        ];
        for (field, value) in all {
            if !value.is_finite() {
                return Err(SimError::Input { field, value });
            }
        }
        if i.inflation_pressure_pa < 0.0 {
            return Err(SimError::Input {
                field: "inflation_pressure_pa",
                value: i.inflation_pressure_pa,
            });
        }
        if i.road_slope_rad.abs() >= 1.0 {
            return Err(SimError::Input {
                field: "road_slope_rad",
                value: i.road_slope_rad,
            });
        }
        Ok(())
    }

    /// What every step does first, for both integrators: check that `t_s` continues the slave
    /// time (1e-9 relative), validate the inputs, rebuild the blocks when pressure or spin moved
    /// beyond their tolerances, and refresh the input-constant forces.
    fn begin_step(&mut self, t_s: f64) -> Result<(), SimError> {
        if !t_s.is_finite() || (t_s - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            return Err(SimError::Step {
                message: format!("t = {t_s} does not match the slave time {}", self.time),
            });
        }
        self.check_inputs()?;
        if !self.started {
            self.x0 = self.inputs.hub_x_m;
            self.started = true;
        }
        let p = self.inputs.inflation_pressure_pa;
        let om = -self.inputs.wheel_omega_radps;
        if (p - self.p_cur).abs() > self.cfg.pressure_tolerance_pa
            || (om - self.om_cur).abs() > self.cfg.spin_tolerance_radps
        {
            self.rebuild(p, om)?;
        }
        self.const_forces();
        if matches!(self.cfg.road, Road::Flat) {
            self.flat_gaps();
        }
        Ok(())
    }

    /// Station gaps R + (R − h_j)/sin φ_j of the flat road, h_j = road_height + tan(slope)·x_j.
    /// Recomputed only when the road inputs changed (they rarely do; the gaps are otherwise
    /// constant, and the road is fixed by the configuration).
    fn flat_gaps(&mut self) {
        // they depend on these two inputs only (tan and a station pass per step otherwise)
        let key = (
            self.inputs.road_height_m.to_bits(),
            self.inputs.road_slope_rad.to_bits(),
        );
        if self.flat_key == Some(key) {
            return;
        }
        self.flat_key = Some(key);
        let r = self.cfg.params.geometry.belt_radius_m;
        let slope = self.inputs.road_slope_rad.tan();
        for j in 0..self.phi.len() {
            let h = self.inputs.road_height_m + slope * (r * self.cosp[j]);
            self.gap[j] = r + (r - h) * self.inv_sinp[j];
            self.dhs[j] = 0.0;
        }
    }

    /// Advance from `t_s` (must equal [`TireSlave::time`] within 1e-9 relative) by `h_s` > 0.
    /// No allocation unless the pressure or spin input moved beyond its tolerance.
    pub fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SimError> {
        // SAFETY (every `unsafe` dispatch of this type: step, reference step, deferred outputs,
        // x = V z): `kernels` never exceeds `Kernels::available()`, so the CPU has the features
        // the called function enables.
        #[cfg(target_arch = "x86_64")]
        match self.kernels {
            Kernels::Avx512 => return unsafe { self.do_step_avx512(t_s, h_s) },
            Kernels::Avx2Fma => return unsafe { self.do_step_avx2(t_s, h_s) },
            Kernels::Baseline => {}
        }
        self.do_step_impl::<false>(t_s, h_s)
    }

    /// [`TireSlave::do_step`] compiled for AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn do_step_avx512(&mut self, t_s: f64, h_s: f64) -> Result<(), SimError> {
        self.do_step_impl::<true>(t_s, h_s)
    }

    /// [`TireSlave::do_step`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn do_step_avx2(&mut self, t_s: f64, h_s: f64) -> Result<(), SimError> {
        self.do_step_impl::<true>(t_s, h_s)
    }

    /// All outputs at the current state and inputs.
    fn refresh(&mut self) {
        self.update_hub_outputs();
        self.refresh_detail();
    }

    /// The deferred outputs (sensors, patch, energy), in the same instantiation as the steps
    /// (so that a restored or refreshed slave reports bit-identical outputs).
    fn refresh_detail(&mut self) {
        // SAFETY: as in `do_step`.
        #[cfg(target_arch = "x86_64")]
        match self.kernels {
            Kernels::Avx512 => return unsafe { self.update_detail_outputs_avx512() },
            Kernels::Avx2Fma => return unsafe { self.update_detail_outputs_avx2() },
            Kernels::Baseline => {}
        }
        self.update_detail_outputs::<false>();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn update_detail_outputs_avx512(&mut self) {
        self.update_detail_outputs::<true>();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn update_detail_outputs_avx2(&mut self) {
        self.update_detail_outputs::<true>();
    }

    /// Run the steps in compilation `k`, or the best one below it that this CPU supports;
    /// returns the one used. Default: [`Kernels::available`]. For tests and benchmarks.
    pub fn set_kernels(&mut self, k: Kernels) -> Kernels {
        // deferred outputs belong to the compilation the step ran in
        if self.detail_stale {
            self.refresh_detail();
        }
        // the next sub-step gathers again, in the new compilation
        self.grp.fresh = false;
        self.kernels = k.min(Kernels::available());
        self.kernels
    }

    /// The compilation of the step kernels in use.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    #[inline(always)]
    fn do_step_impl<const F: bool>(&mut self, t_s: f64, h_s: f64) -> Result<(), SimError> {
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(SimError::Step {
                message: format!("step size h = {h_s} must be finite and > 0"),
            });
        }
        self.begin_step(t_s)?;
        self.ensure_modal();
        let ratio = h_s / self.h_int;
        let nr = ratio.round();
        let (nfull, rem) = if (ratio - nr).abs() <= 1e-9 * ratio.max(1.0) {
            (nr as u64, 0.0)
        } else {
            let nf = ratio.floor();
            (nf as u64, h_s - nf * self.h_int)
        };
        for _ in 0..nfull {
            self.substep_modal::<F>(self.h_int);
        }
        if rem > 0.0 {
            if self.odd_h != rem {
                for b in self.blocks.iter_mut() {
                    b.odd
                        .compute(&b.cont, rem, &mut self.aug, &mut self.scratch)
                        .map_err(|e| SimError::Numerics {
                            message: format!("expm remainder step: {e:?}"),
                        })?;
                }
                self.odd_h = rem;
            }
            self.sync_physical::<F>();
            self.substep::<F>(true, rem);
            self.z_valid = false;
            self.ensure_modal();
        }
        // x = V z only where the hub outputs read it; the rest on demand
        let hub_blocks = self.blocks.len().min(2);
        self.sync_physical_blocks::<F>(0..hub_blocks);
        self.x_stale = hub_blocks < self.blocks.len();
        self.time = t_s + h_s;
        self.update_hub_outputs();
        Ok(())
    }

    /// Generalised forces constant over the communication step: belt load and (motion-in) the
    /// wheel springs/dampers acting on the ring from the prescribed hub motion.
    fn const_forces(&mut self) {
        self.wx = self.inputs.hub_x_m - self.x0 - self.travel;
        self.const_forces_at_wx();
    }

    /// `fconst` from the inputs and the recorded hub offset `wx` (also after a restore or a
    /// reset, where the deferred belt accelerations need the loads of the state's step).
    fn const_forces_at_wx(&mut self) {
        let i = self.inputs;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        let (wx, wz) = (self.wx, i.hub_z_m);
        let key = [
            i.belt_load_radial_n,
            i.belt_load_tangential_n,
            i.hub_fx_n,
            i.hub_fz_n,
            i.hub_my_nm,
        ]
        .map(f64::to_bits);
        if self.fconst_key == Some(key) {
            // only the motion-in wheel terms of n = 1 moved: those rows (same operations as
            // below) and that block's group columns
            if motion_in && self.blocks.len() > 1 && self.blocks[1].n == 1 {
                let b = &self.blocks[1];
                let (fo, nf) = (b.fo, b.nr + b.nw);
                let rows = if hub.is_some() { nf } else { b.nr };
                for r in 0..rows {
                    let kx = b.kf[r * nf + b.nr];
                    let kz = b.kf[r * nf + b.nr + 1];
                    let cz = b.cf[r * nf + b.nr + 1];
                    self.fconst[fo + r] = self.fbase[r] - (kx * wx + kz * wz + cz * i.hub_vz_mps);
                }
                let g = &mut self.grp;
                if let Some((gi, l)) = g.lane(1) {
                    let fc = &mut g.fc[gi * GW * GL..(gi + 1) * GW * GL];
                    for c in 0..b.ncol {
                        fc[c * GL + l] = self.fconst[fo + c];
                    }
                }
            }
        } else {
            self.const_forces_all();
            self.fconst_key = Some(key);
        }
        // f = fconst except on the belt-load coordinates, which `total_forces_from` rewrites
        self.f.copy_from_slice(&self.fconst);
        self.spin_rows();
    }

    /// All of `fconst` and the group columns (and `fbase`).
    fn const_forces_all(&mut self) {
        self.fconst.iter_mut().for_each(|v| *v = 0.0);
        let i = self.inputs;
        let hw = self.cfg.belt_load_half_width_rad;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        let (wx, wz) = (self.wx, i.hub_z_m);
        for b in &self.blocks {
            let fo = b.fo;
            let n = b.n as f64;
            let sinc = if hw > 0.0 && b.n > 0 {
                (n * hw).sin() / (n * hw)
            } else {
                1.0
            };
            let ix = &b.ix;
            if b.n == 0 {
                self.fconst[fo + ix[0]] += i.belt_load_radial_n;
                self.fconst[fo + ix[2]] += i.belt_load_tangential_n;
            } else {
                // trig of the fixed load angle, precomputed in `new`
                let (s, c) = (self.load_trig[2 * b.n], self.load_trig[2 * b.n - 1]);
                self.fconst[fo + ix[0]] += sinc * i.belt_load_radial_n * c;
                self.fconst[fo + ix[1]] += sinc * i.belt_load_radial_n * s;
                self.fconst[fo + ix[2]] += sinc * i.belt_load_tangential_n * c;
                self.fconst[fo + ix[3]] += sinc * i.belt_load_tangential_n * s;
            }
            let nf = b.nr + b.nw;
            if motion_in && b.n == 1 {
                // f = −K̃_{:,w} w − C_{:,w} ẇ, w = (x_rel, z), ẇ = (0, vz), on the ring (rigid hub)
                // or on the ring and the rim offset e = rim − hub (compliant hub: the hub springs
                // act on e alone, so a stiff hub tends to the rigid one)
                let rows = if hub.is_some() { nf } else { b.nr };
                self.fbase[..rows].copy_from_slice(&self.fconst[fo..fo + rows]);
                for r in 0..rows {
                    let kx = b.kf[r * nf + b.nr];
                    let kz = b.kf[r * nf + b.nr + 1];
                    let cz = b.cf[r * nf + b.nr + 1];
                    self.fconst[fo + r] -= kx * wx + kz * wz + cz * i.hub_vz_mps;
                }
            }
            if !motion_in {
                if b.n == 1 {
                    self.fconst[fo + b.nr] += i.hub_fx_n;
                    self.fconst[fo + b.nr + 1] += i.hub_fz_n;
                }
                if b.n == 0 {
                    // γ is counter-clockwise in φ (about −Y): torque on γ = −My.
                    self.fconst[fo + b.nr] -= i.hub_my_nm;
                }
            }
        }
        let g = &mut self.grp;
        for (k, b) in self.blocks[g.b0..g.b0 + g.nb].iter().enumerate() {
            let (gi, l) = (k / GL, k % GL);
            let fc = &mut g.fc[gi * GW * GL..(gi + 1) * GW * GL];
            for c in 0..b.ncol {
                fc[c * GL + l] = self.fconst[b.fo + c];
            }
        }
    }

    /// The w rows of the group tables for the current spin input (when it changed).
    fn spin_rows(&mut self) {
        let g = &mut self.grp;
        // rows of w = u̇_θ + Ω ∂u_θ/∂φ for the spin input: (cos, sin) = (v_c + Ωn u_s, v_s − Ωn u_c)
        let om = -self.inputs.wheel_omega_radps;
        if om.to_bits() != g.w_om.to_bits() && g.nb > 0 {
            for (k, b) in self.blocks[g.b0..g.b0 + g.nb].iter().enumerate() {
                let (r, l) = (g.tab_range(k / GL), k % GL);
                let nc = if g.wide && k < GL { GW } else { GC };
                let t = &mut g.tab.get_mut()[r];
                let (gv8, on) = (b.gv8.get(), om * b.n as f64);
                for j in 0..GS {
                    let v = &gv8[j * 8..j * 8 + 8];
                    t[gidx(nc, 2 + nc + 4, j, l)] = v[6] + on * v[3];
                    t[gidx(nc, 2 + nc + 5, j, l)] = v[7] - on * v[2];
                }
            }
            g.w_om = om;
            g.fresh = false;
        }
    }

    /// As [`Self::gather`], from the modal coordinates, and a_w: the grouped harmonics by
    /// [`linear::group_gather`] unless the previous sub-step's fused gather is still `fresh`,
    /// the others by their 8 belt rows of V ([`kern::gather8`]).
    #[inline(always)]
    fn gather_modal<const F: bool>(&mut self) {
        let (b0, nb) = (self.grp.b0, self.grp.nb);
        if !self.grp.fresh {
            for g in 0..self.grp.count() {
                let mut out = [0.0; GR * GL];
                let (tab, z) = (
                    &self.grp.tab.get()[self.grp.tab_range(g)],
                    &self.grp.z.get()[g * GS * GL..(g + 1) * GS * GL],
                );
                if self.grp.wide && g == 0 {
                    linear::group_gather::<F, true>(tab, z, &mut out);
                } else {
                    linear::group_gather::<F, false>(tab, z, &mut out);
                }
                let first = b0 + g * GL;
                let nl = GL.min(b0 + nb - first);
                scatter_rows(
                    &out,
                    2 * first - 1,
                    nl,
                    &mut self.a_ur,
                    &mut self.a_vr,
                    &mut self.a_w,
                );
            }
        }
        let om = -self.inputs.wheel_omega_radps;
        let n = self.blocks.len();
        let (before, after) = (&self.blocks[..b0.min(n)], &self.blocks[(b0 + nb).min(n)..]);
        for b in before.iter().chain(after) {
            let s = 2 * b.d;
            let gv = kern::gather8::<F>(b.gv8.get(), &self.z[b.xo..b.xo + s]);
            let g = |i: usize| gv[i];
            if b.n == 0 {
                self.a_ur[0] = g(0);
                self.a_ut[0] = g(2);
                self.a_vr[0] = g(4);
                self.a_vt[0] = g(6);
                self.a_w[0] = g(6);
            } else {
                let (k, nf) = (2 * b.n - 1, b.n as f64);
                self.a_ur[k] = g(0);
                self.a_ur[k + 1] = g(1);
                self.a_ut[k] = g(2);
                self.a_ut[k + 1] = g(3);
                self.a_vr[k] = g(4);
                self.a_vr[k + 1] = g(5);
                self.a_vt[k] = g(6);
                self.a_vt[k + 1] = g(7);
                // as in `contact_forces` for the state x
                self.a_w[k] = g(6) + om * nf * g(3);
                self.a_w[k + 1] = g(7) - om * nf * g(2);
            }
        }
    }

    /// Gather the belt coefficient vectors (ur, vr, ut, vt) from the state.
    #[inline]
    fn gather(&mut self) {
        self.grp.fresh = false;
        for b in &self.blocks {
            let x = &self.x[b.xo..b.xo + 2 * b.d];
            let d = b.d;
            let ix = &b.ix;
            if b.n == 0 {
                self.a_ur[0] = x[ix[0]];
                self.a_ut[0] = x[ix[2]];
                self.a_vr[0] = x[d + ix[0]];
                self.a_vt[0] = x[d + ix[2]];
            } else {
                let k = 2 * b.n - 1;
                self.a_ur[k] = x[ix[0]];
                self.a_ur[k + 1] = x[ix[1]];
                self.a_ut[k] = x[ix[2]];
                self.a_ut[k + 1] = x[ix[3]];
                self.a_vr[k] = x[d + ix[0]];
                self.a_vr[k + 1] = x[d + ix[1]];
                self.a_vt[k] = x[d + ix[2]];
                self.a_vt[k + 1] = x[d + ix[3]];
            }
        }
    }

    /// Station loop: fills q_r, q_t (generalised coefficients), δ and the pressure. In
    /// phases, each a straight loop that vectorises: gather the belt coefficients; road gap per
    /// station; skip bound; one pass per 16 stations (24 for a 17..24 remainder) over the range
    /// the bound leaves (u_r, u̇_r, w, δ, pressure, slip, tanh, station loads); projection of
    /// the contact range.
    #[inline(always)]
    fn contact_forces<const F: bool>(&mut self, modal: bool) {
        self.contact_energy = 0.0;
        if !self.cfg.contact.enabled {
            self.q_r.fill(0.0);
            self.q_t.fill(0.0);
            self.delta.fill(f64::NEG_INFINITY);
            self.press.fill(0.0);
            return;
        }
        if modal {
            self.gather_modal::<F>();
        } else {
            self.gather();
        }
        let (kc, kp) = (self.kc, self.kp);
        let c = &self.cfg.contact;
        let r = self.cfg.params.geometry.belt_radius_m;
        let inp = &self.inputs;
        let om = -inp.wheel_omega_radps;
        let vframe = inp.hub_vx_mps;
        // tan only where it is used (the profile road's gaps; the flat road's are from begin_step)
        let slope = if matches!(self.cfg.road, Road::Profile(_)) {
            inp.road_slope_rad.tan()
        } else {
            0.0
        };
        let cell = r * 2.0 * c.window_half_angle_rad / (c.points - 1) as f64;
        let (kt, ct, mu, ireg) = (
            c.tread_stiffness_n_per_m2,
            c.tread_damping_ns_per_m2,
            c.friction_mu,
            1.0 / c.slip_regularisation_mps,
        );
        let base = self.x0 + self.travel;
        // slip needs u̇_t + Ω ∂u_t/∂φ = Σ t_k (a_vt + Ω D a_ut)_k: one dot per station (the
        // modal gather filled a_w itself, from rows of V that include Ω D)
        if !modal {
            self.a_w[0] = self.a_vt[0];
            for n in 1..=self.cfg.harmonics {
                let nf = n as f64;
                self.a_w[2 * n - 1] = self.a_vt[2 * n - 1] + om * nf * self.a_ut[2 * n];
                self.a_w[2 * n] = self.a_vt[2 * n] - om * nf * self.a_ut[2 * n - 1];
            }
        }
        // Skip test (hot path): |u_r(φ) now − u_r(φ) then| ≤ Σ_k |Δa_ur,k| since |trig| ≤ 1, so
        // a station whose bound R + u_r,then + drift + (R − h)/sinφ is ≤ 0 cannot touch and
        // contributes exactly nothing; only it skips the projection. Off the hot path
        // (outputs, RK4) every station is evaluated (exact δ for the patch edges).
        if modal {
            // 8 partial sums (no serial add chain), a_ur_prev updated in the same pass; the
            // padding beyond kc is 0 in both
            // chunks start where the groups' scatter stores start (index 2·b0 − 1): a load
            // spanning two stores (a_ur[0] and a group's first) cannot be forwarded and waits
            let o = if self.grp.nb > 0 {
                (2 * self.grp.b0 - 1) % kern::LANES
            } else {
                0
            };
            let mut acc = [0.0; kern::LANES];
            let (a, b) = (&self.a_ur[..kp], &mut self.a_ur_prev[..kp]);
            for i in 0..o {
                acc[i] = (a[i] - b[i]).abs();
                b[i] = a[i];
            }
            let (mut ca, mut cb) = (
                a[o..].chunks_exact(kern::LANES),
                b[o..].chunks_exact_mut(kern::LANES),
            );
            for (a, b) in (&mut ca).zip(&mut cb) {
                for i in 0..kern::LANES {
                    acc[i] += (a[i] - b[i]).abs();
                }
                b.copy_from_slice(a);
            }
            // the rest up to kc (beyond it both are padding zeros)
            let m = kc.saturating_sub(kp - ca.remainder().len());
            for (i, (a, b)) in ca.remainder()[..m]
                .iter()
                .zip(cb.into_remainder())
                .enumerate()
            {
                acc[i] += (a - *b).abs();
                *b = *a;
            }
            // pairwise: the bound below waits for this sum
            let dd =
                ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
            // + 1 nm for the round-off of the station dot products
            self.drift += dd + 1e-9;
        }
        let np = self.phi.len();
        // road height h_j = road_height + tan(slope)·x_j (+ profile cell mean) and the gap; a
        // flat road's gaps are constant over a communication step: on the hot path they were
        // computed by `begin_step`
        match &self.cfg.road {
            Road::Flat => {
                if !modal {
                    self.flat_gaps();
                }
            }
            Road::Profile(prof) => {
                // stations are ordered by x_j = R cos φ_j (increasing): a monotone cursor
                let mut hint = self.road_hint;
                for j in 0..np {
                    let xj = r * self.cosp[j];
                    let (ph, pd) = prof.cell_mean_from(base + xj, cell, &mut hint);
                    let h = inp.road_height_m + slope * xj + ph;
                    self.gap[j] = r + (r - h) * self.inv_sinp[j];
                    self.dhs[j] = pd;
                }
                self.road_hint = hint;
            }
        }
        // From here on only disjoint field borrows (pointers and lengths stay in registers).
        // Station arrays are pp long; the padding stations j ≥ np have gap = δ = −∞.
        let pp = self.pp;
        let dr = self.drift;
        // 32 vector registers (AVX-512): one 16-station trig pass; AVX2: blocks of 8
        let wide = self.kernels == Kernels::Avx512;
        let delta = &mut self.delta[..pp];
        let press = &mut self.press[..pp];
        let (ur_last, drift_at) = (&mut self.ur_last[..pp], &mut self.drift_at[..pp]);
        let (gap, dhs) = (&self.gap[..pp], &self.dhs[..pp]);
        let (sinp, cosp) = (&self.sinp[..pp], &self.cosp[..pp]);
        let (inv_sinp, wt) = (&self.inv_sinp[..pp], &self.w[..pp]);
        let (c_qr, c_qt, c_en) = (
            &mut self.c_qr[..pp],
            &mut self.c_qt[..pp],
            &mut self.c_en[..pp],
        );
        // candidates: δ > 0 before the station pass. Hot path: δ = the bound (an excluded
        // station keeps it, ≤ 0); otherwise δ = +∞ at every station. Both loops vectorise.
        if modal && self.skip_enabled {
            for ((d, &g), (&ul, &da)) in delta
                .iter_mut()
                .zip(gap)
                .zip(ur_last.iter().zip(drift_at.iter()))
            {
                *d = g + ul + (dr - da);
            }
        } else {
            delta[..np].fill(f64::INFINITY);
            delta[np..].fill(f64::NEG_INFINITY);
        }
        press.fill(0.0);
        // (δ at the padding stations np.. is −∞)
        let (lo, hi) = positive_range(&delta[..kern::padded(np)]).unwrap_or((np, np));
        let (tt, tr) = (self.tt.get(), self.tr.get());
        let (a_ur, a_vr, a_w) = (&self.a_ur[..kc], &self.a_vr[..kc], &self.a_w[..kc]);
        let mut st = Stations {
            delta,
            press,
            ur_last,
            drift_at,
            c_qr,
            c_qt,
            c_en,
            gap,
            dhs,
            inv_sinp,
            sinp,
            cosp,
            wt,
            tt,
            tr,
            pp,
            a_ur,
            a_vr,
            a_w,
            law: Law {
                kt,
                ct,
                mu,
                ireg,
                om,
                vframe,
                r,
                dr,
            },
        };
        // passes of 16 stations; one of 24 where 17..24 are left (the usual ~20-station patch:
        // 24 lanes instead of 32)
        let mut evaluated = 0u64;
        let mut j0 = lo;
        while j0 < hi {
            if hi - j0 > 16 && hi - j0 <= 24 {
                evaluated += st.pass::<F, 24>(j0, wide, modal);
                j0 += 24;
            } else {
                evaluated += st.pass::<F, 16>(j0, wide, modal);
                j0 += 16;
            }
        }
        let (delta, c_qr, c_qt, c_en) = (st.delta, st.c_qr, st.c_qt, st.c_en);
        self.station_eval_count += evaluated;
        // contact stations: δ > 0 (an excluded station's δ is its bound ≤ 0, and so is every
        // station from hi on up to the padding's −∞)
        let (clo, chi) = match positive_range(&delta[lo..lo + kern::padded(hi - lo)]) {
            Some((l, h)) => (lo + l, lo + h),
            None => (np, 0),
        };
        if clo < chi {
            // in station order (exact zeros between contact stations); only the detail outputs
            // read it, after their own evaluation off the hot path
            if !modal {
                let mut e = 0.0;
                for x in &c_en[clo..chi] {
                    e += x;
                }
                self.contact_energy = e;
            }
            kern::project::<F>(
                self.trig.get(),
                kp,
                clo..chi,
                c_qr,
                c_qt,
                &mut self.q_r,
                &mut self.q_t,
                wide,
            );
        } else {
            // (the projection overwrites all kp coefficients)
            self.q_r.fill(0.0);
            self.q_t.fill(0.0);
        }
    }

    /// Total generalised force at the current state: constant part + contact, gathering the
    /// belt state from z (`modal`) or from x.
    #[inline(always)]
    fn total_forces_from<const F: bool>(&mut self, modal: bool) {
        self.contact_forces::<F>(modal);
        // the grouped blocks take fconst + q in `substep_modal`: f only for the others there
        let n = self.blocks.len();
        let (b0, e) = if modal {
            ((self.grp.b0).min(n), (self.grp.b0 + self.grp.nb).min(n))
        } else {
            (n, n)
        };
        for b in self.blocks[..b0].iter().chain(&self.blocks[e..]) {
            // the other coordinates of f hold fconst already (`const_forces_at_wx`)
            let (f, fc, ix) = (&mut self.f[b.fo..], &self.fconst[b.fo..], &b.ix);
            if b.n == 0 {
                f[ix[0]] = fc[ix[0]] + self.q_r[0];
                f[ix[2]] = fc[ix[2]] + self.q_t[0];
            } else {
                let k = 2 * b.n - 1;
                f[ix[0]] = fc[ix[0]] + self.q_r[k];
                f[ix[1]] = fc[ix[1]] + self.q_r[k + 1];
                f[ix[2]] = fc[ix[2]] + self.q_t[k];
                f[ix[3]] = fc[ix[3]] + self.q_t[k + 1];
            }
        }
    }

    /// The independent reference integrator on the same model: classical RK4 on
    /// `ẋ = A x + B f(x)` for all blocks with the contact evaluated at every stage, `n_sub`
    /// equal sub-steps over `[t, t + h]`. Explicit, so it needs `ω_max·h/n_sub < 2.8` for
    /// stability; used for cross-checks and as the dense-step baseline in the benchmarks.
    pub fn do_step_reference(&mut self, t_s: f64, h_s: f64, n_sub: usize) -> Result<(), SimError> {
        // SAFETY: as in `do_step`.
        #[cfg(target_arch = "x86_64")]
        match self.kernels {
            Kernels::Avx512 => return unsafe { self.do_step_reference_avx512(t_s, h_s, n_sub) },
            Kernels::Avx2Fma => return unsafe { self.do_step_reference_avx2(t_s, h_s, n_sub) },
            Kernels::Baseline => {}
        }
        self.do_step_reference_impl::<false>(t_s, h_s, n_sub)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn do_step_reference_avx512(
        &mut self,
        t_s: f64,
        h_s: f64,
        n_sub: usize,
    ) -> Result<(), SimError> {
        self.do_step_reference_impl::<true>(t_s, h_s, n_sub)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn do_step_reference_avx2(&mut self, t_s: f64, h_s: f64, n_sub: usize) -> Result<(), SimError> {
        self.do_step_reference_impl::<true>(t_s, h_s, n_sub)
    }

    #[inline(always)]
    fn do_step_reference_impl<const F: bool>(
        &mut self,
        t_s: f64,
        h_s: f64,
        n_sub: usize,
    ) -> Result<(), SimError> {
        if !(h_s.is_finite() && h_s > 0.0) || n_sub == 0 {
            return Err(SimError::Step {
                message: format!("reference step h = {h_s}, n_sub = {n_sub}"),
            });
        }
        self.begin_step(t_s)?;
        if self.x_stale {
            self.sync_physical::<F>();
        }
        let h = h_s / n_sub as f64;
        let nx = self.x.len();
        let v = self.inputs.hub_vx_mps;
        for _ in 0..n_sub {
            let s0 = self.travel;
            self.rk[..nx].copy_from_slice(&self.x);
            for stage in 0..4 {
                self.total_forces_from::<F>(false);
                let ko = (stage + 1) * nx;
                for b in &self.blocks {
                    let s = 2 * b.d;
                    let (head, tail) = self.rk.split_at_mut(ko);
                    let _ = head;
                    b.cont.rhs(
                        &self.x[b.xo..b.xo + s],
                        &self.f[b.fo..b.fo + b.d],
                        &mut tail[b.xo..b.xo + s],
                    );
                }
                let c = if stage == 2 { 1.0 } else { 0.5 };
                if stage < 3 {
                    for i in 0..nx {
                        self.x[i] = self.rk[i] + c * h * self.rk[ko + i];
                    }
                    self.travel = s0 + c * h * v;
                }
            }
            for i in 0..nx {
                self.x[i] = self.rk[i]
                    + h / 6.0
                        * (self.rk[nx + i]
                            + 2.0 * self.rk[2 * nx + i]
                            + 2.0 * self.rk[3 * nx + i]
                            + self.rk[4 * nx + i]);
            }
            self.travel = s0 + h * v;
        }
        self.z_valid = false;
        self.time = t_s + h_s;
        self.update_hub_outputs();
        Ok(())
    }

    /// Modal coordinates from x where they are stale.
    fn ensure_modal(&mut self) {
        if self.z_valid {
            return;
        }
        for b in &self.blocks {
            let r = b.xo..b.xo + 2 * b.d;
            match &b.modal {
                Some(m) => m.to_modal(&self.x[r.clone()], &mut self.z[r]),
                None => self.z[r.clone()].copy_from_slice(&self.x[r]),
            }
        }
        self.load_group_z();
        self.z_valid = true;
    }

    /// The grouped blocks' modal coordinates from their slices of `z`.
    fn load_group_z(&mut self) {
        self.grp.fresh = false;
        let (b0, nb) = (self.grp.b0, self.grp.nb);
        for (bi, b) in self.blocks.iter().enumerate().skip(b0).take(nb) {
            self.grp.set_z(bi, &self.z[b.xo..b.xo + GS]);
        }
    }

    /// x = V z for every block.
    #[inline(always)]
    fn sync_physical<const F: bool>(&mut self) {
        self.sync_physical_blocks::<F>(0..self.blocks.len());
        self.x_stale = false;
    }

    /// x = V z for the blocks with these indices (n).
    #[inline(always)]
    fn sync_physical_blocks<const F: bool>(&mut self, which: std::ops::Range<usize>) {
        blocks_to_physical::<F>(&self.blocks, &self.grp, &self.z, &mut self.x, which);
    }

    /// Bring x up to z where a step left it behind, in the steps' compilation (so the result is
    /// the one an eager x = V z would have given, bit for bit).
    fn ensure_physical(&mut self) {
        if !self.x_stale {
            return;
        }
        // SAFETY: as in `do_step`.
        #[cfg(target_arch = "x86_64")]
        match self.kernels {
            Kernels::Avx512 => return unsafe { self.sync_physical_avx512() },
            Kernels::Avx2Fma => return unsafe { self.sync_physical_avx2() },
            Kernels::Baseline => {}
        }
        self.sync_physical::<false>();
    }

    /// x = V z of every block into `x`, in the steps' compilation (for `&self` users).
    fn physical_into(&self, x: &mut [f64]) {
        // SAFETY: as in `do_step`.
        #[cfg(target_arch = "x86_64")]
        match self.kernels {
            Kernels::Avx512 => return unsafe { self.physical_into_avx512(x) },
            Kernels::Avx2Fma => return unsafe { self.physical_into_avx2(x) },
            Kernels::Baseline => {}
        }
        self.physical_into_k::<false>(x);
    }

    #[inline(always)]
    fn physical_into_k<const F: bool>(&self, x: &mut [f64]) {
        blocks_to_physical::<F>(&self.blocks, &self.grp, &self.z, x, 0..self.blocks.len());
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn physical_into_avx512(&self, x: &mut [f64]) {
        self.physical_into_k::<true>(x);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn physical_into_avx2(&self, x: &mut [f64]) {
        self.physical_into_k::<true>(x);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn sync_physical_avx512(&mut self) {
        self.sync_physical::<true>();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn sync_physical_avx2(&mut self) {
        self.sync_physical::<true>();
    }

    /// One exact sub-step of `h_int` in modal coordinates (contact gathered from z).
    #[inline(always)]
    fn substep_modal<const F: bool>(&mut self, h: f64) {
        self.total_forces_from::<F>(true);
        let (b0, nb) = (self.grp.b0, self.grp.nb);
        let gather = self.cfg.contact.enabled;
        for g in 0..self.grp.count() {
            // this group's belt loads by lane (the coefficient vectors interleave cos, sin)
            let first = b0 + g * GL;
            let nl = GL.min(b0 + nb - first);
            let k0 = 2 * first - 1;
            let (mut tr, mut tq) = ([0.0; 2 * GL], [0.0; 2 * GL]);
            if nl == GL {
                tr.copy_from_slice(&self.q_r[k0..k0 + 2 * GL]);
                tq.copy_from_slice(&self.q_t[k0..k0 + 2 * GL]);
            } else {
                tr[..2 * nl].copy_from_slice(&self.q_r[k0..k0 + 2 * nl]);
                tq[..2 * nl].copy_from_slice(&self.q_t[k0..k0 + 2 * nl]);
            }
            let fc = &self.grp.fc[g * GW * GL..(g + 1) * GW * GL];
            let (mut f0, mut f1, mut f2, mut f3) = ([0.0; GL], [0.0; GL], [0.0; GL], [0.0; GL]);
            for l in 0..GL {
                f0[l] = fc[l] + tr[2 * l];
                f1[l] = fc[GL + l] + tr[2 * l + 1];
                f2[l] = fc[2 * GL + l] + tq[2 * l];
                f3[l] = fc[3 * GL + l] + tq[2 * l + 1];
            }
            // the wide group's other (constant) inputs
            let (mut f4, mut f5, mut f6, mut f7) = ([0.0; GL], [0.0; GL], [0.0; GL], [0.0; GL]);
            let wide = self.grp.wide && g == 0;
            if wide {
                f4.copy_from_slice(&fc[4 * GL..5 * GL]);
                f5.copy_from_slice(&fc[5 * GL..6 * GL]);
                f6.copy_from_slice(&fc[6 * GL..7 * GL]);
                f7.copy_from_slice(&fc[7 * GL..8 * GL]);
            }
            let f = [&f0, &f1, &f2, &f3, &f4, &f5, &f6, &f7];
            let (tab, zg) = (
                &self.grp.tab.get()[self.grp.tab_range(g)],
                &mut self.grp.z.get_mut()[g * GS * GL..(g + 1) * GS * GL],
            );
            let mut out = [0.0; GR * GL];
            // with `gather`, the next sub-step's gather, the new state in registers
            match (gather, wide) {
                (true, false) => linear::group_step::<F, true, false>(tab, f, zg, &mut out),
                (true, true) => linear::group_step::<F, true, true>(tab, f, zg, &mut out),
                (false, false) => linear::group_step::<F, false, false>(tab, f, zg, &mut out),
                (false, true) => linear::group_step::<F, false, true>(tab, f, zg, &mut out),
            }
            if gather {
                scatter_rows(&out, k0, nl, &mut self.a_ur, &mut self.a_vr, &mut self.a_w);
            }
        }
        self.grp.fresh = gather;
        // the ungrouped blocks only (ranges, not a test per block)
        let n = self.blocks.len();
        let (before, after) = (&self.blocks[..b0.min(n)], &self.blocks[(b0 + nb).min(n)..]);
        for b in before.iter().chain(after) {
            let s = 2 * b.d;
            let r = b.xo..b.xo + s;
            let f = &self.f[b.fo..b.fo + b.d];
            match &b.modal {
                Some(m) => m.step_inplace_k::<F>(&mut self.z[r], f),
                None => {
                    b.disc
                        .step(&self.z[r.clone()], f, None, b.ncol, &mut self.zn[r.clone()]);
                    self.z[r.clone()].copy_from_slice(&self.zn[r]);
                }
            }
        }
        self.travel += self.inputs.hub_vx_mps * h;
    }

    /// Dense exact sub-step on x (reference path and odd remainder steps).
    #[inline(always)]
    fn substep<const F: bool>(&mut self, odd: bool, h: f64) {
        self.total_forces_from::<F>(false);
        for b in &self.blocks {
            let s = 2 * b.d;
            let disc = if odd { &b.odd } else { &b.disc };
            disc.step(
                &self.x[b.xo..b.xo + s],
                &self.f[b.fo..b.fo + b.d],
                None,
                b.ncol,
                &mut self.xn[b.xo..b.xo + s],
            );
        }
        std::mem::swap(&mut self.x, &mut self.xn);
        self.travel += self.inputs.hub_vx_mps * h;
    }

    /// The hub side of the outputs at the current state (forces, hub motion, deflection): blocks
    /// n = 0, 1 only, no contact evaluation, so a master that reads only these every
    /// communication step does not pay for the rest. Marks the rest (sensors, patch, energy)
    /// stale and records the inputs of this state for its deferred evaluation.
    #[inline(always)]
    fn update_hub_outputs(&mut self) {
        let inp = self.inputs;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        // the prescribed longitudinal offset used over the last step (relative to the frame)
        let (wx, wz) = (self.wx, inp.hub_z_m);
        let out = &mut self.outputs;
        for b in self.blocks.iter().take(2) {
            let nf = b.nr + b.nw;
            let (qf, vf) = Self::full_coords(b, &self.x, motion_in, wx, wz, inp.hub_vz_mps);
            let wrow = |row: usize| -> f64 {
                let mut v = 0.0;
                for j in 0..nf {
                    v += b.kf[row * nf + j] * qf[j] + b.cf[row * nf + j] * vf[j];
                }
                v
            };
            if let Some((k_hub, k_rot)) = hub {
                // compliant hub: the hub feels its springs, stretched by rim − hub (the rim
                // rotation γ is about −Y, the hub's is held at 0 by the prescribed spin)
                if b.n == 1 {
                    out.fx_hub_n = k_hub * (qf[b.nr] - wx);
                    out.fz_hub_n = k_hub * (qf[b.nr + 1] - wz);
                }
                if b.n == 0 {
                    out.my_hub_nm = -k_rot * qf[b.nr];
                }
            } else {
                if b.n == 1 {
                    out.fx_hub_n = -wrow(b.nr);
                    out.fz_hub_n = -wrow(b.nr + 1);
                }
                if b.n == 0 {
                    // tyre torque on γ (about −Y) = −row; My about +Y = +row
                    out.my_hub_nm = wrow(b.nr);
                }
            }
        }
        // hub kinematics
        if motion_in {
            out.hub_x_m = inp.hub_x_m;
            out.hub_z_m = inp.hub_z_m;
            out.hub_vx_mps = inp.hub_vx_mps;
            out.hub_vz_mps = inp.hub_vz_mps;
        } else {
            let b = &self.blocks[1];
            let x = &self.x[b.xo..b.xo + 2 * b.d];
            let w = b.nr;
            // a compliant hub is a massless point on the rim springs: offset F/k (statically
            // exact; its velocity offset Ḟ/k is not reported)
            let (ox, oz) = match &self.cfg.params.extensions.hub_compliance {
                Some(h) => (
                    inp.hub_fx_n / h.translational_n_per_m,
                    inp.hub_fz_n / h.translational_n_per_m,
                ),
                None => (0.0, 0.0),
            };
            out.hub_x_m = self.x0 + self.travel + x[w] + ox;
            out.hub_z_m = x[w + 1] + oz;
            out.hub_vx_mps = inp.hub_vx_mps + x[b.d + w];
            out.hub_vz_mps = x[b.d + w + 1];
        }
        let mut h0 = inp.road_height_m;
        if let Road::Profile(prof) = &self.cfg.road {
            h0 += prof.height(self.x0 + self.travel);
        }
        out.deflection_m = h0 - out.hub_z_m;
        self.out_inputs = inp;
        self.detail_stale = true;
    }

    /// Full coordinate and velocity vectors of block `b` (wheel-including; the wheel slots hold
    /// rim = hub + the integrated offset e with a compliant hub in motion-in mode, the
    /// prescribed hub with a rigid one, 0 where the wheel is not in the block).
    #[inline(always)]
    fn full_coords(
        b: &Block,
        x: &[f64],
        motion_in: bool,
        wx: f64,
        wz: f64,
        vz: f64,
    ) -> ([f64; MAX_DIM], [f64; MAX_DIM]) {
        let d = b.d;
        let x = &x[b.xo..b.xo + 2 * d];
        let mut qf = [0.0f64; MAX_DIM];
        let mut vf = [0.0f64; MAX_DIM];
        qf[..d].copy_from_slice(&x[..d]);
        vf[..d].copy_from_slice(&x[d..2 * d]);
        if motion_in && b.n == 1 {
            // with a rigid hub the wheel coordinates are not integrated (d = nr) and their
            // slots are still 0
            qf[b.nr] += wx;
            qf[b.nr + 1] += wz;
            vf[b.nr + 1] += vz;
        }
        (qf, vf)
    }

    /// The rest of the outputs (sensors, contact patch, energy) at the current state, with the
    /// inputs that state was reached with (a caller may already have set the next step's).
    /// Evaluated on demand ([`TireSlave::outputs`]): it costs about one contact evaluation.
    #[inline(always)]
    fn update_detail_outputs<const F: bool>(&mut self) {
        if self.x_stale {
            self.sync_physical::<F>();
        }
        let next_inputs = self.inputs;
        self.inputs = self.out_inputs;
        // Contact at the current state (consistent with the state at t + h).
        self.total_forces_from::<F>(false);
        // accelerations: only the belt radial rows (cos, sin) feed an output (sensor a_r)
        for b in &self.blocks {
            let s = 2 * b.d;
            let rows = if b.n == 0 { 1 } else { 2 };
            for &i in &b.ix[..rows] {
                self.acc[b.xo + b.d + i] =
                    b.cont
                        .rhs_row(b.d + i, &self.x[b.xo..b.xo + s], &self.f[b.fo..b.fo + b.d]);
            }
        }
        let inp = self.inputs;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        let (wx, wz) = (self.wx, inp.hub_z_m);
        let mut out = self.outputs;
        // (no patch: both 0)
        out.contact_length_m = 0.0;
        out.contact_center_m = 0.0;
        let mut energy = self.contact_energy;
        for b in &self.blocks {
            let nf = b.nr + b.nw;
            let d = b.d;
            let (qf, vf) = Self::full_coords(b, &self.x, motion_in, wx, wz, inp.hub_vz_mps);
            // energy ½vᵀMv + ½qᵀK̃q over the wheel-including block (wheel KE when its
            // coordinates are integrated: free wheel or compliant hub)
            // as row sums y = Σ_i q_i K̃[i,:] (vectorises, no per-row reduction), then q·y
            let (mut yk, mut ym) = ([0.0f64; MAX_DIM], [0.0f64; MAX_DIM]);
            for i in 0..nf {
                let (qi, row) = (qf[i], &b.kf[i * nf..(i + 1) * nf]);
                for (y, kij) in yk[..nf].iter_mut().zip(row) {
                    *y += qi * kij;
                }
            }
            for i in 0..d {
                let (vi, row) = (vf[i], &b.mf[i * nf..(i + 1) * nf]);
                for (y, mij) in ym[..nf].iter_mut().zip(row) {
                    *y += vi * mij;
                }
            }
            energy += 0.5 * (dot4(&qf[..nf], &yk[..nf]) + dot4(&vf[..nf], &ym[..nf]));
            if let Some((k_hub, k_rot)) = hub {
                if b.n == 1 {
                    let (ex, ez) = (qf[b.nr] - wx, qf[b.nr + 1] - wz);
                    energy += 0.5 * k_hub * (ex * ex + ez * ez);
                }
                if b.n == 0 {
                    let g = qf[b.nr];
                    energy += 0.5 * k_rot * g * g;
                }
            }
        }
        out.total_energy_j = energy;
        // sensors
        self.gather();
        for b in &self.blocks {
            let x = &self.x[b.xo..b.xo + 2 * b.d];
            let acc = &self.acc[b.xo..b.xo + 2 * b.d];
            let d = b.d;
            let ix = &b.ix;
            if b.n == 0 {
                self.a_sr[0] = x[ix[4]];
                self.a_st[0] = x[ix[6]];
                self.a_ar[0] = acc[d + ix[0]];
            } else {
                let k = 2 * b.n - 1;
                self.a_sr[k] = x[ix[4]];
                self.a_sr[k + 1] = x[ix[5]];
                self.a_st[k] = x[ix[6]];
                self.a_st[k + 1] = x[ix[7]];
                self.a_ar[k] = acc[d + ix[0]];
                self.a_ar[k + 1] = acc[d + ix[1]];
            }
        }
        let kc = self.kc;
        // 8 sensors per pass: Σ_k trig_k(φ_i) a_k for the six coefficient vectors
        for h in 0..2 {
            // (no closure here: it would not be inlined into the target-feature caller)
            let (st, j0) = (&self.sens_tt, 8 * h);
            let ur = kern::col8::<F>(st, 16, j0, &self.a_ur[..kc]);
            let ut = kern::col8::<F>(st, 16, j0, &self.a_ut[..kc]);
            let vr = kern::col8::<F>(st, 16, j0, &self.a_vr[..kc]);
            let ar = kern::col8::<F>(st, 16, j0, &self.a_ar[..kc]);
            let sr = kern::col8::<F>(st, 16, j0, &self.a_sr[..kc]);
            let sst = kern::col8::<F>(st, 16, j0, &self.a_st[..kc]);
            for (l, s) in out.sensors[8 * h..8 * h + 8].iter_mut().enumerate() {
                *s = SensorOutputs {
                    belt_ur_m: ur[l],
                    belt_ut_m: ut[l],
                    belt_vr_mps: vr[l],
                    belt_ar_mps2: ar[l],
                    side_ur_m: sr[l],
                    side_ut_m: sst[l],
                };
            }
        }
        // contact patch
        let r = self.cfg.params.geometry.belt_radius_m;
        let (mut first, mut last) = (None, None);
        let (mut sw, mut sx) = (0.0, 0.0);
        for j in 0..self.phi.len() {
            if self.delta[j] > 0.0 {
                if first.is_none() {
                    first = Some(j);
                }
                last = Some(j);
            }
            sw += self.press[j] * self.w[j];
            sx += self.press[j] * self.w[j] * r * self.cosp[j];
        }
        if let (Some(a), Some(z)) = (first, last) {
            let edge = |i_in: usize, i_out: Option<usize>| -> f64 {
                match i_out {
                    Some(o) => {
                        let (di, dout) = (self.delta[i_in], self.delta[o]);
                        let t = di / (di - dout);
                        self.phi[i_in] + t * (self.phi[o] - self.phi[i_in])
                    }
                    None => self.phi[i_in],
                }
            };
            let lo = edge(a, a.checked_sub(1));
            let hi = edge(
                z,
                if z + 1 < self.phi.len() {
                    Some(z + 1)
                } else {
                    None
                },
            );
            out.contact_length_m = r * (hi - lo);
        }
        if sw > 0.0 {
            out.contact_center_m = sx / sw;
        }
        self.outputs = out;
        self.inputs = next_inputs;
        self.detail_stale = false;
    }

    /// Append the versioned state (time, travel, inputs, state vector and its modal
    /// coordinates, matrices' operating point) to `out`: magic, version, payload length, FNV-1a checksum, payload (little endian).
    pub fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut payload: Vec<f64> = Vec::with_capacity(self.x.len() + 32);
        let i = &self.inputs;
        payload.extend_from_slice(&[
            self.time,
            self.travel,
            self.x0,
            self.wx,
            if self.started { 1.0 } else { 0.0 },
            self.p_cur,
            self.om_cur,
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
            let (b0, nb) = (self.grp.b0, self.grp.nb);
            for (bi, b) in self.blocks.iter().enumerate().skip(b0).take(nb) {
                self.grp.get_z(bi, &mut z[b.xo..b.xo + GS]);
            }
            payload.extend_from_slice(&z);
        } else {
            let mut z = vec![0.0; self.x.len()];
            for b in &self.blocks {
                let r = b.xo..b.xo + 2 * b.d;
                match &b.modal {
                    Some(m) => m.to_modal(&self.x[r.clone()], &mut z[r]),
                    None => z[r.clone()].copy_from_slice(&self.x[r]),
                }
            }
            payload.extend_from_slice(&z);
        }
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
        const HDR: usize = 23;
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
        if v.len() != HDR + 2 * self.x.len() {
            return err("state vector length does not match");
        }
        if v.iter().any(|x| !x.is_finite()) {
            return err("non-finite value in state");
        }
        let (p, om) = (v[5], v[6]);
        if p != self.p_cur || om != self.om_cur {
            self.rebuild(p, om)?;
        }
        self.time = v[0];
        self.travel = v[1];
        self.x0 = v[2];
        self.wx = v[3];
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
        self.z.copy_from_slice(&v[HDR + nx..]);
        self.load_group_z();
        self.z_valid = true;
        self.x_stale = false;
        self.const_forces_at_wx();
        self.refresh();
        Ok(())
    }
}

/// x = V z (dense blocks: x = z) for the blocks with indices `which`, at their offsets in the
/// full vectors; grouped blocks straight from their group's lane (their slices of `z` are
/// stale; a copy first would stall the loads on store forwarding).
#[inline(always)]
fn blocks_to_physical<const F: bool>(
    blocks: &[Block],
    grp: &Groups,
    z: &[f64],
    x: &mut [f64],
    which: std::ops::Range<usize>,
) {
    for (bi, b) in blocks
        .iter()
        .enumerate()
        .skip(which.start)
        .take(which.len())
    {
        let r = b.xo..b.xo + 2 * b.d;
        match (&b.modal, grp.lane(bi)) {
            (Some(m), Some((g, l))) => {
                m.to_physical_lane::<F>(&grp.z.get()[g * GS * GL..(g + 1) * GS * GL], l, &mut x[r])
            }
            (Some(m), None) => m.to_physical_k::<F>(&z[r.clone()], &mut x[r]),
            (None, _) => x[r.clone()].copy_from_slice(&z[r]),
        }
    }
}

/// Interleave one group's gathered rows (`out[r·8 + lane]`, r = u_r, u̇_r, w by cos, sin) into
/// the coefficient vectors from index `k0` (= 2n − 1 of its first harmonic), `nl` lanes.
#[inline(always)]
fn scatter_rows(
    out: &[f64; GR * GL],
    k0: usize,
    nl: usize,
    a_ur: &mut [f64],
    a_vr: &mut [f64],
    a_w: &mut [f64],
) {
    for (q, a) in [a_ur, a_vr, a_w].into_iter().enumerate() {
        let (rc, rs) = (
            &out[2 * q * GL..(2 * q + 1) * GL],
            &out[(2 * q + 1) * GL..(2 * q + 2) * GL],
        );
        if nl == GL {
            // straight into the fixed-length target (no staging array: one store-to-load
            // round trip less on the path to the station pass)
            let t: &mut [f64; 2 * GL] = (&mut a[k0..k0 + 2 * GL]).try_into().unwrap();
            for l in 0..GL {
                t[2 * l] = rc[l];
                t[2 * l + 1] = rs[l];
            }
        } else {
            let mut t = [0.0; 2 * GL];
            for l in 0..GL {
                t[2 * l] = rc[l];
                t[2 * l + 1] = rs[l];
            }
            a[k0..k0 + 2 * nl].copy_from_slice(&t[..2 * nl]);
        }
    }
}

/// Small helper: symmetric L⁻¹ K_sym L⁻ᵀ with M = L Lᵀ (Cholesky); None if M is not SPD.
struct DMatrixExt;
impl DMatrixExt {
    fn sym_scaled(
        m: &nalgebra::DMatrix<f64>,
        k: &nalgebra::DMatrix<f64>,
    ) -> Option<nalgebra::DMatrix<f64>> {
        let l = m.clone().cholesky()?.l();
        let ks = (k + k.transpose()) * 0.5;
        let y = l.solve_lower_triangular(&ks)?;
        let z = l.solve_lower_triangular(&y.transpose())?;
        Some((&z + z.transpose()) * 0.5)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn positive_range_matches_a_search_from_both_ends() {
        // patterns of n entries: each bit set → positive, else 0, −∞ or NaN in turn
        for (n, pat) in [8usize, 16, 24, 32].into_iter().flat_map(|n| {
            [
                0u32,
                1,
                0x80_0000,
                0x81,
                0x100,
                0xff00,
                0x0f_f0f0,
                0xff_ffff,
                0x1_0001,
                1 << 31,
            ]
            .map(|p| (n, if n < 32 { p & ((1 << n) - 1) } else { p }))
        }) {
            let d: Vec<f64> = (0..n)
                .map(|i| match (pat >> i & 1, i % 3) {
                    (1, _) => 1e-9 * (i + 1) as f64,
                    (_, 0) => 0.0,
                    (_, 1) => f64::NEG_INFINITY,
                    _ => f64::NAN,
                })
                .collect();
            let lo = d.iter().position(|&x| x > 0.0);
            let e = lo.map(|l| (l, n - d.iter().rev().position(|&x| x > 0.0).unwrap()));
            assert_eq!(super::positive_range(&d), e, "{n} {pat:x}");
        }
    }
}
