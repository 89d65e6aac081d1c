//! The report's summary (placed before §1): the converged deflection and
//! its uncertainty, the plateau references, the FEM secant against k_c and
//! Eq. (3), the pair's target lines, what the scene needs, the ANSYS-like
//! set-up and the check counts, every number from the sections' data.

use std::fmt::Write as _;

use super::checks::Checks;
use super::context::Context;
use super::paper_setup::SetupData;
use super::plateau::PlateauData;
use super::scene_needs::SceneData;
use super::speed::{scatter_text, target_text, SpeedData};
use super::text::{count_word, pct, range, rel, span_text};
use crate::study::SceneKind;

/// The sections the summary quotes.
pub struct Inputs<'a> {
    /// §1b (full run only).
    pub plateau: Option<&'a PlateauData>,
    /// §2.
    pub speed: &'a SpeedData,
    /// §3.
    pub scene: &'a SceneData,
    /// §4.
    pub setup: &'a SetupData,
    /// §5: Eq. (3)'s secant at 5 mN and the default length, N/m.
    pub pt_secant: f64,
    /// The checks.
    pub checks: &'a Checks,
}

fn first_bullets(ctx: &Context, s: &Inputs, sm: &mut String) -> anyhow::Result<()> {
    let refs = ctx.refs;
    let ref5 = s.setup.ref5;
    let t4 = refs.graded("pair-quarter", "TET4").at(5e-3);
    let n10 = ctx.solved.pq_family().len();
    let n4 = ctx.solved.families[&("pair-quarter".to_string(), "TET4".to_string())].len();
    let order = match t4 {
        Some(e) if (e.order - 2.0).abs() <= 0.5 => "with the theoretical order 2".to_string(),
        Some(e) => format!("with order p = {:.2}, not the theoretical 2", e.order),
        None => String::new(),
    };
    writeln!(sm, "- Converged deflection of the pair at 5 mN: δ∞ = {:.4} ± {:.4} nm (pair-quarter TET10, {} levels; TET4's {} levels give {:.4} ± {:.4} nm {order}). The TET10 levels scatter by ±{}% without a visible trend, so this reference is good to {:.1}%: errors of 0.1% and 0.01% cannot be certified against the graded fit alone (§1b gives a finer reference).", ref5.value * 1e9, ref5.error * 1e9, count_word(n10), count_word(n4),
        t4.map(|e| e.value * 1e9).unwrap_or(f64::NAN),
        t4.map(|e| e.error * 1e9).unwrap_or(f64::NAN),
        scatter_text(s.speed), 100.0 * s.speed.u_ref)?;
    Ok(())
}

fn plateau_bullets(ctx: &Context, s: &Inputs, sm: &mut String, prefix: &str) -> anyhow::Result<()> {
    let refs = ctx.refs;
    let ref5 = s.setup.ref5;
    let Some(e) = refs.plateau.get("pair-quarter").and_then(|r| r.at(5e-3)) else {
        writeln!(sm, "- Why the graded levels scatter, and a mesh family that converges smoothly (the full run solves it as §1b): [plateau.md]({prefix}plateau.md).")?;
        return Ok(());
    };
    let inside = if (e.value - ref5.value).abs() <= ref5.error {
        "inside its U"
    } else {
        "outside its U but within the sum of both (check plateau.pair-quarter.vs_graded.5.0mN)"
    };
    writeln!(sm, "- Plateau meshes (§1b; h = h_c over the whole contact patch, which the graded family does not give: [plateau.md]({prefix}plateau.md)): δ(5 mN) = {:.4} ± {:.4} nm ({:.1e} relative), {} from the graded fit and {inside}; §2 measures errors against this bound, so its 0.1% rows are resolved (with the error bounds that include the reference's U).", e.value * 1e9, e.error * 1e9, e.error / e.value, pct(rel(e.value, ref5.value)))?;
    let has_small = ctx
        .solved
        .plateau_small
        .get("pair-quarter")
        .is_some_and(|v| !v.is_empty());
    let e05 = refs
        .plateau
        .get("pair-quarter")
        .and_then(|r| r.at(super::plan::CONVERGENCE_FORCES_N[0]))
        .filter(|_| has_small);
    if let (Some(e05), Some(p)) = (e05, s.plateau) {
        writeln!(sm, "- 0.5 mN has its own plateau family (the default plateau leaves {:.1} elements per half-width there): δ(0.5 mN) = {:.5} ± {:.5} nm ({:.1e} relative).", p.b[0] / p.levels[1].0, e05.value * 1e9, e05.error * 1e9, e05.error / e05.value)?;
    }
    Ok(())
}

fn scene_bullet(ctx: &Context, s: &Inputs, sm: &mut String) -> anyhow::Result<()> {
    let sc = s.scene;
    let plane5 = ctx
        .refs
        .plane()
        .at(5e-3)
        .map(|e| e.value)
        .unwrap_or(f64::NAN);
    let time = sc
        .plane_time_ratio
        .map_or("at a time not measured in this run".to_string(), |r| {
            format!(
                "at {} of its time on the same TET10 meshes",
                span_text(r, 2)
            )
        });
    let pair = {
        let t: Vec<f64> = sc.pair_rows.iter().map(|r| r.time_ratio).collect();
        let m: Vec<f64> = sc.pair_rows.iter().filter_map(|r| r.memory_ratio).collect();
        match (range(&t), range(&m)) {
            (Some(t), Some(m)) => format!(
                "at {}x the time and {}x the memory",
                span_text(t, 1),
                span_text(m, 1)
            ),
            (Some(t), None) => format!("at {}x the time", span_text(t, 1)),
            _ => "(not solved in this run)".to_string(),
        }
    };
    let iso = s.scene.iso_ratios(ctx);
    let iso_text = match range(&iso) {
        None => "isotropic meshes were not solved in this run".to_string(),
        Some((lo, hi)) if lo > 1.0 => format!(
            "graded extruded meshes beat isotropic ones ({:.1}-{:.1}x the time for the same or worse error)",
            lo, hi
        ),
        Some((lo, hi)) => format!(
            "isotropic meshes take {:.1}-{:.1}x the graded family's time for the same or worse error",
            lo, hi
        ),
    };
    let uni: Vec<f64> = sc
        .other_rows
        .iter()
        .filter(|o| !o.isotropic)
        .map(|o| 100.0 * o.max_err)
        .collect();
    let uni_text = match range(&uni) {
        None => "uniform ones were not solved".to_string(),
        Some(r) if r.0 >= 100.0 => {
            format!("uniform ones are unusable (errors of {}%)", span_text(r, 0))
        }
        Some(r) => format!("uniform ones reach errors of {}%", span_text(r, 0)),
    };
    writeln!(sm, "- What the scene needs: plane-quarter's deflection is {} from pair-quarter's at 5 mN (it has no body A and no fixed face), {time}; the full pair equals pair-quarter to the discretisation error (§3) {pair}; {iso_text} and {uni_text}.", pct(rel(plane5, s.setup.ref5.value)))?;
    Ok(())
}

/// The Markdown of the summary; `prefix` links the report to the output
/// directory.
pub fn render(ctx: &Context, s: &Inputs, prefix: &str) -> anyhow::Result<String> {
    let mut sm = String::new();
    let ref5 = s.setup.ref5;
    let all = &ctx.solved.records;
    writeln!(sm, "## Summary\n")?;
    first_bullets(ctx, s, &mut sm)?;
    plateau_bullets(ctx, s, &mut sm, prefix)?;
    let k = 5e-3 / ref5.value;
    let uk = k * ref5.error / ref5.value;
    let k_c = ctx.opts.k_c;
    writeln!(sm, "- FEM secant at 5 mN: {:.4e} ± {:.1e} N/m; the paper's k_c = {:.4e} N/m is {} from it, Eq. (3)'s secant {}.", k, uk, k_c, pct(rel(k_c, k)), pct(rel(s.pt_secant, k)))?;
    for t in &s.speed.targets {
        if t.group.starts_with("the pair") {
            writeln!(
                sm,
                "- {} on the pair (errors with the reference's U added, every force): {}",
                t.name,
                target_text(t, all)
            )?;
        }
    }
    for p in &ctx.solved.fig9_paths {
        let fine = p.certified.finest();
        let time = p.certified.levels_s();
        let inside = super::fig9_path::against_reference(ctx, p)
            .iter()
            .all(|a| a.inside());
        writeln!(
            sm,
            "- The certified path of `latchfem fig9 --tolerance {:.0e}` (§2; every one of the 8 forces bounded by its own levels): {} levels, finest {} free DOFs, {:.1} s of levels, worst bound {}; {} the plateau reference with its U at the reference's forces.",
            p.tolerance,
            p.certified.levels.len(),
            fine.free_dofs,
            time,
            p.certified
                .worst_relative()
                .map_or("none".to_string(), |w| format!("{w:.2e}")),
            if inside { "inside" } else { "outside" }
        )?;
    }
    scene_bullet(ctx, s, &mut sm)?;
    let an = &all[s.setup.ansys];
    debug_assert_eq!(an.config.scene, SceneKind::Pair);
    writeln!(sm, "- The ANSYS-like set-up (uniform {:.0}k TET10, penalty factor 1): {} at 5 mN with our mortar contact ({} with exact enforcement); see §4 for why most of it is specific to a weighted gap on elements wider than the contact zone.", an.cells as f64 / 1e3, pct(s.setup.pen_total), pct(s.setup.mesh_err))?;
    writeln!(
        sm,
        "- {} gating checks failed; {} findings exceeded their tolerance (listed at the end).\n",
        s.checks.failed().len(),
        s.checks.exceeded()
    )?;
    Ok(sm)
}
