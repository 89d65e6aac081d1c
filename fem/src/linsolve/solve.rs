//! Operations on a supernodal factor in a [`Layout`]: the triangular
//! solves L Lᵀ x = b for several right-hand sides, the trailing diagonal
//! block, and the fill and operation counts.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, MatRef, Par};

use super::symbolic::Layout;

/// The diagonal block (w×w) and the rows below it of supernode s.
fn blocks<'a>(ss: &dyn Layout, l: &'a [f64], s: usize) -> (MatRef<'a, f64>, MatRef<'a, f64>) {
    let (b, e) = (ss.begin()[s], ss.end()[s]);
    let w = e - b;
    let below = ss.row_ptr()[s + 1] - ss.row_ptr()[s];
    let blk =
        MatRef::from_column_major_slice(&l[ss.val_ptr()[s]..ss.val_ptr()[s + 1]], w + below, w);
    blk.split_at_row(w)
}

/// The rows of x (column-major, leading dimension `ld`, `ncols` columns)
/// that one supernode's forward step works on: its own from `row`.
struct Step<'a> {
    x: &'a mut [f64],
    ld: usize,
    ncols: usize,
    row: usize,
}

/// One supernode's forward step: x_s ← L_ss⁻¹ x_s on its own rows, then
/// x[target(r)] −= (L_bs x_s)_r for every row r of its pattern `pat`.
fn forward_step(
    (top, bot): (MatRef<'_, f64>, MatRef<'_, f64>),
    st: Step<'_>,
    pat: &[usize],
    target: impl Fn(usize) -> usize,
    tmp: &mut Vec<f64>,
    par: Par,
) {
    let (ld, ncols) = (st.ld, st.ncols);
    let mut xm = MatMut::from_column_major_slice_mut(st.x, ld, ncols);
    let mut xs = xm.rb_mut().subrows_mut(st.row, top.nrows());
    solve_lower_triangular_in_place(top, xs.rb_mut(), par);
    if pat.is_empty() {
        return;
    }
    let p = pat.len();
    tmp.resize(p * ncols, 0.0);
    let t = MatMut::from_column_major_slice_mut(&mut tmp[..p * ncols], p, ncols);
    matmul(t, Accum::Replace, bot, xs.rb(), 1.0, par);
    for c in 0..ncols {
        let xc = &mut st.x[c * ld..(c + 1) * ld];
        for (&r, &v) in pat.iter().zip(&tmp[c * p..(c + 1) * p]) {
            xc[target(r)] -= v;
        }
    }
}

/// Work (w·(w + rows)·ncols) below which a supernode's dense kernels run
/// on one thread: waking the pool costs more than it saves.
const PARALLEL_STEP_WORK: usize = 1 << 20;

/// The dense kernels' parallelism for one supernode's step.
fn step_par(w: usize, below: usize, ncols: usize, par: Par) -> Par {
    if w * (w + below) * ncols > PARALLEL_STEP_WORK {
        par
    } else {
        Par::Seq
    }
}

/// Solves P A Pᵀ = L Lᵀ for the `ncols` right-hand sides in `rhs`
/// (column-major n × ncols, the caller's numbering), in place:
/// x = Pᵀ L⁻ᵀ L⁻¹ P b, one supernode after the other (forward, then
/// backward). `perm_fwd[new] = old`. Several right-hand sides are split
/// between the threads of `par`, each group solved on one thread with
/// sequential kernels (every column's arithmetic is independent of the
/// others, so the split only changes which thread reads the factor); a
/// single one uses `par` inside the large supernodes' kernels.
pub(crate) fn solve_in_place(
    ss: &dyn Layout,
    l: &[f64],
    perm_fwd: &[usize],
    rhs: &mut [f64],
    ncols: usize,
    par: Par,
) {
    let n = ss.n();
    assert_eq!(rhs.len(), n * ncols);
    let threads = par.degree().min(ncols);
    if threads > 1 && n > 0 {
        use rayon::prelude::*;
        let per = ncols.div_ceil(threads);
        rhs.par_chunks_mut(n * per)
            .for_each(|chunk| solve_in_place(ss, l, perm_fwd, chunk, chunk.len() / n, Par::Seq));
        return;
    }
    let mut x = vec![0.0; n * ncols];
    for c in 0..ncols {
        let (xc, bc) = (&mut x[c * n..(c + 1) * n], &rhs[c * n..(c + 1) * n]);
        for (xi, &old) in xc.iter_mut().zip(perm_fwd) {
            *xi = bc[old];
        }
    }
    let mut tmp = Vec::new();
    for s in 0..ss.n_super() {
        let b = ss.begin()[s];
        let pat = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
        let step = Step {
            x: &mut x,
            ld: n,
            ncols,
            row: b,
        };
        let p_s = step_par(ss.end()[s] - b, pat.len(), ncols, par);
        forward_step(blocks(ss, l, s), step, pat, |r| r, &mut tmp, p_s);
    }
    for s in (0..ss.n_super()).rev() {
        let (b, e) = (ss.begin()[s], ss.end()[s]);
        let pat = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
        let (top, bot) = blocks(ss, l, s);
        let p = pat.len();
        tmp.resize(p * ncols, 0.0);
        for c in 0..ncols {
            let xc = &x[c * n..(c + 1) * n];
            for (t, &r) in tmp[c * p..(c + 1) * p].iter_mut().zip(pat) {
                *t = xc[r];
            }
        }
        let mut xm = MatMut::from_column_major_slice_mut(&mut x, n, ncols);
        let mut xs = xm.rb_mut().subrows_mut(b, e - b);
        let p_s = step_par(e - b, p, ncols, par);
        if p > 0 {
            let g = MatRef::from_column_major_slice(&tmp[..p * ncols], p, ncols);
            matmul(xs.rb_mut(), Accum::Add, bot.transpose(), g, -1.0, p_s);
        }
        solve_upper_triangular_in_place(top.transpose(), xs, p_s);
    }
    for c in 0..ncols {
        let (xc, bc) = (&x[c * n..(c + 1) * n], &mut rhs[c * n..(c + 1) * n]);
        for (&xi, &old) in xc.iter().zip(perm_fwd) {
            bc[old] = xi;
        }
    }
}

/// The trailing m×m diagonal block of the factor (its last m pivots),
/// dense lower triangular, column-major.
pub(crate) fn trailing_block(ss: &dyn Layout, l: &[f64], m: usize) -> Vec<f64> {
    let c0 = ss.n() - m;
    let mut l22 = vec![0.0; m * m];
    for s in 0..ss.n_super() {
        let (b, e) = (ss.begin()[s], ss.end()[s]);
        if e <= c0 {
            continue;
        }
        let w = e - b;
        let below = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
        let nr = w + below.len();
        let blk = &l[ss.val_ptr()[s]..ss.val_ptr()[s + 1]];
        for jj in 0..w {
            let j = b + jj;
            if j < c0 {
                continue;
            }
            let col = &mut l22[(j - c0) * m..(j - c0 + 1) * m];
            // The diagonal block: only its lower triangle is the factor.
            for ii in jj..w {
                col[b + ii - c0] = blk[ii + jj * nr];
            }
            // Rows below it lie after the supernode, hence in the block.
            for (k, &r) in below.iter().enumerate() {
                col[r - c0] = blk[w + k + jj * nr];
            }
        }
    }
    l22
}

/// nnz(L) (the lower trapezoids of the supernodes) and the operations of
/// one factorisation, Σ_j c_j² with c_j the count of column j.
pub(crate) fn count(ss: &dyn Layout) -> (usize, f64) {
    let mut nnz = 0usize;
    let mut flops = 0.0f64;
    for s in 0..ss.n_super() {
        let below = ss.row_ptr()[s + 1] - ss.row_ptr()[s];
        let width = ss.end()[s] - ss.begin()[s];
        for c in 0..width {
            let cnt = (width - c) + below;
            nnz += cnt;
            flops += (cnt as f64) * (cnt as f64);
        }
    }
    (nnz, flops)
}

/// S = Wᵀ W with W = L⁻¹ P B, for the sparse columns `cols` of B
/// (each a list of (equation in the caller's numbering, value)); with
/// P A Pᵀ = L Lᵀ this is Bᵀ A⁻¹ B, m×m column-major. `perm_inv[old] = new`.
///
/// Only the forward solve is needed, and it is pruned: column j of W is
/// zero outside the elimination-tree ancestors of the supernodes that hold
/// B's nonzeros (Gilbert 1994, "Predicting structure in sparse matrix
/// computations", SIAM J. Matrix Anal. Appl. 15:62), so the supernodes
/// off those paths are skipped and W is stored on the marked supernodes'
/// rows only. The supernodal etree: the parent of a supernode is the one
/// holding the first row below it.
pub(crate) fn forward_gram(
    ss: &dyn Layout,
    l: &[f64],
    perm_inv: Option<&[usize]>,
    cols: &[Vec<(usize, f64)>],
    par: Par,
) -> Vec<f64> {
    let (n, ns, m) = (ss.n(), ss.n_super(), cols.len());
    let (begin, end, row_ptr, rows) = (ss.begin(), ss.end(), ss.row_ptr(), ss.rows());
    let mut super_of = vec![0u32; n];
    for s in 0..ns {
        super_of[begin[s]..end[s]].fill(s as u32);
    }
    let parent = |s: usize| -> Option<usize> {
        (row_ptr[s + 1] > row_ptr[s]).then(|| super_of[rows[row_ptr[s]]] as usize)
    };
    let new_of = |old: usize| perm_inv.map_or(old, |p| p[old]);
    // Mark the ancestors of every supernode holding a nonzero of B.
    let mut marked = vec![false; ns];
    for &(i, _) in cols.iter().flatten() {
        let mut s = Some(super_of[new_of(i)] as usize);
        while let Some(t) = s.filter(|&t| !marked[t]) {
            marked[t] = true;
            s = parent(t);
        }
    }
    // Rows of W kept: the marked supernodes' columns, compactly.
    const NONE: usize = usize::MAX;
    let mut offset = vec![NONE; ns];
    let mut r_total = 0;
    for s in (0..ns).filter(|&s| marked[s]) {
        offset[s] = r_total;
        r_total += end[s] - begin[s];
    }
    let compact = |r: usize| {
        let s = super_of[r] as usize;
        offset[s] + (r - begin[s])
    };
    let mut x = vec![0.0; r_total * m];
    for (q, col) in cols.iter().enumerate() {
        for &(i, v) in col {
            x[q * r_total + compact(new_of(i))] += v;
        }
    }
    // The columns are independent: split them between the threads, each
    // group's forward solve on one thread (as in `solve_in_place`).
    let threads = par.degree().clamp(1, m);
    let per = m.div_ceil(threads);
    let forward = |xc: &mut [f64], kpar: Par| {
        let k = xc.len() / r_total;
        let mut tmp = Vec::new();
        for s in (0..ns).filter(|&s| marked[s]) {
            let w = end[s] - begin[s];
            let pat = &rows[row_ptr[s]..row_ptr[s + 1]];
            let step = Step {
                x: &mut *xc,
                ld: r_total,
                ncols: k,
                row: offset[s],
            };
            let p_s = step_par(w, pat.len(), k, kpar);
            forward_step(blocks(ss, l, s), step, pat, compact, &mut tmp, p_s);
        }
    };
    if threads > 1 && r_total > 0 {
        use rayon::prelude::*;
        x.par_chunks_mut(r_total * per)
            .for_each(|xc| forward(xc, Par::Seq));
    } else if r_total > 0 {
        forward(&mut x, par);
    }
    let mut s_mat = vec![0.0; m * m];
    let w_all = MatRef::from_column_major_slice(&x, r_total, m);
    let out = MatMut::from_column_major_slice_mut(&mut s_mat, m, m);
    matmul(out, Accum::Replace, w_all.transpose(), w_all, 1.0, par);
    s_mat
}
