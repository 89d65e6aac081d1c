//! `latchfem verify [--quick] [--out DIR]`: the verification report.
//!
//! 1. Mesh convergence of the deflection at 0.5, 5 and 10 mN on
//!    `pair-quarter` and `plane-quarter`, TET4 and TET10, on a self-similar
//!    family of graded meshes (every size of level 3 scaled by s): observed
//!    order with h from the DOF count, Richardson extrapolation with an
//!    error estimate ([`richardson`]), and the error of every level.
//! 2. Speed against error: the wall time of every phase, DOFs, peak memory
//!    and error of every configuration; which one reaches 1%, 0.1%, 0.01%
//!    fastest.
//! 3. What the scene needs: `pair` against `pair-quarter` against
//!    `plane-quarter`, and graded against isotropic and uniform meshes.
//! 4. The paper's FE set-up: ~88k uniform TET10 over the full pair, penalty
//!    factor 1 and augmented Lagrangian with FTOLN 0.1, against the
//!    converged value; and the penalty error alone on a graded mesh.
//! 5. Eq. (3), Johnson and the linear k_c against the converged FEM over
//!    0.1-10 mN, for cylinder lengths 10, 25, 50, 100 µm (`length_study.csv`),
//!    each certified through the path of `latchfem law` ([`crate::law::certify`]):
//!    every row inside its own bound, and the bound below 0.2% in the full
//!    run (gating).
//!
//! Every comparison is a [`Check`] with a stated tolerance and reason; the
//! command exits non-zero naming every failed check. `--quick` runs the
//! same studies on coarser meshes (minutes on 2 cores) with tolerances
//! widened for those meshes.
//!
//! Writes `DIR/verification.md` (or `--report FILE`), the CSVs and SVGs it
//! links, and `DIR/verify.json` with every record.
//!
//! Layout: [`plan`] (which configurations, solved in order), [`cache`]
//! (`--reuse`: the records and certified lengths of `verify.json`), [`references`] (the fits and
//! bounds), [`checks`] (every check, in order), and one module per report
//! section, each with `analyse` (numbers) and `render` (Markdown):
//! [`header`], [`summary`], [`convergence`] (§1), [`plateau`] (§1b),
//! [`speed`] (§2), [`scene_needs`] (§3), [`paper_setup`] (§4), [`laws`]
//! (§5), [`latch`] (§5b), [`small_strain`], [`hard_cases`], [`crosscheck`].

pub mod cache;
pub mod checks;
pub mod context;
pub mod convergence;
pub mod crosscheck;
pub mod fig9_path;
pub mod hard_cases;
pub mod header;
pub mod latch;
pub mod laws;
pub mod paper_setup;
pub mod plan;
pub mod plateau;
pub mod references;
pub mod scene_needs;
pub mod small_strain;
pub mod speed;
pub mod summary;
pub mod text;

pub use checks::Check;
pub use context::VerifyOptions;
pub use plan::{CONVERGENCE_FORCES_N, STUDY_LENGTHS_M};
pub use references::richardson;
pub use references::{plateau_estimate, reference_of, remaining_change, Estimate, Reference};
pub use small_strain::small_strain_warning;

use std::path::Path;

use anyhow::{bail, Context as _};

use context::Context;
use plan::Plan;
use references::References;

/// Runs the verification and writes the report; fails naming every failed
/// gating check.
pub fn run(o: &VerifyOptions) -> anyhow::Result<()> {
    let plan = Plan::new(o.quick);
    let t_all = std::time::Instant::now();
    let out = &o.out;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mesh_dir = o.mesh_dir.clone().unwrap_or_else(|| out.join("meshes"));
    let report_path = o
        .report
        .clone()
        .unwrap_or_else(|| out.join("verification.md"));
    let cache = cache::Cache::open(out, &mesh_dir, o.reuse)?;
    let solved = plan::solve_all(&plan, &cache)?;
    let refs = References::compute(&plan, &solved)?;
    let ctx = Context::new(&plan, &solved, &refs, o)?;

    // Analysis: numbers only.
    let conv = convergence::analyse(&ctx);
    let plat = plateau::analyse(&ctx)?;
    let speed = speed::analyse(&ctx)?;
    let scene = scene_needs::analyse(&ctx);
    let setup = paper_setup::analyse(&ctx)?;
    let laws = laws::analyse(&ctx)?;
    let latch = latch::analyse(&ctx)?;
    let strain =
        small_strain::analyse(crate::study::DEFAULT_LENGTH_M, ctx.radius_m, &ctx.material)?;
    let hard = hard_cases::statements(&ctx.material, ctx.radius_m, crate::study::DEFAULT_LENGTH_M)?;
    let checks = checks::all(
        &ctx,
        &checks::Sections {
            scene: &scene,
            setup: &setup,
            laws: &laws,
            latch: &latch,
        },
    );
    let head = header::analyse(&ctx, &cache.run);

    // Files the report links.
    convergence::write_files(&conv, out)?;
    speed::write_files(&speed, &ctx, out)?;
    laws::write_files(&laws, out)?;
    latch::write_files(&latch, out)?;

    // The report.
    let prefix = text::link_prefix(&report_path, out);
    let summary_inputs = summary::Inputs {
        plateau: plat.as_ref(),
        speed: &speed,
        scene: &scene,
        setup: &setup,
        pt_secant: laws.lengths[0].kpt,
        checks: &checks,
    };
    let mut md = header::render(&head, &ctx)?;
    md += &summary::render(&ctx, &summary_inputs, &prefix)?;
    md += &convergence::render(&conv, &prefix)?;
    if let Some(p) = &plat {
        md += &plateau::render(p, &laws, &prefix)?;
    }
    md += &speed::render(&speed, &ctx, &prefix)?;
    md += &fig9_path::render(&ctx)?;
    md += &scene_needs::render(&scene, &ctx)?;
    md += &paper_setup::render(&setup, &ctx)?;
    md += &laws::render(&laws, &prefix)?;
    md += &latch::render(&latch, &prefix)?;
    md += &small_strain::render(&strain)?;
    md += &hard_cases::render(&hard);
    md += &crosscheck::render();
    md += &checks::render(&checks)?;
    write_report(&report_path, &md)?;
    let laws: Vec<_> = solved
        .lengths
        .iter()
        .chain(&solved.fig9_paths)
        .cloned()
        .collect();
    cache::write_json(out, &cache.run, &solved.records, &laws, &refs, &checks.0)?;

    let failed = checks.failed();
    println!(
        "latchfem verify{}: {} configurations in {:.1} min; reference δ∞(5 mN) = {:.4} ± {:.4} nm (pair-quarter TET10); {} checks, {} failed; report {}",
        if plan.quick { " --quick" } else { "" },
        solved.records.len(),
        t_all.elapsed().as_secs_f64() / 60.0,
        setup.ref5.value * 1e9,
        setup.ref5.error * 1e9,
        checks.0.len(),
        failed.len(),
        report_path.display()
    );
    if !failed.is_empty() {
        bail!(
            "verification failed: {}",
            failed
                .iter()
                .map(|c| format!("{} ({} vs {})", c.name, c.value, c.tolerance))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    Ok(())
}

fn write_report(path: &Path, md: &str) -> anyhow::Result<()> {
    if let Some(p) = path.parent() {
        if !p.as_os_str().is_empty() {
            std::fs::create_dir_all(p)?;
        }
    }
    std::fs::write(path, md).with_context(|| format!("writing {}", path.display()))
}
