//! The constrained linear system: Dirichlet conditions by elimination,
//! symbolic analysis once, numeric factorisation on demand, solves with a
//! residual check, and reactions.
//!
//! With K partitioned into free (f) and constrained (c) DOFs,
//! K_ff u_f = f_f − K_fc u_c, and the reactions are R = K u − f (nonzero on
//! the constrained DOFs only, up to round-off).

use crate::assembly::{BlockMatrix, BlockPattern};
use crate::bc::{Constraints, COMPONENTS};
use crate::error::{FemError, Result};
use crate::linsolve::{
    AnalysisOptions, FactorError, FactorStats, SingleFactor, SparseCholesky, UpperCsc,
};

/// Marker for a constrained DOF in [`ReducedSystem::free_of_dof`].
pub const FIXED: usize = usize::MAX;

/// Relative residual above which a solve is refined iteratively: two
/// orders above the round-off floor of a double-precision Cholesky solve of
/// these stiffness matrices (measured 1e-13 to 1e-11).
const REFINE_ABOVE: f64 = 1e-10;
/// Refinement steps per column at most (each costs one solve).
const MAX_REFINEMENTS: usize = 3;
/// Steps of an f32-factor solve at most: each gains 3-4 digits on the
/// meshes of `latchfem bench --mixed` (6e-4, 1e-7, 3e-11, 1e-12), about
/// one on a slender 157k-DOF cantilever; 20 bounds the cost at 20 solves
/// of the f32 factor and 20 products with A (3 steps cost 2.4-3.6 f64
/// solves there, so 20 cost roughly 16) before the column fails.
const MIXED_STEPS: usize = 20;
/// Relative residual a solve must reach, or it fails.
pub const RESIDUAL_TOL: f64 = 1e-8;

/// The precision of the factorisation of a [`ReducedSystem`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// An f64 factor (the default; the contact solver needs it).
    #[default]
    Double,
    /// An f32 factor (half the memory; `latchfem bench --mixed` measured
    /// 0.56x and 0.59x the factorisation time of the f64 one on 202k and
    /// 292k TET10 DOFs), each solve corrected in f64 by conjugate gradients
    /// preconditioned by it ([`crate::mixed`]) to the estimated f64 floor
    /// (see `solve_reduced_mixed` for what is accepted).
    /// When the f32 factorisation fails (a pivot lost: κ·2⁻²⁴ near 1) the
    /// f64 factor is made at once. `problem::solve_static` uses it when the
    /// f64 factor does not fit in memory. Not the default: the floor is
    /// estimated from |A||x|, which can lie above what the f64 factor
    /// reaches (measured 6.7e-9 against 2.8e-10 on a beam at ν = 0.499).
    Mixed,
}

/// A reduced system and an f32 factor of it ([`ReducedSystem::single_operator`]).
pub struct SingleOperator<'a> {
    sys: &'a ReducedSystem,
    f: &'a SingleFactor,
}

impl crate::mixed::Operator for SingleOperator<'_> {
    fn n(&self) -> usize {
        self.sys.n_free()
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.sys.reduced_matvec(x, y)
    }
    fn apply_abs(&self, x: &[f64], y: &mut [f64]) {
        self.sys.reduced_abs_matvec(x, y)
    }
    fn precondition(&self, x: &mut [f64]) {
        self.sys.solver.solve_single(self.f, x)
    }
}

/// The reduced (free-DOF) system on a fixed block pattern.
pub struct ReducedSystem {
    /// Free index of every DOF, or [`FIXED`].
    pub free_of_dof: Vec<usize>,
    /// DOF of every free index.
    pub dof_of_free: Vec<usize>,
    /// Source of every stored entry of the upper triangle: the flat index
    /// `block * 9 + 3 r + c` into [`BlockMatrix::values`].
    src: Vec<usize>,
    solver: SparseCholesky,
    /// Values of the reduced upper triangle last factorised.
    values: Vec<f64>,
    /// The f32 factor, when [`Precision::Mixed`] made one (the f64 factor
    /// is then not made).
    single: Option<SingleFactor>,
    /// File tags of the nodes, for messages.
    node_tags: Vec<u64>,
}

impl std::fmt::Debug for ReducedSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReducedSystem")
            .field("n_free", &self.dof_of_free.len())
            .field("solver", &self.solver)
            .finish()
    }
}

/// Result of a linear solve.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Displacement of every DOF, m.
    pub u: Vec<f64>,
    /// Reaction R = K u − f on every DOF, N (zero on free DOFs up to the
    /// residual).
    pub reaction: Vec<f64>,
    /// Relative residual ‖K_ff u_f − rhs_f‖ / ‖rhs_f‖ achieved.
    pub residual: f64,
    /// Iterative-refinement steps taken.
    pub refinements: usize,
}

impl ReducedSystem {
    /// Builds the reduced pattern and does the symbolic analysis.
    pub fn new(
        pattern: &BlockPattern,
        constraints: &Constraints,
        node_tags: &[u64],
        opts: &AnalysisOptions,
    ) -> Result<Self> {
        let n_dofs = 3 * pattern.n_nodes();
        assert_eq!(constraints.n_dofs(), n_dofs);
        let mut free_of_dof = vec![FIXED; n_dofs];
        let mut dof_of_free = Vec::new();
        for dof in 0..n_dofs {
            if !constraints.is_fixed(dof) {
                free_of_dof[dof] = dof_of_free.len();
                dof_of_free.push(dof);
            }
        }
        let n = dof_of_free.len();
        if n == 0 {
            return Err(FemError::InvalidParameter {
                name: "constraints".into(),
                value: "every DOF fixed".into(),
                expected: "at least one free DOF".into(),
            });
        }
        // Column s (free DOF of node J, comp d) of the upper triangle holds
        // rows r <= s: by symmetry read row s of K, block row J.
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut src = Vec::new();
        col_ptr.push(0);
        for (s, &dof_s) in dof_of_free.iter().enumerate() {
            let (jn, d) = (dof_s / 3, dof_s % 3);
            for p in pattern.row_ptr[jn]..pattern.row_ptr[jn + 1] {
                let inode = pattern.cols[p] as usize;
                for c in 0..3 {
                    let fr = free_of_dof[3 * inode + c];
                    if fr != FIXED && fr <= s {
                        row_idx.push(fr);
                        src.push(p * 9 + 3 * d + c);
                    }
                }
            }
            col_ptr.push(row_idx.len());
        }
        let node_of: Vec<usize> = dof_of_free.iter().map(|d| d / 3).collect();
        let upper = UpperCsc {
            n,
            col_ptr,
            row_idx,
        };
        let solver = SparseCholesky::analyse(upper, &node_of, opts)?;
        Ok(ReducedSystem {
            free_of_dof,
            dof_of_free,
            src,
            solver,
            values: Vec::new(),
            single: None,
            node_tags: node_tags.to_vec(),
        })
    }

    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.dof_of_free.len()
    }

    /// The sparse Cholesky solver (analysis timings, numeric loop in use).
    pub fn solver(&self) -> &SparseCholesky {
        &self.solver
    }

    /// Factorisation statistics.
    pub fn stats(&self) -> FactorStats {
        self.solver.stats()
    }

    /// Free indices of the equations ordered last (the nodes of
    /// [`AnalysisOptions::last_nodes`]), in their pivot order.
    pub fn last_equations(&self) -> Vec<usize> {
        self.solver.last_equations()
    }

    /// The dense trailing block L₂₂ of the factor on
    /// [`last_equations`](Self::last_equations) (m×m, column-major, lower
    /// triangular): L₂₂ L₂₂ᵀ is the Schur complement of the reduced
    /// matrix on those equations.
    pub fn trailing_block(&self) -> Vec<f64> {
        self.solver.trailing_block()
    }

    /// The reduced upper-triangle values of `k`, in the analysed layout.
    pub fn reduced_values(&self, k: &BlockMatrix) -> Vec<f64> {
        self.src.iter().map(|&s| k.values[s / 9][s % 9]).collect()
    }

    /// Position in the reduced values of the entry (free row, free column)
    /// with row <= column, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (r, c) = if row <= col { (row, col) } else { (col, row) };
        let pat = self.solver.pattern();
        let rows = &pat.row_idx[pat.col_ptr[c]..pat.col_ptr[c + 1]];
        rows.binary_search(&r).ok().map(|p| pat.col_ptr[c] + p)
    }

    /// Numeric factorisation of the reduced matrix with `values` (from
    /// [`reduced_values`](Self::reduced_values), possibly modified, e.g. by
    /// penalty terms).
    pub fn factorize(&mut self, values: Vec<f64>) -> Result<()> {
        if values.iter().any(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                phase: "factorisation input",
            });
        }
        self.single = None;
        match self.solver.factorize(&values) {
            Ok(()) => {
                self.values = values;
                Ok(())
            }
            Err(e) => Err(self.factor_error(e)),
        }
    }

    /// Factorises `values` in `precision` ([`Precision::Mixed`]: in f32,
    /// or in f64 when a pivot is lost in f32). Returns the precision of
    /// the factor made.
    pub fn factorize_in(&mut self, values: Vec<f64>, precision: Precision) -> Result<Precision> {
        self.single = None;
        if precision == Precision::Double {
            return self.factorize(values).map(|()| Precision::Double);
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                phase: "factorisation input",
            });
        }
        match self.solver.factorize_single(&values) {
            Ok(f) => {
                // No f64 factor of other values may stay usable.
                self.solver.release();
                self.single = Some(f);
                self.values = values;
                Ok(Precision::Mixed)
            }
            Err(FactorError::NonPositivePivot { .. } | FactorError::Unsupported { .. }) => {
                self.factorize(values).map(|()| Precision::Double)
            }
            Err(e) => Err(self.factor_error(e)),
        }
    }

    /// The precision of the factor in use.
    pub fn precision(&self) -> Precision {
        if self.single.is_some() {
            Precision::Mixed
        } else {
            Precision::Double
        }
    }

    /// A single-precision factorisation of the values last factorised
    /// (the f64 factor stays): see [`crate::mixed`].
    pub fn factorize_single(&self) -> Result<SingleFactor> {
        self.solver
            .factorize_single(&self.values)
            .map_err(|e| self.factor_error(e))
    }

    /// The typed error of a failed factorisation, naming the node and
    /// component of a bad pivot.
    fn factor_error(&self, e: FactorError) -> FemError {
        match e {
            FactorError::TooLarge {
                need_bytes,
                available_bytes,
            } => FemError::FactorTooLarge {
                n: self.n_free(),
                nnz_l: self.stats().nnz_l,
                predicted_gb: need_bytes as f64 / 1e9,
                available_gb: available_bytes as f64 / 1e9,
            },
            FactorError::NonPositivePivot { equation: eq } => {
                let dof = self.dof_of_free[eq];
                FemError::NotPositiveDefinite {
                    equation: eq,
                    node_tag: self.node_tags[dof / 3],
                    component: COMPONENTS[dof % 3],
                }
            }
            FactorError::Unsupported { what } => FemError::InvalidParameter {
                name: "numeric".into(),
                value: what.into(),
                expected: "faer's numeric loop (Numeric::Faer)".into(),
            },
        }
    }

    /// The reduced matrix with the f32 factor `f` as preconditioner, for
    /// [`crate::mixed::solve`].
    pub fn single_operator<'a>(&'a self, f: &'a SingleFactor) -> SingleOperator<'a> {
        SingleOperator { sys: self, f }
    }

    /// y = |A_ff| |x| (entrywise absolute values): the scale of the
    /// round-off of A_ff x.
    pub fn reduced_abs_matvec(&self, x: &[f64], y: &mut [f64]) {
        let pat = self.solver.pattern();
        y.fill(0.0);
        for j in 0..pat.n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                let v = self.values[p].abs();
                y[i] += v * x[j].abs();
                if i != j {
                    y[j] += v * x[i].abs();
                }
            }
        }
    }

    /// y = A_ff x with the factorised reduced values (upper triangle, symmetric).
    pub fn reduced_matvec(&self, x: &[f64], y: &mut [f64]) {
        let pat = self.solver.pattern();
        y.fill(0.0);
        for j in 0..pat.n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                let v = self.values[p];
                y[i] += v * x[j];
                if i != j {
                    y[j] += v * x[i];
                }
            }
        }
    }

    /// Y = A_ff X for `ncols` columns stored column-major (one pass over
    /// the matrix per thread: the columns are split between rayon's
    /// threads, and each column's sums are the same whatever the split).
    pub fn reduced_matmat(&self, x: &[f64], y: &mut [f64], ncols: usize) {
        let n = self.n_free();
        if ncols == 1 || n == 0 {
            return self.reduced_matvec(x, y);
        }
        use rayon::prelude::*;
        let per = ncols.div_ceil(rayon::current_num_threads().clamp(1, ncols));
        x.par_chunks(n * per)
            .zip(y.par_chunks_mut(n * per))
            .for_each(|(xc, yc)| self.matmat_one_thread(xc, yc, xc.len() / n));
    }

    /// [`Self::reduced_matmat`] on the calling thread.
    fn matmat_one_thread(&self, x: &[f64], y: &mut [f64], ncols: usize) {
        let n = self.n_free();
        if ncols == 1 {
            return self.reduced_matvec(x, y);
        }
        // Row-major copies so that the inner loop runs over the columns.
        let mut xr = vec![0.0; n * ncols];
        for c in 0..ncols {
            for i in 0..n {
                xr[i * ncols + c] = x[c * n + i];
            }
        }
        let mut yr = vec![0.0; n * ncols];
        let pat = self.solver.pattern();
        for j in 0..pat.n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                let v = self.values[p];
                for c in 0..ncols {
                    yr[i * ncols + c] += v * xr[j * ncols + c];
                }
                if i != j {
                    for c in 0..ncols {
                        yr[j * ncols + c] += v * xr[i * ncols + c];
                    }
                }
            }
        }
        for c in 0..ncols {
            for i in 0..n {
                y[c * n + i] = yr[i * ncols + c];
            }
        }
    }

    /// Solves A_ff x = b for several right-hand sides (column-major, in
    /// place), checks every column's relative residual ‖b − A x‖/‖b‖ on
    /// its own, and refines a column iteratively while its residual is
    /// above [`REFINE_ABOVE`] (at most [`MAX_REFINEMENTS`] steps, stopping
    /// when a step no longer halves it). Returns the worst relative
    /// residual and the refinement steps taken.
    pub fn solve_reduced(&self, b: &mut [f64], ncols: usize) -> Result<(f64, usize)> {
        let n = self.n_free();
        if let Some(f) = &self.single {
            return self.solve_reduced_mixed(f, b, ncols);
        }
        let rhs = b.to_vec();
        self.solver.solve_in_place(b, ncols);
        let mut ax = vec![0.0; n * ncols];
        self.reduced_matmat(b, &mut ax, ncols);
        let mut worst = 0.0f64;
        let mut steps = 0;
        let mut r = vec![0.0; n];
        for col in 0..ncols {
            let x = &mut b[col * n..(col + 1) * n];
            let f = &rhs[col * n..(col + 1) * n];
            let fnorm = norm(f);
            if fnorm == 0.0 {
                // A zero right-hand side has the solution zero exactly.
                x.fill(0.0);
                continue;
            }
            for i in 0..n {
                r[i] = f[i] - ax[col * n + i];
            }
            let mut res = norm(&r) / fnorm;
            let mut step = 0;
            while res.is_finite() && res > REFINE_ABOVE && step < MAX_REFINEMENTS {
                self.solver.solve_in_place(&mut r, 1);
                for i in 0..n {
                    x[i] += r[i];
                }
                step += 1;
                let mut axc = vec![0.0; n];
                self.reduced_matvec(x, &mut axc);
                for i in 0..n {
                    r[i] = f[i] - axc[i];
                }
                let prev = res;
                res = norm(&r) / fnorm;
                // Its floor is round-off in A x − b: stop when a step no
                // longer halves it.
                if res > 0.5 * prev {
                    break;
                }
            }
            if !res.is_finite() {
                return Err(FemError::NonFinite {
                    phase: "linear solve",
                });
            }
            steps += step;
            worst = worst.max(res);
        }
        if worst > RESIDUAL_TOL {
            return Err(FemError::Residual {
                residual: worst,
                tolerance: RESIDUAL_TOL,
            });
        }
        Ok((worst, steps))
    }

    /// [`solve_reduced`](Self::solve_reduced) with the f32 factor: each
    /// column by conjugate gradients preconditioned by it, in f64 (which
    /// converges where refinement is slow: on a 157k-DOF cantilever
    /// refinement gained only a factor 4.6 per step), until the residual
    /// reaches the f64 floor estimated from |A||x| ([`crate::mixed::solve`]
    /// with tolerance 0) or stalls. The column is accepted as the f64 path
    /// accepts its solves: at most [`REFINE_ABOVE`], or, at the estimated
    /// floor or stalled, at most [`RESIDUAL_TOL`]; else
    /// [`FemError::Residual`]. The residual can be higher than the f64
    /// factor's would be (measured 6.7e-9 against 2.8e-10 on a beam at
    /// ν = 0.499, where the estimate lies above the f64 floor); it is
    /// reported.
    fn solve_reduced_mixed(
        &self,
        f: &SingleFactor,
        b: &mut [f64],
        ncols: usize,
    ) -> Result<(f64, usize)> {
        let n = self.n_free();
        let (mut worst, mut steps) = (0.0f64, 0);
        for col in b.chunks_mut(n).take(ncols) {
            let s = crate::mixed::solve(
                &self.single_operator(f),
                col,
                crate::mixed::Correction::Pcg,
                0.0,
                MIXED_STEPS,
            )?;
            let res = *s.residuals.last().expect("one residual at least");
            let at_floor = s.converged || s.stalled;
            let accepted = res <= REFINE_ABOVE || (at_floor && res <= RESIDUAL_TOL);
            if !accepted {
                return Err(FemError::Residual {
                    residual: res,
                    tolerance: if at_floor { RESIDUAL_TOL } else { REFINE_ABOVE },
                });
            }
            col.copy_from_slice(&s.x);
            worst = worst.max(res);
            steps += s.residuals.len() - 1;
        }
        Ok((worst, steps))
    }

    /// Solves K u = f with the constraints (prescribed values), after a
    /// successful [`factorize`](Self::factorize) of `k`'s reduced values.
    /// `k` is the full stiffness (for K_fc u_c and the reactions).
    pub fn solve(
        &self,
        pattern: &BlockPattern,
        k: &BlockMatrix,
        constraints: &Constraints,
        f: &[f64],
    ) -> Result<Solution> {
        let n_dofs = self.free_of_dof.len();
        let mut u = vec![0.0; n_dofs];
        for (dof, ui) in u.iter_mut().enumerate() {
            if let Some(v) = constraints.get(dof) {
                *ui = v;
            }
        }
        let mut ku = vec![0.0; n_dofs];
        k.matvec(pattern, &u, &mut ku);
        let mut b: Vec<f64> = self.dof_of_free.iter().map(|&d| f[d] - ku[d]).collect();
        let (residual, refinements) = self.solve_reduced(&mut b, 1)?;
        for (i, &d) in self.dof_of_free.iter().enumerate() {
            u[d] = b[i];
        }
        k.matvec(pattern, &u, &mut ku);
        let reaction: Vec<f64> = ku.iter().zip(f).map(|(a, b)| a - b).collect();
        if u.iter().chain(&reaction).any(|v| !v.is_finite()) {
            return Err(FemError::NonFinite { phase: "solution" });
        }
        Ok(Solution {
            u,
            reaction,
            residual,
            refinements,
        })
    }
}

use crate::vec3::norm_slice as norm;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generate, CellKind, Material};

    /// Goal: a batched solve reports each column's own residual. Columns
    /// b and −b have residuals of equal size, while their sum is zero (the
    /// old batched check, on the residual of the sum, reported 0 here and
    /// checked no column). Tolerance: the two residuals are computed from
    /// the same factor and agree to a factor 2 (round-off of different
    /// operations); both must be above zero.
    #[test]
    fn every_column_residual_is_checked() {
        let mesh = generate::box_mesh([3, 3, 3], [1.0, 1.0, 1.0], CellKind::Tet10);
        let mat = Material::isotropic(169e9, 0.22).unwrap();
        let mut cons = Constraints::new(3 * mesh.n_nodes());
        cons.fix_nodes(&mesh.surface_nodes("xmin").unwrap(), [true; 3], [0.0; 3]);
        let asm = crate::assembly::Assembler::new(&mesh, &[]);
        let k = asm.stiffness(&mesh, &mat).unwrap();
        let mut sys = ReducedSystem::new(
            &asm.pattern,
            &cons,
            &mesh.node_tags,
            &crate::linsolve::Ordering::Metis.into(),
        )
        .unwrap();
        sys.factorize(sys.reduced_values(&k)).unwrap();
        let n = sys.n_free();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
        let mut one = b.clone();
        let (r1, _) = sys.solve_reduced(&mut one, 1).unwrap();
        let mut two: Vec<f64> = b.iter().copied().chain(b.iter().map(|x| -x)).collect();
        let (r2, _) = sys.solve_reduced(&mut two, 2).unwrap();
        assert!(r1 > 0.0 && r2 > 0.0, "{r1:e} {r2:e}");
        assert!(r2 <= 2.0 * r1 && r2 >= 0.5 * r1, "{r1:e} vs {r2:e}");
        for i in 0..n {
            assert_eq!(two[i], -two[n + i]);
        }
    }
}
