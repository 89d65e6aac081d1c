//! §5 of the report, the analytical laws against the converged FEM: Eq. (3)
//! (Puttock-Thwaite), Johnson's approach of centres and the linear F/k_c
//! at every force of `latchfem fig9`, for the default length and the
//! length study; the secant at 5 mN per length (`length_study.csv`,
//! `laws.csv`, `length_study.svg`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;

use super::context::Context;
use super::plan::CONVERGENCE_FORCES_N;
use super::references::Estimate;
use super::text::{count_word, forces_mn_text, list_text, pct, rel};
use crate::contact_law::{self, PuttockThwaite};
use crate::plot::{Axis, Chart, Series};
use crate::study::DEFAULT_LENGTH_M;

/// One force of one length.
pub struct Row {
    /// Force, N.
    pub f: f64,
    /// The converged FEM deflection.
    pub e: Estimate,
    /// Eq. (3), Johnson and F/k_c deflections, m.
    pub laws_m: [f64; 3],
    /// Their relative errors against the FEM.
    pub errors: [f64; 3],
}

/// One cylinder length.
pub struct Length {
    /// Full axial length, m.
    pub a: f64,
    /// Per force.
    pub rows: Vec<Row>,
    /// Largest |error| of Eq. (3), Johnson and F/k_c over the forces.
    pub worst: [f64; 3],
    /// Largest U/δ∞ over the forces.
    pub worst_u: f64,
    /// FEM secant at 5 mN and its uncertainty, N/m.
    pub k: f64,
    /// Uncertainty of `k`, N/m.
    pub uk: f64,
    /// Eq. (3)'s secant at 5 mN, N/m.
    pub kpt: f64,
    /// How the study's certified path solved this length (None: the
    /// default length, from §1's family).
    pub path: Option<LawPath>,
}

/// What the certified path of `latchfem law` did for one length.
pub struct LawPath {
    /// Size scales of the levels, coarse to fine.
    pub scales: Vec<f64>,
    /// Free DOFs of the finest level.
    pub finest_dofs: usize,
    /// Largest bound over the forces, relative (None: not all bounded).
    pub worst: Option<f64>,
    /// Every bound is below the tolerance.
    pub certified: bool,
    /// Why the refinement stopped, in words.
    pub stop: String,
    /// Wall time, s.
    pub total_s: f64,
}

impl LawPath {
    fn of(l: &super::cache::LengthLaw) -> Self {
        use crate::law::certify::Stop;
        let c = &l.certified;
        LawPath {
            scales: c.levels.iter().map(|x| x.scale).collect(),
            finest_dofs: c.finest().free_dofs,
            worst: c.worst_relative(),
            certified: c.stop == Stop::Certified,
            stop: c.stop.describe(),
            total_s: l.total_s,
        }
    }
}

impl Length {
    /// The scene's own length (the laws gate there).
    pub fn is_default(&self) -> bool {
        (self.a - DEFAULT_LENGTH_M).abs() < 1e-12
    }
}

/// How far the laws are from the FEM at the default length, in percent:
/// what the report's tolerance reasons quote.
#[derive(Clone, Copy, Debug)]
pub struct Spread {
    /// (Johnson's, Eq. (3)'s) largest |error| over the forces.
    pub largest: (f64, f64),
    /// Eq. (3)'s smallest and largest |error| over the forces.
    pub eq3: (f64, f64),
    /// |F/k_c − δ|/δ at 5 mN.
    pub linear_5mn: f64,
}

/// The numbers of §5.
pub struct LawsData {
    /// The default length first, then the study's lengths.
    pub lengths: Vec<Length>,
    /// The laws at the default length.
    pub spread: Spread,
    /// The linear stiffness checked, N/m.
    pub k_c: f64,
    /// Tolerance of the length study's certified path, relative.
    pub law_tol: f64,
    /// Finest scale that path may reach.
    pub law_min_scale: f64,
    /// Levels of §1 (their count is quoted).
    pub tet10_levels: usize,
    /// The finest §1 levels re-solved at the Fig. 9 forces (s).
    pub default_s: Vec<f64>,
}

fn length(
    ctx: &Context,
    a: f64,
    r: &super::references::Reference,
    path: Option<LawPath>,
) -> anyhow::Result<Length> {
    let (material, radius, k_c) = (ctx.material, ctx.radius_m, ctx.opts.k_c);
    let pt = PuttockThwaite::new(material, radius, a)?;
    let mut rows = Vec::new();
    let (mut worst, mut worst_u) = ([0.0f64; 3], 0.0f64);
    for (i, e) in r.extrapolation.iter().enumerate() {
        let f = r.forces_n[i];
        let dpt = pt.deflection(f)?;
        let dj = contact_law::johnson_identical_cylinders_deflection(f, a, radius, &material)?;
        let dl = f / k_c;
        let errors = [rel(dpt, e.value), rel(dj, e.value), rel(dl, e.value)];
        for (w, x) in worst.iter_mut().zip(errors) {
            *w = w.max(x.abs());
        }
        worst_u = worst_u.max(e.error / e.value);
        rows.push(Row {
            f,
            e: *e,
            laws_m: [dpt, dj, dl],
            errors,
        });
    }
    let e5 = r.at(5e-3).context("5 mN in the sweep")?;
    let k = 5e-3 / e5.value;
    Ok(Length {
        a,
        rows,
        worst,
        worst_u,
        k,
        uk: k * e5.error / e5.value,
        kpt: pt.secant_stiffness(5e-3)?,
        path,
    })
}

/// Compares the laws with the converged FEM at every length.
pub fn analyse(ctx: &Context) -> anyhow::Result<LawsData> {
    let mut lengths = vec![length(
        ctx,
        DEFAULT_LENGTH_M,
        &ctx.refs.default_length,
        None,
    )?];
    for ((a, r), l) in ctx.refs.lengths.iter().zip(&ctx.solved.lengths) {
        lengths.push(length(ctx, *a, r, Some(LawPath::of(l)))?);
    }
    let d = &lengths[0];
    let eq3: Vec<f64> = d.rows.iter().map(|r| 100.0 * r.errors[0].abs()).collect();
    let linear_5mn = d
        .rows
        .iter()
        .find(|r| (r.f - 5e-3).abs() <= 1e-12)
        .map_or(f64::NAN, |r| 100.0 * r.errors[2].abs());
    let spread = Spread {
        largest: (100.0 * d.worst[1], 100.0 * d.worst[0]),
        eq3: (
            eq3.iter().cloned().fold(f64::INFINITY, f64::min),
            eq3.iter().cloned().fold(0.0, f64::max),
        ),
        linear_5mn,
    };
    Ok(LawsData {
        lengths,
        spread,
        k_c: ctx.opts.k_c,
        law_tol: ctx.plan.law_tol,
        law_min_scale: ctx.plan.law_min_scale,
        tet10_levels: ctx.plan.tet10_s.len(),
        default_s: ctx.plan.default_length_s().to_vec(),
    })
}

/// Writes `length_study.csv` (the columns, study lengths only),
/// `laws.csv` (every length, law and error) and `length_study.svg`.
pub fn write_files(d: &LawsData, out: &Path) -> anyhow::Result<()> {
    let mut ls_csv = String::from("length_m,force_N,deflection_fem_m,deflection_fem_error_m,deflection_pt_m,deflection_johnson_m\n");
    let mut laws_csv = String::from("length_m,force_N,deflection_fem_m,deflection_fem_error_m,deflection_pt_m,deflection_johnson_m,deflection_linear_m,pt_rel,johnson_rel,linear_rel\n");
    for l in &d.lengths {
        for r in &l.rows {
            let ([dpt, dj, dl], [ept, ej, el]) = (r.laws_m, r.errors);
            let (a, f, e) = (l.a, r.f, &r.e);
            if !l.is_default() {
                writeln!(
                    ls_csv,
                    "{:e},{:e},{:e},{:e},{:e},{:e}",
                    a, f, e.value, e.error, dpt, dj
                )?;
            }
            writeln!(
                laws_csv,
                "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                a, f, e.value, e.error, dpt, dj, dl, ept, ej, el
            )?;
        }
    }
    std::fs::write(out.join("length_study.csv"), &ls_csv)?;
    std::fs::write(out.join("laws.csv"), &laws_csv)?;
    let mut lc = Chart::new(
        "Secant stiffness at 5 mN against cylinder length",
        Axis::log("contact length a (µm)"),
        Axis::log("secant F/δ at 5 mN (N/m)"),
    );
    let mut srt: Vec<&Length> = d.lengths.iter().collect();
    srt.sort_by(|a, b| a.a.total_cmp(&b.a));
    lc.push(Series::line_points(
        "FEM (converged)",
        srt.iter().map(|x| (x.a * 1e6, x.k)).collect(),
    ));
    lc.push(Series::line(
        "Eq. (3)",
        srt.iter().map(|x| (x.a * 1e6, x.kpt)).collect(),
    ));
    lc.push(Series::line(
        "k_c",
        srt.iter().map(|x| (x.a * 1e6, d.k_c)).collect(),
    ));
    lc.save_svg(&out.join("length_study.svg"), (800, 560))?;
    Ok(())
}

/// The Markdown of §5; `prefix` links the report to the output directory.
pub fn render(d: &LawsData, prefix: &str) -> anyhow::Result<String> {
    let mut md = String::new();
    let levels = format!("{}-level", count_word(d.tet10_levels));
    writeln!(md, "\n## 5. Analytical laws against the converged FEM\n")?;
    writeln!(md, "FEM at every force of `latchfem fig9`. At a = {:.1} µm (the scenes' length): converged pair-quarter TET10, the {levels} values of §1 at {} mN and at the other forces the finest {} levels of §1, s = {}, with U at least the {levels} study's largest relative U. At the study's other lengths: the certified path of `latchfem law` (the design's own mesh family, levels refined until every force's bound is below {:.0e} or the finest scale s = {} is reached; U is that bound, `law::certify::level_bound`, and δ the finest level's). Against them: Eq. (3) (Puttock-Thwaite, the paper's law, a = full contact length), Johnson's approach of centres of two cylinders in plane strain (Johnson 1985, Eq. 5.36), the linear F/k_c. Relative errors (law − FEM)/FEM. [length_study.csv]({prefix}length_study.csv) (the issue's columns), [laws.csv]({prefix}laws.csv) (all laws and errors), [length_study.svg]({prefix}length_study.svg).\n",
        DEFAULT_LENGTH_M * 1e6, forces_mn_text(&CONVERGENCE_FORCES_N), count_word(d.default_s.len()), list_text(&d.default_s), d.law_tol, d.law_min_scale)?;
    for l in &d.lengths {
        writeln!(md, "**a = {:.1} µm**\n", l.a * 1e6)?;
        if let Some(p) = &l.path {
            writeln!(
                md,
                "Certified path: {} levels, s = {}, finest {} free DOFs, {:.0} s; worst bound {}; {}.\n",
                p.scales.len(),
                list_text(&p.scales.iter().map(|s| (s * 100.0).round() / 100.0).collect::<Vec<_>>()),
                p.finest_dofs,
                p.total_s,
                p.worst.map_or("none (fewer than three levels)".to_string(), |w| format!("{w:.2e}")),
                p.stop
            )?;
        }
        writeln!(
            md,
            "| F (mN) | FEM {} (nm) | U (nm) | Eq. (3) | Johnson | F/k_c |",
            if l.path.is_some() { "δ" } else { "δ∞" }
        )?;
        writeln!(md, "|---|---|---|---|---|---|")?;
        for r in &l.rows {
            writeln!(
                md,
                "| {} | {:.4} | {:.4} | {} | {} | {} |",
                r.f * 1e3,
                r.e.value * 1e9,
                r.e.error * 1e9,
                pct(r.errors[0]),
                pct(r.errors[1]),
                pct(r.errors[2])
            )?;
        }
        writeln!(md, "\nFEM secant at 5 mN: k = {:.4e} ± {:.1e} N/m; Eq. (3) {:.4e} N/m; k_c = {:.4e} N/m ({} from the FEM).\n", l.k, l.uk, l.kpt, d.k_c, pct(rel(d.k_c, l.k)))?;
    }
    writeln!(
        md,
        "| length (µm) | FEM secant at 5 mN (N/m) | U (N/m) | Eq. (3) secant (N/m) | Eq. (3) vs FEM | k_c vs FEM |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    for l in &d.lengths {
        writeln!(
            md,
            "| {:.1} | {:.4e} | {:.1e} | {:.4e} | {} | {} |",
            l.a * 1e6,
            l.k,
            l.uk,
            l.kpt,
            pct(rel(l.kpt, l.k)),
            pct(rel(d.k_c, l.k))
        )?;
    }
    Ok(md)
}
