//! # stewart
//!
//! Batch design exploration for Stewart–Gough parallel mechanisms
//! (hexapods), after D. Jakobovic and L. Jelenkovic, "The forward and inverse
//! kinematics problems for Stewart parallel mechanisms".
//!
//! * [`geometry`]: design parameters → joint coordinates for both of the
//!   paper's models (the 6-6 Stewart platform and the fixed-strut hexapod on
//!   guideways);
//! * [`pose`]: poses, roll–pitch–yaw angles and rotation vectors;
//! * [`ik`](mod@ik): inverse kinematics (paper §5, eq. 16–18);
//! * [`fk`]: forward kinematics: the paper's formulations F1, F2, F3, F5 and
//!   its six algorithms (§2–4);
//! * [`fk_all`]: every assembly mode by polynomial homotopy (Study
//!   parameters, 40 solutions for a general 6-6 platform);
//! * [`track`]: real-time FK tracking of trajectories A and B (§4, eq.
//!   11, 12, 15);
//! * [`constraints`] and [`workspace`]: the workspace evaluator (§6);
//! * [`conditioning`]: the condition number of the strut lines at a pose;
//! * [`study`]: the YAML schema of design and study files; its optimisation
//!   kind searches with CMA-ES and NSGA-II on the unit box (ask/tell,
//!   seeded: the crate-internal `optimize` module);
//! * [`rng`]: the seeded random generator (SplitMix64) and derived seeds;
//! * [`batch`]: inverse kinematics of many poses with every constraint, and
//!   the forward-kinematics replay of a length log ([`io`] reads and writes
//!   their data files).
//!
//! The math modules do no I/O; reading and writing files is the binary's and
//! [`output`]'s business.
#![warn(missing_docs)]
// Joint arrays are indexed in parallel (base[i], platform[i], axes[i]): index loops read best.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod conditioning;
pub mod constraints;
pub mod error;
pub mod fk;
pub mod fk_all;
pub mod geometry;
pub mod ik;
pub mod io;
pub mod numbers;
pub(crate) mod optimize;
pub mod output;
pub mod pose;
pub mod report;
pub mod rng;
pub mod statics;
pub mod study;
pub mod table;
pub mod tasks;
pub mod track;
pub mod workspace;

// The chosen surface: what a user of the library needs, at the crate root.
pub use error::{Error, Result};
pub use fk::{FkResult, FkSettings, FkStatus, Formulation, Method as FkMethod, Prepared};
pub use fk_all::{solve_all, AllSolutions, HomotopyOptions, PreparedDesign};
pub use geometry::{
    Design, GuidewayDesign, GuidewayParams, JointAxis, StewartDesign, StewartParams,
};
pub use ik::{ik, IkResult};
pub use pose::{Pose, PoseDeg};
pub use study::runner::{
    merge, run_study, KindEvaluation, KindReport, MergeReport, NoProgress, Progress, RunOptions,
    RunReport, Shard,
};
pub use study::{DesignFile, DesignSpec, Study};
pub use workspace::{evaluate, Evaluator, WorkspaceSettings, WorkspaceSummary};
