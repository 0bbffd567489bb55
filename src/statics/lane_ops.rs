//! The vector operations the eight-pose kernel of [`super::lanes`] is
//! written with, once, over one trait ([`LaneOps`]) with an implementation
//! per instruction set: [`Portable`] here (two lanes at a time in plain
//! arrays, which the compiler maps to whatever vector unit the target has),
//! AVX-512 and AVX2 in `super::lanes_x86`, and one lane at a time
//! (`super::bounds::Scalar`, for the one-pose path's bounds).
//!
//! Items: [`LaneOps`], [`Portable`].
//!
//! **The same bits everywhere.** Every operation is one correctly rounded
//! IEEE operation per lane (no fused multiply–adds), and the two whose
//! result depends on the instruction set elsewhere are pinned down here:
//! `max(a, b)` is `if a > b { a } else { b }` and `min(a, b)` is
//! `if a < b { a } else { b }`, which is what the x86 `max` and `min`
//! instructions do (the second operand where either is NaN or the two are
//! equal). Comparisons are ordered: false where either value is NaN. So
//! the kernel gives the same values, bit for bit, with every
//! implementation (a test runs them all on the same batches).

/// One value per lane of a batch (see [`super::lanes`]).
pub(crate) type L = [f64; super::lanes::LANES];

/// The operations of one instruction set on `W` lanes at a time.
///
/// A value of the implementing type is the proof that the processor has
/// its instructions (the x86 forms are built only after detection), so
/// the operations are safe to call.
pub(crate) trait LaneOps: Copy {
    /// `W` values.
    type V: Copy;
    /// `W` truth values.
    type K: Copy;
    /// Lanes per value.
    const W: usize;

    /// Lanes `at..at + W` of `x` (`at + W ≤ 8`).
    fn ld(self, x: &L, at: usize) -> Self::V;
    /// Stores `v` into lanes `at..at + W` of `x`.
    fn st(self, x: &mut L, at: usize, v: Self::V);
    fn splat(self, a: f64) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    fn sqrt(self, a: Self::V) -> Self::V;
    fn abs(self, a: Self::V) -> Self::V;
    /// `if a > b { a } else { b }`: `b.max(a)` where `b` is never NaN.
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `if a < b { a } else { b }`: `b.min(a)` where `b` is never NaN.
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    fn gt(self, a: Self::V, b: Self::V) -> Self::K;
    fn ge(self, a: Self::V, b: Self::V) -> Self::K;
    fn lt(self, a: Self::V, b: Self::V) -> Self::K;
    fn le(self, a: Self::V, b: Self::V) -> Self::K;
    fn eq(self, a: Self::V, b: Self::V) -> Self::K;
    fn and(self, a: Self::K, b: Self::K) -> Self::K;
    fn or(self, a: Self::K, b: Self::K) -> Self::K;
    fn not(self, a: Self::K) -> Self::K;
    /// `yes` where `k`, else `no`.
    fn sel(self, k: Self::K, yes: Self::V, no: Self::V) -> Self::V;
    /// Lane `i` of `k` as bit `i`.
    fn bits(self, k: Self::K) -> u32;
}

/// Two lanes at a time in plain arrays: any processor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

/// `f(i)` for both lanes of a [`Portable`] value.
#[inline(always)]
fn two<T: Copy>(f: impl Fn(usize) -> T) -> [T; 2] {
    [f(0), f(1)]
}

impl LaneOps for Portable {
    type V = [f64; 2];
    type K = [bool; 2];
    const W: usize = 2;

    #[inline(always)]
    fn ld(self, x: &L, at: usize) -> [f64; 2] {
        [x[at], x[at + 1]]
    }
    #[inline(always)]
    fn st(self, x: &mut L, at: usize, v: [f64; 2]) {
        x[at] = v[0];
        x[at + 1] = v[1];
    }
    #[inline(always)]
    fn splat(self, a: f64) -> [f64; 2] {
        [a; 2]
    }
    #[inline(always)]
    fn add(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| a[i] + b[i])
    }
    #[inline(always)]
    fn sub(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| a[i] - b[i])
    }
    #[inline(always)]
    fn mul(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| a[i] * b[i])
    }
    #[inline(always)]
    fn div(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| a[i] / b[i])
    }
    #[inline(always)]
    fn sqrt(self, a: [f64; 2]) -> [f64; 2] {
        two(|i| a[i].sqrt())
    }
    #[inline(always)]
    fn abs(self, a: [f64; 2]) -> [f64; 2] {
        two(|i| a[i].abs())
    }
    #[inline(always)]
    fn max(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| if a[i] > b[i] { a[i] } else { b[i] })
    }
    #[inline(always)]
    fn min(self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        two(|i| if a[i] < b[i] { a[i] } else { b[i] })
    }
    #[inline(always)]
    fn gt(self, a: [f64; 2], b: [f64; 2]) -> [bool; 2] {
        two(|i| a[i] > b[i])
    }
    #[inline(always)]
    fn ge(self, a: [f64; 2], b: [f64; 2]) -> [bool; 2] {
        two(|i| a[i] >= b[i])
    }
    #[inline(always)]
    fn lt(self, a: [f64; 2], b: [f64; 2]) -> [bool; 2] {
        two(|i| a[i] < b[i])
    }
    #[inline(always)]
    fn le(self, a: [f64; 2], b: [f64; 2]) -> [bool; 2] {
        two(|i| a[i] <= b[i])
    }
    #[inline(always)]
    fn eq(self, a: [f64; 2], b: [f64; 2]) -> [bool; 2] {
        two(|i| a[i] == b[i])
    }
    #[inline(always)]
    fn and(self, a: [bool; 2], b: [bool; 2]) -> [bool; 2] {
        two(|i| a[i] & b[i])
    }
    #[inline(always)]
    fn or(self, a: [bool; 2], b: [bool; 2]) -> [bool; 2] {
        two(|i| a[i] | b[i])
    }
    #[inline(always)]
    fn not(self, a: [bool; 2]) -> [bool; 2] {
        two(|i| !a[i])
    }
    #[inline(always)]
    fn sel(self, k: [bool; 2], yes: [f64; 2], no: [f64; 2]) -> [f64; 2] {
        two(|i| if k[i] { yes[i] } else { no[i] })
    }
    #[inline(always)]
    fn bits(self, k: [bool; 2]) -> u32 {
        k[0] as u32 | (k[1] as u32) << 1
    }
}
