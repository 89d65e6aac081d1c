//! The converged references the report measures errors against: the
//! least-squares fit of a self-similar mesh family ([`richardson`],
//! [`reference_of`]), the plateau bound read off five levels
//! ([`plateau_estimate`], [`remaining_change`]), the length study's
//! references and the default length over the Fig. 9 forces.

pub mod richardson;

use std::collections::BTreeMap;

use anyhow::Context;
use serde::Serialize;

use super::plan::{Plan, Solved, CONVERGENCE_FORCES_N};
use super::text::rel;
use crate::study::{MeshSpec, Record, SceneKind, PLATEAU_RADIUS_M, SMALL_PLATEAU_RADIUS_M};

/// The converged value of one quantity from a mesh family: the
/// least-squares fit over every level ([`richardson::fit`], primary) and
/// the three-level Richardson of the finest triplet (reported).
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize)]
pub struct Estimate {
    /// φ∞ of the fit.
    pub value: f64,
    /// Its uncertainty U.
    pub error: f64,
    /// Order of the fit.
    pub order: f64,
    /// Standard deviation of the fit.
    pub sigma: f64,
    /// Observed order of the finest three levels (NaN if they oscillate).
    pub order_three_level: f64,
    /// Three-level extrapolation of the finest triplet.
    pub value_three_level: f64,
    /// The finest three levels converge monotonically.
    pub monotone: bool,
}

impl Estimate {
    /// A value with a bound read off levels, not fitted: the fit's fields
    /// are NaN and `monotone` false.
    pub fn bound(value: f64, error: f64) -> Self {
        Estimate {
            value,
            error,
            order: f64::NAN,
            sigma: f64::NAN,
            order_three_level: f64::NAN,
            value_three_level: f64::NAN,
            monotone: false,
        }
    }

    /// U/φ∞.
    pub fn rel_error(&self) -> f64 {
        self.error / self.value
    }
}

/// A converged reference: per force, the extrapolated deflection.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    /// Scene and element it comes from.
    pub source: String,
    /// Forces, N.
    pub forces_n: Vec<f64>,
    /// Estimate per force.
    pub extrapolation: Vec<Estimate>,
}

impl Reference {
    /// The estimate at force `f` (N), if the reference has it.
    pub fn at(&self, f: f64) -> Option<&Estimate> {
        self.forces_n
            .iter()
            .position(|x| (x - f).abs() <= 1e-12 * f)
            .map(|i| &self.extrapolation[i])
    }

    /// The largest U/φ∞ over the forces.
    pub fn max_rel_error(&self) -> f64 {
        self.extrapolation
            .iter()
            .map(|e| e.error / e.value)
            .fold(0.0, f64::max)
    }

    /// U/φ∞ per force.
    pub fn rel_errors(&self) -> Vec<f64> {
        self.extrapolation
            .iter()
            .map(|e| e.error / e.value)
            .collect()
    }
}

/// Extrapolates the deflections of `recs` (one mesh family) per force.
pub fn reference_of(recs: &[&Record], source: &str) -> Option<Reference> {
    let forces = recs.first()?.forces_n.clone();
    let mut ex = Vec::new();
    for i in 0..forces.len() {
        let lv: Vec<(f64, f64)> = recs
            .iter()
            .map(|r| (r.free_dofs as f64, r.deflection_m[i]))
            .collect();
        let f = richardson::fit(&lv)?;
        let x = richardson::extrapolate(&lv)?;
        ex.push(Estimate {
            value: f.value,
            error: f.error,
            order: f.order,
            sigma: f.sigma,
            order_three_level: x.order,
            value_three_level: x.value,
            monotone: x.monotone,
        });
    }
    Some(Reference {
        source: source.into(),
        forces_n: forces,
        extrapolation: ex,
    })
}

pub use crate::study::bounds::remaining_change;

/// The plateau reference from five solves at one force: the base mesh,
/// its coarser and finer h_c neighbours, and its coarser and finer g
/// neighbours (at the base h_c). The value is the g-refined solve (g is
/// the larger of the two remaining errors at 5 and 10 mN in
/// docs/verification/plateau.md); U adds the [`remaining_change`] of h_c
/// and of g. A bound read off the levels, not a Richardson fit: the
/// plateau levels are not self-similar (h_c and g are refined separately,
/// to keep the DOFs affordable), and where they scatter the band is all a
/// bound can say.
pub fn plateau_estimate(
    hc_coarse: f64,
    base: f64,
    hc_fine: f64,
    g_coarse: f64,
    g_fine: f64,
) -> (f64, f64) {
    (
        g_fine,
        remaining_change(hc_coarse, base, hc_fine) + remaining_change(g_coarse, base, g_fine),
    )
}

/// Every reference of a run.
pub struct References {
    /// Per (scene, element): the graded family's fit (§1).
    pub graded: BTreeMap<(String, String), Reference>,
    /// Per scene: the plateau bound (§1b; empty in the quick run).
    pub plateau: BTreeMap<String, Reference>,
    /// Per plateau scene: the d_c = [`PLATEAU_RADIUS_M`] family's own
    /// 0.5 mN bound (value, U; m) that the 0.5 mN family replaced, None
    /// without that family.
    pub general_small: BTreeMap<String, Option<(f64, f64)>>,
    /// Per study length (m): pair-quarter TET10 over the Fig. 9 forces.
    pub lengths: Vec<(f64, Reference)>,
    /// The default length over the Fig. 9 forces (§5).
    pub default_length: Reference,
}

fn key(s: &str, e: &str) -> (String, String) {
    (s.to_string(), e.to_string())
}

impl References {
    /// Fits and bounds every family of `solved`.
    pub fn compute(plan: &Plan, solved: &Solved) -> anyhow::Result<Self> {
        let all = &solved.records;
        let mut graded = BTreeMap::new();
        for (k, idx) in &solved.families {
            let recs: Vec<&Record> = idx.iter().map(|&i| &all[i]).collect();
            let r = reference_of(&recs, &format!("{} {}", k.0, k.1))
                .with_context(|| format!("extrapolating {} {}", k.0, k.1))?;
            graded.insert(k.clone(), r);
        }
        let mut plateau = BTreeMap::new();
        let mut general_small = BTreeMap::new();
        for (scene, idx) in &solved.plateau {
            let small = solved.plateau_small.get(scene).map_or(&[][..], |v| &v[..]);
            let (r, g) = plateau_reference(plan, all, scene, idx, small);
            plateau.insert(scene.clone(), r);
            general_small.insert(scene.clone(), g);
        }
        let mut lengths = Vec::new();
        for l in &solved.lengths {
            lengths.push((l.length_m, law_reference(l)?));
        }
        let default_length = default_length_reference(solved, &graded)?;
        Ok(References {
            graded,
            plateau,
            general_small,
            lengths,
            default_length,
        })
    }

    /// The graded fit of (scene, element), e.g. ("pair-quarter", "TET10").
    pub fn graded(&self, scene: &str, element: &str) -> &Reference {
        &self.graded[&key(scene, element)]
    }

    /// pair-quarter TET10's graded fit: the reference of §3-§5.
    pub fn pq(&self) -> &Reference {
        self.graded("pair-quarter", "TET10")
    }

    /// plane-quarter TET10's graded fit.
    pub fn plane(&self) -> &Reference {
        self.graded("plane-quarter", "TET10")
    }

    /// The reference of the speed table for a scene: the plateau bound
    /// where the run has it (full run; tighter), else the graded fit;
    /// pair and the pair-quarter meshes are measured against pair-quarter.
    pub fn speed(&self, scene: SceneKind) -> &Reference {
        if scene == SceneKind::PlaneQuarter {
            self.plateau.get("plane-quarter").unwrap_or(self.plane())
        } else {
            self.plateau.get("pair-quarter").unwrap_or(self.pq())
        }
    }

    /// The speed reference of a record's scene.
    pub fn speed_of(&self, r: &Record) -> &Reference {
        self.speed(r.config.scene)
    }

    /// The largest |δ − δ∞|/δ∞ of a record over its forces against its
    /// speed reference.
    pub fn max_err(&self, r: &Record) -> f64 {
        (0..r.forces_n.len())
            .map(|j| err_of(r, self.speed_of(r), j).abs())
            .fold(0.0, f64::max)
    }
}

/// (δ − δ∞)/δ∞ of force `i` of a record against `reference` (NaN where
/// the reference lacks the force).
pub fn err_of(r: &Record, reference: &Reference, i: usize) -> f64 {
    reference
        .at(r.forces_n[i])
        .map(|e| rel(r.deflection_m[i], e.value))
        .unwrap_or(f64::NAN)
}

/// The plateau bound of one scene, and the general family's own 0.5 mN
/// bound where the 0.5 mN family replaces it.
fn plateau_reference(
    plan: &Plan,
    all: &[Record],
    scene: &str,
    idx: &[usize],
    idx_small: &[usize],
) -> (Reference, Option<(f64, f64)>) {
    let conv_forces = CONVERGENCE_FORCES_N.to_vec();
    let (dc, ds) = (PLATEAU_RADIUS_M, SMALL_PLATEAU_RADIUS_M);
    let find = |set: &[usize], (hc, g): (f64, f64), dc: f64| {
        set.iter()
            .copied()
            .find(|&i| all[i].config.mesh == MeshSpec::Plateau { hc, g, dc })
            .expect("plateau_ref levels are members of plateau")
    };
    let [c, b, h, gc, gg] = plan.plateau_ref.map(|l| find(idx, l, dc));
    let small = plan.plateau_small.map(|levels| {
        let [c, b, h, gc, gg] = levels.map(|l| find(idx_small, l, ds));
        let d = |i: usize| all[i].deflection_m[0];
        plateau_estimate(d(c), d(b), d(h), d(gc), d(gg))
    });
    let mut general_small = None;
    let extrapolation = (0..conv_forces.len())
        .map(|j| {
            let d = |i: usize| all[i].deflection_m[j];
            let (mut value, mut error) = plateau_estimate(d(c), d(b), d(h), d(gc), d(gg));
            if j == 0 {
                if let Some((v, e)) = small {
                    // The force-specific family resolves the 0.5 mN
                    // patch; the general one's bound is kept for the
                    // report.
                    general_small = Some((value, error));
                    (value, error) = (v, e);
                }
            }
            Estimate::bound(value, error)
        })
        .collect();
    let r = Reference {
        source: format!("{scene} TET10 plateau"),
        forces_n: conv_forces,
        extrapolation,
    };
    (r, general_small)
}

/// A length of the study as `latchfem law` certified it: per force the
/// finest level's deflection with its bound
/// ([`crate::law::certify::level_bound`]); no fit, so the fit's fields are
/// NaN.
fn law_reference(l: &super::cache::LengthLaw) -> anyhow::Result<Reference> {
    let c = &l.certified;
    let f = c.finest();
    let extrapolation = f
        .deflection_m
        .iter()
        .zip(&c.bound_m)
        .map(|(&value, b)| {
            let error = b.with_context(|| {
                format!(
                    "a = {:e} m: fewer than three levels solved, no bound",
                    l.length_m
                )
            })?;
            Ok(Estimate::bound(value, error))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Reference {
        source: format!(
            "law path a = {:e} m, finest s = {:.3} ({} free DOFs)",
            l.length_m, f.scale, f.free_dofs
        ),
        forces_n: l.forces_n.clone(),
        extrapolation,
    })
}

/// The default length over 0.1-10 mN for the laws: the convergence
/// family's finest levels re-solved at the eight forces, with U at least
/// §1's largest relative U, and §1's six-level values where it has the
/// force.
fn default_length_reference(
    solved: &Solved,
    graded: &BTreeMap<(String, String), Reference>,
) -> anyhow::Result<Reference> {
    let recs: Vec<&Record> = solved
        .default_length
        .iter()
        .map(|&i| &solved.records[i])
        .collect();
    let mut r = reference_of(&recs, "pair-quarter TET10 a = 22.8 um (8 forces)")
        .context("extrapolating the default length")?;
    // Three levels fit exactly (no scatter term): the six-level study
    // of §1 sets the floor of the relative uncertainty.
    let six = graded.get(&key("pair-quarter", "TET10"));
    let floor = six
        .map(|x| {
            x.extrapolation
                .iter()
                .map(|e| e.error / e.value)
                .fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    for e in &mut r.extrapolation {
        e.error = e.error.max(floor * e.value);
    }
    // Where §1 has the force, its six-level value is the better one.
    if let Some(six) = six {
        for (i, f) in r.forces_n.clone().iter().enumerate() {
            if let Some(e) = six.at(*f) {
                r.extrapolation[i] = *e;
            }
        }
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::{plateau_estimate, remaining_change};

    /// Goal: a monotone, shrinking sequence leaves its geometric remainder,
    /// at least the last change; oscillating, growing or stalled levels
    /// leave their band. Binary fractions, so exact.
    #[test]
    fn remaining_change_follows_the_levels() {
        // Ratio 1/4: remainder 1/3 of the last change, raised to the change.
        assert_eq!(remaining_change(0.0, 1.0, 1.25), 0.25);
        // Ratio 3/4: remainder 3 times the last change.
        assert_eq!(remaining_change(0.0, 1.0, 1.75), 2.25);
        assert_eq!(remaining_change(2.0, 1.0, 0.25), 2.25);
        // Oscillating: the band (the larger change, here the first).
        assert_eq!(remaining_change(2.0, 1.0, 1.25), 1.0);
        // Growing: the band (the last change).
        assert_eq!(remaining_change(0.75, 1.0, 1.5), 0.5);
        // Stalled at the first change: the band.
        assert_eq!(remaining_change(1.0, 1.0, 1.5), 0.5);
        // Converged at the last change: the first change bounds it.
        assert_eq!(remaining_change(0.5, 1.0, 1.0), 0.5);
    }

    /// Goal: the plateau bound takes the g-refined value and adds the h_c
    /// and g remainders in magnitude, whatever their signs (a cancelling
    /// pair must not shrink the bound).
    #[test]
    fn plateau_bound_adds_both_remainders() {
        // h_c: ratio 1/4 -> 0.25; g: oscillating, band 0.5.
        assert_eq!(plateau_estimate(0.0, 1.0, 1.25, 1.5, 1.25), (1.25, 0.75));
        // Mirrored signs give the same U.
        assert_eq!(plateau_estimate(2.0, 1.0, 0.75, 0.5, 0.75), (0.75, 0.75));
        assert_eq!(plateau_estimate(1.0, 1.0, 1.0, 1.0, 1.0), (1.0, 0.0));
    }
}
