//! The pruned forward solve W = L⁻¹ P B of sparse columns B, kept for
//! the contact condensation: S = Bᵀ A⁻¹ B = Wᵀ W, and, for a right-hand
//! side b with y = L⁻¹ P b, Bᵀ A⁻¹ b = Wᵀ y, so that a load needs one
//! forward and one backward sweep.
//!
//! Column j of W is zero outside the elimination-tree ancestors of the
//! supernodes that hold column j of B (Gilbert 1994, "Predicting
//! structure in sparse matrix computations", SIAM J. Matrix Anal. Appl.
//! 15:62). W is stored on the rows of the union of all columns' paths
//! only. The columns are sorted by their first supernode (the factor is
//! postordered, so neighbours share subtrees) and marked in groups of
//! [`GROUP`] with the supernodes of their paths. At each supernode, the
//! runs of consecutive groups whose paths cross it are solved as one
//! block of columns, and only those: skipping a supernode whose rows are
//! zero in a group changes no value. The supernodes below the top
//! separators (those on the paths of fewer than half of the groups) are
//! solved first, then the top ones; each pass shares the columns out
//! between the threads in spans of whole groups of about equal work.

use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::{Accum, MatMut, MatRef, Par};

use super::solve::{blocks, forward_step, step_par, Step};
use super::symbolic::Layout;

/// Columns marked together with the supernodes of their paths. Measured
/// on the default scene's 285 candidate rows (pair-quarter TET10, 212,625
/// DOFs; flop counts of the forward steps): the union of all paths costs
/// 3.7e10 flops, groups of 16 1.8e10, groups of 32 2.2e10, each column on
/// its own path 1.4e10. Smaller groups skip more; the runs of consecutive
/// groups keep the dense kernels wide. The whole condensation there took
/// a median 0.62 s with groups of 8, 0.64-0.68 s with 16 and 0.73 s with
/// 32 (2026-12-24, 6-8 interleaved runs each; 8 against 16 was faster in
/// 10 of 14, an edge inside the noise, so 16 stays).
const GROUP: usize = 16;

/// The supernodal elimination tree of a layout: the supernode of every
/// pivot; the parent of a supernode is the one holding its first row
/// below the diagonal block.
struct Etree<'a> {
    ss: &'a dyn Layout,
    super_of: Vec<u32>,
}

impl<'a> Etree<'a> {
    fn new(ss: &'a dyn Layout) -> Self {
        let mut super_of = vec![0u32; ss.n()];
        for s in 0..ss.n_super() {
            super_of[ss.begin()[s]..ss.end()[s]].fill(s as u32);
        }
        Etree { ss, super_of }
    }

    fn parent(&self, s: usize) -> Option<usize> {
        let (rp, rows) = (self.ss.row_ptr(), self.ss.rows());
        (rp[s + 1] > rp[s]).then(|| self.super_of[rows[rp[s]]] as usize)
    }

    /// Marks the supernodes on the path from pivot `r`'s to the root.
    fn mark_path(&self, r: usize, marked: &mut [bool]) {
        let mut s = Some(self.super_of[r] as usize);
        while let Some(t) = s.filter(|&t| !marked[t]) {
            marked[t] = true;
            s = self.parent(t);
        }
    }
}

/// W = L⁻¹ P B for sparse columns B, on the rows of its paths.
#[derive(Clone, Debug)]
pub struct ForwardColumns {
    /// rows.len() × m, column-major, in the sorted column order.
    w: Vec<f64>,
    /// The pivot of each stored row.
    rows: Vec<usize>,
    /// Stored column of each of the caller's columns.
    pos: Vec<usize>,
    /// The threads of the products with W.
    par: Par,
    /// Equations of the factor (the length of each vector y).
    n: usize,
}

impl ForwardColumns {
    /// Scales every stored entry by `factor`: a W that no longer equals
    /// L⁻¹ P Gᵀ, for the tests of the recovery's fallback.
    #[cfg(test)]
    pub(crate) fn scale_for_test(&mut self, factor: f64) {
        self.w.iter_mut().for_each(|x| *x *= factor);
    }

    /// Number of columns.
    pub fn n_cols(&self) -> usize {
        self.pos.len()
    }

    /// S = Wᵀ W (m × m, column-major, the caller's column order).
    pub(crate) fn gram(&self) -> Vec<f64> {
        let par = self.par;
        let (r, m) = (self.rows.len(), self.pos.len());
        let mut sorted = vec![0.0; m * m];
        if r > 0 && m > 0 {
            let w = MatRef::from_column_major_slice(&self.w, r, m);
            let out = MatMut::from_column_major_slice_mut(&mut sorted, m, m);
            // The lower triangle only (S is symmetric): half the products
            // (on the default scene 0.06-0.08 s against 0.13-0.14 s).
            triangular::matmul(
                out,
                BlockStructure::TriangularLower,
                Accum::Replace,
                w.transpose(),
                BlockStructure::Rectangular,
                w,
                BlockStructure::Rectangular,
                1.0,
                par,
            );
        }
        // Entry (a, b) of the sorted S, from its lower triangle.
        let at = |a: usize, b: usize| sorted[a.min(b) * m + a.max(b)];
        let mut s = vec![0.0; m * m];
        for (qb, &b) in self.pos.iter().enumerate() {
            for (qa, &a) in self.pos.iter().enumerate() {
                s[qb * m + qa] = at(a, b);
            }
        }
        s
    }

    /// W_qᵀ y_c for every column q (caller's order) and each of the `k`
    /// vectors y_c in `y` (pivot order, n × k column-major, e.g. forward
    /// sweeps): m × k, column-major. One matrix product, so W is read
    /// once for all k.
    ///
    /// # Panics
    /// If `y` does not hold k vectors of the factor's n equations.
    pub fn dot(&self, y: &[f64], k: usize) -> Vec<f64> {
        let (r, m, n) = (self.rows.len(), self.pos.len(), self.n);
        assert_eq!(y.len(), n * k, "W^T Y: y must hold {k} vectors of {n}");
        let mut yr = vec![0.0; r * k];
        for c in 0..k {
            for (t, &i) in yr[c * r..(c + 1) * r].iter_mut().zip(&self.rows) {
                *t = y[c * n + i];
            }
        }
        let mut sorted = vec![0.0; m * k];
        if r > 0 && m > 0 && k > 0 {
            let w = MatRef::from_column_major_slice(&self.w, r, m);
            let yr = MatRef::from_column_major_slice(&yr, r, k);
            let out = MatMut::from_column_major_slice_mut(&mut sorted, m, k);
            matmul(out, Accum::Replace, w.transpose(), yr, 1.0, self.par);
        }
        let mut out = vec![0.0; m * k];
        for c in 0..k {
            for (q, &p) in self.pos.iter().enumerate() {
                out[c * m + q] = sorted[c * m + p];
            }
        }
        out
    }

    /// y_c += W z_c for each of the `k` coefficient vectors z_c in `z`
    /// (m × k column-major, the caller's column order) and vectors y_c in
    /// `y` (pivot order, n × k column-major). One matrix product.
    ///
    /// # Panics
    /// If `z` does not hold k vectors of m or `y` k vectors of n.
    pub fn add_to(&self, z: &[f64], k: usize, y: &mut [f64]) {
        let (r, m, n) = (self.rows.len(), self.pos.len(), self.n);
        assert_eq!(z.len(), m * k, "W Z: z must hold {k} vectors of {m}");
        assert_eq!(y.len(), n * k, "W Z: y must hold {k} vectors of {n}");
        if r == 0 || m == 0 || k == 0 {
            return;
        }
        let mut zs = vec![0.0; m * k];
        for c in 0..k {
            for (q, &p) in self.pos.iter().enumerate() {
                zs[c * m + p] = z[c * m + q];
            }
        }
        let mut acc = vec![0.0; r * k];
        let w = MatRef::from_column_major_slice(&self.w, r, m);
        let zs = MatRef::from_column_major_slice(&zs, m, k);
        let out = MatMut::from_column_major_slice_mut(&mut acc, r, k);
        matmul(out, Accum::Replace, w, zs, 1.0, self.par);
        for c in 0..k {
            for (&i, a) in self.rows.iter().zip(&acc[c * r..(c + 1) * r]) {
                y[c * n + i] += a;
            }
        }
    }
}

/// W = L⁻¹ P B for the sparse columns `cols` of B (each a list of
/// (equation in the caller's numbering, value)); `perm_inv[old] = new`.
pub(crate) fn forward_columns(
    ss: &dyn Layout,
    l: &[f64],
    perm_inv: Option<&[usize]>,
    cols: &[Vec<(usize, f64)>],
    par: Par,
) -> ForwardColumns {
    let (ns, m) = (ss.n_super(), cols.len());
    if m == 0 {
        return ForwardColumns {
            w: Vec::new(),
            rows: Vec::new(),
            pos: Vec::new(),
            par,
            n: ss.n(),
        };
    }
    let (begin, end) = (ss.begin(), ss.end());
    let tree = Etree::new(ss);
    let new_of = |old: usize| perm_inv.map_or(old, |p| p[old]);
    let first = |q: usize| cols[q].iter().map(|&(i, _)| tree.super_of[new_of(i)]).min();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by_key(|&q| first(q));
    let group_marks: Vec<Vec<bool>> = order
        .chunks(GROUP)
        .map(|grp| {
            let mut own = vec![false; ns];
            for &(i, _) in grp.iter().flat_map(|&q| &cols[q]) {
                tree.mark_path(new_of(i), &mut own);
            }
            own
        })
        .collect();
    let mut count = vec![0usize; ns];
    for gm in &group_marks {
        count
            .iter_mut()
            .zip(gm)
            .for_each(|(c, &g)| *c += g as usize);
    }
    // Rows of W kept: the marked supernodes' pivots, compactly.
    const NONE: usize = usize::MAX;
    let mut offset = vec![NONE; ns];
    let mut rows = Vec::new();
    for s in (0..ns).filter(|&s| count[s] > 0) {
        offset[s] = rows.len();
        rows.extend(begin[s]..end[s]);
    }
    let r_total = rows.len();
    let mut pos = vec![0; m];
    for (c, &q) in order.iter().enumerate() {
        pos[q] = c;
    }
    if r_total == 0 {
        return ForwardColumns {
            w: Vec::new(),
            rows,
            pos,
            par,
            n: ss.n(),
        };
    }
    let compact = |r: usize| {
        let s = tree.super_of[r] as usize;
        offset[s] + (r - begin[s])
    };
    // The columns are scattered on the factor's threads: the scatter is
    // W's first touch, whose page faults (the kernel's zeroing of fresh
    // memory) cost more than the writes themselves.
    let mut w = vec![0.0; r_total * m];
    let scatter = |(col, &q): (&mut [f64], &usize)| {
        for &(i, v) in &cols[q] {
            col[compact(new_of(i))] += v;
        }
    };
    if par.degree() > 1 {
        use rayon::prelude::*;
        w.par_chunks_mut(r_total)
            .zip(order.par_iter())
            .for_each(scatter);
    } else {
        w.chunks_mut(r_total).zip(order.iter()).for_each(scatter);
    }
    let n_groups = group_marks.len();
    let top: Vec<bool> = count.iter().map(|&c| c > 0 && 2 * c >= n_groups).collect();
    let threads = par.degree().clamp(1, n_groups);
    let ctx = Paths {
        ss,
        l,
        group_marks: &group_marks,
        offset: &offset,
        compact: &compact,
        r_total,
    };
    // Below the top, then the top: each a pass over the supernodes it
    // admits, in postorder, with the columns shared out between the
    // threads in spans of whole groups of about equal work.
    let below = |s: usize| count[s] > 0 && !top[s];
    ctx.solve(&mut w, &below, threads, par);
    ctx.solve(&mut w, &|s| top[s], threads, par);
    ForwardColumns {
        w,
        rows,
        pos,
        par,
        n: ss.n(),
    }
}

/// What the passes of [`forward_columns`] share.
struct Paths<'a> {
    ss: &'a dyn Layout,
    l: &'a [f64],
    /// Per group of [`GROUP`] columns, the supernodes of its paths.
    group_marks: &'a [Vec<bool>],
    /// Per supernode, its first row of W (if stored).
    offset: &'a [usize],
    /// The row of W of a pivot.
    compact: &'a (dyn Fn(usize) -> usize + Sync),
    /// Rows of W.
    r_total: usize,
}

impl Paths<'_> {
    /// The forward steps at the supernodes `visit` admits, in postorder,
    /// for the columns of W: on `threads` threads, each with a span of
    /// whole groups of about equal work at those supernodes.
    ///
    /// Measured on the default scene (285 columns, 18 groups; the median
    /// of 8 repeats in one process): the pass below the top took 0.18-0.20
    /// s this way, against 0.27-0.30 s with each group a task of its own
    /// (whose steps are only 16 columns wide); one pass over all the
    /// supernodes, top included, took 0.51 s against 0.48 s for the two.
    fn solve(
        &self,
        w: &mut [f64],
        visit: &(dyn Fn(usize) -> bool + Sync),
        threads: usize,
        par: Par,
    ) {
        let (ss, r_total) = (self.ss, self.r_total);
        let ns = ss.n_super();
        let work = |s: usize| {
            let (c, h) = (
                ss.end()[s] - ss.begin()[s],
                ss.row_ptr()[s + 1] - ss.row_ptr()[s],
            );
            (c * (c + 2 * h)) as f64
        };
        let group_work: Vec<f64> = self
            .group_marks
            .iter()
            .map(|gm| (0..ns).filter(|&s| gm[s] && visit(s)).map(work).sum())
            .collect();
        let spans = balanced_spans(&group_work, threads);
        if spans.len() < 2 {
            return self.solve_span((0, self.group_marks.len()), w, visit, par);
        }
        let m = w.len() / r_total;
        let mut chunks = Vec::with_capacity(spans.len());
        let mut rest = w;
        for &(g0, g1) in &spans {
            let cols = (g1 * GROUP).min(m) - g0 * GROUP;
            let (head, tail) = rest.split_at_mut(cols * r_total);
            chunks.push(((g0, g1), head));
            rest = tail;
        }
        use rayon::prelude::*;
        chunks
            .into_par_iter()
            .for_each(|(span, xc)| self.solve_span(span, xc, visit, Par::Seq));
    }

    /// The forward steps of the groups [g0, g1), whose columns `xc` holds,
    /// at the supernodes `visit` admits: at each, every run of consecutive
    /// groups whose paths cross it as one block of columns.
    fn solve_span(
        &self,
        (g0, g1): (usize, usize),
        xc: &mut [f64],
        visit: &(dyn Fn(usize) -> bool + Sync),
        par: Par,
    ) {
        let (ss, r_total) = (self.ss, self.r_total);
        let ncols = xc.len() / r_total;
        let mut tmp = Vec::new();
        for s in (0..ss.n_super()).filter(|&s| visit(s)) {
            let pat = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
            let mut g = g0;
            while g < g1 {
                if !self.group_marks[g][s] {
                    g += 1;
                    continue;
                }
                let run = g;
                while g < g1 && self.group_marks[g][s] {
                    g += 1;
                }
                let (c0, c1) = ((run - g0) * GROUP, ((g - g0) * GROUP).min(ncols));
                let step = Step {
                    x: &mut xc[c0 * r_total..c1 * r_total],
                    ld: r_total,
                    ncols: c1 - c0,
                    row: self.offset[s],
                };
                let p_s = step_par(ss.end()[s] - ss.begin()[s], pat.len(), c1 - c0, par);
                forward_step(
                    blocks(ss, self.l, s),
                    step,
                    pat,
                    self.compact,
                    &mut tmp,
                    p_s,
                );
            }
        }
    }
}

/// Splits the items (with their work) into at most `parts` contiguous
/// spans [a, b) of about equal work: a span ends where the cumulative work
/// first reaches its share.
pub(super) fn balanced_spans(work: &[f64], parts: usize) -> Vec<(usize, usize)> {
    let total: f64 = work.iter().sum();
    let mut spans = Vec::with_capacity(parts);
    let (mut start, mut acc) = (0, 0.0);
    for (i, &w) in work.iter().enumerate() {
        acc += w;
        let share = total * (spans.len() + 1) as f64 / parts as f64;
        if acc >= share && spans.len() + 1 < parts && i + 1 < work.len() {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < work.len() {
        spans.push((start, work.len()));
    }
    spans
}
