//! Mixed precision (issue 16, target 5): a single-precision factor of the
//! same symbolic structure, its solves corrected in double precision by
//! iterative refinement or by preconditioned conjugate gradients
//! (`fem::mixed`), against the double-precision factor and solve, on the
//! TET10 box and on a pair-quarter mesh of the verification report (its
//! elasticity twin with both bodies held, as in the contact comparison).

use std::time::Instant;

use fem::mixed::{self, Correction};
use fem::problem::{ModelSetup, StaticModel};

/// One correction method's solve.
#[derive(Clone, Debug)]
pub struct CorrectedSolve {
    /// The method.
    pub how: Correction,
    /// Wall time, s.
    pub time_s: f64,
    /// Relative residual after each step.
    pub residuals: Vec<f64>,
    /// Reached the tolerance.
    pub converged: bool,
    /// max |x − x_f64| / max |x_f64|.
    pub rel_diff: f64,
}

/// One case.
#[derive(Clone, Debug)]
pub struct MixedRun {
    /// What was solved.
    pub label: String,
    /// Free DOFs.
    pub dofs: usize,
    /// Factorisation wall times (f64, f32), s.
    pub factor_s: (f64, f64),
    /// Bytes of the factor's values (f64, f32).
    pub factor_bytes: (usize, usize),
    /// The f64 solve: wall time, s, and its relative residual.
    pub solve_f64: (f64, f64),
    /// The single factor's error when it failed (a pivot lost in f32).
    pub single_error: Option<String>,
    /// The corrected solves.
    pub corrected: Vec<CorrectedSolve>,
}

fn residual(model: &StaticModel, x: &[f64], b: &[f64]) -> f64 {
    let mut ax = vec![0.0; b.len()];
    model.sys.reduced_matvec(x, &mut ax);
    let r: f64 = b.iter().zip(&ax).map(|(b, a)| (b - a) * (b - a)).sum();
    let bn: f64 = b.iter().map(|v| v * v).sum();
    (r / bn).sqrt()
}

/// Measures one model with its reduced load `b`.
fn measure(label: String, model: &StaticModel, b: &[f64]) -> anyhow::Result<MixedRun> {
    let t = Instant::now();
    let mut x64 = b.to_vec();
    model.sys.solver().solve_in_place(&mut x64, 1);
    let solve_s = t.elapsed().as_secs_f64();
    let r64 = residual(model, &x64, b);
    let scale = x64.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let st = model.sys.stats();
    let t = Instant::now();
    let single = model.sys.factorize_single();
    let f32_s = t.elapsed().as_secs_f64();
    let mut run = MixedRun {
        label,
        dofs: st.n,
        factor_s: (model.timings.factorisation, f32_s),
        factor_bytes: (8 * st.stored_l, 4 * st.stored_l),
        solve_f64: (solve_s, r64),
        single_error: None,
        corrected: Vec::new(),
    };
    let f = match single {
        Ok(f) => f,
        Err(e) => {
            run.single_error = Some(e.to_string());
            return Ok(run);
        }
    };
    // The f64 solve's own residual floor, with the headroom of round-off.
    let tol = (10.0 * r64).max(1e-14);
    for how in [Correction::Refinement, Correction::Pcg] {
        let t = Instant::now();
        let s = mixed::solve(&model.sys.single_operator(&f), b, how, tol, 50)?;
        let time_s = t.elapsed().as_secs_f64();
        let diff =
            s.x.iter()
                .zip(&x64)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        run.corrected.push(CorrectedSolve {
            how,
            time_s,
            residuals: s.residuals,
            converged: s.converged,
            rel_diff: diff / scale,
        });
    }
    Ok(run)
}

/// The f64 baseline on faer's loop, whose symbolic structure the f32
/// factor shares (the two factorisations then do the same operations).
fn faer_loop(mut analysis: fem::linsolve::AnalysisOptions) -> ModelSetup {
    analysis.numeric = fem::linsolve::Numeric::Faer;
    ModelSetup {
        analysis,
        ..Default::default()
    }
}

/// The TET10 box of side `n` (`super::box_problem`).
pub fn on_box(n: usize) -> anyhow::Result<MixedRun> {
    let (mesh, mat, cons, f) = super::box_problem(n)?;
    let model = StaticModel::new(&mesh, &mat, cons, &faer_loop(Default::default()), |_, _| {})?;
    let b: Vec<f64> = model.sys.dof_of_free.iter().map(|&d| f[d]).collect();
    measure(format!("box{n} TET10"), &model, &b)
}

/// The elasticity twin (both bodies held) of the pair-quarter mesh `spec`,
/// at 5 mN (total).
pub fn on_pair(
    spec: crate::study::MeshSpec,
    mesh_dir: &std::path::Path,
) -> anyhow::Result<MixedRun> {
    let (pair, _, _) = super::pair_scene(spec, mesh_dir)?;
    let ls = super::contact::held(&pair)?;
    let (cons, _) = crate::scene::constraints(&ls)?;
    let f = crate::scene::load_vector(&ls, 1.0)?;
    let setup = faer_loop(ls.ordering.into());
    let model = StaticModel::new(&ls.mesh, &ls.material, cons, &setup, |_, _| {})?;
    let b: Vec<f64> = model.sys.dof_of_free.iter().map(|&d| f[d]).collect();
    measure(format!("pair-quarter {} held", spec.label()), &model, &b)
}

/// Prints one case.
pub fn print(r: &MixedRun) {
    println!(
        "Mixed precision on {} ({} free DOFs): factorisation f64 {:.2} s, f32 {:.2} s ({:.2}x); factor {:.2} GB against {:.2} GB; f64 solve {:.3} s, residual {:.1e}",
        r.label,
        r.dofs,
        r.factor_s.0,
        r.factor_s.1,
        r.factor_s.1 / r.factor_s.0,
        r.factor_bytes.1 as f64 / 1e9,
        r.factor_bytes.0 as f64 / 1e9,
        r.solve_f64.0,
        r.solve_f64.1
    );
    if let Some(e) = &r.single_error {
        println!("  the f32 factorisation failed: {e}");
    }
    for c in &r.corrected {
        let steps: Vec<String> = c.residuals.iter().map(|v| format!("{v:.1e}")).collect();
        println!(
            "  {:?}: {} ({} steps, {:.2} s = {:.1} f64 solves): residuals {}; max |x - x_f64| {:.1e} of max |x_f64|",
            c.how,
            if c.converged { "reached the f64 floor" } else { "did not reach the f64 floor" },
            c.residuals.len() - 1,
            c.time_s,
            c.time_s / r.solve_f64.0,
            steps.join(" "),
            c.rel_diff
        );
    }
}
