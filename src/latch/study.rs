//! The Section 7 parametric studies and the contact-stiffness sensitivity
//! study, as functions returning rows (the CLI writes them to CSV/SVG).
//!
//! * [`friction_sweep`]: threshold against μ (Fig. 19).
//! * [`latch_width_sweep`]: first-bounce amplitude against the latch width,
//!   and against the latch mass alone (Fig. 20, 140 g for 5.9 ms).
//! * [`damping_sweep`]: response against the damping ratio ζ (Fig. 21).
//! * [`model_comparison`]: 1-DOF against 2-DOF (Figs. 12-13).
//! * [`mass_height_sweep`], [`spring_length_sweep`]: thresholds against
//!   H_m and L_f (Figs. 17-18) through the **derived** relations of
//!   [`super::params::scaling`].
//! * [`sensitivity`]: threshold, time to latch and first bounce for each
//!   contact law (linear k_c, Eq. (3), tabulated FEM law) and a k_c sweep.
//!
//! All studies use design 2 of Table 1 unless stated, μ = 0.1, ζ = 0, and
//! the search integrator settings of [`super::threshold::search_integrator`].

use super::error::Result;
use super::excitation::Excitation;
use super::model::{
    simulate, IntegratorSettings, LatchSlip, ModelKind, Simulation, SimulationConfig, Summary,
};
use super::params::{scaling, Design, LatchParams};
use super::threshold::{
    find_threshold, search_integrator, LatchWindow, ThresholdResult, ThresholdSearch,
};
use crate::contact_law::ContactLaw;
use rayon::prelude::*;

/// Settings shared by the studies.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Half-sine duration, s (the paper's 5.9 ms).
    pub duration_s: f64,
    /// Contact law used where the study does not vary it.
    pub contact: ContactLaw,
    /// Integrator settings.
    pub integrator: IntegratorSettings,
    /// Threshold scan: min, max, step, resolution (g).
    pub scan_g: (f64, f64, f64, f64),
    /// Latch motion while it slides at the friction limit.
    pub latch_slip: LatchSlip,
}

impl Default for StudyOptions {
    /// 5.9 ms, the paper's linear k_c, search settings, a 10-250 g scan in
    /// 10 g steps refined to 0.1 g, and the quasi-static latch slip (it
    /// reproduces the inertial thresholds to the 0.1 g resolution in
    /// `tests/latch.rs` at a fraction of the steps).
    fn default() -> Self {
        Self {
            duration_s: 5.9e-3,
            contact: ContactLaw::paper_linear(),
            integrator: search_integrator(),
            scan_g: (10.0, 250.0, 10.0, 0.1),
            latch_slip: LatchSlip::QuasiStatic,
        }
    }
}

impl StudyOptions {
    fn config(
        &self,
        params: LatchParams,
        contact: &ContactLaw,
        model: ModelKind,
    ) -> SimulationConfig {
        let mut c = SimulationConfig::new(params, contact.clone(), Excitation::None, model);
        c.integrator = self.integrator;
        c.latch_slip = self.latch_slip;
        c.sample_interval_s = None;
        c
    }

    fn threshold(&self, params: LatchParams, contact: &ContactLaw) -> Result<ThresholdResult> {
        let mut s = ThresholdSearch::new(
            self.config(params, contact, ModelKind::TwoDof),
            self.duration_s,
        );
        (s.min_g, s.max_g, s.step_g, s.resolution_g) = self.scan_g;
        // The studies run their searches in parallel: bisect each edge.
        s.points_per_round = Some(1);
        find_threshold(&s)
    }

    fn run(
        &self,
        params: LatchParams,
        contact: &ContactLaw,
        accel_g: f64,
        sample: Option<f64>,
    ) -> Result<Simulation> {
        let mut c = self.config(params, contact, ModelKind::TwoDof);
        c.excitation = Excitation::half_sine_g(accel_g, self.duration_s)?;
        c.t_end_s = super::model::default_end_time_s(&c.params, &c.excitation);
        c.sample_interval_s = sample;
        simulate(&c)
    }
}

/// One row of the friction sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrictionRow {
    /// Friction coefficient.
    pub friction: f64,
    /// Smallest latching amplitude, g.
    pub threshold_g: Option<f64>,
    /// Every latching window.
    pub windows: Vec<LatchWindow>,
}

/// Threshold against μ for a design (Fig. 19 uses design 2).
pub fn friction_sweep(
    design: &Design,
    frictions: &[f64],
    opts: &StudyOptions,
) -> Result<Vec<FrictionRow>> {
    frictions
        .par_iter()
        .map(|&mu| {
            let mut p = design.params;
            p.friction = mu;
            let r = opts.threshold(p, &opts.contact)?;
            Ok(FrictionRow {
                friction: mu,
                threshold_g: r.threshold_g,
                windows: r.windows,
            })
        })
        .collect()
}

/// One row of the latch-width study (Fig. 20).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LatchWidthRow {
    /// Latch width W_L, m.
    pub latch_width_m: f64,
    /// Latch stiffness for that width, N/m (derived: ∝ W_L³).
    pub latch_stiffness_n_per_m: f64,
    /// Latch effective mass for that width, kg (derived: ∝ W_L).
    pub latch_mass_kg: f64,
    /// First-bounce amplitude with stiffness and mass of that width, m.
    pub amplitude_width_m: Option<f64>,
    /// First-bounce amplitude with that mass but the Table 1 stiffness, m.
    pub amplitude_mass_only_m: Option<f64>,
}

/// First-bounce amplitude against the latch width (stiffness and mass
/// change) and against the latch mass alone (stiffness fixed at Table 1),
/// design 2, `accel_g` (the paper: 140 g) for the study duration.
pub fn latch_width_sweep(
    widths_m: &[f64],
    accel_g: f64,
    opts: &StudyOptions,
) -> Result<Vec<LatchWidthRow>> {
    let base = Design::table1(2)?.params;
    widths_m
        .par_iter()
        .map(|&w| {
            let (kl, m) = scaling::latch_for_width(w);
            let mut pw = base;
            pw.latch_stiffness_n_per_m = kl;
            pw.latch_mass_kg = m;
            let mut pm = base;
            pm.latch_mass_kg = m;
            let a = opts.run(pw, &opts.contact, accel_g, None)?;
            let b = opts.run(pm, &opts.contact, accel_g, None)?;
            Ok(LatchWidthRow {
                latch_width_m: w,
                latch_stiffness_n_per_m: kl,
                latch_mass_kg: m,
                amplitude_width_m: a.summary.first_bounce_amplitude_m,
                amplitude_mass_only_m: b.summary.first_bounce_amplitude_m,
            })
        })
        .collect()
}

/// One damping case (Fig. 21).
#[derive(Debug, Clone)]
pub struct DampingRun {
    /// Damping ratio ζ.
    pub damping_ratio: f64,
    /// Summary of the run at the study pulse.
    pub summary: Summary,
    /// Mass position history (time s, y m), sampled every 1 µs.
    pub y_history: Vec<(f64, f64)>,
    /// Threshold at this damping, g.
    pub threshold_g: Option<f64>,
}

/// Response (design 2, `accel_g`, the paper: 120 g) and threshold against ζ.
pub fn damping_sweep(ratios: &[f64], accel_g: f64, opts: &StudyOptions) -> Result<Vec<DampingRun>> {
    let base = Design::table1(2)?.params;
    ratios
        .par_iter()
        .map(|&z| {
            let mut p = base;
            p.damping_ratio = z;
            let sim = opts.run(p, &opts.contact, accel_g, Some(1e-6))?;
            let th = opts.threshold(p, &opts.contact)?;
            Ok(DampingRun {
                damping_ratio: z,
                summary: sim.summary.clone(),
                y_history: sim.history.iter().map(|s| (s.time_s, s.y_m)).collect(),
                threshold_g: th.threshold_g,
            })
        })
        .collect()
}

/// 2-DOF and 1-DOF runs of design 2 at `accel_g` (120 g in the paper),
/// μ = 0.1, sampled every 0.1 µs, with the paper's integrator settings.
pub fn model_comparison(accel_g: f64, opts: &StudyOptions) -> Result<(Simulation, Simulation)> {
    let p = Design::table1(2)?.params;
    let run = |model| -> Result<Simulation> {
        let exc = Excitation::half_sine_g(accel_g, opts.duration_s)?;
        let mut c = SimulationConfig::new(p, opts.contact.clone(), exc, model);
        c.sample_interval_s = Some(0.1e-6);
        simulate(&c)
    };
    let (a, b) = rayon::join(|| run(ModelKind::TwoDof), || run(ModelKind::OneDof));
    Ok((a?, b?))
}

/// One row of a geometry sweep (derived relations).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GeometryRow {
    /// The varied dimension (H_m or L_f), m.
    pub dimension_m: f64,
    /// Sensor mass, kg.
    pub mass_kg: f64,
    /// Suspension stiffness, N/m.
    pub spring_stiffness_n_per_m: f64,
    /// Natural frequency, Hz.
    pub natural_frequency_hz: f64,
    /// Threshold, g.
    pub threshold_g: Option<f64>,
}

fn geometry_rows(
    dims: &[f64],
    make: fn(f64) -> Result<LatchParams>,
    opts: &StudyOptions,
) -> Result<Vec<GeometryRow>> {
    dims.par_iter()
        .map(|&d| {
            let p = make(d)?;
            let th = opts.threshold(p, &opts.contact)?;
            Ok(GeometryRow {
                dimension_m: d,
                mass_kg: p.mass_kg,
                spring_stiffness_n_per_m: p.spring_stiffness_n_per_m,
                natural_frequency_hz: p.natural_frequency_hz(),
                threshold_g: th.threshold_g,
            })
        })
        .collect()
}

/// Threshold against the mass height H_m (Fig. 17), design 2 otherwise.
pub fn mass_height_sweep(heights_m: &[f64], opts: &StudyOptions) -> Result<Vec<GeometryRow>> {
    geometry_rows(heights_m, scaling::design2_with_mass_height, opts)
}

/// Threshold against the spring length L_f (Fig. 18), design 2 otherwise.
pub fn spring_length_sweep(lengths_m: &[f64], opts: &StudyOptions) -> Result<Vec<GeometryRow>> {
    geometry_rows(lengths_m, scaling::design2_with_spring_length, opts)
}

/// One row of the contact-stiffness sensitivity study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensitivityRow {
    /// Design number.
    pub design: u32,
    /// Law label (`linear 5.57e5`, `Eq. (3)`, `table ...`, `linear k_c=...`).
    pub law: String,
    /// Secant stiffness of the law at 5 mN, N/m.
    pub secant_5mn_n_per_m: f64,
    /// Latching threshold, g.
    pub threshold_g: Option<f64>,
    /// Every latching window.
    pub windows: Vec<LatchWindow>,
    /// Reference pulse amplitude (1.2 × the design's nominal threshold), g.
    pub reference_g: f64,
    /// Time of first contact at the reference pulse, s.
    pub first_contact_s: Option<f64>,
    /// Time to latch (passing y0) at the reference pulse, s.
    pub past_latch_s: Option<f64>,
    /// First-bounce amplitude at the reference pulse, m.
    pub first_bounce_amplitude_m: Option<f64>,
    /// First loss-of-contact duration at the reference pulse, s.
    pub first_bounce_duration_s: Option<f64>,
    /// Peak contact force per latch at the reference pulse, N.
    pub peak_contact_force_n: f64,
}

/// For each design and law: the threshold and, at 1.2 × the design's
/// nominal threshold (60 g and 120 g; the paper's design-2 case is 120 g),
/// time to latch and first bounce.
pub fn sensitivity(
    designs: &[u32],
    laws: &[(String, ContactLaw)],
    opts: &StudyOptions,
) -> Result<Vec<SensitivityRow>> {
    let mut jobs = Vec::new();
    for &d in designs {
        for (name, law) in laws {
            jobs.push((d, name.clone(), law.clone()));
        }
    }
    jobs.par_iter()
        .map(|(d, name, law)| {
            let design = Design::table1(*d)?;
            let reference_g = 1.2 * design.nominal_threshold_g;
            let (th, sim) = rayon::join(
                || opts.threshold(design.params, law),
                || {
                    let mut c = opts.config(design.params, law, ModelKind::TwoDof);
                    c.excitation = Excitation::half_sine_g(reference_g, opts.duration_s)?;
                    c.t_end_s = super::model::default_end_time_s(&c.params, &c.excitation);
                    c.stop_when_latched = true;
                    simulate(&c)
                },
            );
            let (th, sim) = (th?, sim?);
            let s = &sim.summary;
            Ok(SensitivityRow {
                design: *d,
                law: name.clone(),
                secant_5mn_n_per_m: law.secant_stiffness(5e-3)?,
                threshold_g: th.threshold_g,
                windows: th.windows,
                reference_g,
                first_contact_s: s.first_contact_s,
                past_latch_s: s.past_latch_s,
                first_bounce_amplitude_m: s.first_bounce_amplitude_m,
                first_bounce_duration_s: s.first_bounce_duration_s,
                peak_contact_force_n: s.peak_contact_force_n,
            })
        })
        .collect()
}

/// Markdown table of sensitivity rows (for the write-up).
pub fn sensitivity_markdown(rows: &[SensitivityRow]) -> String {
    let f = |v: Option<f64>, s: f64, d: usize| {
        v.map_or("-".to_string(), |x| format!("{:.*}", d, x * s))
    };
    let mut out = String::from(
        "| design | contact law | secant at 5 mN (N/m) | threshold (g) | windows (g) | pulse (g) | first contact (ms) | past latch (ms) | first bounce (um) | loss of contact (us) | peak force (mN) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let windows: Vec<String> = r
            .windows
            .iter()
            .map(|w| match w.to_g {
                Some(t) => format!("{:.1}-{:.1}", w.from_g, t),
                None => format!("{:.1}-", w.from_g),
            })
            .collect();
        out.push_str(&format!(
            "| {} | {} | {:.3e} | {} | {} | {:.0} | {} | {} | {} | {} | {:.3} |\n",
            r.design,
            r.law,
            r.secant_5mn_n_per_m,
            f(r.threshold_g, 1.0, 1),
            windows.join(", "),
            r.reference_g,
            f(r.first_contact_s, 1e3, 4),
            f(r.past_latch_s, 1e3, 4),
            f(r.first_bounce_amplitude_m, 1e6, 3),
            f(r.first_bounce_duration_s, 1e6, 2),
            r.peak_contact_force_n * 1e3
        ));
    }
    out
}
