//! What a scene run reports: the types of `result.json`, the deflection
//! measures and the VTU output.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::build::load_direction;
use super::schema::LoadedScene;

/// The contact block of `result.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ContactResult {
    /// Enforcement used.
    pub enforcement: String,
    /// Active-set (and augmentation) iterations.
    pub iterations: usize,
    /// Active constraint points (slave corner nodes).
    pub active_points: usize,
    /// Constraint points in all.
    pub candidate_points: usize,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// |(contact resultant + applied load)·ê| / |applied load| on the slave
    /// bodies, ê the direction of their applied load; when the slave
    /// bodies carry no load (e.g. the slave surface is on the fixed body),
    /// the same balance on the other bodies, which feel the opposite
    /// contact resultant (meaningful for two-body scenes: a third, supported
    /// body among the others would add its reactions); NaN when neither
    /// side is loaded (nothing to
    /// balance against).
    pub force_balance_rel: Option<f64>,
    /// Contact resultant on the slave side, N (model, not scaled by the symmetry factor).
    #[serde(rename = "contact_force_N")]
    pub contact_force_n: [f64; 3],
    /// Contact half-width at the slice of `output.half_width`, m (absent
    /// when not asked for, null when no row of the slice is active).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub half_width_m: Option<f64>,
    /// Largest nodal contact pressure, Pa.
    #[serde(rename = "max_pressure_Pa")]
    pub max_pressure_pa: f64,
    /// Linear solves of the full system done for this load (the load
    /// vector, recoveries, and columns of rows outside the candidates).
    pub solves: usize,
    /// Rows condensed once, from the factor (the candidates).
    #[serde(default)]
    pub candidate_rows: usize,
    /// DOFs of the factor's trailing block (0 with the default
    /// forward-solve condensation, which orders nothing last).
    #[serde(default)]
    pub trailing_dofs: usize,
    /// Rows outside the candidates whose columns were solved in full.
    #[serde(default)]
    pub full_solve_columns: usize,
    /// The active-set iterations of this load.
    #[serde(default)]
    pub log: Vec<IterationLine>,
}

/// One active-set iteration in `result.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IterationLine {
    /// Iteration, from 1.
    pub iteration: usize,
    /// Active rows.
    pub active: usize,
    /// Rows entering the next iterate.
    pub entering: usize,
    /// Rows leaving it.
    pub leaving: usize,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// Relative residual of the condensed solve.
    pub condensed_residual: f64,
    /// Rows added from outside the candidates before this iteration.
    pub added_rows: usize,
}

impl From<&fem::contact::IterationRecord> for IterationLine {
    fn from(r: &fem::contact::IterationRecord) -> Self {
        IterationLine {
            iteration: r.iteration,
            active: r.active,
            entering: r.entering,
            leaving: r.leaving,
            max_penetration_m: r.max_penetration_m,
            condensed_residual: r.condensed_residual,
            added_rows: r.added_rows,
        }
    }
}

/// Contents of `result.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunResult {
    /// Total DOFs (3 per node).
    pub dofs: usize,
    /// Free (unconstrained) DOFs solved for.
    pub free_dofs: usize,
    /// Cell kind ("TET4" or "TET10").
    pub element: String,
    /// Number of cells.
    pub cells: usize,
    /// The model is 1/symmetry_factor of the physical system.
    pub symmetry_factor: f64,
    /// Area-mean displacement per output group, m.
    pub mean_displacement: BTreeMap<String, [f64; 3]>,
    /// Deflection per `output.deflection`, m.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub deflection_m: Option<f64>,
    /// Deflection at the centre of the loaded face, m.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub deflection_centre_m: Option<f64>,
    /// Total reaction per fixed group, N.
    pub reaction: BTreeMap<String, [f64; 3]>,
    /// Reaction at every point support, N (should vanish for a statically
    /// determinate support of a balanced body).
    pub support_reaction: Vec<[f64; 3]>,
    /// Relative residual of the linear solve.
    pub residual: f64,
    /// Nonzeros of the Cholesky factor.
    pub factor_nnz: usize,
    /// Precision of the factor that solved it: "f64", or "f32" (its
    /// solves refined in f64 to the f64 residual floor; elasticity only).
    #[serde(default = "default_precision")]
    pub factor_precision: String,
    /// Phase timings, s.
    pub timings_s: BTreeMap<String, f64>,
    /// Contact results, for contact scenes.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub contact: Option<ContactResult>,
}

fn default_precision() -> String {
    "f64".into()
}

/// The deflection of `output.deflection` for displacement `u` (m).
pub fn deflection(ls: &LoadedScene, u: &[f64]) -> Result<Option<f64>, fem::FemError> {
    let (Some(d), Some(e)) = (&ls.scene.output.deflection, load_direction(ls)) else {
        return Ok(None);
    };
    let a = fem::surface::mean_displacement(&ls.mesh, &d.group, u)?;
    let b = match &d.reference {
        Some(r) => fem::surface::mean_displacement(&ls.mesh, r, u)?,
        None => [0.0; 3],
    };
    let m = d.multiplier.unwrap_or(1.0);
    Ok(Some(m * (0..3).map(|k| (a[k] - b[k]) * e[k]).sum::<f64>()))
}

/// The deflection at the centre of the loaded face: multiplier ·
/// (u(node nearest `centre`) − ū(reference)) · ê, m. None without `centre`.
pub fn centre_deflection(ls: &LoadedScene, u: &[f64]) -> Result<Option<f64>, fem::FemError> {
    let (Some(d), Some(e)) = (&ls.scene.output.deflection, load_direction(ls)) else {
        return Ok(None);
    };
    let Some(c) = d.centre else {
        return Ok(None);
    };
    let nodes = ls.mesh.surface_nodes(&d.group)?;
    let d2 = |n: usize| {
        (0..3)
            .map(|k| (ls.mesh.nodes[n][k] - c[k]).powi(2))
            .sum::<f64>()
    };
    let n = *nodes
        .iter()
        .min_by(|&&a, &&b| d2(a).total_cmp(&d2(b)))
        .expect("groups are non-empty");
    let b = match &d.reference {
        Some(r) => fem::surface::mean_displacement(&ls.mesh, r, u)?,
        None => [0.0; 3],
    };
    let m = d.multiplier.unwrap_or(1.0);
    Ok(Some(
        m * (0..3).map(|k| (u[3 * n + k] - b[k]) * e[k]).sum::<f64>(),
    ))
}

/// Writes `DIR/result.vtu` with displacement (m), Cauchy stress (Pa, Voigt
/// xx yy zz yz xz xy, nodal averages) and von Mises stress (Pa).
pub fn write_vtu(ls: &LoadedScene, u: &[f64], path: &Path) -> Result<(), fem::FemError> {
    let stress = fem::post::nodal_stress(&ls.mesh, &ls.material, u);
    let vm = fem::post::von_mises_all(&stress);
    let flat: Vec<f64> = stress.iter().flatten().copied().collect();
    fem::io::vtu::write(
        path,
        &ls.mesh,
        &[
            fem::io::vtu::PointField {
                name: "displacement_m",
                components: 3,
                values: u,
            },
            fem::io::vtu::PointField {
                name: "stress_Pa",
                components: 6,
                values: &flat,
            },
            fem::io::vtu::PointField {
                name: "von_mises_Pa",
                components: 1,
                values: &vm,
            },
        ],
    )
}
