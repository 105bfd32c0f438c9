//! Assembly: [`TireSlave::new`]'s steps (configuration checks, the harmonic blocks and their
//! coordinate layout, the contact-station and sensor tables, the slave at rest), the step rule,
//! the (re)build of every block's matrices for a pressure and spin (exact discretisation, modal
//! form, gather rows) and the lane-wise groups of the hot path.

use super::*;
use crate::blocks::{BlockFrame, Coord};
use crate::kern;
use crate::kern::Aligned;
use crate::linear::{
    ContinuousBlock, DiscreteBlock, GC, GL, GS, GTAB, GTAB_W, GW, ModalBlock, gidx,
};
use crate::model;
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub(super) struct Block {
    /// harmonic number n
    pub(super) n: usize,
    /// integrated coordinates (ring, plus the wheel when it is free or on a compliant hub)
    pub(super) dim: usize,
    /// ring coordinates (the first `ring_dim` of the wheel-including block)
    pub(super) ring_dim: usize,
    /// wheel coordinates of the wheel-including block (n=0: 1, n=1: 2, else 0), stored after
    /// the ring coordinates (which include extension coordinates such as the cavity pair)
    pub(super) wheel_dim: usize,
    /// indices, from the coordinate labels, of belt u_r, u_θ, sidewall u_sr, u_sθ (cos, sin);
    /// n = 0 uses the even entries
    pub(super) coord_index: [usize; 8],
    /// labels of the wheel-including block's coordinates (ring first, wheel last)
    pub(super) coords: Vec<(Coord, bool)>,
    /// offset of this block's `[q; q̇]` in the state vectors x, z
    pub(super) state_offset: usize,
    /// offset of this block's coordinates in the force vectors
    pub(super) force_offset: usize,
    /// input columns of the discrete step (coordinates that take a force)
    pub(super) input_cols: usize,
    /// ẋ = A x + B f of the integrated coordinates
    pub(super) continuous: ContinuousBlock,
    /// exact step over `h_int`, and over the remainder sub-step `remainder_h_s`
    pub(super) discrete: DiscreteBlock,
    pub(super) remainder: DiscreteBlock,
    /// modal form of `discrete` (None: defective or ill-conditioned, the dense step is used)
    pub(super) modal: Option<ModalBlock>,
    /// rows of V giving belt ur, ut (cos, sin) and their rates from z, for the contact gather
    pub(super) gather_rows: [usize; 8],
    /// those 8 rows of V (dense blocks: of the identity) stored by columns,
    /// `gather_cols[k·8 + i]` (n = 0: odd rows zero), for the one-pass gather [`kern::gather8`]
    pub(super) gather_cols: Aligned,
    /// full wheel-including block, row-major (ring_dim + wheel_dim)²: K̃ (N/m), C (N·s/m),
    /// M (kg), for couplings / outputs / energy
    pub(super) k_full: Vec<f64>,
    pub(super) c_full: Vec<f64>,
    pub(super) m_full: Vec<f64>,
}

/// The harmonics n ≥ 1 (or n ≥ 2) as lane-wise groups of eight for the hot-path sub-step (one
/// block per vector lane, see [`linear::group_step`]): built by `rebuild` when the blocks n ≥ 2
/// are all modal with 8 coordinates, the belt loads on coordinates 0..4 and no other input (else
/// `block_count = 0`, every block steps alone). n = 1 joins as lane 0 of a wide first group (8 input
/// columns: the hub loads on all its coordinates, summed in the same order as alone) when it is
/// such a block too (rigidly held wheel, no extension coordinates).
#[derive(Clone, Debug)]
pub(super) struct Groups {
    /// grouping allowed (`TireSlave::set_lane_groups`)
    pub(super) on: bool,
    /// blocks first_block..first_block + block_count are grouped; group g holds blocks
    /// first_block + 8g + lane
    pub(super) first_block: usize,
    pub(super) block_count: usize,
    /// group 0 is wide ([`GW`] input columns, [`GTAB_W`] table entries; first_block = 1)
    pub(super) wide: bool,
    /// [`GTAB`] table entries per group (the wide one first)
    pub(super) tables: Aligned,
    /// modal coordinates of the grouped blocks, per group `[j·8 + lane]` (padding lanes 0);
    /// the only copy (their slices of `TireSlave::z` are stale)
    pub(super) z: Aligned,
    /// the communication step's constant loads on the input coordinates c (u_r cos, sin, u_θ cos,
    /// sin, then the wide group's others), per group `[c·8 + lane]`, [`GW`] columns
    pub(super) force_const_cols: Vec<f64>,
    /// Ω (rad/s, model spin) the w rows of the tables were built for (NaN: not built)
    pub(super) w_rows_spin_radps: f64,
    /// a_ur, a_vr, a_w of the grouped harmonics hold the gather of the current `z` (done by the
    /// previous sub-step with the state in registers); cleared whenever z, the rows or those
    /// vectors change otherwise
    pub(super) fresh: bool,
}

impl Groups {
    pub(super) fn count(&self) -> usize {
        self.block_count.div_ceil(GL)
    }

    /// Range of group g's table in `tab`.
    #[inline(always)]
    pub(super) fn tab_range(&self, g: usize) -> std::ops::Range<usize> {
        let (w, e) = if self.wide { (1, GTAB_W) } else { (0, 0) };
        if g < w {
            0..e
        } else {
            e + (g - w) * GTAB..e + (g - w + 1) * GTAB
        }
    }

    /// (group, lane) of block `bi` if it is grouped.
    #[inline(always)]
    pub(super) fn lane(&self, bi: usize) -> Option<(usize, usize)> {
        (bi >= self.first_block && bi < self.first_block + self.block_count)
            .then(|| ((bi - self.first_block) / GL, (bi - self.first_block) % GL))
    }

    /// Modal coordinates of grouped block `bi` into `out` (GS long).
    pub(super) fn get_z(&self, bi: usize, out: &mut [f64]) {
        if let Some((g, l)) = self.lane(bi) {
            let z = &self.z.get()[g * GS * GL..(g + 1) * GS * GL];
            for (j, o) in out[..GS].iter_mut().enumerate() {
                *o = z[j * GL + l];
            }
        }
    }

    /// Set the modal coordinates of grouped block `bi` from `v` (GS long).
    pub(super) fn set_z(&mut self, bi: usize, v: &[f64]) {
        if let Some((g, l)) = self.lane(bi) {
            let z = &mut self.z.get_mut()[g * GS * GL..(g + 1) * GS * GL];
            for (j, x) in v[..GS].iter().enumerate() {
                z[j * GL + l] = *x;
            }
        }
    }
}

/// Small helper: symmetric L⁻¹ K_sym L⁻ᵀ with M = L Lᵀ (Cholesky); None if M is not SPD.
pub(super) struct DMatrixExt;

impl DMatrixExt {
    pub(super) fn sym_scaled(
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

/// The harmonic blocks of a configuration, before any matrices are built.
pub(super) struct BlockLayout {
    pub(super) blocks: Vec<Block>,
    /// length of the state vectors (Σ 2·dim) and of the force vectors (Σ dim)
    pub(super) state_len: usize,
    pub(super) force_len: usize,
    /// largest augmented matrix of the exact discretisation (Van Loan)
    pub(super) max_aug: usize,
}

/// Contact-station and sensor tables of a configuration (fixed for its lifetime).
pub(super) struct StationTables {
    pub(super) n_coeffs: usize,
    pub(super) coeff_stride: usize,
    pub(super) station_stride: usize,
    pub(super) angle_rad: Vec<f64>,
    pub(super) sin: Vec<f64>,
    pub(super) inv_sin: Vec<f64>,
    pub(super) cos: Vec<f64>,
    pub(super) weight_m: Vec<f64>,
    pub(super) trig_by_station: Vec<f64>,
    pub(super) trig_by_harmonic: Vec<f64>,
    pub(super) sensor_trig: Vec<f64>,
    pub(super) load_trig: Vec<f64>,
    /// initial skip cache and gaps/penetration (padding stations −∞: never candidates)
    pub(super) ur_last_m: Vec<f64>,
    pub(super) gap_m: Vec<f64>,
    pub(super) penetration_m: Vec<f64>,
}

/// The configuration checks of [`TireSlave::new`] beyond the parameters' own validation.
pub(super) fn validate_config(cfg: &SlaveConfig) -> Result<(), SimError> {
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
    if !(cfg.internal_step_s.is_finite() && cfg.internal_step_s > 0.0 && cfg.internal_step_s <= 0.1)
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
    Ok(())
}

/// Indices of belt u_r, u_θ and sidewall u_sr, u_sθ (cos, sin) among harmonic n's coordinates
/// (n = 0: the cos entries only).
fn coord_index(coords: &[(Coord, bool)], n: usize) -> Result<[usize; 8], SimError> {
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
    Ok(ix)
}

/// The blocks n = 0..=N with their coordinate layout and zeroed matrices.
pub(super) fn build_blocks(cfg: &SlaveConfig) -> Result<BlockLayout, SimError> {
    let nh = cfg.harmonics;
    let force_in = cfg.coupling == HubCoupling::ForceIn;
    // the wheel coordinates are integrated when the wheel is free (force in) or held by the
    // compliant hub (motion in with `hub_compliance`)
    let wheel_dynamic = force_in || cfg.params.extensions.hub_compliance.is_some();
    let mut blocks = Vec::with_capacity(nh + 1);
    let (mut xo, mut fo) = (0, 0);
    let mut max_aug = 0;
    for n in 0..=nh {
        let (coords, _) = model::layout(&cfg.params, n);
        let nw = coords
            .iter()
            .filter(|(k, _)| matches!(k, Coord::WheelX | Coord::WheelZ | Coord::WheelGamma))
            .count();
        let nr = coords.len() - nw;
        let ix = coord_index(&coords, n)?;
        let d = if wheel_dynamic { nr + nw } else { nr };
        // inputs: n ≤ 1 take wheel-spring and hub loads on every coordinate; n ≥ 2 only the
        // belt loads, on the first 4 coordinates (checked)
        let ncol = if n <= 1 {
            d
        } else {
            ix[..4].iter().max().map_or(0, |&m| m + 1)
        };
        max_aug = max_aug.max(DiscreteBlock::aug_dim(d));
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
            dim: d,
            ring_dim: nr,
            wheel_dim: nw,
            coord_index: ix,
            coords,
            state_offset: xo,
            force_offset: fo,
            input_cols: ncol,
            continuous: ContinuousBlock {
                d,
                a: vec![0.0; 4 * d * d],
                b: vec![0.0; 2 * d * d],
            },
            discrete: DiscreteBlock::with_dim(d),
            remainder: DiscreteBlock::with_dim(d),
            modal: None,
            gather_rows: [
                ix[0],
                ix[1],
                ix[2],
                ix[3],
                d + ix[0],
                d + ix[1],
                d + ix[2],
                d + ix[3],
            ],
            gather_cols: Aligned::zeros(16 * d),
            k_full: vec![0.0; nf * nf],
            c_full: vec![0.0; nf * nf],
            m_full: vec![0.0; nf * nf],
        });
        xo += 2 * d;
        fo += d;
    }
    Ok(BlockLayout {
        blocks,
        state_len: xo,
        force_len: fo,
        max_aug,
    })
}

/// [1, cos a, sin a, cos 2a, sin 2a, …, cos Na, sin Na] into `out` (2N + 1 long).
fn trig_row(nh: usize, a: f64, out: &mut [f64]) {
    out[0] = 1.0;
    for n in 1..=nh {
        let (s, c) = (n as f64 * a).sin_cos();
        out[2 * n - 1] = c;
        out[2 * n] = s;
    }
}

impl StationTables {
    /// P stations evenly over the contact window around φ = −π/2 (trapezoid weights), their
    /// trig tables by station and by harmonic, the sensors' and the belt load's trig rows.
    pub(super) fn new(cfg: &SlaveConfig) -> Self {
        let nh = cfg.harmonics;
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
        let kp = kern::padded(kc);
        let mut trig = vec![0.0; p * kp];
        for j in 0..p {
            trig_row(nh, phi[j], &mut trig[j * kp..j * kp + kc]);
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
            trig_row(nh, a, &mut sens_trig[i * kc..(i + 1) * kc]);
        }
        let mut sens_tt = vec![0.0; kc * 16];
        for i in 0..16 {
            for k in 0..kc {
                sens_tt[k * 16 + i] = sens_trig[i * kc + k];
            }
        }
        let mut load_trig = vec![0.0; kc];
        trig_row(nh, cfg.belt_load_angle_rad, &mut load_trig);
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
        Self {
            n_coeffs: kc,
            coeff_stride: kp,
            station_stride: pp,
            angle_rad: phi,
            sin: sinp,
            inv_sin: inv_sinp,
            cos: cosp,
            weight_m: w,
            trig_by_station: trig,
            trig_by_harmonic: tt,
            sensor_trig: sens_tt,
            load_trig,
            ur_last_m: ur_last,
            gap_m: gap,
            penetration_m: delta,
        }
    }
}

impl Groups {
    /// No groups yet (`rebuild` forms them), tables sized for N harmonics.
    fn empty(nh: usize) -> Self {
        let ng = nh.div_ceil(GL);
        Groups {
            on: true,
            first_block: 2,
            block_count: 0,
            wide: false,
            tables: Aligned::zeros(ng * GTAB + GTAB_W - GTAB),
            z: Aligned::zeros(ng * GS * GL),
            force_const_cols: vec![0.0; ng * GW * GL],
            w_rows_spin_radps: f64::NAN,
            fresh: false,
        }
    }
}

impl TireSlave {
    /// The slave at rest (t = 0, x = z = 0) on `layout` and `tables`, inputs at their defaults
    /// and the pressure at the reference pressure p0; no matrices built yet.
    pub(super) fn at_rest(cfg: SlaveConfig, layout: BlockLayout, t: StationTables) -> Self {
        let BlockLayout {
            blocks,
            state_len: xo,
            force_len: fo,
            max_aug,
        } = layout;
        let (kc, kp, pp) = (t.n_coeffs, t.coeff_stride, t.station_stride);
        let p0 = cfg.params.pressure_law.reference_pressure_pa;
        let inputs = SlaveInputs {
            inflation_pressure_pa: p0,
            ..Default::default()
        };
        let tt = &t.trig_by_harmonic;
        Self {
            inputs,
            outputs: SlaveOutputs::default(),
            detail_stale: true,
            out_inputs: SlaveInputs::default(),
            time: 0.0,
            h_int: cfg.internal_step_s,
            omega_max: 0.0,
            built_pressure_pa: p0,
            built_spin_radps: 0.0,
            x: vec![0.0; xo],
            x_next: vec![0.0; xo],
            z: vec![0.0; xo],
            z_next: vec![0.0; xo],
            z_valid: false,
            x_stale: false,
            groups: Groups::empty(cfg.harmonics),
            force: vec![0.0; fo],
            force_const: vec![0.0; fo],
            force_const_key: None,
            force_const_no_hub: vec![0.0; fo],
            travel_m: 0.0,
            hub_x0_m: 0.0,
            hub_x_rel_m: 0.0,
            started: false,
            hub_z_now_m: 0.0,
            hub_vz_now_mps: 0.0,
            hub_rates: HubRates::default(),
            hub_force_bound_n: f64::INFINITY,
            backup: coupling::Backup::with_len(xo, cfg.harmonics.div_ceil(GL) * GS * GL),
            remainder_h_s: f64::NAN,
            n_coeffs: kc,
            coeff_stride: kp,
            trig_by_station: Aligned::from_slice(&t.trig_by_station),
            trig_by_harmonic: Aligned::from_slice(tt),
            trig_recurrence: Aligned::from_slice(&kern::trig_rec_rows(
                &tt[pp..2 * pp],
                &tt[2 * pp..3 * pp],
                kc,
                pp,
            )),
            station_stride: pp,
            station_angle_rad: t.angle_rad,
            station_sin: t.sin,
            station_inv_sin: t.inv_sin,
            station_cos: t.cos,
            station_weight_m: t.weight_m,
            sensor_trig: t.sensor_trig,
            load_trig: t.load_trig,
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
            ur_last_m: t.ur_last_m,
            drift_at_m: vec![0.0; pp],
            drift_m: 0.0,
            a_ur_prev: vec![0.0; kp],
            penetration_m: t.penetration_m,
            pressure_n_per_m: vec![0.0; pp],
            gap_m: t.gap_m,
            flat_key: None,
            road_slope: vec![0.0; pp],
            station_load_r_n: vec![0.0; pp],
            station_load_t_n: vec![0.0; pp],
            station_energy_j: vec![0.0; pp],
            road_hint: 0,
            kernels: Kernels::available(),
            accel: vec![0.0; xo],
            rk4: vec![0.0; 5 * xo],
            expm_aug: vec![0.0; max_aug * max_aug],
            expm_scratch: ExpmScratch::new(max_aug),
            contact_energy_j: 0.0,
            station_eval_count: 0,
            skip_enabled: true,
            station_slip_mps: vec![0.0; pp],
            tread: crate::tread::TreadPatch::new(pp),
            contact_range: (0, 0),
            blocks,
            cfg,
        }
    }

    pub(super) fn step_rule(&self) -> f64 {
        let c = &self.cfg.contact;
        let rho_a = self.cfg.params.belt.mass_per_length_kg_per_m;
        let mut h = self.cfg.internal_step_s;
        if c.enabled {
            // the radial tread spring and the tread shear spring c_px = k_px·b act on the belt
            // at each station (their sum bounds the station's stiffness in any direction)
            let c_px = c.tread_shear_stiffness_n_per_m3 * self.cfg.params.geometry.belt_width_m;
            let k = c.tread_stiffness_n_per_m2 + c_px;
            if k > 0.0 {
                h = h.min(0.2 / (k / rho_a).sqrt());
            }
            if c.tread_damping_ns_per_m2 > 0.0 {
                h = h.min(0.2 * rho_a / c.tread_damping_ns_per_m2);
            }
        }
        h
    }

    /// (Re)build all block matrices for pressure `p` (Pa) and model spin `om` (rad/s).
    pub(super) fn rebuild(&mut self, p: f64, om: f64) -> Result<(), SimError> {
        self.force_const_key = None;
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
            let nf = b.ring_dim + b.wheel_dim;
            debug_assert_eq!(pb.dim(), nf);
            for i in 0..nf {
                for j in 0..nf {
                    b.k_full[i * nf + j] = pb.k[(i, j)];
                    b.c_full[i * nf + j] = pb.c[(i, j)];
                    b.m_full[i * nf + j] = pb.m[(i, j)];
                }
            }
            let d = b.dim;
            let gc = &pb.g + &pb.c;
            let (m, gc, k) = if force_in {
                (pb.m.clone(), gc, pb.k.clone())
            } else if let Some((k_hub, k_rot)) = hub {
                // motion in, compliant hub: the wheel hangs on the hub springs (the core's
                // `hub_compliance` terms; the prescribed hub motion enters as a force)
                let mut k = pb.k.clone();
                match b.n {
                    0 => k[(b.ring_dim, b.ring_dim)] += k_rot,
                    1 => {
                        k[(b.ring_dim, b.ring_dim)] += k_hub;
                        k[(b.ring_dim + 1, b.ring_dim + 1)] += k_hub;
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
            b.continuous = ContinuousBlock::new(&m, &gc, &k).ok_or_else(|| SimError::Numerics {
                message: format!("singular mass matrix, harmonic {}", b.n),
            })?;
            b.discrete
                .compute(
                    &b.continuous,
                    self.h_int,
                    &mut self.expm_aug,
                    &mut self.expm_scratch,
                )
                .map_err(|e| SimError::Numerics {
                    message: format!("expm harmonic {}: {e:?}", b.n),
                })?;
            b.modal = ModalBlock::new(&b.continuous, &b.discrete, b.input_cols, Some((&m, &k)));
            let s = 2 * d;
            let gv8 = b.gather_cols.get_mut();
            gv8.fill(0.0);
            for (i, &row) in b.gather_rows.iter().enumerate() {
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
        self.built_pressure_pa = p;
        self.built_spin_radps = om;
        self.remainder_h_s = f64::NAN;
        self.hub_force_bound_n = self.hub_force_bound();
        Ok(())
    }

    /// Lane-wise group tables from the blocks n ≥ 2 (or no groups, see [`Groups`]).
    pub(super) fn build_groups(&mut self) {
        self.force_const_key = None;
        let g = &mut self.groups;
        // a lane: a modal block of 16 states, the belt loads on coordinates 0..4 (then the table's
        // columns are in coordinate order, as the block's own step sums them), and no other
        // input (n ≥ 2) or at most 8 (n = 1, the wide group)
        let belt =
            |b: &Block| b.modal.is_some() && 2 * b.dim == GS && b.coord_index[..GC] == [0, 1, 2, 3];
        let nbk = self.blocks.len();
        let ok = g.on
            && nbk > 2
            && self.blocks[2..]
                .iter()
                .all(|b| belt(b) && b.input_cols == GC);
        g.wide = ok && belt(&self.blocks[1]) && self.blocks[1].input_cols <= GW;
        g.first_block = if g.wide { 1 } else { 2 };
        g.block_count = if ok { nbk - g.first_block } else { 0 };
        // w rows: built by `const_forces` from the spin input
        g.w_rows_spin_radps = f64::NAN;
        g.fresh = false;
        if !ok {
            return;
        }
        let rest = &self.blocks[g.first_block..];
        g.tables.get_mut().fill(0.0);
        for (k, b) in rest.iter().enumerate() {
            let (r, l) = (g.tab_range(k / GL), k % GL);
            let nc = if g.wide && k < GL { GW } else { GC };
            let t = &mut g.tables.get_mut()[r];
            let Some(m) = &b.modal else { continue };
            let (ea, eb, g0t) = m.step_tables();
            let gv8 = b.gather_cols.get();
            for j in 0..GS {
                t[gidx(nc, 0, j, l)] = ea[j];
                t[gidx(nc, 1, j, l)] = eb[j];
                // input column c = coordinate c
                for c in 0..b.input_cols {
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
    pub(super) fn hub_springs(&self) -> Option<(f64, f64)> {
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
}
