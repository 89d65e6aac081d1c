//! The plan of a run: which configurations the full and the quick run
//! solve (mesh families, forces, enforcements, lengths), and solving them
//! in the report's order ([`solve_all`], through the `--reuse` cache).

use std::collections::BTreeMap;

use super::cache::{Cache, LengthLaw};
use crate::law::{LawRequest, MaterialChoice, Setup};
use crate::study::{self, Config, MeshSpec, Record, SceneKind, DEFAULT_LENGTH_M};
use fem::contact::Enforcement;

/// Forces of the convergence study, N.
pub const CONVERGENCE_FORCES_N: [f64; 3] = [0.5e-3, 5e-3, 10e-3];
/// Lengths of the length study, m.
pub const STUDY_LENGTHS_M: [f64; 4] = [10e-6, 25e-6, 50e-6, 100e-6];
/// Young's modulus of the scenes, Pa (for the analytical laws).
pub const YOUNGS_MODULUS_PA: f64 = 169e9;
/// Poisson's ratio of the scenes.
pub const POISSON_RATIO: f64 = 0.22;
/// Radius of both cylinders, m.
pub const RADIUS_M: f64 = 40e-6;

/// A TET10 configuration (most of the studies).
pub fn tet10(scene: SceneKind, mesh: MeshSpec, length_m: f64) -> Config {
    Config {
        scene,
        order: 2,
        mesh,
        length_m,
    }
}

/// What a run does (full or quick).
pub struct Plan {
    /// The CI-sized run.
    pub quick: bool,
    /// Graded TET10 levels (s).
    pub tet10_s: Vec<f64>,
    /// Graded TET4 levels (s).
    pub tet4_s: Vec<f64>,
    /// Graded levels of the full pair (s).
    pub pair_s: Vec<f64>,
    /// Isotropic meshes (h_c, m).
    pub iso_hc: Vec<f64>,
    /// Plateau meshes (h_c m, g) of pair-quarter and plane-quarter TET10,
    /// coarse to fine; empty in the quick run.
    pub plateau: Vec<(f64, f64)>,
    /// The plateau reference (members of `plateau`): the base's coarser h_c
    /// neighbour, the base level, its finer h_c neighbour, its coarser g
    /// neighbour, its finer g neighbour.
    pub plateau_ref: [(f64, f64); 5],
    /// The 0.5 mN reference meshes (h_c m, g), plateau radius
    /// [`study::SMALL_PLATEAU_RADIUS_M`], solved at 0.5 mN only, in the
    /// order of `plateau_ref` (every mesh is a reference level); None in
    /// the quick run.
    pub plateau_small: Option<[(f64, f64); 5]>,
    /// Tiered meshes (inner h_c m, outer h_c m, g) of pair-quarter and
    /// plane-quarter TET10, solved at the three forces (§2); empty in the
    /// quick run.
    pub tiered: Vec<(f64, f64, f64)>,
    /// Uniform pair-quarter meshes (h_u, m).
    pub uniform_hu: Vec<f64>,
    /// The ANSYS-like full pair's uniform size, m.
    pub ansys_hu: f64,
    /// The graded level that also solves penalty and augmented.
    pub penalty_s: f64,
    /// Tolerance of the length study's certified path (`latchfem law`'s
    /// bound at every force, relative).
    pub law_tol: f64,
    /// Finest size scale the length study's path may reach.
    pub law_min_scale: f64,
    /// §2: tolerances of the certified path of `latchfem fig9` (the
    /// paper's design, its 8 forces, its own mesh family).
    pub fig9_tols: Vec<f64>,
    /// Richardson error estimate allowed for the reference, relative.
    pub ref_tol: f64,
    /// Allowed estimate of the default length at the Fig. 9 forces,
    /// relative.
    pub length_tol: f64,
}

impl Plan {
    /// The full (`quick` false) or the CI-sized plan.
    pub fn new(quick: bool) -> Self {
        if quick {
            Plan {
                quick,
                tet10_s: vec![4.0, 3.175, 2.52, 2.0],
                tet4_s: vec![4.0, 3.175, 2.52, 2.0],
                pair_s: vec![4.0],
                iso_hc: vec![],
                plateau: vec![],
                plateau_ref: [(0.0, 0.0); 5],
                plateau_small: None,
                tiered: vec![],
                uniform_hu: vec![4e-6],
                ansys_hu: 4e-6,
                penalty_s: 2.52,
                // Three levels (s = 2, 1.41, 1) exercise the path.
                law_tol: 0.05,
                law_min_scale: 1.0,
                // The default path of `fig9` (committed meshes).
                fig9_tols: vec![1e-2],
                ref_tol: 0.05,
                length_tol: 0.05,
            }
        } else {
            Plan {
                quick,
                tet10_s: vec![2.52, 2.0, 1.587, 1.26, 1.0, 0.794],
                tet4_s: vec![2.52, 2.0, 1.587, 1.26, 1.0, 0.794, 0.63, 0.5],
                pair_s: vec![2.52, 2.0],
                iso_hc: vec![100e-9, 50e-9],
                plateau: vec![
                    (56e-9, 0.25),
                    (40e-9, 0.25),
                    (28e-9, 0.25),
                    (20e-9, 0.25),
                    (28e-9, 0.5),
                    (28e-9, 0.125),
                ],
                plateau_ref: [
                    (40e-9, 0.25),
                    (28e-9, 0.25),
                    (20e-9, 0.25),
                    (28e-9, 0.5),
                    (28e-9, 0.125),
                ],
                // h_c and d_c of the 5 mN base scaled by sqrt(0.1), with b.
                plateau_small: Some([
                    (12.6e-9, 0.25),
                    (8.9e-9, 0.25),
                    (6.3e-9, 0.25),
                    (8.9e-9, 0.5),
                    (8.9e-9, 0.125),
                ]),
                tiered: vec![(12.6e-9, 40e-9, 0.25), (12.6e-9, 28e-9, 0.25)],
                uniform_hu: vec![3e-6, 1.83e-6],
                ansys_hu: 1.83e-6,
                penalty_s: 1.0,
                // The target: every row within 0.2%.
                law_tol: 2e-3,
                law_min_scale: 0.5,
                // Issue 16's two sweeps.
                fig9_tols: vec![1e-2, 1e-3],
                ref_tol: 1e-2,
                length_tol: 1e-2,
            }
        }
    }

    /// The graded levels that solve the default length at the Fig. 9
    /// forces: the finest three of §1.
    pub fn default_length_s(&self) -> &[f64] {
        &self.tet10_s[self.tet10_s.len().saturating_sub(3)..]
    }

    /// The scenes with plateau meshes (none in the quick run).
    pub fn plateau_scenes(&self) -> &'static [SceneKind] {
        if self.plateau.is_empty() {
            &[]
        } else {
            &[SceneKind::PairQuarter, SceneKind::PlaneQuarter]
        }
    }
}

/// The other enforcements solved on the penalty level and the ANSYS-like
/// model: penalty factor 1 (× E/h, like FKN = 1) and augmented Lagrangian
/// with FTOLN 0.1.
pub fn extra_enforcements() -> Vec<(String, Enforcement)> {
    vec![
        (
            "penalty 1".to_string(),
            Enforcement::Penalty { factor: 1.0 },
        ),
        (
            "augmented 1, FTOLN 0.1".to_string(),
            Enforcement::Augmented {
                factor: 1.0,
                ftoln: 0.1,
            },
        ),
    ]
}

/// The solved configurations of a run, in solve order, and which study
/// each belongs to (indices into `records`).
#[derive(Default)]
pub struct Solved {
    /// Every record, in solve order (the order of the speed table).
    pub records: Vec<Record>,
    /// §1: per (scene, element) the graded levels, coarse to fine.
    pub families: BTreeMap<(String, String), Vec<usize>>,
    /// §1b: per scene the plateau meshes of `Plan::plateau`.
    pub plateau: BTreeMap<String, Vec<usize>>,
    /// §1b: per scene the 0.5 mN family.
    pub plateau_small: BTreeMap<String, Vec<usize>>,
    /// §3: the full pair's graded levels.
    pub pair: Vec<usize>,
    /// §3: the isotropic meshes.
    pub iso: Vec<usize>,
    /// §3: the uniform pair-quarter meshes.
    pub uniform: Vec<usize>,
    /// §4: the ANSYS-like full pair.
    pub ansys: usize,
    /// §5: per study length its certified law at the Fig. 9 forces.
    pub lengths: Vec<LengthLaw>,
    /// §5: the default length's finest levels at the Fig. 9 forces.
    pub default_length: Vec<usize>,
    /// §2: the certified path of `latchfem fig9` at each of the plan's
    /// `fig9_tols`.
    pub fig9_paths: Vec<LengthLaw>,
}

impl Solved {
    fn add(
        &mut self,
        cache: &Cache,
        cfg: Config,
        forces: &[f64],
        extra: &[(String, Enforcement)],
    ) -> anyhow::Result<usize> {
        self.records.push(cache.solve(&cfg, forces, extra)?);
        Ok(self.records.len() - 1)
    }

    /// The graded pair-quarter TET10 levels of §1.
    pub fn pq_family(&self) -> &[usize] {
        &self.families[&("pair-quarter".to_string(), "TET10".to_string())]
    }

    /// The configurations of the speed table (§2): every record at the
    /// convergence forces and the default length.
    pub fn speed_set(&self) -> Vec<usize> {
        (0..self.records.len())
            .filter(|&i| {
                let r = &self.records[i];
                r.forces_n == CONVERGENCE_FORCES_N
                    && (r.config.length_m - DEFAULT_LENGTH_M).abs() < 1e-12
            })
            .collect()
    }
}

/// Solves (or takes from the cache) every configuration of `plan`, in the
/// order of the report.
pub fn solve_all(plan: &Plan, cache: &Cache) -> anyhow::Result<Solved> {
    let mut s = Solved::default();
    solve_convergence(plan, cache, &mut s)?;
    solve_plateau(plan, cache, &mut s)?;
    solve_scene_needs(plan, cache, &mut s)?;
    solve_lengths(plan, cache, &mut s)?;
    for &t in &plan.fig9_tols {
        s.fig9_paths
            .push(cache.fig9_path(&fig9_request(plan, t, cache.mesh_dir()))?);
    }
    Ok(s)
}

/// §2: the request `latchfem fig9 --tolerance t` certifies: the scenes'
/// design (the paper's) at the Fig. 9 forces, down to the finest scale
/// `fig9` allows.
pub fn fig9_request(plan: &Plan, t: f64, mesh_dir: &std::path::Path) -> LawRequest {
    LawRequest {
        tolerance: t,
        min_scale: crate::fig9::certified::MIN_SCALE,
        ..length_request(plan, DEFAULT_LENGTH_M, mesh_dir)
    }
}

/// §1: the graded families of both quarter scenes, TET10 and TET4.
fn solve_convergence(plan: &Plan, cache: &Cache, s: &mut Solved) -> anyhow::Result<()> {
    let extra_enf = extra_enforcements();
    for scene in [SceneKind::PairQuarter, SceneKind::PlaneQuarter] {
        for order in [2u8, 1] {
            let ss = if order == 2 {
                &plan.tet10_s
            } else {
                &plan.tet4_s
            };
            for &sc in ss {
                let cfg = Config {
                    scene,
                    order,
                    mesh: MeshSpec::Graded { s: sc },
                    length_m: DEFAULT_LENGTH_M,
                };
                let extra: &[(String, Enforcement)] =
                    if scene == SceneKind::PairQuarter && order == 2 && sc == plan.penalty_s {
                        &extra_enf
                    } else {
                        &[]
                    };
                let i = s.add(cache, cfg, &CONVERGENCE_FORCES_N, extra)?;
                s.families
                    .entry((scene.name().to_string(), cfg.element().to_string()))
                    .or_default()
                    .push(i);
            }
        }
    }
    Ok(())
}

/// §1b: per scene the plateau meshes and the 0.5 mN family, then the
/// tiered meshes of both scenes.
fn solve_plateau(plan: &Plan, cache: &Cache, s: &mut Solved) -> anyhow::Result<()> {
    let a0 = DEFAULT_LENGTH_M;
    for &scene in plan.plateau_scenes() {
        let mut idx = Vec::new();
        let dc = study::PLATEAU_RADIUS_M;
        for &(hc, g) in &plan.plateau {
            let cfg = tet10(scene, MeshSpec::Plateau { hc, g, dc }, a0);
            idx.push(s.add(cache, cfg, &CONVERGENCE_FORCES_N, &[])?);
        }
        let ds = study::SMALL_PLATEAU_RADIUS_M;
        let mut idx_small = Vec::new();
        for &(hc, g) in plan.plateau_small.iter().flatten() {
            let cfg = tet10(scene, MeshSpec::Plateau { hc, g, dc: ds }, a0);
            idx_small.push(s.add(cache, cfg, &CONVERGENCE_FORCES_N[..1], &[])?);
        }
        s.plateau.insert(scene.name().to_string(), idx);
        s.plateau_small.insert(scene.name().to_string(), idx_small);
    }
    // Tiered meshes: the 0.5 mN family's inner plateau inside the default
    // one, for the speed table.
    for &scene in plan.plateau_scenes() {
        for &(hci, hc, g) in &plan.tiered {
            let cfg = tet10(scene, MeshSpec::Tiered { hci, hc, g }, a0);
            s.add(cache, cfg, &CONVERGENCE_FORCES_N, &[])?;
        }
    }
    Ok(())
}

/// §3 and §4: the full pair, isotropic and uniform meshes, the ANSYS-like
/// model.
fn solve_scene_needs(plan: &Plan, cache: &Cache, s: &mut Solved) -> anyhow::Result<()> {
    let (a0, f) = (DEFAULT_LENGTH_M, &CONVERGENCE_FORCES_N);
    for &sc in &plan.pair_s {
        let cfg = tet10(SceneKind::Pair, MeshSpec::Graded { s: sc }, a0);
        let i = s.add(cache, cfg, f, &[])?;
        s.pair.push(i);
    }
    for &hc in &plan.iso_hc {
        let cfg = tet10(SceneKind::PairQuarter, MeshSpec::Isotropic { hc }, a0);
        let i = s.add(cache, cfg, f, &[])?;
        s.iso.push(i);
    }
    for &hu in &plan.uniform_hu {
        let cfg = tet10(SceneKind::PairQuarter, MeshSpec::Uniform { hu }, a0);
        let i = s.add(cache, cfg, f, &[])?;
        s.uniform.push(i);
    }
    let ansys = tet10(SceneKind::Pair, MeshSpec::Uniform { hu: plan.ansys_hu }, a0);
    s.ansys = s.add(cache, ansys, f, &extra_enforcements())?;
    Ok(())
}

/// The request of `latchfem law` that certifies one length of the study:
/// the scenes' design (pair-quarter, isotropic) at the Fig. 9 forces.
pub fn length_request(plan: &Plan, length_m: f64, mesh_dir: &std::path::Path) -> LawRequest {
    LawRequest {
        radius_m: RADIUS_M,
        length_m,
        forces_n: crate::fig9::DEFAULT_FORCES_N.to_vec(),
        material: MaterialChoice::Isotropic {
            youngs_modulus_pa: YOUNGS_MODULUS_PA,
            poisson_ratio: POISSON_RATIO,
        },
        tolerance: plan.law_tol,
        setup: Setup::TwoBody,
        gate: None,
        out: mesh_dir.to_path_buf(),
        mesh_dir: mesh_dir.to_path_buf(),
        min_scale: plan.law_min_scale,
    }
}

/// §5: the length study through the certified path of `latchfem law`,
/// then the default length at the Fig. 9 forces.
fn solve_lengths(plan: &Plan, cache: &Cache, s: &mut Solved) -> anyhow::Result<()> {
    let law_forces = crate::fig9::DEFAULT_FORCES_N.to_vec();
    for &a in &STUDY_LENGTHS_M {
        s.lengths
            .push(cache.law(&length_request(plan, a, cache.mesh_dir()))?);
    }
    for &sc in plan.default_length_s() {
        let cfg = tet10(
            SceneKind::PairQuarter,
            MeshSpec::Graded { s: sc },
            DEFAULT_LENGTH_M,
        );
        let i = s.add(cache, cfg, &law_forces, &[])?;
        s.default_length.push(i);
    }
    Ok(())
}
