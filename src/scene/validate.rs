//! Checking a scene: values that need no mesh ([`Scene::validate`]), then
//! reading its mesh and checking that every group it names exists
//! ([`from_scene`]).

use std::path::Path;

use fem::linsolve::Ordering;
use fem::{GroupDim, Material};

use super::schema::axis;
use super::schema::*;

/// Builds the [`SceneError::Invalid`] of one key of the scene at `path`.
struct Invalid<'a>(&'a Path);

impl Invalid<'_> {
    fn err(&self, key: &str, value: String, expected: &str) -> SceneError {
        SceneError::Invalid {
            path: self.0.to_path_buf(),
            key: key.into(),
            value,
            expected: expected.into(),
        }
    }
}

type Checked<T = ()> = Result<T, SceneError>;

impl Scene {
    /// Checks values that need no mesh; returns the material and ordering.
    pub fn validate(
        &self,
        path: &Path,
    ) -> Result<(Material, ElasticSummary, Ordering), SceneError> {
        let inv = Invalid(path);
        let (material, elastic) = self.check_material(&inv)?;
        self.check_fixes(&inv)?;
        self.check_loads(&inv)?;
        if let Some(sf) = self.symmetry_factor {
            if !(sf.is_finite() && sf >= 1.0) {
                return Err(inv.err(
                    "symmetry_factor",
                    sf.to_string(),
                    "a factor >= 1 (4 for a quarter model)",
                ));
            }
        }
        self.check_contacts(&inv)?;
        self.check_supports(&inv)?;
        self.check_geometry(&inv)?;
        self.check_outputs(&inv)?;
        let ordering = match self.solver.ordering.as_deref() {
            None | Some("metis") => Ordering::Metis,
            Some("amd") => Ordering::Amd,
            Some(o) => {
                return Err(inv.err(
                    "solver.ordering",
                    format!("\"{o}\""),
                    "\"metis\" or \"amd\"",
                ))
            }
        };
        Ok((material, elastic, ordering))
    }

    /// `material`: isotropic E > 0, ν in (−1, 0.5); or a cubic crystal
    /// (positive definite constants, orthogonal integer directions).
    fn check_material(&self, inv: &Invalid) -> Checked<(Material, ElasticSummary)> {
        let m = &self.material;
        match m.kind.as_deref().unwrap_or("isotropic") {
            "isotropic" => check_isotropic(m, inv),
            "cubic" => check_cubic(m, inv),
            k => Err(inv.err(
                "material.kind",
                format!("\"{k}\""),
                "\"isotropic\" or \"cubic\"",
            )),
        }
    }

    /// `fix`: components among x, y, z; finite prescribed values.
    fn check_fixes(&self, inv: &Invalid) -> Checked {
        for (i, f) in self.fix.iter().enumerate() {
            if f.components.is_empty() {
                return Err(inv.err(
                    &format!("fix[{i}].components"),
                    "[]".into(),
                    "a non-empty list of \"x\", \"y\", \"z\"",
                ));
            }
            for c in &f.components {
                if !matches!(c.as_str(), "x" | "y" | "z") {
                    return Err(inv.err(
                        &format!("fix[{i}].components"),
                        format!("\"{c}\""),
                        "\"x\", \"y\" or \"z\"",
                    ));
                }
            }
            if let Some(v) = f.value {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(inv.err(
                        &format!("fix[{i}].value"),
                        format!("{v:?}"),
                        "finite displacements in m",
                    ));
                }
            }
        }
        Ok(())
    }

    /// `load`: exactly one finite force (N) or pressure (Pa).
    fn check_loads(&self, inv: &Invalid) -> Checked {
        for (i, l) in self.load.iter().enumerate() {
            match (l.force, l.pressure) {
                (Some(f), None) if f.iter().all(|x| x.is_finite()) => {}
                (None, Some(p)) if p.is_finite() => {}
                (Some(_), Some(_)) => {
                    return Err(inv.err(
                        &format!("load[{i}]"),
                        "both force and pressure".into(),
                        "exactly one of force (N) or pressure (Pa)",
                    ))
                }
                (None, None) => {
                    return Err(inv.err(
                        &format!("load[{i}]"),
                        "neither force nor pressure".into(),
                        "exactly one of force (N) or pressure (Pa)",
                    ))
                }
                (f, p) => {
                    return Err(inv.err(
                        &format!("load[{i}]"),
                        format!("force {f:?}, pressure {p:?}"),
                        "finite values",
                    ))
                }
            }
        }
        Ok(())
    }

    /// `contact`: one master or rigid plane, a valid enforcement shared by every pair, an iteration cap >= 1.
    fn check_contacts(&self, inv: &Invalid) -> Checked {
        for (i, c) in self.contact.iter().enumerate() {
            let k = |f: &str| format!("contact[{i}].{f}");
            match (&c.master, &c.rigid_plane) {
                (Some(_), None) => {}
                (None, Some(p)) => {
                    let n = p.normal;
                    if !(n.iter().all(|x| x.is_finite()) && n.iter().any(|x| *x != 0.0))
                        || p.point.iter().any(|x| !x.is_finite())
                    {
                        return Err(inv.err(
                            &k("rigid_plane"),
                            format!("{p:?}"),
                            "a finite point and a non-zero normal",
                        ));
                    }
                }
                _ => {
                    return Err(inv.err(
                        &format!("contact[{i}]"),
                        "master and rigid_plane".into(),
                        "exactly one of master (a surface) or rigid_plane",
                    ))
                }
            }
            enforcement_of(c).map_err(|(key, v, e)| inv.err(&k(key), v, e))?;
            if i > 0 && enforcement_of(c).ok() != enforcement_of(&self.contact[0]).ok() {
                return Err(inv.err(
                    &k("enforcement"),
                    format!("{:?}", c.enforcement),
                    "the same enforcement and penalty for every contact pair",
                ));
            }
            let cond = condensation_of(c).map_err(|v| {
                inv.err(
                    &k("condensation"),
                    v,
                    "\"forward-solve\" or \"trailing-block\"",
                )
            })?;
            if i > 0 && condensation_of(&self.contact[0]).ok() != Some(cond) {
                return Err(inv.err(
                    &k("condensation"),
                    format!("{:?}", c.condensation),
                    "the same condensation for every contact pair",
                ));
            }
            if c.max_iterations == Some(0) {
                return Err(inv.err(&k("max_iterations"), "0".into(), "at least 1"));
            }
        }
        Ok(())
    }

    /// `support`: components among x, y, z.
    fn check_supports(&self, inv: &Invalid) -> Checked {
        for (i, sp) in self.support.iter().enumerate() {
            if sp.components.is_empty()
                || sp
                    .components
                    .iter()
                    .any(|c| !matches!(c.as_str(), "x" | "y" | "z"))
            {
                return Err(inv.err(
                    &format!("support[{i}].components"),
                    format!("{:?}", sp.components),
                    "a non-empty list of \"x\", \"y\", \"z\"",
                ));
            }
        }
        Ok(())
    }

    /// `geometry`: radius and length > 0 m.
    fn check_geometry(&self, inv: &Invalid) -> Checked {
        if let Some(g) = &self.geometry {
            if !(g.radius.is_finite() && g.radius > 0.0) {
                return Err(inv.err("geometry.radius", g.radius.to_string(), "a radius > 0 m"));
            }
            if !(g.length.is_finite() && g.length > 0.0) {
                return Err(inv.err(
                    "geometry.length",
                    g.length.to_string(),
                    "a contact length > 0 m",
                ));
            }
        }
        Ok(())
    }

    /// `output`: a deflection multiplier > 0, half-width axes among x, y, z.
    fn check_outputs(&self, inv: &Invalid) -> Checked {
        if let Some(d) = &self.output.deflection {
            if let Some(m) = d.multiplier {
                if !(m.is_finite() && m > 0.0) {
                    return Err(inv.err(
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
                    return Err(inv.err(
                        &format!("output.half_width.{key}"),
                        format!("\"{v}\""),
                        "\"x\", \"y\" or \"z\"",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The condensation of a contact spec, or the value that is not one.
pub fn condensation_of(c: &ContactSpec) -> Result<fem::contact::Condensation, String> {
    use fem::contact::Condensation;
    match c.condensation.as_deref() {
        None | Some("forward-solve") => Ok(Condensation::ForwardSolve),
        Some("trailing-block") => Ok(Condensation::TrailingBlock),
        Some(other) => Err(format!("{other:?}")),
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
    let (material, elastic, ordering) = scene.validate(path)?;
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
    let ls = LoadedScene {
        path: path.to_path_buf(),
        scene,
        mesh,
        mesh_path,
        material,
        elastic,
        ordering,
    };
    check_symmetry_planes(&ls)?;
    Ok(ls)
}

fn check_isotropic(m: &MaterialSpec, inv: &Invalid) -> Checked<(Material, ElasticSummary)> {
    for (key, v) in [
        ("preset", m.preset.is_some()),
        ("c11", m.c11.is_some()),
        ("c12", m.c12.is_some()),
        ("c44", m.c44.is_some()),
        ("crystal_x", m.crystal_x.is_some()),
        ("crystal_y", m.crystal_y.is_some()),
    ] {
        if v {
            return Err(inv.err(
                &format!("material.{key}"),
                "given".into(),
                "no crystal keys for an isotropic material (set kind = \"cubic\")",
            ));
        }
    }
    let e =
        m.e.ok_or_else(|| inv.err("material.E", "missing".into(), "a Young's modulus > 0 Pa"))?;
    let nu = m.nu.ok_or_else(|| {
        inv.err(
            "material.nu",
            "missing".into(),
            "a Poisson's ratio in (-1, 0.5)",
        )
    })?;
    if !(e.is_finite() && e > 0.0) {
        return Err(inv.err("material.E", e.to_string(), "a Young's modulus > 0 Pa"));
    }
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(inv.err(
            "material.nu",
            nu.to_string(),
            "a Poisson's ratio in (-1, 0.5)",
        ));
    }
    let material = Material::isotropic(e, nu)
        .map_err(|err| inv.err("material", format!("{:?}", m), &err.to_string()))?;
    let contact = crate::contact_law::Elastic::new(e, nu)
        .map_err(|err| inv.err("material", format!("{:?}", m), &err.to_string()))?;
    Ok((
        material,
        ElasticSummary {
            normal_modulus_pa: e,
            contact,
            anisotropic: false,
        },
    ))
}

fn check_cubic(m: &MaterialSpec, inv: &Invalid) -> Checked<(Material, ElasticSummary)> {
    use fem::material::{CrystalOrientation, CubicConstants};
    for (key, v) in [("E", m.e.is_some()), ("nu", m.nu.is_some())] {
        if v {
            return Err(inv.err(
                &format!("material.{key}"),
                "given".into(),
                "c11, c12, c44 or a preset for a cubic crystal, not E and nu",
            ));
        }
    }
    let constants = match (&m.preset, m.c11, m.c12, m.c44) {
        (Some(p), None, None, None) if p == "silicon" => CubicConstants::silicon(),
        (Some(p), None, None, None) => {
            return Err(inv.err("material.preset", format!("\"{p}\""), "\"silicon\""))
        }
        (None, Some(c11), Some(c12), Some(c44)) => {
            CubicConstants::new(c11, c12, c44).map_err(|e| {
                inv.err(
                    "material.c11/c12/c44",
                    format!("{c11}, {c12}, {c44}"),
                    &e.to_string(),
                )
            })?
        }
        _ => {
            return Err(inv.err(
                "material",
                "an incomplete cubic crystal".into(),
                "either preset = \"silicon\" or all of c11, c12, c44 (Pa)",
            ))
        }
    };
    let orientation = match (m.crystal_x, m.crystal_y) {
        (Some(x), Some(y)) => CrystalOrientation::from_f64(x, y).map_err(|e| {
            inv.err(
                "material.crystal_x/crystal_y",
                format!("{x:?}, {y:?}"),
                &e.to_string(),
            )
        })?,
        (None, None) => CrystalOrientation::crystal_axes(),
        _ => {
            return Err(inv.err(
                "material.crystal_x/crystal_y",
                "only one of them".into(),
                "both crystal_x and crystal_y (or neither: the crystal axes)",
            ))
        }
    };
    let material = Material::cubic_oriented(&constants, &orientation);
    let normal_modulus_pa = material
        .youngs_modulus([0.0, 1.0, 0.0])
        .map_err(|e| inv.err("material", format!("{:?}", m), &e.to_string()))?;
    let e_prime = crate::contact_law::anisotropic::plane_strain_modulus(
        &material,
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    )
    .map_err(|e| inv.err("material", format!("{:?}", m), &e.to_string()))?;
    let contact = crate::contact_law::anisotropic::equivalent_elastic(e_prime)
        .map_err(|e| inv.err("material", format!("{:?}", m), &e.to_string()))?;
    Ok((
        material,
        ElasticSummary {
            normal_modulus_pa,
            contact,
            anisotropic: true,
        },
    ))
}

/// A Dirichlet condition on one component c of a group whose nodes all lie
/// on a plane x_c = const is a symmetry plane. It is valid only if that
/// plane is a mirror plane of the material (always for an isotropic one;
/// for a crystal only in some orientations): checked for every fix.
pub fn check_symmetry_planes(ls: &LoadedScene) -> Result<(), SceneError> {
    use fem::material::Axis;
    for (i, f) in ls.scene.fix.iter().enumerate() {
        if f.components.len() != 1 {
            continue;
        }
        let Some(c) = axis(&f.components[0]) else {
            continue;
        };
        let Ok(nodes) = ls.mesh.surface_nodes(&f.group) else {
            continue;
        };
        let coords: Vec<f64> = nodes.iter().map(|&n| ls.mesh.nodes[n][c]).collect();
        let (lo, hi) = coords
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let size = ls
            .mesh
            .nodes
            .iter()
            .map(|p| p[c].abs())
            .fold(0.0f64, f64::max)
            .max(f64::MIN_POSITIVE);
        // Planar to round-off of the mesh coordinates.
        if hi - lo > 1e-9 * size {
            continue;
        }
        let ax = [Axis::X, Axis::Y, Axis::Z][c];
        if !ls.material.is_mirror_plane(ax) {
            return Err(SceneError::Invalid {
                path: ls.path.clone(),
                key: format!("fix[{i}]"),
                value: format!(
                    "a symmetry condition u_{} = 0 on the plane {} = {:.3e} m (group \"{}\")",
                    f.components[0], f.components[0], lo, f.group
                ),
                expected: format!(
                    "a mirror plane of the crystal; the {} plane is not one for this orientation (asymmetry {:.1e} of the largest stiffness): model the full body",
                    f.components[0],
                    ls.material.mirror_asymmetry(ax)
                ),
            });
        }
    }
    Ok(())
}
