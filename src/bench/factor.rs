//! `latchfem bench`, factorisation part: faer's supernodal loop against
//! the tree-parallel loop (the default) on the same
//! TET10 box, in the same run, interleaved (faer, tree, faer, tree, ...)
//! so that a change of the machine's load hits both alike. Each run is a
//! fresh analysis (ordering, symbolic, plan), one numeric factorisation
//! and one solve with its residual check; the two loops' solutions are
//! compared. Then the ceiling: faer's dense matrix product on the
//! shapes the factorisation runs, measured in the same run.
//!
//! Besides wall times it records the CPU time of the process's threads and
//! the time they waited for a CPU (Linux `/proc/self/task/*/schedstat`): a
//! run that waited long was slowed by other processes, and its wall time
//! says more about the machine's load than about the code.

use std::time::Instant;

use fem::linsolve::{AnalysisOptions, Numeric, Ordering};

/// CPU time the threads of this process have run and waited for a CPU,
/// s (sums over `/proc/self/task/*/schedstat`; threads that ended are not
/// counted, and rayon's workers live as long as the process). `None`
/// where it cannot be read.
pub fn thread_times() -> Option<(f64, f64)> {
    let mut run = 0u64;
    let mut wait = 0u64;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let s = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        let mut it = s.split_whitespace().map(|x| x.parse::<u64>().ok());
        run += it.next()??;
        wait += it.next()??;
    }
    Some((run as f64 * 1e-9, wait as f64 * 1e-9))
}

/// System CPU time of the process so far (all threads), s: page faults,
/// the kernel's zeroing of fresh pages and, on a VM, the wait for the
/// host's backing. `None` where `getrusage` fails.
pub fn system_time() -> Option<f64> {
    // SAFETY: getrusage fills the struct it is given.
    let r = unsafe {
        let mut r: libc::rusage = std::mem::zeroed();
        (libc::getrusage(libc::RUSAGE_SELF, &mut r) == 0).then_some(r)
    }?;
    Some(r.ru_stime.tv_sec as f64 + r.ru_stime.tv_usec as f64 * 1e-6)
}

/// One analysis, factorisation and solve of the box.
#[derive(Clone, Debug)]
pub struct FactorRun {
    /// The numeric loop.
    pub numeric: Numeric,
    /// `ReducedSystem::new`: reduced pattern, ordering, symbolic, plan, s.
    pub analysis_s: f64,
    /// Of which the METIS ordering, s.
    pub ordering_s: f64,
    /// Of which faer's symbolic factorisation, s.
    pub symbolic_s: f64,
    /// Of which the tree-parallel plan, s.
    pub plan_s: f64,
    /// Numeric factorisation, wall, s.
    pub factorisation_s: f64,
    /// CPU time of the factorisation (all threads), s; `None` without
    /// `/proc`.
    pub factorisation_cpu_s: Option<f64>,
    /// Time the threads waited for a CPU during the factorisation, s.
    pub factorisation_wait_s: Option<f64>,
    /// Of the CPU time, the system's ([`system_time`]), s.
    pub factorisation_sys_s: Option<f64>,
    /// One solve with its residual check, s.
    pub solve_s: f64,
    /// Relative residual of the solve.
    pub residual: f64,
    /// Phases of the tree-parallel factorisation.
    pub profile: Option<fem::linsolve::NumericProfile>,
    /// Operations of this run's factorisation (its own supernodal
    /// structure: faer's on the equations, or the node-graph one; explicit
    /// zeros of the amalgamation count).
    pub flops: f64,
    /// Stored factor values (8 bytes each).
    pub stored_l: usize,
    /// Displacements (for the comparison of the loops).
    u: Vec<f64>,
}

/// The comparison of the two numeric loops on one box.
#[derive(Clone, Debug)]
pub struct FactorComparison {
    /// Hexahedra per side.
    pub n: usize,
    /// Free DOFs.
    pub dofs: usize,
    /// nnz(L), the smallest of the runs' structures (the two loops'
    /// structures hold different amalgamation zeros).
    pub nnz_l: usize,
    /// Units, top supernodes and the top part's share of the operations of
    /// the tree-parallel schedule.
    pub schedule: Option<(usize, usize, f64)>,
    /// The runs, in the order made.
    pub runs: Vec<FactorRun>,
    /// Largest relative difference ‖u_tree − u_faer‖/‖u_faer‖ between the
    /// solutions of any two runs.
    pub max_rel_diff: f64,
}

/// Clamped TET10 box n×n×n under a face load: `repeats` interleaved pairs
/// of runs, faer's loop first.
pub fn compare(n: usize, repeats: usize) -> anyhow::Result<FactorComparison> {
    let (mesh, mat, cons, f) = super::box_problem(n)?;
    let asm = fem::assembly::Assembler::new(&mesh, &[]);
    let k = asm.stiffness(&mesh, &mat)?;
    let mut runs = Vec::new();
    let mut out = FactorComparison {
        n,
        dofs: 0,
        nnz_l: usize::MAX,
        schedule: None,
        runs: Vec::new(),
        max_rel_diff: 0.0,
    };
    for _ in 0..repeats.max(1) {
        for numeric in [Numeric::Faer, Numeric::TreeParallel] {
            let opts = AnalysisOptions {
                ordering: Ordering::Metis,
                numeric,
                corners: fem::element::corner_pairs(&mesh),
                ..Default::default()
            };
            let t = Instant::now();
            let mut sys =
                fem::system::ReducedSystem::new(&asm.pattern, &cons, &mesh.node_tags, &opts)?;
            let analysis_s = t.elapsed().as_secs_f64();
            let tm = sys.solver().analysis_timings();
            let st = sys.stats();
            out.dofs = st.n;
            out.nnz_l = out.nnz_l.min(st.nnz_l);
            if let Some(s) = sys.solver().schedule_summary() {
                out.schedule = Some(s);
            }
            let values = sys.reduced_values(&k);
            let (c0, s0) = (thread_times(), system_time());
            let t = Instant::now();
            sys.factorize(values)?;
            let factorisation_s = t.elapsed().as_secs_f64();
            let (c1, s1) = (thread_times(), system_time());
            let d = c0.zip(c1).map(|(a, b)| (b.0 - a.0, b.1 - a.1));
            let t = Instant::now();
            let sol = sys.solve(&asm.pattern, &k, &cons, &f)?;
            let solve_s = t.elapsed().as_secs_f64();
            runs.push(FactorRun {
                numeric: sys.solver().numeric(),
                analysis_s,
                ordering_s: tm.ordering_s,
                symbolic_s: tm.symbolic_s,
                plan_s: tm.plan_s,
                factorisation_s,
                factorisation_cpu_s: d.map(|x| x.0),
                factorisation_wait_s: d.map(|x| x.1),
                factorisation_sys_s: s0.zip(s1).map(|(a, b)| b - a),
                solve_s,
                residual: sol.residual,
                profile: sys.solver().numeric_profile().cloned(),
                flops: st.flops,
                stored_l: st.stored_l,
                u: sol.u,
            });
        }
    }
    let base = &runs[0].u;
    let norm = base.iter().map(|x| x * x).sum::<f64>().sqrt();
    for r in &runs[1..] {
        let d =
            r.u.iter()
                .zip(base)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
        out.max_rel_diff = out.max_rel_diff.max(d / norm);
    }
    out.runs = runs;
    Ok(out)
}

/// Median, minimum and maximum (NaN for an empty list).
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let m = v.len();
    let med = if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    };
    (med, v[0], v[m - 1])
}

fn label(n: Numeric) -> &'static str {
    match n {
        Numeric::Faer => "faer loop",
        Numeric::TreeParallel => "tree-parallel",
    }
}

/// Prints the comparison: per loop the medians and spreads of the
/// factorisation, its GFLOP/s against the FMA peak of the run's threads
/// (measured in this run), the CPU use, and the analysis/factorisation
/// ratio; then the ratios of the pairs.
pub fn print(c: &FactorComparison, p: &super::Peak) {
    let peak = p.all();
    println!(
        "factorisation loops, box{} TET10 METIS ({} free DOFs, nnz(L) {:.1}M), {} interleaved runs each, their factors in memory the allocator kept from the runs before (the first factorisation in fresh memory is the main case above); GFLOP/s from each loop's own operation count; sys_s: the system's CPU time in it:",
        c.n,
        c.dofs,
        c.nnz_l as f64 / 1e6,
        c.runs.len() / 2
    );
    println!(
        "  {:<14} {:>9} {:>8} {:>10} {:>7} {:>7} {:>7} {:>24} {:>8} {:>6} {:>8} {:>7} {:>6} {:>9}",
        "loop",
        "flop",
        "stored_M",
        "analysis_s",
        "order",
        "symb",
        "plan",
        "fact_s med [min-max]",
        "GFLOP/s",
        "%peak",
        "cpu/wall",
        "wait_s",
        "sys_s",
        "anal/fact"
    );
    for numeric in [Numeric::Faer, Numeric::TreeParallel] {
        let rs: Vec<&FactorRun> = c.runs.iter().filter(|r| r.numeric == numeric).collect();
        if rs.is_empty() {
            continue;
        }
        let med = |f: &dyn Fn(&FactorRun) -> f64| spread(rs.iter().map(|r| f(r)).collect()).0;
        let (ft, fmin, fmax) = spread(rs.iter().map(|r| r.factorisation_s).collect());
        let flops = rs[0].flops;
        let gf = flops / ft / 1e9;
        let cpu: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.factorisation_cpu_s.map(|x| x / r.factorisation_s))
            .collect();
        let wait: Vec<f64> = rs.iter().filter_map(|r| r.factorisation_wait_s).collect();
        let cpu_s = if cpu.is_empty() {
            "-".to_string()
        } else {
            format!("{:.2}", spread(cpu).0)
        };
        let wait_s = if wait.is_empty() {
            "-".to_string()
        } else {
            format!("{:.1}", spread(wait).0)
        };
        let sys: Vec<f64> = rs.iter().filter_map(|r| r.factorisation_sys_s).collect();
        let sys_s = if sys.is_empty() {
            "-".to_string()
        } else {
            format!("{:.2}", spread(sys).0)
        };
        let anal = med(&|r| r.analysis_s);
        println!(
            "  {:<14} {:>9.3e} {:>8.1} {:>10.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} [{:>6.3}-{:>6.3}] {:>8.1} {:>5.0}% {:>8} {:>7} {:>6} {:>8.1}%",
            label(numeric),
            flops,
            rs[0].stored_l as f64 / 1e6,
            anal,
            med(&|r| r.ordering_s),
            med(&|r| r.symbolic_s),
            med(&|r| r.plan_s),
            ft,
            fmin,
            fmax,
            gf,
            100.0 * gf / peak,
            cpu_s,
            wait_s,
            sys_s,
            100.0 * anal / ft
        );
    }
    let pairs: Vec<(&FactorRun, &FactorRun)> = c
        .runs
        .chunks(2)
        .filter(|p| p.len() == 2)
        .map(|p| (&p[0], &p[1]))
        .collect();
    let (rm, rmin, rmax) = spread(
        pairs
            .iter()
            .map(|(f, t)| t.factorisation_s / f.factorisation_s)
            .collect(),
    );
    println!(
        "  tree-parallel / faer loop, factorisation wall time per pair: {rm:.2}x [{rmin:.2}-{rmax:.2}]; solutions agree to {:.1e} (relative); worst residual {:.1e}",
        c.max_rel_diff,
        c.runs.iter().map(|r| r.residual).fold(0.0, f64::max)
    );
    let pair_list: Vec<String> = pairs
        .iter()
        .map(|(f, t)| {
            let w = |r: &FactorRun| {
                r.factorisation_wait_s
                    .map_or("-".to_string(), |x| format!("{x:.0}"))
            };
            format!(
                "{:.1}/{:.1} s (waited {}/{} s)",
                f.factorisation_s,
                t.factorisation_s,
                w(f),
                w(t)
            )
        })
        .collect();
    println!(
        "  pairs, faer loop/tree-parallel factorisation: {}",
        pair_list.join("; ")
    );
    if let Some((units, top, share)) = c.schedule {
        println!(
            "  tree-parallel schedule: {units} parallel subtrees, {top} top supernodes with {:.0}% of the operations",
            100.0 * share
        );
    }
    print_ceiling(c, p);
    let profiles: Vec<&fem::linsolve::NumericProfile> =
        c.runs.iter().filter_map(|r| r.profile.as_ref()).collect();
    if !profiles.is_empty() {
        let med = |f: &dyn Fn(&fem::linsolve::NumericProfile) -> f64| {
            spread(profiles.iter().map(|p| f(p)).collect()).0
        };
        let (wu, wt) = profiles[0].work;
        let units = med(&|p| p.units_s);
        let idle = med(&|p| {
            let max = p.worker_busy_s.iter().copied().fold(0.0, f64::max);
            let min = p
                .worker_busy_s
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            max - min
        });
        let (upd, dense) = (med(&|p| p.top_updates_s), med(&|p| p.top_dense_s));
        let helped = med(&|p| p.helped as f64);
        println!(
            "  tree-parallel phases (medians): subtrees {units:.2} s ({:.1} GFLOP/s, workers' busy times differ by {idle:.2} s; {helped:.0} unit supernodes with parallel kernels once a worker had run out of units); top part updates {upd:.2} s, dense Cholesky and solves {dense:.2} s ({:.1} GFLOP/s over both)",
            wu / units / 1e9,
            wt / (upd + dense) / 1e9
        );
    }
}

/// The dense products' ceiling, measured now: faer's matmul on the shape
/// of a large update into a top supernode of the box (7800 × 2000 ×
/// 256: rows × descendant width × column block) and on a square 4000³,
/// on one thread and on `threads`, against the FMA peak; then the faster
/// loop's factorisation rate as a share of the product's on `threads`.
fn print_ceiling(c: &FactorComparison, p: &super::Peak) {
    let threads = p.threads;
    let shapes = [(7800, 2000, 256), (4000, 4000, 4000)];
    let mut best_par = 0.0f64;
    let mut parts = Vec::new();
    for (m, k, n) in shapes {
        let one = fem::linsolve::gemm_rate(m, k, n, 1, 2);
        let all = fem::linsolve::gemm_rate(m, k, n, threads, 2);
        best_par = best_par.max(all);
        parts.push(format!(
            "{m}x{k}x{n}: {one:.1} GFLOP/s on 1 thread ({:.0}% of one core's peak), {all:.1} on {threads} ({:.0}%)",
            100.0 * one / p.one,
            100.0 * all / p.all()
        ));
    }
    let fastest = c
        .runs
        .iter()
        .map(|r| r.flops / r.factorisation_s / 1e9)
        .fold(0.0, f64::max);
    println!(
        "  dense ceiling (faer's matmul, same run): {}; the fastest factorisation ({fastest:.1} GFLOP/s) reached {:.0}% of the faster product on {threads} threads",
        parts.join("; "),
        100.0 * fastest / best_par
    );
}
