//! `fem`: small-strain tetrahedral finite elements (TET4, TET10) with
//! frictionless contact, on faer sparse solvers.
//!
//! SI units throughout: lengths in m, forces in N, stresses and moduli in Pa.
//! The crate knows nothing of command lines, plots or the latch model.

#![warn(missing_docs)]

pub mod assembly;
pub mod bc;
pub mod contact;
pub mod element;
pub mod error;
pub mod generate;
pub mod io;
pub mod linsolve;
pub mod material;
pub mod memory;
pub mod mesh;
pub mod mixed;
pub mod post;
pub mod problem;
pub mod quadrature;
pub mod surface;
pub mod system;
pub mod vec3;

pub use error::{ContactStop, FemError, MetisFailure, Result, SymbolicFailure};
pub use material::Material;
pub use mesh::{CellKind, FaceKind, GroupDim, Mesh, PhysicalGroup};
