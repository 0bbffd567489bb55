//! The loops of [`super::lanes`]'s kernel that the compiler does not keep
//! along the lanes on its own (it vectorises them across the six rows,
//! with gathers, or splits the lanes into pairs), written with the x86
//! vector instructions: the pose error's vertices and the compliance.
//!
//! Items: [`pose_error_avx512`], [`pose_error_avx2`],
//! [`compliance_avx512`], [`compliance_avx2`].
//!
//! Each function does the operations of the portable loops in
//! [`super::lanes`] in the same order, one correctly rounded addition,
//! subtraction, multiplication or division at a time (no fused
//! multiply–adds), so the values are the same bit for bit; the kernel's
//! bit-for-bit test runs every instruction set the processor has.
//!
//! The AVX-512 forms take the eight lanes in one register, the AVX2 forms
//! in two halves of four.

/// One value per lane (as in [`super::lanes`]).
type L = [f64; 8];

/// A 6×6 matrix per lane, `m[row][col][lane]`.
type M6 = [[L; 6]; 6];

/// The vector operations of one instruction set; `W` lanes per register.
macro_rules! vector_ops {
    ($name:ident, $feature:literal, $v:ty, $w:literal,
     $load:ident, $store:ident, $set1:ident, $zero:ident,
     $add:ident, $sub:ident, $mul:ident, $div:ident, $max:ident) => {
        mod $name {
            use std::arch::x86_64::*;

            pub(super) type V = $v;
            pub(super) const W: usize = $w;

            /// Lanes `at..at + W` of `x`.
            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn ld(x: &super::L, at: usize) -> V {
                debug_assert!(at + W <= x.len());
                // SAFETY: `at + W` lanes are in `x`.
                unsafe { $load(x.as_ptr().add(at)) }
            }

            /// Stores `v` in lanes `at..at + W` of `x`.
            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn st(x: &mut super::L, at: usize, v: V) {
                debug_assert!(at + W <= x.len());
                // SAFETY: as in `ld`.
                unsafe { $store(x.as_mut_ptr().add(at), v) }
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn splat(a: f64) -> V {
                $set1(a)
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn zero() -> V {
                $zero()
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn add(a: V, b: V) -> V {
                $add(a, b)
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn sub(a: V, b: V) -> V {
                $sub(a, b)
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn mul(a: V, b: V) -> V {
                $mul(a, b)
            }

            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn div(a: V, b: V) -> V {
                $div(a, b)
            }

            /// `b.max(a)` as `f64::max` gives it where `b` is never NaN
            /// and the two are never zeros of opposite signs: the
            /// instruction returns its second operand when the first is
            /// NaN or the two are equal.
            #[inline]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn max_into(a: V, b: V) -> V {
                $max(a, b)
            }
        }
    };
}

vector_ops!(
    v512,
    "avx512f",
    __m512d,
    8,
    _mm512_loadu_pd,
    _mm512_storeu_pd,
    _mm512_set1_pd,
    _mm512_setzero_pd,
    _mm512_add_pd,
    _mm512_sub_pd,
    _mm512_mul_pd,
    _mm512_div_pd,
    _mm512_max_pd
);
vector_ops!(
    v256,
    "avx2",
    __m256d,
    4,
    _mm256_loadu_pd,
    _mm256_storeu_pd,
    _mm256_set1_pd,
    _mm256_setzero_pd,
    _mm256_add_pd,
    _mm256_sub_pd,
    _mm256_mul_pd,
    _mm256_div_pd,
    _mm256_max_pd
);

/// The body of the pose-error functions over one instruction set's
/// operations: the columns `g_j c_j r`, their sum, and the walk over the
/// 32 vertices in Gray-code order (`super::lanes::pose_error_sizes`).
macro_rules! pose_error_body {
    ($m:ident, $g:expr, $c:expr, $r:expr) => {{
        use super::lanes::gray_step;
        use $m::*;
        let (g, c, r): (&M6, &[L; 6], f64) = ($g, $c, $r);
        let mut out = ([0.0; 8], [0.0; 8]);
        for at in (0..8).step_by(W) {
            let rr = splat(r);
            let mut cols = [[zero(); 6]; 6];
            for (jc, col) in cols.iter_mut().enumerate() {
                let s = mul(ld(&c[jc], at), rr);
                for (row, x) in col.iter_mut().enumerate() {
                    *x = mul(ld(&g[row][jc], at), s);
                }
            }
            let mut v = [zero(); 6];
            for (row, x) in v.iter_mut().enumerate() {
                let mut s = zero();
                for col in &cols {
                    s = add(s, col[row]);
                }
                *x = s;
            }
            let sq = |a: V, b: V, c: V| add(add(mul(a, a), mul(b, b)), mul(c, c));
            let (mut t2, mut r2) = (zero(), zero());
            for k in 0..32u32 {
                if k > 0 {
                    let (jc, f) = gray_step(k);
                    let f = splat(f);
                    for (x, col) in v.iter_mut().zip(&cols[jc]) {
                        *x = sub(*x, mul(*col, f));
                    }
                }
                // Sums of squares: never −0; NaN keeps the worst so far.
                t2 = max_into(sq(v[0], v[1], v[2]), t2);
                r2 = max_into(sq(v[3], v[4], v[5]), r2);
            }
            st(&mut out.0, at, t2);
            st(&mut out.1, at, r2);
        }
        out
    }};
}

/// The body of the compliance functions: `C = (G diag(1/k)) Gᵀ`, each
/// entry summed over i in order from 0, the lower triangle mirrored
/// (`super::lanes::compliance`).
macro_rules! compliance_body {
    ($m:ident, $g:expr, $k:expr) => {{
        use $m::*;
        let (g, k): (&M6, &[L; 6]) = ($g, $k);
        let mut c: M6 = [[[0.0; 8]; 6]; 6];
        for at in (0..8).step_by(W) {
            let mut gk = [[zero(); 6]; 6];
            let mut gv = [[zero(); 6]; 6];
            for r in 0..6 {
                for i in 0..6 {
                    gv[r][i] = ld(&g[r][i], at);
                    gk[r][i] = div(gv[r][i], ld(&k[i], at));
                }
            }
            for a in 0..6 {
                for b in a..6 {
                    let mut s = zero();
                    for i in 0..6 {
                        s = add(s, mul(gk[a][i], gv[b][i]));
                    }
                    st(&mut c[a][b], at, s);
                    if b != a {
                        st(&mut c[b][a], at, s);
                    }
                }
            }
        }
        c
    }};
}

/// The pose error's largest squared translational and rotational sizes
/// per lane, AVX-512.
///
/// # Safety
/// The processor must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn pose_error_avx512(g: &M6, c: &[L; 6], r: f64) -> (L, L) {
    // SAFETY: the caller guarantees the feature.
    unsafe { pose_error_body!(v512, g, c, r) }
}

/// [`pose_error_avx512`] with AVX2.
///
/// # Safety
/// The processor must have AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn pose_error_avx2(g: &M6, c: &[L; 6], r: f64) -> (L, L) {
    // SAFETY: as above.
    unsafe { pose_error_body!(v256, g, c, r) }
}

/// The compliance per lane, AVX-512.
///
/// # Safety
/// The processor must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn compliance_avx512(g: &M6, k: &[L; 6]) -> M6 {
    // SAFETY: as above.
    unsafe { compliance_body!(v512, g, k) }
}

/// [`compliance_avx512`] with AVX2.
///
/// # Safety
/// The processor must have AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn compliance_avx2(g: &M6, k: &[L; 6]) -> M6 {
    // SAFETY: as above.
    unsafe { compliance_body!(v256, g, k) }
}
