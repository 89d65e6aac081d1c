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
pub(super) fn blocks<'a>(
    ss: &dyn Layout,
    l: &'a [f64],
    s: usize,
) -> (MatRef<'a, f64>, MatRef<'a, f64>) {
    let (b, e) = (ss.begin()[s], ss.end()[s]);
    let w = e - b;
    let below = ss.row_ptr()[s + 1] - ss.row_ptr()[s];
    let blk =
        MatRef::from_column_major_slice(&l[ss.val_ptr()[s]..ss.val_ptr()[s + 1]], w + below, w);
    blk.split_at_row(w)
}

/// The rows of x (column-major, leading dimension `ld`, `ncols` columns)
/// that one supernode's forward step works on: its own from `row`.
pub(super) struct Step<'a> {
    pub(super) x: &'a mut [f64],
    pub(super) ld: usize,
    pub(super) ncols: usize,
    pub(super) row: usize,
}

/// One supernode's forward step: x_s ← L_ss⁻¹ x_s on its own rows, then
/// x[target(r)] −= (L_bs x_s)_r for every row r of its pattern `pat`.
pub(super) fn forward_step(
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
    // The targets once per step, not once per column: with the compact
    // rows of the condensation's W the map is a lookup through a closure
    // (measured on the default scene: the condensation's pass below the
    // top took 0.186-0.199 s against 0.219-0.243 s, 5 interleaved runs).
    let rows: Vec<usize> = pat.iter().map(|&r| target(r)).collect();
    for c in 0..ncols {
        let xc = &mut st.x[c * ld..(c + 1) * ld];
        for (&r, &v) in rows.iter().zip(&tmp[c * p..(c + 1) * p]) {
            xc[r] -= v;
        }
    }
}

/// Work (w·(w + rows)·ncols) below which a supernode's dense kernels run
/// on one thread: waking the pool costs more than it saves.
const PARALLEL_STEP_WORK: usize = 1 << 20;

/// The dense kernels' parallelism for one supernode's step.
pub(super) fn step_par(w: usize, below: usize, ncols: usize, par: Par) -> Par {
    if w * (w + below) * ncols > PARALLEL_STEP_WORK {
        par
    } else {
        Par::Seq
    }
}

/// Runs `f` on the columns of `x` (column-major, `n` rows, `ncols`
/// columns) split between the threads of `par`, each group on one thread
/// with sequential kernels (every column's arithmetic is independent of
/// the others, so the split only changes which thread reads the factor);
/// a single column, or one thread, runs `f` once with `par`.
fn split_columns(
    x: &mut [f64],
    n: usize,
    ncols: usize,
    par: Par,
    f: &(dyn Fn(&mut [f64], usize, Par) + Sync),
) {
    let threads = par.degree().min(ncols);
    if threads > 1 && n > 0 {
        use rayon::prelude::*;
        let per = ncols.div_ceil(threads);
        x.par_chunks_mut(n * per)
            .for_each(|chunk| f(chunk, chunk.len() / n, Par::Seq));
    } else {
        f(x, ncols, par);
    }
}

/// x ← L⁻¹ x for `ncols` columns in pivot order, one supernode after the
/// other.
fn forward_sweep(ss: &dyn Layout, l: &[f64], x: &mut [f64], ncols: usize, par: Par) {
    let n = ss.n();
    let mut tmp = Vec::new();
    for s in 0..ss.n_super() {
        let b = ss.begin()[s];
        let pat = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
        let step = Step {
            x: &mut *x,
            ld: n,
            ncols,
            row: b,
        };
        let p_s = step_par(ss.end()[s] - b, pat.len(), ncols, par);
        forward_step(blocks(ss, l, s), step, pat, |r| r, &mut tmp, p_s);
    }
}

/// x ← L⁻ᵀ x for `ncols` columns in pivot order, from the last supernode
/// to the first.
fn backward_sweep(ss: &dyn Layout, l: &[f64], x: &mut [f64], ncols: usize, par: Par) {
    let n = ss.n();
    let mut tmp = Vec::new();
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
        let mut xm = MatMut::from_column_major_slice_mut(&mut *x, n, ncols);
        let mut xs = xm.rb_mut().subrows_mut(b, e - b);
        let p_s = step_par(e - b, p, ncols, par);
        if p > 0 {
            let g = MatRef::from_column_major_slice(&tmp[..p * ncols], p, ncols);
            matmul(xs.rb_mut(), Accum::Add, bot.transpose(), g, -1.0, p_s);
        }
        solve_upper_triangular_in_place(top.transpose(), xs, p_s);
    }
}

/// Which triangular sweeps [`sweep_in_place`] does.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Sweeps {
    /// b (caller's numbering) → x = Pᵀ L⁻ᵀ L⁻¹ P b (caller's numbering).
    Both,
    /// b (caller's numbering) → y = L⁻¹ P b (pivot order).
    Forward,
    /// y (pivot order) → x = Pᵀ L⁻ᵀ y (caller's numbering).
    Backward,
}

/// The sweeps of P A Pᵀ = L Lᵀ for the `ncols` right-hand sides in `rhs`
/// (column-major n × ncols), in place; `perm_fwd[new] = old`. Several
/// right-hand sides are split between the threads of `par`
/// ([`split_columns`]); a single one uses `par` inside the large
/// supernodes' kernels.
pub(crate) fn sweep_in_place(
    ss: &dyn Layout,
    l: &[f64],
    perm_fwd: &[usize],
    rhs: &mut [f64],
    ncols: usize,
    sweeps: Sweeps,
    par: Par,
) {
    let n = ss.n();
    assert_eq!(rhs.len(), n * ncols);
    let run = |chunk: &mut [f64], k: usize, p: Par| {
        let mut x = vec![0.0; n * k];
        if sweeps == Sweeps::Backward {
            x.copy_from_slice(chunk);
        } else {
            for c in 0..k {
                let (xc, bc) = (&mut x[c * n..(c + 1) * n], &chunk[c * n..(c + 1) * n]);
                for (xi, &old) in xc.iter_mut().zip(perm_fwd) {
                    *xi = bc[old];
                }
            }
            forward_sweep(ss, l, &mut x, k, p);
        }
        if sweeps == Sweeps::Forward {
            chunk.copy_from_slice(&x);
            return;
        }
        backward_sweep(ss, l, &mut x, k, p);
        for c in 0..k {
            let (xc, bc) = (&x[c * n..(c + 1) * n], &mut chunk[c * n..(c + 1) * n]);
            for (&xi, &old) in xc.iter().zip(perm_fwd) {
                bc[old] = xi;
            }
        }
    };
    split_columns(rhs, n, ncols, par, &run);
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
