//! The kernel's vector operations ([`super::lane_ops::LaneOps`]) with the
//! x86 vector instructions: [`Avx512`] (the eight lanes in one register)
//! and [`Avx2`] (four at a time).
//!
//! Items: [`Avx512`], [`Avx2`].
//!
//! A value of either type exists only where the processor has the
//! instructions (`new` detects them at run time), which makes the
//! operations safe to call. Each is one correctly rounded instruction per
//! lane; `max` and `min` are the instructions themselves, whose results
//! with NaN or equal operands are what [`super::lane_ops::LaneOps`]
//! specifies. The kernel's functions that use them are compiled with the
//! features enabled (`super::lanes`), so that every operation becomes one
//! instruction.

use std::arch::x86_64::*;

use super::lane_ops::{LaneOps, L};

/// AVX-512F (with AVX2): eight lanes in one register.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx512(());

impl Avx512 {
    /// The operations, if the processor has them.
    pub(crate) fn new() -> Option<Self> {
        (std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx2"))
            .then_some(Self(()))
    }
}

/// AVX2: four lanes at a time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

impl Avx2 {
    /// The operations, if the processor has them.
    pub(crate) fn new() -> Option<Self> {
        std::is_x86_feature_detected!("avx2").then_some(Self(()))
    }
}

/// The operations of one instruction set, each an intrinsic call that is
/// safe because a value of `$t` proves the feature was detected.
macro_rules! lane_ops {
    ($t:ty, $v:ty, $k:ty, $w:literal, $load:ident, $store:ident, $set1:ident,
     $add:ident, $sub:ident, $mul:ident, $div:ident, $sqrt:ident, $max:ident, $min:ident,
     { abs($a:ident) $abs:expr; cmp::<$p:ident>($x:ident, $y:ident) $cmp:expr;
                  and($ka:ident, $kb:ident) $and:expr; or $or:expr; not($kn:ident) $not:expr;
                  sel($kk:ident, $yes:ident, $no:ident) $sel:expr; bits($kb2:ident) $bits:expr; }) => {
        impl $t {
            #[inline(always)]
            fn compare<const $p: i32>(self, $x: $v, $y: $v) -> $k {
                // SAFETY: `self` proves the feature (see the module docs).
                unsafe { $cmp }
            }
        }

        impl LaneOps for $t {
            type V = $v;
            type K = $k;
            const W: usize = $w;

            #[inline(always)]
            fn ld(self, x: &L, at: usize) -> $v {
                let x = &x[at..at + $w];
                // SAFETY: the feature (as above); `W` values at `x`.
                unsafe { $load(x.as_ptr()) }
            }
            #[inline(always)]
            fn st(self, x: &mut L, at: usize, v: $v) {
                let x = &mut x[at..at + $w];
                // SAFETY: as in `ld`.
                unsafe { $store(x.as_mut_ptr(), v) }
            }
            #[inline(always)]
            fn splat(self, a: f64) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $set1(a) }
            }
            #[inline(always)]
            fn add(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $add(a, b) }
            }
            #[inline(always)]
            fn sub(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $sub(a, b) }
            }
            #[inline(always)]
            fn mul(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $mul(a, b) }
            }
            #[inline(always)]
            fn div(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $div(a, b) }
            }
            #[inline(always)]
            fn sqrt(self, a: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $sqrt(a) }
            }
            #[inline(always)]
            fn abs(self, $a: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $abs }
            }
            #[inline(always)]
            fn max(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $max(a, b) }
            }
            #[inline(always)]
            fn min(self, a: $v, b: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $min(a, b) }
            }
            #[inline(always)]
            fn gt(self, a: $v, b: $v) -> $k {
                self.compare::<_CMP_GT_OQ>(a, b)
            }
            #[inline(always)]
            fn ge(self, a: $v, b: $v) -> $k {
                self.compare::<_CMP_GE_OQ>(a, b)
            }
            #[inline(always)]
            fn lt(self, a: $v, b: $v) -> $k {
                self.compare::<_CMP_LT_OQ>(a, b)
            }
            #[inline(always)]
            fn le(self, a: $v, b: $v) -> $k {
                self.compare::<_CMP_LE_OQ>(a, b)
            }
            #[inline(always)]
            fn eq(self, a: $v, b: $v) -> $k {
                self.compare::<_CMP_EQ_OQ>(a, b)
            }
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn and(self, $ka: $k, $kb: $k) -> $k {
                // SAFETY: the feature (as above).
                unsafe { $and }
            }
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn or(self, $ka: $k, $kb: $k) -> $k {
                // SAFETY: the feature (as above).
                unsafe { $or }
            }
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn not(self, $kn: $k) -> $k {
                // SAFETY: the feature (as above).
                unsafe { $not }
            }
            #[inline(always)]
            fn sel(self, $kk: $k, $yes: $v, $no: $v) -> $v {
                // SAFETY: the feature (as above).
                unsafe { $sel }
            }
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn bits(self, $kb2: $k) -> u32 {
                // SAFETY: the feature (as above).
                unsafe { $bits }
            }
        }
    };
}

lane_ops!(
    Avx512, __m512d, __mmask8, 8,
    _mm512_loadu_pd, _mm512_storeu_pd, _mm512_set1_pd,
    _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_div_pd, _mm512_sqrt_pd,
    _mm512_max_pd, _mm512_min_pd,
    {
        abs(a) _mm512_abs_pd(a);
        cmp::<P>(x, y) _mm512_cmp_pd_mask::<P>(x, y);
        and(a, b) a & b;
        or a | b;
        not(a) !a;
        sel(k, yes, no) _mm512_mask_blend_pd(k, no, yes);
        bits(k) k as u32;
    }
);

lane_ops!(
    Avx2, __m256d, __m256d, 4,
    _mm256_loadu_pd, _mm256_storeu_pd, _mm256_set1_pd,
    _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_div_pd, _mm256_sqrt_pd,
    _mm256_max_pd, _mm256_min_pd,
    {
        abs(a) _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
        cmp::<P>(x, y) _mm256_cmp_pd::<P>(x, y);
        and(a, b) _mm256_and_pd(a, b);
        or _mm256_or_pd(a, b);
        not(a) _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
        sel(k, yes, no) _mm256_blendv_pd(no, yes, k);
        bits(k) _mm256_movemask_pd(k) as u32;
    }
);
