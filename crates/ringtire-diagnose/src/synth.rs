//! Hidden-effect test generator (public so the CLI and demos can use it).
//!
//! A case is fully determined by its seed: a tyre (GL073A or the smaller truck tyre), true
//! parameters perturbed ±15 % from the nominal ones (the nominal set is what `diagnose` gets),
//! 4-6 pressures from 0.3-0.8 MPa, relative noise 0.2-1 %, n = 1..8 (sometimes 0..8), and zero,
//! one or two hidden causes from the catalogue.
//!
//! Magnitude, "detectable but not obvious": the effect's signature on the relative frequencies,
//! after removing what the baseline parameters (and those of the causes hidden before it) can
//! absorb (a noise-free refit of the extended model's frequencies from two starts), has an rms of
//! t·σ with t drawn from [1.0, 2.0]. The baseline therefore misses by only 1.4-2.2× the noise, yet
//! χ² sees it: the expected likelihood-ratio gain is ≈ N·t² ≥ 60 against a χ²_q threshold of
//! ≈ 20 (N ≈ 60-250 modes). [`SynthCase::strength`] records the achieved t against the case's
//! final noise: within 10 % of the drawn one, or above it when a later cause lowered the noise. When a cause's largest physical magnitude cannot reach t·σ (a cavity coupling at its
//! positive-definiteness limit against ~1 % noise) the case's noise is lowered to what keeps t.
//!
//! Rotating runs ([`SynthOptions::rotating`]) add one pressure at one speed with the fixed-frame
//! forward/backward split modes.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::causes::catalogue;
use crate::diagnose::baseline_free;
use crate::diagnose::streams::Stream;
use crate::fitting::{FreeParam, Problem};
use crate::model::TireModel;
use crate::table::{CoreRow, Family, Frf, Measured, ModalRow};

/// Which causes to hide.
#[derive(Clone, Debug)]
pub enum Hidden {
    /// One cause drawn at random from the catalogue (not `ring_coupling`, which is a model switch).
    Random,
    /// Two distinct causes drawn at random from the catalogue (same pool as `Random`).
    RandomPair,
    /// No effect: noise only.
    Null,
    /// These causes, by name.
    Given(Vec<String>),
}

/// A generated case with its ground truth.
#[derive(Clone, Debug)]
pub struct SynthCase {
    pub seed: u64,
    /// Nominal parameters (what the diagnosis starts from).
    pub base: TireModel,
    /// True parameters, including the hidden extensions.
    pub truth: TireModel,
    pub effects: Vec<String>,
    /// True values of the hidden causes' parameters.
    pub truth_parameters: Vec<(String, f64)>,
    /// Relative 1-σ frequency noise.
    pub noise: f64,
    /// Detectability factor t of every effect (rms of the unabsorbable signature / σ).
    pub strength: Vec<f64>,
    pub measured: Measured,
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller.
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Noise-free rows of a model at the given operating points (pressure Pa, speed m/s): doublets
/// as two rows when split; at speed > 0 the fixed-frame backward (−1) and forward (+1) waves.
fn clean_rows(model: &TireModel, ops: &[(f64, f64)], n_min: usize) -> Vec<ModalRow> {
    let mut rows = Vec::new();
    for &(p, v) in ops {
        for m in model.modes(p, v) {
            if m.family == Family::Other || m.n < n_min || !m.freq_hz.is_finite() {
                continue;
            }
            rows.push(ModalRow {
                pressure_pa: p,
                speed_mps: v,
                n: m.n,
                family: m.family,
                direction: m.direction,
                freq_hz: m.freq_hz,
                damping_ratio: f64::NAN,
                source: None,
            });
        }
    }
    rows
}

/// Options of [`generate_with`].
#[derive(Clone, Debug, Default)]
pub struct SynthOptions {
    /// Some(true/false) forces FRFs on/off; None: ~30 % of cases have them.
    pub frf: Option<bool>,
    /// Add a rotating run: one of the pressures also measured at a speed drawn from 8-25 m/s,
    /// with the fixed-frame forward/backward split modes (`direction` ±1). (One rotating
    /// operating point: the core's rotating eigenproblem costs ~10× the standing one per fit
    /// evaluation.) The nonuniformity is not
    /// drawn then: a spinning irregularity makes the fixed-frame system time-periodic, which the
    /// modal model (and the core's simulator) does not represent.
    pub rotating: bool,
    /// Also write the truth's non-structural modes (family 0: cavity, wheel/hub) as
    /// [`Measured::unassigned`] rows with an empty family, every second one also with an empty
    /// n, with the same relative noise; standing operating points only.
    pub extras: bool,
}

/// Sets a cause's parameters from a strength s ∈ [0, 1] along a random but fixed direction.
fn set_strength(cause: &str, model: &mut TireModel, s: f64, dir: &[f64; 4], cavity_c: f64) {
    let set = |m: &mut TireModel, k: &str, v: f64| {
        let _ = m.set_symbol(k, v);
    };
    match cause {
        "cavity" => {
            set(model, "cav_c", cavity_c);
            let kmax = crate::causes::CavityCause::k_max(model);
            set(model, "cav_k", s * kmax);
        }
        "pressure_nonlinearity" => {
            let ks = [model.k_sr1, model.k_sr2, model.k_st1, model.k_st2];
            for (i, sym) in ["AA2", "BB2", "CC2", "DD2"].iter().enumerate() {
                set(model, sym, s * dir[i] * 0.6 * ks[i] / 2.5e11);
            }
        }
        "sidewall_pretension" => set(model, "eta_s", 2.0 * s),
        "nonuniformity" => {
            let belt = 2.0 * std::f64::consts::PI * model.r * model.rho_a;
            let kmax = 0.5 * std::f64::consts::PI * model.r * (model.k_sr1 + model.k_st1);
            set(model, "nu_m", s * 0.15 * belt * (0.5 + 0.5 * dir[0].abs()));
            set(model, "nu_k", s * kmax * 0.5 * dir[1].abs());
        }
        "hub_compliance" => {
            // Log interpolation from rigid (s = 0) to very soft (s = 1).
            set(model, "k_hub", 1e11f64.powf(1.0 - s) * 3e6f64.powf(s));
            set(model, "k_hub_rot", 1e10f64.powf(1.0 - s) * 3e4f64.powf(s));
        }
        _ => {}
    }
}

/// Unabsorbable rms of the effect: the noise-free extended model's frequencies ("data") refitted
/// with the baseline (its free parameters); rms of what remains. The refit starts both from the
/// plain truth and from the nominal parameters (where `diagnose` starts) and keeps the better: a
/// single local start can miss a baseline optimum that absorbs more of the effect, which would
/// overstate the effect's detectability.
fn unabsorbed_rms(
    starts: &[&TireModel],
    ext: &TireModel,
    ops: &[(f64, f64)],
    n_min: usize,
    free: &[FreeParam],
) -> f64 {
    let rows = clean_rows(ext, ops, n_min);
    let prob = Problem::new(rows);
    let budget = crate::fitting::Budget {
        lm_iter: 60,
        ..Default::default()
    };
    let rss = starts
        .iter()
        .map(|s| crate::fitting::fit(s, free, &prob, 0, 0, budget).rss)
        .filter(|r| r.is_finite())
        .fold(f64::INFINITY, f64::min);
    (rss / prob.rows.len().max(1) as f64).sqrt()
}

/// Generates the case of `seed`. `with_frf` forces FRFs on (otherwise ~30 % of cases have them).
pub fn generate(seed: u64, hidden: &Hidden, with_frf: Option<bool>) -> SynthCase {
    generate_with(
        seed,
        hidden,
        &SynthOptions {
            frf: with_frf,
            rotating: false,
            extras: false,
        },
    )
}

/// Lower end of the relative noise range.
const NOISE_MIN: f64 = 0.002;
/// Attempts at drawing a hidden cause whose achieved strength matches its drawn t (see below).
const STRENGTH_ATTEMPTS: usize = 8;
/// Accepted |achieved/t − 1| of the strength calibration.
const STRENGTH_TOLERANCE: f64 = 0.1;

/// [`generate`] with all options.
pub fn generate_with(seed: u64, hidden: &Hidden, opts: &SynthOptions) -> SynthCase {
    let mut rng = ChaCha8Rng::seed_from_u64(Stream::SynthCase.seed(seed));
    let mut setup = draw_setup(&mut rng, opts.rotating);
    let names = draw_hidden(&mut rng, hidden, opts.rotating);
    let placed = hide_causes(&mut rng, &mut setup, &names);
    let strength: Vec<f64> = placed.unabsorbed.iter().map(|u| u / setup.noise).collect();
    let rows = noisy_rows(&mut rng, &setup);
    let unassigned = if opts.extras {
        noisy_extras(&mut rng, &setup)
    } else {
        Vec::new()
    };
    let frf_on = opts.frf.unwrap_or_else(|| rng.gen_bool(0.3));
    let frfs = if frf_on {
        noisy_frfs(&mut rng, &setup, &rows)
    } else {
        Vec::new()
    };
    SynthCase {
        seed,
        base: setup.base,
        truth: setup.truth,
        effects: placed.effects,
        truth_parameters: placed.truth_parameters,
        noise: setup.noise,
        strength,
        measured: Measured {
            rows,
            frfs,
            unassigned,
            freq_rel_sigma: Vec::new(),
        },
    }
}

/// The drawn tyre and test of a case.
struct Setup {
    /// Nominal parameters (what the diagnosis starts from).
    base: TireModel,
    /// True parameters: the nominal ones perturbed, then the hidden causes.
    truth: TireModel,
    /// Inflation pressures [Pa], ascending.
    pressures: Vec<f64>,
    /// Relative 1-σ frequency noise.
    noise: f64,
    /// Lowest measured n (0 or 1).
    n_min: usize,
    /// Operating points (pressure Pa, speed m/s).
    ops: Vec<(f64, f64)>,
}

/// Tyre, true baseline parameters (±15 %), 4-6 pressures, noise, n range and operating points.
fn draw_setup(rng: &mut ChaCha8Rng, rotating: bool) -> Setup {
    let base = if rng.gen_bool(0.5) {
        TireModel::gl073a()
    } else {
        TireModel::small_truck()
    };
    let mut truth = base.clone();
    for s in ["EI", "EsIs", "k_sr1", "k_sr2", "k_st1", "k_st2"] {
        let v = truth.get_symbol(s).unwrap_or(1.0) * (rng.gen_range(-0.15f64..0.15)).exp();
        let _ = truth.set_symbol(s, v);
    }
    for s in ["AA", "BB", "CC", "DD"] {
        let v = truth.get_symbol(s).unwrap_or(0.0) * (1.0 + rng.gen_range(-0.15..0.15));
        let _ = truth.set_symbol(s, v);
    }
    let grid = [3e5, 4e5, 5e5, 6e5, 7e5, 8e5];
    let k = rng.gen_range(4..=6);
    let mut idx: Vec<usize> = (0..6).collect();
    for i in (1..idx.len()).rev() {
        let j = rng.gen_range(0..=i);
        idx.swap(i, j);
    }
    let mut pressures: Vec<f64> = idx[..k].iter().map(|&i| grid[i]).collect();
    pressures.sort_by(f64::total_cmp);
    let noise = rng.gen_range(NOISE_MIN..0.01);
    let n_min = if rng.gen_bool(0.5) { 0 } else { 1 };
    let mut ops: Vec<(f64, f64)> = pressures.iter().map(|&p| (p, 0.0)).collect();
    if rotating {
        let v = rng.gen_range(8.0..25.0);
        let p = pressures[rng.gen_range(0..pressures.len())];
        ops.push((p, v));
    }
    Setup {
        base,
        truth,
        pressures,
        noise,
        n_min,
        ops,
    }
}

/// The names of the causes to hide.
fn draw_hidden(rng: &mut ChaCha8Rng, hidden: &Hidden, rotating: bool) -> Vec<String> {
    let pool: Vec<&str> = [
        "cavity",
        "pressure_nonlinearity",
        "sidewall_pretension",
        "nonuniformity",
        "hub_compliance",
    ]
    .into_iter()
    .filter(|c| !(rotating && *c == "nonuniformity"))
    .collect();
    match hidden {
        Hidden::Null => Vec::new(),
        Hidden::Random => vec![pool[rng.gen_range(0..pool.len())].to_string()],
        Hidden::RandomPair => {
            let a = rng.gen_range(0..pool.len());
            let b = (a + rng.gen_range(1..pool.len())) % pool.len();
            vec![pool[a].to_string(), pool[b].to_string()]
        }
        Hidden::Given(v) => v.clone(),
    }
}

/// The causes actually hidden (a name the catalogue lacks, or one no draw could place, is not).
struct Placed {
    effects: Vec<String>,
    truth_parameters: Vec<(String, f64)>,
    /// Achieved unabsorbable rms of every effect.
    unabsorbed: Vec<f64>,
}

/// Hides the causes `names` in `setup.truth`, each at a drawn detectability t (lowering
/// `setup.noise` when a cause's largest magnitude cannot reach t·σ).
fn hide_causes(rng: &mut ChaCha8Rng, setup: &mut Setup, names: &[String]) -> Placed {
    let causes = catalogue();
    let mut out = Placed {
        effects: Vec::new(),
        truth_parameters: Vec::new(),
        unabsorbed: Vec::new(),
    };
    // Parameters of the causes already hidden: free in the detectability refit of the next one,
    // so "detectable" means "not absorbable by the baseline plus the other hidden causes".
    let mut placed: Vec<FreeParam> = Vec::new();
    let data = crate::causes::DataSummary {
        pressures: setup.pressures.len(),
        has_n0: setup.n_min == 0,
        ..Default::default()
    };
    for name in names {
        let Some(cause) = causes.iter().find(|c| c.name() == name) else {
            continue;
        };
        let mut free = baseline_free(&setup.truth, &data);
        free.extend(placed.iter().cloned());
        let Some((model, achieved)) = calibrate(rng, setup, cause.as_ref(), name, &free) else {
            continue;
        };
        setup.truth = model;
        out.effects.push(name.clone());
        out.unabsorbed.push(achieved);
        let own = cause.parameters(&setup.base, &data);
        for fp in &own {
            out.truth_parameters.push((
                fp.symbol.clone(),
                setup.truth.get_symbol(&fp.symbol).unwrap_or(f64::NAN),
            ));
        }
        placed.extend(cause.extra_baseline(&setup.base, &data));
        placed.extend(own);
    }
    out
}

/// `setup.truth` with `cause` at the strength whose unabsorbed rms (refit over `free`) is t·σ,
/// and that rms. Bisection on s. The unabsorbed rms is not always monotone or continuous in s (a
/// cavity mode crossing a structural one relabels the pair), so the bisection can end on a jump:
/// the achieved strength is checked and the draw (direction, c, t) repeated when it misses t by
/// more than STRENGTH_TOLERANCE. The recorded strength is the achieved one, never the requested
/// one. None when no draw gives a finite rms.
fn calibrate(
    rng: &mut ChaCha8Rng,
    setup: &mut Setup,
    cause: &dyn crate::causes::Cause,
    name: &str,
    free: &[FreeParam],
) -> Option<(TireModel, f64)> {
    let plain = setup.truth.clone();
    // (|achieved/t − 1|, model, achieved unabsorbed rms)
    let mut best: Option<(f64, TireModel, f64)> = None;
    for _ in 0..STRENGTH_ATTEMPTS {
        let dir: [f64; 4] = std::array::from_fn(|_| {
            let m: f64 = rng.gen_range(0.3..1.0);
            if rng.gen_bool(0.5) { m } else { -m }
        });
        let cavity_c = rng.gen_range(300.0..390.0);
        let t = rng.gen_range(1.0..2.0);
        let with = |s: f64| {
            let mut m = plain.clone();
            cause.enable(&mut m);
            set_strength(name, &mut m, s, &dir, cavity_c);
            m
        };
        let u_of = |s: f64| {
            unabsorbed_rms(
                &[&plain, &setup.base],
                &with(s),
                &setup.ops,
                setup.n_min,
                free,
            )
        };
        let noise = setup.noise;
        // The strongest physical magnitude (s = 1) cannot reach t·σ (e.g. a cavity coupling at
        // its positive-definiteness limit against 1 % noise): use it and record what it reaches.
        let u1 = u_of(1.0);
        if u1.is_finite() && u1 < t * noise {
            // Then the case's noise is lowered to u1/t (kept ≥ the 0.2 % floor of the range):
            // the case stays "detectable" by the same criterion instead of silently weaker.
            setup.noise = (u1 / t).max(NOISE_MIN);
            return Some((with(1.0), u1));
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        let (mut u_lo, mut u_hi) = (0.0, f64::NAN);
        for _ in 0..14 {
            let mid = 0.5 * (lo + hi);
            let u = u_of(mid);
            if u.is_finite() && u < t * noise {
                (lo, u_lo) = (mid, u);
            } else {
                (hi, u_hi) = (mid, u);
            }
        }
        if u_hi.is_nan() {
            u_hi = u_of(hi);
        }
        let (s, u) = if (u_hi / (t * noise) - 1.0).abs() < (u_lo / (t * noise) - 1.0).abs() {
            (hi, u_hi)
        } else {
            (lo, u_lo)
        };
        let miss = (u / (t * noise) - 1.0).abs();
        if !miss.is_finite() {
            continue;
        }
        if best.as_ref().is_none_or(|b| miss < b.0) {
            best = Some((miss, with(s), u));
        }
        if miss <= STRENGTH_TOLERANCE {
            break;
        }
    }
    best.map(|(_, model, achieved)| (model, achieved))
}

/// The truth's structural rows with relative frequency noise and a Rayleigh damping
/// (ζ = α/(2ω) + βω/2, α = 2 1/s, β = 4e-5 s) with 5 % scatter.
fn noisy_rows(rng: &mut ChaCha8Rng, setup: &Setup) -> Vec<ModalRow> {
    let mut rows = clean_rows(&setup.truth, &setup.ops, setup.n_min);
    for r in rows.iter_mut() {
        r.freq_hz *= 1.0 + setup.noise * gauss(rng);
        let w = 2.0 * std::f64::consts::PI * r.freq_hz;
        r.damping_ratio =
            ((2.0 / (2.0 * w) + 4e-5 * w / 2.0) * (1.0 + 0.05 * gauss(rng))).max(1e-4);
    }
    rows
}

/// The truth's non-structural modes at the standing operating points as unassigned rows (see
/// [`SynthOptions::extras`]).
fn noisy_extras(rng: &mut ChaCha8Rng, setup: &Setup) -> Vec<crate::table::UnassignedRow> {
    let mut unassigned = Vec::new();
    for &(p, v) in setup.ops.iter().filter(|o| o.1 == 0.0) {
        for m in setup.truth.modes(p, v) {
            if m.family != Family::Other || m.n < setup.n_min || !m.freq_hz.is_finite() {
                continue;
            }
            let k = unassigned.len();
            unassigned.push(crate::table::UnassignedRow {
                row: CoreRow {
                    pressure_pa: p,
                    speed_mps: v,
                    n: (k % 2 == 0).then_some(m.n as u32),
                    family: None,
                    direction: m.direction,
                    freq_hz: m.freq_hz * (1.0 + setup.noise * gauss(rng)),
                    damping_ratio: None,
                },
                source: None,
            });
        }
    }
    unassigned
}

/// Point receptance FRFs of the truth at every pressure, 20-300 Hz in 0.5 Hz steps, with 2 %
/// multiplicative amplitude noise.
fn noisy_frfs(rng: &mut ChaCha8Rng, setup: &Setup, rows: &[ModalRow]) -> Vec<Frf> {
    let freq: Vec<f64> = (0..=560).map(|i| 20.0 + 0.5 * i as f64).collect();
    let mut frfs = Vec::new();
    for &p in &setup.pressures {
        let h = crate::frf::point_receptance(&setup.truth, p, &freq, rows);
        let magnitude = h
            .iter()
            .map(|&v| v * (1.0 + 0.02 * gauss(rng)).abs())
            .collect();
        frfs.push(Frf {
            pressure_pa: p,
            freq_hz: freq.clone(),
            magnitude,
        });
    }
    frfs
}

/// The paper's Fig. 14 case: ring-model data (GL073A truth, one or several pressures) to be fitted
/// with the beam of Eq. 1. Returns (beam start parameters, measured data).
pub fn ring_data_for_beam(seed: u64, pressures: &[f64], noise: f64) -> (TireModel, Measured) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let truth = TireModel::gl073a();
    let ops: Vec<(f64, f64)> = pressures.iter().map(|&p| (p, 0.0)).collect();
    let mut rows = clean_rows(&truth, &ops, 1);
    for r in rows.iter_mut() {
        r.freq_hz *= 1.0 + noise * gauss(&mut rng);
        r.damping_ratio = f64::NAN;
    }
    // Beam start: the paper's beam column of Table 2.
    let mut beam = TireModel::gl073a();
    beam.kind = crate::model::ModelKind::Beam;
    beam.ei = 23.109;
    beam.es_is = 48.753;
    beam.k_sr1 = 6.967e6;
    beam.k_sr2 = 3.325e6;
    (beam, Measured::from_rows(rows))
}
