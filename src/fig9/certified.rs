//! The Fig. 9 study through the certified path of `latchfem law`: the
//! paper's design (r = 40 µm, a = 22.8 µm, E = 169 GPa, ν = 0.22, the
//! ANSYS two-body set-up as its quarter) solved on levels of its mesh
//! family until every force's deflection bound is below the tolerance.

use super::{Fig9Options, Fig9Row, Fig9Summary, REFERENCE_FORCE_N};
use crate::contact_law::{
    self, Elastic, PuttockThwaite, DEFAULT_POISSON_RATIO, DEFAULT_RADIUS_M,
    DEFAULT_YOUNGS_MODULUS_PA, PAPER_CONTACT_STIFFNESS_N_PER_M,
};
use crate::law::{self, certify, LawRequest, MaterialChoice, Setup};
use crate::study::DEFAULT_LENGTH_M;

/// Finest size scale the Fig. 9 refinement may reach (the law's default).
pub const MIN_SCALE: f64 = 0.5;

/// The paper's design as a law request at `forces` (N), certified to
/// `tolerance` (relative).
pub fn paper_request(args: &Fig9Options, forces: &[f64], tolerance: f64) -> LawRequest {
    let mut forces = forces.to_vec();
    forces.sort_by(|a, b| a.total_cmp(b));
    forces.dedup();
    LawRequest {
        radius_m: DEFAULT_RADIUS_M,
        length_m: DEFAULT_LENGTH_M,
        forces_n: forces,
        material: MaterialChoice::Isotropic {
            youngs_modulus_pa: DEFAULT_YOUNGS_MODULUS_PA,
            poisson_ratio: DEFAULT_POISSON_RATIO,
        },
        tolerance,
        setup: Setup::TwoBody,
        gate: None,
        out: args.out.clone(),
        mesh_dir: args.mesh_dir.clone(),
        min_scale: MIN_SCALE,
    }
}

/// Runs the certified study: the rows of the finest level with their
/// bounds (`deflection_error_m`), and the levels in the summary.
pub fn run(args: &Fig9Options, forces: &[f64], tolerance: f64) -> anyhow::Result<Fig9Summary> {
    let req = paper_request(args, forces, tolerance);
    for w in req.validate()? {
        eprintln!("fig9: warning: {w}");
    }
    let bar = law::progress_bar(0);
    let progress = |m: &str| match &bar {
        Some(b) => b.set_message(m.to_string()),
        None => eprintln!("fig9: {m}"),
    };
    let t0 = std::time::Instant::now();
    let cert = certify::certify_deflections(&req, &progress)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let material = Elastic::new(DEFAULT_YOUNGS_MODULUS_PA, DEFAULT_POISSON_RATIO)?;
    let (r, a) = (req.radius_m, req.length_m);
    let pt = PuttockThwaite::new(material, r, a)?;
    let fine = cert.finest();
    let mut rows = Vec::new();
    for (i, &f) in req.forces_n.iter().enumerate() {
        let c = &fine.contact[i];
        rows.push(Fig9Row {
            force_n: f,
            deflection_fem_m: fine.deflection_m[i],
            deflection_pt_m: pt.deflection(f)?,
            deflection_johnson_m: contact_law::johnson_identical_cylinders_deflection(
                f, a, r, &material,
            )?,
            deflection_linear_m: f / PAPER_CONTACT_STIFFNESS_N_PER_M,
            half_width_fem_m: c.summary.half_width_m,
            half_width_hertz_m: contact_law::hertz_half_width(f / a, r, r, &material, &material)?,
            deflection_error_m: cert.bound_m[i],
            deflection_centre_fem_m: c.deflection_centre_m,
            iterations: c.summary.iterations,
            active_points: c.summary.active_points,
            max_penetration_m: c.summary.max_penetration_m,
            force_balance_rel: c.summary.force_balance_rel,
            solve_s: c.solve_s,
        });
    }
    let secant = super::secant_at(&rows, REFERENCE_FORCE_N);
    let secant_error = secant_bound(&rows, REFERENCE_FORCE_N);
    let scene = law::design::scene_kind(&req)?;
    let timings = [
        ("levels", cert.levels_s()),
        (
            "meshing",
            cert.levels.iter().map(|l| l.meshing_s).sum::<f64>(),
        ),
        ("total", t0.elapsed().as_secs_f64()),
    ];
    Ok(Fig9Summary {
        scene: format!(
            "{} (the paper's design, mesh family of `latchfem law`)",
            scene.name()
        ),
        mesh: fine.mesh.clone(),
        element: "TET10".into(),
        free_dofs: fine.free_dofs,
        enforcement: "Exact".into(),
        secant_fem_n_per_m: secant,
        secant_fem_error_n_per_m: secant_error,
        secant_pt_n_per_m: pt.secant_stiffness(REFERENCE_FORCE_N)?,
        k_c_n_per_m: PAPER_CONTACT_STIFFNESS_N_PER_M,
        secant_fem_vs_k_c_rel: secant
            .map(|k| (k - PAPER_CONTACT_STIFFNESS_N_PER_M) / PAPER_CONTACT_STIFFNESS_N_PER_M),
        timings_s: timings
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        tolerance: Some(tolerance),
        certified_to_tolerance: Some(cert.stop == certify::Stop::Certified),
        worst_relative_bound: cert.worst_relative(),
        levels: Some(cert.levels.clone()),
        stop: Some(cert.stop.clone()),
        rows,
    })
}

/// Bound of the secant F/δ at `force` (N) when the sweep solved that
/// force with a bound: F/δ² × bound, N/m (first order in bound/δ).
pub fn secant_bound(rows: &[Fig9Row], force: f64) -> Option<f64> {
    let r = rows
        .iter()
        .find(|r| (r.force_n - force).abs() <= 1e-12 * force)?;
    r.deflection_error_m
        .map(|e| force * e / (r.deflection_fem_m * r.deflection_fem_m))
}

/// Runs the certified study and writes fig9.csv, fig9.svg and fig9.json
/// into `args.out`, then prints the table.
pub fn run_and_write(args: &Fig9Options, forces: &[f64]) -> anyhow::Result<Fig9Summary> {
    if !(args.tolerance.is_finite() && args.tolerance > 0.0 && args.tolerance < 1.0) {
        anyhow::bail!(
            "--tolerance {} is invalid; expected a relative bound in (0, 1)",
            args.tolerance
        );
    }
    let s = run(args, forces, args.tolerance)?;
    let pt = PuttockThwaite::new(
        Elastic::new(DEFAULT_YOUNGS_MODULUS_PA, DEFAULT_POISSON_RATIO)?,
        DEFAULT_RADIUS_M,
        DEFAULT_LENGTH_M,
    )?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("creating {}: {e}", args.out.display()))?;
    super::write_outputs(&args.out, &s, &pt)?;
    super::print_table(&s);
    Ok(s)
}
