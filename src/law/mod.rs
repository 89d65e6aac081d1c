//! `latchfem law`: a certified contact law for any latch design — the
//! user's radius, contact length, forces and silicon crystal — in one
//! command.
//!
//! - [`request`]: the design and what to certify (typed errors naming the
//!   flag).
//! - [`design`]: the design's mesh family (the certified size law in units
//!   of b and r) and its scene.
//! - [`certify`]: levels of the family until every force's bound is below
//!   the tolerance.
//! - [`gate`]: the verdict for a linear stiffness choice.
//! - [`outputs`]: law.csv, law.json, law.svg.

pub mod certify;
pub mod design;
pub mod gate;
pub mod outputs;
pub mod request;

use std::io::IsTerminal;
use std::time::Instant;

pub use outputs::{LawRow, LawSummary};
pub use request::{LawError, LawRequest, MaterialChoice, Setup, StiffnessGate};

use crate::contact_law::{
    johnson_identical_cylinders_deflection, Elastic, PuttockThwaite, DEFAULT_POISSON_RATIO,
};

/// The gate failed: the stiffness choice is not within its tolerance of
/// the certified law (the CI gate's non-zero exit).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct GateFailed(pub String);

pub(crate) fn progress_bar(n: u64) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(n);
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
                .expect("valid template"),
        );
        b
    })
}

/// Runs `latchfem law`: certifies, writes the outputs, prints a summary,
/// and returns [`GateFailed`] (as the error) when a stiffness gate fails.
pub fn run(req: &LawRequest) -> anyhow::Result<LawSummary> {
    let t0 = Instant::now();
    let mut req = req.clone();
    if let Some(g) = req.gate {
        if !req
            .forces_n
            .iter()
            .any(|f| (f - g.at_n).abs() <= 1e-12 * g.at_n)
        {
            req.forces_n.push(g.at_n);
        }
    }
    req.forces_n.sort_by(|a, b| a.total_cmp(b));
    req.forces_n.dedup();
    let warnings = req.validate()?;
    for w in &warnings {
        eprintln!("law: warning: {w}");
    }
    let bar = progress_bar(0);
    let progress = |m: &str| match &bar {
        Some(b) => b.set_message(m.to_string()),
        None => eprintln!("law: {m}"),
    };
    let cert = certify::certify(&req, &progress)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let summary = summarise(&req, cert, warnings, t0.elapsed().as_secs_f64())?;
    outputs::write(&req.out, &summary, &req)?;
    print_summary(&summary, &req);
    if let Some(g) = &summary.gate {
        println!("{}", g.text());
        if !g.pass {
            return Err(GateFailed(g.text()).into());
        }
    }
    Ok(summary)
}

/// The isotropic Eq. (3) of a design: its own (E, ν), or for a crystal the
/// paper's assumption (E along the contact normal, ν = 0.22).
fn isotropic_pt(req: &LawRequest) -> anyhow::Result<Elastic> {
    Ok(match req.material {
        MaterialChoice::Isotropic {
            youngs_modulus_pa,
            poisson_ratio,
        } => Elastic::new(youngs_modulus_pa, poisson_ratio)?,
        MaterialChoice::Cubic { .. } => {
            let e = req.material.material()?.youngs_modulus([0.0, 1.0, 0.0])?;
            Elastic::new(e, DEFAULT_POISSON_RATIO)?
        }
    })
}

fn summarise(
    req: &LawRequest,
    cert: certify::Certified,
    warnings: Vec<String>,
    total_s: f64,
) -> anyhow::Result<LawSummary> {
    let contact = design::contact_elastic(&req.material)?;
    let iso = isotropic_pt(req)?;
    let pt_iso = PuttockThwaite::new(iso, req.radius_m, req.length_m)?;
    let pt_aniso = matches!(req.material, MaterialChoice::Cubic { .. })
        .then(|| PuttockThwaite::new(contact, req.radius_m, req.length_m))
        .transpose()?;
    let fine = cert.finest();
    let mut rows = Vec::new();
    for (i, &f) in req.forces_n.iter().enumerate() {
        let d = fine.deflection_m[i];
        rows.push(LawRow {
            force_n: f,
            deflection_m: d,
            deflection_error_m: cert.bound_m[i],
            secant_n_per_m: f / d,
            tangent_n_per_m: cert.tangent_n_per_m[i],
            deflection_pt_m: pt_iso.deflection(f.min(pt_iso.monotone_force_limit_n()))?,
            deflection_pt_anisotropic_m: pt_aniso
                .as_ref()
                .map(|p| p.deflection(f.min(p.monotone_force_limit_n())))
                .transpose()?,
            deflection_johnson_m: johnson_identical_cylinders_deflection(
                f,
                req.length_m,
                req.radius_m,
                &contact,
            )?,
            half_width_m: design::half_width(&contact, req.radius_m, req.length_m, f)?,
            deflection_linear_m: req.gate.map(|g| f / g.k_c_n_per_m),
        });
    }
    let gate = req.gate.map(|g| {
        let i = req
            .forces_n
            .iter()
            .position(|f| (f - g.at_n).abs() <= 1e-12 * g.at_n)
            .expect("the gate's force is solved");
        gate::GateVerdict::new(g, fine.deflection_m[i], cert.bound_m[i])
    });
    let worst = cert.worst_relative();
    Ok(LawSummary {
        latchfem: format!("{} ({})", env!("CARGO_PKG_VERSION"), crate::sysinfo::COMMIT),
        design: outputs::DesignJson {
            radius_m: req.radius_m,
            length_m: req.length_m,
            forces_n: req.forces_n.clone(),
            material: req.material.label(),
            setup: req.setup.name().into(),
            tolerance: req.tolerance,
        },
        stiffness_voigt_pa: req.material.material()?.d,
        contact_modulus_pa: contact.plane_strain_compliance().recip(),
        scene: design::scene_kind(req)?.name().into(),
        certified_to_tolerance: cert.stop == certify::Stop::Certified,
        worst_relative_bound: worst,
        gate,
        rows,
        certified: cert,
        warnings,
        total_s,
    })
}

fn print_summary(s: &LawSummary, req: &LawRequest) {
    let fine = s.certified.finest();
    println!(
        "law: r = {:.2} µm, a = {:.2} µm, {}; {} ({}); {} levels, finest s = {:.2} ({} free DOFs)",
        req.radius_m * 1e6,
        req.length_m * 1e6,
        s.design.material,
        s.design.setup,
        s.scene,
        s.certified.levels.len(),
        fine.scale,
        fine.free_dofs
    );
    // For a crystal, Eq. (3) with its plane-strain contact modulus E' (the
    // isotropic stand-in E along y, ν = 0.22, is in law.csv).
    let crystal = s
        .rows
        .iter()
        .any(|r| r.deflection_pt_anisotropic_m.is_some());
    println!(
        "{:>9} {:>12} {:>11} {:>9} {:>12} {:>12} {:>12} {:>9}",
        "F_mN",
        "delta_nm",
        "bound_nm",
        "bound_rel",
        "secant_N/m",
        "tangent_N/m",
        if crystal { "Eq3_E'_nm" } else { "Eq3_nm" },
        "b_nm"
    );
    for r in &s.rows {
        let b = r.deflection_error_m;
        println!(
            "{:>9.3} {:>12.5} {:>11} {:>9} {:>12.5e} {:>12.5e} {:>12.5} {:>9.2}",
            r.force_n * 1e3,
            r.deflection_m * 1e9,
            b.map_or("-".into(), |b| format!("{:.5}", b * 1e9)),
            b.map_or("-".into(), |b| format!("{:.1e}", b / r.deflection_m)),
            r.secant_n_per_m,
            r.tangent_n_per_m,
            r.deflection_pt_anisotropic_m.unwrap_or(r.deflection_pt_m) * 1e9,
            r.half_width_m * 1e9
        );
    }
    match &s.certified.stop {
        certify::Stop::Certified => println!(
            "certified: every bound below {:.1e} (worst {:.2e}) in {:.1} s; wrote {}",
            req.tolerance,
            s.worst_relative_bound.unwrap_or(f64::NAN),
            s.total_s,
            req.out.display()
        ),
        stop => println!(
            "NOT certified to {:.1e}: reached {} at s = {:.2}; {}",
            req.tolerance,
            s.worst_relative_bound
                .map_or("no bound".into(), |w| format!("{w:.2e}")),
            fine.scale,
            stop.describe()
        ),
    }
}
