//! Genetic algorithm as configured in the paper (Section 5, Fig. 12), after the Sheffield GA
//! toolbox workflow: linear ranking (selective pressure 2), stochastic universal sampling of
//! `round(generation_gap * population)` parents, crossover with probability `crossover`,
//! mutation, and fitness-based reinsertion of the offspring over the worst individuals (so the
//! best `population - offspring` individuals survive: elitist).

use super::{Bounds, OptResult, sanitize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Options of [`genetic_algorithm`]; the defaults are the paper's (Section 5).
#[derive(Debug, Clone, PartialEq)]
pub struct GaOptions {
    /// Population size (paper: 20).
    pub population: usize,
    /// Number of generations (paper: 1000).
    pub generations: usize,
    /// Generation gap: fraction of the population replaced each generation (paper: 0.9).
    pub generation_gap: f64,
    /// Crossover probability per parent pair (paper: 0.7).
    pub crossover: f64,
    /// Mutation rate (paper: 0.1): per variable for the real coding; for the binary coding the
    /// per-bit rate is `mutation / BITS_PER_VAR`, i.e. the same expected mutations per variable.
    pub mutation: f64,
    /// RNG seed (ChaCha8).
    pub seed: u64,
}

impl Default for GaOptions {
    fn default() -> Self {
        Self {
            population: 20,
            generations: 1000,
            generation_gap: 0.9,
            crossover: 0.7,
            mutation: 0.1,
            seed: 1,
        }
    }
}

/// Chromosome encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GaEncoding {
    /// Real-valued genes in [0, 1] per variable; intermediate recombination (Mühlenbein &
    /// Schlierkamp-Voosen 1993, d = 0.25) and breeder-GA mutation (range 0.1 of the domain).
    #[default]
    Real,
    /// `BITS_PER_VAR`-bit binary genes per variable; single-point crossover, bit-flip mutation.
    Binary,
}

/// Bits per variable of the binary coding (resolution 2^-20 of the range).
pub const BITS_PER_VAR: usize = 20;

/// Real-coded paper GA; see [`genetic_algorithm_encoded`].
pub fn genetic_algorithm<F: Fn(&[f64]) -> f64 + Sync>(
    f: F,
    bounds: &Bounds,
    opts: &GaOptions,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> OptResult {
    genetic_algorithm_encoded(f, bounds, opts, GaEncoding::Real, progress)
}

fn decode(genes: &[f64], bounds: &Bounds) -> Vec<f64> {
    genes
        .iter()
        .enumerate()
        .map(|(j, g)| bounds.lower[j] + g.clamp(0.0, 1.0) * (bounds.upper[j] - bounds.lower[j]))
        .collect()
}

fn bits_to_genes(bits: &[bool], d: usize) -> Vec<f64> {
    let scale = ((1u64 << BITS_PER_VAR) - 1) as f64;
    (0..d)
        .map(|j| {
            let mut v = 0u64;
            for b in &bits[j * BITS_PER_VAR..(j + 1) * BITS_PER_VAR] {
                v = (v << 1) | (*b as u64);
            }
            v as f64 / scale
        })
        .collect()
}

/// Minimises `f` over `bounds` with the paper's GA. Evaluations: `population` for the initial
/// population plus `round(generation_gap*population)` (made even, at least 2) per generation.
pub fn genetic_algorithm_encoded<F: Fn(&[f64]) -> f64 + Sync>(
    f: F,
    bounds: &Bounds,
    opts: &GaOptions,
    encoding: GaEncoding,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> OptResult {
    let d = bounds.dim().min(bounds.upper.len());
    let np = opts.population.max(2);
    let mut nsel = ((opts.generation_gap * np as f64).round() as usize).clamp(2, np);
    if nsel % 2 == 1 {
        nsel -= 1;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut pop = Chromosomes::random(encoding, np, d, &mut rng);
    let mut fit: Vec<f64> = pop
        .points(d, bounds)
        .par_iter()
        .map(|x| sanitize(f(x)))
        .collect();
    let mut evaluations = np;
    let mut history = vec![fit[argbest(&fit)]];
    if let Some(p) = progress {
        p(0, history[0]);
    }
    for g in 1..=opts.generations {
        let (order, fitv) = linear_ranking(&fit);
        let parents = sus_parents(&fitv, nsel, &mut rng);
        let offspring = pop.breed(&parents, d, opts, &mut rng);
        let off_fit: Vec<f64> = offspring
            .points(d, bounds)
            .par_iter()
            .map(|x| sanitize(f(x)))
            .collect();
        evaluations += off_fit.len();
        // Reinsertion over the worst individuals (order[0] is the worst).
        for (k, &slot) in order.iter().take(off_fit.len()).enumerate() {
            pop.replace(slot, &offspring, k);
            fit[slot] = off_fit[k];
        }
        let b = argbest(&fit);
        // history holds the best-so-far (elitism keeps the best alive, so it is monotone).
        history.push(fit[b]);
        if let Some(p) = progress {
            p(g, fit[b]);
        }
    }
    let b = argbest(&fit);
    OptResult {
        x: pop.point(b, d, bounds),
        f: fit[b],
        evaluations,
        history,
    }
}

/// Index of the smallest objective (the first of equals).
fn argbest(fit: &[f64]) -> usize {
    let mut b = 0;
    for (i, v) in fit.iter().enumerate() {
        if *v < fit[b] {
            b = i;
        }
    }
    b
}

/// Linear ranking, selective pressure 2: (indices worst first, fitness per individual) with
/// the best at 2 and the worst at 0; ties broken by index, so it is deterministic.
fn linear_ranking(fit: &[f64]) -> (Vec<usize>, Vec<f64>) {
    let np = fit.len();
    let mut order: Vec<usize> = (0..np).collect();
    order.sort_by(|&a, &b| fit[b].total_cmp(&fit[a]).then(a.cmp(&b))); // worst first
    let mut fitv = vec![0.0; np];
    for (pos, &i) in order.iter().enumerate() {
        fitv[i] = 2.0 * pos as f64 / (np - 1).max(1) as f64;
    }
    (order, fitv)
}

/// `nsel` parents by stochastic universal sampling of the ranking fitness `fitv`, shuffled
/// (Fisher-Yates) so that consecutive pairs are random.
fn sus_parents(fitv: &[f64], nsel: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let np = fitv.len();
    let total: f64 = fitv.iter().sum();
    let step = total / nsel as f64;
    let start = rng.r#gen::<f64>() * step;
    let mut parents = Vec::with_capacity(nsel);
    let (mut cum, mut i) = (fitv[0], 0usize);
    for k in 0..nsel {
        let ptr = start + k as f64 * step;
        while cum < ptr && i + 1 < np {
            i += 1;
            cum += fitv[i];
        }
        parents.push(i);
    }
    for k in (1..parents.len()).rev() {
        let j = rng.gen_range(0..=k);
        parents.swap(k, j);
    }
    parents
}

/// The chromosomes of a population: real genes in [0, 1] per variable, or
/// `BITS_PER_VAR` bits per variable.
enum Chromosomes {
    Real(Vec<Vec<f64>>),
    Binary(Vec<Vec<bool>>),
}

impl Chromosomes {
    /// `np` uniformly random chromosomes of `d` variables.
    fn random(encoding: GaEncoding, np: usize, d: usize, rng: &mut ChaCha8Rng) -> Self {
        match encoding {
            GaEncoding::Real => Chromosomes::Real(
                (0..np)
                    .map(|_| (0..d).map(|_| rng.r#gen::<f64>()).collect())
                    .collect(),
            ),
            GaEncoding::Binary => Chromosomes::Binary(
                (0..np)
                    .map(|_| (0..d * BITS_PER_VAR).map(|_| rng.r#gen::<bool>()).collect())
                    .collect(),
            ),
        }
    }

    /// The point in `bounds` of chromosome `i`.
    fn point(&self, i: usize, d: usize, bounds: &Bounds) -> Vec<f64> {
        match self {
            Chromosomes::Real(real) => decode(&real[i], bounds),
            Chromosomes::Binary(bin) => decode(&bits_to_genes(&bin[i], d), bounds),
        }
    }

    /// The points in `bounds` of all chromosomes.
    fn points(&self, d: usize, bounds: &Bounds) -> Vec<Vec<f64>> {
        let len = match self {
            Chromosomes::Real(real) => real.len(),
            Chromosomes::Binary(bin) => bin.len(),
        };
        (0..len).map(|i| self.point(i, d, bounds)).collect()
    }

    /// Two children per consecutive pair of `parents`: crossover with probability
    /// `opts.crossover`, then mutation.
    fn breed(&self, parents: &[usize], d: usize, opts: &GaOptions, rng: &mut ChaCha8Rng) -> Self {
        match self {
            Chromosomes::Real(real) => {
                let mut off = Vec::with_capacity(parents.len());
                for pair in parents.chunks(2) {
                    let (c1, c2) = real_children(&real[pair[0]], &real[pair[1]], d, opts, rng);
                    off.push(c1);
                    off.push(c2);
                }
                Chromosomes::Real(off)
            }
            Chromosomes::Binary(bin) => {
                let mut off = Vec::with_capacity(parents.len());
                for pair in parents.chunks(2) {
                    let (c1, c2) = binary_children(&bin[pair[0]], &bin[pair[1]], opts, rng);
                    off.push(c1);
                    off.push(c2);
                }
                Chromosomes::Binary(off)
            }
        }
    }

    /// Chromosome `slot` becomes chromosome `k` of `offspring` (same encoding).
    fn replace(&mut self, slot: usize, offspring: &Self, k: usize) {
        match (self, offspring) {
            (Chromosomes::Real(real), Chromosomes::Real(off)) => real[slot] = off[k].clone(),
            (Chromosomes::Binary(bin), Chromosomes::Binary(off)) => bin[slot] = off[k].clone(),
            _ => unreachable!("offspring have their parents' encoding"),
        }
    }
}

/// Real coding: intermediate recombination (d = 0.25) of parents `a`, `b`, then breeder
/// mutation (range 0.1, precision 2^-15) of each gene with probability `opts.mutation`.
fn real_children(
    a: &[f64],
    b: &[f64],
    d: usize,
    opts: &GaOptions,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (a.to_vec(), b.to_vec());
    if rng.r#gen::<f64>() < opts.crossover {
        for j in 0..d {
            let al1 = rng.gen_range(-0.25..1.25);
            let al2 = rng.gen_range(-0.25..1.25);
            c1[j] = (a[j] + al1 * (b[j] - a[j])).clamp(0.0, 1.0);
            c2[j] = (b[j] + al2 * (a[j] - b[j])).clamp(0.0, 1.0);
        }
    }
    for c in [&mut c1, &mut c2] {
        for gene in c.iter_mut() {
            if rng.r#gen::<f64>() < opts.mutation {
                let mut delta = 0.0;
                for k in 0..16 {
                    if rng.gen_range(0..16) == 0 {
                        delta += 2f64.powi(-k);
                    }
                }
                let s = if rng.r#gen::<bool>() { 1.0 } else { -1.0 };
                *gene = (*gene + s * 0.1 * delta).clamp(0.0, 1.0);
            }
        }
    }
    (c1, c2)
}

/// Binary coding: single-point crossover of parents `a`, `b`, then bit-flip mutation at
/// `opts.mutation / BITS_PER_VAR` per bit.
fn binary_children(
    a: &[bool],
    b: &[bool],
    opts: &GaOptions,
    rng: &mut ChaCha8Rng,
) -> (Vec<bool>, Vec<bool>) {
    let nbits = a.len();
    let (mut c1, mut c2) = (a.to_vec(), b.to_vec());
    if rng.r#gen::<f64>() < opts.crossover && nbits > 1 {
        let cut = rng.gen_range(1..nbits);
        c1[cut..].copy_from_slice(&b[cut..]);
        c2[cut..].copy_from_slice(&a[cut..]);
    }
    let pm = opts.mutation / BITS_PER_VAR as f64;
    for c in [&mut c1, &mut c2] {
        for bit in c.iter_mut() {
            if rng.r#gen::<f64>() < pm {
                *bit = !*bit;
            }
        }
    }
    (c1, c2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()
    }

    #[test]
    fn paper_ga_reduces_sphere_and_is_reproducible() {
        let b = Bounds {
            lower: vec![-1.0; 4],
            upper: vec![1.0; 4],
        };
        let o = GaOptions {
            generations: 300,
            seed: 3,
            ..Default::default()
        };
        for enc in [GaEncoding::Real, GaEncoding::Binary] {
            let r1 = genetic_algorithm_encoded(sphere, &b, &o, enc, None);
            let r2 = genetic_algorithm_encoded(sphere, &b, &o, enc, None);
            assert_eq!(r1.x, r2.x, "{enc:?}");
            assert_eq!(r1.history, r2.history);
            eprintln!("{enc:?}: f = {:e}, initial {:e}", r1.f, r1.history[0]);
            let want = if enc == GaEncoding::Real { 1e-6 } else { 5e-2 };
            assert!(
                r1.f < want * r1.history[0],
                "{enc:?}: {} vs {}",
                r1.f,
                r1.history[0]
            );
            assert!(r1.history.windows(2).all(|w| w[1] <= w[0]), "elitism");
            // 20 initial + 18 per generation (gap 0.9 of 20).
            assert_eq!(r1.evaluations, 20 + 18 * 300);
        }
    }
}
