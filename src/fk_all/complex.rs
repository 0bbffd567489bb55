//! Leaf types of the homotopy: the complex scalar, the points of the
//! affine chart in `ℂ⁸` and the 8×8 complex matrices (Jacobians and
//! quadric matrices).
//!
//! Items: [`C`], [`NV`], [`Vec8`], [`Mat8`], [`random_patch`].
//!
//! Imports nothing else from `fk_all`: every other module of the homotopy
//! builds on these.

use nalgebra::{Complex, SMatrix, SVector};

use crate::rng::SplitMix64;

/// Complex scalar used throughout.
pub(crate) type C = Complex<f64>;
/// Number of unknowns (`x0..x3, y0..y3`).
pub(crate) const NV: usize = 8;
/// A point of the chart.
pub(crate) type Vec8 = SVector<C, NV>;
/// Jacobians and quadric matrices.
pub(crate) type Mat8 = SMatrix<C, NV, NV>;

/// A random complex vector of the chart (independent components of
/// [`SplitMix64::complex`]): patch vectors, test points.
pub(crate) fn random_patch(rng: &mut SplitMix64) -> Vec8 {
    Vec8::from_fn(|_, _| rng.complex())
}
