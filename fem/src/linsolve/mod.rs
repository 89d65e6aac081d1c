//! Linear solvers: the only module that names faer (pinned at =0.24.4,
//! whose API changes between releases).
//!
//! - [`ordering`]: METIS nested dissection of the node graph (the
//!   default), optionally with nodes ordered last, or faer's AMD.
//! - `corners`: the same on the corner graph of a quadratic mesh, each
//!   mid-edge node placed before the earlier of its corners (the default
//!   of [`crate::problem::StaticModel`]).
//! - [`cholesky`]: the sparse supernodal Cholesky, symbolic once and
//!   numeric on demand, with its memory checked before it is allocated,
//!   and the dense trailing block of the equations ordered last.
//! - `symbolic`: the supernodal structure from the node graph (faer's
//!   symbolic analysis of the nodes, expanded to the equations);
//! - `tree`: the tree-parallel numeric loop (independent subtrees
//!   concurrently; the default, faer's loop an option);
//! - `solve`: the supernodal triangular solves (several right-hand sides
//!   split between the threads; the forward and backward sweeps also
//!   apart) and the trailing block.
//! - `partial`: the pruned forward solve W = L⁻¹ P B of sparse columns
//!   ([`ForwardColumns`]), kept for the contact condensation.
//! - [`dense`]: dense LU with a condition estimate, triangular solves,
//!   Gram products and the dense-product ceiling [`gemm_rate`].

pub mod cholesky;
mod corners;
pub mod dense;
pub mod ordering;
mod partial;
mod solve;
mod symbolic;
pub(super) mod tree;

pub use cholesky::{
    AnalysisOptions, AnalysisTimings, FactorError, FactorStats, Numeric, SingleFactor,
    SparseCholesky, UpperCsc,
};
pub use dense::{gemm_rate, gram, lower_solve, singular_rcond, DenseLu};
pub use ordering::{metis_order, node_metis_perm, Ordering};
pub use partial::ForwardColumns;
pub use tree::NumericProfile;

#[cfg(test)]
mod tests;
