//! §2, the certified path of `latchfem fig9`: the paper's design through
//! the mesh family of `law::design` at each tolerance of the plan, its
//! levels and times, and its finest level against the plateau reference
//! of §1b at the reference's forces (with the path's own bound and the
//! reference's U: the bound's honesty against an independent reference).

use std::fmt::Write as _;

use super::cache::LengthLaw;
use super::context::Context;
use super::plan::fig9_request;
use crate::law::certify;
use crate::study::SceneKind;

/// One force of a path against the reference.
pub struct AgainstReference {
    /// Force, N.
    pub force_n: f64,
    /// (δ − δ_ref)/δ_ref of the finest level.
    pub error: f64,
    /// The path's bound over δ.
    pub bound: f64,
    /// The reference's U over δ_ref.
    pub reference_u: f64,
}

impl AgainstReference {
    /// |δ − δ_ref| within the path's bound plus the reference's U.
    pub fn inside(&self) -> bool {
        self.error.abs() <= self.bound + self.reference_u
    }
}

/// The forces of `path` that the speed reference of pair-quarter has.
pub fn against_reference(ctx: &Context, path: &LengthLaw) -> Vec<AgainstReference> {
    let reference = ctx.refs.speed(SceneKind::PairQuarter);
    let fine = path.certified.finest();
    path.forces_n
        .iter()
        .enumerate()
        .filter_map(|(i, &f)| {
            let e = reference.at(f)?;
            let d = fine.deflection_m[i];
            let b = path.certified.bound_m.get(i).copied().flatten()?;
            Some(AgainstReference {
                force_n: f,
                error: (d - e.value) / e.value,
                bound: b / d,
                reference_u: e.error / e.value,
            })
        })
        .collect()
}

/// The §2 paragraph and table of the certified paths.
pub fn render(ctx: &Context) -> anyhow::Result<String> {
    let mut md = String::new();
    if ctx.solved.fig9_paths.is_empty() {
        return Ok(md);
    }
    writeln!(md, "\nThe certified path of `latchfem fig9 --tolerance T` (the paper's design at the 8 Fig. 9 forces on the mesh family of `law::design`: every cross-section size scaled by s, about 3/s axial layers and one more on every level; each force bounded by its own last three levels, `law::certify::level_bound`; one factorisation and the 8 loads per level). Levels' time: reading, assembly, analysis, factorisation and the loads of every level, without gmsh. Against the reference: the finest level's (δ − δ_ref)/δ_ref at the reference's forces, which must lie within the path's own bound plus the reference's U (a gating check).\n")?;
    writeln!(md, "| T | levels s (layers) | free DOFs | nnz(L) at the finest | elements per half-width at worst | levels' time (s) | worst bound | against the reference (error, bound + U) | stop |")?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|")?;
    for p in &ctx.solved.fig9_paths {
        let req = fig9_request(ctx.plan, p.tolerance, std::path::Path::new("."));
        let levels: Vec<String> = p
            .certified
            .levels
            .iter()
            .map(|l| {
                let layers = certify::level_mesh(&req, l.scale)
                    .map(|m| m.layers().to_string())
                    .unwrap_or_else(|_| "?".into());
                format!("{:.2} ({layers})", l.scale)
            })
            .collect();
        let fine = p.certified.finest();
        let first = &p.certified.levels[0];
        let edge = fine.worst_edge_elements();
        let time = p.certified.levels_s();
        let against: Vec<String> = against_reference(ctx, p)
            .iter()
            .map(|a| {
                format!(
                    "{} mN {:+.1e} ({:.1e}{})",
                    a.force_n * 1e3,
                    a.error,
                    a.bound + a.reference_u,
                    if a.inside() { "" } else { ", outside" }
                )
            })
            .collect();
        writeln!(
            md,
            "| {:.0e} | {} | {}-{} | {:.1}M | {:.1} | {:.1} | {} | {} | {} |",
            p.tolerance,
            levels.join(", "),
            first.free_dofs,
            fine.free_dofs,
            fine.factor_nnz as f64 / 1e6,
            edge,
            time,
            p.certified
                .worst_relative()
                .map_or("none".to_string(), |w| format!("{w:.2e}")),
            against.join("; "),
            p.certified.stop.describe()
        )?;
    }
    Ok(md)
}
