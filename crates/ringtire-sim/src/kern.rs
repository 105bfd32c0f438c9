//! Hot-path kernels of the exact sub-step, generic over fused multiply-add (`F`).
//!
//! Every kernel is `#[inline(always)]` and written on fixed 8-wide chunks (tables padded with
//! zeros to a multiple of [`LANES`]), so LLVM vectorises it for the target features of the
//! function it is inlined into. [`crate::slave::TireSlave`] compiles its step three times
//! ([`crate::Kernels`]): the baseline (x86-64 SSE2, `F = false`, `a·b + c` with two roundings)
//! and, inside `#[target_feature(enable = "avx2,fma")]` / `"avx512f,avx2,fma"` functions,
//! with `F = true` (`mul_add`, one rounding); the best one the CPU reports at construction is
//! used. They differ at round-off level only (AVX2 and AVX-512 agree bit for bit: same
//! operation order). The baseline never calls `mul_add`: without hardware FMA that is a libm
//! call. Why `unsafe` appears in this crate: calling a `#[target_feature]` function is
//! `unsafe`; the one dispatch macro of [`crate::slave`] (step, reference step, deferred outputs,
//! x = V z) calls them only below [`crate::Kernels::available`] (runtime CPUID), which is the
//! whole soundness argument. No intrinsics with pointers, no raw memory access.
//!
//! Patterns that keep LLVM's vectoriser at full width (checked on the generated code): partial
//! sums as separately named `[f64; 8]` arrays (indexed nested arrays or a reference picked at
//! run time end up scalar on the stack), results stored as arrays rather than reduced
//! horizontally inside the kernel, lanes = stations / sensors / harmonics rather than dot
//! products, and no closures inside the target-feature functions (a closure is not inlined
//! there and its `mul_add` would become a libm call).
//! The streamed tables (trig rows, gather rows of V, modal step matrices) start on a 64-byte
//! boundary ([`Aligned`]): an 8-wide load then never splits a cache line (measured 4-11 %).

/// Chunk width of the kernels (one AVX-512 or two AVX2 registers of f64).
pub const LANES: usize = 8;

/// `n` rounded up to a multiple of [`LANES`].
pub fn padded(n: usize) -> usize {
    n.div_ceil(LANES) * LANES
}

/// A zero-initialised `f64` buffer whose visible part starts on a 64-byte boundary (one cache
/// line: no line-split 8-wide loads in the kernels). Safe code only: the offset is found with
/// `align_offset` on every access (a clone re-lays the data for its own allocation).
#[derive(Debug)]
pub(crate) struct Aligned {
    buf: Vec<f64>,
    len: usize,
}

impl Aligned {
    pub(crate) fn zeros(len: usize) -> Self {
        Self {
            buf: vec![0.0; len + 7],
            len,
        }
    }

    pub(crate) fn from_slice(v: &[f64]) -> Self {
        let mut a = Self::zeros(v.len());
        a.get_mut().copy_from_slice(v);
        a
    }

    #[inline(always)]
    fn off(&self) -> usize {
        // `align_offset` may decline (usize::MAX): then unaligned, still correct
        let o = self.buf.as_ptr().align_offset(64);
        if o < 8 { o } else { 0 }
    }

    #[inline(always)]
    pub(crate) fn get(&self) -> &[f64] {
        let o = self.off();
        &self.buf[o..o + self.len]
    }

    #[inline(always)]
    pub(crate) fn get_mut(&mut self) -> &mut [f64] {
        let o = self.off();
        &mut self.buf[o..o + self.len]
    }
}

impl Clone for Aligned {
    fn clone(&self) -> Self {
        Self::from_slice(self.get())
    }
}

/// `a·b + c`, fused when `F`.
#[inline(always)]
pub fn mla<const F: bool>(a: f64, b: f64, c: f64) -> f64 {
    if F { a.mul_add(b, c) } else { a * b + c }
}

/// `M z` for an 8-row matrix stored by columns (`cols[k·8 + i] = M[i][k]`, `z.len()` columns):
/// the 8 belt rows of one block's V in one pass. Partial sums are separate named arrays (LLVM
/// keeps those in vector registers; indexed nested arrays end up scalar on the stack).
#[inline(always)]
pub fn gather8<const F: bool>(cols: &[f64], z: &[f64]) -> [f64; LANES] {
    let (mut a, mut b) = ([0.0; LANES], [0.0; LANES]);
    let (mut c2, mut z2) = (cols.chunks_exact(2 * LANES), z.chunks_exact(2));
    for (c, zz) in (&mut c2).zip(&mut z2) {
        for i in 0..LANES {
            a[i] = mla::<F>(c[i], zz[0], a[i]);
            b[i] = mla::<F>(c[LANES + i], zz[1], b[i]);
        }
    }
    if let [zl] = z2.remainder() {
        let c = c2.remainder();
        for i in 0..LANES {
            a[i] = mla::<F>(c[i], *zl, a[i]);
        }
    }
    let mut out = [0.0; LANES];
    for i in 0..LANES {
        out[i] = a[i] + b[i];
    }
    out
}

/// `out[i] = Σ_k tt[k·ld + j0 + i] a[k]`, i < 8: eight dot products at once on a table stored
/// by rows of `ld` (lanes = stations or sensors), no horizontal reduction. Four partial sums
/// (k mod 4) cut the FMA latency chain, which bounds these short kernels. Needs
/// `tt.len() ≥ (a.len() − 1)·ld + j0 + 8`.
#[inline(always)]
pub fn col8<const F: bool>(tt: &[f64], ld: usize, j0: usize, a: &[f64]) -> [f64; LANES] {
    let (mut s0, mut s1, mut s2, mut s3) = ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let mut quads = a.chunks_exact(4);
    let mut o = j0;
    for ak in &mut quads {
        let (r0, r1) = (&tt[o..o + LANES], &tt[o + ld..o + ld + LANES]);
        let (r2, r3) = (
            &tt[o + 2 * ld..o + 2 * ld + LANES],
            &tt[o + 3 * ld..o + 3 * ld + LANES],
        );
        for i in 0..LANES {
            s0[i] = mla::<F>(r0[i], ak[0], s0[i]);
            s1[i] = mla::<F>(r1[i], ak[1], s1[i]);
            s2[i] = mla::<F>(r2[i], ak[2], s2[i]);
            s3[i] = mla::<F>(r3[i], ak[3], s3[i]);
        }
        o += 4 * ld;
    }
    for al in quads.remainder() {
        let r0 = &tt[o..o + LANES];
        for i in 0..LANES {
            s0[i] = mla::<F>(r0[i], *al, s0[i]);
        }
        o += ld;
    }
    let mut out = [0.0; LANES];
    for i in 0..LANES {
        out[i] = (s0[i] + s1[i]) + (s2[i] + s3[i]);
    }
    out
}

/// The trig values [`trig_eval_w`] generates, as a table by harmonic rows: `tr[k·pp + j]` =
/// the recurrence's cos nφ_j (k = 2n − 1) and sin nφ_j (k = 2n), row 0 = 1, for the stations
/// j < `c1.len()` ≤ pp (`c1 = cos φ_j`, `s1 = sin φ_j`); zero beyond, and one zero row kc
/// more (row windows of [`trig_tab8`] need no bounds check). The same fused operations, so the
/// same bits (`mul_add` is correctly rounded with or without hardware FMA).
pub fn trig_rec_rows(c1: &[f64], s1: &[f64], kc: usize, pp: usize) -> Vec<f64> {
    let mut tr = vec![0.0; (kc + 1) * pp];
    for (j, (&c, &s)) in c1.iter().zip(s1).enumerate() {
        tr[j] = 1.0;
        let (mut cm, mut sm, mut cn, mut sn) = (1.0, 0.0, c, s);
        for n in 1..=kc / 2 {
            tr[(2 * n - 1) * pp + j] = cn;
            tr[2 * n * pp + j] = sn;
            let (cp, sp) = ((2.0 * c).mul_add(cn, -cm), (2.0 * c).mul_add(sn, -sm));
            (cm, sm, cn, sn) = (cn, sn, cp, sp);
        }
    }
    tr
}

/// [`trig_eval_w`] at the 8 stations j..j + 8 from the table [`trig_rec_rows`] (`tr`, rows of
/// `pp`): for AVX2, where loading the trig values beats generating them (the recurrence is a
/// dependent FMA chain, and the 16 ymm registers allowed it only 4 stations per coefficient
/// broadcast; here 8, the 12 sums in registers). Per harmonic the cos row feeds the three cos
/// sums, then the sin row the sin sums. The same values and the same sums in the same order:
/// bit-identical to [`trig_eval_w`]. Requires j + 8 ≤ pp (a window inside one table row).
#[inline(always)]
pub fn trig_tab8<const F: bool>(
    tr: &[f64],
    pp: usize,
    j: usize,
    a: &[f64],
    b: &[f64],
    c: &[f64],
) -> ([f64; LANES], [f64; LANES], [f64; LANES]) {
    const P: usize = LANES;
    let (mut oa, mut ob, mut oc) = ([a[0]; P], [b[0]; P], [c[0]; P]);
    let (mut pa, mut pb, mut pc) = ([0.0; P], [0.0; P], [0.0; P]);
    let m = 2 * (a.len() / 2);
    let (a2, b2, c2) = (&a[1..m + 1], &b[1..m + 1], &c[1..m + 1]);
    // rows 2n − 1 and 2n from station j on, as one window of 2·pp per harmonic (the checks
    // below are then loop-invariant; a window per harmonic by `split_at` measured worse:
    // register moves and spills in the loop)
    assert!(j + P <= pp, "stations {j}..{} outside a row of {pp}", j + P);
    let rows = tr[pp + j..pp + j + m * pp].chunks_exact(2 * pp);
    for (((ak, bk), ck), rw) in a2
        .chunks_exact(2)
        .zip(b2.chunks_exact(2))
        .zip(c2.chunks_exact(2))
        .zip(rows)
    {
        let (cw, sw) = rw.split_at(pp);
        let cr: &[f64; P] = cw[..P].try_into().unwrap();
        for i in 0..P {
            oa[i] = mla::<F>(ak[0], cr[i], oa[i]);
            ob[i] = mla::<F>(bk[0], cr[i], ob[i]);
            oc[i] = mla::<F>(ck[0], cr[i], oc[i]);
        }
        let sr: &[f64; P] = sw[..P].try_into().unwrap();
        for i in 0..P {
            pa[i] = mla::<F>(ak[1], sr[i], pa[i]);
            pb[i] = mla::<F>(bk[1], sr[i], pb[i]);
            pc[i] = mla::<F>(ck[1], sr[i], pc[i]);
        }
    }
    let (mut u, mut v, mut w) = ([0.0; P], [0.0; P], [0.0; P]);
    for i in 0..P {
        u[i] = oa[i] + pa[i];
        v[i] = ob[i] + pb[i];
        w[i] = oc[i] + pc[i];
    }
    (u, v, w)
}

/// [`trig_eval_w`] at W stations (a multiple of 8) as passes of 16 and a last one of 8
/// (AVX-512: a 24-station pass needs 33 vector registers and spilled). The same arithmetic
/// per station.
#[inline(always)]
pub fn trig_eval_wide<const F: bool, const W: usize>(
    c1: &[f64],
    s1: &[f64],
    j0: usize,
    a: &[f64],
    b: &[f64],
    c: &[f64],
) -> ([f64; W], [f64; W], [f64; W]) {
    const P: usize = 2 * LANES;
    let (mut u, mut v, mut w) = ([0.0; W], [0.0; W], [0.0; W]);
    for h in 0..W / P {
        let (uh, vh, wh) = trig_eval_w::<F, P>(c1, s1, j0 + h * P, a, b, c);
        u[h * P..(h + 1) * P].copy_from_slice(&uh);
        v[h * P..(h + 1) * P].copy_from_slice(&vh);
        w[h * P..(h + 1) * P].copy_from_slice(&wh);
    }
    if !W.is_multiple_of(P) {
        let h = W / P * P;
        let (uh, vh, wh) = trig_eval_w::<F, LANES>(c1, s1, j0 + h, a, b, c);
        u[h..].copy_from_slice(&uh);
        v[h..].copy_from_slice(&vh);
        w[h..].copy_from_slice(&wh);
    }
    (u, v, w)
}

/// `Σ_k t_k(φ_j) a_k` for three coefficient vectors at the W stations j0..j0+W, the trig
/// values `t = [1, cos φ, sin φ, cos 2φ, sin 2φ, …]` generated by the Chebyshev recurrence
/// `cos(n+1)φ = 2cos φ·cos nφ − cos(n−1)φ` (the same for sin) from `c1 = cos φ_j`,
/// `s1 = sin φ_j`: no table streamed, one FMA per value, so the recurrence chain is one FMA
/// per harmonic. Its round-off grows like n·ε/|sin φ| (≈ 1e-13 for sin 256φ on the widest
/// contact window, |sin φ| ≥ 0.07; see the test). Cos and sin terms go to separate sums
/// (one FMA per chain and harmonic: these values sit on the sub-step's critical path).
/// `a.len() = b.len() = c.len() = 2N + 1`; `c1`, `s1` at least j0 + W long. Used by AVX-512
/// (AVX2 reads the same values from [`trig_rec_rows`]; the baseline keeps the table: its
/// results are the committed reference).
#[inline(always)]
pub fn trig_eval_w<const F: bool, const W: usize>(
    c1: &[f64],
    s1: &[f64],
    j0: usize,
    a: &[f64],
    b: &[f64],
    c: &[f64],
) -> ([f64; W], [f64; W], [f64; W]) {
    let c1: &[f64; W] = c1[j0..j0 + W].try_into().unwrap();
    let s1: &[f64; W] = s1[j0..j0 + W].try_into().unwrap();
    // (cos, sin) of nφ and of (n − 1)φ, and 2 cos φ
    let (mut cn, mut sn) = (*c1, *s1);
    let (mut cm, mut sm) = ([1.0; W], [0.0; W]);
    let mut c2 = [0.0; W];
    for i in 0..W {
        c2[i] = 2.0 * c1[i];
    }
    let (mut oa, mut ob, mut oc) = ([a[0]; W], [b[0]; W], [c[0]; W]);
    let (mut pa, mut pb, mut pc) = ([0.0; W], [0.0; W], [0.0; W]);
    let n = a.len() / 2;
    // two harmonics per iteration, (cn, sn) and (cm, sm) taking turns as the newer pair: no
    // register rotation (its moves and a spill at W = 24 made the loop front-end bound)
    let m = 4 * (n / 2);
    let (a4, b4, c4) = (&a[1..m + 1], &b[1..m + 1], &c[1..m + 1]);
    for ((ak, bk), ck) in a4
        .chunks_exact(4)
        .zip(b4.chunks_exact(4))
        .zip(c4.chunks_exact(4))
    {
        for i in 0..W {
            oa[i] = mla::<F>(ak[0], cn[i], oa[i]);
            pa[i] = mla::<F>(ak[1], sn[i], pa[i]);
            ob[i] = mla::<F>(bk[0], cn[i], ob[i]);
            pb[i] = mla::<F>(bk[1], sn[i], pb[i]);
            oc[i] = mla::<F>(ck[0], cn[i], oc[i]);
            pc[i] = mla::<F>(ck[1], sn[i], pc[i]);
        }
        // (cm, sm) ← (n + 1)φ
        for i in 0..W {
            cm[i] = mla::<F>(c2[i], cn[i], -cm[i]);
            sm[i] = mla::<F>(c2[i], sn[i], -sm[i]);
        }
        for i in 0..W {
            oa[i] = mla::<F>(ak[2], cm[i], oa[i]);
            pa[i] = mla::<F>(ak[3], sm[i], pa[i]);
            ob[i] = mla::<F>(bk[2], cm[i], ob[i]);
            pb[i] = mla::<F>(bk[3], sm[i], pb[i]);
            oc[i] = mla::<F>(ck[2], cm[i], oc[i]);
            pc[i] = mla::<F>(ck[3], sm[i], pc[i]);
        }
        // (cn, sn) ← (n + 2)φ
        for i in 0..W {
            cn[i] = mla::<F>(c2[i], cm[i], -cn[i]);
            sn[i] = mla::<F>(c2[i], sm[i], -sn[i]);
        }
    }
    if n % 2 == 1 {
        // the last harmonic n: (cn, sn) hold nφ
        let (ak, bk, ck) = (&a[m + 1..m + 3], &b[m + 1..m + 3], &c[m + 1..m + 3]);
        for i in 0..W {
            oa[i] = mla::<F>(ak[0], cn[i], oa[i]);
            pa[i] = mla::<F>(ak[1], sn[i], pa[i]);
            ob[i] = mla::<F>(bk[0], cn[i], ob[i]);
            pb[i] = mla::<F>(bk[1], sn[i], pb[i]);
            oc[i] = mla::<F>(ck[0], cn[i], oc[i]);
            pc[i] = mla::<F>(ck[1], sn[i], pc[i]);
        }
    }
    for i in 0..W {
        oa[i] += pa[i];
        ob[i] += pb[i];
        oc[i] += pc[i];
    }
    (oa, ob, oc)
}

/// [`col8`] for two coefficient vectors sharing the table loads (two partial sums each).
#[inline(always)]
pub fn col8x2<const F: bool>(
    tt: &[f64],
    ld: usize,
    j0: usize,
    a: &[f64],
    b: &[f64],
) -> ([f64; LANES], [f64; LANES]) {
    let (mut a0, mut a1, mut b0, mut b1) = ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let mut o = j0;
    let (mut a2, mut b2) = (a.chunks_exact(2), b.chunks_exact(2));
    for (ak, bk) in (&mut a2).zip(&mut b2) {
        let (r0, r1) = (&tt[o..o + LANES], &tt[o + ld..o + ld + LANES]);
        for i in 0..LANES {
            a0[i] = mla::<F>(r0[i], ak[0], a0[i]);
            b0[i] = mla::<F>(r0[i], bk[0], b0[i]);
            a1[i] = mla::<F>(r1[i], ak[1], a1[i]);
            b1[i] = mla::<F>(r1[i], bk[1], b1[i]);
        }
        o += 2 * ld;
    }
    if let ([ak], [bk]) = (a2.remainder(), b2.remainder()) {
        let r = &tt[o..o + LANES];
        for i in 0..LANES {
            a0[i] = mla::<F>(r[i], *ak, a0[i]);
            b0[i] = mla::<F>(r[i], *bk, b0[i]);
        }
    }
    let (mut oa, mut ob) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..LANES {
        oa[i] = a0[i] + a1[i];
        ob[i] = b0[i] + b1[i];
    }
    (oa, ob)
}

/// Projection of station loads on the harmonics: `q_r = Σ_j qr_j t_j`, `q_t = Σ_j qt_j t_j`
/// for the stations j in `js` (rows `t_j = trig[j·kp..]`, kp a multiple of [`LANES`]),
/// harmonics in lanes, the station sum in registers: chunks of 32 harmonics per pass over the
/// stations (eight independent FMA chains) while more than 48 are left, then the rest (8..48)
/// in one pass (a separate 8-wide pass would be two FMA chains, latency-bound); each lane sums
/// the stations in order (the result does not depend on the chunking). `!wide` (AVX2 and the
/// baseline; on AVX2's 16 ymm registers a 40-harmonic pass keeps its 20 sums on the stack):
/// chunks of at most 24 harmonics (12 sums). Overwrites `q_r`, `q_t` (length kp).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn project<const F: bool>(
    trig: &[f64],
    kp: usize,
    js: std::ops::Range<usize>,
    qr: &[f64],
    qt: &[f64],
    q_r: &mut [f64],
    q_t: &mut [f64],
    wide: bool,
) {
    let (qr, qt) = (&qr[js.clone()], &qt[js.clone()]);
    let j0 = js.start;
    let mut c = 0;
    // wide: 32 while more than 48 are left; AVX2 and baseline: 24 while more than 32 are left
    if wide {
        while kp - c > 6 * LANES {
            project_w::<F, { 4 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t);
            c += 4 * LANES;
        }
    } else {
        while kp - c > 4 * LANES {
            project_w::<F, { 3 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t);
            c += 3 * LANES;
        }
    }
    // the rest in one pass (5, 6 chunks: wide only), 32 as 16 + 16 when not wide
    match (kp - c) / LANES {
        6 => project_w::<F, { 6 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t),
        5 => project_w::<F, { 5 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t),
        4 if wide => project_w::<F, { 4 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t),
        4 => {
            project_w::<F, { 2 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t);
            project_w::<F, { 2 * LANES }>(trig, kp, j0, c + 2 * LANES, qr, qt, q_r, q_t);
        }
        3 => project_w::<F, { 3 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t),
        2 => project_w::<F, { 2 * LANES }>(trig, kp, j0, c, qr, qt, q_r, q_t),
        1 => project_w::<F, LANES>(trig, kp, j0, c, qr, qt, q_r, q_t),
        _ => {}
    }
}

/// [`project`] for the W harmonics c..c + W, stations j0.. (`qr`, `qt` start at j0).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn project_w<const F: bool, const W: usize>(
    trig: &[f64],
    kp: usize,
    j0: usize,
    c: usize,
    qr: &[f64],
    qt: &[f64],
    q_r: &mut [f64],
    q_t: &mut [f64],
) {
    let (mut ar, mut at) = ([0.0; W], [0.0; W]);
    let mut o = j0 * kp + c;
    for (cr, ct) in qr.iter().zip(qt) {
        let t = &trig[o..o + W];
        for i in 0..W {
            ar[i] = mla::<F>(*cr, t[i], ar[i]);
            at[i] = mla::<F>(*ct, t[i], at[i]);
        }
        o += kp;
    }
    q_r[c..c + W].copy_from_slice(&ar);
    q_t[c..c + W].copy_from_slice(&at);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_buffer_is_on_a_cache_line_and_clones_its_contents() {
        let v: Vec<f64> = (0..37).map(|i| i as f64 * 0.5 - 3.0).collect();
        let a = Aligned::from_slice(&v);
        let b = a.clone();
        for x in [&a, &b] {
            assert_eq!(x.get(), &v[..]);
            assert_eq!(x.get().as_ptr() as usize % 64, 0);
        }
        let mut z = Aligned::zeros(5);
        assert_eq!(z.get(), &[0.0; 5]);
        z.get_mut()[4] = 1.0;
        assert_eq!(z.clone().get(), &[0.0, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn trig_recurrence_matches_sin_cos() {
        // an even and an odd harmonic count (the recurrence goes two harmonics at a time)
        for nh in [256usize, 7] {
            trig_recurrence_case(nh);
        }
    }

    fn trig_recurrence_case(nh: usize) {
        let kc = 2 * nh + 1;
        // a typical window and the widest one the contact accepts (α_w < 1.5: |sin φ| ≥ 0.07)
        let h = std::f64::consts::FRAC_PI_2;
        let windows: [Vec<f64>; 2] = [
            (0..40).map(|j| -2.3 + 0.037 * j as f64).collect(),
            (0..40)
                .map(|j| -h - 1.4999 + 2.9998 * j as f64 / 39.0)
                .collect(),
        ];
        let a: Vec<f64> = (0..kc)
            .map(|k| (k as f64 * 0.7).sin() / (1.0 + k as f64))
            .collect();
        let b: Vec<f64> = (0..kc).map(|k| if k == 5 { 1.0 } else { 0.0 }).collect();
        let c: Vec<f64> = (0..kc)
            .map(|k| if k == kc - 1 { 1.0 } else { 0.0 })
            .collect();
        for (w, phi) in windows.iter().enumerate() {
            let mut worst = [0.0f64; 3];
            let (c1, s1): (Vec<f64>, Vec<f64>) = phi.iter().map(|p| (p.cos(), p.sin())).unzip();
            let pp = c1.len() + 3;
            let tr = trig_rec_rows(&c1, &s1, kc, pp);
            for j0 in [0usize, 3, 16] {
                let (ua, ub, uc) = trig_eval_w::<true, 24>(&c1, &s1, j0, &a, &b, &c);
                let (va, _, _) = trig_eval_w::<false, 24>(&c1, &s1, j0, &a, &b, &c);
                // the table form and other widths do the same arithmetic per station
                for k in 0..3 {
                    let h = trig_tab8::<true>(&tr, pp, j0 + 8 * k, &a, &b, &c);
                    let s = 8 * k..8 * k + 8;
                    assert!(h.0[..] == ua[s.clone()] && h.1[..] == ub[s.clone()]);
                    assert!(h.2[..] == uc[s]);
                }
                let h = trig_eval_wide::<true, 24>(&c1, &s1, j0, &a, &b, &c);
                assert!(h.0 == ua && h.1 == ub && h.2 == uc);
                let h = trig_eval_w::<true, 16>(&c1, &s1, j0, &a, &b, &c);
                assert!(h.0[..] == ua[..16] && h.1[..] == ub[..16] && h.2[..] == uc[..16]);
                for i in 0..24 {
                    let p = phi[j0 + i];
                    let mut e = a[0];
                    for n in 1..=nh {
                        let (s, co) = (n as f64 * p).sin_cos();
                        e += a[2 * n - 1] * co + a[2 * n] * s;
                    }
                    worst[0] = worst[0].max((ua[i] - e).abs()).max((va[i] - e).abs());
                    // single harmonics: cos 3φ and sin nh·φ
                    worst[1] = worst[1].max((ub[i] - (3.0 * p).cos()).abs());
                    worst[2] = worst[2].max((uc[i] - (nh as f64 * p).sin()).abs());
                }
            }
            // the widest window: the error of sin 256φ grows like n·ε/|sin φ| (0.07 there)
            let tol = if w == 0 { 1e-13 } else { 3e-13 };
            assert!(
                worst[0] < 1e-13 && worst[1] < 1e-14 && worst[2] < tol,
                "N = {nh}, window {w}: {worst:?}"
            );
        }
    }

    #[test]
    fn kernels_match_plain_loops() {
        let n = 40;
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let b: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let ld = 12;
        let tt: Vec<f64> = (0..ld * 9).map(|i| (i as f64 * 0.21).cos()).collect();
        for na in [8usize, 9] {
            let j0 = 3;
            let g = col8::<true>(&tt, ld, j0, &a[..na]);
            let (ga, gb) = col8x2::<false>(&tt, ld, j0, &a[..na], &b[..na]);
            for i in 0..8 {
                let e: f64 = (0..na).map(|k| tt[k * ld + j0 + i] * a[k]).sum();
                let eb: f64 = (0..na).map(|k| tt[k * ld + j0 + i] * b[k]).sum();
                assert!((g[i] - e).abs() < 1e-13 && (ga[i] - e).abs() < 1e-13);
                assert!((gb[i] - eb).abs() < 1e-13);
            }
        }
        // every chunk width of `project` (32 while > 48 are left, then 8..48; AVX2: at most 24),
        // both compilations
        for kp in [8usize, 16, 24, 32, 40, 48, 56, 72, 136] {
            let trig: Vec<f64> = (0..kp * 6).map(|i| (i as f64 * 0.17).sin()).collect();
            let (qr, qt): (Vec<f64>, Vec<f64>) =
                (0..6).map(|j| (j as f64 - 2.5, 0.3 * j as f64)).unzip();
            for js in [1..5, 0..6, 2..5, 3..4] {
                for fused in [false, true] {
                    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
                    for wide in [true, false] {
                        let (mut pr, mut pt) = (vec![9.0; kp], vec![9.0; kp]);
                        let (r, t) = (&mut pr, &mut pt);
                        if fused {
                            project::<true>(&trig, kp, js.clone(), &qr, &qt, r, t, wide);
                        } else {
                            project::<false>(&trig, kp, js.clone(), &qr, &qt, r, t, wide);
                        }
                        // the chunking does not change any lane's sum
                        if let Some((r0, t0)) = &prev {
                            assert!(*r0 == pr && *t0 == pt, "kp {kp}, {js:?}: chunkings differ");
                        }
                        for k in 0..kp {
                            let er: f64 = js.clone().map(|j| qr[j] * trig[j * kp + k]).sum();
                            let et: f64 = js.clone().map(|j| qt[j] * trig[j * kp + k]).sum();
                            assert!(
                                (pr[k] - er).abs() < 1e-13 && (pt[k] - et).abs() < 1e-13,
                                "kp {kp}, {js:?}, {fused}, k {k}"
                            );
                        }
                        prev = Some((pr, pt));
                    }
                }
            }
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
