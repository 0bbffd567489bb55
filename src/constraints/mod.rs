//! The workspace constraints of paper §6: actuator limits (strut length or
//! guideway parameter), spherical-joint cones, strut–strut distance, the
//! base plane (platform joints above it) and, for model 2, strut–guideway
//! clearance.

pub mod distance;

/// The constraint that failed first at a grid point (checked in this order
/// for each tool direction: actuator, joint cone, strut collision, base
/// collision).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Failure {
    /// Every constraint held for every tool direction up to ϑmax.
    None = 0,
    /// Model 1: a strut length outside [lmin, lmax].
    StrutLength = 1,
    /// Model 2: no real root of the guideway quadratic, or the chosen root
    /// outside [0, 1].
    Guideway = 2,
    /// A spherical joint (base or platform) beyond its cone half-angle ψ.
    JointCone = 3,
    /// Two struts closer than the strut diameter.
    StrutCollision = 4,
    /// A platform joint below the base plane plus half the strut diameter
    /// (both models: the platform cannot pass through its base), or, model
    /// 2, a strut too close to another guideway.
    BaseCollision = 5,
    /// The Jacobian condition number at the vertical tool direction exceeds
    /// the `max_condition` setting (too near a singularity).
    Singularity = 6,
}

impl Failure {
    /// All values, in code order.
    pub const ALL: [Failure; 7] = [
        Failure::None,
        Failure::StrutLength,
        Failure::Guideway,
        Failure::JointCone,
        Failure::StrutCollision,
        Failure::BaseCollision,
        Failure::Singularity,
    ];

    /// Name used in tables and pictures.
    pub fn name(self) -> &'static str {
        match self {
            Failure::None => "none",
            Failure::StrutLength => "strut_length",
            Failure::Guideway => "guideway",
            Failure::JointCone => "joint_cone",
            Failure::StrutCollision => "strut_collision",
            Failure::BaseCollision => "base_collision",
            Failure::Singularity => "singularity",
        }
    }

    /// From the `u8` code.
    pub(crate) fn from_code(c: u8) -> Failure {
        Failure::ALL
            .get(c as usize)
            .copied()
            .unwrap_or(Failure::None)
    }
}
