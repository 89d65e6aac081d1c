//! Several loads of one contact model solved together: each load's
//! active-set iteration on the dense condensed system, one after the other
//! (each warm-started from the previous load's set), then the recovery
//! solves u = K̂⁻¹ (b + Σ G_kᵀ z_k) and their corrections as
//! multi-right-hand-side solves over all the loads. A triangular solve
//! with k right-hand sides reads the factor once, so k loads cost about
//! as much as a few single ones (`latchfem bench` measures it).

use super::{ContactReport, ContactSolver};
use crate::contact::active_set::{self, IterationRecord};
use crate::contact::enforcement::{ContactOptions, Enforcement, MAX_CORRECTIONS};
use crate::error::{FemError, Result};

/// A load whose iteration converged and whose recovery is under way.
struct Pending {
    b: Vec<f64>,
    conv: active_set::Converged,
    z: Vec<f64>,
    u_f: Vec<f64>,
    log: Vec<IterationRecord>,
    solves: usize,
    /// The correction is below round-off, or the corrections are used up.
    done: bool,
}

impl ContactSolver {
    /// Solves the load vectors `fs` (N, all DOFs each) as
    /// [`ContactSolver::solve`] would one after the other, with the
    /// recovery solves batched. A load whose recovered displacement
    /// violates a row outside the tracked set is solved again on its own
    /// (which adds that row's column). Returns per load the displacement
    /// (m, all DOFs) and the report; `solves` counts the right-hand sides
    /// the load used.
    pub fn solve_many(
        &mut self,
        fs: &[Vec<f64>],
        enforcement: Enforcement,
        opts: ContactOptions,
    ) -> Result<Vec<(Vec<f64>, ContactReport)>> {
        enforcement.validate()?;
        if fs.iter().flatten().any(|x| !x.is_finite()) {
            return Err(FemError::NonFinite {
                phase: "contact load vector",
            });
        }
        let mut sols = Vec::with_capacity(fs.len());
        for f in fs {
            sols.push(self.load_solution(f)?);
        }
        let pending = self.iterate_and_recover(&sols, enforcement, opts)?;
        drop(sols);
        let mut out = Vec::with_capacity(fs.len());
        for (f, p) in fs.iter().zip(pending) {
            match p {
                Some(p) => {
                    let mut it = p.conv.iterate;
                    it.z = p.z;
                    out.push(self.finish(p.u_f, it, p.b, p.log, p.solves)?);
                }
                None => out.push(self.solve(f, enforcement, opts)?),
            }
        }
        Ok(out)
    }

    /// The iterations of every load, then their recoveries batched. None
    /// for a load that violates a row outside the tracked set.
    fn iterate_and_recover(
        &self,
        sols: &[(Vec<f64>, Vec<f64>, usize)],
        enforcement: Enforcement,
        opts: ContactOptions,
    ) -> Result<Vec<Option<Pending>>> {
        let n = self.model.sys.n_free();
        let mut start = self.active.clone();
        let mut pend = Vec::with_capacity(sols.len());
        let mut loads = Vec::with_capacity(sols.len());
        for (b, v, s) in sols {
            let load = self.load(v, enforcement);
            let mut log = Vec::new();
            let conv = active_set::iterate(
                &self.cond,
                &load,
                start,
                enforcement,
                opts.max_iterations,
                &mut log,
                0,
            )?;
            start = conv.iterate.active.clone();
            pend.push(Pending {
                b: b.clone(),
                z: conv.iterate.z.clone(),
                conv,
                u_f: Vec::new(),
                log,
                solves: *s,
                done: false,
            });
            loads.push(load);
        }
        // As ContactSolver::recover per load: at most 1 + MAX_CORRECTIONS
        // recovery solves, no correction read after the last.
        for round in 0..=MAX_CORRECTIONS {
            let open: Vec<usize> = (0..pend.len()).filter(|&i| !pend[i].done).collect();
            if open.is_empty() {
                break;
            }
            let mut rhs = Vec::with_capacity(n * open.len());
            for &i in &open {
                let p = &pend[i];
                rhs.extend(self.recovery_rhs(&p.b, &p.conv.iterate.unknowns, &p.z));
            }
            self.model.sys.solve_reduced(&mut rhs, open.len())?;
            for (q, &i) in open.iter().enumerate() {
                let p = &mut pend[i];
                p.u_f = rhs[q * n..(q + 1) * n].to_vec();
                p.solves += 1;
                if round == MAX_CORRECTIONS {
                    p.done = true;
                    continue;
                }
                match self.correction(&loads[i], &p.conv, &p.z, &p.u_f)? {
                    Some(e) => p.z.iter_mut().zip(e).for_each(|(z, e)| *z += e),
                    None => p.done = true,
                }
            }
        }
        Ok(pend
            .into_iter()
            .map(|p| {
                self.violated_rows(&p.u_f, enforcement)
                    .is_empty()
                    .then_some(p)
            })
            .collect())
    }
}
