//! Several loads of one contact model solved together: each load's
//! active-set iteration on the dense condensed system, one after the other
//! (each warm-started from the previous load's set), then the recovery
//! solves u = K̂⁻¹ (b + Σ G_kᵀ z_k) and their corrections as
//! multi-right-hand-side solves over all the loads. A triangular solve
//! with k right-hand sides reads the factor once, so k loads cost about
//! as much as a few single ones (`latchfem bench` measures it).

use super::{Base, ContactReport, ContactSolver};
use crate::contact::active_set::{self, IterationRecord};
use crate::contact::enforcement::{ContactOptions, Enforcement};
use crate::error::{FemError, Result};

/// A load whose iteration converged.
struct Pending {
    b: Vec<f64>,
    conv: active_set::Converged,
    log: Vec<IterationRecord>,
    solves: usize,
    /// Recovered by the one-sweep path ([`Base::Forward`]).
    forward: bool,
}

/// A converged load ready to finish: (u_f, refined z, its data).
type Recovered = (Vec<f64>, Vec<f64>, Pending);

impl ContactSolver {
    /// Solves the load vectors `fs` (N, all DOFs each) as
    /// [`ContactSolver::solve`] would one after the other, with the
    /// recovery solves batched. A load whose recovered displacement
    /// violates a row outside the tracked set is solved again on its own
    /// (which adds that row's column), as is one whose one-sweep recovery
    /// fails its residual check (on the path with v in full, as
    /// [`ContactSolver::solve`] does). Returns per load the displacement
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
        // K̂ u_f of every recovered load in one pass over the matrix.
        let n = self.model.sys.n_free();
        let done: Vec<&[f64]> = pending.iter().flatten().map(|r| r.0.as_slice()).collect();
        let mut ku = vec![0.0; n * done.len()];
        self.model
            .sys
            .reduced_matmat(&done.concat(), &mut ku, done.len());
        drop(done);
        let mut ku = ku.chunks(n.max(1));
        let mut out = Vec::with_capacity(fs.len());
        for (f, p) in fs.iter().zip(pending) {
            match p {
                Some((u_f, z, p)) => {
                    let mut it = p.conv.iterate;
                    it.z = z;
                    let kuq = ku.next().expect("one product per recovered load");
                    match self.finish_with(u_f, kuq, it, p.b, p.log, p.solves) {
                        Err(FemError::Residual { .. }) if p.forward => {
                            self.forward_recovery = false;
                            out.push(self.solve(f, enforcement, opts)?);
                        }
                        done => out.push(done?),
                    }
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
        sols: &[(Vec<f64>, Base, usize)],
        enforcement: Enforcement,
        opts: ContactOptions,
    ) -> Result<Vec<Option<Recovered>>> {
        let mut start = self.active.clone();
        let mut pend = Vec::with_capacity(sols.len());
        let mut loads = Vec::with_capacity(sols.len());
        let bases: Vec<&Base> = sols.iter().map(|(_, base, _)| base).collect();
        let gvs = self.rows_times_many(&bases);
        for ((b, base, s), gv) in sols.iter().zip(&gvs) {
            let load = self.load_from(gv, enforcement);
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
                conv,
                log,
                solves: *s,
                forward: matches!(base, Base::Forward(_)),
            });
            loads.push(load);
        }
        let items: Vec<_> = pend
            .iter()
            .zip(&loads)
            .zip(sols)
            .map(|((p, l), (_, base, _))| (p.b.as_slice(), base, l, &p.conv))
            .collect();
        let recovered = self.recover_all(&items)?;
        drop(items);
        Ok(recovered
            .into_iter()
            .zip(pend)
            .map(|((u_f, z, s), mut p)| {
                p.solves += s;
                self.violated_rows(&u_f, enforcement)
                    .is_empty()
                    .then_some((u_f, z, p))
            })
            .collect())
    }
}
