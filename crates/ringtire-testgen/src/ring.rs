//! Finite-difference model of the extensible belt ring on the extensible sidewall ring (Ω = 0),
//! assembled from the energies of Eqs. 5-16 (MODEL.md §1 Lagrangian) on M equally spaced stations
//! around the circumference, with the effects of [`Effects`] built in from their own physics.
//!
//! Grid: radial displacements (u_r, u_sr, and the cavity's pressure stations) at the nodes
//! θ_j = jh, tangential displacements (u_θ, u_sθ, and the air's circumferential displacement ξ)
//! at the half nodes θ_{j+½}, h = 2π/M (a staggered grid: every strain is evaluated where its
//! ingredients live, and there is no spurious zero-energy saw-tooth mode). First derivatives
//! between the two grids use the antisymmetric staggered stencil of order `order` (weights from
//! the Taylor conditions, [`staggered_weights`]); second derivatives are products of two first
//! ones, so the discrete curvature is κ = −β'/R exactly as in the continuum.
//!
//! Energies per radian (summed over stations × h), with σ0A = pbR (Eq. 8 at Ω = 0):
//! - belt: R[½(EA + χσ0A)e² + ½EIκ² + ½σ0Aβ²], e = (u_θ' + u_r)/R, β = (u_r' − u_θ)/R,
//!   κ = (u_θ' − u_r'')/R² (Eq. 7);
//! - follower pressure work: −½pb(u_r² + u_θ² + u_r u_θ' − u_θ u_r') (quadratic part of Eq. 14,
//!   MODEL.md §1, E8);
//! - sidewall: the same with E_sA_s, E_sI_s and its pre-tension T_s (zero unless
//!   [`Effects::sidewall_tension_ratio`]);
//! - springs (Eq. 10, L1 = L2 = r_w = R): ½k_sr1(u_r − u_sr)² + ½k_sθ1(u_θ − u_sθ)² at
//!   stations, ½k_sr2(u_sr − x cosθ − y sinθ)² + ½k_sθ2(u_sθ + x sinθ − y cosθ − Rγ)² to the
//!   wheel (fixed unless [`Effects::hub`]).
//!
//! The mass matrix is lumped (diagonal): ρA·R·h per belt station and direction, m_s·R·h per
//! sidewall station. The generalised symmetric eigenproblem K φ = ω² M φ is solved densely.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::tire::TireSpec;

/// Atmospheric pressure added to the gauge inflation pressure for the cavity gas, Pa.
pub const ATMOSPHERIC_PA: f64 = 101_325.0;
/// Specific gas constant of air, J/(kg·K), and its ratio of specific heats.
pub const AIR_GAS_CONSTANT: f64 = 287.05;
pub const AIR_GAMMA: f64 = 1.4;

/// The air in the tyre's torus: a 1-D acoustic duct of section `area` around the mean radius,
/// adiabatic (ρc² = γ·p_abs, c = √(γ R_air T)), whose section changes with the belt's radial
/// displacement over the width `coupled_width_m` (the part of the belt that bounds the cavity
/// and moves with the belt ring's u_r).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CavitySpec {
    /// Gas temperature, K.
    pub temperature_k: f64,
    /// Width of the belt whose radial motion changes the cavity section, m (≤ b).
    pub coupled_width_m: f64,
}

/// A compliant hub: the wheel (the tyre's mass and inertia) on springs to ground, instead of
/// clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HubSpec {
    /// Translational hub stiffness (both in-plane directions), N/m.
    pub k_trans_n_per_m: f64,
    /// Rotational hub stiffness, N·m/rad.
    pub k_rot_nm_per_rad: f64,
}

/// A local belt defect (a tread splice): extra mass and a bending-stiffness factor over an arc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefectSpec {
    /// Centre angle, rad.
    pub angle_rad: f64,
    /// Half-width of the arc, rad.
    pub half_width_rad: f64,
    /// Extra mass over the arc, kg.
    pub extra_mass_kg: f64,
    /// EI multiplier over the arc (1 = none).
    pub ei_factor: f64,
}

/// The physical effects the baseline (Eq. 39 with Eq. 47) does not have. All off by default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Effects {
    pub cavity: Option<CavitySpec>,
    pub hub: Option<HubSpec>,
    pub defect: Option<DefectSpec>,
    /// Pressure nonlinearity of the sidewall springs: a membrane power law
    /// k_i(p) = k_i(p0) + coef_i·(p0/γ_i)·((p/p0)^γ_i − 1), with the same slope coef_i at p0 as
    /// Eq. 47 (γ_i = 1 is Eq. 47) and curvature coef_i(γ_i − 1)/p0 there.
    pub stiffness_exponents: Option<[f64; 4]>,
    /// Sidewall pre-tension from the inflation pressure acting on the flanks:
    /// T_s = η·p·b·R (N), η this ratio (the belt's own is σ0A = pbR, η = 1).
    pub sidewall_tension_ratio: Option<f64>,
}

/// Discretisation: M stations, staggered-stencil order (even, ≥ 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub stations: usize,
    pub order: usize,
}

impl Default for Grid {
    /// 64 stations with twelfth-order stencils: the derivative of harmonic n = 8 is within
    /// 2e-7 of n (eighth order: 1.5e-5), far below any noise the cases carry (tested in
    /// `tests/physics.rs`).
    fn default() -> Self {
        Self {
            stations: 64,
            order: 12,
        }
    }
}

/// Weights c_k (k = 0..order/2) of the staggered first derivative
/// f'(0) ≈ Σ_k c_k [f((k+½)h) − f(−(k+½)h)]/h: exact for polynomials of degree ≤ order.
pub fn staggered_weights(order: usize) -> Vec<f64> {
    let s = (order / 2).max(1);
    // Σ_k c_k · 2(k+½)^(2m+1) = δ_m0, m = 0..s−1.
    let a = DMatrix::from_fn(s, s, |m, k| 2.0 * (k as f64 + 0.5).powi(2 * m as i32 + 1));
    let mut rhs = DVector::zeros(s);
    rhs[0] = 1.0;
    a.lu()
        .solve(&rhs)
        .expect("Vandermonde system is regular")
        .data
        .into()
}

/// What a mode is, from its shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// Ring mode: family 1 (belt and sidewall radial motion in phase) or 2 (anti-phase).
    Ring { family: u8 },
    /// Most kinetic energy in the cavity air.
    Cavity,
    /// Most kinetic energy in the wheel.
    Wheel,
}

/// One eigenmode of the discrete model.
#[derive(Clone, Debug)]
pub struct FdMode {
    pub freq_hz: f64,
    /// Dominant circumferential harmonic of the shape (DFT over the stations).
    pub n: usize,
    pub kind: ModeKind,
    /// Share of the kinetic energy in the two rings.
    pub ring_share: f64,
    /// Mass-normalised shape (φᵀMφ = 1), over all DOFs of [`System`].
    pub shape: DVector<f64>,
}

/// The assembled system at one pressure.
#[derive(Clone, Debug)]
pub struct System {
    pub stations: usize,
    pub stiffness: DMatrix<f64>,
    /// Diagonal of the lumped mass matrix.
    pub mass: DVector<f64>,
    pub has_cavity: bool,
    pub has_wheel: bool,
}

impl System {
    pub fn belt_radial(&self, j: usize) -> usize {
        j % self.stations
    }
    pub fn belt_tangential(&self, j: usize) -> usize {
        self.stations + j % self.stations
    }
    pub fn side_radial(&self, j: usize) -> usize {
        2 * self.stations + j % self.stations
    }
    pub fn side_tangential(&self, j: usize) -> usize {
        3 * self.stations + j % self.stations
    }
    pub fn cavity_air(&self, j: usize) -> usize {
        4 * self.stations + j % self.stations
    }
    fn wheel(&self) -> usize {
        4 * self.stations + if self.has_cavity { self.stations } else { 0 }
    }
    pub fn dofs(&self) -> usize {
        self.mass.len()
    }
}

type Row = Vec<(usize, f64)>;

/// K += w·a·aᵀ (the energy ½w(a·q)²).
fn add_sq(k: &mut DMatrix<f64>, a: &Row, w: f64) {
    for &(i, ai) in a {
        for &(j, aj) in a {
            k[(i, j)] += w * ai * aj;
        }
    }
}

/// K += (w/2)(a bᵀ + b aᵀ) (the energy ½w(a·q)(b·q)).
fn add_prod(k: &mut DMatrix<f64>, a: &Row, b: &Row, w: f64) {
    for &(i, ai) in a {
        for &(j, bj) in b {
            k[(i, j)] += 0.5 * w * ai * bj;
            k[(j, i)] += 0.5 * w * ai * bj;
        }
    }
}

fn scaled(a: &Row, s: f64) -> Row {
    a.iter().map(|&(i, v)| (i, v * s)).collect()
}

fn sum(a: &Row, b: &Row) -> Row {
    let mut r = a.clone();
    r.extend_from_slice(b);
    r
}

/// Spring stiffnesses [k_sr1, k_sr2, k_sθ1, k_sθ2] at `pressure_pa`, N/m², with the effect's
/// nonlinear law when given.
pub fn springs(tire: &TireSpec, eff: &Effects, pressure_pa: f64) -> [f64; 4] {
    match eff.stiffness_exponents {
        None => tire.linear_springs(pressure_pa),
        Some(g) => {
            let p0 = tire.reference_pressure_pa;
            std::array::from_fn(|i| {
                let x = pressure_pa / p0;
                let shape = if (g[i] - 1.0).abs() < 1e-12 {
                    x - 1.0
                } else {
                    (x.powf(g[i]) - 1.0) / g[i]
                };
                tire.springs_n_per_m2[i] + tire.pressure_coefs[i] * p0 * shape
            })
        }
    }
}

/// Cavity mean radius (m) and section area (m²): the torus between rim and belt, as wide as
/// the belt.
pub fn cavity_geometry(tire: &TireSpec) -> (f64, f64) {
    let r = tire.radius_m;
    let rim = tire.rim_radius_m;
    (0.5 * (r + rim), tire.belt_width_m * (r - rim))
}

/// The periodic staggered grid: `m` stations a step `h` [rad] apart, ring displacements at the
/// nodes (u_r) and half nodes (u_θ), and the staggered first-derivative weights `c`.
struct Stencil {
    m: usize,
    h: f64,
    c: Vec<f64>,
}

impl Stencil {
    fn wrap(&self, j: isize) -> usize {
        j.rem_euclid(self.m as isize) as usize
    }

    /// First derivative at half node j+½ of a node field starting at `base`.
    fn d_hn(&self, base: usize, j: usize) -> Row {
        let mut row = Row::new();
        for (q, &ck) in self.c.iter().enumerate() {
            let q = q as isize;
            row.push((base + self.wrap(j as isize + 1 + q), ck / self.h));
            row.push((base + self.wrap(j as isize - q), -ck / self.h));
        }
        row
    }

    /// First derivative at node j of a half-node field starting at `base`.
    fn d_nh(&self, base: usize, j: usize) -> Row {
        let mut row = Row::new();
        for (q, &ck) in self.c.iter().enumerate() {
            let q = q as isize;
            row.push((base + self.wrap(j as isize + q), ck / self.h));
            row.push((base + self.wrap(j as isize - 1 - q), -ck / self.h));
        }
        row
    }

    fn node_angle(&self, j: usize) -> f64 {
        j as f64 * self.h
    }

    fn half_angle(&self, j: usize) -> f64 {
        (j as f64 + 0.5) * self.h
    }
}

/// Whether `angle` [rad] lies on the arc of the defect `d`.
fn in_arc(angle: f64, d: &DefectSpec) -> bool {
    let x = (angle - d.angle_rad).rem_euclid(2.0 * std::f64::consts::PI);
    x.min(2.0 * std::f64::consts::PI - x) <= d.half_width_rad + 1e-12
}

/// Assembles K and the lumped M at gauge pressure `pressure_pa` (Pa).
pub fn assemble(tire: &TireSpec, eff: &Effects, pressure_pa: f64, grid: &Grid) -> System {
    let m = grid.stations;
    let st = Stencil {
        m,
        h: 2.0 * std::f64::consts::PI / m as f64,
        c: staggered_weights(grid.order),
    };
    let has_cavity = eff.cavity.is_some();
    let has_wheel = eff.hub.is_some();
    let ndof = 4 * m + if has_cavity { m } else { 0 } + if has_wheel { 3 } else { 0 };
    let sys0 = System {
        stations: m,
        stiffness: DMatrix::zeros(0, 0),
        mass: DVector::zeros(0),
        has_cavity,
        has_wheel,
    };
    let mut k = DMatrix::<f64>::zeros(ndof, ndof);
    let mut mass = DVector::<f64>::zeros(ndof);
    add_rings(&mut k, &mut mass, tire, eff, pressure_pa, &st);
    add_defect_mass(&mut mass, eff, &st);
    add_springs_and_hub(&mut k, &mut mass, tire, eff, pressure_pa, &st, sys0.wheel());
    add_cavity(&mut k, &mut mass, tire, eff, pressure_pa, &st);
    System {
        stiffness: k,
        mass,
        ..sys0
    }
}

/// Belt and sidewall rings: membrane strain e, curvature κ, pre-tension through the rotation β,
/// the belt's follower pressure work, and the ring masses; the defect's EI factor on its arc.
fn add_rings(
    k: &mut DMatrix<f64>,
    mass: &mut DVector<f64>,
    tire: &TireSpec,
    eff: &Effects,
    p: f64,
    st: &Stencil,
) {
    let (m, h, c) = (st.m, st.h, &st.c);
    let r = tire.radius_m;
    let b = tire.belt_width_m;
    // Two rings: (radial base, tangential base, EA, EI, pre-tension, follower pb, mass/rad).
    let belt_tension = p * b * r;
    let side_tension = eff.sidewall_tension_ratio.unwrap_or(0.0) * p * b * r;
    let rings = [
        (
            0,
            m,
            tire.belt_ea_n,
            tire.belt_ei_nm2,
            belt_tension,
            p * b,
            tire.belt_mass_per_length * r,
        ),
        (
            2 * m,
            3 * m,
            tire.side_ea_n,
            tire.side_ei_nm2,
            side_tension,
            0.0,
            tire.side_mass_per_length * r,
        ),
    ];
    const CHI: f64 = 1.0;
    for (ring, &(rb, tb, ea, ei, tension, pb, rho)) in rings.iter().enumerate() {
        let defect = if ring == 0 { eff.defect } else { None };
        for j in 0..m {
            // e at node j.
            let e = scaled(&sum(&st.d_nh(tb, j), &vec![(rb + j, 1.0)]), 1.0 / r);
            add_sq(k, &e, h * r * (ea + CHI * tension));
            // κ at node j = −(β' at node j)/R, β at half nodes.
            let mut kappa = Row::new();
            for (q, &ck) in c.iter().enumerate() {
                for (hj, s) in [
                    (j as isize + q as isize, 1.0),
                    (j as isize - 1 - q as isize, -1.0),
                ] {
                    let hj = st.wrap(hj);
                    let beta = sum(&st.d_hn(rb, hj), &vec![(tb + hj, -1.0)]);
                    kappa.extend(scaled(&beta, -s * ck / h / (r * r)));
                }
            }
            let ei_here = match defect {
                Some(d) if in_arc(st.node_angle(j), &d) => ei * d.ei_factor,
                _ => ei,
            };
            add_sq(k, &kappa, h * r * ei_here);
            // β at half node j (pre-tension acting through the rotation).
            let beta = scaled(&sum(&st.d_hn(rb, j), &vec![(tb + j, -1.0)]), 1.0 / r);
            add_sq(k, &beta, h * r * tension);
            // Follower pressure work.
            if pb != 0.0 {
                let ur = vec![(rb + j, 1.0)];
                let ut = vec![(tb + j, 1.0)];
                add_sq(k, &ur, -pb * h);
                add_sq(k, &ut, -pb * h);
                add_prod(k, &ur, &st.d_nh(tb, j), -pb * h);
                add_prod(k, &ut, &st.d_hn(rb, j), pb * h);
            }
            mass[rb + j] += rho * h;
            mass[tb + j] += rho * h;
        }
    }
}

/// The defect's extra mass, spread over the belt nodes (radial) and half nodes (tangential) of
/// its arc.
fn add_defect_mass(mass: &mut DVector<f64>, eff: &Effects, st: &Stencil) {
    let m = st.m;
    if let Some(d) = eff.defect {
        let nodes: Vec<usize> = (0..m).filter(|&j| in_arc(st.node_angle(j), &d)).collect();
        let halves: Vec<usize> = (0..m).filter(|&j| in_arc(st.half_angle(j), &d)).collect();
        for &j in &nodes {
            mass[j] += d.extra_mass_kg / nodes.len() as f64;
        }
        for &j in &halves {
            mass[m + j] += d.extra_mass_kg / halves.len() as f64;
        }
    }
}

/// Sidewall springs belt-sidewall (k_r1, k_θ1) and sidewall-wheel (k_r2, k_θ2) with
/// L1 = L2 = r_w = R; with a compliant hub the wheel's DOFs (from `wheel` on), its springs and
/// masses.
fn add_springs_and_hub(
    k: &mut DMatrix<f64>,
    mass: &mut DVector<f64>,
    tire: &TireSpec,
    eff: &Effects,
    p: f64,
    st: &Stencil,
    wheel: usize,
) {
    let (m, h) = (st.m, st.h);
    let r = tire.radius_m;
    let has_wheel = eff.hub.is_some();
    let [k_r1, k_r2, k_t1, k_t2] = springs(tire, eff, p);
    for j in 0..m {
        add_sq(k, &vec![(j, 1.0), (2 * m + j, -1.0)], h * r * k_r1);
        add_sq(k, &vec![(m + j, 1.0), (3 * m + j, -1.0)], h * r * k_t1);
        let (a, bh) = (st.node_angle(j), st.half_angle(j));
        let mut rr = vec![(2 * m + j, 1.0)];
        let mut rt = vec![(3 * m + j, 1.0)];
        if has_wheel {
            rr.extend([(wheel, -a.cos()), (wheel + 1, -a.sin())]);
            rt.extend([(wheel, bh.sin()), (wheel + 1, -bh.cos()), (wheel + 2, -r)]);
        }
        add_sq(k, &rr, h * r * k_r2);
        add_sq(k, &rt, h * r * k_t2);
    }
    if let Some(hub) = eff.hub {
        k[(wheel, wheel)] += hub.k_trans_n_per_m;
        k[(wheel + 1, wheel + 1)] += hub.k_trans_n_per_m;
        k[(wheel + 2, wheel + 2)] += hub.k_rot_nm_per_rad;
        mass[wheel] = tire.wheel_mass_kg;
        mass[wheel + 1] = tire.wheel_mass_kg;
        mass[wheel + 2] = tire.wheel_inertia_kg_m2;
    }
}

/// Cavity: ½ρc²(A ξ' + b_c R u_r)²/(A R_c) per radian, air mass ρ A R_c per radian.
fn add_cavity(
    k: &mut DMatrix<f64>,
    mass: &mut DVector<f64>,
    tire: &TireSpec,
    eff: &Effects,
    p: f64,
    st: &Stencil,
) {
    let (m, h) = (st.m, st.h);
    let r = tire.radius_m;
    if let Some(cav) = eff.cavity {
        let (rc, area) = cavity_geometry(tire);
        let p_abs = p + ATMOSPHERIC_PA;
        let rho_gas = p_abs / (AIR_GAS_CONSTANT * cav.temperature_k);
        let bulk = AIR_GAMMA * p_abs;
        let base = 4 * m;
        for j in 0..m {
            let s = sum(
                &scaled(&st.d_nh(base, j), area),
                &vec![(j, cav.coupled_width_m * r)],
            );
            add_sq(k, &s, h * bulk / (area * rc));
            mass[base + j] = rho_gas * area * rc * h;
        }
    }
}

/// Speed of sound of the cavity gas, m/s.
pub fn sound_speed(cav: &CavitySpec) -> f64 {
    (AIR_GAMMA * AIR_GAS_CONSTANT * cav.temperature_k).sqrt()
}

/// Complex DFT coefficient of harmonic n of a field sampled at angles (j + offset)·h.
fn dft(values: &[f64], n: usize, offset: f64) -> (f64, f64) {
    let m = values.len();
    let h = 2.0 * std::f64::consts::PI / m as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in values.iter().enumerate() {
        let a = n as f64 * (j as f64 + offset) * h;
        re += v * a.cos();
        im -= v * a.sin();
    }
    (re, im)
}

/// All eigenmodes below `f_max_hz`, sorted by frequency, classified from their shapes.
pub fn solve(sys: &System, f_max_hz: f64) -> Vec<FdMode> {
    let inv_sqrt: Vec<f64> = sys.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let n = sys.dofs();
    let a = DMatrix::from_fn(n, n, |i, j| {
        sys.stiffness[(i, j)] * inv_sqrt[i] * inv_sqrt[j]
    });
    let eig = SymmetricEigen::new(a);
    let mut out = Vec::new();
    let m = sys.stations;
    for (idx, &lam) in eig.eigenvalues.iter().enumerate() {
        let f = lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        if f > f_max_hz {
            continue;
        }
        let v = eig.eigenvectors.column(idx);
        let shape = DVector::from_fn(n, |i, _| v[i] * inv_sqrt[i]);
        out.push(classify(sys, f, shape, m));
    }
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    out
}

fn classify(sys: &System, freq_hz: f64, shape: DVector<f64>, m: usize) -> FdMode {
    let ke = |range: std::ops::Range<usize>| -> f64 {
        range.map(|i| sys.mass[i] * shape[i] * shape[i]).sum()
    };
    let total = ke(0..sys.dofs());
    let ring = ke(0..4 * m);
    let cavity = if sys.has_cavity {
        ke(4 * m..5 * m)
    } else {
        0.0
    };
    let wheel = if sys.has_wheel {
        ke(sys.wheel()..sys.wheel() + 3)
    } else {
        0.0
    };
    let field = |k: usize| -> Vec<f64> { (0..m).map(|j| shape[k * m + j]).collect() };
    // Harmonic power of a set of fields (k, station offset), weighted by the station mass.
    let spectrum = |fields: &[(usize, f64)]| -> Vec<f64> {
        let mut p = vec![0.0; m / 2 + 1];
        for &(k, off) in fields {
            let f = field(k);
            for (n, pn) in p.iter_mut().enumerate() {
                let (re, im) = dft(&f, n, off);
                *pn += sys.mass[k * m] * (re * re + im * im);
            }
        }
        p
    };
    let argmax = |p: &[f64]| -> usize {
        (0..p.len())
            .max_by(|&a, &b| p[a].total_cmp(&p[b]))
            .unwrap_or(0)
    };
    let ring_fields = [(0, 0.0), (1, 0.5), (2, 0.0), (3, 0.5)];
    let (n, kind) = if cavity > 0.5 * total {
        (argmax(&spectrum(&[(4, 0.5)])), ModeKind::Cavity)
    } else if wheel > 0.5 * total {
        (argmax(&spectrum(&ring_fields)), ModeKind::Wheel)
    } else {
        let n = argmax(&spectrum(&ring_fields));
        // Family from the radial motion of belt and sidewall (tangential for n = 0).
        let (kb, ks, off) = if n == 0 { (1, 3, 0.5) } else { (0, 2, 0.0) };
        let (br, bi) = dft(&field(kb), n, off);
        let (sr, si) = dft(&field(ks), n, off);
        let family = if br * sr + bi * si >= 0.0 { 1 } else { 2 };
        (n, ModeKind::Ring { family })
    };
    FdMode {
        freq_hz,
        n,
        kind,
        ring_share: ring / total,
        shape,
    }
}
