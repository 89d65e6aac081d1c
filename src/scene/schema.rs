//! The scene file's schema: its TOML types (unknown keys are errors) and
//! the scene errors, each naming the file and the key.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use fem::linsolve::Ordering;
use fem::{Material, Mesh};

/// Errors in a scene file, each naming the file and the key.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Read {
        /// Scene path.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key, wrong type, or missing key.
    #[error("{path}: {message}")]
    Parse {
        /// Scene path.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A value outside its valid range.
    #[error("{path}: {key} = {value} is invalid; expected {expected}")]
    Invalid {
        /// Scene path.
        path: PathBuf,
        /// Key, e.g. `material.E` or `fix[0].components`.
        key: String,
        /// Given value.
        value: String,
        /// What is valid.
        expected: String,
    },
    /// The mesh file named by `mesh` does not exist.
    #[error("{path}: mesh = \"{mesh}\" not found (looked for {resolved})")]
    MeshNotFound {
        /// Scene path.
        path: PathBuf,
        /// As written.
        mesh: String,
        /// Resolved path.
        resolved: String,
    },
    /// A group named in the scene is not in the mesh.
    #[error("{path}: {key} = \"{group}\" is not a physical surface of the mesh {mesh} (its surfaces: {})", available.join(", "))]
    MissingGroup {
        /// Scene path.
        path: PathBuf,
        /// Key.
        key: String,
        /// Group name.
        group: String,
        /// Mesh file.
        mesh: String,
        /// Surface groups that exist.
        available: Vec<String>,
    },
    /// The mesh could not be read or is invalid.
    #[error("{path}: mesh {mesh}: {source}")]
    Mesh {
        /// Scene path.
        path: PathBuf,
        /// Mesh file.
        mesh: String,
        /// Cause.
        source: fem::FemError,
    },
}

/// Material block: isotropic (`E`, `nu`) or a cubic crystal (`kind =
/// "cubic"` with `preset = "silicon"` or `c11`, `c12`, `c44`, and the
/// crystal directions of the mesh axes `crystal_x`, `crystal_y`; z = x × y).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// "isotropic" (default) or "cubic".
    #[serde(default)]
    pub kind: Option<String>,
    /// Young's modulus, Pa (isotropic).
    #[serde(rename = "E", default)]
    pub e: Option<f64>,
    /// Poisson's ratio (isotropic).
    #[serde(default)]
    pub nu: Option<f64>,
    /// A named cubic crystal: "silicon" (c11 = 165.7, c12 = 63.9,
    /// c44 = 79.6 GPa; Hopcroft, Nix and Kenny, J. Microelectromech. Syst.
    /// 19 (2010) 229).
    #[serde(default)]
    pub preset: Option<String>,
    /// Cubic elastic constant c11, Pa.
    #[serde(default)]
    pub c11: Option<f64>,
    /// Cubic elastic constant c12, Pa.
    #[serde(default)]
    pub c12: Option<f64>,
    /// Cubic elastic constant c44, Pa.
    #[serde(default)]
    pub c44: Option<f64>,
    /// Crystal direction (integer Miller indices) of the mesh x axis.
    #[serde(default)]
    pub crystal_x: Option<[f64; 3]>,
    /// Crystal direction (integer Miller indices) of the mesh y axis.
    #[serde(default)]
    pub crystal_y: Option<[f64; 3]>,
}

impl MaterialSpec {
    /// An isotropic material block.
    pub fn isotropic(e: f64, nu: f64) -> Self {
        MaterialSpec {
            e: Some(e),
            nu: Some(nu),
            ..Default::default()
        }
    }
}

/// What the analytical laws and the penalty need of a scene's material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticSummary {
    /// Young's modulus along the contact normal (mesh y), Pa: E for an
    /// isotropic material; scales the penalty (ε = factor·E/h).
    pub normal_modulus_pa: f64,
    /// The isotropic stand-in of the line contact for Eq. (3), Hertz and
    /// Johnson: (E, ν) for an isotropic material; for a crystal, E' (its
    /// plane-strain contact modulus for normal y and cylinder axis z, from
    /// the Barnett-Lothe tensor, `crate::contact_law::anisotropic`) with ν = 0.
    pub contact: crate::contact_law::Elastic,
    /// True for a crystal.
    pub anisotropic: bool,
}

/// A Dirichlet condition on a surface group.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FixSpec {
    /// Physical surface name.
    pub group: String,
    /// Components fixed: any of "x", "y", "z".
    pub components: Vec<String>,
    /// Prescribed displacement per component (m); default zero.
    #[serde(default)]
    pub value: Option<[f64; 3]>,
}

/// A load on a surface group: a total force (uniform traction) or a pressure.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Physical surface name.
    pub group: String,
    /// Total force, N, spread as a uniform traction over the group's area.
    #[serde(default)]
    pub force: Option<[f64; 3]>,
    /// Normal pressure, Pa (positive into the body).
    #[serde(default)]
    pub pressure: Option<f64>,
}

/// Outputs.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Surface groups whose area-mean displacement is reported.
    #[serde(default)]
    pub mean_displacement: Vec<String>,
    /// Where to measure the contact half-width.
    #[serde(default)]
    pub half_width: Option<HalfWidthSpec>,
    /// How to measure the deflection.
    #[serde(default)]
    pub deflection: Option<DeflectionSpec>,
}

/// Deflection = multiplier · (ū(group) − ū(reference)) · ê, with ū the
/// area-mean displacement and ê the unit direction of the total applied load.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DeflectionSpec {
    /// The loaded surface.
    pub group: String,
    /// The reference surface (e.g. the fixed face); none for a rigid plane.
    #[serde(default)]
    pub reference: Option<String>,
    /// Factor (2 for one body against the symmetry plane of a symmetric pair).
    #[serde(default)]
    pub multiplier: Option<f64>,
    /// The centre of the loaded face (m): the deflection is also reported
    /// at the node of `group` nearest to it.
    #[serde(default)]
    pub centre: Option<[f64; 3]>,
}

/// Geometry of the contacting cylinders, for the analytical laws.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// Cylinder radius, m.
    pub radius: f64,
    /// Full axial length of the contact line, m (the physical length, not the model's).
    pub length: f64,
}

/// The contact line for the half-width: the line runs along axis `along`
/// at coordinate `line` of axis `across`; the width is measured across it
/// in the slice at `along` = `at`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HalfWidthSpec {
    /// Axis along the contact line: "x", "y" or "z".
    pub along: String,
    /// Axis across it, in the contact plane.
    pub across: String,
    /// Coordinate of the line on the `across` axis, m.
    pub line: f64,
    /// Coordinate of the slice on the `along` axis, m.
    pub at: f64,
}

/// A rigid plane.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// A point on the plane, m.
    pub point: [f64; 3],
    /// Normal pointing towards the body.
    pub normal: [f64; 3],
}

/// A frictionless contact pair.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Slave physical surface.
    pub slave: String,
    /// Master physical surface (or `rigid_plane`).
    #[serde(default)]
    pub master: Option<String>,
    /// A rigid plane as master.
    #[serde(default)]
    pub rigid_plane: Option<PlaneSpec>,
    /// "penalty" (default), "augmented" or "exact".
    #[serde(default)]
    pub enforcement: Option<String>,
    /// Penalty factor times E/h (default 1.0).
    #[serde(default)]
    pub penalty_factor: Option<f64>,
    /// Augmented Lagrangian penetration tolerance, fraction of the element depth (default 0.1).
    #[serde(default)]
    pub penetration_tolerance: Option<f64>,
    /// Iteration cap (default 200).
    #[serde(default)]
    pub max_iterations: Option<usize>,
    /// Rows whose initial gap is within this distance (m) of the smallest
    /// are prepared for by the factorisation (default: twice Eq. (3)'s
    /// approach at the scene's force with `[geometry]`, else every row).
    #[serde(default)]
    pub candidate_gap: Option<f64>,
    /// How the condensed system on the candidate rows is formed:
    /// "forward-solve" (default: a pruned forward solve on the plain
    /// ordering) or "trailing-block" (the candidates' DOFs ordered last).
    #[serde(default)]
    pub condensation: Option<String>,
}

/// A point support: fixes components of the node of `group` nearest `near`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Surface group whose nodes are searched.
    pub group: String,
    /// Point, m.
    pub near: [f64; 3],
    /// Components fixed.
    pub components: Vec<String>,
}

/// Solver options.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// "metis" (default) or "amd".
    #[serde(default)]
    pub ordering: Option<String>,
}

/// A scene file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Mesh file (gmsh .msh), relative to the scene file.
    pub mesh: String,
    /// Material.
    pub material: MaterialSpec,
    /// Dirichlet conditions.
    #[serde(default)]
    pub fix: Vec<FixSpec>,
    /// Loads.
    #[serde(default)]
    pub load: Vec<LoadSpec>,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverSpec,
    /// The model represents 1/symmetry_factor of the physical system
    /// (4 for a quarter model); default 1.
    #[serde(default)]
    pub symmetry_factor: Option<f64>,
    /// Contact pairs.
    #[serde(default)]
    pub contact: Vec<ContactSpec>,
    /// Point supports.
    #[serde(default)]
    pub support: Vec<SupportSpec>,
    /// Cylinder geometry for the analytical comparison.
    #[serde(default)]
    pub geometry: Option<GeometrySpec>,
}

/// A parsed, validated scene with its mesh.
#[derive(Debug)]
pub struct LoadedScene {
    /// Scene file path.
    pub path: PathBuf,
    /// The scene.
    pub scene: Scene,
    /// The mesh.
    pub mesh: Mesh,
    /// Mesh file path.
    pub mesh_path: PathBuf,
    /// Material.
    pub material: Material,
    /// The material as the analytical laws and the penalty see it.
    pub elastic: ElasticSummary,
    /// Fill-reducing ordering.
    pub ordering: Ordering,
}

/// Parses scene text (no file access); `path` is used in messages.
pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
    toml::from_str(text).map_err(|e| SceneError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Axis index of "x", "y", "z".
pub fn axis(name: &str) -> Option<usize> {
    match name {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    }
}
