//! A linear-elastic model from mesh to factor ([`StaticModel`]: checked,
//! assembled, analysed and factorised once, with the timings of each
//! phase), shared by the static solve ([`solve_static`]) and the contact
//! solver, which adds couplings to the pattern, orders its contact nodes
//! last and adds terms to the values before the factorisation.

use std::time::Instant;

use crate::assembly::{Assembler, BlockMatrix};
use crate::bc::{check_rigid_modes, Constraints, Support};
use crate::element::check_cells;
use crate::error::{FemError, Result};
use crate::linsolve::{AnalysisOptions, FactorStats, Ordering};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::system::{Precision, ReducedSystem, Solution};

/// Wall-clock times of the phases of a solve, s.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// Element checks, pattern and stiffness assembly, s.
    pub assembly: f64,
    /// Reduced pattern and symbolic analysis (ordering), s. The stiffness
    /// values are assembled while the analysis runs (it needs only the
    /// pattern; METIS runs on one thread): this is the wall time that the
    /// two together took beyond `assembly`, so that the phases add up to
    /// the wall time.
    pub analysis: f64,
    /// Numeric factorisation, s.
    pub factorisation: f64,
    /// Triangular solves, refinement and reactions, s.
    pub solve: f64,
}

/// What a [`StaticModel`] adds to plain elasticity.
#[derive(Clone, Debug, Default)]
pub struct ModelSetup {
    /// The ordering, and nodes whose equations are ordered last.
    pub analysis: AnalysisOptions,
    /// Node sets whose DOFs are coupled in the pattern beyond the cells
    /// (e.g. the nodes of a contact row whose springs enter the matrix).
    pub couplings: Vec<Vec<usize>>,
    /// Supports besides the Dirichlet conditions for the rigid-mode check
    /// (e.g. the rows where bodies touch).
    pub supports: Vec<Support>,
    /// Precision of the factorisation.
    pub precision: Precision,
}

/// The stiffness of a mesh under its Dirichlet conditions, factorised.
pub struct StaticModel {
    /// The assembler (block pattern).
    pub asm: Assembler,
    /// The full stiffness K (all DOFs), Pa·m.
    pub k: BlockMatrix,
    /// The Dirichlet conditions.
    pub constraints: Constraints,
    /// The reduced (free-DOF) system and its factor.
    pub sys: ReducedSystem,
    /// Times of the assembly, analysis and factorisation, s (solve 0).
    pub timings: Timings,
}

impl std::fmt::Debug for StaticModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StaticModel")
            .field("sys", &self.sys)
            .field("timings", &self.timings)
            .finish()
    }
}

impl StaticModel {
    /// Checks every element (inverted, degenerate) and that the
    /// constraints (with `setup.supports`) remove all rigid-body modes,
    /// assembles K, analyses the reduced pattern, lets `modify` change
    /// the reduced values (in the layout of [`ReducedSystem::position`])
    /// and factorises them.
    pub fn new(
        mesh: &Mesh,
        material: &Material,
        constraints: Constraints,
        setup: &ModelSetup,
        modify: impl FnOnce(&ReducedSystem, &mut [f64]),
    ) -> Result<Self> {
        let mut t = Timings::default();
        let t0 = Instant::now();
        check_cells(mesh)?;
        check_rigid_modes(mesh, &constraints, &setup.supports)?;
        let asm = Assembler::new(mesh, &setup.couplings);
        let pattern_s = t0.elapsed().as_secs_f64();
        // The f32 factor is made by faer's loop, on faer's structure.
        let mut analysis = setup.analysis.clone();
        // METIS on the corner graph: measured, 5-9x faster orderings and
        // 0.93-1.08x the operations (linsolve::corners).
        if analysis.corners.is_none() {
            analysis.corners = crate::element::corner_pairs(mesh);
        }
        if setup.precision == Precision::Mixed {
            analysis.numeric = crate::linsolve::Numeric::Faer;
        }
        // The stiffness values and the analysis of the pattern, together:
        // the ordering keeps one thread, the assembly's cells the others.
        let t1 = Instant::now();
        let (k, sys) = rayon::join(
            || {
                let ts = Instant::now();
                asm.stiffness(mesh, material)
                    .map(|k| (k, ts.elapsed().as_secs_f64()))
            },
            || ReducedSystem::new(&asm.pattern, &constraints, &mesh.node_tags, &analysis),
        );
        let both = t1.elapsed().as_secs_f64();
        let (k, stiffness_s) = k?;
        let mut sys = sys?;
        t.assembly = pattern_s + stiffness_s;
        t.analysis = (both - stiffness_s).max(0.0);
        let t2 = Instant::now();
        let mut values = sys.reduced_values(&k);
        modify(&sys, &mut values);
        sys.factorize_in(values, setup.precision)?;
        t.factorisation = t2.elapsed().as_secs_f64();
        Ok(StaticModel {
            asm,
            k,
            constraints,
            sys,
            timings: t,
        })
    }

    /// Solves K u = f (N) under the constraints: displacement (m),
    /// reactions (N) and the residual.
    pub fn solve(&self, f: &[f64]) -> Result<Solution> {
        self.sys
            .solve(&self.asm.pattern, &self.k, &self.constraints, f)
    }

    /// The prescribed value of every DOF (0 on free DOFs), m.
    pub fn prescribed(&self) -> Vec<f64> {
        (0..self.constraints.n_dofs())
            .map(|d| self.constraints.get(d).unwrap_or(0.0))
            .collect()
    }

    /// y = K x on all DOFs.
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        self.k.matvec(&self.asm.pattern, x, y);
    }
}

/// Result of [`solve_static`].
#[derive(Clone, Debug)]
pub struct StaticSolution {
    /// Displacement of every DOF (3 per node), m.
    pub u: Vec<f64>,
    /// Reaction R = K u − f of every DOF, N.
    pub reaction: Vec<f64>,
    /// Number of free DOFs solved for.
    pub free_dofs: usize,
    /// Relative residual of the linear solve.
    pub residual: f64,
    /// Factorisation statistics.
    pub stats: FactorStats,
    /// Phase timings.
    pub timings: Timings,
    /// Precision of the factor that solved it.
    pub precision: Precision,
    /// Refinement steps of the solve.
    pub refinements: usize,
}

/// Solves K u = f under `constraints` (prescribed values, m), f in N.
///
/// Checks every element (inverted, degenerate), that the constraints remove
/// all rigid-body modes, the linear solve's residual, and finiteness.
pub fn solve_static(
    mesh: &Mesh,
    material: &Material,
    constraints: &Constraints,
    f: &[f64],
    ordering: Ordering,
) -> Result<StaticSolution> {
    let mut setup = ModelSetup {
        analysis: ordering.into(),
        ..Default::default()
    };
    let model = match StaticModel::new(mesh, material, constraints.clone(), &setup, |_, _| {}) {
        // The f64 factor does not fit: the f32 one takes half the memory,
        // its solves refined in f64 (`crate::mixed`); if that does not fit
        // either, its own FactorTooLarge names the memory it needs.
        Err(FemError::FactorTooLarge { .. }) => {
            setup.precision = Precision::Mixed;
            StaticModel::new(mesh, material, constraints.clone(), &setup, |_, _| {})?
        }
        r => r?,
    };
    let t3 = Instant::now();
    let sol = model.solve(f)?;
    let mut timings = model.timings;
    timings.solve = t3.elapsed().as_secs_f64();
    Ok(StaticSolution {
        u: sol.u,
        reaction: sol.reaction,
        free_dofs: model.sys.n_free(),
        residual: sol.residual,
        stats: model.sys.stats(),
        timings,
        precision: model.sys.precision(),
        refinements: sol.refinements,
    })
}
