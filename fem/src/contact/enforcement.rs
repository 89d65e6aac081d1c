//! How contact is enforced, the iteration limits, and the named
//! tolerances of the contact solver (each with its reason).

use crate::error::{FemError, Result};

/// How contact is enforced.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Enforcement {
    /// Penalty with ε = factor·E/h (factor 1 ≈ ANSYS FKN = 1).
    Penalty {
        /// Penalty factor (dimensionless, > 0).
        factor: f64,
    },
    /// Augmented Lagrangian: penalty updates until the penetration is below
    /// `ftoln`·h (like ANSYS FTOLN).
    Augmented {
        /// Penalty factor (dimensionless, > 0).
        factor: f64,
        /// Penetration tolerance as a fraction of the element depth.
        ftoln: f64,
    },
    /// Exact enforcement (Lagrange multipliers, condensed).
    Exact,
}

impl Enforcement {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, v: f64, exp: &str| {
            Err(FemError::InvalidParameter {
                name: name.into(),
                value: v.to_string(),
                expected: exp.into(),
            })
        };
        match *self {
            Enforcement::Penalty { factor } | Enforcement::Augmented { factor, .. }
                if !(factor.is_finite() && factor > 0.0) =>
            {
                bad("penalty_factor", factor, "a finite factor > 0 (times E/h)")
            }
            Enforcement::Augmented { ftoln, .. } if !(ftoln.is_finite() && ftoln > 0.0) => bad(
                "penetration_tolerance",
                ftoln,
                "a finite fraction > 0 of the element depth",
            ),
            _ => Ok(()),
        }
    }

    /// The penalty factor of the penalty and augmented methods.
    pub fn penalty_factor(&self) -> Option<f64> {
        match *self {
            Enforcement::Penalty { factor } | Enforcement::Augmented { factor, .. } => Some(factor),
            Enforcement::Exact => None,
        }
    }
}

/// Iteration limits and the candidate rows.
#[derive(Copy, Clone, Debug)]
pub struct ContactOptions {
    /// Maximum active-set (and augmentation) iterations per load.
    pub max_iterations: usize,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions {
            max_iterations: 200,
        }
    }
}

/// Which rows the factorisation prepares for (the *candidates*), and how
/// the condensed system S = G K̂⁻¹ Gᵀ on them is formed once from the
/// factor ([`Condensation`]: a pruned forward solve, or dense algebra on
/// the trailing block), with no solve of the full system per row. Other rows stay exact: a row outside the candidates
/// that the solution would violate is added with its column K̂⁻¹Gᵀ
/// solved in full (slower, still exact).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Candidates {
    /// Rows whose initial nodal gap is within this distance (m) of the
    /// smallest initial gap are candidates (None: every row). A row can
    /// only close if its gap is below the approach of the two bodies, so
    /// a bound of the largest approach expected suffices.
    pub gap_m: Option<f64>,
    /// At most this many DOFs under the candidate rows (with
    /// [`Condensation::TrailingBlock`] the dense trailing factor costs
    /// m³/3 flops and 8m² bytes; with the forward solve, W takes 8 bytes
    /// per row of the visited supernodes and per candidate row, e.g. 0.12
    /// GB on the default scene, kept with the model for the one-solve
    /// loads); beyond it, the rows of smallest gap are taken.
    pub max_dofs: usize,
    /// How S on the candidates is formed.
    pub condensation: Condensation,
}

impl Default for Candidates {
    fn default() -> Self {
        Candidates {
            gap_m: None,
            max_dofs: DEFAULT_MAX_TRAILING_DOFS,
            condensation: Condensation::default(),
        }
    }
}

/// How the condensed system on the candidate rows is formed from the
/// one factorisation.
///
/// Measured by `latchfem bench --contact-pairs` on the default scene
/// (212,625 free DOFs, 285 candidate rows on 6,746 DOFs): ordering the
/// candidates last made the factorisation 1.7x slower than the plain
/// METIS ordering (each separator's front carries the candidate DOFs of
/// its subdomain), so the forward solve is the default.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Condensation {
    /// The plain METIS ordering; S = Wᵀ W with W = L⁻¹ P Gᵀ from one
    /// forward solve pruned to the elimination-tree paths of the
    /// candidates' DOFs (`SparseCholesky::forward_columns`), W kept so
    /// that each load costs one solve.
    #[default]
    ForwardSolve,
    /// The candidates' DOFs ordered last; S from the factor's trailing
    /// block L₂₂ (the Cholesky factor of the Schur complement on them):
    /// W = L₂₂⁻¹ G_cᵀ, a dense triangular solve, and S = Wᵀ W.
    TrailingBlock,
}

/// Default cap of the trailing block: 12,000 DOFs is 1.2 GB of dense
/// factor and about 6e11 flops (several seconds), above the few thousand
/// that the contact strips of the studies need.
pub const DEFAULT_MAX_TRAILING_DOFS: usize = 12_000;

/// Rows whose initial nodal gap is within this fraction of their element
/// depth of the smallest initial gap form C0, the rows regularised by
/// springs (they are where the bodies touch first; the springs are
/// subtracted exactly). The fraction is far above the round-off of the
/// gaps of a touching pair (1e-15 of the radius) and far below any mesh
/// size, so C0 is the set of rows at the contact line.
pub const REGULARISATION_GAP: f64 = 1e-6;

/// Exact enforcement: an inactive row becomes active when its mean gap is
/// below −this × its element depth: a penetration of 1e-12 depth is
/// round-off of the condensed solve (gaps of 1e-9 m in the study are
/// computed to about 1e-22 m), not a violated constraint.
pub const ACTIVATION_PENETRATION: f64 = 1e-12;

/// The refinement of the condensed unknowns stops when a correction is
/// below this fraction of their largest magnitude: the round-off of the
/// recovery solve itself, whose relative residual is measured at 1e-13 to
/// 1e-11 (1.1e-11 on the default scene; a solve is accepted unrefined up
/// to `system::REFINE_ABOVE`, 1e-10), and of a dense
/// LU solve of these systems (condition numbers up to about 1e4). On the
/// default scene the first correction is 3.2e-12 of z: skipping it (the
/// bound was 1e-12) saves one solve of the full system and changes the
/// deflection by 3e-16 and the force balance not at all (measured).
pub const CORRECTION_ROUNDOFF: f64 = 1e-11;

/// Refinement steps of the condensed unknowns at most (each costs one
/// linear solve): two are enough when the first only corrects round-off.
pub const MAX_CORRECTIONS: usize = 2;

/// A load vector is the last one scaled when ‖b − α b_last‖ ≤ this × ‖b‖:
/// scaling by α rounds each entry to 1e-16, so 1e-14 accepts scaled loads
/// and rejects any load that differs in shape.
pub const PARALLEL_LOAD: f64 = 1e-14;
