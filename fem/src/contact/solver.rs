//! Frictionless contact at the price of one factorisation: the stiffness
//! is factorised once, the condensed contact system on the candidate rows
//! comes from one pruned forward solve (or, as an option, from the
//! trailing block of a factor with the contact DOFs ordered last), and
//! every load costs an active-set iteration on a dense system plus its
//! recovery solves.
//!
//! # Formulation
//! Small strain and fixed geometry: the stiffness K does not depend on the
//! load; only the contact terms do. With the weighted-gap rows G_j of
//! [`super::mortar`], equilibrium on the free DOFs is
//! K u = b + Σ_{j∈A} G_jᵀ λ_j (λ_j ≥ 0 the nodal pressure, Pa), and on the
//! active set A:
//! - exact: G_j u + g̃0_j = 0;
//! - penalty: G_j u + g̃0_j = −(A_j/ε_j) λ_j, with ε_j = factor·E/h_j (Pa/m);
//! - augmented Lagrangian: G_j u + g̃0_j = −(A_j/ε_j)(λ_j − λ̄_j), with λ̄
//!   updated (Uzawa) until the penetration is below ftoln·h_j.
//!
//! # Bodies held only by contact
//! A body held only by contact makes K singular. K̂ = K + Σ_{c∈C0} ρ_c G_cᵀG_c
//! is positive definite when the rows of C0 hold every body, and the
//! identity K̂ u = b + Σ_A G_jᵀ λ_j + Σ_{C0} G_cᵀ z_c with z_c = ρ_c G_c u
//! adds the rows of C0 as unknowns (equation G_c u − z_c/ρ_c = 0), so the
//! solution is that of K, not of K̂: the springs regularise the
//! factorisation and are subtracted exactly. C0 is the set of rows at the
//! smallest initial nodal gap (within [`REGULARISATION_GAP`] of their
//! depth): where the bodies touch first. In touching bodies these rows
//! touch; with an initial gap or overlap they are the rows nearest to
//! contact, and the identity holds all the same (tested with a shifted
//! body).
//!
//! # One factorisation
//! The rows that can close (the [`Candidates`]: initial gap below a
//! bound, C0 included) are condensed once: S_jk = G_j K̂⁻¹ G_kᵀ on them
//! ([`super::condensed`]), by default as Wᵀ W with W = L⁻¹ P Gᵀ from a
//! forward solve that visits only the elimination-tree paths of their
//! DOFs ([`Condensation`]), and W is kept. Each load then takes the
//! forward sweep y = L⁻¹ P b, reads the candidates' G_j K̂⁻¹ b off Wᵀ y,
//! solves the dense active-set iteration ([`super::active_set`]) and
//! recovers u = K̂⁻¹ (b + Σ G_kᵀ z_k) = Pᵀ L⁻ᵀ (y + W z) with one backward
//! sweep: one solve per load (`recovery`); a load sweep reuses everything.
//! Rows outside the candidates are checked on the recovered u; one that
//! would penetrate joins the iteration with its column solved in full.
//! The one-sweep recovery has no iterative refinement: when its
//! equilibrium residual fails [`crate::system::RESIDUAL_TOL`] (an
//! ill-conditioned K̂), the load is solved again on the path with
//! v = K̂⁻¹ b, whose solves are refined, and later loads take that path.

mod batch;
mod recovery;
#[cfg(test)]
mod tests;

use recovery::Base;

use super::active_set::{self, pressures, IterationRecord, Load};
use super::condensed::{dot_sparse, Condensed, SparseRow};
use super::enforcement::{
    Candidates, Condensation, ContactOptions, Enforcement, ACTIVATION_PENETRATION, PARALLEL_LOAD,
    REGULARISATION_GAP,
};
use super::mortar::MortarOperator;
use super::post::node_bodies;
use crate::bc::{Constraints, Support};
use crate::error::{FemError, Result};
use crate::linsolve::{AnalysisOptions, Ordering};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::problem::{ModelSetup, StaticModel};
use crate::system::{ReducedSystem, FIXED};

/// What a contact solve reports.
#[derive(Clone, Debug, Default)]
pub struct ContactReport {
    /// Active-set (plus augmentation) iterations.
    pub iterations: usize,
    /// Active constraint rows (slave corner nodes).
    pub active_points: usize,
    /// Largest penetration (−mean gap) over the rows, m (0 if none).
    pub max_penetration_m: f64,
    /// Resultant of the contact pressure on the slave side, N.
    pub contact_force: [f64; 3],
    /// Nodal pressures λ_j, Pa (0 on inactive rows), per row.
    pub pressure: Vec<f64>,
    /// Mean gaps g̃_j / A_j, m, per row.
    pub gap: Vec<f64>,
    /// Relative residual of the equilibrium K u − b − Gᵀλ.
    pub residual: f64,
    /// Linear solves of the full system done for this load (load vector,
    /// recoveries, columns of rows outside the candidates; a forward sweep
    /// and the backward sweep that finishes it count as one).
    pub solves: usize,
    /// One record per iteration.
    pub log: Vec<IterationRecord>,
}

/// Timings of building a contact model, s.
#[derive(Copy, Clone, Debug, Default)]
pub struct BuildTimings {
    /// Checks, pattern, stiffness, contact rows.
    pub assembly: f64,
    /// Symbolic analysis.
    pub analysis: f64,
    /// Numeric factorisation of K̂.
    pub factorisation: f64,
    /// The condensed system on the candidates from the trailing block.
    pub condensed: f64,
}

/// A contact model of one mesh: stiffness factorised once, rows, caches.
pub struct ContactSolver {
    model: StaticModel,
    ops: MortarOperator,
    rows_free: Vec<SparseRow>,
    /// Per row: the part of G_j u from prescribed DOFs, m³.
    shift: Vec<f64>,
    /// Penalty scale E/h_j per row, Pa/m.
    e_over_h: Vec<f64>,
    c0: Vec<usize>,
    rho: Vec<f64>,
    cond: Condensed,
    candidates: Vec<usize>,
    trailing_dofs: usize,
    active: Vec<usize>,
    /// Last right-hand side b and its solution (reused for scaled loads).
    last_b: Vec<f64>,
    last_base: Option<Base>,
    /// Loads take the one-sweep recovery while W is kept; false once a
    /// recovery of that path failed its residual check.
    forward_recovery: bool,
}

impl std::fmt::Debug for ContactSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ContactSolver")
            .field("rows", &self.ops.rows.len())
            .field("c0", &self.c0.len())
            .field("candidates", &self.candidates.len())
            .field("solved_columns", &self.cond.n_solved_columns())
            .finish()
    }
}

/// C0: the rows within [`REGULARISATION_GAP`]·depth of the smallest
/// initial nodal gap.
fn regularised_rows(ops: &MortarOperator) -> Vec<usize> {
    let min_gap = ops
        .rows
        .iter()
        .map(|r| r.nodal_gap)
        .fold(f64::INFINITY, f64::min);
    (0..ops.rows.len())
        .filter(|&j| ops.rows[j].nodal_gap <= min_gap + REGULARISATION_GAP * ops.rows[j].depth)
        .collect()
}

/// The candidate rows: C0, then the others in order of initial gap while
/// within the gap bound and the DOF budget. Returns them and their nodes.
fn candidate_rows(
    ops: &MortarOperator,
    c0: &[usize],
    rule: Candidates,
) -> (Vec<usize>, Vec<usize>) {
    let min_gap = ops
        .rows
        .iter()
        .map(|r| r.nodal_gap)
        .fold(f64::INFINITY, f64::min);
    let mut order: Vec<usize> = (0..ops.rows.len()).filter(|j| !c0.contains(j)).collect();
    order.sort_by(|&a, &b| ops.rows[a].nodal_gap.total_cmp(&ops.rows[b].nodal_gap));
    let mut nodes = std::collections::BTreeSet::new();
    let mut chosen = Vec::new();
    for &j in c0.iter().chain(order.iter()) {
        let within = c0.contains(&j)
            || rule
                .gap_m
                .map(|g| ops.rows[j].nodal_gap <= min_gap + g)
                .unwrap_or(true);
        if !within {
            break;
        }
        let new: Vec<usize> = ops.rows[j]
            .dofs
            .iter()
            .map(|d| d / 3)
            .filter(|n| !nodes.contains(n))
            .collect();
        if !c0.contains(&j) && 3 * (nodes.len() + new.len()) > rule.max_dofs {
            break;
        }
        nodes.extend(new);
        chosen.push(j);
    }
    chosen.sort_unstable();
    (chosen, nodes.into_iter().collect())
}

/// The nodes of the couplings of C0, ordered last in the factor of the
/// forward-solve condensation when they join two or more bodies and are
/// few (empty otherwise). C0's rows tie a slave node to the master face
/// across the initial contact line, so in a two-body scene their nodes
/// are all that joins the bodies: ordered last they are the top
/// separator, and the bodies' subtrees factorise independently, as in the
/// elasticity model of the bodies held apart. Left to METIS, whose
/// bisection balances the two halves, the top separators cut through the
/// larger body: on the default scene (212,625 free DOFs) 38% of the
/// operations then fell in the top part of the tree-parallel
/// factorisation, against 0.3% with these 222 nodes last (and 163.8M
/// against 164.2M factor entries; the factorisation took a median 0.81×
/// the time). On one body against a rigid plane (plane-quarter) they
/// separate nothing: there they gave 1.03× the operations and a larger
/// top part, so such scenes keep METIS's order. And a conforming contact
/// can make C0 a whole surface, whose dense trailing block would cost more
/// than it saves: the nodes are ordered last only while their equations
/// are at most (3 × nodes)^(2/3), the size of a top separator of a 3D
/// nested dissection of the mesh (3,560 equations on the default scene
/// against C0's 666).
fn separator_nodes(node_body: &[usize], couplings: &[Vec<usize>]) -> Vec<usize> {
    let mut nodes: Vec<usize> = couplings.iter().flatten().copied().collect();
    nodes.sort_unstable();
    nodes.dedup();
    let bodies: std::collections::BTreeSet<usize> = nodes.iter().map(|&n| node_body[n]).collect();
    let cap = (3.0 * node_body.len() as f64).powf(2.0 / 3.0);
    if bodies.len() < 2 || 3.0 * nodes.len() as f64 > cap {
        return Vec::new();
    }
    nodes
}

/// Supports of the rows of C0 for the rigid-mode check: a touching row
/// supports the bodies on both of its sides, at the slave node and at the
/// master face's nodes (on another body).
fn c0_supports(node_body: &[usize], ops: &MortarOperator, c0: &[usize]) -> Vec<Support> {
    c0.iter()
        .flat_map(|&j| {
            let r = &ops.rows[j];
            let l = crate::vec3::norm(r.n_area).max(f64::MIN_POSITIVE);
            let direction = crate::vec3::scale(1.0 / l, r.n_area);
            let mut nodes: Vec<usize> = r
                .dofs
                .iter()
                .map(|d| d / 3)
                .filter(|&n| node_body[n] != node_body[r.node])
                .collect();
            nodes.push(r.node);
            nodes.sort_unstable();
            nodes.dedup();
            nodes
                .into_iter()
                .map(move |node| Support { node, direction })
        })
        .collect()
}

/// The rows on the free DOFs, and the springs ρ_c G_cᵀG_c of C0 added to
/// the reduced values.
fn free_rows(
    sys: &ReducedSystem,
    ops: &MortarOperator,
    c0: &[usize],
    young: f64,
    values: &mut [f64],
) -> (Vec<SparseRow>, Vec<f64>) {
    let rows_free: Vec<SparseRow> = ops
        .rows
        .iter()
        .map(|r| {
            r.dofs
                .iter()
                .zip(&r.coef)
                .filter(|(&d, _)| sys.free_of_dof[d] != FIXED)
                .map(|(&d, &c)| (sys.free_of_dof[d], c))
                .collect()
        })
        .collect();
    // ρ_c so that ρ_c |G_c|² is about the stiffness E·h of a node.
    let rho: Vec<f64> = c0
        .iter()
        .map(|&j| {
            let n2: f64 = rows_free[j].iter().map(|(_, c)| c * c).sum();
            young * ops.rows[j].depth / n2.max(f64::MIN_POSITIVE)
        })
        .collect();
    for (ci, &j) in c0.iter().enumerate() {
        let row = &rows_free[j];
        for &(a, ca) in row {
            for &(b, cb) in row {
                if a <= b {
                    let p = sys
                        .position(a, b)
                        .expect("contact coupling is in the pattern");
                    values[p] += rho[ci] * ca * cb;
                }
            }
        }
    }
    (rows_free, rho)
}

impl ContactSolver {
    /// Assembles K, builds the contact rows of `ops`, factorises K̂ with
    /// the `candidates` condensed as their rule says (with METIS; with AMD
    /// every row takes the full-solve path) and builds the condensed system
    /// on them.
    ///
    /// `young` (Pa) scales the penalty (ε = factor·E/h).
    pub fn new(
        mesh: &Mesh,
        material: &Material,
        young: f64,
        constraints: Constraints,
        ops: MortarOperator,
        ordering: Ordering,
        candidates: Candidates,
    ) -> Result<(Self, BuildTimings)> {
        let c0 = regularised_rows(&ops);
        let (cands, cand_nodes) = match ordering {
            Ordering::Metis => candidate_rows(&ops, &c0, candidates),
            Ordering::Amd => (Vec::new(), Vec::new()),
        };
        let node_body = node_bodies(mesh);
        let couplings: Vec<Vec<usize>> = c0
            .iter()
            .map(|&j| {
                let mut nodes: Vec<usize> = ops.rows[j].dofs.iter().map(|d| d / 3).collect();
                nodes.dedup();
                nodes
            })
            .collect();
        let last_nodes = match (candidates.condensation, ordering) {
            (Condensation::TrailingBlock, _) => cand_nodes,
            (Condensation::ForwardSolve, Ordering::Metis) => {
                separator_nodes(&node_body, &couplings)
            }
            (Condensation::ForwardSolve, Ordering::Amd) => Vec::new(),
        };
        let setup = ModelSetup {
            analysis: AnalysisOptions {
                ordering,
                last_nodes,
                ..AnalysisOptions::default()
            },
            couplings,
            supports: c0_supports(&node_body, &ops, &c0),
            // The condensed system and its recovery need the f64 factor.
            precision: crate::system::Precision::Double,
        };
        let mut built = None;
        let model = StaticModel::new(mesh, material, constraints, &setup, |sys, values| {
            built = Some(free_rows(sys, &ops, &c0, young, values));
        })?;
        let (rows_free, rho) = built.expect("the model calls modify once");
        let shift: Vec<f64> = ops
            .rows
            .iter()
            .map(|r| {
                r.dofs
                    .iter()
                    .zip(&r.coef)
                    .map(|(&d, &c)| c * model.constraints.get(d).unwrap_or(0.0))
                    .sum()
            })
            .collect();
        let e_over_h: Vec<f64> = ops.rows.iter().map(|r| young / r.depth).collect();
        let t3 = std::time::Instant::now();
        let cond = Condensed::new(&model.sys, &rows_free, &cands, candidates.condensation);
        let t = BuildTimings {
            assembly: model.timings.assembly,
            analysis: model.timings.analysis,
            factorisation: model.timings.factorisation,
            condensed: t3.elapsed().as_secs_f64(),
        };
        let trailing_dofs = match candidates.condensation {
            Condensation::TrailingBlock => model.sys.last_equations().len(),
            Condensation::ForwardSolve => 0,
        };
        let solver = ContactSolver {
            model,
            ops,
            rows_free,
            shift,
            e_over_h,
            active: c0.clone(),
            c0,
            rho,
            cond,
            candidates: cands,
            trailing_dofs,
            last_b: Vec::new(),
            last_base: None,
            forward_recovery: true,
        };
        Ok((solver, t))
    }

    /// The contact rows.
    pub fn rows(&self) -> &MortarOperator {
        &self.ops
    }

    /// The regularised rows C0 (at the smallest initial gap).
    pub fn initial_rows(&self) -> &[usize] {
        &self.c0
    }

    /// The candidate rows (condensed once).
    pub fn candidate_rows(&self) -> &[usize] {
        &self.candidates
    }

    /// DOFs of the trailing block of the factor.
    pub fn trailing_dofs(&self) -> usize {
        self.trailing_dofs
    }

    /// Rows outside the candidates whose columns were solved in full.
    pub fn solved_columns(&self) -> usize {
        self.cond.n_solved_columns()
    }

    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.model.sys.n_free()
    }

    /// Factorisation statistics.
    pub fn stats(&self) -> crate::linsolve::FactorStats {
        self.model.sys.stats()
    }

    /// b = f_f − K_fc u_c and its solution: y = L⁻¹ P b when the kept W
    /// describes every tracked row ([`Base::Forward`], half a solve), else
    /// v = K̂⁻¹ b; reused when b is the last one scaled. Returns b, the
    /// solution and the solves done (a forward sweep counts when its
    /// backward sweep is done, in the recovery).
    fn load_solution(&mut self, f: &[f64]) -> Result<(Vec<f64>, Base, usize)> {
        let n = self.model.constraints.n_dofs();
        if f.len() != n {
            return Err(FemError::InvalidParameter {
                name: "contact load vector".into(),
                value: format!("{} entries", f.len()),
                expected: format!("one force per DOF of the mesh ({n})"),
            });
        }
        let uc = self.model.prescribed();
        let mut kuc = vec![0.0; uc.len()];
        // Supports held at zero (the usual case) need no product.
        if uc.iter().any(|&x| x != 0.0) {
            self.model.matvec(&uc, &mut kuc);
        }
        let sys = &self.model.sys;
        let b: Vec<f64> = sys.dof_of_free.iter().map(|&d| f[d] - kuc[d]).collect();
        let forward = self.forward_recovery && self.cond.forward().is_some();
        if let Some(alpha) = self.parallel_to_last(&b) {
            match &self.last_base {
                Some(Base::Forward(y)) if forward => {
                    return Ok((b, Base::Forward(y.iter().map(|x| alpha * x).collect()), 0))
                }
                Some(Base::Full(v)) => {
                    return Ok((b, Base::Full(v.iter().map(|x| alpha * x).collect()), 0))
                }
                _ => {}
            }
        }
        let mut x = b.clone();
        let (base, solves) = if forward && sys.solver().forward_in_place(&mut x, 1) {
            (Base::Forward(x), 0)
        } else {
            let mut v = b.clone();
            sys.solve_reduced(&mut v, 1)?;
            (Base::Full(v), 1)
        };
        self.last_b = b.clone();
        self.last_base = Some(base.clone());
        Ok((b, base, solves))
    }

    fn load<'a>(&'a self, base: &Base, enforcement: Enforcement) -> Load<'a> {
        let gv = self.rows_times_many(&[base]).pop().expect("one load");
        self.load_from(&gv, enforcement)
    }

    /// A load's data from G_j v of every row (`gv`, m³).
    pub(super) fn load_from<'a>(&'a self, gv: &[f64], enforcement: Enforcement) -> Load<'a> {
        let rows = &self.ops.rows;
        let factor = enforcement.penalty_factor().unwrap_or(1.0);
        Load {
            rows: &self.rows_free,
            gap0: (0..rows.len())
                .map(|j| gv[j] + self.shift[j] + rows[j].g0)
                .collect(),
            area: rows.iter().map(|r| r.area).collect(),
            depth: rows.iter().map(|r| r.depth).collect(),
            eps: self.e_over_h.iter().map(|e| factor * e).collect(),
            penalty: enforcement.penalty_factor().is_some(),
            c0: &self.c0,
            rho: &self.rho,
            c0_rhs: self.c0.iter().map(|&c| -gv[c]).collect(),
        }
    }

    /// Solves for the load vector `f` (N, all DOFs), warm-starting from the
    /// previous active set. Returns the displacement (m, all DOFs).
    pub fn solve(
        &mut self,
        f: &[f64],
        enforcement: Enforcement,
        opts: ContactOptions,
    ) -> Result<(Vec<f64>, ContactReport)> {
        enforcement.validate()?;
        if f.iter().any(|x| !x.is_finite()) {
            return Err(FemError::NonFinite {
                phase: "contact load vector",
            });
        }
        let (b, mut base, mut solves) = self.load_solution(f)?;
        let mut log = Vec::new();
        let mut start = self.active.clone();
        let mut added = 0;
        loop {
            let load = self.load(&base, enforcement);
            let conv = active_set::iterate(
                &self.cond,
                &load,
                start,
                enforcement,
                opts.max_iterations,
                &mut log,
                added,
            )?;
            let (u_f, z, s) = self.recover(&b, &base, &load, &conv)?;
            solves += s;
            let violated = self.violated_rows(&u_f, enforcement);
            let forward = matches!(base, Base::Forward(_));
            if violated.is_empty() {
                let active = conv.iterate.active.clone();
                let mut it = conv.iterate;
                it.z = z;
                match self.finish(u_f, it, b.clone(), log.clone(), solves) {
                    Err(FemError::Residual { .. }) if forward => {
                        // The one-sweep recovery is not refined: solve
                        // again with v in full, and keep that path.
                        self.forward_recovery = false;
                        base = self.full_base(&b, &mut solves)?;
                        (start, added) = (active, 0);
                        continue;
                    }
                    done => return done,
                }
            }
            drop(load);
            // The rows joining need G_j v: solve v in full (rare).
            if forward {
                base = self.full_base(&b, &mut solves)?;
            }
            solves += self
                .cond
                .ensure(&self.model.sys, &self.rows_free, &violated)?;
            added = violated.len();
            start = conv.iterate.active.clone();
            start.extend(violated);
        }
    }

    /// v = K̂⁻¹ b, refined, as a base; counts its solve.
    fn full_base(&self, b: &[f64], solves: &mut usize) -> Result<Base> {
        let mut v = b.to_vec();
        self.model.sys.solve_reduced(&mut v, 1)?;
        *solves += 1;
        Ok(Base::Full(v))
    }

    /// Rows outside the tracked set that the recovered `u_f` violates.
    pub(super) fn violated_rows(&self, u_f: &[f64], enforcement: Enforcement) -> Vec<usize> {
        (0..self.ops.rows.len())
            .filter(|&j| !self.cond.tracked(j))
            .filter(|&j| {
                let g = (dot_sparse(&self.rows_free[j], u_f) + self.shift[j] + self.ops.rows[j].g0)
                    / self.ops.rows[j].area;
                match enforcement {
                    Enforcement::Exact => g < -ACTIVATION_PENETRATION * self.ops.rows[j].depth,
                    _ => g < 0.0,
                }
            })
            .collect()
    }

    /// α with b = α·last_b to round-off ([`PARALLEL_LOAD`]), if any.
    fn parallel_to_last(&self, b: &[f64]) -> Option<f64> {
        if self.last_b.len() != b.len() {
            return None;
        }
        let bb: f64 = self.last_b.iter().map(|x| x * x).sum();
        if !(bb > 0.0) {
            return None;
        }
        let alpha = self.last_b.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / bb;
        let err: f64 = self
            .last_b
            .iter()
            .zip(b)
            .map(|(x, y)| (y - alpha * x).powi(2))
            .sum::<f64>();
        let nb: f64 = b.iter().map(|x| x * x).sum();
        (err <= PARALLEL_LOAD * PARALLEL_LOAD * nb).then_some(alpha)
    }

    fn finish(
        &mut self,
        u_f: Vec<f64>,
        it: active_set::Iterate,
        b: Vec<f64>,
        log: Vec<IterationRecord>,
        solves: usize,
    ) -> Result<(Vec<f64>, ContactReport)> {
        let mut ku = vec![0.0; u_f.len()];
        self.model.sys.reduced_matvec(&u_f, &mut ku);
        self.finish_with(u_f, &ku, it, b, log, solves)
    }

    /// [`Self::finish`] with K̂ u_f given (a batch computes it for all its
    /// loads in one pass over the matrix).
    pub(super) fn finish_with(
        &mut self,
        u_f: Vec<f64>,
        ku: &[f64],
        it: active_set::Iterate,
        b: Vec<f64>,
        log: Vec<IterationRecord>,
        solves: usize,
    ) -> Result<(Vec<f64>, ContactReport)> {
        // Equilibrium residual of K̂ u − b − Σ G_kᵀ z_k (the identity with K).
        let sys = &self.model.sys;
        let mut rhs = b;
        for (p, &j) in it.unknowns.iter().enumerate() {
            for &(i, c) in &self.rows_free[j] {
                rhs[i] += c * it.z[p];
            }
        }
        let rn = crate::vec3::norm_slice(
            &ku.iter()
                .zip(&rhs)
                .map(|(a, b)| a - b)
                .collect::<Vec<f64>>(),
        );
        let residual = rn / crate::vec3::norm_slice(&rhs).max(f64::MIN_POSITIVE);
        if !(residual <= crate::system::RESIDUAL_TOL) {
            return Err(FemError::Residual {
                residual,
                tolerance: crate::system::RESIDUAL_TOL,
            });
        }
        let mut u = self.model.prescribed();
        for (i, &d) in sys.dof_of_free.iter().enumerate() {
            u[d] = u_f[i];
        }
        if u.iter().any(|x| !x.is_finite()) {
            return Err(FemError::NonFinite {
                phase: "contact solution",
            });
        }
        let nrows = self.ops.rows.len();
        let lambda = pressures(&it, nrows);
        let mut fc = [0.0; 3];
        for &j in &it.active {
            for d in 0..3 {
                fc[d] += lambda[j] * self.ops.rows[j].n_area[d];
            }
        }
        // Gaps of every row from the recovered u.
        let gap: Vec<f64> = (0..nrows)
            .map(|j| {
                (dot_sparse(&self.rows_free[j], &u_f) + self.shift[j] + self.ops.rows[j].g0)
                    / self.ops.rows[j].area
            })
            .collect();
        let report = ContactReport {
            iterations: log.len(),
            active_points: it.active.len(),
            max_penetration_m: it.max_penetration_m,
            contact_force: fc,
            pressure: lambda,
            gap,
            residual,
            solves,
            log,
        };
        self.active = it.active;
        Ok((u, report))
    }

    /// True if `dof` is prescribed by a Dirichlet condition.
    pub fn is_constrained(&self, dof: usize) -> bool {
        self.model.constraints.is_fixed(dof)
    }

    /// Forgets the warm-start active set (back to the rows of C0).
    pub fn reset_active_set(&mut self) {
        self.active = self.c0.clone();
    }

    /// Reaction R = K u − f on every DOF, N (on constrained DOFs; on free
    /// DOFs it equals the contact forces Gᵀλ).
    pub fn reaction(&self, u: &[f64], f: &[f64]) -> Vec<f64> {
        let mut ku = vec![0.0; u.len()];
        self.model.matvec(u, &mut ku);
        ku.iter().zip(f).map(|(a, b)| a - b).collect()
    }
}
