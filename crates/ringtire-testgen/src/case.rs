//! Seeded hidden-effect cases: a tyre, its true parameters, one physical effect (or none), the
//! pressures, the noise and the labelling habits, written as modal-table CSV text
//! (`pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio`).
//!
//! **Magnitude ("detectable but not obvious").** The effect's signature is the relative change
//! of every reported structural frequency, f_effect/f_baseline − 1, against the same tyre without
//! the effect. What a baseline refit can absorb is removed by a linearised least-squares refit on
//! the tyre's unknown parameters (EI, E_sI_s, the four springs at p0 and the four Eq. 47
//! slopes; the masses ρA and m_s are weighed, so they are known and not refitted; sensitivities from the first-order eigenvalue perturbation φᵀ(∂K − λ∂M)φ of
//! this crate's model). The effect's strength is set so that the rms of what remains is t·σ
//! with t drawn from [`CaseOptions::detectability`] (default 1-2): the effect then shifts
//! individual frequencies by about 1-3σ after the refit, and the χ² gain of the right extension
//! is ≈ N·t² (N = 60-250 rows). When the effect's largest physical strength cannot reach t·σ,
//! the noise is lowered to keep t (not below 0.1 %) and [`Case::detectability`] records the t
//! reached.
//!
//! **Labelling habits**, drawn per case: extra modes (cavity, wheel) have an empty `family` and,
//! in half the cases, an empty `n`; doublets (ring and extra) are two rows, or one row when the
//! two frequencies are within 0.05 % (unresolved); 10 % of the rows are missing at random; damping ratios are
//! given (with 10 % scatter) or left empty; the noise (0.1-1 % relative, Gaussian) is not told.

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::ring::{
    CavitySpec, DefectSpec, Effects, FdMode, Grid, HubSpec, ModeKind, System, assemble, solve,
};
use crate::tire::TireSpec;

/// The hidden cause of a case, by the name the diagnosis reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cause {
    Null,
    Cavity,
    HubCompliance,
    Nonuniformity,
    PressureNonlinearity,
    SidewallPretension,
}

impl Cause {
    /// The five effects (without `Null`).
    pub const EFFECTS: [Cause; 5] = [
        Cause::Cavity,
        Cause::HubCompliance,
        Cause::Nonuniformity,
        Cause::PressureNonlinearity,
        Cause::SidewallPretension,
    ];

    /// The diagnosis' name of the cause (`none` for null data).
    pub fn name(self) -> &'static str {
        match self {
            Cause::Null => "none",
            Cause::Cavity => "cavity",
            Cause::HubCompliance => "hub_compliance",
            Cause::Nonuniformity => "nonuniformity",
            Cause::PressureNonlinearity => "pressure_nonlinearity",
            Cause::SidewallPretension => "sidewall_pretension",
        }
    }
}

/// Options of [`generate`].
#[derive(Clone, Debug)]
pub struct CaseOptions {
    pub grid: Grid,
    /// Highest circumferential order reported.
    pub n_max: usize,
    /// Highest frequency reported, Hz.
    pub f_max_hz: f64,
    /// Range of the detectability factor t (rms of the unabsorbable signature / σ).
    pub detectability: (f64, f64),
    /// Range of the relative 1-σ frequency noise.
    pub noise: (f64, f64),
    /// Probability that a row is missing.
    pub missing: f64,
}

impl Default for CaseOptions {
    fn default() -> Self {
        Self {
            grid: Grid::default(),
            n_max: 8,
            f_max_hz: 300.0,
            detectability: (1.0, 2.0),
            noise: (0.001, 0.01),
            missing: 0.10,
        }
    }
}

/// One reported mode (a row of the CSV), before formatting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub pressure_pa: f64,
    /// None: the `n` field is empty.
    pub n: Option<usize>,
    /// None: the `family` field is empty (extras).
    pub family: Option<u8>,
    pub freq_hz: f64,
    /// None: the damping field is empty.
    pub damping_ratio: Option<f64>,
}

/// Labelling habits of a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Habits {
    /// Doublets always as two rows (else one row when unresolved).
    pub doublets_two_rows: bool,
    /// Extras keep their DFT order in `n` (else `n` empty).
    pub extras_with_n: bool,
    /// Damping ratios given.
    pub damping_given: bool,
}

/// A generated case with its ground truth.
#[derive(Clone, Debug)]
pub struct Case {
    pub seed: u64,
    pub cause: Cause,
    /// The nominal tyre (what the diagnosis is given) and its core TOML text.
    pub nominal: TireSpec,
    pub nominal_toml: String,
    /// True baseline parameters (nominal perturbed) and the hidden effect.
    pub truth: TireSpec,
    pub effects: Effects,
    pub pressures_pa: Vec<f64>,
    /// Relative 1-σ frequency noise.
    pub noise: f64,
    /// Achieved detectability t (0 for null data).
    pub detectability: f64,
    pub habits: Habits,
    /// The reported rows (noisy) and the modal-table CSV text.
    pub rows: Vec<Row>,
    pub csv: String,
    /// Noise-free modes of the true model per pressure (for FRF synthesis), with the system.
    pub modes: Vec<(System, Vec<FdMode>)>,
    /// Modal damping ratio of each mode of `modes` (same order).
    pub damping: Vec<Vec<f64>>,
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Modal damping of the generator: a structural loss factor of 3 % (ζ = 0.015) plus a viscous
/// part growing with frequency (rubber), ζ = 0.015 + 0.01·f/200 Hz.
pub fn damping_ratio(freq_hz: f64) -> f64 {
    0.015 + 0.01 * freq_hz / 200.0
}

/// Structural (ring) modes of one pressure, labelled (n, family), n ≤ n_max; each doublet's
/// frequencies in ascending order.
fn ring_groups(modes: &[FdMode], n_max: usize) -> Vec<((usize, u8), Vec<f64>)> {
    let mut g: Vec<((usize, u8), Vec<f64>)> = Vec::new();
    for m in modes {
        if let ModeKind::Ring { family } = m.kind
            && (1..=n_max).contains(&m.n)
        {
            match g.iter_mut().find(|(k, _)| *k == (m.n, family)) {
                Some((_, v)) => v.push(m.freq_hz),
                None => g.push(((m.n, family), vec![m.freq_hz])),
            }
        }
    }
    g
}

/// The reported structural frequencies of one pressure: per (n, family) two rows, or one (the
/// mean) when unresolved and the habit says so. More than two modes of one label (a strongly
/// mixed shape) keep the two closest to the baseline frequency.
fn report_rows(
    groups: &[((usize, u8), Vec<f64>)],
    base: &[((usize, u8), Vec<f64>)],
    two_rows: bool,
) -> Vec<((usize, u8), f64)> {
    let mut out = Vec::new();
    for (key, f) in groups {
        let Some((_, fb)) = base.iter().find(|(k, _)| k == key) else {
            continue;
        };
        let fb = fb[0];
        let mut f = f.clone();
        f.sort_by(|a, b| (a - fb).abs().total_cmp(&(b - fb).abs()));
        f.truncate(2);
        f.sort_by(f64::total_cmp);
        if f.len() == 2 && !two_rows && (f[1] - f[0]).abs() <= 5e-4 * f[0] {
            out.push((*key, 0.5 * (f[0] + f[1])));
        } else {
            for x in f {
                out.push((*key, x));
            }
        }
    }
    out
}

const BASELINE_PARAMS: usize = 10;

/// Label of a ring mode: (n, family).
type Label = (usize, u8);
/// Per label, the frequencies of its modes (a doublet: two).
type Groups = Vec<(Label, Vec<f64>)>;
/// Signature rows: (pressure index, label, relative frequency shift).
type SignatureRows = Vec<(usize, Label, f64)>;
/// Per pressure, the system and its modes.
type Solved = Vec<(System, Vec<FdMode>)>;

/// Perturbs one unknown baseline parameter of `t` by `step` (relative for EI, E_sI_s and the
/// springs, as a fraction of k(p0)/0.5 MPa for the Eq. 47 slopes).
fn perturbed(t: &TireSpec, k: usize, step: f64) -> TireSpec {
    let mut t = t.clone();
    match k {
        0 => t.belt_ei_nm2 *= 1.0 + step,
        1 => t.side_ei_nm2 *= 1.0 + step,
        2..=5 => t.springs_n_per_m2[k - 2] *= 1.0 + step,
        _ => t.pressure_coefs[k - 6] += step * t.springs_n_per_m2[k - 6] / 5e5,
    }
    t
}

/// Baseline of a case: per pressure the ring groups and the relative-frequency sensitivities
/// ∂ln f/∂θ_k of every label (first-order perturbation: ∂λ = φᵀ(∂K − λ∂M)φ, φᵀMφ = 1; the
/// baseline is axisymmetric, so both members of a doublet have the same sensitivity).
struct Baseline {
    groups: Vec<Groups>,
    sens: Vec<Vec<(Label, [f64; BASELINE_PARAMS])>>,
}

fn baseline(truth: &TireSpec, pressures: &[f64], opts: &CaseOptions) -> Baseline {
    let none = Effects::default();
    let mut groups = Vec::new();
    let mut sens = Vec::new();
    let step = 1e-3;
    for &p in pressures {
        let sys = assemble(truth, &none, p, &opts.grid);
        let modes = solve(&sys, opts.f_max_hz * 1.3);
        let dsys: Vec<System> = (0..BASELINE_PARAMS)
            .map(|k| assemble(&perturbed(truth, k, step), &none, p, &opts.grid))
            .collect();
        let mut s: Vec<((usize, u8), [f64; BASELINE_PARAMS])> = Vec::new();
        for m in &modes {
            let ModeKind::Ring { family } = m.kind else {
                continue;
            };
            if !(1..=opts.n_max).contains(&m.n) || s.iter().any(|(k, _)| *k == (m.n, family)) {
                continue;
            }
            let lam = (2.0 * std::f64::consts::PI * m.freq_hz).powi(2);
            let phi = &m.shape;
            let mut row = [0.0; BASELINE_PARAMS];
            for (k, d) in dsys.iter().enumerate() {
                let dk: DMatrix<f64> = (&d.stiffness - &sys.stiffness) / step;
                let dm = (&d.mass - &sys.mass) / step;
                let kq = phi.dot(&(&dk * phi));
                let mq: f64 = phi.iter().zip(dm.iter()).map(|(x, w)| w * x * x).sum();
                // ∂ln f = ½ ∂λ/λ.
                row[k] = 0.5 * (kq - lam * mq) / lam;
            }
            s.push(((m.n, family), row));
        }
        groups.push(ring_groups(&modes, opts.n_max));
        sens.push(s);
    }
    Baseline { groups, sens }
}

/// rms of the part of `sig` (one value per row, rows labelled by pressure index and label) that
/// the baseline sensitivities cannot absorb (least-squares projection).
fn unabsorbable_rms(base: &Baseline, rows: &[(usize, (usize, u8), f64)]) -> f64 {
    let n = rows.len();
    if n == 0 {
        return 0.0;
    }
    let j = DMatrix::from_fn(n, BASELINE_PARAMS, |i, k| {
        let (pi, key, _) = rows[i];
        base.sens[pi]
            .iter()
            .find(|(l, _)| *l == key)
            .map(|(_, s)| s[k])
            .unwrap_or(0.0)
    });
    let y = nalgebra::DVector::from_fn(n, |i, _| rows[i].2);
    // Column scaling, then an SVD least-squares solve (rank-deficient columns are harmless).
    let scale: Vec<f64> = (0..BASELINE_PARAMS)
        .map(|k| j.column(k).norm().max(1e-300))
        .collect();
    let js = DMatrix::from_fn(n, BASELINE_PARAMS, |i, k| j[(i, k)] / scale[k]);
    let svd = js.clone().svd(true, true);
    let x = svd
        .solve(&y, 1e-10)
        .unwrap_or_else(|_| nalgebra::DVector::zeros(BASELINE_PARAMS));
    let r = &y - &js * x;
    (r.norm_squared() / n as f64).sqrt()
}

/// The effect of `cause` at strength a ∈ [0, 1] (1: the largest physically sensible), with the
/// case's random but fixed shape parameters `dir`.
fn effect_at(cause: Cause, tire: &TireSpec, a: f64, dir: &[f64; 4]) -> Effects {
    let mut e = Effects::default();
    match cause {
        Cause::Null => {}
        // Coupled width up to the whole belt; gas at 290-320 K.
        Cause::Cavity => {
            e.cavity = Some(CavitySpec {
                temperature_k: 290.0 + 30.0 * dir[0].abs(),
                coupled_width_m: a * tire.belt_width_m,
            })
        }
        // Hub stiffness from rigid (a = 0, 1e11 N/m) to soft (a = 1, 2e6 N/m), log-linear;
        // rotational stiffness ×R² with a random factor.
        Cause::HubCompliance => {
            let k = 1e11f64.powf(1.0 - a) * 2e6f64.powf(a);
            e.hub = Some(HubSpec {
                k_trans_n_per_m: k,
                k_rot_nm_per_rad: k * tire.radius_m.powi(2) * (0.5 + dir[1].abs()),
            })
        }
        // A splice of 2-6 % of the circumference carrying up to 8 % of the belt mass and
        // up to +100 % EI.
        Cause::Nonuniformity => {
            let belt = 2.0 * std::f64::consts::PI * tire.radius_m * tire.belt_mass_per_length;
            e.defect = Some(DefectSpec {
                angle_rad: std::f64::consts::PI * dir[0],
                half_width_rad: std::f64::consts::PI * (0.02 + 0.04 * dir[1].abs()),
                extra_mass_kg: a * 0.08 * belt,
                ei_factor: 1.0 + a * dir[2].abs(),
            })
        }
        // Exponents 1 ± up to 2.5 per spring (signs and sizes from dir).
        Cause::PressureNonlinearity => {
            e.stiffness_exponents = Some(std::array::from_fn(|i| 1.0 + 2.5 * a * dir[i]))
        }
        // T_s up to 1.5 × the belt's pbR.
        Cause::SidewallPretension => e.sidewall_tension_ratio = Some(1.5 * a),
    }
    e
}

/// The draws that set up a case, in the order the seed's stream gives them.
struct Setup {
    nominal: TireSpec,
    truth: TireSpec,
    pressures: Vec<f64>,
    noise: f64,
    habits: Habits,
    /// Direction of the effect in its parameter space (each component in −1..1).
    dir: [f64; 4],
    /// Detectability aimed at: unabsorbable rms / noise.
    t_target: f64,
}

/// The nominal tire, the truth (its unknowns jittered), 4-6 pressures, the noise level, the
/// reporting habits, the effect's direction and the target detectability, drawn from `rng`.
fn draw_setup(rng: &mut ChaCha8Rng, opts: &CaseOptions) -> Setup {
    let tires = TireSpec::all();
    let nominal = tires[rng.gen_range(0..tires.len())].clone();
    let mut truth = nominal.clone();
    // The unknowns differ from the nominal values; the masses (weighed) and the geometry do not.
    let mut jitter = |x: &mut f64, r: f64| *x *= 1.0 + r * (2.0 * rng.r#gen::<f64>() - 1.0);
    jitter(&mut truth.belt_ei_nm2, 0.15);
    jitter(&mut truth.side_ei_nm2, 0.15);
    for k in truth.springs_n_per_m2.iter_mut() {
        jitter(k, 0.10);
    }
    for c in truth.pressure_coefs.iter_mut() {
        jitter(c, 0.20);
    }
    // 4-6 distinct pressures on a 0.05 MPa grid in 0.3-0.9 MPa.
    let count = rng.gen_range(4..=6);
    let mut grid: Vec<f64> = (0..13).map(|i| 3e5 + 5e4 * i as f64).collect();
    let mut pressures = Vec::new();
    for _ in 0..count {
        pressures.push(grid.swap_remove(rng.gen_range(0..grid.len())));
    }
    pressures.sort_by(f64::total_cmp);
    let noise = opts.noise.0 + (opts.noise.1 - opts.noise.0) * rng.r#gen::<f64>();
    let habits = Habits {
        doublets_two_rows: rng.gen_bool(0.5),
        extras_with_n: rng.gen_bool(0.5),
        damping_given: rng.gen_bool(0.7),
    };
    let dir: [f64; 4] = std::array::from_fn(|_| 2.0 * rng.r#gen::<f64>() - 1.0);
    let t_target =
        opts.detectability.0 + (opts.detectability.1 - opts.detectability.0) * rng.r#gen::<f64>();

    Setup {
        nominal,
        truth,
        pressures,
        noise,
        habits,
        dir,
        t_target,
    }
}

/// Signature rows (pressure index, label, relative shift against the baseline) of `cause` at
/// strength `a`, with the solved systems.
fn signature(
    cause: Cause,
    set: &Setup,
    base: &Baseline,
    a: f64,
    opts: &CaseOptions,
) -> (SignatureRows, Solved) {
    let (truth, dir, pressures, habits) = (&set.truth, &set.dir, &set.pressures, &set.habits);
    let eff = effect_at(cause, truth, a, dir);
    let mut rows = Vec::new();
    let mut solved = Vec::new();
    for (pi, &p) in pressures.iter().enumerate() {
        let sys = assemble(truth, &eff, p, &opts.grid);
        let modes = solve(&sys, opts.f_max_hz * 1.3);
        let g = ring_groups(&modes, opts.n_max);
        for (key, f) in report_rows(&g, &base.groups[pi], habits.doublets_two_rows) {
            let fb = base.groups[pi]
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v[0])
                .unwrap_or(f);
            rows.push((pi, key, f / fb - 1.0));
        }
        solved.push((sys, modes));
    }
    (rows, solved)
}

/// The strength a of the effect whose unabsorbable rms is `t_target` × the noise (Illinois
/// regula falsi on (ln a, ln rms)), its detectability and solved systems; the noise is lowered
/// (not below 0.1 %) when even a = 1 is not detectable enough. The null case has a = 0.
fn calibrate_strength(
    cause: Cause,
    set: &mut Setup,
    base: &Baseline,
    opts: &CaseOptions,
) -> (f64, f64, Solved) {
    let t_target = set.t_target;
    let mut noise = set.noise;
    let calibrated = if cause == Cause::Null {
        (0.0, 0.0, signature(cause, set, base, 0.0, opts).1)
    } else {
        let t_of = |a: f64| {
            let (rows, solved) = signature(cause, set, base, a, opts);
            (unabsorbable_rms(base, &rows), solved)
        };
        let (r_max, s_max) = t_of(1.0);
        if r_max < t_target * noise {
            // The largest strength is not enough: lower the noise (not below 0.1 %).
            noise = (r_max / t_target).max(0.001);
            (1.0, r_max / noise, s_max)
        } else {
            // Regula falsi (Illinois) on (ln a, ln rms): the rms grows monotonically with a,
            // close to a power law, so a few evaluations reach rms = t·σ within 5 %.
            let target = (t_target * noise).ln();
            let ln_r = |r: f64| r.max(1e-300).ln();
            let a_lo = 1e-4f64;
            let (r_lo, _) = t_of(a_lo);
            let mut lo = (a_lo.ln(), ln_r(r_lo));
            let mut hi = (0.0f64, ln_r(r_max));
            let mut best = (1.0, r_max, s_max);
            let mut side = 0i8;
            for _ in 0..12 {
                let w = ((target - lo.1) / (hi.1 - lo.1)).clamp(0.02, 0.98);
                let x = lo.0 + w * (hi.0 - lo.0);
                let (r, s) = t_of(x.exp());
                let close = (r.ln() - target).abs() < 0.05;
                if r > t_target * noise || close {
                    best = (x.exp(), r, s);
                }
                if close {
                    break;
                }
                if r > t_target * noise {
                    hi = (x, ln_r(r));
                    if side == 1 {
                        lo.1 = 0.5 * (lo.1 + target);
                    }
                    side = 1;
                } else {
                    lo = (x, ln_r(r));
                    if side == -1 {
                        hi.1 = 0.5 * (hi.1 + target);
                    }
                    side = -1;
                }
            }
            (best.0, best.1 / noise, best.2)
        }
    };
    set.noise = noise;
    calibrated
}

/// The rows a test would report from the solved systems: the structural modes (labelled, as
/// `report_rows` merges doublets) and the extras (cavity, wheel) in the band, exact.
fn reported_rows(
    solved: &Solved,
    set: &Setup,
    base: &Baseline,
    opts: &CaseOptions,
) -> (Vec<Row>, Vec<Vec<f64>>) {
    let (pressures, habits) = (&set.pressures, &set.habits);
    let mut rows = Vec::new();
    let mut damping = Vec::new();
    for (pi, (_, modes)) in solved.iter().enumerate() {
        let p = pressures[pi];
        damping.push(modes.iter().map(|m| damping_ratio(m.freq_hz)).collect());
        let g = ring_groups(modes, opts.n_max);
        for ((n, family), f) in report_rows(&g, &base.groups[pi], habits.doublets_two_rows) {
            rows.push(Row {
                pressure_pa: p,
                n: Some(n),
                family: Some(family),
                freq_hz: f,
                damping_ratio: Some(damping_ratio(f)),
            });
        }
        // Extras (cavity, wheel) in the band; their doublets merged like the ring ones.
        let mut extras: Vec<(ModeKind, usize, f64)> = Vec::new();
        for m in modes {
            if matches!(m.kind, ModeKind::Cavity | ModeKind::Wheel)
                && m.freq_hz > 1.0
                && m.freq_hz <= opts.f_max_hz
                && m.n <= opts.n_max
            {
                match extras.last_mut() {
                    Some(e)
                        if !habits.doublets_two_rows
                            && e.0 == m.kind
                            && e.1 == m.n
                            && (m.freq_hz - e.2).abs() <= 5e-4 * e.2 =>
                    {
                        e.2 = 0.5 * (e.2 + m.freq_hz);
                    }
                    _ => extras.push((m.kind, m.n, m.freq_hz)),
                }
            }
        }
        for (_, n, f) in extras {
            rows.push(Row {
                pressure_pa: p,
                n: habits.extras_with_n.then_some(n),
                family: None,
                freq_hz: f,
                damping_ratio: Some(damping_ratio(f)),
            });
        }
    }
    (rows, damping)
}

/// `rows` with the frequency noise, the damping scatter (or no damping) and the missing rows
/// of the reporting habits, drawn from `rng`.
fn perturb_rows(rows: Vec<Row>, set: &Setup, opts: &CaseOptions, rng: &mut ChaCha8Rng) -> Vec<Row> {
    let (noise, habits) = (set.noise, &set.habits);
    let mut kept = Vec::new();
    for mut r in rows {
        r.freq_hz *= 1.0 + noise * gauss(rng);
        r.damping_ratio = if habits.damping_given {
            r.damping_ratio
                .map(|z| z * (1.0 + 0.1 * gauss(rng)).max(0.1))
        } else {
            None
        };
        if rng.r#gen::<f64>() >= opts.missing {
            kept.push(r);
        }
    }
    kept
}

/// Generates the case of `seed` with `cause` hidden.
pub fn generate(seed: u64, cause: Cause, opts: &CaseOptions) -> Case {
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ cause as u64);
    let mut set = draw_setup(&mut rng, opts);
    let base = baseline(&set.truth, &set.pressures, opts);
    let (a, detectability, solved) = calibrate_strength(cause, &mut set, &base, opts);
    let effects = effect_at(cause, &set.truth, a, &set.dir);
    let (rows, damping) = reported_rows(&solved, &set, &base, opts);
    let kept = perturb_rows(rows, &set, opts, &mut rng);
    let csv = to_csv(&kept);
    Case {
        seed,
        cause,
        nominal_toml: set.nominal.to_core_toml(),
        nominal: set.nominal,
        truth: set.truth,
        effects,
        pressures_pa: set.pressures,
        noise: set.noise,
        detectability,
        habits: set.habits,
        rows: kept,
        csv,
        modes: solved,
        damping,
    }
}

/// The modal-table CSV text: header, then one row per mode (speed 0, direction 0 standing),
/// empty fields where a value is not known.
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio\n");
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in rows {
        s.push_str(&format!(
            "{},0,{},{},0,{:.6},{}\n",
            r.pressure_pa,
            opt(r.n.map(|n| n.to_string())),
            opt(r.family.map(|f| f.to_string())),
            r.freq_hz,
            opt(r.damping_ratio.map(|z| format!("{z:.5}"))),
        ));
    }
    s
}
