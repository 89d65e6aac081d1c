//! A contact scene's model: the mortar rows of its pairs, factorised once,
//! solved for any number of loads, with the body partition and the force
//! balance of each load.

use super::build::{constraints, load_vector, scale_for_total_force};
use super::outputs::ContactResult;
use super::schema::{axis, LoadedScene};
use super::validate::enforcement_of;

/// A contact scene's model, factorised once, for any number of loads.
pub struct ContactModel {
    /// The solver.
    pub solver: fem::contact::ContactSolver,
    /// Enforcement.
    pub enforcement: fem::contact::Enforcement,
    /// Options.
    pub options: fem::contact::ContactOptions,
    /// Support nodes.
    pub support_nodes: Vec<usize>,
    /// Build timings.
    pub timings: fem::contact::BuildTimings,
    /// The bodies on either side of the contact.
    pub bodies: fem::contact::BodyPartition,
    /// The candidate rule the model was factorised for.
    pub candidates: fem::contact::Candidates,
}

/// Factor on Eq. (3)'s approach at the largest force in the bound of the
/// candidate rows' initial gap: a row can only close if its gap is below
/// the approach of the bodies, which the FEM puts 6-9% above Eq. (3) on
/// the study's meshes (docs/verification.md §5); 2 leaves room for any
/// design, and a row beyond it is still handled exactly (at the cost of a
/// full solve).
pub const CANDIDATE_GAP_SAFETY: f64 = 2.0;

/// The candidate rows of a scene whose model will be solved up to the
/// physical total force `max_force_n` (N): `[[contact]] candidate_gap`
/// (m) if given; else, with `[geometry]`, [`CANDIDATE_GAP_SAFETY`] times
/// Eq. (3)'s approach at that force; else every row.
pub fn candidates_for(ls: &LoadedScene, max_force_n: Option<f64>) -> fem::contact::Candidates {
    let mut c = fem::contact::Candidates {
        condensation: ls
            .scene
            .contact
            .first()
            .and_then(|c| super::validate::condensation_of(c).ok())
            .unwrap_or_default(),
        ..Default::default()
    };
    if let Some(g) = ls.scene.contact.first().and_then(|c| c.candidate_gap) {
        c.gap_m = Some(g);
        return c;
    }
    let force = max_force_n.or_else(|| {
        let sf = ls.scene.symmetry_factor.unwrap_or(1.0);
        let f = super::build::load_magnitude(ls) * sf;
        (f > 0.0).then_some(f)
    });
    if let (Some(g), Some(f)) = (&ls.scene.geometry, force) {
        let approach =
            crate::contact_law::PuttockThwaite::new(ls.elastic.contact, g.radius, g.length)
                .and_then(|pt| pt.deflection(f.min(pt.monotone_force_limit_n())));
        if let Ok(d) = approach {
            c.gap_m = Some(CANDIDATE_GAP_SAFETY * d);
        }
    }
    c
}

/// Builds the contact model of a scene with contact pairs, for loads up
/// to the scene's own.
pub fn contact_model(ls: &LoadedScene) -> Result<ContactModel, fem::FemError> {
    contact_model_for(ls, None)
}

/// Builds the contact model of a scene with contact pairs, for loads up
/// to the physical total force `max_force_n` (N; None: the scene's own).
pub fn contact_model_for(
    ls: &LoadedScene,
    max_force_n: Option<f64>,
) -> Result<ContactModel, fem::FemError> {
    use fem::contact::{ContactOptions, ContactPair, ContactSolver, Master, MortarOperator};
    let mesh = &ls.mesh;
    let (cons, support_nodes) = constraints(ls)?;
    let pairs: Vec<ContactPair> = ls
        .scene
        .contact
        .iter()
        .map(|c| ContactPair {
            slave: c.slave.clone(),
            master: match (&c.master, &c.rigid_plane) {
                (Some(m), _) => Master::Surface(m.clone()),
                (None, Some(p)) => Master::RigidPlane {
                    point: p.point,
                    normal: p.normal,
                },
                (None, None) => unreachable!("validated"),
            },
        })
        .collect();
    let ops = MortarOperator::new(mesh, &pairs)?;
    let bodies = fem::contact::body_partition(mesh, &ops);
    let enforcement = enforcement_of(&ls.scene.contact[0]).map_err(|(k, v, e)| {
        fem::FemError::InvalidParameter {
            name: format!("contact[0].{k}"),
            value: v,
            expected: e.into(),
        }
    })?;
    let options = ContactOptions {
        max_iterations: ls.scene.contact[0]
            .max_iterations
            .unwrap_or(ContactOptions::default().max_iterations),
    };
    let candidates = candidates_for(ls, max_force_n);
    let (solver, timings) = ContactSolver::new(
        mesh,
        &ls.material,
        ls.elastic.normal_modulus_pa,
        cons,
        ops,
        ls.ordering,
        candidates,
    )?;
    Ok(ContactModel {
        solver,
        enforcement,
        options,
        support_nodes,
        timings,
        bodies,
        candidates,
    })
}

/// One solved load of a contact model.
#[derive(Clone, Debug)]
pub struct ContactLoadResult {
    /// Displacement, m.
    pub u: Vec<f64>,
    /// The solver's report.
    pub report: fem::contact::ContactReport,
    /// The contact block of result.json.
    pub summary: ContactResult,
    /// Solve time, s.
    pub time_s: f64,
}

impl ContactModel {
    /// Solves the scene's loads scaled to the physical total force
    /// `force_n` (N; [`scale_for_total_force`]).
    pub fn solve_total_force(
        &mut self,
        ls: &LoadedScene,
        force_n: f64,
    ) -> Result<ContactLoadResult, fem::FemError> {
        let scale =
            scale_for_total_force(ls, force_n).ok_or_else(|| fem::FemError::InvalidParameter {
                name: format!("{}: [[load]]", ls.path.display()),
                value: "no force load".into(),
                expected: "a force load to scale to the total force".into(),
            })?;
        self.solve(ls, scale)
    }

    /// Solves the scene's loads scaled by `scale`.
    pub fn solve(
        &mut self,
        ls: &LoadedScene,
        scale: f64,
    ) -> Result<ContactLoadResult, fem::FemError> {
        let t = std::time::Instant::now();
        let f = load_vector(ls, scale)?;
        let (u, report) = self.solver.solve(&f, self.enforcement, self.options)?;
        Ok(self.result(ls, &f, u, report, t.elapsed().as_secs_f64()))
    }

    /// Solves the scene's loads scaled to each physical total force of
    /// `forces_n` (N), with the recovery solves batched
    /// ([`fem::contact::ContactSolver::solve_many`]); the answers are those
    /// of [`Self::solve_total_force`] one after the other, to round-off.
    /// Each result's time is the batch's wall time shared equally.
    pub fn solve_total_forces(
        &mut self,
        ls: &LoadedScene,
        forces_n: &[f64],
    ) -> Result<Vec<ContactLoadResult>, fem::FemError> {
        let t = std::time::Instant::now();
        let mut fs = Vec::with_capacity(forces_n.len());
        for &force in forces_n {
            let scale = scale_for_total_force(ls, force).ok_or_else(|| {
                fem::FemError::InvalidParameter {
                    name: format!("{}: [[load]]", ls.path.display()),
                    value: "no force load".into(),
                    expected: "a force load to scale to the total force".into(),
                }
            })?;
            fs.push(load_vector(ls, scale)?);
        }
        let solved = self
            .solver
            .solve_many(&fs, self.enforcement, self.options)?;
        let share = t.elapsed().as_secs_f64() / forces_n.len().max(1) as f64;
        Ok(fs
            .iter()
            .zip(solved)
            .map(|(f, (u, report))| self.result(ls, f, u, report, share))
            .collect())
    }

    /// The force balance, half-width and contact block of one solved load.
    /// The reaction K u − f, a product with the whole stiffness, is left to
    /// the callers that use it ([`fem::contact::ContactSolver::reaction`]):
    /// the load sweeps of `fig9` and `law` read only the displacements.
    fn result(
        &self,
        ls: &LoadedScene,
        f: &[f64],
        u: Vec<f64>,
        report: fem::contact::ContactReport,
        time_s: f64,
    ) -> ContactLoadResult {
        // Force balance of the bodies held by contact, along the applied
        // load. (Across the load, the symmetry planes carry the lateral
        // resultant of the pressure of a quarter model.)
        let balance = fem::contact::force_balance(&self.bodies, f, report.contact_force);
        let half_width_m = match &ls.scene.output.half_width {
            Some(h) => {
                let along = axis(&h.along).expect("validated");
                let across = axis(&h.across).expect("validated");
                let tol = 1e-3
                    * self
                        .solver
                        .rows()
                        .rows
                        .iter()
                        .map(|r| r.depth)
                        .fold(f64::INFINITY, f64::min);
                fem::contact::half_width(
                    self.solver.rows(),
                    &report,
                    along,
                    across,
                    h.line,
                    h.at,
                    tol,
                )
            }
            None => None,
        };
        let summary = ContactResult {
            enforcement: format!("{:?}", self.enforcement),
            iterations: report.iterations,
            active_points: report.active_points,
            candidate_points: self.solver.rows().rows.len(),
            max_penetration_m: report.max_penetration_m,
            force_balance_rel: balance,
            contact_force_n: report.contact_force,
            half_width_m,
            max_pressure_pa: report.pressure.iter().fold(0.0f64, |m, p| m.max(*p)),
            solves: report.solves,
            candidate_rows: self.solver.candidate_rows().len(),
            trailing_dofs: self.solver.trailing_dofs(),
            full_solve_columns: self.solver.solved_columns(),
            log: report
                .log
                .iter()
                .map(super::outputs::IterationLine::from)
                .collect(),
        };
        ContactLoadResult {
            u,
            report,
            summary,
            time_s,
        }
    }
}
