//! The sparse supernodal Cholesky factorisation LLᵀ: symbolic analysis
//! once (ordering and supernodal structure), numeric factorisations as
//! often as the values change on the same pattern, into a kept buffer,
//! with the factor's memory predicted and checked before it is allocated;
//! solves; and the dense trailing block of the factor on a set of
//! equations ordered last.
//!
//! Two ways, chosen by [`Numeric`]:
//! - [`Numeric::TreeParallel`] (the default): with METIS, the supernodal
//!   structure from faer's symbolic analysis of the node graph, expanded
//!   to the equations ([`super::symbolic`]), the tree-parallel numeric
//!   loop ([`super::tree`]); with AMD (faer's own ordering) the
//!   tree-parallel loop runs on faer's structure;
//! - [`Numeric::Faer`]: faer's symbolic analysis of the equations and
//!   faer's numeric loop (one supernode after the other, threads only
//!   inside its dense kernels); the f32 factor of [`SparseCholesky::factorize_single`]
//!   needs it. `latchfem bench` measures one against the other.
//!
//! Both store the factor in the same supernodal layout
//! ([`super::symbolic::Layout`]) and solve with [`super::solve`].

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{FaerError, SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::ordering::{node_metis_perm, NodeGraph, Ordering};
use super::partial::{self, ForwardColumns};
use super::solve;
use super::symbolic::{Layout, Supernodal, NODE_RELAX};
use super::tree::{self, NumericProfile, TreePlan};
use crate::error::{FemError, Result, SymbolicFailure};

/// Upper triangle of a symmetric matrix in compressed sparse column form.
#[derive(Clone, Debug, Default)]
pub struct UpperCsc {
    /// Dimension.
    pub n: usize,
    /// Column pointers (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column, all <= the column index.
    pub row_idx: Vec<usize>,
}

/// Statistics of a factorisation.
#[derive(Copy, Clone, Debug, Default)]
pub struct FactorStats {
    /// Dimension.
    pub n: usize,
    /// Nonzeros of the upper triangle of A.
    pub nnz_a: usize,
    /// Nonzeros of L (from the symbolic structure).
    pub nnz_l: usize,
    /// Values stored for L (diagonal blocks of supernodes are stored
    /// square, and amalgamation adds zeros): the factor's memory is
    /// 8 bytes times this.
    pub stored_l: usize,
    /// Floating-point operations of one numeric factorisation,
    /// Σ_j c_j² with c_j the nonzero count of column j of L (each
    /// multiply-add counted as two operations, the usual convention).
    pub flops: f64,
}

impl FactorStats {
    /// Predicted peak memory of a numeric factorisation, bytes: the
    /// factor's values, plus the scratch (faer's loop: a permuted copy of
    /// A, values and indices, and O(n) indices, none of the order of
    /// nnz(L), faer 0.24.4 `factorize_numeric_llt_scratch`; the
    /// tree-parallel loop: the scatter map of A, 8 bytes per entry, and per
    /// thread a row map and an update buffer).
    pub fn predicted_factor_bytes(&self) -> u64 {
        (8 * self.stored_l + 16 * self.nnz_a + 64 * self.n) as u64
    }
}

/// Which numeric factorisation runs on the supernodal structure.
///
/// The tree-parallel loop is the default. `latchfem bench` (2 threads,
/// 2026-12-18 19:15 UTC, a quiet machine) on the 201,720-DOF TET10 box:
/// 0.79x faer's factorisation time (3 interleaved pairs, 0.69x-0.82x),
/// and its analysis 1.20 s against 1.69 s (the symbolic step on the node
/// graph); on the meshes of the paper design's `law` family (slabs of
/// 6-13 node planes, 26k-160k DOFs) 0.35x-0.65x, since faer's loop runs
/// their many mid-sized supernodes on one thread. (Earlier runs on a
/// loaded machine gave 0.79x-0.96x medians on the box.)
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Numeric {
    /// faer's loop over the supernodes in order (threads only inside the
    /// dense kernels of one supernode).
    Faer,
    /// Independent subtrees of the elimination tree concurrently, then the
    /// separators near the root with parallel dense kernels
    /// ([`super::tree`]), on the node-graph symbolic analysis (the
    /// default).
    #[default]
    TreeParallel,
}

/// Wall times of the symbolic analysis, s.
#[derive(Copy, Clone, Debug, Default)]
pub struct AnalysisTimings {
    /// Fill-reducing ordering: the node graph and METIS on it (zero for
    /// AMD, which faer computes inside the symbolic step).
    pub ordering_s: f64,
    /// Symbolic factorisation (elimination tree, column counts,
    /// supernodes, their row structure): faer's, on the node graph then
    /// expanded ([`Numeric::TreeParallel`]) or on the equations.
    pub symbolic_s: f64,
    /// The tree-parallel plan (update lists, scatter map of A, schedule).
    pub plan_s: f64,
}

/// How to analyse: the ordering, and nodes whose equations come last.
#[derive(Clone, Debug, Default)]
pub struct AnalysisOptions {
    /// Fill-reducing ordering of the other equations.
    pub ordering: Ordering,
    /// Nodes (in the numbering of `node_of`) whose equations are ordered
    /// last, in this order: the trailing block of the factor
    /// ([`SparseCholesky::trailing_block`]). Needs [`Ordering::Metis`].
    pub last_nodes: Vec<usize>,
    /// Numeric factorisation loop.
    pub numeric: Numeric,
    /// Supernode amalgamation of the node-graph analysis
    /// ([`Numeric::TreeParallel`] with METIS): (most nodes of a merged
    /// supernode, largest fraction of explicit zeros it may hold), tried
    /// in order; `None` for faer's default table in nodes of 3 equations.
    pub relax: Option<Vec<(usize, f64)>>,
    /// With [`Ordering::Metis`], order the corner graph instead of the
    /// node graph ([`super::corners`]): the corner pair of every node in
    /// the numbering of `node_of` (a corner's own index twice, a mid-edge
    /// node's two corners), as [`crate::element::corner_pairs`] gives it.
    /// `None`: the node graph.
    pub corners: Option<Vec<[usize; 2]>>,
}

/// The symbolic structure.
enum Structure {
    /// faer's analysis of the equations.
    Faer(SymbolicCholesky<usize>),
    /// The node-graph analysis expanded to the equations.
    Nodes(Supernodal),
}

/// A reusable sparse Cholesky factorisation.
pub struct SparseCholesky {
    pattern: UpperCsc,
    structure: Structure,
    l_values: Vec<f64>,
    factored: bool,
    stats: FactorStats,
    par: Par,
    /// Equations ordered last (the trailing block).
    n_last: usize,
    /// The tree-parallel schedule, when that loop is used.
    plan: Option<TreePlan>,
    timings: AnalysisTimings,
    /// Wall times of the last tree-parallel factorisation.
    profile: Option<NumericProfile>,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky")
            .field("stats", &self.stats)
            .field("factored", &self.factored)
            .field("numeric", &self.numeric())
            .finish()
    }
}

fn symbolic_failure(n: usize) -> impl Fn(FaerError) -> FemError {
    move |e| FemError::SymbolicAnalysis {
        n,
        reason: match e {
            FaerError::IndexOverflow => SymbolicFailure::IndexOverflow,
            _ => SymbolicFailure::OutOfMemory,
        },
    }
}

/// faer's symbolic analysis of the equations, with METIS's node ordering
/// or faer's AMD; the wall times of the ordering and of the symbolic step.
fn analyse_faer(
    pattern: &UpperCsc,
    node_of: &[usize],
    opts: &AnalysisOptions,
    force_supernodal: bool,
) -> Result<(SymbolicCholesky<usize>, f64, f64)> {
    let n = pattern.n;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
    let t0 = std::time::Instant::now();
    let perm_fwd: Option<Vec<usize>> = match opts.ordering {
        Ordering::Amd => None,
        Ordering::Metis => Some(node_metis_perm(
            pattern,
            node_of,
            &opts.last_nodes,
            opts.corners.as_deref(),
        )?),
    };
    let ordering_s = t0.elapsed().as_secs_f64();
    let perm_inv = perm_fwd.as_ref().map(|p| inverse(p));
    let ord = match (&perm_fwd, &perm_inv) {
        (Some(f), Some(i)) => SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(f, i, n)),
        _ => SymmetricOrdering::Amd,
    };
    // The tree-parallel loop and the trailing block read the supernodal
    // layout: force it (faer chooses the simplicial one for small, sparse
    // factors).
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: if force_supernodal {
            SupernodalThreshold::FORCE_SUPERNODAL
        } else {
            SupernodalThreshold::AUTO
        },
        ..Default::default()
    };
    let t1 = std::time::Instant::now();
    let symbolic =
        factorize_symbolic_cholesky(sym, Side::Upper, ord, params).map_err(symbolic_failure(n))?;
    Ok((symbolic, ordering_s, t1.elapsed().as_secs_f64()))
}

fn inverse(p: &[usize]) -> Vec<usize> {
    let mut inv = vec![0usize; p.len()];
    for (new, &old) in p.iter().enumerate() {
        inv[old] = new;
    }
    inv
}

impl SparseCholesky {
    /// Symbolic analysis of `pattern` (upper CSC). For [`Ordering::Metis`],
    /// `node_of` maps each equation to its node (equations of one node must
    /// be consecutive) so that the node graph is ordered and expanded.
    pub fn analyse(pattern: UpperCsc, node_of: &[usize], opts: &AnalysisOptions) -> Result<Self> {
        let n = pattern.n;
        if !opts.last_nodes.is_empty() && opts.ordering != Ordering::Metis {
            return Err(FemError::InvalidParameter {
                name: "ordering".into(),
                value: format!("{:?} with nodes ordered last", opts.ordering),
                expected: "METIS when nodes are ordered last".into(),
            });
        }
        let n_last = {
            let set: std::collections::HashSet<usize> = opts.last_nodes.iter().copied().collect();
            node_of.iter().filter(|nd| set.contains(nd)).count()
        };
        let tree = opts.numeric == Numeric::TreeParallel;
        let (structure, ordering_s, symbolic_s) = if tree && opts.ordering == Ordering::Metis {
            let t0 = std::time::Instant::now();
            let g = NodeGraph::new(&pattern, node_of);
            let tail = g.compact(node_of, &opts.last_nodes);
            let node_perm = g.order_in(&tail, node_of, opts.corners.as_deref())?;
            let ordering_s = t0.elapsed().as_secs_f64();
            let t1 = std::time::Instant::now();
            let relax = opts.relax.as_deref().unwrap_or(&NODE_RELAX);
            let s = Supernodal::from_nodes(&g, &node_perm, relax)?;
            (Structure::Nodes(s), ordering_s, t1.elapsed().as_secs_f64())
        } else {
            let (s, o, y) = analyse_faer(&pattern, node_of, opts, tree || n_last > 0)?;
            (Structure::Faer(s), o, y)
        };
        let t2 = std::time::Instant::now();
        let plan = match (tree, layout(&structure)) {
            (true, Some(l)) => {
                let inv = match &structure {
                    Structure::Nodes(s) => Some(&s.perm_inv[..]),
                    Structure::Faer(f) => f.perm().map(|p| p.arrays().1),
                };
                let plan = TreePlan::new(
                    l,
                    &pattern.col_ptr,
                    &pattern.row_idx,
                    inv,
                    rayon::current_num_threads(),
                );
                if plan.is_none() {
                    return Err(FemError::SymbolicAnalysis {
                        n,
                        reason: SymbolicFailure::IndexOverflow,
                    });
                }
                plan
            }
            _ => None,
        };
        let timings = AnalysisTimings {
            ordering_s,
            symbolic_s,
            plan_s: t2.elapsed().as_secs_f64(),
        };
        let (nnz_l, flops, stored_l) = match (&structure, layout(&structure)) {
            (_, Some(l)) => {
                let (a, b) = solve::count(l);
                (a, b, l.len_val())
            }
            (Structure::Faer(f), None) => {
                let (a, b) = simplicial_count(f);
                (a, b, f.len_val())
            }
            (Structure::Nodes(_), None) => unreachable!("a node structure is supernodal"),
        };
        let stats = FactorStats {
            n,
            nnz_a: pattern.row_idx.len(),
            nnz_l,
            stored_l,
            flops,
        };
        Ok(SparseCholesky {
            pattern,
            structure,
            l_values: Vec::new(),
            factored: false,
            stats,
            par: Par::rayon(0),
            n_last,
            plan,
            timings,
            profile: None,
        })
    }

    /// Statistics (dimension, fill, operation count).
    pub fn stats(&self) -> FactorStats {
        self.stats
    }

    /// Wall times of the analysis.
    pub fn analysis_timings(&self) -> AnalysisTimings {
        self.timings
    }

    /// The numeric loop in use: the one asked for, except faer's loop
    /// when the tree-parallel one was asked for but faer chose its
    /// simplicial factor (AMD on small, sparse factors).
    pub fn numeric(&self) -> Numeric {
        if self.plan.is_some() {
            Numeric::TreeParallel
        } else {
            Numeric::Faer
        }
    }

    /// The tree-parallel schedule: parallel units, supernodes of the top
    /// part, and the top part's share of the operations; `None` for
    /// faer's loop.
    pub fn schedule_summary(&self) -> Option<(usize, usize, f64)> {
        self.plan.as_ref().map(TreePlan::summary)
    }

    /// Wall times of the phases of the last tree-parallel factorisation.
    pub fn numeric_profile(&self) -> Option<&NumericProfile> {
        self.profile.as_ref()
    }

    /// The tree-parallel plan, for tests that lower its thresholds.
    #[cfg(test)]
    pub(super) fn plan_mut(&mut self) -> Option<&mut TreePlan> {
        self.plan.as_mut()
    }

    /// The analysed pattern.
    pub fn pattern(&self) -> &UpperCsc {
        &self.pattern
    }

    /// `perm[new] = old` over the equations, `None` for the identity.
    fn perm_fwd(&self) -> Option<&[usize]> {
        match &self.structure {
            Structure::Nodes(s) => Some(&s.perm_fwd),
            Structure::Faer(f) => f.perm().map(|p| p.arrays().0),
        }
    }

    /// Numeric factorisation with `values` on the analysed pattern. A
    /// non-positive pivot returns [`FactorError::NonPositivePivot`] with
    /// the pivot's equation in the caller's (unpermuted) numbering.
    ///
    /// Before the factor's buffer is first allocated, its memory is
    /// predicted from the symbolic analysis and compared with the memory
    /// available: [`FactorError::TooLarge`] instead of a process killed by
    /// the kernel.
    pub fn factorize(&mut self, values: &[f64]) -> std::result::Result<(), FactorError> {
        assert_eq!(values.len(), self.pattern.row_idx.len());
        let n = self.pattern.n;
        if self.l_values.len() != self.stats.stored_l {
            self.l_values = Vec::new();
            check_memory(&self.stats)?;
            self.l_values = vec![0.0; self.stats.stored_l];
        }
        self.factored = false;
        let result = match (&self.plan, &self.structure) {
            (Some(plan), s) => {
                let l = layout(s).expect("a plan needs a supernodal structure");
                tree::factorize(l, plan, values, &mut self.l_values).map(|p| {
                    self.profile = Some(p);
                })
            }
            (None, Structure::Faer(symbolic)) => {
                let a = SparseColMatRef::new(
                    SymbolicSparseColMatRef::new_checked(
                        n,
                        n,
                        &self.pattern.col_ptr,
                        None,
                        &self.pattern.row_idx,
                    ),
                    values,
                );
                let req =
                    symbolic.factorize_numeric_llt_scratch::<f64>(self.par, Default::default());
                let mut mem = MemBuffer::new(req);
                let stack = MemStack::new(&mut mem);
                symbolic
                    .factorize_numeric_llt(
                        &mut self.l_values,
                        a,
                        Side::Upper,
                        LltRegularization::default(),
                        self.par,
                        stack,
                        Default::default(),
                    )
                    .map(|_| ())
                    .map_err(|LltError::NonPositivePivot { index }| index)
            }
            (None, Structure::Nodes(_)) => unreachable!("a node structure always has a plan"),
        };
        match result {
            Ok(()) => {
                self.factored = true;
                Ok(())
            }
            Err(index) => {
                // `index` is in the permuted order; map back.
                let orig = self
                    .perm_fwd()
                    .and_then(|p| p.get(index).copied())
                    .unwrap_or(index);
                Err(FactorError::NonPositivePivot { equation: orig })
            }
        }
    }

    /// Solves A X = B in place for the `ncols` right-hand sides stored
    /// column-major in `rhs` (length n · ncols).
    ///
    /// # Panics
    /// If called before a successful [`factorize`](Self::factorize).
    pub fn solve_in_place(&self, rhs: &mut [f64], ncols: usize) {
        if self.sweep(rhs, ncols, solve::Sweeps::Both) {
            return;
        }
        let n = self.pattern.n;
        match &self.structure {
            Structure::Nodes(_) => unreachable!("the node structure is supernodal"),
            Structure::Faer(symbolic) => {
                let llt = LltRef::<'_, usize, f64>::new(symbolic, &self.l_values);
                let req = symbolic.solve_in_place_scratch::<f64>(ncols, self.par);
                let mut mem = MemBuffer::new(req);
                let stack = MemStack::new(&mut mem);
                let m = MatMut::from_column_major_slice_mut(rhs, n, ncols);
                llt.solve_in_place_with_conj(Conj::No, m, self.par, stack);
            }
        }
    }

    /// Bᵀ A⁻¹ B for the sparse columns `cols` of B (each a list of
    /// (equation, value) in the caller's numbering): m×m, column-major.
    ///
    /// On the supernodal factor this is Wᵀ W with W = L⁻¹ P B from the
    /// pruned forward solve of [`Self::forward_columns`] (at most half a
    /// full solve per column). On faer's simplicial factor (small systems)
    /// it solves the columns in full.
    ///
    /// # Panics
    /// Before a successful factorisation, or with an equation out of range.
    pub fn inverse_gram(&self, cols: &[Vec<(usize, f64)>]) -> Vec<f64> {
        assert!(self.factored, "inverse_gram before a factorisation");
        let n = self.pattern.n;
        let m = cols.len();
        if m == 0 {
            return Vec::new();
        }
        if let Some(w) = self.forward_columns(cols) {
            return self.gram(&w);
        }
        let mut x = vec![0.0; n * m];
        for (q, col) in cols.iter().enumerate() {
            for &(i, v) in col {
                x[q * n + i] += v;
            }
        }
        self.solve_in_place(&mut x, m);
        let mut s = vec![0.0; m * m];
        for (q, col) in cols.iter().enumerate() {
            for (k, xk) in x.chunks(n).enumerate() {
                s[k * m + q] = col.iter().map(|&(i, v)| v * xk[i]).sum();
            }
        }
        s
    }

    /// W = L⁻¹ P B for the sparse columns `cols` of B (caller's
    /// numbering), on the rows of their elimination-tree paths only
    /// (`partial`); None on faer's simplicial factor, which has no
    /// supernodes to prune.
    ///
    /// # Panics
    /// Before a successful factorisation, or with an equation out of range.
    pub fn forward_columns(&self, cols: &[Vec<(usize, f64)>]) -> Option<ForwardColumns> {
        assert!(self.factored, "forward_columns before a factorisation");
        let l = layout(&self.structure)?;
        let inv = match &self.structure {
            Structure::Nodes(s) => Some(&s.perm_inv[..]),
            Structure::Faer(f) => f.perm().map(|p| p.arrays().1),
        };
        Some(partial::forward_columns(
            l,
            &self.l_values,
            inv,
            cols,
            self.par,
        ))
    }

    /// S = Wᵀ W of kept forward columns (m × m, column-major, their
    /// columns' order), with this factor's threads.
    pub fn gram(&self, w: &ForwardColumns) -> Vec<f64> {
        w.gram()
    }

    /// The forward sweep y = L⁻¹ P b of the `ncols` right-hand sides in
    /// `rhs` (caller's numbering in, pivot order out), in place: with
    /// [`ForwardColumns::dot`], Bᵀ A⁻¹ b = Wᵀ y without the backward
    /// sweep. False (and `rhs` untouched) on faer's simplicial factor.
    ///
    /// # Panics
    /// Before a successful factorisation.
    pub fn forward_in_place(&self, rhs: &mut [f64], ncols: usize) -> bool {
        self.sweep(rhs, ncols, solve::Sweeps::Forward)
    }

    /// The backward sweep x = Pᵀ L⁻ᵀ y of the `ncols` columns in `rhs`
    /// (pivot order in, caller's numbering out), in place: it finishes
    /// the solve that [`Self::forward_in_place`] began. False (and `rhs`
    /// untouched) on faer's simplicial factor.
    ///
    /// # Panics
    /// Before a successful factorisation.
    pub fn backward_in_place(&self, rhs: &mut [f64], ncols: usize) -> bool {
        self.sweep(rhs, ncols, solve::Sweeps::Backward)
    }

    /// The `sweeps` of the supernodal solve on `rhs`; false (and `rhs`
    /// untouched) on faer's simplicial factor.
    fn sweep(&self, rhs: &mut [f64], ncols: usize, sweeps: solve::Sweeps) -> bool {
        assert!(self.factored, "solve before a successful factorisation");
        let n = self.pattern.n;
        assert_eq!(rhs.len(), n * ncols);
        let Some(l) = layout(&self.structure) else {
            return false;
        };
        let identity: Vec<usize>;
        let perm = match self.perm_fwd() {
            Some(p) => p,
            None => {
                identity = (0..n).collect();
                &identity
            }
        };
        solve::sweep_in_place(l, &self.l_values, perm, rhs, ncols, sweeps, self.par);
        true
    }

    /// Frees the f64 factor (its values) and marks the system not
    /// factorised, so that no solve can use values of an older matrix.
    pub fn release(&mut self) {
        self.l_values = Vec::new();
        self.factored = false;
    }

    /// Equations ordered last ([`AnalysisOptions::last_nodes`]).
    pub fn n_last(&self) -> usize {
        self.n_last
    }

    /// The equations of the trailing block, in the caller's numbering, in
    /// their pivot order.
    pub fn last_equations(&self) -> Vec<usize> {
        let n = self.pattern.n;
        match self.perm_fwd() {
            Some(p) => p[n - self.n_last..].to_vec(),
            None => (n - self.n_last..n).collect(),
        }
    }

    /// The trailing diagonal block L₂₂ of the factor (the last
    /// [`n_last`](Self::n_last) pivots), dense lower triangular,
    /// column-major m×m, rows and columns in the order of
    /// [`last_equations`](Self::last_equations). With P A Pᵀ = L Lᵀ and the
    /// trailing equations c last, L₂₂ L₂₂ᵀ is the Schur complement
    /// A_cc − A_ci A_ii⁻¹ A_ic, so (A⁻¹)_cc = (L₂₂ L₂₂ᵀ)⁻¹.
    ///
    /// # Panics
    /// Before a successful factorisation.
    pub fn trailing_block(&self) -> Vec<f64> {
        assert!(self.factored, "trailing block before a factorisation");
        let l = layout(&self.structure).expect("a trailing block forces the supernodal factor");
        solve::trailing_block(l, &self.l_values, self.n_last)
    }
}

/// A single-precision copy of a factorisation (f32 values of L on the
/// same symbolic structure): half the factor's memory, for solves whose
/// accuracy is restored in double precision (iterative refinement, or
/// conjugate gradients preconditioned by it).
pub struct SingleFactor {
    l_values: Vec<f32>,
}

impl SingleFactor {
    /// Bytes of the stored factor values.
    pub fn bytes(&self) -> usize {
        4 * self.l_values.len()
    }
}

impl SparseCholesky {
    /// Factorises `values` (the analysed pattern's upper triangle, f64)
    /// rounded to f32, with faer's numeric loop on the same symbolic
    /// structure. Needs faer's structure ([`Numeric::Faer`]); the
    /// tree-parallel loop has no f32 path ([`FactorError::Unsupported`]).
    /// A pivot that is not positive in f32 (κ·2⁻²⁴ near 1) is
    /// [`FactorError::NonPositivePivot`]. The memory is checked first.
    pub fn factorize_single(
        &self,
        values: &[f64],
    ) -> std::result::Result<SingleFactor, FactorError> {
        assert_eq!(values.len(), self.pattern.row_idx.len());
        let n = self.pattern.n;
        let symbolic = match (&self.plan, &self.structure) {
            (None, Structure::Faer(s)) => s,
            _ => {
                return Err(FactorError::Unsupported {
                    what: "a single-precision factor of the tree-parallel loop",
                })
            }
        };
        // f32 values of L, half the bytes; the scratch (faer's permuted
        // copy of A with its indices, and the f32 copy of the values) is
        // still about 16 bytes per entry of A.
        let half = FactorStats {
            stored_l: self.stats.stored_l.div_ceil(2),
            ..self.stats
        };
        check_memory(&half)?;
        let v32: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                n,
                n,
                &self.pattern.col_ptr,
                None,
                &self.pattern.row_idx,
            ),
            &v32[..],
        );
        let mut l_values = vec![0.0f32; self.stats.stored_l];
        let req = symbolic.factorize_numeric_llt_scratch::<f32>(self.par, Default::default());
        let mut mem = MemBuffer::new(req);
        let stack = MemStack::new(&mut mem);
        symbolic
            .factorize_numeric_llt(
                &mut l_values,
                a,
                Side::Upper,
                LltRegularization::default(),
                self.par,
                stack,
                Default::default(),
            )
            .map_err(
                |LltError::NonPositivePivot { index }| FactorError::NonPositivePivot {
                    equation: self
                        .perm_fwd()
                        .and_then(|p| p.get(index).copied())
                        .unwrap_or(index),
                },
            )?;
        Ok(SingleFactor { l_values })
    }

    /// x ≈ A⁻¹ b with the single-precision factor, in place (`rhs` is f64,
    /// rounded to f32 for the triangular solves and back).
    pub fn solve_single(&self, f: &SingleFactor, rhs: &mut [f64]) {
        let n = self.pattern.n;
        assert_eq!(rhs.len(), n);
        let Structure::Faer(symbolic) = &self.structure else {
            unreachable!("a single factor needs faer's structure")
        };
        let mut x: Vec<f32> = rhs.iter().map(|&v| v as f32).collect();
        let llt = LltRef::<'_, usize, f32>::new(symbolic, &f.l_values);
        let req = symbolic.solve_in_place_scratch::<f32>(1, self.par);
        let mut mem = MemBuffer::new(req);
        let stack = MemStack::new(&mut mem);
        let m = MatMut::from_column_major_slice_mut(&mut x[..], n, 1);
        llt.solve_in_place_with_conj(Conj::No, m, self.par, stack);
        for (r, v) in rhs.iter_mut().zip(x) {
            *r = v as f64;
        }
    }
}

/// The supernodal layout of a structure; `None` for faer's simplicial one.
fn layout(s: &Structure) -> Option<&dyn Layout> {
    match s {
        Structure::Nodes(s) => Some(s),
        Structure::Faer(f) => match f.raw() {
            SymbolicCholeskyRaw::Supernodal(ss) => Some(ss),
            SymbolicCholeskyRaw::Simplicial(_) => None,
        },
    }
}

/// nnz(L) and the operation count of faer's simplicial structure.
fn simplicial_count(symbolic: &SymbolicCholesky<usize>) -> (usize, f64) {
    let SymbolicCholeskyRaw::Simplicial(s) = symbolic.raw() else {
        unreachable!("called for the simplicial structure");
    };
    let cp = s.col_ptr();
    let mut flops = 0.0;
    for j in 0..s.nrows() {
        let c = (cp[j + 1] - cp[j]) as f64;
        flops += c * c;
    }
    (s.len_val(), flops)
}

/// Refuses a factorisation whose predicted memory exceeds what is
/// available (Linux MemAvailable; unchecked where it cannot be read).
fn check_memory(stats: &FactorStats) -> std::result::Result<(), FactorError> {
    let need = stats.predicted_factor_bytes();
    match crate::memory::available_bytes() {
        Some(avail) if need > avail => Err(FactorError::TooLarge {
            need_bytes: need,
            available_bytes: avail,
        }),
        _ => Ok(()),
    }
}

/// A failed numeric factorisation.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FactorError {
    /// The pivot of `equation` (caller's numbering) was not positive: the
    /// matrix is not positive definite.
    NonPositivePivot {
        /// Equation of the pivot.
        equation: usize,
    },
    /// The factor would need more memory than is available.
    TooLarge {
        /// Predicted bytes ([`FactorStats::predicted_factor_bytes`]).
        need_bytes: u64,
        /// Bytes available.
        available_bytes: u64,
    },
    /// The structure has no such factorisation.
    Unsupported {
        /// What was asked.
        what: &'static str,
    },
}

impl From<Ordering> for AnalysisOptions {
    fn from(ordering: Ordering) -> Self {
        AnalysisOptions {
            ordering,
            ..Default::default()
        }
    }
}
