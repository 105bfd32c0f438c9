//! The co-simulation engine [`TireSlave`]: exact per-harmonic steps in the fixed frame, road
//! contact as a nonlinear feedback, hub coupling, sensors and a versioned state.
//!
//! # Step rule
//! `do_step(t, h)` holds the inputs constant over `[t, t + h]` (zero-order hold, as an FMI
//! master does), except the prescribed hub motion (motion in), which moves on from hub_z with
//! hub_vz and with the frame along x (first-order hold; [`TireSlave::set_hub_rates`] for input
//! derivatives), and advances in internal sub-steps of `h_int`:
//! `h_int = min(internal_step_s, 0.2/ω_c, 0.2·ρA/c_t)` with `ω_c = sqrt(k_t/ρA)` the frequency of
//! the belt on the tread springs. The linear ring dynamics is integrated exactly (any h is
//! stable, every retained mode up to ω_max is propagated exactly), so the only step limit comes
//! from the explicitly sampled contact force: its loop gain per step is ≈ (ω_c h)²/2 for slow
//! modes and ≤ 2k_t/(ρA ω_m²) for fast ones, both small under this rule. `ω_max·h_int` of the
//! highest retained mode is reported by [`TireSlave::omega_max_h`]; values above 1 only mean the
//! contact force is not sampled finely enough to follow that mode (the mode itself stays exact).
//!
//! If h is not a multiple of `h_int`, the last sub-step is shorter; its matrices are computed
//! into a preallocated cache (no allocation) and reused while the same remainder recurs (to
//! 1e-9·h_int: a master's steps (k+1)·h − k·h differ from h by round-off).
//!
//! # Hub coupling (motion in)
//! `fx_hub_n`, `fz_hub_n`, `my_hub_nm` after a step are their means over the step (impulse / h),
//! with the hub on its first-order hold: the work a master does with these forces held over its
//! step is the work the tyre receives, so the coupling adds no energy however stiff the tyre is
//! on the hub (see `coupling.rs` for why a held hub position diverges at 2 ms). `hub_z_m`,
//! `hub_vz_mps`, `hub_x_m` are the hub at the end of the step. A step whose state runs away
//! (non-finite, or a hub force beyond any the tyre can carry) returns [`SimError::Diverged`] and
//! leaves the slave at the state of the step's start.
//! Matrices are rebuilt (this allocates) only when the pressure input moves by more than
//! `pressure_tolerance_pa` or the spin by more than `spin_tolerance_radps`.
//!
//! # Frames and signs
//! X forward, Z up, φ counter-clockwise from +X (towards +Z), contact at φ = −π/2.
//! `wheel_omega_radps > 0` is forward rolling (spin about +Y, ISO), which is a clockwise model
//! spin: Ω = −wheel_omega in MODEL.md §6. The fixed frame translates with the wheel centre's forward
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
//! (error ≈ m_w·a_hub, as for the frame acceleration above). The hub follows its first-order hold
//! over each communication step, so what is left of a jump at a communication point (the
//! master's position minus the ramp's end, O(a·h²)) rings the nearly undamped rim-on-hub mode
//! with a force amplitude ≈ K̃_zz·Δz, whatever k_hub. In force-in mode the hub is a massless point
//! on those springs: the loads pass to the rim unchanged and the reported hub position is offset
//! by F/k_hub.
//!
//! # Where things are
//! - `mod.rs`: [`TireSlave`], its public methods, [`Kernels`] and the kernel dispatch macro;
//! - `io`: [`SlaveConfig`], [`SlaveInputs`], [`SlaveOutputs`] and the other I/O types;
//! - `assembly`: `new()`'s steps, the matrices' (re)build, the lane groups;
//! - `step`: `do_step` (input checks, sub-steps, x ↔ modal coordinates);
//! - `forces`: constant forces, the belt gather, total forces;
//! - `contact_pass`: the station law at the contact stations and its projection;
//! - `outputs`: hub outputs and the deferred detail outputs;
//! - `coupling`: the hub's first-order hold, the step-mean hub forces, the runaway check;
//! - `state`: [`EngineState`], `serialize_state` / `deserialize_state` and the sealed format
//!   ([`write_sealed`], [`read_sealed`]) the FMU state uses too;
//! - `reference`: the RK4 reference step.

mod assembly;
mod contact_pass;
mod coupling;
mod forces;
mod io;
mod outputs;
mod reference;
mod state;
mod step;

pub use coupling::HubRates;
pub use io::{
    BlockMatrices, HubCoupling, HubOutputs, SLIP_MIN_SPEED_MPS, SensorOutputs, SlaveConfig,
    SlaveInputs, SlaveOutputs,
};
pub use state::{EngineState, fnv1a, read_sealed, write_sealed};

use crate::error::SimError;
use crate::expm::ExpmScratch;
use crate::kern::Aligned;
use assembly::{Block, Groups};

/// `fn $name(self, args)` running `self.$imp::<true>(args)` compiled inside a
/// `#[target_feature]` function when [`TireSlave::kernels`] is AVX-512F or AVX2 + FMA, else
/// `self.$imp::<false>(args)` (baseline): the crate's only calls of target-feature functions.
macro_rules! kernel_dispatch {
    (@call $s:ident, $recv:ty, $imp:ident, ($($arg:ident: $ty:ty),*), ($($ret:ty)?)) => {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx512f,avx2,fma")]
            fn avx512(s: $recv $(, $arg: $ty)*) $(-> $ret)? {
                s.$imp::<true>($($arg),*)
            }
            #[target_feature(enable = "avx2,fma")]
            fn avx2(s: $recv $(, $arg: $ty)*) $(-> $ret)? {
                s.$imp::<true>($($arg),*)
            }
            if $s.kernels != Kernels::Baseline {
                // SAFETY: `kernels` never exceeds `Kernels::available()` (runtime CPUID; enforced
                // by `new` and `set_kernels`), so the CPU has every feature the called function
                // enables; the functions themselves are safe code.
                return unsafe {
                    if $s.kernels == Kernels::Avx512 {
                        avx512($s $(, $arg)*)
                    } else {
                        avx2($s $(, $arg)*)
                    }
                };
            }
        }
    };
    ($(#[$attr:meta])* $vis:vis fn $name:ident(&mut self $(, $arg:ident: $ty:ty)*) $(-> $ret:ty)?
        => $imp:ident;) => {
        $(#[$attr])*
        $vis fn $name(&mut self $(, $arg: $ty)*) $(-> $ret)? {
            kernel_dispatch!(@call self, &mut TireSlave, $imp, ($($arg: $ty),*), ($($ret)?));
            self.$imp::<false>($($arg),*)
        }
    };
    ($(#[$attr:meta])* $vis:vis fn $name:ident(&self $(, $arg:ident: $ty:ty)*) $(-> $ret:ty)?
        => $imp:ident;) => {
        $(#[$attr])*
        $vis fn $name(&self $(, $arg: $ty)*) $(-> $ret)? {
            kernel_dispatch!(@call self, &TireSlave, $imp, ($($arg: $ty),*), ($($ret)?));
            self.$imp::<false>($($arg),*)
        }
    };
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
    /// simulated time (s)
    time: f64,
    /// internal sub-step after the step rule (s)
    h_int: f64,
    /// highest undamped angular frequency of the blocks (rad/s)
    omega_max: f64,
    /// inflation pressure (Pa) and model spin Ω = −wheel spin (rad/s) the matrices were built for
    built_pressure_pa: f64,
    built_spin_radps: f64,
    /// the harmonic blocks n = 0..=N
    blocks: Vec<Block>,
    /// physical state, per block `[q; q̇]` at `Block::state_offset`, and the dense step's output
    x: Vec<f64>,
    x_next: Vec<f64>,
    /// per block: modal coordinates z = V⁻¹x (modal blocks) or x itself (dense blocks); the
    /// exact sub-steps advance z, and x = V z is refreshed at the end of every `do_step`
    z: Vec<f64>,
    z_next: Vec<f64>,
    /// z belongs to the current x and matrices
    z_valid: bool,
    /// x of the blocks n ≥ 2 is behind z (z is the truth): a step refreshes only the blocks the
    /// hub outputs read (n = 0, 1); [`TireSlave::ensure_physical`] does the rest on demand
    x_stale: bool,
    /// harmonics n ≥ 1 (or ≥ 2) in lane-wise groups (hot path)
    groups: Groups,
    /// generalised force per block coordinate (at `Block::force_offset`), this sub-step (N)
    force: Vec<f64>,
    /// the part of `force` constant over the communication step (belt load, hub terms) (N)
    force_const: Vec<f64>,
    /// bits of the inputs `force_const` holds except the hub motion (belt loads, hub forces and
    /// torque); None: recompute all (new blocks or groups)
    force_const_key: Option<[u64; 5]>,
    /// `force_const` of block n = 1's rows before the motion-in wheel terms (valid with
    /// `force_const_key`)
    force_const_no_hub: Vec<f64>,
    /// travelled distance s of the fixed frame (m) and the latched initial hub x (m)
    travel_m: f64,
    hub_x0_m: f64,
    /// prescribed hub x relative to the translating frame over the current step (m)
    hub_x_rel_m: f64,
    /// `hub_x0_m` is latched (first step taken)
    started: bool,
    /// prescribed hub height and vertical speed now (m, m/s): the inputs at the start of a step,
    /// the first-order hold's end after it (what the outputs and a restore see)
    hub_z_now_m: f64,
    hub_vz_now_mps: f64,
    /// rates of the hub motion for the next step ([`TireSlave::set_hub_rates`])
    hub_rates: HubRates,
    /// runaway bound on |Fx_hub|, |Fz_hub| for the current matrices (N), see `coupling.rs`
    hub_force_bound_n: f64,
    /// the state at the start of the step, for the rollback of a runaway
    backup: coupling::Backup,
    /// length of the remainder sub-step the `Block::remainder` matrices hold (s; NaN: none)
    remainder_h_s: f64,
    // contact tables: P stations × K = 2N+1 coefficients
    /// K = 2N + 1: coefficients of a belt field (1, cos φ, sin φ, …, cos Nφ, sin Nφ)
    n_coeffs: usize,
    /// K padded with zeros to a multiple of [`kern::LANES`]: stride of `trig_by_station` and
    /// length of the belt coefficient vectors a_ur, a_vr, a_ut, a_vt, a_w, q_r, q_t
    coeff_stride: usize,
    /// fixed-frame angle of each contact station (rad), P long
    station_angle_rad: Vec<f64>,
    /// sin φ_j, 1/sin φ_j (no division in the station loop), cos φ_j
    station_sin: Vec<f64>,
    station_inv_sin: Vec<f64>,
    station_cos: Vec<f64>,
    /// belt length each station stands for (trapezoid weight R·Δφ, halved at the ends) (m)
    station_weight_m: Vec<f64>,
    /// trig rows by station: `trig_by_station[j·coeff_stride + k]`
    trig_by_station: Aligned,
    /// the same table by harmonic rows (`trig_by_harmonic[k·station_stride + j]`, zero
    /// padded); AVX-512 reads only its cos φ, sin φ rows (u_r, u̇_r, w by recurrence, 16 or 24
    /// stations per pass), the baseline all of it
    trig_by_harmonic: Aligned,
    /// the recurrence's trig values in the layout of `trig_by_harmonic` (AVX2: u_r, u̇_r, w from
    /// this table, the same bits as the recurrence)
    trig_recurrence: Aligned,
    /// row length of the station tables: P + 16 (padding stations for the 16-station passes)
    station_stride: usize,
    /// sensor trig rows by harmonic: `sensor_trig[k·16 + i]` (16 sensors = two 8-lane passes)
    sensor_trig: Vec<f64>,
    /// [1, cos φ_L, sin φ_L, cos 2φ_L, …] at the belt-load angle
    load_trig: Vec<f64>,
    // gathered coefficients (length n_coeffs): belt ur, vr, ut, vt, side ur, ut, belt ar
    a_ur: Vec<f64>,
    a_vr: Vec<f64>,
    a_ut: Vec<f64>,
    a_vt: Vec<f64>,
    a_sr: Vec<f64>,
    a_st: Vec<f64>,
    a_ar: Vec<f64>,
    /// generalised contact forces on the belt harmonics, radial and tangential (N)
    q_r: Vec<f64>,
    q_t: Vec<f64>,
    /// a_vt + Ω D a_ut: coefficients of u̇_t + Ω ∂u_t/∂φ (one dot per station for the slip)
    a_w: Vec<f64>,
    /// contact skip cache (hot path only): u_r at each station when last evaluated (m), the
    /// drift counter then (m), the running drift Σ Σ_k |Δa_ur,k| (a bound on any |Δu_r(φ)|, m),
    /// a_ur then
    ur_last_m: Vec<f64>,
    drift_at_m: Vec<f64>,
    drift_m: f64,
    a_ur_prev: Vec<f64>,
    /// penetration δ (m) and pressure (N/m) per station. This and the other per-station
    /// vectors (station_sin, station_cos, weights, gaps, …) are `station_stride` long: stations
    /// j ≥ P are padding for the 16-station passes (gap = δ = −∞, weight 0: never candidates,
    /// never in contact)
    penetration_m: Vec<f64>,
    pressure_n_per_m: Vec<f64>,
    /// per station: road gap R + (R − h_j)/sin φ_j (m) and road slope h'(X_j) of this evaluation
    gap_m: Vec<f64>,
    road_slope: Vec<f64>,
    /// (road height, slope) bits the flat-road gaps were computed for (None: not computed)
    flat_key: Option<(u64, u64)>,
    /// station loads per unit length along e_r, e_θ times the weight (N), and the tread
    /// energy ½k_t δ² times the weight (J), of this evaluation (`station_stride` long)
    station_load_r_n: Vec<f64>,
    station_load_t_n: Vec<f64>,
    station_energy_j: Vec<f64>,
    /// road-profile segment cursor (a search hint only; results do not depend on it)
    road_hint: usize,
    /// instantiation the steps run in; never above [`Kernels::available`] (checked in `new`
    /// and `set_kernels`), which is what makes the `unsafe` calls of the `#[target_feature]`
    /// functions sound
    kernels: Kernels,
    /// state derivative of the belt radial rows for the sensor accelerations (x layout)
    accel: Vec<f64>,
    /// RK4 reference scratch: x0, k1..k4
    rk4: Vec<f64>,
    /// matrix-exponential scratch: augmented matrix and Padé workspace
    expm_aug: Vec<f64>,
    expm_scratch: ExpmScratch,
    /// tread energy ½k_t δ² of the last contact evaluation off the hot path (J; 0 after a
    /// hot-path one): read only by the detail outputs, which evaluate the contact first
    contact_energy_j: f64,
    station_eval_count: u64,
    /// use the contact skip bound on the hot path (switchable for the equivalence test)
    skip_enabled: bool,
    /// slip velocity of the belt against the road per station, this evaluation (m/s)
    station_slip_mps: Vec<f64>,
    /// the brush tread: shear deflection per station (a state) and its per-evaluation arrays
    tread: crate::tread::TreadPatch,
    /// contact stations lo..hi of the last evaluation (lo ≥ hi: none)
    contact_range: (usize, usize),
}

/// Largest wheel-including block: 8 ring + 2 cavity + 2 wheel coordinates (n = 1).
const MAX_DIM: usize = 16;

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

impl TireSlave {
    /// Build the slave at rest (t = 0, q = 0) with the inputs at their defaults and the pressure
    /// at the reference pressure p0 of the parameters.
    pub fn new(cfg: SlaveConfig) -> Result<Self, SimError> {
        assembly::validate_config(&cfg)?;
        let layout = assembly::build_blocks(&cfg)?;
        let tables = assembly::StationTables::new(&cfg);
        let p0 = cfg.params.pressure_law.reference_pressure_pa;
        let mut s = Self::at_rest(cfg, layout, tables);
        s.h_int = s.step_rule();
        s.rebuild(p0, 0.0)?;
        s.refresh();
        Ok(s)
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
        self.outputs.hub()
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

    /// Recompute the outputs from the current state and inputs (the hub where the inputs put
    /// it; the hub forces are then the instantaneous ones, the mean over a step of length 0).
    pub fn refresh_outputs(&mut self) {
        // (before the first step the frame starts at the hub: offset 0)
        self.hub_x_rel_m = if self.started {
            self.inputs.hub_x_m - self.hub_x0_m - self.travel_m
        } else {
            0.0
        };
        self.hub_z_now_m = self.inputs.hub_z_m;
        self.hub_vz_now_mps = self.inputs.hub_vz_mps;
        self.const_forces_at_wx();
        self.refresh();
    }

    /// Offsets `(state offset, coordinate count)` of harmonic n in [`TireSlave::state`].
    pub fn block_layout(&self, n: usize) -> Option<(usize, usize)> {
        self.blocks.get(n).map(|b| (b.state_offset, b.dim))
    }

    /// The matrices harmonic n is currently integrated with (fixed frame, at the pressure and
    /// spin of the last rebuild), over the wheel-including coordinates `coords` (ring and
    /// extension coordinates first, wheel last): M (kg), K̃ (N/m, incl. Ω G D, Ω² M D², Ω C D),
    /// C (N·s/m), row-major `coords.len()²`.
    pub fn block_matrices(&self, n: usize) -> Option<BlockMatrices<'_>> {
        self.blocks.get(n).map(|b| BlockMatrices {
            coords: &b.coords,
            m: &b.m_full,
            k: &b.k_full,
            c: &b.c_full,
        })
    }

    /// Normal pressure per unit belt length at each contact station at the current state (N/m)
    /// (evaluated with the deferred outputs, see [`TireSlave::outputs`]).
    pub fn station_pressures(&mut self) -> &[f64] {
        if self.detail_stale {
            self.refresh_detail();
        }
        &self.pressure_n_per_m[..self.station_angle_rad.len()]
    }

    /// Fixed-frame angles of the contact stations (rad).
    pub fn station_angles(&self) -> &[f64] {
        &self.station_angle_rad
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
        self.groups.on = on;
        self.build_groups();
        self.z_valid = false;
    }

    /// Blocks stepped in lane-wise groups (see [`TireSlave::set_lane_groups`]).
    pub fn lane_grouped_blocks(&self) -> usize {
        self.groups.block_count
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
        self.travel_m = 0.0;
        self.hub_x0_m = 0.0;
        self.hub_x_rel_m = 0.0;
        self.hub_z_now_m = 0.0;
        self.hub_vz_now_mps = 0.0;
        self.hub_rates = HubRates::default();
        self.started = false;
        self.tread.clear();
        self.inputs = SlaveInputs {
            inflation_pressure_pa: self.cfg.params.pressure_law.reference_pressure_pa,
            ..Default::default()
        };
        let p0 = self.inputs.inflation_pressure_pa;
        if p0 != self.built_pressure_pa || self.built_spin_radps != 0.0 {
            // Parameters were validated at construction; the rebuild cannot fail then.
            let _ = self.rebuild(p0, 0.0);
        }
        self.const_forces_at_wx();
        self.refresh();
    }

    kernel_dispatch! {
        /// Advance from `t_s` (must equal [`TireSlave::time`] within 1e-9 relative) by `h_s` > 0.
        /// No allocation unless the pressure or spin input moved beyond its tolerance.
        pub fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SimError> => do_step_impl;
    }

    /// Run the steps in compilation `k`, or the best one below it that this CPU supports;
    /// returns the one used. Default: [`Kernels::available`]. For tests and benchmarks.
    pub fn set_kernels(&mut self, k: Kernels) -> Kernels {
        // deferred outputs belong to the compilation the step ran in
        if self.detail_stale {
            self.refresh_detail();
        }
        // the next sub-step gathers again, in the new compilation
        self.groups.fresh = false;
        self.kernels = k.min(Kernels::available());
        self.kernels
    }

    /// The compilation of the step kernels in use.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    kernel_dispatch! {
        /// The independent reference integrator on the same model: classical RK4 on
        /// `ẋ = A x + B f(x)` for all blocks with the contact evaluated at every stage, `n_sub`
        /// equal sub-steps over `[t, t + h]`. Explicit, so it needs `ω_max·h/n_sub < 2.8` for
        /// stability; used for cross-checks and as the dense-step baseline in the benchmarks.
        pub fn do_step_reference(&mut self, t_s: f64, h_s: f64, n_sub: usize) -> Result<(), SimError>
            => do_step_reference_impl;
    }

    kernel_dispatch! {
        /// The deferred outputs (sensors, patch, energy), in the same instantiation as the steps
        /// (so that a restored or refreshed slave reports bit-identical outputs).
        fn refresh_detail(&mut self) => update_detail_outputs;
    }

    kernel_dispatch! {
        /// x = V z of every block, in the steps' compilation.
        fn sync_physical_all(&mut self) => sync_physical;
    }

    kernel_dispatch! {
        /// x = V z of every block into `x`, in the steps' compilation (for `&self` users).
        fn physical_into(&self, x: &mut [f64]) => physical_into_k;
    }

    /// Bring x up to z where a step left it behind, in the steps' compilation (so the result is
    /// the one an eager x = V z would have given, bit for bit).
    fn ensure_physical(&mut self) {
        if self.x_stale {
            self.sync_physical_all();
        }
    }
}
