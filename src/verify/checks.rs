//! The checks of the report: every comparison with a stated tolerance and
//! reason, in the report's order (§1 convergence, §1b plateau, §3 scenes,
//! §4 set-up and enforcement, §5 laws, §5b latching, every solve), and
//! the check table. A failed gating check makes `latchfem verify` fail;
//! a non-gating one is a reported finding. The names are an interface:
//! CI and `tests/verify_quick.rs` look them up.

use std::fmt::Write as _;

use serde::Serialize;

use super::context::Context;
use super::latch::LatchData;
use super::laws::LawsData;
use super::paper_setup::SetupData;
use super::plan::CONVERGENCE_FORCES_N;
use super::scene_needs::SceneData;
use super::text::{pct, rel, span_text};

/// One verification check.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Name, e.g. `convergence.pair-quarter.TET10.error`.
    pub name: String,
    /// Passed?
    pub pass: bool,
    /// Measured value, as text.
    pub value: String,
    /// Tolerance, as text.
    pub tolerance: String,
    /// Why this tolerance.
    pub reason: String,
    /// A failed gating check makes the command fail; a non-gating one is
    /// a reported finding (e.g. a law outside its tolerance at a length
    /// other than the scene's).
    pub gate: bool,
}

/// The checks of a run, in order.
#[derive(Default)]
pub struct Checks(pub Vec<Check>);

impl Checks {
    fn add(&mut self, name: impl Into<String>, pass: bool, value: String, tol: String, why: &str) {
        self.push(name, pass, value, tol, why, true);
    }

    fn finding(
        &mut self,
        name: impl Into<String>,
        pass: bool,
        value: String,
        tol: String,
        why: &str,
    ) {
        self.push(name, pass, value, tol, why, false);
    }

    fn push(
        &mut self,
        name: impl Into<String>,
        pass: bool,
        value: String,
        tol: String,
        why: &str,
        gate: bool,
    ) {
        let c = Check {
            name: name.into(),
            pass,
            value,
            tolerance: tol,
            reason: why.into(),
            gate,
        };
        eprintln!(
            "  check {:<52} {} ({} vs {})",
            c.name,
            match (c.pass, c.gate) {
                (true, _) => "ok",
                (false, true) => "FAILED",
                (false, false) => "exceeded (finding, not gating)",
            },
            c.value,
            c.tolerance
        );
        self.0.push(c);
    }

    /// The gating checks that failed.
    pub fn failed(&self) -> Vec<&Check> {
        self.0.iter().filter(|c| !c.pass && c.gate).collect()
    }

    /// How many findings exceeded their tolerance.
    pub fn exceeded(&self) -> usize {
        self.0.iter().filter(|c| !c.pass && !c.gate).count()
    }
}

/// The section results the checks read.
pub struct Sections<'a> {
    /// §3.
    pub scene: &'a SceneData,
    /// §4.
    pub setup: &'a SetupData,
    /// §5.
    pub laws: &'a LawsData,
    /// §5b.
    pub latch: &'a LatchData,
}

/// Every check of the run, in the report's order.
pub fn all(ctx: &Context, s: &Sections) -> Checks {
    let mut c = Checks::default();
    convergence(ctx, s.laws, &mut c);
    plateau(ctx, &mut c);
    scene(s.scene, s.laws, &mut c);
    setup(ctx, s.setup, s.laws, &mut c);
    laws(s.laws, ctx, &mut c);
    latch(s.latch, &mut c);
    solves(ctx, &mut c);
    fig9_paths(ctx, &mut c);
    c
}

/// §2: each certified path of `latchfem fig9` is certified, and its
/// finest level lies within its own bound plus the reference's U of the
/// independent plateau reference at every force the reference has.
fn fig9_paths(ctx: &Context, checks: &mut Checks) {
    for p in &ctx.solved.fig9_paths {
        let tag = format!("fig9_path.{:.0e}", p.tolerance);
        let certified = p.certified.stop == crate::law::certify::Stop::Certified;
        checks.add(
            format!("{tag}.certified"),
            certified,
            p.certified
                .worst_relative()
                .map_or("no bound".to_string(), |w| format!("{w:.2e}")),
            format!("<= {:.0e}", p.tolerance),
            "issue 16: the certified path of `latchfem fig9` meets its tolerance at every force",
        );
        let against = super::fig9_path::against_reference(ctx, p);
        let worst = against
            .iter()
            .map(|a| a.error.abs() / (a.bound + a.reference_u))
            .fold(0.0, f64::max);
        checks.add(
            format!("{tag}.against_reference"),
            !against.is_empty() && against.iter().all(|a| a.inside()),
            format!("{worst:.2} of bound + U at {} forces", against.len()),
            "<= 1".into(),
            "the path's bound is a claim: its finest level must lie within it (plus the reference's U) of the independent plateau reference of §1b",
        );
    }
}

/// §1: observed orders, the TET10 estimate, TET4 against TET10.
fn convergence(ctx: &Context, laws: &LawsData, checks: &mut Checks) {
    let quick = ctx.plan.quick;
    let sp = laws.spread;
    let estimate_why = if quick {
        let full = super::plan::Plan::new(false);
        format!("quick: levels s = {}-{} against the full run's {}-{}; 5% still tells Eq. (3) ({}% off) from the FEM, and a broken solver is off by far more; the full run asks 1e-2",
            ctx.plan.tet10_s[0], ctx.plan.tet10_s[ctx.plan.tet10_s.len() - 1],
            full.tet10_s[0], full.tet10_s[full.tet10_s.len() - 1], span_text(sp.eq3, 0))
    } else {
        format!("the reference judges laws that differ from it by {}% and k_c ({:.1}%): it must be good to a tenth of that, and resolve the 1% row of the speed table", span_text(sp.largest, 1), sp.linear_5mn)
    };
    for (k, r) in &ctx.refs.graded {
        let is10 = k.1 == "TET10";
        for (i, e) in r.extrapolation.iter().enumerate() {
            let f = r.forces_n[i];
            // Observed order: theory for the deflection (a smooth linear
            // functional of the displacement) is twice the energy-norm
            // rate, limited by the contact edges' H^(5/2-ε) regularity:
            // about 2 for TET4 and 3 for TET10 in h. p ≥ 1 is asserted (half
            // the TET4 rate): below it the Richardson estimate has no
            // footing; the observed values are reported against theory.
            checks.push(
                format!("convergence.{}.{}.order.{:.1}mN", k.0, k.1, f * 1e3),
                e.order >= 1.0,
                format!("p = {:.2}", e.order),
                "p >= 1".into(),
                "theory gives ~2 (TET4) and ~3 (TET10) for the deflection functional; below 1 the extrapolation has no footing. Gating for TET4 in the full run; for TET10 the levels reach the scatter of the contact edge crossing nodes, where the fitted order is not meaningful (U includes the scatter), and the quick run's coarse levels are not asymptotic",
                !is10 && !quick,
            );
            if !is10 && !quick {
                checks.add(
                    format!("convergence.{}.TET4.order_vs_theory.{:.1}mN", k.0, f * 1e3),
                    (e.order - 2.0).abs() <= 0.5,
                    format!("p = {:.2}", e.order),
                    "2 ± 0.5".into(),
                    "linear elements: energy-norm rate 1 in h, doubled for the deflection functional (Aubin-Nitsche); ±0.5 for h measured from DOFs on graded meshes",
                );
            }
            if is10 {
                let relerr = e.error / e.value.abs();
                checks.add(
                    format!("convergence.{}.TET10.estimate.{:.1}mN", k.0, f * 1e3),
                    relerr <= ctx.plan.ref_tol,
                    format!("{:.2e}", relerr),
                    format!("<= {:.0e}", ctx.plan.ref_tol),
                    &estimate_why,
                );
            }
        }
    }
    for scene in ["pair-quarter", "plane-quarter"] {
        let r10 = ctx.refs.graded(scene, "TET10");
        let r4 = ctx.refs.graded(scene, "TET4");
        for (i, e10) in r10.extrapolation.iter().enumerate() {
            let e4 = &r4.extrapolation[i];
            let d = (e4.value - e10.value).abs();
            let tol = 2.0 * (e4.error + e10.error);
            checks.add(
                format!(
                    "convergence.{scene}.TET4_vs_TET10.{:.1}mN",
                    r10.forces_n[i] * 1e3
                ),
                d <= tol,
                format!("{:.3e} m", d),
                format!("<= {:.3e} m", tol),
                "two independent extrapolations of the same model must agree within twice their combined estimates (coverage factor 2)",
            );
        }
    }
}

/// §1b: the plateau bound against the graded fit, the two 0.5 mN bounds.
fn plateau(ctx: &Context, checks: &mut Checks) {
    let refs = ctx.refs;
    let conv_forces = CONVERGENCE_FORCES_N;
    for (scene, r) in &refs.plateau {
        // Two estimates of the same model from different mesh families
        // must agree within the graded one's U (a coverage-2 interval of a
        // least-squares fit with scatter) plus the plateau bound.
        let graded = refs.graded(scene, "TET10");
        for (j, e) in r.extrapolation.iter().enumerate() {
            let eg = &graded.extrapolation[j];
            let d = (e.value - eg.value).abs();
            let tol = eg.error + e.error;
            checks.add(
                format!("plateau.{scene}.vs_graded.{:.1}mN", conv_forces[j] * 1e3),
                d <= tol,
                format!("{:.3e} m", d),
                format!("<= {:.3e} m", tol),
                "the plateau bound and the graded family's fit estimate the same deflection: they must agree within the sum of their uncertainties",
            );
        }
        let general = refs.general_small.get(scene).copied().flatten();
        if let (Some((v, u)), Some(e)) = (general, r.at(conv_forces[0])) {
            let d = (v - e.value).abs();
            checks.add(
                format!("plateau.{scene}.general_vs_small.0.5mN"),
                d <= u + e.error,
                format!("{:.3e} m", d),
                format!("<= {:.3e} m", u + e.error),
                "two plateau families bound the same 0.5 mN deflection: the bounds must overlap, or one of them is not a bound",
            );
        }
    }
}

/// §3: plane-quarter and the full pair against pair-quarter.
fn scene(d: &SceneData, laws: &LawsData, checks: &mut Checks) {
    let why = format!("plane-quarter drops body A and lets both flat faces slide; it stands in for the pair only if the modelling difference stays well below the {}% Eq. (3) differs by", span_text(laws.spread.eq3, 1));
    checks.add(
        "scene.plane_quarter_vs_pair_quarter",
        d.worst_plane <= 0.05,
        format!("{:.2}%", 100.0 * d.worst_plane),
        "<= 5%".into(),
        &why,
    );
    for r in &d.pair_rows {
        let tol = 2.0 * r.qe.abs() + 2.0 * d.u5 + 1e-4;
        checks.add(
            format!("scene.pair_vs_pair_quarter.s{}", r.s),
            r.d.abs() <= tol,
            format!("{:.3}%", 100.0 * r.d.abs()),
            format!("<= {:.3}%", 100.0 * tol),
            "the symmetry reduction is exact for the continuum; on comparable meshes the two may differ by the level's discretisation error (twice it, plus the reference estimate and 1e-4 for the determinate support)",
        );
    }
}

/// §4: the ANSYS-like model (findings) and penalty ≥ exact.
fn setup(ctx: &Context, d: &SetupData, laws: &LawsData, checks: &mut Checks) {
    let why = format!("a finding about the set-up, not a defect of the code: an ANSYS-like model off by more than the {}% that separates Eq. (3) from the converged FEM cannot decide the paper's comparison", span_text(laws.spread.eq3, 1));
    for r in &d.rows {
        let e = rel(r.deflection_m[1], d.ref5.value);
        checks.finding(
            format!("ansys_like.{}", r.name.replace([' ', ','], "_")),
            e.abs() <= 0.10,
            pct(e),
            "|error| <= 10%".into(),
            &why,
        );
    }
    // Penalty and augmented enforcement allow penetration: their deflection
    // can only be larger than the exact one on the same mesh.
    for i in d.penalty_models() {
        let r = &ctx.solved.records[i];
        for x in &r.extra {
            let dd = rel(x.deflection_m[1], r.deflection_m[1]);
            checks.add(
                format!(
                    "enforcement.{}.{}_ge_exact",
                    r.config.mesh.label().replace([' ', '='], "_"),
                    x.name.replace([' ', ','], "_")
                ),
                dd >= -1e-9,
                pct(dd),
                ">= -1e-7%".into(),
                "penetration can only add to the deflection (round-off slack)",
            );
        }
    }
}

/// §5: the FEM estimate per length, Eq. (3), Johnson; k_c and the linear
/// law at the scene's length.
fn laws(d: &LawsData, ctx: &Context, checks: &mut Checks) {
    let o = ctx.opts;
    for l in &d.lengths {
        let [wpt, wj, wl] = l.worst;
        let wu = l.worst_u;
        let tag = format!("a{:.1}um", l.a * 1e6);
        // The laws gate at the scene's length (the design the user checks);
        // at the other lengths of the study they are findings.
        let gate = l.is_default();
        match &l.path {
            None => checks.push(
                format!("length.{tag}.estimate"),
                wu <= ctx.plan.length_tol,
                format!("{:.2e}", wu),
                format!("<= {:.0e}", ctx.plan.length_tol),
                "the FEM values the laws are judged against must be converged well below the laws' errors (the laws' tolerances below add U); gating at the scene's length",
                gate,
            ),
            Some(p) => checks.push(
                format!("length.{tag}.certified"),
                p.certified && wu <= ctx.plan.law_tol,
                format!("{:.2e} ({})", wu, p.stop),
                format!("<= {:.0e}", ctx.plan.law_tol),
                "every row of the length study lies inside its own bound from the certified path of `latchfem law`, and that bound is below the study's tolerance (the issue's 0.2% in the full run)",
                true,
            ),
        }
        checks.push(
            format!("laws.{tag}.eq3"),
            wpt <= 0.15 + wu,
            format!("max {:.2}%", 100.0 * wpt),
            format!("<= 15% + U ({:.2}%)", 100.0 * (0.15 + wu)),
            "Eq. (3) models the bulk compliance of the half-cylinders only approximately; 15% flags a broken solver or law, not a modelling nuance",
            gate,
        );
        checks.push(
            format!("laws.{tag}.johnson"),
            wj <= 0.15 + wu,
            format!("max {:.2}%", 100.0 * wj),
            format!("<= 15% + U ({:.2}%)", 100.0 * (0.15 + wu)),
            "plane-strain approach of centres with depth r: same bulk-compliance approximation as Eq. (3); short cylinders add end effects",
            gate,
        );
        if gate {
            let dk = rel(o.k_c, l.k).abs();
            checks.add(
                "laws.k_c_secant_5mN",
                dk <= o.k_c_tolerance + l.uk / l.k,
                format!("{:.2}%", 100.0 * dk),
                format!("<= {:.0}% + U", 100.0 * o.k_c_tolerance),
                "--k-c-tolerance: the user's acceptance limit for the linear stiffness at the paper's linearisation force",
            );
            checks.add(
                "laws.linear_over_0.1_10mN",
                wl <= o.linear_tolerance + wu,
                format!("max {:.2}%", 100.0 * wl),
                format!("<= {:.0}% + U", 100.0 * o.linear_tolerance),
                "--linear-tolerance: a linear law cannot follow δ ∝ F ln(c/F) over two decades; the default admits the paper's linearisation and flags a worse one",
            );
        }
    }
}

/// §5b: the chosen k_c latches like the FEM law.
fn latch(d: &LatchData, checks: &mut Checks) {
    for x in &d.designs {
        let n = x.design;
        let Some((tc, tf)) = x.thresholds_g else {
            checks.add(
                format!("latch.kc_choice.design{n}.threshold"),
                false,
                "no threshold".into(),
                "both latch".into(),
                "a threshold search found no latching window",
            );
            continue;
        };
        checks.add(
            format!("latch.kc_choice.design{n}.threshold"),
            (tc - tf).abs() <= 0.2 + 1e-9,
            format!("{:.1} vs {:.1} g", tc, tf),
            "|Δ| <= 0.2 g".into(),
            "a contact-stiffness choice is judged by what it does to latching: each threshold is located to 0.1 g, so equal physics can differ by one 0.1 g bracket; a second bracket is a real shift",
        );
        checks.add(
            format!("latch.kc_choice.design{n}.time_to_latch"),
            x.time_to_latch_rel <= 0.01,
            format!("{:.1e}", x.time_to_latch_rel),
            "<= 1%".into(),
            "time to latch at 1.2 × the nominal threshold; the paper reads it off its plots to about 0.05 ms of 1.4 ms (3%)",
        );
        checks.add(
            format!("latch.kc_choice.design{n}.first_bounce"),
            x.first_bounce_rel <= 0.05,
            format!("{:.1e}", x.first_bounce_rel),
            "<= 5%".into(),
            "first-bounce amplitude at 1.2 × the nominal threshold; the paper reads it off Fig. 11 to about 0.05 µm of 0.5 µm (10%)",
        );
    }
}

/// Every solve: force balance and residual.
fn solves(ctx: &Context, checks: &mut Checks) {
    let all = &ctx.solved.records;
    let worst_balance = all
        .iter()
        .flat_map(|r| r.force_balance_rel.iter().copied())
        .fold(0.0, f64::max);
    let worst_residual = all
        .iter()
        .flat_map(|r| r.residual.iter().copied())
        .fold(0.0, f64::max);
    checks.add(
        "solves.force_balance",
        worst_balance <= 1e-8,
        format!("{worst_balance:.1e}"),
        "<= 1e-8".into(),
        "issue 3: the contact resultant balances the load to 1e-8 relative in every solve",
    );
    checks.add(
        "solves.residual",
        worst_residual <= fem::system::RESIDUAL_TOL,
        format!("{worst_residual:.1e}"),
        format!("<= {:.0e}", fem::system::RESIDUAL_TOL),
        "every solve checks its equilibrium residual (fem::system::RESIDUAL_TOL)",
    );
}

/// The check table.
pub fn render(checks: &Checks) -> anyhow::Result<String> {
    let mut md = String::new();
    writeln!(md, "## Checks\n")?;
    writeln!(
        md,
        "{} checks ({} gating), {} gating checks failed; {} findings exceeded their tolerance (reported, not gating). The command exits non-zero when a gating check fails.\n",
        checks.0.len(),
        checks.0.iter().filter(|c| c.gate).count(),
        checks.failed().len(),
        checks.exceeded()
    )?;
    writeln!(md, "| check | result | value | tolerance | why |")?;
    writeln!(md, "|---|---|---|---|---|")?;
    for c in &checks.0 {
        writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            c.name,
            match (c.pass, c.gate) {
                (true, _) => "pass",
                (false, true) => "**FAIL**",
                (false, false) => "exceeded (finding)",
            },
            c.value,
            c.tolerance,
            c.reason
        )?;
    }
    Ok(md)
}
