//! `latchfem bench`: speed of the FEM core on a structured TET10 box
//! (assembly throughput, ordering, symbolic analysis, factorisation with its
//! achieved GFLOP/s against the machine's measured FMA peak, solve, peak
//! memory), and the full Fig. 9 sweep on the default scene at the mesh
//! level that reaches 0.1% error in `docs/verification.md` (meshing,
//! assembly, analysis, factorisation, contact sweep; factorisation GFLOP/s
//! against the peak). All figures come from the same run; comparisons are
//! ratios. [`factor`] compares faer's numeric loop with the tree-parallel
//! one on the box; [`contact`] one contact load with the elasticity solve
//! of the same mesh.

pub mod certified;
pub mod contact;
pub mod factor;
pub mod mixed;

use std::time::Instant;

use crate::sysinfo::{fma_peak_gflops, fma_peak_one_core, peak_memory_bytes};

use fem::bc::Constraints;
use fem::linsolve::{AnalysisOptions, Ordering};
use fem::{generate, CellKind, Material};

/// Options of `latchfem bench`.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Hexahedra per side of the TET10 box of the main benchmark (20 gives
    /// 206,763 DOFs).
    pub n: usize,
    /// Hexahedra per side of the AMD-versus-METIS comparison (12 gives
    /// 46,875 DOFs; AMD fills several times more, so keep it small).
    pub n_compare: usize,
    /// Skip the AMD comparison.
    pub no_compare: bool,
    /// Mesh of the Fig. 9 sweep (pair-quarter TET10, made with gmsh into
    /// `--mesh-dir` on first use): `plateau:HC_NM:G` (the plateau family of
    /// `latchfem verify` §1b), `tiered:HCI_NM:HC_NM:G` (its tiered meshes)
    /// or `graded:S` (its graded family). Default: the cheapest pair
    /// configuration certified to 0.1% that resolves every contact
    /// half-width (`FIG9_MESH`).
    pub fig9_mesh: crate::study::MeshSpec,
    /// Skip the Fig. 9 sweep.
    pub no_fig9: bool,
    /// Tolerances of the certified Fig. 9 path ([`certified`]), in the
    /// order given; empty skips it.
    pub fig9_certified: Vec<f64>,
    /// Mesh cache of the Fig. 9 sweep.
    pub mesh_dir: std::path::PathBuf,
    /// Interleaved pairs of runs (faer's loop, tree-parallel loop) of the
    /// factorisation comparison on the box of side `n`; 0 skips it.
    pub factor_repeats: usize,
    /// Interleaved pairs of the contact-against-elasticity comparison
    /// ([`contact`]); 0 skips it.
    pub contact_pairs: usize,
    /// Interleaved pairs of load sweeps (one by one, batched); 0 skips.
    pub sweep_pairs: usize,
    /// Meshes of the mixed-precision measurement ([`mixed`]),
    /// comma-separated in the `fig9_mesh` syntax, or "none".
    pub mixed: String,
}

impl BenchOptions {
    /// The meshes of `mixed`; a spec that does not parse is an error
    /// naming `--mixed` and the spec.
    pub fn mixed_meshes(&self) -> anyhow::Result<Vec<crate::study::MeshSpec>> {
        if self.mixed.trim() == "none" {
            return Ok(Vec::new());
        }
        self.mixed
            .split(',')
            .map(|m| {
                crate::study::parse_fig9_mesh(m.trim())
                    .map_err(|e| anyhow::anyhow!("--mixed: {:?}: {e}", m.trim()))
            })
            .collect()
    }
}

/// The full Fig. 9 sweep (the 8 default forces) on the default scene at
/// a given mesh: wall time per phase, s, and the factorisation rate.
#[derive(Clone, Debug)]
pub struct Fig9Bench {
    /// Free DOFs.
    pub dofs: usize,
    /// Meshing (gmsh; as measured when the cached mesh was made).
    pub meshing_s: f64,
    /// Reading mesh and scene.
    pub read_s: f64,
    /// Assembly (checks, pattern, stiffness, contact rows).
    pub assembly_s: f64,
    /// Ordering and symbolic analysis.
    pub analysis_s: f64,
    /// Numeric factorisation.
    pub factorisation_s: f64,
    /// The condensed contact system on the candidate rows, s.
    pub condensed_s: f64,
    /// Contact sweep over the 8 forces (iterations, columns, recoveries).
    pub sweep_s: f64,
    /// Linear solves of the sweep.
    pub solves: usize,
    /// Factorisation operation count.
    pub flops: f64,
    /// nnz(L).
    pub nnz_l: usize,
    /// Deflection at 5 mN, m.
    pub deflection_5mn_m: f64,
}

/// Runs the Fig. 9 sweep on the pair-quarter TET10 mesh `mesh`.
pub fn fig9_sweep(
    mesh: crate::study::MeshSpec,
    mesh_dir: &std::path::Path,
) -> anyhow::Result<Fig9Bench> {
    let (ls, meshing_s, read_s) = pair_scene(mesh, mesh_dir)?;
    let mut model = crate::scene::contact_model(&ls)?;
    let st = model.solver.stats();
    let t = Instant::now();
    let mut solves = 0;
    let mut d5 = f64::NAN;
    // As `latchfem fig9` solves them: one batch on the one factorisation.
    let forces = crate::fig9::DEFAULT_FORCES_N;
    let solved = model.solve_total_forces(&ls, &forces)?;
    for (&f, r) in forces.iter().zip(&solved) {
        solves += r.report.solves;
        if (f - 5e-3).abs() < 1e-12 {
            d5 = crate::scene::deflection(&ls, &r.u)?.unwrap_or(f64::NAN);
        }
    }
    Ok(Fig9Bench {
        dofs: model.solver.n_free(),
        meshing_s,
        read_s,
        assembly_s: model.timings.assembly,
        analysis_s: model.timings.analysis,
        factorisation_s: model.timings.factorisation,
        condensed_s: model.timings.condensed,
        sweep_s: t.elapsed().as_secs_f64(),
        solves,
        flops: st.flops,
        nnz_l: st.nnz_l,
        deflection_5mn_m: d5,
    })
}

/// The default scene (pair-quarter TET10) on the mesh `spec`, made with
/// gmsh into `mesh_dir` on first use: the scene, the meshing time (s,
/// as recorded when it was made) and the read time (s).
pub fn pair_scene(
    spec: crate::study::MeshSpec,
    mesh_dir: &std::path::Path,
) -> anyhow::Result<(crate::scene::LoadedScene, f64, f64)> {
    use crate::study::{self, Config, SceneKind, DEFAULT_LENGTH_M};
    let cfg = Config {
        scene: SceneKind::PairQuarter,
        order: 2,
        mesh: spec,
        length_m: DEFAULT_LENGTH_M,
    };
    let (mesh, meshing_s) = study::ensure_mesh(&cfg, mesh_dir)?;
    let t = Instant::now();
    let ls = study::load_scene(&cfg, &mesh)?;
    Ok((ls, meshing_s, t.elapsed().as_secs_f64()))
}

/// One measured solve.
#[derive(Clone, Debug)]
pub struct BenchRow {
    /// Label.
    pub label: String,
    /// Free DOFs.
    pub dofs: usize,
    /// Cells.
    pub cells: usize,
    /// Assembly time (pattern + stiffness), s.
    pub assembly_s: f64,
    /// Ordering + symbolic analysis, s.
    pub analysis_s: f64,
    /// The ordering alone (graph and METIS), s.
    pub ordering_s: f64,
    /// Numeric factorisation, s.
    pub factorisation_s: f64,
    /// Of the factorisation's CPU time, the system's
    /// ([`factor::system_time`]), s.
    pub factorisation_sys_s: Option<f64>,
    /// One solve with residual check, s.
    pub solve_s: f64,
    /// nnz(L).
    pub nnz_l: usize,
    /// Factorisation operation count.
    pub flops: f64,
}

impl BenchRow {
    /// The factorisation's rate, GFLOP/s.
    pub fn gflops(&self) -> f64 {
        self.flops / self.factorisation_s / 1e9
    }
}

/// The bench's problem: the TET10 unit box of n×n×n cells, silicon-like
/// isotropic (169 GPa, 0.22), clamped on x = 0 and loaded by 1 N along −y
/// on x = 1. Returns the mesh, material, constraints and load (N).
pub fn box_problem(n: usize) -> anyhow::Result<(fem::Mesh, Material, Constraints, Vec<f64>)> {
    let mesh = generate::box_mesh([n, n, n], [1.0, 1.0, 1.0], CellKind::Tet10);
    let mat = Material::isotropic(169e9, 0.22)?;
    let mut cons = Constraints::new(3 * mesh.n_nodes());
    cons.fix_nodes(&mesh.surface_nodes("xmin")?, [true; 3], [0.0; 3]);
    let mut f = vec![0.0; 3 * mesh.n_nodes()];
    fem::surface::add_total_force(&mesh, "xmax", [0.0, -1.0, 0.0], &mut f)?;
    Ok((mesh, mat, cons, f))
}

/// Clamped TET10 unit box under a face load, solved with `ordering`
/// (METIS on the corner graph, as every model orders).
pub fn measure(n: usize, ordering: Ordering, label: &str) -> anyhow::Result<BenchRow> {
    measure_on(n, ordering, true, label)
}

/// [`measure`], with METIS on the corner graph (`corners`) or on the node
/// graph.
fn measure_on(
    n: usize,
    ordering: Ordering,
    corners: bool,
    label: &str,
) -> anyhow::Result<BenchRow> {
    let (mesh, mat, cons, f) = box_problem(n)?;
    let t0 = Instant::now();
    let asm = fem::assembly::Assembler::new(&mesh, &[]);
    let k = asm.stiffness(&mesh, &mat)?;
    let assembly_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let opts = AnalysisOptions {
        corners: corners.then(|| fem::element::corner_pairs(&mesh)).flatten(),
        ..ordering.into()
    };
    let mut sys = fem::system::ReducedSystem::new(&asm.pattern, &cons, &mesh.node_tags, &opts)?;
    let analysis_s = t1.elapsed().as_secs_f64();
    let values = sys.reduced_values(&k);
    let (t2, s2) = (Instant::now(), factor::system_time());
    sys.factorize(values)?;
    let factorisation_s = t2.elapsed().as_secs_f64();
    let factorisation_sys_s = s2.zip(factor::system_time()).map(|(a, b)| b - a);
    let t3 = Instant::now();
    let _sol = sys.solve(&asm.pattern, &k, &cons, &f)?;
    let solve_s = t3.elapsed().as_secs_f64();
    let st = sys.stats();
    let ordering_s = sys.solver().analysis_timings().ordering_s;
    Ok(BenchRow {
        label: label.into(),
        ordering_s,
        dofs: st.n,
        cells: mesh.n_cells(),
        assembly_s,
        analysis_s,
        factorisation_s,
        factorisation_sys_s,
        solve_s,
        nnz_l: st.nnz_l,
        flops: st.flops,
    })
}

/// The box of `row` solved again with METIS on the node graph instead of
/// the corner graph, right after `row`'s run: the ordering's time, the
/// factor's operations and the factorisation's time against `row`'s.
/// Returns the node-graph run.
fn print_node_graph(n: usize, row: &BenchRow) -> anyhow::Result<BenchRow> {
    let nodes = measure_on(n, Ordering::Metis, false, "node graph")?;
    println!(
        "  METIS on the corner graph against the node graph: ordering {:.3} s against {:.3} s ({:.1}x faster); operations {:.3}x, nnz(L) {:.3}x; factorisation {:.3} s against {:.3} s ({:.3}x; {:.1} against {:.1} GFLOP/s; the second reuses the memory the first freed, so only the operations compare the orderings)",
        row.ordering_s,
        nodes.ordering_s,
        nodes.ordering_s / row.ordering_s,
        row.flops / nodes.flops,
        row.nnz_l as f64 / nodes.nnz_l as f64,
        row.factorisation_s,
        nodes.factorisation_s,
        row.factorisation_s / nodes.factorisation_s,
        row.gflops(),
        nodes.gflops()
    );
    Ok(nodes)
}

/// The main case's rate against the FMA peak `peak` (GFLOP/s), with its
/// system time and the node-graph run's after it.
///
/// The process's first factorisation of this size writes most of its
/// factor into memory the process has not used. On the project's VM,
/// whose freed pages go back to the host, that cost 1.17-1.42x against
/// the node-graph run right after it, and 1.01-1.10x right after the
/// VM's memory had been written once (README, Speed; 2026-12-24). The
/// node-graph run and the loops after it reuse the blocks the allocator
/// kept (`hugepages::retain`); the system time shows the difference.
fn print_first_factorisation(big: &BenchRow, nodes: &BenchRow, peak: f64, threads: usize) {
    let share = |r: &BenchRow| 100.0 * r.gflops() / peak;
    let sys = |r: &BenchRow| {
        r.factorisation_sys_s
            .map_or("-".to_string(), |x| format!("{x:.2}"))
    };
    println!(
        "  factorisation: {:.1} GFLOP/s = {:.0}% of the measured {threads}-core FMA peak ({threads} x one core); the process's first factorisation of this size, its factor (at least nnz(L) x 8 B = {:.1} GB) mostly in fresh memory, {} s of system time (the node-graph run right after it, in memory the allocator kept: {:.0}%, {} s)",
        big.gflops(),
        share(big),
        8.0 * big.nnz_l as f64 / 1e9,
        sys(big),
        share(nodes),
        sys(nodes)
    );
}

fn print_row(r: &BenchRow) {
    println!(
        "{:<22} {:>8} {:>7} {:>9.3} {:>10.0} {:>9.3} {:>9.3} {:>8.1} {:>8.3} {:>9.1}",
        r.label,
        r.dofs,
        r.cells,
        r.assembly_s,
        r.cells as f64 / r.assembly_s,
        r.analysis_s,
        r.factorisation_s,
        r.gflops(),
        r.solve_s,
        r.nnz_l as f64 / 1e6
    );
}

/// The FMA peak of this run, GFLOP/s: one core, and `threads` cores
/// running the loop at the same time ([`crate::sysinfo::fma_peak_gflops`]).
#[derive(Clone, Copy, Debug)]
pub struct Peak {
    /// One core.
    pub one: f64,
    /// `threads` cores running the loop together (less than `threads` ×
    /// `one` where the cores share a power or frequency budget).
    pub together: f64,
    /// Threads of the run.
    pub threads: usize,
}

impl Peak {
    /// Measures both rates now (each the best of three) and prints them
    /// with the one-chain check.
    fn measure(threads: usize) -> Self {
        let one = (0..3)
            .map(|_| fma_peak_one_core())
            .max_by(|a, b| a.gflops.total_cmp(&b.gflops))
            .expect("three measurements");
        let together = (0..3)
            .map(|_| fma_peak_gflops(threads))
            .fold(f64::NAN, f64::max);
        println!(
            "  FMA peak: {:.1} GFLOP/s on one core, {together:.1} on {threads} at once; one dependent chain {:.1} ({:.1} FMAs in flight)",
            one.gflops,
            one.one_chain_gflops,
            one.gflops / one.one_chain_gflops
        );
        Peak {
            one: one.gflops,
            together,
            threads,
        }
    }

    /// The peak that the percentages of `threads` threads are of: the
    /// larger of `threads` × one core and the cores measured together,
    /// so that a share of a busy or throttled machine does not read high.
    pub fn all(&self) -> f64 {
        (self.threads as f64 * self.one).max(self.together)
    }

    /// The larger of two measurements (a lower one means other processes
    /// shared the cores).
    fn max(self, o: Peak) -> Peak {
        Peak {
            one: self.one.max(o.one),
            together: self.together.max(o.together),
            threads: self.threads,
        }
    }
}

/// Runs the benchmark and prints a table.
pub fn run(args: &BenchOptions) -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    println!(
        "latchfem bench: {threads} threads; transparent huge pages: {}; {}",
        crate::hugepages::thp_mode().unwrap_or_else(|| "unknown".into()),
        crate::hugepages::advice::choice().map_or_else(
            || "huge-page advice not configured (advised by default)".into(),
            |c| c.describe()
        )
    );
    let touch = crate::sysinfo::touch_rates();
    println!(
        "  fresh memory: first write {:.2} GB/s, rewrite {:.1} GB/s ({:.0} MiB; the first write pays the page faults, the kernel's zeroing and, on a VM, the host's backing: every fresh byte of a run costs that before its use)",
        touch.first_gbs,
        touch.rewrite_gbs,
        crate::sysinfo::TOUCH_BYTES as f64 / (1 << 20) as f64
    );
    let peak1 = Peak::measure(threads);
    // The best peak measured so far in the run (the percentages after the
    // factorisation comparison use both measurements).
    let mut best = peak1;
    println!(
        "{:<22} {:>8} {:>7} {:>9} {:>10} {:>9} {:>9} {:>8} {:>8} {:>9}",
        "case",
        "dofs",
        "cells",
        "asm_s",
        "cells/s",
        "anal_s",
        "fact_s",
        "GFLOP/s",
        "solve_s",
        "nnzL_1e6"
    );
    if !args.no_compare {
        let m = measure(
            args.n_compare,
            Ordering::Metis,
            &format!("box{} TET10 METIS", args.n_compare),
        )?;
        print_row(&m);
        let a = measure(
            args.n_compare,
            Ordering::Amd,
            &format!("box{} TET10 AMD", args.n_compare),
        )?;
        print_row(&a);
        println!(
            "  AMD / METIS: nnz(L) {:.2}x, flops {:.2}x, factorisation time {:.2}x",
            a.nnz_l as f64 / m.nnz_l as f64,
            a.flops / m.flops,
            a.factorisation_s / m.factorisation_s
        );
    }
    let big = measure(
        args.n,
        Ordering::Metis,
        &format!("box{} TET10 METIS", args.n),
    )?;
    print_row(&big);
    let nodes = print_node_graph(args.n, &big)?;
    print_first_factorisation(&big, &nodes, peak1.all(), threads);
    if args.factor_repeats > 0 {
        let c = factor::compare(args.n, args.factor_repeats)?;
        // The peak again after the comparison: a lower figure means other
        // processes shared the cores; the larger one is the machine's.
        let again = Peak::measure(threads);
        let peak = peak1.max(again);
        best = peak;
        println!(
            "  FMA peak measured before/after: {:.1}/{:.1} GFLOP/s on one core, {:.1}/{:.1} on {threads} at once; percentages are of {:.1} ({threads} x the larger one-core figure, or the cores together if higher)",
            peak1.one, again.one, peak1.together, again.together, peak.all()
        );
        factor::print(&c, &peak);
    }
    if args.contact_pairs > 0 {
        contact::print(&contact::compare(args.contact_pairs)?);
    }
    if args.sweep_pairs > 0 {
        contact::print_sweep(&contact::sweep(args.sweep_pairs)?);
    }
    let mixed_meshes = args.mixed_meshes()?;
    if !mixed_meshes.is_empty() {
        mixed::print(&mixed::on_box(args.n)?);
        for spec in mixed_meshes {
            mixed::print(&mixed::on_pair(spec, &args.mesh_dir)?);
        }
    }
    if !args.no_fig9 {
        let b = fig9_sweep(args.fig9_mesh, &args.mesh_dir)?;
        let total = b.meshing_s
            + b.read_s
            + b.assembly_s
            + b.analysis_s
            + b.factorisation_s
            + b.condensed_s
            + b.sweep_s;
        let gf = b.flops / b.factorisation_s / 1e9;
        println!(
            "Fig. 9 sweep (8 forces, pair-quarter TET10 {}, {} free DOFs, nnz(L) {:.1}M): total {:.1} s",
            args.fig9_mesh.label(),
            b.dofs,
            b.nnz_l as f64 / 1e6,
            total
        );
        for (name, t) in [
            ("meshing (gmsh)", b.meshing_s),
            ("read", b.read_s),
            ("assembly", b.assembly_s),
            ("analysis", b.analysis_s),
            ("factorisation", b.factorisation_s),
            ("condensed system", b.condensed_s),
            ("contact sweep", b.sweep_s),
        ] {
            println!("  {name:<16} {t:>8.2} s  {:>5.1}%", 100.0 * t / total);
        }
        println!(
            "  contact sweep: {} linear solves; deflection at 5 mN {:.4} nm",
            b.solves,
            b.deflection_5mn_m * 1e9
        );
        println!(
            "  factorisation: {gf:.1} GFLOP/s = {:.0}% of the measured {threads}-core FMA peak ({:.0}% of one core's)",
            100.0 * gf / best.all(),
            100.0 * gf / best.one
        );
    }
    for &tol in &args.fig9_certified {
        certified::run_and_print(tol, &args.mesh_dir)?;
    }
    if let Some(p) = peak_memory_bytes() {
        println!(
            "  peak resident memory of the run: {:.2} GB",
            p as f64 / 1e9
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(mixed: &str) -> BenchOptions {
        BenchOptions {
            n: 4,
            n_compare: 4,
            no_compare: true,
            fig9_mesh: crate::study::parse_fig9_mesh(crate::study::FIG9_MESH).unwrap(),
            no_fig9: true,
            fig9_certified: Vec::new(),
            mesh_dir: "unused".into(),
            factor_repeats: 0,
            contact_pairs: 0,
            sweep_pairs: 0,
            mixed: mixed.into(),
        }
    }

    /// Goal: `--mixed` takes "none" or comma-separated mesh specs, and a
    /// spec that does not parse is refused naming the flag and the spec.
    #[test]
    fn mixed_meshes_parse_or_name_the_bad_spec() {
        assert!(opts("none").mixed_meshes().unwrap().is_empty());
        assert_eq!(
            opts("plateau:28:1, graded:2").mixed_meshes().unwrap().len(),
            2
        );
        let e = opts("plateau:28:1,plateau:x")
            .mixed_meshes()
            .unwrap_err()
            .to_string();
        assert!(e.contains("--mixed") && e.contains("plateau:x"), "{e}");
    }
}
