//! Scene files (`latchfem run SCENE.toml`): a mesh, a material, Dirichlet
//! groups, loads and outputs, in TOML. Paths are relative to the scene file.
//!
//! ```toml
//! mesh = "cantilever_tet10.msh"
//! [material]
//! E = 169e9          # Young's modulus, Pa
//! nu = 0.22          # Poisson's ratio
//! [[fix]]
//! group = "clamp"
//! components = ["x", "y", "z"]
//! value = [0.0, 0.0, 0.0]        # optional prescribed displacement, m
//! [[load]]
//! group = "tip"
//! force = [0.0, -1e-3, 0.0]      # total force, N, as a uniform traction
//! # pressure = 1e6               # or a normal pressure, Pa (into the body)
//! [output]
//! mean_displacement = ["tip"]
//! [solver]
//! ordering = "metis"             # or "amd"
//! ```
//!
//! Contact scenes add (see `scenes/pair_quarter.toml`):
//!
//! ```toml
//! symmetry_factor = 4.0          # the model is 1/4 of the physical system
//! [[contact]]
//! slave = "contact_b"            # physical surfaces
//! master = "contact_a"           # or rigid_plane = { point = [0, 0, 0], normal = [0, 1, 0] }
//! enforcement = "exact"          # "penalty" | "augmented" | "exact"
//! penalty_factor = 1.0           # x E / h (penalty and augmented)
//! penetration_tolerance = 0.1    # augmented: fraction of the element depth (FTOLN)
//! max_iterations = 200
//! [[support]]                    # fix components of the node nearest a point
//! group = "load_b"               # among the nodes of this surface
//! near = [0.0, 40e-6, 0.0]       # m
//! components = ["x", "z"]
//! [output]
//! mean_displacement = ["load_b"]
//! half_width = { along = "z", across = "x", line = 0.0, at = 0.0 }
//! ```
//!
//! Unknown keys are rejected (with the line and the keys that are allowed).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use fem::linsolve::Ordering;
use fem::{GroupDim, Material, Mesh};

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

/// Material block.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus, Pa.
    #[serde(rename = "E")]
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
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

impl Scene {
    /// Checks values that need no mesh; returns the material and ordering.
    pub fn validate(&self, path: &Path) -> Result<(Material, Ordering), SceneError> {
        let inv = |key: &str, value: String, expected: &str| SceneError::Invalid {
            path: path.to_path_buf(),
            key: key.into(),
            value,
            expected: expected.into(),
        };
        let m = &self.material;
        if !(m.e.is_finite() && m.e > 0.0) {
            return Err(inv(
                "material.E",
                m.e.to_string(),
                "a Young's modulus > 0 Pa",
            ));
        }
        if !(m.nu.is_finite() && m.nu > -1.0 && m.nu < 0.5) {
            return Err(inv(
                "material.nu",
                m.nu.to_string(),
                "a Poisson's ratio in (-1, 0.5)",
            ));
        }
        let material = Material::isotropic(m.e, m.nu)
            .map_err(|e| inv("material", format!("{:?}", m), &e.to_string()))?;
        for (i, f) in self.fix.iter().enumerate() {
            if f.components.is_empty() {
                return Err(inv(
                    &format!("fix[{i}].components"),
                    "[]".into(),
                    "a non-empty list of \"x\", \"y\", \"z\"",
                ));
            }
            for c in &f.components {
                if !matches!(c.as_str(), "x" | "y" | "z") {
                    return Err(inv(
                        &format!("fix[{i}].components"),
                        format!("\"{c}\""),
                        "\"x\", \"y\" or \"z\"",
                    ));
                }
            }
            if let Some(v) = f.value {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(inv(
                        &format!("fix[{i}].value"),
                        format!("{v:?}"),
                        "finite displacements in m",
                    ));
                }
            }
        }
        for (i, l) in self.load.iter().enumerate() {
            match (l.force, l.pressure) {
                (Some(f), None) if f.iter().all(|x| x.is_finite()) => {}
                (None, Some(p)) if p.is_finite() => {}
                (Some(_), Some(_)) => {
                    return Err(inv(
                        &format!("load[{i}]"),
                        "both force and pressure".into(),
                        "exactly one of force (N) or pressure (Pa)",
                    ))
                }
                (None, None) => {
                    return Err(inv(
                        &format!("load[{i}]"),
                        "neither force nor pressure".into(),
                        "exactly one of force (N) or pressure (Pa)",
                    ))
                }
                (f, p) => {
                    return Err(inv(
                        &format!("load[{i}]"),
                        format!("force {f:?}, pressure {p:?}"),
                        "finite values",
                    ))
                }
            }
        }
        if let Some(sf) = self.symmetry_factor {
            if !(sf.is_finite() && sf >= 1.0) {
                return Err(inv(
                    "symmetry_factor",
                    sf.to_string(),
                    "a factor >= 1 (4 for a quarter model)",
                ));
            }
        }
        for (i, c) in self.contact.iter().enumerate() {
            let k = |f: &str| format!("contact[{i}].{f}");
            match (&c.master, &c.rigid_plane) {
                (Some(_), None) => {}
                (None, Some(p)) => {
                    let n = p.normal;
                    if !(n.iter().all(|x| x.is_finite()) && n.iter().any(|x| *x != 0.0))
                        || p.point.iter().any(|x| !x.is_finite())
                    {
                        return Err(inv(
                            &k("rigid_plane"),
                            format!("{p:?}"),
                            "a finite point and a non-zero normal",
                        ));
                    }
                }
                _ => {
                    return Err(inv(
                        &format!("contact[{i}]"),
                        "master and rigid_plane".into(),
                        "exactly one of master (a surface) or rigid_plane",
                    ))
                }
            }
            enforcement_of(c).map_err(|(key, v, e)| inv(&k(key), v, e))?;
            if i > 0 && enforcement_of(c).ok() != enforcement_of(&self.contact[0]).ok() {
                return Err(inv(
                    &k("enforcement"),
                    format!("{:?}", c.enforcement),
                    "the same enforcement and penalty for every contact pair",
                ));
            }
            if c.max_iterations == Some(0) {
                return Err(inv(&k("max_iterations"), "0".into(), "at least 1"));
            }
        }
        for (i, sp) in self.support.iter().enumerate() {
            if sp.components.is_empty()
                || sp
                    .components
                    .iter()
                    .any(|c| !matches!(c.as_str(), "x" | "y" | "z"))
            {
                return Err(inv(
                    &format!("support[{i}].components"),
                    format!("{:?}", sp.components),
                    "a non-empty list of \"x\", \"y\", \"z\"",
                ));
            }
        }
        if let Some(g) = &self.geometry {
            if !(g.radius.is_finite() && g.radius > 0.0) {
                return Err(inv(
                    "geometry.radius",
                    g.radius.to_string(),
                    "a radius > 0 m",
                ));
            }
            if !(g.length.is_finite() && g.length > 0.0) {
                return Err(inv(
                    "geometry.length",
                    g.length.to_string(),
                    "a contact length > 0 m",
                ));
            }
        }
        if let Some(d) = &self.output.deflection {
            if let Some(m) = d.multiplier {
                if !(m.is_finite() && m > 0.0) {
                    return Err(inv(
                        "output.deflection.multiplier",
                        m.to_string(),
                        "a factor > 0",
                    ));
                }
            }
        }
        if let Some(h) = &self.output.half_width {
            for (key, v) in [("along", &h.along), ("across", &h.across)] {
                if axis(v).is_none() {
                    return Err(inv(
                        &format!("output.half_width.{key}"),
                        format!("\"{v}\""),
                        "\"x\", \"y\" or \"z\"",
                    ));
                }
            }
        }
        let ordering = match self.solver.ordering.as_deref() {
            None | Some("metis") => Ordering::Metis,
            Some("amd") => Ordering::Amd,
            Some(o) => {
                return Err(inv(
                    "solver.ordering",
                    format!("\"{o}\""),
                    "\"metis\" or \"amd\"",
                ))
            }
        };
        Ok((material, ordering))
    }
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

/// The enforcement of a contact spec, or (key, value, expected).
pub fn enforcement_of(
    c: &ContactSpec,
) -> Result<fem::contact::Enforcement, (&'static str, String, &'static str)> {
    use fem::contact::Enforcement;
    let factor = c.penalty_factor.unwrap_or(1.0);
    if !(factor.is_finite() && factor > 0.0) {
        return Err((
            "penalty_factor",
            factor.to_string(),
            "a finite factor > 0 (times E/h)",
        ));
    }
    let tol = c.penetration_tolerance.unwrap_or(0.1);
    if !(tol.is_finite() && tol > 0.0) {
        return Err((
            "penetration_tolerance",
            tol.to_string(),
            "a fraction > 0 of the element depth",
        ));
    }
    match c.enforcement.as_deref().unwrap_or("penalty") {
        "penalty" => Ok(Enforcement::Penalty { factor }),
        "augmented" => Ok(Enforcement::Augmented { factor, ftoln: tol }),
        "exact" => Ok(Enforcement::Exact),
        o => Err((
            "enforcement",
            format!("\"{o}\""),
            "\"penalty\", \"augmented\" or \"exact\"",
        )),
    }
}

/// Reads, parses and validates a scene file and its mesh; checks that every
/// group the scene names exists.
pub fn load(path: &Path) -> Result<LoadedScene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let scene = parse(&text, path)?;
    from_scene(scene, path)
}

/// Validates a parsed scene (as if read from `path`, which relative mesh
/// paths are resolved against) and reads its mesh.
pub fn from_scene(scene: Scene, path: &Path) -> Result<LoadedScene, SceneError> {
    let (material, ordering) = scene.validate(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mesh_path = dir.join(&scene.mesh);
    if !mesh_path.is_file() {
        return Err(SceneError::MeshNotFound {
            path: path.to_path_buf(),
            mesh: scene.mesh.clone(),
            resolved: mesh_path.display().to_string(),
        });
    }
    let mesh = fem::io::gmsh::read(&mesh_path).map_err(|e| SceneError::Mesh {
        path: path.to_path_buf(),
        mesh: scene.mesh.clone(),
        source: e.into(),
    })?;
    let check = |key: String, group: &str| -> Result<(), SceneError> {
        match mesh.group(group, GroupDim::Surface) {
            Ok(_) => Ok(()),
            Err(_) => Err(SceneError::MissingGroup {
                path: path.to_path_buf(),
                key,
                group: group.to_string(),
                mesh: scene.mesh.clone(),
                available: mesh
                    .groups
                    .iter()
                    .filter(|g| g.dim == GroupDim::Surface)
                    .map(|g| g.name.clone())
                    .collect(),
            }),
        }
    };
    for (i, f) in scene.fix.iter().enumerate() {
        check(format!("fix[{i}].group"), &f.group)?;
    }
    for (i, l) in scene.load.iter().enumerate() {
        check(format!("load[{i}].group"), &l.group)?;
    }
    for (i, g) in scene.output.mean_displacement.iter().enumerate() {
        check(format!("output.mean_displacement[{i}]"), g)?;
    }
    for (i, c) in scene.contact.iter().enumerate() {
        check(format!("contact[{i}].slave"), &c.slave)?;
        if let Some(m) = &c.master {
            check(format!("contact[{i}].master"), m)?;
        }
    }
    for (i, sp) in scene.support.iter().enumerate() {
        check(format!("support[{i}].group"), &sp.group)?;
    }
    if let Some(d) = &scene.output.deflection {
        check("output.deflection.group".into(), &d.group)?;
        if let Some(r) = &d.reference {
            check("output.deflection.reference".into(), r)?;
        }
    }
    Ok(LoadedScene {
        path: path.to_path_buf(),
        scene,
        mesh,
        mesh_path,
        material,
        ordering,
    })
}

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
    pub force_balance_rel: f64,
    /// Contact resultant on the slave side, N (model, not scaled by the symmetry factor).
    #[serde(rename = "contact_force_N")]
    pub contact_force_n: [f64; 3],
    /// Contact half-width at the slice of `output.half_width`, m (0 if not asked).
    pub half_width_m: f64,
    /// Largest nodal contact pressure, Pa.
    #[serde(rename = "max_pressure_Pa")]
    pub max_pressure_pa: f64,
    /// Linear solves done (columns of the condensed system plus recoveries).
    pub solves: usize,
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
    /// Phase timings, s.
    pub timings_s: BTreeMap<String, f64>,
    /// Contact results, for contact scenes.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub contact: Option<ContactResult>,
}

/// Constraints (fix groups and point supports) and the support nodes.
pub fn constraints(ls: &LoadedScene) -> Result<(fem::bc::Constraints, Vec<usize>), fem::FemError> {
    let mesh = &ls.mesh;
    let mut cons = fem::bc::Constraints::new(3 * mesh.n_nodes());
    let mask_of = |comps: &[String]| {
        let mut mask = [false; 3];
        for c in comps {
            if let Some(a) = axis(c) {
                mask[a] = true;
            }
        }
        mask
    };
    for f in &ls.scene.fix {
        cons.fix_nodes(
            &mesh.surface_nodes(&f.group)?,
            mask_of(&f.components),
            f.value.unwrap_or([0.0; 3]),
        );
    }
    let mut support_nodes = Vec::new();
    for sp in &ls.scene.support {
        let nodes = mesh.surface_nodes(&sp.group)?;
        let d2 = |n: usize| {
            (0..3)
                .map(|d| (mesh.nodes[n][d] - sp.near[d]).powi(2))
                .sum::<f64>()
        };
        let best = nodes
            .iter()
            .copied()
            .min_by(|&a, &b| d2(a).total_cmp(&d2(b)))
            .expect("groups are non-empty");
        cons.fix_nodes(&[best], mask_of(&sp.components), [0.0; 3]);
        support_nodes.push(best);
    }
    Ok((cons, support_nodes))
}

/// The load vector (N) of the scene's loads, scaled by `scale`.
pub fn load_vector(ls: &LoadedScene, scale: f64) -> Result<Vec<f64>, fem::FemError> {
    let mesh = &ls.mesh;
    let mut force = vec![0.0; 3 * mesh.n_nodes()];
    let mut orientation = None;
    for l in &ls.scene.load {
        if let Some(fv) = l.force {
            fem::surface::add_total_force(
                mesh,
                &l.group,
                [scale * fv[0], scale * fv[1], scale * fv[2]],
                &mut force,
            )?;
        }
        if let Some(p) = l.pressure {
            if orientation.is_none() {
                orientation = Some(fem::surface::face_orientation(mesh)?);
            }
            fem::surface::add_pressure(
                mesh,
                &l.group,
                scale * p,
                orientation.as_ref().expect("set above"),
                &mut force,
            )?;
        }
    }
    Ok(force)
}

/// A contact scene's model, factorised once, for any number of loads.
pub struct ContactModel {
    /// The solver.
    pub solver: fem::contact::ContactSolver,
    /// Enforcement.
    pub enforcement: fem::contact::Enforcement,
    /// Options.
    pub options: fem::contact::ContactOptions,
    /// Support nodes.
    pub support_nodes: Vec<usize>,
    /// Build timings.
    pub timings: fem::contact::BuildTimings,
    /// Nodes of the bodies that carry a slave surface.
    pub slave_body_nodes: Vec<usize>,
    /// Nodes of the other bodies.
    pub other_body_nodes: Vec<usize>,
}

/// Builds the contact model of a scene with contact pairs.
pub fn contact_model(ls: &LoadedScene) -> Result<ContactModel, fem::FemError> {
    use fem::contact::{ContactOptions, ContactPair, ContactSolver, Master, MortarOperator};
    let mesh = &ls.mesh;
    let (cons, support_nodes) = constraints(ls)?;
    let pairs: Vec<ContactPair> = ls
        .scene
        .contact
        .iter()
        .map(|c| ContactPair {
            slave: c.slave.clone(),
            master: match (&c.master, &c.rigid_plane) {
                (Some(m), _) => Master::Surface(m.clone()),
                (None, Some(p)) => Master::RigidPlane {
                    point: p.point,
                    normal: p.normal,
                },
                (None, None) => unreachable!("validated"),
            },
        })
        .collect();
    let ops = MortarOperator::new(mesh, &pairs)?;
    let (body, _) = fem::bc::bodies(mesh);
    let mut slave_bodies = std::collections::BTreeSet::new();
    let slave_nodes: std::collections::HashSet<usize> = ops.rows.iter().map(|r| r.node).collect();
    for c in 0..mesh.n_cells() {
        if mesh.cell(c).iter().any(|n| slave_nodes.contains(n)) {
            slave_bodies.insert(body[c]);
        }
    }
    let mut in_slave = vec![false; mesh.n_nodes()];
    for c in 0..mesh.n_cells() {
        if slave_bodies.contains(&body[c]) {
            for &n in mesh.cell(c) {
                in_slave[n] = true;
            }
        }
    }
    let slave_body_nodes = (0..mesh.n_nodes()).filter(|&n| in_slave[n]).collect();
    let other_body_nodes = (0..mesh.n_nodes()).filter(|&n| !in_slave[n]).collect();
    let enforcement = enforcement_of(&ls.scene.contact[0]).map_err(|(k, v, e)| {
        fem::FemError::InvalidParameter {
            name: format!("contact[0].{k}"),
            value: v,
            expected: e.into(),
        }
    })?;
    let options = ContactOptions {
        max_iterations: ls.scene.contact[0]
            .max_iterations
            .unwrap_or(ContactOptions::default().max_iterations),
    };
    let (solver, timings) = ContactSolver::new(
        mesh,
        &ls.material,
        ls.scene.material.e,
        cons,
        ops,
        ls.ordering,
    )?;
    Ok(ContactModel {
        solver,
        enforcement,
        options,
        support_nodes,
        timings,
        slave_body_nodes,
        other_body_nodes,
    })
}

/// One solved load of a contact model.
#[derive(Clone, Debug)]
pub struct ContactLoadResult {
    /// Displacement, m.
    pub u: Vec<f64>,
    /// Reaction K u − f, N.
    pub reaction: Vec<f64>,
    /// The solver's report.
    pub report: fem::contact::ContactReport,
    /// The contact block of result.json.
    pub summary: ContactResult,
    /// Solve time, s.
    pub time_s: f64,
}

impl ContactModel {
    /// Solves the scene's loads scaled by `scale`.
    pub fn solve(
        &mut self,
        ls: &LoadedScene,
        scale: f64,
    ) -> Result<ContactLoadResult, fem::FemError> {
        let t = std::time::Instant::now();
        let f = load_vector(ls, scale)?;
        let (u, report) = self.solver.solve(&f, self.enforcement, self.options)?;
        let reaction = self.solver.reaction(&u, &f);
        // Force balance of the bodies held by contact, along the applied
        // load: the resultant of the contact pressure against the load on
        // those bodies. (Across the load, the symmetry planes carry the
        // lateral resultant of the pressure of a quarter model.)
        let applied_on = |nodes: &[usize]| {
            let mut a = [0.0; 3];
            for &n in nodes {
                for d in 0..3 {
                    a[d] += f[3 * n + d];
                }
            }
            a
        };
        let norm = |a: [f64; 3]| (a[0].powi(2) + a[1].powi(2) + a[2].powi(2)).sqrt();
        // The slave bodies feel the contact resultant, the others its
        // opposite: balance whichever side is loaded.
        let (applied, sign) = {
            let a = applied_on(&self.slave_body_nodes);
            if norm(a) > 0.0 {
                (a, 1.0)
            } else {
                (applied_on(&self.other_body_nodes), -1.0)
            }
        };
        let na = norm(applied);
        let balance = if na > 0.0 {
            ((0..3)
                .map(|d| (sign * report.contact_force[d] + applied[d]) * applied[d])
                .sum::<f64>()
                / na)
                .abs()
                / na
        } else {
            f64::NAN
        };
        let half_width_m = match &ls.scene.output.half_width {
            Some(h) => {
                let along = axis(&h.along).expect("validated");
                let across = axis(&h.across).expect("validated");
                let tol = 1e-3
                    * self
                        .solver
                        .rows()
                        .rows
                        .iter()
                        .map(|r| r.depth)
                        .fold(f64::INFINITY, f64::min);
                fem::contact::half_width(
                    self.solver.rows(),
                    &report,
                    along,
                    across,
                    h.line,
                    h.at,
                    tol,
                )
            }
            None => 0.0,
        };
        let summary = ContactResult {
            enforcement: format!("{:?}", self.enforcement),
            iterations: report.iterations,
            active_points: report.active_points,
            candidate_points: self.solver.rows().rows.len(),
            max_penetration_m: report.max_penetration_m,
            force_balance_rel: balance,
            contact_force_n: report.contact_force,
            half_width_m,
            max_pressure_pa: report.pressure.iter().fold(0.0f64, |m, p| m.max(*p)),
            solves: report.solves,
        };
        Ok(ContactLoadResult {
            u,
            reaction,
            report,
            summary,
            time_s: t.elapsed().as_secs_f64(),
        })
    }
}

/// Unit direction of the scene's total applied force (None without force loads).
pub fn load_direction(ls: &LoadedScene) -> Option<[f64; 3]> {
    let mut t = [0.0; 3];
    for l in &ls.scene.load {
        if let Some(f) = l.force {
            for d in 0..3 {
                t[d] += f[d];
            }
        }
    }
    let n = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
    (n > 0.0).then(|| [t[0] / n, t[1] / n, t[2] / n])
}

/// Total applied force magnitude of the scene's loads (model), N.
pub fn load_magnitude(ls: &LoadedScene) -> f64 {
    let mut t = [0.0; 3];
    for l in &ls.scene.load {
        if let Some(f) = l.force {
            for d in 0..3 {
                t[d] += f[d];
            }
        }
    }
    (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()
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

/// Runs a loaded scene; returns the result and the displacement (m).
pub fn run(ls: &LoadedScene) -> Result<(RunResult, Vec<f64>), fem::FemError> {
    let mesh = &ls.mesh;
    let n_dofs = 3 * mesh.n_nodes();
    let (cons, _) = constraints(ls)?;
    let (u, reaction_vec, free_dofs, residual, factor_nnz, timings, contact, support_nodes) =
        if ls.scene.contact.is_empty() {
            let (cons, support_nodes) = constraints(ls)?;
            let force = load_vector(ls, 1.0)?;
            let sol = fem::problem::solve_static(mesh, &ls.material, &cons, &force, ls.ordering)?;
            let t = sol.timings;
            let timings = BTreeMap::from([
                ("assembly".to_string(), t.assembly),
                ("analysis".to_string(), t.analysis),
                ("factorisation".to_string(), t.factorisation),
                ("solve".to_string(), t.solve),
            ]);
            (
                sol.u,
                sol.reaction,
                sol.free_dofs,
                sol.residual,
                sol.stats.nnz_l,
                timings,
                None,
                support_nodes,
            )
        } else {
            let mut model = contact_model(ls)?;
            let r = model.solve(ls, 1.0)?;
            let t = model.timings;
            let timings = BTreeMap::from([
                ("assembly".to_string(), t.assembly),
                ("analysis".to_string(), t.analysis),
                ("factorisation".to_string(), t.factorisation),
                ("solve".to_string(), r.time_s),
            ]);
            (
                r.u,
                r.reaction,
                model.solver.n_free(),
                r.report.residual,
                model.solver.stats().nnz_l,
                timings,
                Some(r.summary),
                model.support_nodes.clone(),
            )
        };
    let mut mean = BTreeMap::new();
    for g in &ls.scene.output.mean_displacement {
        mean.insert(g.clone(), fem::surface::mean_displacement(mesh, g, &u)?);
    }
    // Reactions: only on the constrained components (on free components
    // K u - f is the contact force, not a support reaction).
    let fixed_only: Vec<f64> = reaction_vec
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
    let deflection_m = deflection(ls, &u)?;
    let deflection_centre_m = centre_deflection(ls, &u)?;
    let support_reaction = support_nodes
        .iter()
        .map(|&n| {
            [
                fixed_only[3 * n],
                fixed_only[3 * n + 1],
                fixed_only[3 * n + 2],
            ]
        })
        .collect();
    let res = RunResult {
        dofs: n_dofs,
        free_dofs,
        element: mesh.cell_kind.name().to_string(),
        cells: mesh.n_cells(),
        symmetry_factor: ls.scene.symmetry_factor.unwrap_or(1.0),
        mean_displacement: mean,
        deflection_m,
        deflection_centre_m,
        reaction,
        support_reaction,
        residual,
        factor_nnz,
        timings_s: timings,
        contact,
    };
    Ok((res, u))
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
