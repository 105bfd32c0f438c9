//! Hot-path kernels of the exact sub-step, generic over fused multiply-add (`F`).
//!
//! Every kernel is `#[inline(always)]` and written on fixed 8-wide chunks (tables padded with
//! zeros to a multiple of [`LANES`]), so LLVM vectorises it for the target features of the
//! function it is inlined into. [`crate::slave::TireSlave`] instantiates its step twice: the
//! baseline (x86-64 SSE2, `F = false`, `a·b + c` with two roundings) and, when the CPU reports
//! AVX2 and FMA at construction, inside one `#[target_feature(enable = "avx2,fma")]` function
//! with `F = true` (`mul_add`, one rounding). The two differ at round-off level only. The
//! baseline never calls `mul_add`: without hardware FMA that is a libm call.

/// Chunk width of the kernels (one AVX-512 or two AVX2 registers of f64).
pub const LANES: usize = 8;

/// `n` rounded up to a multiple of [`LANES`].
pub fn padded(n: usize) -> usize {
    n.div_ceil(LANES) * LANES
}

/// `a·b + c`, fused when `F`.
#[inline(always)]
pub fn mla<const F: bool>(a: f64, b: f64, c: f64) -> f64 {
    if F { a.mul_add(b, c) } else { a * b + c }
}

#[inline(always)]
fn hsum(a: [f64; LANES]) -> f64 {
    ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]))
}

/// `t·a` over the common length, which must be a multiple of [`LANES`] (padded tables).
#[inline(always)]
pub fn dot<const F: bool>(t: &[f64], a: &[f64]) -> f64 {
    let mut s = [0.0; LANES];
    for (x, y) in t.chunks_exact(LANES).zip(a.chunks_exact(LANES)) {
        for i in 0..LANES {
            s[i] = mla::<F>(x[i], y[i], s[i]);
        }
    }
    hsum(s)
}

/// `(t·a, t·b)` in one pass over `t` (lengths as in [`dot`]).
#[inline(always)]
pub fn dot2<const F: bool>(t: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    let (mut sa, mut sb) = ([0.0; LANES], [0.0; LANES]);
    for ((x, y), w) in t
        .chunks_exact(LANES)
        .zip(a.chunks_exact(LANES))
        .zip(b.chunks_exact(LANES))
    {
        for i in 0..LANES {
            sa[i] = mla::<F>(x[i], y[i], sa[i]);
            sb[i] = mla::<F>(x[i], w[i], sb[i]);
        }
    }
    (hsum(sa), hsum(sb))
}

/// `qa += ca·t`, `qb += cb·t` (lengths as in [`dot`]).
#[inline(always)]
pub fn axpy2<const F: bool>(t: &[f64], ca: f64, cb: f64, qa: &mut [f64], qb: &mut [f64]) {
    for ((x, a), b) in t
        .chunks_exact(LANES)
        .zip(qa.chunks_exact_mut(LANES))
        .zip(qb.chunks_exact_mut(LANES))
    {
        for i in 0..LANES {
            a[i] = mla::<F>(ca, x[i], a[i]);
            b[i] = mla::<F>(cb, x[i], b[i]);
        }
    }
}

/// `M z` for an 8-row matrix stored by columns (`cols[k·8 + i] = M[i][k]`, `z.len()` columns):
/// the 8 belt rows of one block's V in one pass. Two partial sums (even/odd k) halve the FMA
/// latency chain.
#[inline(always)]
pub fn gather8<const F: bool>(cols: &[f64], z: &[f64]) -> [f64; LANES] {
    let (mut a, mut b) = ([0.0; LANES], [0.0; LANES]);
    let mut it = cols.chunks_exact(2 * LANES).zip(z.chunks_exact(2));
    for (c, zz) in &mut it {
        for i in 0..LANES {
            a[i] = mla::<F>(c[i], zz[0], a[i]);
            b[i] = mla::<F>(c[LANES + i], zz[1], b[i]);
        }
    }
    let n2 = z.len() / 2 * 2;
    if n2 < z.len() {
        let c = &cols[n2 * LANES..(n2 + 1) * LANES];
        for i in 0..LANES {
            a[i] = mla::<F>(c[i], z[n2], a[i]);
        }
    }
    let mut out = [0.0; LANES];
    for i in 0..LANES {
        out[i] = a[i] + b[i];
    }
    out
}

/// tanh(x), branch-free (vectorisable in a loop): `tanh|x| = (1 − e)/(1 + e)`, `e = e^{−2|x|}`,
/// |x| clamped to 20 (tanh 20 = 1 − 8.5e-18 rounds to 1). `e^y` by y = n ln2 + r (Cody-Waite,
/// |r| ≤ 0.35), Taylor polynomial of degree 13 (truncation < 1e-17) and 2ⁿ from the exponent
/// bits. Absolute error ≤ 1e-15 against libm over the whole line (unit test), which is what the
/// friction law μ p tanh(v/v_reg) needs; the relative error near 0 is not small (1 − e cancels).
#[inline(always)]
pub fn tanh<const F: bool>(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // fdlibm split of ln 2: n·LN2_HI is exact for |n| < 2²⁰
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1.5·2⁵²: adding it rounds to an integer held in the low mantissa bits
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let y = -2.0 * x.abs().min(20.0);
    let k = mla::<F>(y, LOG2E, MAGIC);
    let n = k - MAGIC;
    let r = mla::<F>(-n, LN2_LO, mla::<F>(-n, LN2_HI, y));
    // Σ r^j/j!, j = 0..13 (Horner)
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    let mut p = C[13];
    for c in C[..13].iter().rev() {
        p = mla::<F>(p, r, *c);
    }
    // n ∈ [−58, 0]: 2ⁿ is a normal number
    let ni = (k.to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64);
    let e = p * f64::from_bits(((ni + 1023) as u64) << 52);
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tanh_matches_libm_to_1e_15_absolute() {
        let mut worst: f64 = 0.0;
        let mut x = -30.0;
        while x <= 30.0 {
            for v in [x, x * 1e-3, x * 1e-9] {
                worst = worst
                    .max((tanh::<false>(v) - v.tanh()).abs())
                    .max((tanh::<true>(v) - v.tanh()).abs());
            }
            x += 1.37e-3;
        }
        assert!(worst <= 1e-15, "{worst:e}");
        assert_eq!(tanh::<false>(0.0), 0.0);
        assert_eq!(tanh::<false>(1e300), 1.0);
        assert_eq!(tanh::<false>(-1e300), -1.0);
        // odd and monotone on a fine grid around the regularisation scale
        let mut prev = -1.0;
        for i in -2000..=2000 {
            let v = tanh::<false>(i as f64 * 1e-3);
            assert!(v >= prev, "not monotone at {i}");
            assert_eq!(v, -tanh::<false>(-(i as f64) * 1e-3));
            prev = v;
        }
    }

    #[test]
    fn kernels_match_plain_loops() {
        let n = 40;
        let t: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let b: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let plain = |u: &[f64]| t.iter().zip(u).map(|(x, y)| x * y).sum::<f64>();
        assert!((dot::<false>(&t, &a) - plain(&a)).abs() < 1e-13);
        let (da, db) = dot2::<true>(&t, &a, &b);
        assert!((da - plain(&a)).abs() < 1e-13 && (db - plain(&b)).abs() < 1e-13);
        let (mut qa, mut qb) = (b.clone(), a.clone());
        axpy2::<false>(&t, 2.0, -3.0, &mut qa, &mut qb);
        for i in 0..n {
            assert!((qa[i] - (b[i] + 2.0 * t[i])).abs() < 1e-15);
            assert!((qb[i] - (a[i] - 3.0 * t[i])).abs() < 1e-15);
        }
        for s in [7usize, 8, 16] {
            let cols: Vec<f64> = (0..8 * s).map(|i| (i as f64 * 0.3).sin()).collect();
            let g = gather8::<true>(&cols, &a[..s]);
            for (i, gi) in g.iter().enumerate() {
                let e: f64 = (0..s).map(|k| cols[k * 8 + i] * a[k]).sum();
                assert!((gi - e).abs() < 1e-13, "s = {s}, row {i}");
            }
        }
    }
}
