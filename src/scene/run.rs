//! Running a scene: an elasticity solve, or one load of its contact model,
//! and the outputs of `result.json`.

use std::collections::BTreeMap;

use super::build::{constraints, load_vector};
use super::contact_model::contact_model;
use super::outputs::{centre_deflection, deflection, ContactResult, RunResult};
use super::schema::{axis, LoadedScene};

/// What one solve of a scene produced, before it is reduced to the
/// outputs of `result.json`.
struct Solved {
    /// Displacement of every DOF, m.
    u: Vec<f64>,
    /// K u − f on every DOF, N.
    reaction: Vec<f64>,
    free_dofs: usize,
    residual: f64,
    factor_nnz: usize,
    /// "f64" or "f32".
    factor_precision: &'static str,
    /// Phase timings, s.
    timings: BTreeMap<String, f64>,
    contact: Option<ContactResult>,
}

fn timings(assembly: f64, analysis: f64, factorisation: f64, solve: f64) -> BTreeMap<String, f64> {
    BTreeMap::from([
        ("assembly".to_string(), assembly),
        ("analysis".to_string(), analysis),
        ("factorisation".to_string(), factorisation),
        ("solve".to_string(), solve),
    ])
}

fn solve(ls: &LoadedScene, cons: &fem::bc::Constraints) -> Result<Solved, fem::FemError> {
    if ls.scene.contact.is_empty() {
        let force = load_vector(ls, 1.0)?;
        let sol = fem::problem::solve_static(&ls.mesh, &ls.material, cons, &force, ls.ordering)?;
        let t = sol.timings;
        Ok(Solved {
            u: sol.u,
            reaction: sol.reaction,
            free_dofs: sol.free_dofs,
            residual: sol.residual,
            factor_nnz: sol.stats.nnz_l,
            factor_precision: match sol.precision {
                fem::system::Precision::Double => "f64",
                fem::system::Precision::Mixed => "f32",
            },
            timings: timings(t.assembly, t.analysis, t.factorisation, t.solve),
            contact: None,
        })
    } else {
        let mut model = contact_model(ls)?;
        let r = model.solve(ls, 1.0)?;
        let reaction = model.solver.reaction(&r.u, &load_vector(ls, 1.0)?);
        let t = model.timings;
        let mut phases = timings(t.assembly, t.analysis, t.factorisation, r.time_s);
        // The condensed system S = G K̂⁻¹ Gᵀ on the candidate rows.
        phases.insert("condensed".to_string(), t.condensed);
        Ok(Solved {
            u: r.u,
            reaction,
            free_dofs: model.solver.n_free(),
            residual: r.report.residual,
            factor_nnz: model.solver.stats().nnz_l,
            factor_precision: "f64",
            timings: phases,
            contact: Some(r.summary),
        })
    }
}

/// Runs a loaded scene; returns the result and the displacement (m).
pub fn run(ls: &LoadedScene) -> Result<(RunResult, Vec<f64>), fem::FemError> {
    let mesh = &ls.mesh;
    let (cons, support_nodes) = constraints(ls)?;
    let s = solve(ls, &cons)?;
    let mut mean = BTreeMap::new();
    for g in &ls.scene.output.mean_displacement {
        mean.insert(g.clone(), fem::surface::mean_displacement(mesh, g, &s.u)?);
    }
    // Reactions: only on the constrained components (on free components
    // K u - f is the contact force, not a support reaction).
    let fixed_only: Vec<f64> = s
        .reaction
        .iter()
        .enumerate()
        .map(|(d, r)| if cons.is_fixed(d) { *r } else { 0.0 })
        .collect();
    // Per fixed group: the components that group fixes, summed over its
    // nodes (a node on two groups gives each the components it fixes; a
    // component fixed by both counts in both).
    let mut reaction = BTreeMap::new();
    for f in &ls.scene.fix {
        let sum = fem::surface::nodal_sum(mesh, &f.group, &fixed_only)?;
        let masked: [f64; 3] = std::array::from_fn(|k| {
            if f.components.iter().any(|c| axis(c) == Some(k)) {
                sum[k]
            } else {
                0.0
            }
        });
        reaction.insert(f.group.clone(), masked);
    }
    let support_reaction = support_nodes
        .iter()
        .map(|&n| std::array::from_fn(|k| fixed_only[3 * n + k]))
        .collect();
    let res = RunResult {
        dofs: 3 * mesh.n_nodes(),
        free_dofs: s.free_dofs,
        element: mesh.cell_kind.name().to_string(),
        cells: mesh.n_cells(),
        symmetry_factor: ls.scene.symmetry_factor.unwrap_or(1.0),
        mean_displacement: mean,
        deflection_m: deflection(ls, &s.u)?,
        deflection_centre_m: centre_deflection(ls, &s.u)?,
        reaction,
        support_reaction,
        residual: s.residual,
        factor_nnz: s.factor_nnz,
        factor_precision: s.factor_precision.into(),
        timings_s: s.timings,
        contact: s.contact,
    };
    Ok((res, s.u))
}
