//! Certifying a design's law: solve levels of its mesh family, coarse to
//! fine, and read each force's error bound off the last three levels
//! ([`level_bound`]) until every bound is below the tolerance, or
//! the next level does not fit (memory) or the finest allowed scale is
//! reached; then say which and what was reached.

use std::time::Instant;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::design::{scene, scene_kind, DesignMesh};
use super::request::LawRequest;
use crate::study::bounds::remaining_change;
use crate::study::ensure;

/// The ladder of size scales: 2·2^(−k/2) (2, 1.41, 1, 0.71, 0.5, …); each
/// step halves the cross-section's element area.
pub fn ladder(k: usize) -> f64 {
    2.0 * 0.5f64.powf(k as f64 / 2.0)
}

/// A progress callback (shared by the levels solved at once).
pub type Progress<'a> = dyn Fn(&str) + Sync + 'a;

/// Relative step of the finite differences of the tangent dF/dδ: the
/// discrete law is smooth between active-set changes, and ±1% keeps the
/// O(ε²) truncation near 1e-4 of the tangent.
pub const TANGENT_STEP: f64 = 0.01;

/// One solved level.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Level {
    /// Size scale (1: the certified law).
    pub scale: f64,
    /// Free DOFs.
    pub free_dofs: usize,
    /// Nonzeros of the Cholesky factor.
    pub factor_nnz: usize,
    /// Operations of its numeric factorisation (None in levels recorded
    /// before it was kept).
    #[serde(default)]
    pub factor_flops: Option<f64>,
    /// Inner size h_ci, m.
    pub h_inner_m: f64,
    /// Outer size h_c, m.
    pub h_outer_m: f64,
    /// Elements across the half-width at each force.
    pub edge_elements: Vec<f64>,
    /// Deflection at each force, m.
    pub deflection_m: Vec<f64>,
    /// The contact solve at each force (active set, penetration, force
    /// balance, FEM half-width at mid-length, iterations).
    pub contact: Vec<ForceSolve>,
    /// Meshing (gmsh) as measured when the mesh was made, s.
    pub meshing_s: f64,
    /// Reading, assembly, analysis, factorisation and the load sweep, s.
    pub solve_s: f64,
    /// `solve_s` by phase (reading the mesh and scene, assembly, analysis,
    /// factorisation, the condensed system, the load sweep), s; empty in
    /// levels recorded before it was kept.
    #[serde(default)]
    pub phases_s: std::collections::BTreeMap<String, f64>,
    /// Peak resident memory of the process after this level, bytes.
    pub peak_rss_bytes: Option<u64>,
    /// The mesh file.
    pub mesh: String,
}

/// One force's solve on a level.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ForceSolve {
    /// The contact block (as in result.json).
    #[serde(flatten)]
    pub summary: crate::scene::ContactResult,
    /// Deflection at the centre of the loaded face, m (None: the scene
    /// has no centre output).
    pub deflection_centre_m: Option<f64>,
    /// This load's share of the level's batched contact solve (the
    /// batch's wall time over its loads, the tangents' included), s.
    pub solve_s: f64,
}

/// Why the refinement stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Stop {
    /// Every bound is below the tolerance.
    Certified,
    /// The next level would not fit the memory available.
    Memory(String),
    /// The finest allowed scale was reached.
    FinestScale(f64),
}

impl Stop {
    /// Why the refinement stopped, in words.
    pub fn describe(&self) -> String {
        match self {
            Stop::Certified => "every bound below the tolerance".into(),
            Stop::Memory(m) => format!("the next level does not fit: {m}"),
            Stop::FinestScale(s) => {
                format!("the finest allowed scale s = {s:.2} reached (--min-scale)")
            }
        }
    }
}

/// The certified answer at the finest level solved.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Certified {
    /// The levels solved, coarse to fine.
    pub levels: Vec<Level>,
    /// Bound of each force's deflection at the finest level, m (None with
    /// fewer than three levels).
    pub bound_m: Vec<Option<f64>>,
    /// Tangent dF/dδ at each force on the finest level, N/m (empty when
    /// the tangents were not asked for: [`certify_deflections`]).
    pub tangent_n_per_m: Vec<f64>,
    /// Why it stopped.
    pub stop: Stop,
    /// Wall time of solving the levels, gmsh apart, s: less than the sum
    /// of their `solve_s`, since the first three are solved at once (None
    /// in answers recorded before it was kept).
    #[serde(default)]
    pub levels_wall_s: Option<f64>,
}

impl Level {
    /// Fewest elements across a half-width over the forces (infinite
    /// with no forces).
    pub fn worst_edge_elements(&self) -> f64 {
        self.edge_elements
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }
}

impl Certified {
    /// Wall time of the levels without gmsh (their reading, assembly,
    /// analysis, factorisation and loads), s: [`Self::levels_wall_s`], or
    /// in answers recorded before it was kept the sum of the levels'
    /// times (they were solved one after the other).
    pub fn levels_s(&self) -> f64 {
        self.levels_wall_s
            .unwrap_or_else(|| self.levels.iter().map(|l| l.solve_s).sum())
    }

    /// The finest level.
    pub fn finest(&self) -> &Level {
        self.levels.last().expect("at least one level")
    }

    /// Largest relative bound over the forces (None: not all bounded).
    pub fn worst_relative(&self) -> Option<f64> {
        let f = self.finest();
        self.bound_m
            .iter()
            .zip(&f.deflection_m)
            .map(|(b, d)| b.map(|b| b / d))
            .try_fold(0.0f64, |m, x| x.map(|x| m.max(x)))
    }
}

/// Bounds of the finest of three or more levels (None for each force with
/// fewer levels), m.
pub fn bounds(levels: &[Level]) -> Vec<Option<f64>> {
    let n = levels.last().map(|l| l.deflection_m.len()).unwrap_or(0);
    if levels.len() < 3 {
        return vec![None; n];
    }
    let [c, b, f] = [
        &levels[levels.len() - 3],
        &levels[levels.len() - 2],
        &levels[levels.len() - 1],
    ];
    (0..n)
        .map(|i| {
            Some(level_bound(
                c.deflection_m[i],
                b.deflection_m[i],
                f.deflection_m[i],
            ))
        })
        .collect()
}

/// Error bound of the finest of three levels' values (`coarse`, `base`,
/// `fine`, m): the remaining change of a geometric sequence
/// ([`remaining_change`]), but never less than the larger of the last two
/// changes. The floor is measured, not assumed: on design A of
/// tests/law.rs (r = 25 µm, a = 10 µm, 3 mN) the changes from s = 2 to
/// 0.71 were +5.9, +1.9 and +3.1 pm, so the levels are not yet geometric
/// (the contact edge crosses element boundaries differently on each) and
/// the last change alone (1.9 pm) did not contain the next (3.1 pm).
pub fn level_bound(coarse: f64, base: f64, fine: f64) -> f64 {
    let (d1, d2) = ((base - coarse).abs(), (fine - base).abs());
    remaining_change(coarse, base, fine).max(d1).max(d2)
}

/// The mesh file of a level: from the cache, or made by gmsh. Returns
/// the path and the meshing time measured when it was made, s.
fn level_file(
    req: &LawRequest,
    mesh: &DesignMesh,
    progress: &Progress<'_>,
) -> anyhow::Result<(std::path::PathBuf, f64)> {
    let mreq = mesh.request();
    let cached = crate::study::mesh_cache::find(&mreq, &req.mesh_dir)?.is_some();
    progress(&format!(
        "{} s = {:.2}",
        if cached {
            "cached mesh"
        } else {
            "meshing (gmsh)"
        },
        mesh.scale
    ));
    ensure(
        &mreq,
        &req.mesh_dir,
        &format!("level s = {:.3}", mesh.scale),
    )
}

/// Solves one level (its mesh file `path`, made in `meshing_s`) at the
/// forces and, with `tangents`, at F(1 ± ε) for the tangent (solves
/// only: one factorisation per level). Returns the level and the
/// tangents (empty without `tangents`).
fn solve_level(
    req: &LawRequest,
    mesh: &DesignMesh,
    (path, meshing_s): (std::path::PathBuf, f64),
    tangents: bool,
    progress: &Progress<'_>,
) -> anyhow::Result<(Level, Vec<f64>)> {
    let t = Instant::now();
    let path = std::fs::canonicalize(&path).with_context(|| format!("mesh {}", path.display()))?;
    let sc = scene(req, mesh.scene, &path);
    let ls = crate::scene::from_scene(sc, &path)?;
    let reading = t.elapsed().as_secs_f64();
    let fmax = req.forces_n.iter().cloned().fold(0.0, f64::max) * (1.0 + TANGENT_STEP);
    progress(&format!("factorising s = {:.2}", mesh.scale));
    let mut model = crate::scene::contact_model_for(&ls, Some(fmax))
        .with_context(|| format!("building the contact model of level s = {:.3}", mesh.scale))?;
    // Every force (with `tangents`, between its F(1 − ε) and F(1 + ε)),
    // in ascending order (each load warm-starts from the one before),
    // solved as one batch.
    let per = if tangents { 3 } else { 1 };
    let loads: Vec<f64> = if tangents {
        req.forces_n
            .iter()
            .flat_map(|&f| [f * (1.0 - TANGENT_STEP), f, f * (1.0 + TANGENT_STEP)])
            .collect()
    } else {
        req.forces_n.clone()
    };
    progress(&format!(
        "s = {:.2}: {} loads ({} forces{})",
        mesh.scale,
        loads.len(),
        req.forces_n.len(),
        if tangents { " and their tangents" } else { "" }
    ));
    let t_sweep = Instant::now();
    let solved = model.solve_total_forces(&ls, &loads)?;
    let sweep = t_sweep.elapsed().as_secs_f64();
    let mut d = Vec::new();
    let mut solves = Vec::new();
    let mut tan = Vec::new();
    for (k, &f) in req.forces_n.iter().enumerate() {
        let mine = &solved[per * k..per * k + per];
        let mut dk = Vec::with_capacity(per);
        for r in mine {
            dk.push(
                crate::scene::deflection(&ls, &r.u)?
                    .context("the design scene has a deflection")?,
            );
        }
        let r = &mine[per / 2];
        solves.push(ForceSolve {
            deflection_centre_m: crate::scene::centre_deflection(&ls, &r.u)?,
            summary: r.summary.clone(),
            solve_s: r.time_s,
        });
        d.push(dk[per / 2]);
        if tangents {
            tan.push(2.0 * TANGENT_STEP * f / (dk[2] - dk[0]));
        }
    }
    drop(solved);
    let elastic = super::design::contact_elastic(&req.material)?;
    let edge = req
        .forces_n
        .iter()
        .map(|&f| {
            super::design::half_width(&elastic, req.radius_m, req.length_m, f)
                .map(|b| mesh.edge_elements(b))
        })
        .collect::<Result<Vec<f64>, _>>()?;
    let level = Level {
        scale: mesh.scale,
        free_dofs: model.solver.n_free(),
        factor_nnz: model.solver.stats().nnz_l,
        factor_flops: Some(model.solver.stats().flops),
        h_inner_m: mesh.h_inner(),
        h_outer_m: mesh.h_outer(),
        edge_elements: edge,
        deflection_m: d,
        contact: solves,
        meshing_s,
        solve_s: t.elapsed().as_secs_f64(),
        phases_s: [
            ("reading", reading),
            ("assembly", model.timings.assembly),
            ("analysis", model.timings.analysis),
            ("factorisation", model.timings.factorisation),
            ("condensed", model.timings.condensed),
            ("sweep", sweep),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        peak_rss_bytes: crate::sysinfo::peak_memory_bytes(),
        mesh: path.display().to_string(),
    };
    Ok((level, tan))
}

/// Solves levels until the bounds meet the tolerance (or cannot), with
/// the tangent dF/dδ at every force (three loads per force).
pub fn certify(req: &LawRequest, progress: &Progress<'_>) -> anyhow::Result<Certified> {
    certify_levels(req, true, progress)
}

/// [`certify`] without the tangents: one load per force, for callers
/// that use only the deflections and their bounds (`latchfem fig9`). The
/// deflections and bounds are the same as [`certify`]'s to the contact
/// solver's tolerance: each load's active set is converged, whatever load
/// it started from.
pub fn certify_deflections(req: &LawRequest, progress: &Progress<'_>) -> anyhow::Result<Certified> {
    certify_levels(req, false, progress)
}

/// The mesh of the level of size scale `scale` of `req`'s family: the
/// size law of [`super::design`] for its smallest and largest Hertz
/// half-widths.
pub fn level_mesh(req: &LawRequest, scale: f64) -> Result<DesignMesh, super::LawError> {
    let elastic = super::design::contact_elastic(&req.material)?;
    let bs: Vec<f64> = req
        .forces_n
        .iter()
        .map(|&f| super::design::half_width(&elastic, req.radius_m, req.length_m, f))
        .collect::<Result<_, _>>()?;
    Ok(DesignMesh {
        scale,
        b_min: bs.iter().cloned().fold(f64::INFINITY, f64::min),
        b_max: bs.iter().cloned().fold(0.0, f64::max),
        radius: req.radius_m,
        length: req.length_m,
        scene: scene_kind(req)?,
    })
}

fn certify_levels(
    req: &LawRequest,
    tangents: bool,
    progress: &Progress<'_>,
) -> anyhow::Result<Certified> {
    if !(req.min_scale > 0.0 && req.min_scale <= ladder(0)) {
        // Callers that skip LawRequest::validate get the same typed error
        // instead of an empty ladder.
        return Err(super::request::LawError::Invalid {
            flag: "--min-scale".into(),
            value: req.min_scale.to_string(),
            expected: format!("a size scale in (0, {}]", ladder(0)),
        }
        .into());
    }
    let family = level_mesh(req, ladder(0))?;
    let mesh_at = |scale: f64| DesignMesh { scale, ..family };
    let in_range = |k: usize| ladder(k) >= req.min_scale * (1.0 - 1e-9);
    let mut levels: Vec<Level> = Vec::new();
    let mut tangent = Vec::new();
    let mut wall_s = 0.0;
    let mut k = 0;
    if in_range(2) {
        // Every certificate reads at least three levels: their meshes
        // first (gmsh is timed apart), then the finest solved beside the
        // two coarser ones, which take about a third of its time, so that
        // each fills the cores the other leaves idle (the ordering, the
        // condensed system, the load sweep). Measured on the 1% `fig9`
        // path (2026-12-24, interleaved runs on the AMD host): 2.17-2.22 s
        // against 2.36-2.56 s one level after the other (4 pairs, a busy
        // host), and 1.68-1.79 s against 1.77-2.09 s (3 pairs, before the
        // corner-graph ordering).
        let files = (0..3)
            .map(|k| level_file(req, &mesh_at(ladder(k)), progress))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut files = files.into_iter();
        let (f0, f1, f2) = (
            files.next().expect("three"),
            files.next().expect("three"),
            files.next().expect("three"),
        );
        let t = Instant::now();
        let (fine, coarse) = rayon::join(
            || solve_level(req, &mesh_at(ladder(2)), f2, tangents, progress),
            || -> anyhow::Result<_> {
                let a = solve_level(req, &mesh_at(ladder(0)), f0, tangents, progress)?;
                Ok((
                    a,
                    solve_level(req, &mesh_at(ladder(1)), f1, tangents, progress)?,
                ))
            },
        );
        wall_s += t.elapsed().as_secs_f64();
        let (((l0, _), (l1, _)), (l2, t2)) = (coarse?, fine?);
        levels.extend([l0, l1, l2]);
        tangent = t2;
        k = 3;
    }
    let certified = |levels: &[Level]| {
        bounds(levels)
            .iter()
            .zip(&levels.last().expect("a level").deflection_m)
            .all(|(b, d)| b.is_some_and(|b| b <= req.tolerance * d))
    };
    let stop = loop {
        if !levels.is_empty() && certified(&levels) {
            break Stop::Certified;
        }
        if !in_range(k) {
            break Stop::FinestScale(ladder(k - 1));
        }
        let mesh = mesh_at(ladder(k));
        let file = level_file(req, &mesh, progress)?;
        let t = Instant::now();
        let solved = solve_level(req, &mesh, file, tangents, progress);
        wall_s += t.elapsed().as_secs_f64();
        match solved {
            Ok((l, t)) => {
                levels.push(l);
                tangent = t;
            }
            Err(e) => match e.downcast_ref::<fem::FemError>() {
                Some(fe @ fem::FemError::FactorTooLarge { .. }) if levels.len() >= 3 => {
                    break Stop::Memory(fe.to_string())
                }
                _ => return Err(e),
            },
        }
        k += 1;
    };
    Ok(Certified {
        levels_wall_s: Some(wall_s),
        bound_m: bounds(&levels),
        levels,
        tangent_n_per_m: tangent,
        stop,
    })
}
