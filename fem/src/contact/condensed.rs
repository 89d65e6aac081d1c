//! The condensed contact system: the entries S_jk = G_j K̂⁻¹ G_kᵀ of the
//! constraint rows, and the recovery of the displacement.
//!
//! # Where S comes from
//! With P K̂ Pᵀ = L Lᵀ, S = G K̂⁻¹ Gᵀ = Wᵀ W with W = L⁻¹ P Gᵀ: a forward
//! solve and a Gram product, no backward solve. Two ways, chosen by
//! [`Condensation`]:
//! - forward solve (the default): column j of W is nonzero only on the
//!   elimination-tree ancestors of row j's DOFs, so the forward solve of
//!   all candidate rows together visits only those supernodes
//!   (`SparseCholesky::forward_columns`); the factor keeps the plain METIS
//!   ordering, and W is kept for the loads' one-solve recovery
//!   (`super::solver`).
//! - trailing block: the candidate rows touch only the DOFs c that the
//!   factorisation orders last. With c last, (K̂⁻¹)_cc = (L₂₂ L₂₂ᵀ)⁻¹, so
//!   W = L₂₂⁻¹ G_cᵀ is a dense triangular solve on the trailing block of
//!   the factor (the Cholesky factor of the Schur complement of K̂ on c;
//!   e.g. Davis, Direct Methods for Sparse Linear Systems, SIAM 2006, §4).
//!   Ordering c last costs fill.
//!
//! A row outside the candidates that a solution would violate gets its
//! column K̂⁻¹ G_kᵀ from a full solve (batched), and S_jk = G_j (K̂⁻¹ G_kᵀ)
//! for every row j: slower, equally exact.

use super::enforcement::Condensation;
use crate::error::Result;
use crate::linsolve::{gram, lower_solve, ForwardColumns};
use crate::system::ReducedSystem;

/// Columns K̂⁻¹ G_kᵀ of non-candidate rows solved together (multi-RHS
/// triangular solves run at dense-matrix speed: measured on the default
/// scene, 128 columns cost about as much as 25 single solves).
const COLUMN_BATCH: usize = 128;

/// A row: (free index, coefficient) pairs.
pub(crate) type SparseRow = Vec<(usize, f64)>;

/// G_j x for a sparse row.
pub(crate) fn dot_sparse(row: &[(usize, f64)], x: &[f64]) -> f64 {
    row.iter().map(|&(i, c)| c * x[i]).sum()
}

const NONE: usize = usize::MAX;

/// The known entries of S.
pub(crate) struct Condensed {
    /// Position of each row in the candidate block, or NONE.
    cand_pos: Vec<usize>,
    /// S on the candidates (n_cand × n_cand, column-major).
    s_cc: Vec<f64>,
    n_cand: usize,
    /// Slot of each row among the rows with a solved column, or NONE.
    slot: Vec<usize>,
    /// For each solved row k, S_jk for every row j.
    cols: Vec<Vec<f64>>,
    /// W = L⁻¹ P G_cᵀ on the candidates (forward-solve condensation on a
    /// supernodal factor), kept so that a load needs one solve.
    fwd: Option<ForwardColumns>,
}

impl Condensed {
    /// S on the candidate rows, formed as `how` says. With
    /// [`Condensation::TrailingBlock`] the candidates' DOFs must all be
    /// among the trailing equations of `sys` (their free indices in pivot
    /// order are `sys.last_equations()`).
    pub(crate) fn new(
        sys: &ReducedSystem,
        rows: &[SparseRow],
        candidates: &[usize],
        how: Condensation,
    ) -> Self {
        let nrows = rows.len();
        let mut cand_pos = vec![NONE; nrows];
        for (q, &j) in candidates.iter().enumerate() {
            cand_pos[j] = q;
        }
        let n_cand = candidates.len();
        let mut fwd = None;
        let s_cc = if n_cand == 0 {
            Vec::new()
        } else if how == Condensation::ForwardSolve {
            let cols: Vec<SparseRow> = candidates.iter().map(|&j| rows[j].clone()).collect();
            match sys.solver().forward_columns(&cols) {
                Some(w) => {
                    let s = sys.solver().gram(&w);
                    fwd = Some(w);
                    s
                }
                None => sys.solver().inverse_gram(&cols),
            }
        } else {
            let last = sys.last_equations();
            let m = last.len();
            let mut pos = vec![NONE; sys.n_free()];
            for (p, &i) in last.iter().enumerate() {
                pos[i] = p;
            }
            // W = L₂₂⁻¹ G_cᵀ, column q for candidate q.
            let mut w = vec![0.0; m * n_cand];
            for (q, &j) in candidates.iter().enumerate() {
                for &(i, c) in &rows[j] {
                    debug_assert!(pos[i] != NONE, "candidate row off the trailing block");
                    w[q * m + pos[i]] += c;
                }
            }
            let l22 = sys.trailing_block();
            lower_solve(&l22, m, &mut w, n_cand);
            drop(l22);
            gram(&w, m, n_cand)
        };
        Condensed {
            cand_pos,
            s_cc,
            n_cand,
            slot: vec![NONE; nrows],
            cols: Vec::new(),
            fwd,
        }
    }

    /// The kept W, to be spoiled by the tests of the recovery's fallback.
    #[cfg(test)]
    pub(crate) fn forward_mut_for_test(&mut self) -> Option<&mut ForwardColumns> {
        self.fwd.as_mut()
    }

    /// The kept W on the candidates, while it describes every tracked row
    /// (no row outside the candidates has a solved column yet): then a
    /// load's gaps on the tracked rows are Wᵀ y with y = L⁻¹ P b.
    pub(crate) fn forward(&self) -> Option<&ForwardColumns> {
        self.fwd.as_ref().filter(|_| self.cols.is_empty())
    }

    /// Position of row j among the candidates (the columns of W).
    pub(crate) fn candidate_position(&self, j: usize) -> Option<usize> {
        (self.cand_pos[j] != NONE).then_some(self.cand_pos[j])
    }

    /// True when S_jk is known for every row j.
    pub(crate) fn known(&self, k: usize) -> bool {
        self.cand_pos[k] != NONE || self.slot[k] != NONE
    }

    /// True when the gap of row j can be computed from S for unknowns
    /// that are all known rows: j is a candidate or has a solved column.
    pub(crate) fn tracked(&self, j: usize) -> bool {
        self.known(j)
    }

    /// S_jk for a known row k (or a known row j), symmetrised where both
    /// solved columns exist.
    pub(crate) fn entry(&self, j: usize, k: usize) -> f64 {
        let (pj, pk) = (self.cand_pos[j], self.cand_pos[k]);
        if pj != NONE && pk != NONE {
            return self.s_cc[pk * self.n_cand + pj];
        }
        match (self.slot[j], self.slot[k]) {
            (NONE, NONE) => panic!("S entry of two rows without columns"),
            (sj, NONE) => self.cols[sj][k],
            (NONE, sk) => self.cols[sk][j],
            (sj, sk) => 0.5 * (self.cols[sk][j] + self.cols[sj][k]),
        }
    }

    /// Solves the columns K̂⁻¹ G_kᵀ of the rows of `need` that are not
    /// known yet (in batches) and keeps S_jk for every row j. Returns the
    /// linear solves done.
    pub(crate) fn ensure(
        &mut self,
        sys: &ReducedSystem,
        rows: &[SparseRow],
        need: &[usize],
    ) -> Result<usize> {
        let new: Vec<usize> = need.iter().copied().filter(|&k| !self.known(k)).collect();
        let n = sys.n_free();
        let mut solves = 0;
        for chunk in new.chunks(COLUMN_BATCH) {
            let m = chunk.len();
            let mut x = vec![0.0; n * m];
            for (c, &k) in chunk.iter().enumerate() {
                for &(i, v) in &rows[k] {
                    x[c * n + i] = v;
                }
            }
            sys.solve_reduced(&mut x, m)?;
            solves += m;
            for (c, &k) in chunk.iter().enumerate() {
                let col = &x[c * n..(c + 1) * n];
                self.slot[k] = self.cols.len();
                self.cols
                    .push(rows.iter().map(|r| dot_sparse(r, col)).collect());
            }
        }
        Ok(solves)
    }

    /// Rows with a column solved in full.
    pub(crate) fn n_solved_columns(&self) -> usize {
        self.cols.len()
    }
}
