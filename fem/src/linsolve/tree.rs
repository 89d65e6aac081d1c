//! Tree-parallel numeric supernodal Cholesky on faer's symbolic structure.
//!
//! faer 0.24.4 factorises one supernode after the other
//! (`factorize_supernodal_numeric_llt`, a left-looking loop); its `Par`
//! reaches only the dense kernels inside a supernode, and kernels below
//! 32³ multiply-adds run sequentially, so two threads did about the work
//! of one. Supernodes in disjoint subtrees of the elimination tree do not
//! depend on each other (Liu 1990, "The role of elimination trees in
//! sparse factorization", SIAM J. Matrix Anal. Appl. 11:134, §6), so here:
//!
//! 1. the tree is cut into independent subtrees (the parallel units) and a
//!    top part, so that the units keep every thread busy (longest unit
//!    first, checked by the list-scheduling bound at analysis);
//! 2. the units run concurrently, each on one thread with sequential
//!    kernels (rayon scope, a shared queue); once a worker has run out of
//!    units, the large supernodes of the units still running use
//!    parallel kernels, which the idle threads join;
//! 3. the top part (the separators near the root) runs after them, one
//!    supernode at a time with faer's parallel dense kernels; the updates
//!    into a large supernode are split into column blocks that run
//!    concurrently.
//!
//! Each supernode does the same left-looking work as faer's loop: scatter
//! A, subtract the updates L_d L_dᵀ of every descendant d with rows in it
//! (a dense product into a buffer, then scattered), dense Cholesky of the
//! diagonal block, triangular solve of the rows below. The values land in
//! the supernodal layout ([`Layout`]: supernode s is an m×w column-major
//! block, the layout of faer's `SymbolicSupernodalCholesky`), so faer's solves and
//! [`SparseCholesky::trailing_block`](super::SparseCholesky::trailing_block)
//! read the factor unchanged.
//!
//! A unit is a subtree whose supernodes are a contiguous index range (true
//! of every subtree after the postorder of [`super::ordering`]); its values
//! are then one contiguous slice, so the units get disjoint `&mut` slices
//! and no unsafe code is needed. A subtree that is not contiguous goes to
//! the top part.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::symbolic::Layout;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LltError, LltRegularization,
};
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, MatRef, Par};

const NONE: usize = usize::MAX;

/// Columns of one block of an update product: bounds its buffer to
/// rows × this many values. Measured on the 200k-equation box (CPU time
/// of the factorisation): blocks of 16-256 columns sized to fit the L2
/// cache took 1.9× the CPU time of blocks of 256, because every block
/// packs the descendant's rows again.
const UPDATE_BLOCK: usize = 256;

/// Allowed excess of the list schedule of the units over a perfect
/// split of their work among the threads: cutting further moves work into
/// the top part, whose small kernels use the threads less well.
const BALANCE_SLACK: f64 = 0.03;

/// Top-part supernodes whose updates have fewer operations than this
/// run their column blocks on one thread (a rayon task costs microseconds;
/// this is about a millisecond of work).
const PARALLEL_UPDATE_FLOPS: f64 = 5e7;

/// Unit supernodes with more operations than this run parallel dense
/// kernels once a worker has run out of units (it would otherwise wait for
/// the last unit to end): about 10 ms of work, so that
/// waking the pool (microseconds) never matters. Not tuned: the gain comes
/// from the few largest supernodes at the end of a unit. Measured with it
/// (2026-12-24, interleaved runs against the loop without help, answers
/// identical): the default scene's factorisation 0.86× (6 runs, a busy
/// host) and 0.97× (6 runs, a quieter one), `fig9`'s levels 0.92× (8
/// runs); on the box no gain showed (1.06×, 0.94-1.11, 4 runs, with no
/// supernode helped: the noise between identical code paths).
const HELP_FLOPS: f64 = 3e8;

/// The schedule and index maps of a tree-parallel factorisation, computed
/// once per symbolic analysis.
#[derive(Debug)]
pub(crate) struct TreePlan {
    /// For supernode s, the descendants that update it, increasing:
    /// `upd[upd_ptr[s]..upd_ptr[s + 1]]`.
    upd_ptr: Vec<usize>,
    upd: Vec<usize>,
    /// For supernode s, the entries of A scattered into it: the index of
    /// the value in the upper CSC values, and its offset in the block.
    a_ptr: Vec<usize>,
    a_src: Vec<u32>,
    a_dst: Vec<u32>,
    /// Parallel units: supernode ranges [lo, hi) with their work, in
    /// increasing lo.
    units: Vec<(usize, usize, f64)>,
    /// Supernodes of the top part, increasing.
    top: Vec<usize>,
    /// Operations of each supernode's left-looking step (updates
    /// received, dense Cholesky, triangular solve), two per multiply-add.
    work: Vec<f64>,
    /// Threads the schedule was made for.
    threads: usize,
    /// Largest supernode width (for the dense Cholesky's scratch).
    max_width: usize,
    /// Top-part supernodes with more update operations than this run
    /// their column blocks concurrently ([`PARALLEL_UPDATE_FLOPS`]; tests
    /// lower it to exercise that path on small matrices).
    pub(super) parallel_update_flops: f64,
    /// When unit supernodes take the threads of the workers that have run
    /// out of units (tests force it on or off).
    pub(super) help: Help,
}

/// When a unit supernode runs its dense kernels on all threads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Help {
    /// Above this many operations, once a worker has run out of units
    /// ([`HELP_FLOPS`]).
    WhenIdle(f64),
    /// Always (tests: the values must not change).
    #[cfg_attr(not(test), allow(dead_code))]
    Always,
    /// Never (tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Never,
}

/// Where the entries of A go in the factor's value layout, grouped by
/// supernode: for supernode s, `src[ptr[s]..ptr[s + 1]]` are indices into
/// the upper CSC values and `dst[..]` their offsets in the supernode's
/// block. Entry (i, j) of the upper triangle is entry (max, min) of the
/// permuted lower one, in column min. `None` when an index does not fit
/// 32 bits or an entry is missing from the layout (not possible for the
/// symbolic analysis of this pattern).
fn scatter_map(
    ss: &dyn Layout,
    col_super: &[usize],
    col_ptr: &[usize],
    row_idx: &[usize],
    perm_inv: Option<&[usize]>,
) -> Option<(Vec<usize>, Vec<u32>, Vec<u32>)> {
    use rayon::prelude::*;
    let n = ss.n();
    let ns = ss.n_super();
    let pi = |i: usize| perm_inv.map_or(i, |p| p[i]);
    let nnz = row_idx.len();
    let mut col_of = vec![0u32; nnz];
    let mut ptr = vec![0usize; ns + 1];
    for j in 0..n {
        col_of[col_ptr[j]..col_ptr[j + 1]].fill(j as u32);
        let pj = pi(j);
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            ptr[col_super[pi(i).min(pj)] + 1] += 1;
        }
    }
    for s in 0..ns {
        ptr[s + 1] += ptr[s];
    }
    let mut fill = ptr.clone();
    let mut src = vec![0u32; nnz];
    for (k, (&i, &j)) in row_idx.iter().zip(&col_of).enumerate() {
        let s = col_super[pi(i).min(pi(j as usize))];
        src[fill[s]] = k as u32;
        fill[s] += 1;
    }
    // Per supernode: the block row of each pattern row, then the offsets;
    // chunks of supernodes with about equal entries run concurrently, each
    // with its own row map.
    let chunks = 8 * rayon::current_num_threads();
    let mut bounds = vec![0usize];
    for s in 1..ns {
        if ptr[s] * chunks >= nnz * bounds.len() {
            bounds.push(s);
        }
    }
    bounds.push(ns);
    let mut dst = vec![0u32; nnz];
    let mut jobs: Vec<(usize, usize, &mut [u32])> = Vec::with_capacity(bounds.len());
    let mut rest: &mut [u32] = &mut dst;
    for w in bounds.windows(2) {
        let (mine, tail) = std::mem::take(&mut rest).split_at_mut(ptr[w[1]] - ptr[w[0]]);
        jobs.push((w[0], w[1], mine));
        rest = tail;
    }
    let ok = jobs.into_par_iter().all(|(lo, hi, out)| {
        let mut map = vec![u32::MAX; n];
        let base = ptr[lo];
        for s in lo..hi {
            let (b, e) = (ss.begin()[s], ss.end()[s]);
            let pattern = &ss.rows()[ss.row_ptr()[s]..ss.row_ptr()[s + 1]];
            for (t, &r) in pattern.iter().enumerate() {
                map[r] = ((e - b) + t) as u32;
            }
            let m = (e - b) + pattern.len();
            for q in ptr[s]..ptr[s + 1] {
                let k = src[q] as usize;
                let (a, c) = (pi(row_idx[k]), pi(col_of[k] as usize));
                let (r, c) = (a.max(c), a.min(c));
                let row = if r < e { r - b } else { map[r] as usize };
                match u32::try_from(row + (c - b) * m) {
                    Ok(v) if row < m => out[q - base] = v,
                    _ => return false,
                }
            }
            for &r in pattern {
                map[r] = u32::MAX;
            }
        }
        true
    });
    if !ok {
        return None;
    }
    Some((ptr, src, dst))
}

impl TreePlan {
    /// The plan for `ss`, the supernodal analysis of the upper CSC pattern
    /// (`col_ptr`, `row_idx`) permuted by `perm_inv` (`perm_inv[old] =
    /// new`, or the identity when `None`), for `threads` threads. `None`
    /// when an index does not fit the 32-bit maps (the caller then uses
    /// faer's own loop).
    pub(crate) fn new(
        ss: &dyn Layout,
        col_ptr: &[usize],
        row_idx: &[usize],
        perm_inv: Option<&[usize]>,
        threads: usize,
    ) -> Option<Self> {
        let n = ss.n();
        let ns = ss.n_super();
        let (begin, end) = (ss.begin(), ss.end());
        let vp = ss.val_ptr();
        if row_idx.len() >= u32::MAX as usize
            || (0..ns).any(|s| vp[s + 1] - vp[s] >= u32::MAX as usize)
        {
            return None;
        }
        let mut col_super = vec![0usize; n];
        for s in 0..ns {
            col_super[begin[s]..end[s]].fill(s);
        }
        let (upd_ptr, upd, mut work) = Self::updates(ss, &col_super);
        let (a_ptr, a_src, a_dst) = scatter_map(ss, &col_super, col_ptr, row_idx, perm_inv)?;
        let mut max_width = 0;
        for s in 0..ns {
            let w = end[s] - begin[s];
            let below = (ss.row_ptr()[s + 1] - ss.row_ptr()[s]) as f64;
            let wf = w as f64;
            work[s] += wf * wf * wf / 3.0 + wf * wf * below;
            max_width = max_width.max(w);
        }
        let (units, top) = schedule(ss, &col_super, &work, threads);
        Some(TreePlan {
            upd_ptr,
            upd,
            a_ptr,
            a_src,
            a_dst,
            units,
            top,
            work,
            threads,
            max_width,
            parallel_update_flops: PARALLEL_UPDATE_FLOPS,
            help: Help::WhenIdle(HELP_FLOPS),
        })
    }

    /// The descendants updating each supernode (CSR, increasing), and the
    /// operations of those updates per target supernode.
    fn updates(ss: &dyn Layout, col_super: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let ns = ss.n_super();
        let (begin, end) = (ss.begin(), ss.end());
        let rp = ss.row_ptr();
        let rows = ss.rows();
        let mut count = vec![0usize; ns + 1];
        let mut work = vec![0.0f64; ns];
        let targets = |d: usize, mut f: Box<dyn FnMut(usize, usize, usize) + '_>| {
            let pat = &rows[rp[d]..rp[d + 1]];
            let mut k = 0;
            while k < pat.len() {
                let s = col_super[pat[k]];
                let mid = pat[k..].partition_point(|&r| r < end[s]);
                f(s, pat.len() - k, mid);
                k += mid;
            }
        };
        for d in 0..ns {
            let wd = (end[d] - begin[d]) as f64;
            targets(
                d,
                Box::new(|s, r, mid| {
                    count[s + 1] += 1;
                    let (r, mid) = (r as f64, mid as f64);
                    work[s] += wd * mid * (2.0 * r - mid);
                }),
            );
        }
        for s in 0..ns {
            count[s + 1] += count[s];
        }
        let mut upd = vec![0usize; count[ns]];
        let mut fill = count.clone();
        for d in 0..ns {
            targets(
                d,
                Box::new(|s, _, _| {
                    upd[fill[s]] = d;
                    fill[s] += 1;
                }),
            );
        }
        (count, upd, work)
    }

    /// Supernodes in the parallel units and in the top part, and the share
    /// of the work in the top part (for reports).
    pub(crate) fn summary(&self) -> (usize, usize, f64) {
        let total: f64 = self.work.iter().sum();
        let top: f64 = self.top.iter().map(|&s| self.work[s]).sum();
        (
            self.units.len(),
            self.top.len(),
            if total > 0.0 { top / total } else { 0.0 },
        )
    }
}

/// Cuts the supernodal tree into parallel units and a top part: starting
/// from the roots, the heaviest unit is split (its root moves to the top
/// part, its children become units) while the longest-first list schedule
/// of the units on `threads` threads exceeds a perfect split by more than
/// [`BALANCE_SLACK`], or while a unit is not a contiguous range.
fn schedule(
    ss: &dyn Layout,
    col_super: &[usize],
    work: &[f64],
    threads: usize,
) -> (Vec<(usize, usize, f64)>, Vec<usize>) {
    let ns = ss.n_super();
    let rp = ss.row_ptr();
    let rows = ss.rows();
    let parent: Vec<usize> = (0..ns)
        .map(|s| {
            if rp[s + 1] > rp[s] {
                col_super[rows[rp[s]]]
            } else {
                NONE
            }
        })
        .collect();
    // Subtree work, size and first (smallest) supernode; children lists.
    let mut sub = work.to_vec();
    let mut size = vec![1usize; ns];
    let mut first: Vec<usize> = (0..ns).collect();
    let mut child_ptr = vec![0usize; ns + 1];
    for s in 0..ns {
        let p = parent[s];
        if p != NONE {
            sub[p] += sub[s];
            size[p] += size[s];
            first[p] = first[p].min(first[s]);
            child_ptr[p + 1] += 1;
        }
    }
    for s in 0..ns {
        child_ptr[s + 1] += child_ptr[s];
    }
    let mut children = vec![0usize; child_ptr[ns]];
    let mut fill = child_ptr.clone();
    for s in 0..ns {
        if parent[s] != NONE {
            children[fill[parent[s]]] = s;
            fill[parent[s]] += 1;
        }
    }
    let contiguous = |s: usize| s + 1 - first[s] == size[s];
    let mut units: Vec<usize> = (0..ns).filter(|&s| parent[s] == NONE).collect();
    let mut top = Vec::new();
    loop {
        units.sort_by(|&a, &b| sub[b].total_cmp(&sub[a]));
        let split = units
            .iter()
            .position(|&s| !contiguous(s))
            .or_else(|| (threads > 1 && !balanced(&units, &sub, threads)).then_some(0));
        let Some(k) = split else { break };
        let s = units[k];
        if child_ptr[s + 1] == child_ptr[s] && contiguous(s) {
            break; // a leaf: nothing to split
        }
        units.swap_remove(k);
        top.push(s);
        units.extend_from_slice(&children[child_ptr[s]..child_ptr[s + 1]]);
        if units.len() > 64 * threads.max(1) && units.iter().all(|&u| contiguous(u)) {
            break;
        }
    }
    top.sort_unstable();
    let mut ranges: Vec<(usize, usize, f64)> =
        units.iter().map(|&s| (first[s], s + 1, sub[s])).collect();
    ranges.sort_unstable_by_key(|r| r.0);
    (ranges, top)
}

/// Whether the longest-first list schedule of the units is within
/// [`BALANCE_SLACK`] of a perfect split among `threads` threads (units
/// sorted by decreasing work).
fn balanced(units: &[usize], sub: &[f64], threads: usize) -> bool {
    let mut load = vec![0.0f64; threads];
    for &u in units {
        let k = (0..threads)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]))
            .unwrap_or(0);
        load[k] += sub[u];
    }
    let total: f64 = load.iter().sum();
    let makespan = load.iter().copied().fold(0.0, f64::max);
    makespan <= (1.0 + BALANCE_SLACK) * total / threads as f64
}

/// Per-thread buffers: the row map of the current supernode, the update
/// product, its relative row indices, the dense Cholesky's scratch.
struct Workspace {
    map: Vec<u32>,
    tmp: Vec<f64>,
    idx: Vec<usize>,
    stack: MemBuffer,
}

impl Workspace {
    fn new(n: usize, max_width: usize, par: Par) -> Self {
        let req: StackReq = cholesky_in_place_scratch::<f64>(max_width, par, Default::default());
        Workspace {
            map: vec![0; n],
            tmp: Vec::new(),
            idx: Vec::new(),
            stack: MemBuffer::new(req),
        }
    }
}

/// Read-only context of one factorisation.
struct Ctx<'a> {
    ss: &'a dyn Layout,
    plan: &'a TreePlan,
    values: &'a [f64],
}

/// Wall times of one tree-parallel factorisation, s.
#[derive(Clone, Debug, Default)]
pub struct NumericProfile {
    /// The parallel units (until the last one ends).
    pub units_s: f64,
    /// Time each worker spent in its own units (their spread is the
    /// imbalance; a worker that has run out of units and lends its thread
    /// to another's kernels does not count that time).
    pub worker_busy_s: Vec<f64>,
    /// The top part: its updates (column ranges in parallel, or one
    /// thread with parallel kernels for small supernodes).
    pub top_updates_s: f64,
    /// The top part: dense Cholesky and triangular solves (parallel
    /// kernels).
    pub top_dense_s: f64,
    /// Estimated operations in the units and in the top part (the
    /// left-looking work model of the plan).
    pub work: (f64, f64),
    /// Unit supernodes that ran with parallel kernels because a worker
    /// had run out of units (faer's size thresholds decide whether a
    /// kernel then splits).
    pub helped: usize,
}

/// Numeric factorisation into `l` (faer's layout, length `len_val`) of
/// the matrix whose upper CSC values are `values` (the pattern given to
/// [`TreePlan::new`]). On a non-positive pivot returns its index in the
/// permuted numbering: the first one in the supernode order, as faer's
/// loop would report it.
pub(crate) fn factorize(
    ss: &dyn Layout,
    plan: &TreePlan,
    values: &[f64],
    l: &mut [f64],
) -> Result<NumericProfile, usize> {
    let ctx = Ctx { ss, plan, values };
    let t0 = std::time::Instant::now();
    let busy = Mutex::new(Vec::new());
    let vp = ss.val_ptr();
    let n = ss.n();
    // Disjoint slices of the units, heaviest last (popped first).
    let mut jobs: Vec<(f64, usize, usize, &mut [f64])> = Vec::with_capacity(plan.units.len());
    let mut rest: &mut [f64] = l;
    let mut offset = 0;
    for &(lo, hi, w) in &plan.units {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(vp[lo] - offset);
        let (mine, tail) = tail.split_at_mut(vp[hi] - vp[lo]);
        jobs.push((w, lo, hi, mine));
        rest = tail;
        offset = vp[hi];
    }
    jobs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let queue = Mutex::new(jobs);
    let failed = Mutex::new(None::<usize>);
    let workers = plan.threads.min(plan.units.len()).max(1);
    let crew = Crew {
        active: AtomicUsize::new(workers),
        workers,
        helped: AtomicUsize::new(0),
    };
    rayon::scope(|sc| {
        for _ in 0..workers {
            sc.spawn(|_| {
                let mut ws = Workspace::new(n, plan.max_width, Par::rayon(plan.threads));
                let mut mine = 0.0;
                loop {
                    let job = queue.lock().map(|mut q| q.pop()).unwrap_or(None);
                    let Some((_, lo, hi, vals)) = job else { break };
                    let t = std::time::Instant::now();
                    if let Err(e) = run_unit(&ctx, (lo, hi), vals, &mut ws, &crew) {
                        let mut f = failed.lock().unwrap_or_else(|p| p.into_inner());
                        *f = Some(f.map_or(e, |g| g.min(e)));
                    }
                    mine += t.elapsed().as_secs_f64();
                }
                // Out of units: this thread is free for the others'
                // parallel kernels.
                crew.active.fetch_sub(1, Ordering::Relaxed);
                busy.lock().unwrap_or_else(|p| p.into_inner()).push(mine);
            });
        }
    });
    // After a failed pivot in a unit, the top supernodes before it still
    // run (their descendants precede them, hence the failure, and are
    // complete): one of them may fail first in elimination order.
    let failed = failed.into_inner().unwrap_or_else(|p| p.into_inner());
    let mut prof = NumericProfile {
        units_s: t0.elapsed().as_secs_f64(),
        worker_busy_s: busy.into_inner().unwrap_or_else(|p| p.into_inner()),
        work: (
            plan.units.iter().map(|u| u.2).sum(),
            plan.top.iter().map(|&s| plan.work[s]).sum(),
        ),
        helped: crew.helped.into_inner(),
        ..Default::default()
    };
    let par = Par::rayon(plan.threads);
    let mut ws = Workspace::new(n, plan.max_width, par);
    let begin = ss.begin();
    for &s in &plan.top {
        if failed.is_some_and(|e| begin[s] > e) {
            break;
        }
        let (head, tail) = l.split_at_mut(vp[s]);
        let own = &mut tail[..vp[s + 1] - vp[s]];
        let t = std::time::Instant::now();
        let upd = factor_supernode(&ctx, s, (head, 0), own, &mut ws, (par, true))?;
        prof.top_updates_s += upd;
        prof.top_dense_s += t.elapsed().as_secs_f64() - upd;
    }
    failed.map_or(Ok(prof), Err)
}

/// The workers of the parallel units: how many still run units, and how
/// many unit supernodes ran with parallel kernels.
struct Crew {
    active: AtomicUsize,
    workers: usize,
    helped: AtomicUsize,
}

/// The supernodes lo..hi of one unit (a contiguous subtree), in order, on
/// this thread; `vals` holds their values. Once a worker has run out of
/// units, the supernodes above [`HELP_FLOPS`] operations run parallel
/// dense kernels, which the idle threads join. Their updates
/// keep the sequential loop's blocking, and the kernels they use split
/// their output between the threads without reordering any entry's sums
/// (faer 0.24.4's matrix products of two or more columns, its triangular
/// product, dense Cholesky and triangular solve; a one-column product,
/// which faer splits along its inner dimension, stays on one thread in
/// [`Update::apply_cols`]), so the values do not depend on which worker
/// ran out first: `tree_parallel_help_changes_no_bit` checks every bit,
/// and a scratch probe of those four kernels at shapes up to 3000 × 1500
/// gave the same bits on one thread and on two (2026-12-24).
fn run_unit(
    ctx: &Ctx<'_>,
    (lo, hi): (usize, usize),
    vals: &mut [f64],
    ws: &mut Workspace,
    crew: &Crew,
) -> Result<(), usize> {
    let plan = ctx.plan;
    let vp = ctx.ss.val_ptr();
    let base = vp[lo];
    for s in lo..hi {
        let (head, tail) = vals.split_at_mut(vp[s] - base);
        let own = &mut tail[..vp[s + 1] - vp[s]];
        // The workers out of units are shared out among those still
        // running: each splits its kernels into 1 + ⌈idle / running⌉ parts
        // (2 on two threads), so that on a larger pool one idle worker
        // does not make every running one split its kernels for all. A
        // thread that never had a unit is not counted: it may be busy
        // with other work of the pool (`fig9` solves levels at once; there
        // counting it gave no gain: 1.06×, 0.93-1.27, 6 interleaved runs).
        let running = crew.active.load(Ordering::Relaxed).max(1);
        let idle = crew.workers.saturating_sub(running);
        let degree = match plan.help {
            Help::WhenIdle(flops) if plan.work[s] > flops && idle > 0 => {
                (1 + idle.div_ceil(running)).min(plan.threads)
            }
            Help::Always => plan.threads,
            _ => 1,
        };
        let par = if degree > 1 {
            crew.helped.fetch_add(1, Ordering::Relaxed);
            Par::rayon(degree)
        } else {
            Par::Seq
        };
        factor_supernode(ctx, s, (head, base), own, ws, (par, false))?;
    }
    Ok(())
}

/// The left-looking step of supernode s into `own` (its m×w block);
/// `head[k]` is the factor value at `base + k` and covers every
/// descendant of s. The kernels run with `par`; with `split` (the top
/// part) the updates of a large supernode run as concurrent column
/// ranges instead. Returns the wall time of the scatter of A and the
/// updates, s.
fn factor_supernode(
    ctx: &Ctx<'_>,
    s: usize,
    (head, base): (&[f64], usize),
    own: &mut [f64],
    ws: &mut Workspace,
    (par, split): (Par, bool),
) -> Result<f64, usize> {
    let t = std::time::Instant::now();
    let ss = ctx.ss;
    let plan = ctx.plan;
    let (b, e) = (ss.begin()[s], ss.end()[s]);
    let rp = ss.row_ptr();
    let pattern = &ss.rows()[rp[s]..rp[s + 1]];
    let w = e - b;
    let m = w + pattern.len();
    own.fill(0.0);
    for k in plan.a_ptr[s]..plan.a_ptr[s + 1] {
        own[plan.a_dst[k] as usize] += ctx.values[plan.a_src[k] as usize];
    }
    for (i, &r) in pattern.iter().enumerate() {
        ws.map[r] = (w + i) as u32;
    }
    let upds = &plan.upd[plan.upd_ptr[s]..plan.upd_ptr[s + 1]];
    if split && par != Par::Seq && plan.work[s] > plan.parallel_update_flops {
        parallel_updates(ss, upds, (b, e, m), head, base, own, &ws.map);
    } else {
        for &d in upds {
            let upd = Update::new(ss, d, b, e, head, base);
            upd.rel_rows(b, &ws.map, &mut ws.idx);
            upd.apply(own, 0, m, b, &ws.idx, (0, upd.mid), &mut ws.tmp, par);
        }
    }
    let updates_s = t.elapsed().as_secs_f64();
    let blk = MatMut::from_column_major_slice_mut(own, m, w);
    let (mut top, bot) = blk.split_at_row_mut(w);
    let stack = MemStack::new(&mut ws.stack);
    match cholesky_in_place(
        top.rb_mut(),
        LltRegularization::default(),
        par,
        stack,
        Default::default(),
    ) {
        Ok(_) => {}
        Err(LltError::NonPositivePivot { index }) => return Err(b + index),
    }
    solve_lower_triangular_in_place(top.rb(), bot.transpose_mut(), par);
    Ok(updates_s)
}

/// The update of supernode [b, e) by descendant d: `rows` are d's factor
/// rows from its first row in [b, e) down (r of them), the first `mid`
/// of which lie in [b, e); the update is rows · midᵀ, where mid are the
/// first `mid` rows.
struct Update<'a> {
    rows: MatRef<'a, f64>,
    pat: &'a [usize],
    mid: usize,
}

impl<'a> Update<'a> {
    fn new(ss: &'a dyn Layout, d: usize, b: usize, e: usize, head: &'a [f64], base: usize) -> Self {
        let (db, de) = (ss.begin()[d], ss.end()[d]);
        let rp = ss.row_ptr();
        let vp = ss.val_ptr();
        let dpat = &ss.rows()[rp[d]..rp[d + 1]];
        let wd = de - db;
        let md = wd + dpat.len();
        let start = dpat.partition_point(|&r| r < b);
        let mid = dpat[start..].partition_point(|&r| r < e);
        let r = dpat.len() - start;
        let ld = &head[vp[d] - base..vp[d + 1] - base];
        let rows = MatRef::from_column_major_slice_with_stride(&ld[wd + start..], r, wd, md);
        Update {
            rows,
            pat: &dpat[start..],
            mid,
        }
    }

    /// Row (in the target block) of each of the r rows.
    fn rel_rows(&self, b: usize, map: &[u32], idx: &mut Vec<usize>) {
        idx.clear();
        idx.extend(self.pat[..self.mid].iter().map(|&r| r - b));
        idx.extend(self.pat[self.mid..].iter().map(|&r| map[r] as usize));
    }

    /// Subtracts the columns j0..j1 of the update from `own` (m rows,
    /// starting at block column `col0`), in blocks of [`UPDATE_BLOCK`]
    /// columns.
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &self,
        own: &mut [f64],
        col0: usize,
        m: usize,
        b: usize,
        idx: &[usize],
        (j0, j1): (usize, usize),
        tmp: &mut Vec<f64>,
        par: Par,
    ) {
        let mut k = j0;
        while k < j1 {
            let k1 = (k + UPDATE_BLOCK).min(j1);
            self.apply_cols(own, col0, m, b, idx, (k, k1), tmp, par);
            k = k1;
        }
    }

    /// Subtracts the columns j0..j1 of the update from `own` (m rows,
    /// starting at block column `col0`), through the buffer `tmp`.
    #[allow(clippy::too_many_arguments)]
    fn apply_cols(
        &self,
        own: &mut [f64],
        col0: usize,
        m: usize,
        b: usize,
        idx: &[usize],
        (j0, j1): (usize, usize),
        tmp: &mut Vec<f64>,
        par: Par,
    ) {
        let r = self.rows.nrows() - j0;
        let nc = j1 - j0;
        tmp.resize(r * nc, 0.0);
        let lhs = self.rows.subrows(j0, r);
        let rhs = self.rows.subrows(j0, nc).transpose();
        let t = MatMut::from_column_major_slice_mut(&mut tmp[..r * nc], r, nc);
        let (t_top, t_bot) = t.split_at_row_mut(nc);
        let (l_top, l_bot) = lhs.split_at_row(nc);
        triangular::matmul(
            t_top,
            BlockStructure::TriangularLower,
            Accum::Replace,
            l_top,
            BlockStructure::Rectangular,
            rhs,
            BlockStructure::Rectangular,
            1.0,
            par,
        );
        // One column is a matrix-vector product, which faer 0.24.4 splits
        // along the inner dimension on several threads (its partial sums
        // then round differently): it runs on one thread, so that a
        // unit's values do not depend on whether it had help.
        let bot_par = if nc == 1 { Par::Seq } else { par };
        matmul(t_bot, Accum::Replace, l_bot, rhs, 1.0, bot_par);
        for jj in 0..nc {
            let col = self.pat[j0 + jj] - b - col0;
            let dst = &mut own[col * m..(col + 1) * m];
            let src = &tmp[jj * r..(jj + 1) * r];
            for (i, &v) in src.iter().enumerate().skip(jj) {
                dst[idx[j0 + i]] -= v;
            }
        }
    }
}

/// The updates of a top supernode [b, e) (m rows) by the descendants
/// `upds`, with its columns cut into ranges of about equal work that run
/// concurrently: each range applies every descendant's columns that fall
/// in it, so that the tasks write disjoint columns and the many small
/// updates from deep in the tree are shared out as well as the large ones.
/// `map` holds the block row of every row of the supernode's pattern.
fn parallel_updates(
    ss: &dyn Layout,
    upds: &[usize],
    (b, e, m): (usize, usize, usize),
    head: &[f64],
    base: usize,
    own: &mut [f64],
    map: &[u32],
) {
    use rayon::prelude::*;
    let w = e - b;
    // Column c of the block has m - c rows: cut the trapezoid into
    // ranges of about equal area.
    let pieces = (8 * rayon::current_num_threads()).min(w).max(1);
    let total = (w * m - w * (w - 1) / 2) as f64;
    let mut cuts = vec![0usize];
    let mut acc = 0.0;
    for c in 0..w {
        acc += (m - c) as f64;
        if acc >= total * cuts.len() as f64 / pieces as f64 && c + 1 < w {
            cuts.push(c + 1);
        }
    }
    cuts.push(w);
    let mut jobs: Vec<(usize, usize, &mut [f64])> = Vec::with_capacity(cuts.len());
    let mut rest: &mut [f64] = own;
    for win in cuts.windows(2) {
        let (mine, tail) = std::mem::take(&mut rest).split_at_mut((win[1] - win[0]) * m);
        jobs.push((win[0], win[1], mine));
        rest = tail;
    }
    jobs.into_par_iter().for_each(|(c0, c1, cols)| {
        let (mut idx, mut tmp) = (Vec::new(), Vec::new());
        for &d in upds {
            let upd = Update::new(ss, d, b, e, head, base);
            let mids = &upd.pat[..upd.mid];
            let j0 = mids.partition_point(|&r| r < b + c0);
            let j1 = mids.partition_point(|&r| r < b + c1);
            if j0 == j1 {
                continue;
            }
            upd.rel_rows(b, map, &mut idx);
            upd.apply(cols, c0, m, b, &idx, (j0, j1), &mut tmp, Par::Seq);
        }
    });
}
