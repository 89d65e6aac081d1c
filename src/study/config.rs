//! One configuration of the verification studies (a scene, an element
//! order, a mesh family member, a cylinder length) and the record of its
//! solve: the wall time of every phase, the DOFs, the peak memory and the
//! answers at every force.

use serde::{Deserialize, Serialize};

use super::mesh_spec::{
    MeshSpec, DEFAULT_LENGTH_M, GRADED_HC_M, GRADED_SLOPE, PLATEAU_RADIUS_M, SMALL_PLATEAU_RADIUS_M,
};
use super::scenes::SceneKind;

/// One configuration.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Config {
    /// Scene.
    pub scene: SceneKind,
    /// 1 (TET4) or 2 (TET10).
    pub order: u8,
    /// Mesh.
    pub mesh: MeshSpec,
    /// Full axial length of the cylinders, m.
    pub length_m: f64,
}

impl Config {
    /// "TET4" or "TET10".
    pub fn element(&self) -> &'static str {
        if self.order == 1 {
            "TET4"
        } else {
            "TET10"
        }
    }

    /// A label for tables.
    pub fn label(&self) -> String {
        let len = if (self.length_m - DEFAULT_LENGTH_M).abs() > 1e-12 {
            format!(" a={:.0}um", self.length_m * 1e6)
        } else {
            String::new()
        };
        format!(
            "{} {} {}{}",
            self.scene.name(),
            self.element(),
            self.mesh.label(),
            len
        )
    }

    /// `halfcyl.geo` parameters (NAME VALUE pairs).
    pub fn mesh_params(&self) -> Vec<(String, String)> {
        let a = self.length_m;
        let mut p: Vec<(&str, f64)> = vec![("a", a), ("wc", 6e-6)];
        // The plateau size law (h_f = 5 µm, 18 layers at the default length).
        let plateau = |hc: f64, g: f64, dc: f64| {
            let nz = (18.0 * (a / DEFAULT_LENGTH_M).sqrt()).round().max(2.0);
            [
                ("hc", hc),
                ("g", g),
                ("hf", 5e-6),
                ("nz", nz),
                ("zratio", 8.0),
                ("dc", dc),
            ]
        };
        match self.mesh {
            MeshSpec::Graded { s } => {
                // More layers for longer cylinders, so that the layer
                // thickness at mid-length grows like sqrt(a), not like a.
                let nz = (18.0 / s * (a / DEFAULT_LENGTH_M).sqrt()).round().max(2.0);
                p.extend([
                    ("hc", GRADED_HC_M * s),
                    ("g", GRADED_SLOPE * s),
                    ("hf", 5e-6 * s),
                    ("nz", nz),
                    ("zratio", 8.0),
                ]);
            }
            MeshSpec::Isotropic { hc } => {
                p.extend([("mode", 1.0), ("hc", hc), ("g", 0.25), ("hf", 5e-6)]);
            }
            MeshSpec::Plateau { hc, g, dc } => p.extend(plateau(hc, g, dc)),
            MeshSpec::Tiered { hci, hc, g } => {
                p.extend(plateau(hc, g, PLATEAU_RADIUS_M));
                p.extend([("hci", hci), ("dci", SMALL_PLATEAU_RADIUS_M)]);
            }
            MeshSpec::Uniform { hu } => p.extend([("mode", 2.0), ("hu", hu)]),
        }
        p.into_iter()
            .map(|(k, v)| (k.to_string(), format!("{v:e}")))
            .collect()
    }

    /// File name of the mesh in the mesh cache.
    pub fn mesh_file(&self) -> String {
        let p: Vec<String> = self
            .mesh_params()
            .iter()
            .map(|(k, v)| format!("{k}{v}"))
            .collect();
        format!(
            "{}_tet{}_{}.msh",
            self.scene.name().replace('-', "_"),
            if self.order == 1 { 4 } else { 10 },
            p.join("_").replace(['+', '.'], "")
        )
    }
}

/// The deflections of one extra enforcement on the same model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EnforcementRun {
    /// "penalty 1", "augmented 1/0.1", ...
    pub name: String,
    /// Deflection per force, m.
    pub deflection_m: Vec<f64>,
    /// Largest penetration per force, m.
    pub max_penetration_m: Vec<f64>,
    /// Iterations per force.
    pub iterations: Vec<usize>,
    /// Wall time of the loads, s.
    pub time_s: f64,
}

/// A solved configuration.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    /// The configuration.
    pub config: Config,
    /// Label.
    pub label: String,
    /// Nodes.
    pub nodes: usize,
    /// Cells.
    pub cells: usize,
    /// Free DOFs.
    pub free_dofs: usize,
    /// nnz of the Cholesky factor.
    pub factor_nnz: usize,
    /// Factorisation operation count.
    pub factor_flops: f64,
    /// Meshing (gmsh), s.
    pub meshing_s: f64,
    /// Reading the mesh and scene, s.
    pub read_s: f64,
    /// Checks, pattern, stiffness, contact rows, s.
    pub assembly_s: f64,
    /// Ordering and symbolic analysis, s.
    pub analysis_s: f64,
    /// Numeric factorisation, s.
    pub factorisation_s: f64,
    /// Contact iterations and solves of all the forces, s.
    pub contact_s: f64,
    /// Linear solves done by the contact iterations (columns + recoveries).
    pub solves: usize,
    /// Peak resident memory while building and solving this configuration,
    /// bytes; None where it could not be measured (no /proc).
    #[serde(default)]
    pub peak_rss_bytes: Option<u64>,
    /// Forces, N (total, physical).
    pub forces_n: Vec<f64>,
    /// Deflection per force, m (exact enforcement).
    pub deflection_m: Vec<f64>,
    /// Centre deflection per force, m.
    pub deflection_centre_m: Vec<f64>,
    /// Half-width per force, m (NaN where the scene found none: written
    /// as null, read back as NaN).
    #[serde(deserialize_with = "nan_for_null")]
    pub half_width_m: Vec<f64>,
    /// Active-set iterations per force.
    pub iterations: Vec<usize>,
    /// Active points per force.
    pub active_points: Vec<usize>,
    /// Force balance per force.
    pub force_balance_rel: Vec<f64>,
    /// Equilibrium residual per force.
    pub residual: Vec<f64>,
    /// Largest penetration per force, m.
    pub max_penetration_m: Vec<f64>,
    /// Other enforcements on the same factorised model.
    pub extra: Vec<EnforcementRun>,
    /// Commit of the code that solved it (`latchfem verify` sets it;
    /// records stored before it was kept carry their run's commit).
    #[serde(default)]
    pub commit: Option<String>,
    /// Solver fingerprint of the binary that solved it
    /// ([`crate::sysinfo::SOLVER_FINGERPRINT`]); None for records stored
    /// before it was kept.
    #[serde(default)]
    pub solver_fingerprint: Option<String>,
}

impl Record {
    /// Wall time of the whole configuration, s.
    pub fn total_s(&self) -> f64 {
        self.meshing_s
            + self.read_s
            + self.assembly_s
            + self.analysis_s
            + self.factorisation_s
            + self.contact_s
    }
}

/// A list of numbers in which null (how serde_json writes NaN) stands for
/// a value that was not found: read back as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Vec::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}
