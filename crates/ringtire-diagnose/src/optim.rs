//! Thin adapter onto `ringtire_ident::optim` for the unit-box parametrisation of
//! [`crate::fitting`]: every free parameter is a coordinate z ∈ [0, 1] (the caller maps it to its
//! physical value, linearly or logarithmically).

use ringtire_ident::optim::{Bounds, DeOptions, LmOptions};

/// LM result on the unit box: the point, its residuals and 0.5·|r|².
pub struct LmResult {
    pub x: Vec<f64>,
    pub residuals: Vec<f64>,
    pub cost: f64,
    pub evaluations: usize,
}

/// The unit box is handed to the ident LM as [1, 2]^d: its forward-difference step is relative
/// to |x| (1.49e-8·max(|x|, 1e-6·range)), which at the nested "effect off" point z = 0 would be
/// 1.5e-14 and drown the Jacobian in eigen-solver round-off; at x = 1 + z it is ≈ 1.5e-8.
const LM_OFFSET: f64 = 1.0;

/// Minimises 0.5·|r(z)|² over z ∈ [0, 1]^d with `ringtire_ident::optim::levenberg_marquardt`.
/// `max_iter` counts accepted and rejected steps.
pub fn levenberg_marquardt<F: Fn(&[f64], &mut [f64]) + Sync>(
    f: F,
    m: usize,
    z0: &[f64],
    max_iter: usize,
) -> LmResult {
    let d = z0.len();
    let bounds = Bounds {
        lower: vec![LM_OFFSET; d],
        upper: vec![LM_OFFSET + 1.0; d],
    };
    let shifted = |x: &[f64], r: &mut [f64]| {
        let z: Vec<f64> = x.iter().map(|v| v - LM_OFFSET).collect();
        f(&z, r)
    };
    let x0: Vec<f64> = z0.iter().map(|v| v.clamp(0.0, 1.0) + LM_OFFSET).collect();
    let opts = LmOptions {
        max_iter,
        ftol: 1e-10,
        xtol: 1e-10,
    };
    let res = ringtire_ident::optim::levenberg_marquardt(shifted, m, &x0, &bounds, &opts);
    LmResult {
        x: res
            .x
            .iter()
            .map(|v| (v - LM_OFFSET).clamp(0.0, 1.0))
            .collect(),
        residuals: res.residuals,
        cost: res.cost,
        evaluations: res.evaluations,
    }
}

/// DE/rand/1/bin (F = 0.7, CR = 0.9) on [0, 1]^d with `ringtire_ident::optim::differential_evolution`.
/// The ident DE draws its whole initial population; `seeds` (e.g. the nested "effect off"
/// point) are evaluated as well and win if DE found nothing better, so the result is never
/// worse than a seed. Returns (point, cost, evaluations).
pub fn differential_evolution<F: Fn(&[f64]) -> f64 + Sync>(
    f: F,
    d: usize,
    seeds: &[Vec<f64>],
    population: usize,
    generations: usize,
    seed: u64,
) -> (Vec<f64>, f64, usize) {
    let bounds = Bounds {
        lower: vec![0.0; d],
        upper: vec![1.0; d],
    };
    let opts = DeOptions {
        population,
        generations,
        f: 0.7,
        cr: 0.9,
        seed,
        tol: 1e-10,
    };
    let r = ringtire_ident::optim::differential_evolution(&f, &bounds, &opts, None);
    let (mut x, mut c, mut evals) = (r.x, r.f, r.evaluations);
    for s in seeds {
        let z: Vec<f64> = s.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let v = f(&z);
        evals += 1;
        // c may be +inf (DE saw only failed evaluations)
        if v.is_finite() && (c.is_nan() || v < c) {
            x = z;
            c = v;
        }
    }
    (x, c, evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// LM recovers the minimum of a bounded Rosenbrock-like problem, also from the z = 0 face.
    #[test]
    fn lm_solves_rosenbrock_on_the_unit_box() {
        let f = |x: &[f64], r: &mut [f64]| {
            let (a, b) = (4.0 * x[0] - 1.0, 4.0 * x[1] - 1.0); // optimum at x = (0.5, 0.5)
            r[0] = 1.0 - a;
            r[1] = 10.0 * (b - a * a);
        };
        for z0 in [[0.1, 0.9], [0.0, 0.0]] {
            let res = levenberg_marquardt(f, 2, &z0, 200);
            assert!(
                (res.x[0] - 0.5).abs() < 1e-5 && (res.x[1] - 0.5).abs() < 1e-5,
                "{z0:?}: {:?}",
                res.x
            );
        }
    }

    /// A quadratic effect with its optimum on the z = 0 face (the nested "off" point) and a
    /// gradient there: LM must not move off it.
    #[test]
    fn lm_keeps_an_active_lower_bound() {
        let f = |x: &[f64], r: &mut [f64]| r[0] = x[0] + 0.1;
        let res = levenberg_marquardt(f, 1, &[0.3], 50);
        assert_eq!(res.x[0], 0.0);
        assert!((res.cost - 0.005).abs() < 1e-12);
    }

    /// DE finds the global minimum of a 1-D double well and never returns worse than a seed.
    #[test]
    fn de_global_minimum_and_seed_guarantee() {
        let f = |x: &[f64]| {
            let t = 4.0 * x[0] - 2.0;
            (t * t - 1.0).powi(2) + 0.3 * t
        };
        let (x, c, _) = differential_evolution(f, 1, &[vec![0.75]], 12, 40, 7);
        assert!(((4.0 * x[0] - 2.0) + 1.04).abs() < 0.05, "{x:?}");
        assert!(c <= f(&[0.75]));
        // A seed at the optimum of a needle the population cannot find is returned.
        let needle = |x: &[f64]| if x[0] == 0.0 { -1.0 } else { x[0] };
        let (x, c, _) = differential_evolution(needle, 1, &[vec![0.0]], 8, 3, 1);
        assert_eq!((x[0], c), (0.0, -1.0));
    }
}
