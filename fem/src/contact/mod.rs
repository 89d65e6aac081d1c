//! Frictionless small-strain contact: weighted-gap (mortar) constraints on
//! slave surfaces against a master surface or a rigid plane, enforced by
//! penalty, augmented Lagrangian or exactly, with an active-set iteration
//! on the condensed contact system, at the price of one factorisation.
//!
//! The data flow reads one way:
//! - [`projection`]: closest-point projection onto curved faces, face search.
//! - [`segment`]: segment-based integration: the overlap of a slave face
//!   with the master faces, clipped and triangulated (Puso and Laursen,
//!   CMAME 193 (2004) 601; Popp, Gee and Wall, IJNME 79 (2009) 1354).
//! - [`mortar`]: the constraint rows G_j, weighted gaps, areas (the
//!   weighted gap and the P2/P1 mortar pairing: Wohlmuth, SIAM J. Numer.
//!   Anal. 38 (2000) 989 and Acta Numerica 20 (2011) 569; Popp, Gee and
//!   Wall 2009).
//! - [`enforcement`]: penalty, augmented Lagrangian or exact, the candidate
//!   rows, the named tolerances.
//! - [`condensed`]: the condensed system S = G K̂⁻¹ Gᵀ from the factor's
//!   trailing block, and full-solve columns for the other rows.
//! - [`active_set`]: the primal-dual active-set iteration (Hintermüller,
//!   Ito and Kunisch, SIAM J. Optim. 13 (2002) 865) with its log.
//! - [`solver`]: the model (K̂ regularised on the rows where the bodies
//!   touch first, the springs subtracted exactly), a load's solve and its
//!   recovery.
//! - [`post`]: the contact half-width, the bodies on either side, the force
//!   balance.

pub mod active_set;
pub mod condensed;
pub mod enforcement;
pub mod mortar;
pub mod post;
pub mod projection;
pub mod segment;
pub mod solver;

pub use active_set::IterationRecord;
pub use enforcement::{Candidates, Condensation, ContactOptions, Enforcement};
pub use mortar::{ConstraintRow, ContactPair, Master, MortarOperator};
pub use post::{body_partition, force_balance, half_width, BodyPartition};
pub use solver::{BuildTimings, ContactReport, ContactSolver};
