//! Formulation F2 (paper eq. 6–8): the canonical formulation of Dasgupta &
//! Mruthyunjaya, nine equations in nine unknowns
//! `X₂ = (n_x, n_y, n_z, o_x, o_y, o_z, t_x, t_y, t_z)`.
//!
//! Residuals, in this order (constants derived in the canonical module):
//!
//! 1. `|n|² − 1`,
//! 2. `|o|² − 1`,
//! 3. `n·o`,
//! 4. `|t|² − l_0²`,
//! 5. `n·t − A₁t_x − A₂n_x − A`,
//! 6. `o·t − B₁t_x − B₂n_x − B₃o_x − B₄t_y − B₅n_y − B₆o_y − B`,
//! 7. to 9. `C_i · X₂ − C_i⁰` for legs 3, 4, 5 (linear).
//!
//! Requires a planar platform; a non-planar base adds `n_z`, `o_z`, `t_z`
//! terms to the linear equations.

use nalgebra::{SMatrix, SVector};

use super::canonical::{Canonical, Constants};
use super::system::System;

/// F2 for one set of lengths.
pub(crate) struct F2<'a> {
    /// Frames and length-independent constants.
    pub canon: &'a Canonical,
    /// Length-dependent constants.
    pub k: &'a Constants,
}

impl System<9> for F2<'_> {
    #[inline]
    fn residual(&self, x: &SVector<f64, 9>) -> SVector<f64, 9> {
        let r6 = self.canon.nonlinear_residual(self.k, x);
        let lin = self.canon.lin * x - self.k.rhs;
        SVector::<f64, 9>::from_fn(|i, _| if i < 6 { r6[i] } else { lin[i - 6] })
    }

    #[inline]
    fn residual_jacobian(&self, x: &SVector<f64, 9>) -> (SVector<f64, 9>, SMatrix<f64, 9, 9>) {
        let (r6, j6) = self.canon.nonlinear(self.k, x);
        let lin = self.canon.lin * x - self.k.rhs;
        let r = SVector::<f64, 9>::from_fn(|i, _| if i < 6 { r6[i] } else { lin[i - 6] });
        let j = SMatrix::<f64, 9, 9>::from_fn(|i, c| {
            if i < 6 {
                j6[(i, c)]
            } else {
                self.canon.lin[(i - 6, c)]
            }
        });
        (r, j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::test_support::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn residual_vanishes_and_jacobian_matches(design in any_design(true, false), pose in any_pose(), dx in small_offset::<9>(0.05)) {
            let canon = canonical(&design)?;
            let k = canon.constants(&squared_lengths(&design, &pose));
            let sys = F2 { canon: &canon, k: &k };
            check_at_solution(&sys, &canon.unknowns(&pose.t, &pose.r), &dx)?;
        }
    }
}
