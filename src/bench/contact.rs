//! Contact against elasticity on the same mesh (issue 16, target 1): one
//! exact contact load of the default scene (pair-quarter, its committed
//! TET10 mesh) against the elasticity solve of that mesh with both bodies
//! held (body B clamped on its loaded face and loaded on its contact
//! surface instead of touching). Each is a whole `scene::run`: assembly, analysis, factorisation
//! and the solve (for contact: the condensed system from one pruned
//! forward solve, and its active-set loop). The two run next to each
//! other, in alternating order, so that the machine's load affects both
//! alike; the figure is the ratio per pair. A third run in each set condenses the contact rows by
//! the other method (their DOFs ordered last, the factor's trailing
//! block), so both are measured against the same baseline.

use std::time::Instant;

use anyhow::Context;

use crate::scene::{self, FixSpec, LoadedScene};

/// One pair of runs: wall times, s.
#[derive(Clone, Debug)]
pub struct Pair {
    /// The contact load.
    pub contact_s: f64,
    /// The contact load with the candidates' DOFs ordered last
    /// ([`fem::contact::Condensation::TrailingBlock`]).
    pub trailing_s: f64,
    /// The elasticity solve.
    pub elasticity_s: f64,
    /// The contact run's phases (assembly, analysis, factorisation,
    /// condensed, solve), s.
    pub contact_phases: Vec<(String, f64)>,
    /// The trailing-block contact run's phases, s.
    pub trailing_phases: Vec<(String, f64)>,
    /// The elasticity run's phases, s.
    pub elasticity_phases: Vec<(String, f64)>,
    /// Nonzeros of the Cholesky factor: contact, trailing block,
    /// elasticity.
    pub factor_nnz: [usize; 3],
}

/// The comparison.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Free DOFs of the contact scene.
    pub free_dofs: usize,
    /// The pairs, in run order.
    pub pairs: Vec<Pair>,
}

/// The elasticity twin of a contact scene: no contact pair; the loaded
/// bodies are clamped on their loaded faces and carry the same loads on
/// their contact (slave) surface instead, so that the mesh, and all but
/// the few DOFs of the coarse loaded faces, stay free.
pub(super) fn held(ls: &LoadedScene) -> anyhow::Result<LoadedScene> {
    let mut sc = ls.scene.clone();
    let slave = sc
        .contact
        .first()
        .context("the bench scene has a contact pair")?
        .slave
        .clone();
    sc.contact.clear();
    sc.output.half_width = None;
    for l in sc.load.iter_mut() {
        sc.fix.push(FixSpec {
            group: l.group.clone(),
            components: ["x", "y", "z"].iter().map(|s| s.to_string()).collect(),
            value: None,
        });
        l.group = slave.clone();
    }
    sc.mesh = ls.mesh_path.display().to_string();
    Ok(scene::from_scene(sc, &ls.path)?)
}

/// A whole run: wall time, s; phases, s; free DOFs; nnz(L).
type Timed = (f64, Vec<(String, f64)>, usize, usize);

fn timed(ls: &LoadedScene) -> anyhow::Result<Timed> {
    let t = Instant::now();
    let (r, _) = scene::run(ls)?;
    let dt = t.elapsed().as_secs_f64();
    Ok((
        dt,
        r.timings_s.into_iter().collect(),
        r.free_dofs,
        r.factor_nnz,
    ))
}

/// The contact scene with the condensation of the candidates' trailing
/// block (their DOFs ordered last) instead of the default forward solve.
fn trailing(ls: &LoadedScene) -> anyhow::Result<LoadedScene> {
    let mut sc = ls.scene.clone();
    for c in sc.contact.iter_mut() {
        c.condensation = Some("trailing-block".into());
    }
    sc.mesh = ls.mesh_path.display().to_string();
    Ok(scene::from_scene(sc, &ls.path)?)
}

/// Runs `pairs` interleaved triples on the default scene: contact with
/// the default condensation and elasticity, next to each other in
/// alternating order, then contact with the trailing block.
pub fn compare(pairs: usize) -> anyhow::Result<Comparison> {
    let path = crate::study::scene_path("pair-quarter")?;
    let ls = crate::study::load_scene_with(&path, &Default::default())?;
    let el = held(&ls)?;
    let tb = trailing(&ls)?;
    let mut out = Vec::new();
    let mut free_dofs = 0;
    for i in 0..pairs {
        // The two compared runs are neighbours in time, in alternating
        // order (the load of the shared host drifts over tens of seconds,
        // and a run's fresh memory can depend on the run before it); the
        // trailing block follows them.
        let ((contact_s, contact_phases, n, nc), (elasticity_s, elasticity_phases, _, ne)) =
            if i % 2 == 0 {
                let c = timed(&ls)?;
                (c, timed(&el)?)
            } else {
                let e = timed(&el)?;
                (timed(&ls)?, e)
            };
        let (trailing_s, trailing_phases, _, nt) = timed(&tb)?;
        free_dofs = n;
        out.push(Pair {
            contact_s,
            trailing_s,
            elasticity_s,
            contact_phases,
            trailing_phases,
            elasticity_phases,
            factor_nnz: [nc, nt, ne],
        });
    }
    Ok(Comparison {
        free_dofs,
        pairs: out,
    })
}

/// Median, smallest and largest of `v`.
fn spread(mut v: Vec<f64>) -> Option<(f64, f64, f64)> {
    v.sort_by(|a, b| a.total_cmp(b));
    Some((*v.get(v.len() / 2)?, v[0], v[v.len() - 1]))
}

/// Prints the pairs and the median ratios.
pub fn print(c: &Comparison) {
    println!(
        "Contact against elasticity (pair-quarter TET10, {} free DOFs, one exact contact load against the same mesh with both bodies held; whole runs):",
        c.free_dofs
    );
    let phases = |v: &[(String, f64)]| {
        v.iter()
            .map(|(k, t)| format!("{k} {t:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(p) = c.pairs.first() {
        println!(
            "  nnz(L): contact {:.1}M, trailing block {:.1}M, elasticity {:.1}M",
            p.factor_nnz[0] as f64 / 1e6,
            p.factor_nnz[1] as f64 / 1e6,
            p.factor_nnz[2] as f64 / 1e6
        );
    }
    for (i, p) in c.pairs.iter().enumerate() {
        println!(
            "  run {}: contact {:.2} s ({}); contact, trailing block {:.2} s ({}); elasticity {:.2} s ({}): ratios {:.2} and {:.2}",
            i + 1,
            p.contact_s,
            phases(&p.contact_phases),
            p.trailing_s,
            phases(&p.trailing_phases),
            p.elasticity_s,
            phases(&p.elasticity_phases),
            p.contact_s / p.elasticity_s,
            p.trailing_s / p.elasticity_s,
        );
    }
    let ratio =
        |f: fn(&Pair) -> f64| spread(c.pairs.iter().map(|p| f(p) / p.elasticity_s).collect());
    if let Some((m, lo, hi)) = ratio(|p| p.contact_s) {
        println!(
            "  contact / elasticity: median {m:.2} over {} runs (range {lo:.2}-{hi:.2}; issue 16 asks at most 1.3)",
            c.pairs.len()
        );
    }
    if let Some((m, lo, hi)) = ratio(|p| p.trailing_s) {
        println!(
            "  contact with the trailing block / elasticity: median {m:.2} (range {lo:.2}-{hi:.2})"
        );
    }
}

/// One load sweep solved both ways on the same factorised model: wall
/// times, s.
#[derive(Clone, Debug)]
pub struct SweepPair {
    /// The loads one after the other (`solve_total_force`).
    pub one_by_one_s: f64,
    /// The loads as one batch (`solve_total_forces`).
    pub batched_s: f64,
    /// Largest |δ_batch − δ_single|/δ over the loads.
    pub max_rel_diff: f64,
}

/// A load sweep of the default scene (the Fig. 9 forces and their
/// tangent loads F(1 ± 1%), as `law` solves them), one by one against
/// batched, in `pairs` interleaved pairs on one factorisation.
pub fn sweep(pairs: usize) -> anyhow::Result<(usize, usize, Vec<SweepPair>)> {
    let path = crate::study::scene_path("pair-quarter")?;
    let ls = crate::study::load_scene_with(&path, &Default::default())?;
    let step = crate::law::certify::TANGENT_STEP;
    let loads: Vec<f64> = crate::fig9::DEFAULT_FORCES_N
        .iter()
        .flat_map(|&f| [f * (1.0 - step), f, f * (1.0 + step)])
        .collect();
    let fmax = loads.iter().cloned().fold(0.0, f64::max);
    let mut model = scene::contact_model_for(&ls, Some(fmax))?;
    let defl = |u: &[f64]| -> anyhow::Result<f64> {
        scene::deflection(&ls, u)?.context("the default scene has a deflection")
    };
    let mut out = Vec::new();
    for _ in 0..pairs {
        model.solver.reset_active_set();
        let t = Instant::now();
        let mut single = Vec::new();
        for &f in &loads {
            single.push(defl(&model.solve_total_force(&ls, f)?.u)?);
        }
        let one_by_one_s = t.elapsed().as_secs_f64();
        model.solver.reset_active_set();
        let t = Instant::now();
        let batch = model.solve_total_forces(&ls, &loads)?;
        let batched_s = t.elapsed().as_secs_f64();
        let mut max_rel_diff = 0.0f64;
        for (d1, r) in single.iter().zip(&batch) {
            max_rel_diff = max_rel_diff.max((defl(&r.u)? - d1).abs() / d1.abs());
        }
        out.push(SweepPair {
            one_by_one_s,
            batched_s,
            max_rel_diff,
        });
    }
    Ok((model.solver.n_free(), loads.len(), out))
}

/// Prints the sweep pairs and the median ratio.
pub fn print_sweep((free_dofs, loads, pairs): &(usize, usize, Vec<SweepPair>)) {
    println!(
        "Load sweep on one factorisation (pair-quarter TET10, {free_dofs} free DOFs, {loads} exact loads: the Fig. 9 forces and their tangent loads), one by one against batched recovery solves:"
    );
    let mut ratios = Vec::new();
    for (i, p) in pairs.iter().enumerate() {
        let r = p.one_by_one_s / p.batched_s;
        ratios.push(r);
        println!(
            "  pair {}: one by one {:.2} s, batched {:.2} s: {r:.2}x; largest deflection difference {:.1e}",
            i + 1,
            p.one_by_one_s,
            p.batched_s,
            p.max_rel_diff
        );
    }
    ratios.sort_by(|a, b| a.total_cmp(b));
    if let Some(m) = ratios.get(ratios.len() / 2) {
        println!(
            "  batched speed-up: median {m:.2}x over {} pairs (range {:.2}-{:.2})",
            ratios.len(),
            ratios[0],
            ratios[ratios.len() - 1]
        );
    }
}
