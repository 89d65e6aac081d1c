//! `latchfem fig9`: the paper's Fig. 9 study. The force-deflection curve of
//! the half-cylinder contact solved by our FEM, against Puttock-Thwaite's
//! Eq. (3), Johnson's plane-strain approach of centres, and the linear
//! k_c = 5.57e5 N/m of the dynamic model; the Hertz half-width against the
//! FEM's.
//!
//! Two paths:
//! - by default the paper's design goes through the certified path of
//!   `latchfem law` ([`certified`]): levels of the design's mesh family
//!   until every force's deflection bound (`deflection_error_m`) is below
//!   `--tolerance`;
//! - with `--scene`, `--mesh`, `--enforcement` or `--penalty-factor`, one
//!   scene is solved on one mesh, with no bound (`deflection_error_m`
//!   empty).
//!
//! Each model is factorised once; every force of the sweep reuses the
//! factorisation and the condensed contact system (small strain, fixed
//! geometry: only the contact set changes with the load).

pub mod certified;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::Serialize;

use crate::contact_law::{self, PuttockThwaite, PAPER_CONTACT_STIFFNESS_N_PER_M};
use crate::plot::{Axis, Chart, Series};
use crate::scene::{self, LoadedScene};
use crate::study;

/// Default forces of the sweep, N (total, physical).
pub const DEFAULT_FORCES_N: [f64; 8] = [0.1e-3, 0.5e-3, 1e-3, 2e-3, 3e-3, 5e-3, 7.5e-3, 10e-3];

/// Reference force of the paper's secant, N.
pub const REFERENCE_FORCE_N: f64 = 5e-3;

/// What `latchfem fig9` solves and where it writes (the CLI builds it
/// from its flags, tests and campaigns directly).
#[derive(Debug, Clone)]
pub struct Fig9Options {
    /// Scene: "pair-quarter", "plane-quarter", "pair", or a path to a
    /// scene file (None: the certified path on the paper's design).
    pub scene: Option<String>,
    /// Use this mesh instead of the scene's (e.g. a *_small mesh).
    pub mesh: Option<PathBuf>,
    /// Total forces in N, comma-separated (default 0.1,0.5,1,2,3,5,7.5,10 mN).
    pub forces: Option<Vec<f64>>,
    /// Override the contact enforcement: penalty | augmented | exact.
    pub enforcement: Option<String>,
    /// Override the penalty factor (x E/h).
    pub penalty_factor: Option<f64>,
    /// Relative deflection bound the certified path reaches at every force.
    pub tolerance: f64,
    /// Mesh cache of the certified path.
    pub mesh_dir: PathBuf,
    /// Output directory.
    pub out: PathBuf,
}

impl Fig9Options {
    /// Whether the study runs the certified path (no single-scene flag
    /// given).
    pub fn certified(&self) -> bool {
        self.scene.is_none()
            && self.mesh.is_none()
            && self.enforcement.is_none()
            && self.penalty_factor.is_none()
    }
}

/// One row of fig9.csv.
#[derive(Debug, Clone, Serialize)]
pub struct Fig9Row {
    /// Total force, N.
    #[serde(rename = "force_N")]
    pub force_n: f64,
    /// FEM deflection, m.
    pub deflection_fem_m: f64,
    /// Eq. (3), m.
    pub deflection_pt_m: f64,
    /// Johnson's approach of centres, m.
    pub deflection_johnson_m: f64,
    /// F / k_c, m.
    pub deflection_linear_m: f64,
    /// FEM half-width at mid-length, m (empty when no row of the slice is
    /// active).
    pub half_width_fem_m: Option<f64>,
    /// Hertz half-width b = sqrt(4 P R / (π E*)), m.
    pub half_width_hertz_m: f64,
    /// Error bound of `deflection_fem_m`, m (certified path; empty for a
    /// single mesh, or with fewer than three levels).
    pub deflection_error_m: Option<f64>,
    /// FEM deflection at the centre of the loaded face, m (empty when the
    /// scene has no centre output).
    pub deflection_centre_fem_m: Option<f64>,
    /// Active-set iterations.
    pub iterations: usize,
    /// Active contact points.
    pub active_points: usize,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// Force balance along the load, relative (empty when neither side of
    /// the contact is loaded).
    pub force_balance_rel: Option<f64>,
    /// Wall time of this load, s.
    pub solve_s: f64,
}

/// Summary written to fig9.json.
#[derive(Debug, Clone, Serialize)]
pub struct Fig9Summary {
    /// Scene file.
    pub scene: String,
    /// Mesh file.
    pub mesh: String,
    /// Element kind.
    pub element: String,
    /// Free DOFs.
    pub free_dofs: usize,
    /// Enforcement.
    pub enforcement: String,
    /// FEM secant stiffness at 5 mN, N/m (None: the sweep neither has
    /// 5 mN nor brackets it).
    pub secant_fem_n_per_m: Option<f64>,
    /// Its bound, N/m (certified path with 5 mN in the sweep).
    pub secant_fem_error_n_per_m: Option<f64>,
    /// Eq. (3) secant at 5 mN, N/m.
    pub secant_pt_n_per_m: f64,
    /// The paper's k_c, N/m.
    pub k_c_n_per_m: f64,
    /// (secant_fem − k_c)/k_c.
    pub secant_fem_vs_k_c_rel: Option<f64>,
    /// Timings, s: assembly, analysis, factorisation, sweep (single mesh);
    /// levels, meshing, total (certified path).
    pub timings_s: std::collections::BTreeMap<String, f64>,
    /// The tolerance asked (certified path).
    pub tolerance: Option<f64>,
    /// Whether every bound met it (certified path).
    pub certified_to_tolerance: Option<bool>,
    /// Largest bound/deflection over the forces (certified path).
    pub worst_relative_bound: Option<f64>,
    /// The levels solved, coarse to fine (certified path).
    pub levels: Option<Vec<crate::law::certify::Level>>,
    /// Why the refinement stopped (certified path).
    pub stop: Option<crate::law::certify::Stop>,
    /// The rows.
    pub rows: Vec<Fig9Row>,
}

/// Loads the scene with the CLI overrides applied.
pub fn load_scene(args: &Fig9Options) -> anyhow::Result<LoadedScene> {
    let path = study::scene_path(args.scene.as_deref().unwrap_or("pair-quarter"))?;
    let o = study::SceneOverrides {
        mesh: args.mesh.clone(),
        length_m: None,
        enforcement: args.enforcement.clone(),
        penalty_factor: args.penalty_factor,
    };
    let ls = study::load_scene_with(&path, &o)?;
    if ls.scene.contact.is_empty() {
        bail!(
            "{}: the Fig. 9 study needs a scene with a [[contact]] pair",
            path.display()
        );
    }
    if ls.scene.output.deflection.is_none() {
        bail!(
            "{}: the Fig. 9 study needs output.deflection",
            path.display()
        );
    }
    Ok(ls)
}

/// Runs the study and writes fig9.csv, fig9.svg and fig9.json.
pub fn run(args: &Fig9Options) -> anyhow::Result<Fig9Summary> {
    let forces = args
        .forces
        .clone()
        .unwrap_or_else(|| DEFAULT_FORCES_N.to_vec());
    if forces.is_empty() || forces.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        bail!("--forces must be a list of forces > 0 N, got {forces:?}");
    }
    if args.certified() {
        return certified::run_and_write(args, &forces);
    }
    let ls = load_scene(args)?;
    let geo = ls.scene.geometry.clone().with_context(|| {
        format!(
            "{}: the Fig. 9 study needs [geometry] radius and length",
            ls.path.display()
        )
    })?;
    if scene::scale_for_total_force(&ls, 1.0).is_none() {
        bail!(
            "{}: the scene has no force load to scale",
            ls.path.display()
        );
    }
    let material = ls.elastic.contact;
    let pt = PuttockThwaite::new(material, geo.radius, geo.length)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;

    eprintln!(
        "fig9: {} ({} {} cells, {} nodes); factorising once for {} loads",
        ls.path.display(),
        ls.mesh.n_cells(),
        ls.mesh.cell_kind.name(),
        ls.mesh.n_nodes(),
        forces.len()
    );
    let mut model = scene::contact_model(&ls)?;
    // All loads as one batch on the one factorisation (the recovery
    // solves read the factor once for all of them).
    let spinner = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_message(format!("solving {} loads as one batch", forces.len()));
        b.enable_steady_tick(std::time::Duration::from_millis(200));
        b
    });
    let t_sweep = std::time::Instant::now();
    let solved = model
        .solve_total_forces(&ls, &forces)
        .with_context(|| format!("solving the loads {forces:?} N"))?;
    if let Some(b) = spinner {
        b.finish_and_clear();
    } else {
        eprintln!(
            "  {} loads done in {:.2} s",
            forces.len(),
            t_sweep.elapsed().as_secs_f64()
        );
    }
    let mut rows = Vec::new();
    for (&f, r) in forces.iter().zip(&solved) {
        let d = scene::deflection(&ls, &r.u)?.expect("checked above");
        let p = f / geo.length;
        rows.push(Fig9Row {
            force_n: f,
            deflection_fem_m: d,
            deflection_pt_m: pt.deflection(f)?,
            deflection_johnson_m: contact_law::johnson_identical_cylinders_deflection(
                f, geo.length, geo.radius, &material,
            )?,
            deflection_linear_m: f / PAPER_CONTACT_STIFFNESS_N_PER_M,
            half_width_fem_m: r.summary.half_width_m,
            deflection_centre_fem_m: scene::centre_deflection(&ls, &r.u)?,
            deflection_error_m: None,
            half_width_hertz_m: contact_law::hertz_half_width(
                p, geo.radius, geo.radius, &material, &material,
            )?,
            iterations: r.summary.iterations,
            active_points: r.summary.active_points,
            max_penetration_m: r.summary.max_penetration_m,
            force_balance_rel: r.summary.force_balance_rel,
            solve_s: r.time_s,
        });
    }
    drop(solved);
    let sweep_s = t_sweep.elapsed().as_secs_f64();

    let secant_fem = secant_at(&rows, REFERENCE_FORCE_N);
    let secant_pt = pt.secant_stiffness(REFERENCE_FORCE_N)?;
    let t = model.timings;
    let summary = Fig9Summary {
        scene: ls.path.display().to_string(),
        mesh: ls.mesh_path.display().to_string(),
        element: ls.mesh.cell_kind.name().into(),
        free_dofs: model.solver.n_free(),
        enforcement: format!("{:?}", model.enforcement),
        secant_fem_n_per_m: secant_fem,
        secant_fem_error_n_per_m: None,
        secant_pt_n_per_m: secant_pt,
        k_c_n_per_m: PAPER_CONTACT_STIFFNESS_N_PER_M,
        secant_fem_vs_k_c_rel: secant_fem
            .map(|k| (k - PAPER_CONTACT_STIFFNESS_N_PER_M) / PAPER_CONTACT_STIFFNESS_N_PER_M),
        timings_s: [
            ("assembly", t.assembly),
            ("analysis", t.analysis),
            ("factorisation", t.factorisation),
            ("sweep", sweep_s),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        tolerance: None,
        certified_to_tolerance: None,
        worst_relative_bound: None,
        levels: None,
        stop: None,
        rows,
    };
    write_outputs(&args.out, &summary, &pt)?;
    println!(
        "{}",
        contact_law::derivation_text(
            &material,
            geo.radius,
            PAPER_CONTACT_STIFFNESS_N_PER_M,
            REFERENCE_FORCE_N
        )?
    );
    print_table(&summary);
    Ok(summary)
}

/// Secant F/δ at `force` (N): exact if the sweep has it, else interpolated
/// linearly in δ between the neighbouring forces (None: not bracketed).
pub fn secant_at(rows: &[Fig9Row], force: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.force_n, r.deflection_fem_m))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(p) = pts.iter().find(|p| (p.0 - force).abs() <= 1e-12 * force) {
        return Some(force / p.1);
    }
    for w in pts.windows(2) {
        if w[0].0 < force && force < w[1].0 {
            let d = w[0].1 + (w[1].1 - w[0].1) * (force - w[0].0) / (w[1].0 - w[0].0);
            return Some(force / d);
        }
    }
    None
}

fn write_outputs(dir: &Path, s: &Fig9Summary, pt: &PuttockThwaite) -> anyhow::Result<()> {
    let csv_path = dir.join("fig9.csv");
    let mut w = csv::Writer::from_path(&csv_path)
        .with_context(|| format!("writing {}", csv_path.display()))?;
    for r in &s.rows {
        w.serialize(r)?;
    }
    w.flush()?;
    std::fs::write(dir.join("fig9.json"), serde_json::to_string_pretty(s)?)?;
    let fmax = s.rows.iter().map(|r| r.force_n).fold(0.0, f64::max);
    let curve: Vec<(f64, f64)> = (1..=200)
        .map(|i| fmax * i as f64 / 200.0)
        .filter_map(|f| pt.deflection(f).ok().map(|d| (d * 1e9, f * 1e3)))
        .collect();
    let lin: Vec<(f64, f64)> = vec![
        (0.0, 0.0),
        (fmax / PAPER_CONTACT_STIFFNESS_N_PER_M * 1e9, fmax * 1e3),
    ];
    let fem: Vec<(f64, f64)> = s
        .rows
        .iter()
        .map(|r| (r.deflection_fem_m * 1e9, r.force_n * 1e3))
        .collect();
    let bounds: Vec<f64> = s
        .rows
        .iter()
        .map(|r| r.deflection_error_m.map_or(f64::NAN, |e| e * 1e9))
        .collect();
    let fem_label = match s.tolerance {
        Some(t) => format!("FEM (TET10, exact), bound < {t:.0e}: error bars"),
        None => format!("FEM ({}, {})", s.element, short_enforcement(&s.enforcement)),
    };
    let chart = Chart::new(
        "Contact force vs deflection (cf. Fig. 9)",
        Axis::linear("deflection (nm)"),
        Axis::linear("force (mN)"),
    )
    .with(Series::scatter(fem_label, fem).with_x_errors(bounds))
    .with(Series::line("Eq. (3) Puttock-Thwaite", curve))
    .with(Series::line(
        format!("linear k_c = {:.3e} N/m", PAPER_CONTACT_STIFFNESS_N_PER_M),
        lin,
    ));
    chart.save_svg(&dir.join("fig9.svg"), (800, 600))?;
    Ok(())
}

fn short_enforcement(e: &str) -> String {
    e.split_whitespace().next().unwrap_or(e).to_lowercase()
}

fn print_table(s: &Fig9Summary) {
    println!(
        "Fig. 9 study: {} ({}, {} free DOFs, {})",
        s.scene, s.element, s.free_dofs, s.enforcement
    );
    println!(
        "{:>9} {:>12} {:>10} {:>12} {:>9} {:>12} {:>9} {:>12} {:>9} {:>11} {:>11}",
        "F_mN",
        "d_fem_nm",
        "bound_nm",
        "d_pt_nm",
        "pt_rel",
        "d_john_nm",
        "john_rel",
        "d_lin_nm",
        "lin_rel",
        "b_fem_nm",
        "b_hertz_nm"
    );
    for r in &s.rows {
        let rel = |x: f64| (x - r.deflection_fem_m) / r.deflection_fem_m;
        println!(
            "{:>9.3} {:>12.4} {:>10} {:>12.4} {:>+9.4} {:>12.4} {:>+9.4} {:>12.4} {:>+9.4} {:>11} {:>11.2}",
            r.force_n * 1e3,
            r.deflection_fem_m * 1e9,
            r.deflection_error_m
                .map_or("-".to_string(), |e| format!("{:.4}", e * 1e9)),
            r.deflection_pt_m * 1e9,
            rel(r.deflection_pt_m),
            r.deflection_johnson_m * 1e9,
            rel(r.deflection_johnson_m),
            r.deflection_linear_m * 1e9,
            rel(r.deflection_linear_m),
            r.half_width_fem_m
                .map_or("-".to_string(), |b| format!("{:.2}", b * 1e9)),
            r.half_width_hertz_m * 1e9
        );
    }
    let fem = match (s.secant_fem_n_per_m, s.secant_fem_error_n_per_m) {
        (Some(k), Some(e)) => format!("FEM {k:.4e} ± {e:.1e} N/m"),
        (Some(k), None) => format!("FEM {k:.4e} N/m"),
        (None, _) => "FEM not computed (the sweep does not bracket 5 mN)".to_string(),
    };
    let vs = s.secant_fem_vs_k_c_rel.map_or(String::new(), |r| {
        format!("; FEM vs k_c {:+.2}%", 100.0 * r)
    });
    println!(
        "secant stiffness at 5 mN: {fem}, Eq. (3) {:.4e} N/m, paper k_c {:.4e} N/m{vs}",
        s.secant_pt_n_per_m, s.k_c_n_per_m,
    );
    let times: Vec<String> = s
        .timings_s
        .iter()
        .map(|(k, v)| match k.as_str() {
            // The levels' gmsh times as recorded when each mesh was made:
            // a cached mesh costs nothing in this run (not in the total).
            "meshing" => format!("meshing {v:.2} s (gmsh, when the meshes were made)"),
            _ => format!("{k} {v:.2} s"),
        })
        .collect();
    println!("times: {}", times.join(", "));
    if let (Some(t), Some(ok)) = (s.tolerance, s.certified_to_tolerance) {
        let levels = s.levels.as_deref().unwrap_or(&[]);
        let scales: Vec<String> = levels.iter().map(|l| format!("{:.2}", l.scale)).collect();
        println!(
            "{}: worst bound {} over {} levels (s = {}; finest {} free DOFs)",
            if ok {
                format!("certified to {t:.0e}")
            } else {
                format!(
                    "NOT certified to {t:.0e} ({})",
                    s.stop
                        .as_ref()
                        .map_or("no stop recorded".into(), |x| x.describe())
                )
            },
            s.worst_relative_bound
                .map_or("none".to_string(), |w| format!("{w:.2e}")),
            levels.len(),
            scales.join(", "),
            s.free_dofs
        );
    }
}
