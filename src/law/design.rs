//! A design's mesh family and scene: the size law that the verification
//! report certified for the paper's design (docs/verification.md §2, the
//! tiered mesh h_ci = 12.6 nm, h_c = 40 nm, d_c = 0.4 µm, g = 0.25,
//! h_f = 5 µm, 18 layers), written in units of the design's own Hertz
//! half-widths b and radius r so that it transfers:
//!
//! | size | paper (r = 40 µm, 0.5-10 mN) | in units of b and r |
//! |---|---|---|
//! | inner size h_ci | 12.6 nm | b_min / 6.3 |
//! | elements per half-width between b_min and b_max | (tiers) | 6.3 |
//! | outer size h_c | 40 nm | b_max / 8.9 |
//! | plateau radius d_c | 0.4 µm | 1.13 b_max |
//! | growth g | 0.25 | 0.25 |
//! | far size h_f | 5 µm | r / 8 |
//! | contact strip w_c | 6 µm | 0.15 r (at least 4 d_c) |
//! | layers per half length | 18 at 22.8 µm | 3 √(a / 22.8 µm) at s = 1 (see [`DesignMesh::layers`]) |
//!
//! Level s of the family scales every cross-section size by s (s < 1 is
//! finer; s = 1 is the certified law) and the number of axial layers by
//! about 1/s, and by at least one layer per level, so that every step of
//! the ladder refines along the axis too.

use std::path::Path;

use crate::contact_law::{hertz_half_width, Elastic};
use crate::scene::schema::{
    ContactSpec, DeflectionSpec, FixSpec, GeometrySpec, HalfWidthSpec, LoadSpec, MaterialSpec,
    OutputSpec, PlaneSpec, Scene, SolverSpec, SupportSpec,
};
use crate::study::{MeshRequest, SceneKind, DEFAULT_LENGTH_M};

use super::request::{LawError, LawRequest, MaterialChoice, Setup};

/// Elements across the smallest half-width, and across every half-width
/// up to the outer plateau (the certified tiered mesh: 79 nm / 12.6 nm).
pub const ELEMENTS_INNER: f64 = 6.3;
/// Elements across the largest half-width (355 nm / 40 nm).
pub const ELEMENTS_OUTER: f64 = 8.9;
/// Plateau radius over the largest half-width (0.4 µm / 355 nm).
pub const PLATEAU_OVER_B: f64 = 1.13;
/// Size growth beyond the plateau.
pub const GROWTH: f64 = 0.25;
/// Far-field size over the radius (5 µm / 40 µm).
pub const FAR_OVER_R: f64 = 0.125;
/// Contact strip half-width over the radius (6 µm / 40 µm).
pub const STRIP_OVER_R: f64 = 0.15;
/// Layers per half length at the paper's length on level s = 1 (level s
/// has about 3/s, see [`DesignMesh::layers`]). The axial error is small
/// and costly to remove: on the s = 1 cross-section of the paper's design
/// (pair-quarter, 2026-12-23), 3 layers differ from 12 by at most 1.4e-4
/// relative over the 8 Fig. 9 forces (8.3e-5 at 5 mN), 4 layers by 4.9e-5
/// and 6 layers by 2.2e-5, for 1.7e10, 3.6e10, 1.1e11 and 6.0e11
/// factorisation operations (the factor of an extruded mesh grows with
/// the cube of its planes). Until 2026-12-23 the family had 6/s layers
/// and at least 3 (160,349 free DOFs at s = 1, now 84,365).
pub const LAYERS_AT_DEFAULT_LENGTH: f64 = 3.0;
/// Largest ladder index [`DesignMesh::ladder_index`] returns (s = 2^−19,
/// far finer than any level that fits in memory).
pub const MAX_LADDER_INDEX: usize = 40;

/// The isotropic stand-in of the line contact (Eq. (3), Hertz, Johnson):
/// (E, ν), or a crystal's plane-strain modulus E' (contact normal y,
/// cylinder axis z; `contact_law::anisotropic`) with ν = 0.
pub fn contact_elastic(material: &MaterialChoice) -> Result<Elastic, LawError> {
    let fail = |e: String| LawError::Invalid {
        flag: "--material".into(),
        value: material.label(),
        expected: e,
    };
    match material {
        MaterialChoice::Isotropic {
            youngs_modulus_pa,
            poisson_ratio,
        } => Elastic::new(*youngs_modulus_pa, *poisson_ratio).map_err(|e| fail(e.to_string())),
        MaterialChoice::Cubic { .. } => {
            let m = material.material()?;
            let e = crate::contact_law::anisotropic::plane_strain_modulus(
                &m,
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            )
            .map_err(|e| fail(e.to_string()))?;
            crate::contact_law::anisotropic::equivalent_elastic(e).map_err(|e| fail(e.to_string()))
        }
    }
}

/// Hertz half-width of two identical cylinders of radius `r` (m) under the
/// total force `force` (N) over the length `length` (m), m.
pub fn half_width(elastic: &Elastic, r: f64, length: f64, force: f64) -> Result<f64, LawError> {
    hertz_half_width(force / length, r, r, elastic, elastic).map_err(|e| LawError::Invalid {
        flag: "--forces".into(),
        value: force.to_string(),
        expected: e.to_string(),
    })
}

/// One level of a design's mesh family.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignMesh {
    /// Size scale of the level (1: the certified law).
    pub scale: f64,
    /// Smallest and largest Hertz half-width of the forces, m.
    pub b_min: f64,
    /// Largest Hertz half-width, m.
    pub b_max: f64,
    /// Radius, m.
    pub radius: f64,
    /// Full contact length, m.
    pub length: f64,
    /// The halfcyl.geo scene.
    pub scene: SceneKind,
}

impl DesignMesh {
    /// Inner size h_ci, m.
    pub fn h_inner(&self) -> f64 {
        self.scale * self.b_min / ELEMENTS_INNER
    }

    /// Outer plateau size h_c, m (at least the inner one).
    pub fn h_outer(&self) -> f64 {
        (self.scale * self.b_max / ELEMENTS_OUTER).max(1.0001 * self.h_inner())
    }

    /// Elements per half-width of the graded zone (ke of halfcyl.geo).
    pub fn ke(&self) -> f64 {
        ELEMENTS_INNER / self.scale
    }

    /// Plateau radius d_c, m.
    pub fn plateau(&self) -> f64 {
        (PLATEAU_OVER_B * self.b_max).max(self.ke() * self.h_outer())
    }

    /// The size of the cross-section at distance `d` (m) from the contact
    /// line: the law halfcyl.geo meshes to.
    pub fn size_at(&self, d: f64) -> f64 {
        let hf = self.scale * FAR_OVER_R * self.radius;
        let core = self.h_inner().max((d / self.ke()).min(self.h_outer()));
        (core + self.scale * GROWTH * (d - self.plateau()).max(0.0)).min(hf)
    }

    /// Elements across a half-width `b` (m) at its edge.
    pub fn edge_elements(&self, b: f64) -> f64 {
        b / self.size_at(b)
    }

    /// Ladder index k of the level (s = 2·2^(−k/2), rounded to the
    /// nearest step; 0 for s ≥ 2, at most [`MAX_LADDER_INDEX`], so that a
    /// scale of 0 or NaN cannot ask for endless layers: `certify` refuses
    /// such scales before meshing).
    pub fn ladder_index(&self) -> usize {
        let k = (2.0 * (2.0 / self.scale).log2()).round();
        if k.is_nan() {
            0
        } else {
            k.clamp(0.0, MAX_LADDER_INDEX as f64) as usize
        }
    }

    /// Layers per half length: ⌊c·2^(k/2)/2⌋ on ladder index k (about c/s,
    /// with c = [`LAYERS_AT_DEFAULT_LENGTH`]·√(a / 22.8 µm)), but at least
    /// one more than on level k − 1 and at least 1. The paper's design has
    /// 1, 2, 3, 4, 6, 8 layers on s = 2, 1.41, 1, 0.71, 0.5, 0.35. The
    /// floor of one more layer per level keeps the axial error falling on
    /// every step, so that the three levels of [`super::certify`] see it:
    /// with 3/s layers but at least 3, design A of tests/law.rs (2, 2, 2
    /// and 3 layers) moved by 5.5 pm from s = 1 to 0.71 against a bound of
    /// 5.3 pm at 1 mN.
    pub fn layers(&self) -> usize {
        let c = LAYERS_AT_DEFAULT_LENGTH * (self.length / DEFAULT_LENGTH_M).sqrt();
        (0..=self.ladder_index()).fold(0, |prev, k| {
            let n = (c * 2f64.powf(k as f64 / 2.0) / 2.0).floor() as usize;
            n.max(prev + 1)
        })
    }

    /// The halfcyl.geo parameters.
    pub fn request(&self) -> MeshRequest {
        let nz = self.layers() as f64;
        let wc = (STRIP_OVER_R * self.radius).max(4.0 * self.plateau());
        let p: Vec<(&str, f64)> = vec![
            ("r", self.radius),
            ("a", self.length),
            ("wc", wc),
            ("hci", self.h_inner()),
            ("ke", self.ke()),
            ("hc", self.h_outer()),
            ("dc", self.plateau()),
            ("g", self.scale * GROWTH),
            ("hf", self.scale * FAR_OVER_R * self.radius),
            ("nz", nz),
            ("zratio", 8.0),
        ];
        MeshRequest {
            scene: self.scene,
            order: 2,
            params: p
                .into_iter()
                .map(|(k, v)| (k.to_string(), format!("{v:.6e}")))
                .collect(),
        }
    }
}

/// The halfcyl.geo scene of a request: the quarter models where x = 0 and
/// z = 0 are mirror planes of the material, else the full pair; the
/// symmetric set-up needs the quarter.
pub fn scene_kind(req: &LawRequest) -> Result<SceneKind, LawError> {
    let quarter = req.quarter_valid()?;
    match (req.setup, quarter) {
        (Setup::TwoBody, true) => Ok(SceneKind::PairQuarter),
        (Setup::TwoBody, false) => Ok(SceneKind::Pair),
        (Setup::Symmetric, true) => Ok(SceneKind::PlaneQuarter),
        (Setup::Symmetric, false) => Err(LawError::Invalid {
            flag: "--setup".into(),
            value: "symmetric".into(),
            expected: "two-body: the planes x = 0 and z = 0 are not mirror planes of this crystal, so only the full pair is valid".into(),
        }),
    }
}

fn fix(group: &str, c: &[&str]) -> FixSpec {
    FixSpec {
        group: group.into(),
        components: c.iter().map(|s| s.to_string()).collect(),
        value: None,
    }
}

fn material_spec(m: &MaterialChoice) -> MaterialSpec {
    match m {
        MaterialChoice::Isotropic {
            youngs_modulus_pa,
            poisson_ratio,
        } => MaterialSpec::isotropic(*youngs_modulus_pa, *poisson_ratio),
        MaterialChoice::Cubic {
            constants,
            orientation,
        } => {
            let f = |v: [i64; 3]| v.map(|x| x as f64);
            MaterialSpec {
                kind: Some("cubic".into()),
                c11: Some(constants.c11()),
                c12: Some(constants.c12()),
                c44: Some(constants.c44()),
                crystal_x: Some(f(orientation.x())),
                crystal_y: Some(f(orientation.y())),
                ..Default::default()
            }
        }
    }
}

/// The scene of a design on `mesh` (absolute path), as the committed
/// scenes build it: the paper's ANSYS set-up (body A's flat face fixed,
/// body B's loaded by a uniform traction; the deflection is the approach
/// of the two flat faces), its quarter with symmetry planes, or body B on
/// the symmetry plane with twice its approach. The load is 1 N in all
/// (scaled to each force).
pub fn scene(req: &LawRequest, kind: SceneKind, mesh: &Path) -> Scene {
    let (r, a) = (req.radius_m, req.length_m);
    let quarter = kind != SceneKind::Pair;
    let sf = if quarter { 4.0 } else { 1.0 };
    let mut fixes = Vec::new();
    let mut supports = Vec::new();
    let mut contact = ContactSpec {
        slave: "contact_b".into(),
        master: Some("contact_a".into()),
        rigid_plane: None,
        enforcement: Some("exact".into()),
        penalty_factor: None,
        penetration_tolerance: None,
        max_iterations: None,
        candidate_gap: None,
        condensation: None,
    };
    let mut deflection = DeflectionSpec {
        group: "load_b".into(),
        reference: Some("fixed_a".into()),
        multiplier: None,
        centre: Some([0.0, r, 0.0]),
    };
    match kind {
        SceneKind::PairQuarter => {
            fixes.push(fix("fixed_a", &["x", "y", "z"]));
            for g in ["sym_x_a", "sym_x_b"] {
                fixes.push(fix(g, &["x"]));
            }
            for g in ["sym_z_a", "sym_z_b"] {
                fixes.push(fix(g, &["z"]));
            }
        }
        SceneKind::PlaneQuarter => {
            fixes.push(fix("sym_x_b", &["x"]));
            fixes.push(fix("sym_z_b", &["z"]));
            contact.master = None;
            contact.rigid_plane = Some(PlaneSpec {
                point: [0.0; 3],
                normal: [0.0, 1.0, 0.0],
            });
            deflection.reference = None;
            deflection.multiplier = Some(2.0);
        }
        SceneKind::Pair => {
            fixes.push(fix("fixed_a", &["x", "y", "z"]));
            // The full pair's statically determinate support (scenes/pair.toml).
            let s = |group: &str, near: [f64; 3], c: &[&str]| SupportSpec {
                group: group.into(),
                near,
                components: c.iter().map(|x| x.to_string()).collect(),
            };
            supports.push(s("load_b", [0.0, r, 0.0], &["x", "z"]));
            supports.push(s("load_b", [0.0, r, 0.5 * a], &["x"]));
            let c45 = std::f64::consts::FRAC_1_SQRT_2 * r;
            supports.push(s("curved_b", [c45, r - c45, 0.0], &["x"]));
        }
    }
    Scene {
        mesh: mesh.display().to_string(),
        material: material_spec(&req.material),
        fix: fixes,
        load: vec![LoadSpec {
            group: "load_b".into(),
            force: Some([0.0, -1.0 / sf, 0.0]),
            pressure: None,
        }],
        output: OutputSpec {
            mean_displacement: Vec::new(),
            half_width: Some(HalfWidthSpec {
                along: "z".into(),
                across: "x".into(),
                line: 0.0,
                at: 0.0,
            }),
            deflection: Some(deflection),
        },
        solver: SolverSpec::default(),
        symmetry_factor: Some(sf),
        contact: vec![contact],
        support: supports,
        geometry: Some(GeometrySpec {
            radius: r,
            length: a,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(scale: f64, length: f64) -> DesignMesh {
        DesignMesh {
            scale,
            b_min: 36e-9,
            b_max: 355e-9,
            radius: 40e-6,
            length,
            scene: SceneKind::PairQuarter,
        }
    }

    /// Goal: the layer law of [`DesignMesh::layers`] as documented: the
    /// paper's design has 1, 2, 3, 4, 6, 8 layers on the first six levels,
    /// and every design gains at least one layer per level (short, the
    /// paper's, long), so that each step refines along the axis. Integer
    /// counts: exact.
    #[test]
    fn layers_grow_on_every_level() {
        let paper: Vec<usize> = (0..6)
            .map(|k| mesh(crate::law::certify::ladder(k), DEFAULT_LENGTH_M).layers())
            .collect();
        assert_eq!(paper, [1, 2, 3, 4, 6, 8]);
        // Scales off the ladder's range stay finite: s ≥ 2 is level 0,
        // 0 and NaN (refused by `certify`) do not loop without end.
        assert_eq!(mesh(3.0, DEFAULT_LENGTH_M).ladder_index(), 0);
        assert_eq!(mesh(0.0, DEFAULT_LENGTH_M).ladder_index(), MAX_LADDER_INDEX);
        assert_eq!(mesh(f64::NAN, DEFAULT_LENGTH_M).ladder_index(), 0);
        for length in [5e-6, 10e-6, 15e-6, DEFAULT_LENGTH_M, 100e-6] {
            let n: Vec<usize> = (0..7)
                .map(|k| mesh(crate::law::certify::ladder(k), length).layers())
                .collect();
            assert!(n[0] >= 1, "a = {length:e} m: {n:?}");
            assert!(n.windows(2).all(|w| w[1] > w[0]), "a = {length:e} m: {n:?}");
            for (k, &nk) in n.iter().enumerate() {
                assert_eq!(
                    mesh(crate::law::certify::ladder(k), length).ladder_index(),
                    k
                );
                let c = LAYERS_AT_DEFAULT_LENGTH * (length / DEFAULT_LENGTH_M).sqrt();
                let law = (c / crate::law::certify::ladder(k)).floor() as usize;
                assert!(
                    nk >= law,
                    "a = {length:e} m, k = {k}: {nk} below c/s = {law}"
                );
            }
        }
    }
}
