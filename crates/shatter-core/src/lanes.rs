//! Several beams at once: a lane type for writing a beam law once, so that
//! one source serves one beam (`f64`) and four beams per SIMD register
//! ([`F64x4`], AVX2 on x86-64), bit for bit the same, and the choice of
//! kernel at run time ([`BeamKernel`]).
//!
//! Why it is exact: every lane performs the same IEEE-754 operations, in the
//! same order, as the scalar law does for one beam (additions,
//! multiplications, divisions and square roots are correctly rounded in SIMD
//! as in scalar code, and no multiply–add is fused). The laws written over
//! [`Real`] are `shatter_3d::lanes` and `shatter_2d::lanes`.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// One number per lane, with the operations the beam laws need.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane `l` is `f(l)`.
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
    /// `W` numbers per lane from `W` consecutive numbers per lane in memory:
    /// `result[c]` has `row(l)[c]` in lane `l` (a transposing load).
    fn load_rows<'a, const W: usize>(row: impl Fn(usize) -> &'a [f64; W]) -> [Self; W];
    /// The inverse: `as_row(&mut rows[l])[c] = cols[c]` in lane `l`, for the
    /// lanes whose bit is set in `lanes`; the other rows are not touched
    /// (`rows.len() >= LANES`).
    fn store_rows<R, const W: usize>(
        cols: &[Self; W],
        lanes: u32,
        rows: &mut [R],
        as_row: impl Fn(&mut R) -> &mut [f64; W],
    );
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// Bit `l` set where lane `l` of `self > other` (false for NaN).
    fn gt(self, other: Self) -> u32;
    /// Bit `l` set where lane `l` of `self <= other` (false for NaN).
    fn le(self, other: Self) -> u32;
    /// Lane-wise `if x < limit { a } else { b }` (`b` where x is NaN).
    fn select_lt(x: Self, limit: Self, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    fn load_rows<'a, const W: usize>(row: impl Fn(usize) -> &'a [f64; W]) -> [f64; W] {
        *row(0)
    }
    #[inline(always)]
    fn store_rows<R, const W: usize>(
        cols: &[f64; W],
        lanes: u32,
        rows: &mut [R],
        as_row: impl Fn(&mut R) -> &mut [f64; W],
    ) {
        if lanes & 1 != 0 {
            *as_row(&mut rows[0]) = *cols;
        }
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: f64) -> u32 {
        (self > other) as u32
    }
    #[inline(always)]
    fn le(self, other: f64) -> u32 {
        (self <= other) as u32
    }
    #[inline(always)]
    fn select_lt(x: f64, limit: f64, a: f64, b: f64) -> f64 {
        if x < limit { a } else { b }
    }
}

/// The lane mask of `flags`: bit `l` set where `flags[l]` (e.g. the intact
/// beams of a group, whose results a kernel stores).
#[inline(always)]
pub fn mask_of(flags: &[bool]) -> u32 {
    flags
        .iter()
        .enumerate()
        .fold(0, |m, (l, &on)| m | (u32::from(on) << l))
}

/// Which implementation of the beam law the load loop runs. All give the same
/// bits (the module documentation); they differ in speed only. [`BeamKernel::detect`]
/// picks the widest the CPU has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BeamKernel {
    /// One beam at a time.
    Scalar,
    /// Four beams at a time in AVX registers (x86-64 with AVX2).
    Avx2,
}

impl BeamKernel {
    /// Every kernel, narrowest first.
    pub const ALL: [BeamKernel; 2] = [BeamKernel::Scalar, BeamKernel::Avx2];

    /// The widest kernel this CPU runs.
    pub fn detect() -> BeamKernel {
        *BeamKernel::ALL
            .iter()
            .rev()
            .find(|k| k.available())
            .unwrap_or(&BeamKernel::Scalar)
    }

    /// Whether this CPU runs the kernel.
    pub fn available(self) -> bool {
        match self {
            BeamKernel::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            BeamKernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Its name in benchmarks: "scalar", "avx2".
    pub fn name(self) -> &'static str {
        match self {
            BeamKernel::Scalar => "scalar",
            BeamKernel::Avx2 => "avx2",
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::F64x4;

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The AVX2 lane type. Its methods call AVX intrinsics; they are
    //! `inline(always)` and may only run inside a function compiled with AVX2,
    //! which the callers check at run time (`is_x86_feature_detected!`) before
    //! they call such a function.
    //!
    //! (An AVX-512 type of eight lanes was tried too: on the AMD EPYC of
    //! BENCHMARKS.md it was slower than this one, 1.4× against 2.2× the scalar
    //! beam stage, and it was left out.)

    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    use super::Real;

    /// Four f64 lanes in an AVX register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m256d);

    macro_rules! binary {
        ($tr:ident, $f:ident, $op:ident) => {
            impl $tr for F64x4 {
                type Output = F64x4;
                #[inline(always)]
                fn $f(self, o: F64x4) -> F64x4 {
                    // SAFETY: only called where the CPU has AVX2 (module doc).
                    F64x4(unsafe { $op(self.0, o.0) })
                }
            }
        };
    }

    binary!(Add, add, _mm256_add_pd);
    binary!(Sub, sub, _mm256_sub_pd);
    binary!(Mul, mul, _mm256_mul_pd);
    binary!(Div, div, _mm256_div_pd);

    impl Neg for F64x4 {
        type Output = F64x4;
        /// Flips the sign bit, as scalar negation does.
        #[inline(always)]
        fn neg(self) -> F64x4 {
            // SAFETY: as for `binary!`.
            F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    /// The 4×4 transpose: lane l of `result[c]` is lane c of `a[l]`.
    #[inline(always)]
    unsafe fn transpose(a: [__m256d; 4]) -> [__m256d; 4] {
        // SAFETY (whole body): AVX, as for `binary!`.
        unsafe {
            let t0 = _mm256_unpacklo_pd(a[0], a[1]); // a0.0 a1.0 a0.2 a1.2
            let t1 = _mm256_unpackhi_pd(a[0], a[1]); // a0.1 a1.1 a0.3 a1.3
            let t2 = _mm256_unpacklo_pd(a[2], a[3]);
            let t3 = _mm256_unpackhi_pd(a[2], a[3]);
            [
                _mm256_permute2f128_pd::<0x20>(t0, t2),
                _mm256_permute2f128_pd::<0x20>(t1, t3),
                _mm256_permute2f128_pd::<0x31>(t0, t2),
                _mm256_permute2f128_pd::<0x31>(t1, t3),
            ]
        }
    }

    impl Real for F64x4 {
        const LANES: usize = 4;
        #[inline(always)]
        fn splat(v: f64) -> F64x4 {
            // SAFETY: as for `binary!`.
            F64x4(unsafe { _mm256_set1_pd(v) })
        }
        #[inline(always)]
        fn from_fn(f: impl Fn(usize) -> f64) -> F64x4 {
            // SAFETY: as for `binary!`.
            F64x4(unsafe { _mm256_set_pd(f(3), f(2), f(1), f(0)) })
        }
        #[inline(always)]
        fn load_rows<'a, const W: usize>(row: impl Fn(usize) -> &'a [f64; W]) -> [F64x4; W] {
            let rows = [row(0), row(1), row(2), row(3)];
            let mut cols = [F64x4::splat(0.0); W];
            let mut c = 0;
            // SAFETY: every load reads within its row (c + 4 <= W, c + 2 <= W,
            // or masked to the row's last 3); AVX as for `binary!`.
            unsafe {
                while c + 4 <= W {
                    let t = transpose(rows.map(|r| _mm256_loadu_pd(r.as_ptr().add(c))));
                    for (d, v) in t.into_iter().enumerate() {
                        cols[c + d] = F64x4(v);
                    }
                    c += 4;
                }
                match W - c {
                    3 => {
                        let mask = _mm256_setr_epi64x(-1, -1, -1, 0);
                        let t =
                            transpose(rows.map(|r| _mm256_maskload_pd(r.as_ptr().add(c), mask)));
                        for (d, v) in t.into_iter().take(3).enumerate() {
                            cols[c + d] = F64x4(v);
                        }
                    }
                    2 => {
                        let pair = |r: &[f64; W]| _mm_loadu_pd(r.as_ptr().add(c));
                        // lanes (0, 2) and (1, 3) side by side, then interleaved.
                        let a = _mm256_set_m128d(pair(rows[2]), pair(rows[0]));
                        let b = _mm256_set_m128d(pair(rows[3]), pair(rows[1]));
                        cols[c] = F64x4(_mm256_unpacklo_pd(a, b));
                        cols[c + 1] = F64x4(_mm256_unpackhi_pd(a, b));
                    }
                    1 => cols[c] = F64x4::from_fn(|l| rows[l][c]),
                    _ => {}
                }
            }
            cols
        }
        #[inline(always)]
        fn store_rows<R, const W: usize>(
            cols: &[F64x4; W],
            lanes: u32,
            rows: &mut [R],
            as_row: impl Fn(&mut R) -> &mut [f64; W],
        ) {
            let rows = &mut rows[..4];
            let mut c = 0;
            // SAFETY: every store writes within its row (c + 4 <= W); AVX as
            // for `binary!`.
            unsafe {
                let mut blocks = [[_mm256_setzero_pd(); 4]; 3];
                while c + 4 <= W {
                    blocks[c / 4] =
                        transpose([cols[c].0, cols[c + 1].0, cols[c + 2].0, cols[c + 3].0]);
                    c += 4;
                }
                let mut tail = [[0.0; 4]; 3];
                for (d, t) in tail.iter_mut().enumerate().take(W - c) {
                    _mm256_storeu_pd(t.as_mut_ptr(), cols[c + d].0);
                }
                for l in 0..4 {
                    if lanes & (1 << l) == 0 {
                        continue;
                    }
                    let r = as_row(&mut rows[l]);
                    for (b, block) in blocks.iter().enumerate().take(c / 4) {
                        _mm256_storeu_pd(r.as_mut_ptr().add(4 * b), block[l]);
                    }
                    for (d, t) in tail.iter().enumerate().take(W - c) {
                        r[c + d] = t[l];
                    }
                }
            }
        }
        #[inline(always)]
        fn sqrt(self) -> F64x4 {
            // SAFETY: as for `binary!`.
            F64x4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> F64x4 {
            // SAFETY: as for `binary!`.
            F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn gt(self, o: F64x4) -> u32 {
            // SAFETY: as for `binary!`.
            unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) as u32 }
        }
        #[inline(always)]
        fn le(self, o: F64x4) -> u32 {
            // SAFETY: as for `binary!`.
            unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0)) as u32 }
        }
        #[inline(always)]
        fn select_lt(x: F64x4, limit: F64x4, a: F64x4, b: F64x4) -> F64x4 {
            // SAFETY: as for `binary!`.
            unsafe {
                let mask = _mm256_cmp_pd::<_CMP_LT_OQ>(x.0, limit.0);
                F64x4(_mm256_blendv_pd(b.0, a.0, mask))
            }
        }
    }
}
