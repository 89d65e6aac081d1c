//! The recovery of the displacement from a converged iterate:
//! u_f = K̂⁻¹ (b + Σ_k G_kᵀ z_k), with the condensed unknowns refined by
//! the residuals of their equations.
//!
//! # One solve per load
//! With P K̂ Pᵀ = L Lᵀ, y = L⁻¹ P b and W = L⁻¹ P G_cᵀ kept on the
//! candidates (`Condensed::forward`), G_j K̂⁻¹ b = W_jᵀ y for every
//! candidate row, and u_f = Pᵀ L⁻ᵀ (y + W z): the load needs one forward
//! sweep (for y) and one backward sweep (for u_f), one solve in all,
//! instead of a full solve for v = K̂⁻¹ b and another for u_f. The
//! refinement of z needs G_j u_f = W_jᵀ (y + W z), so it stays on the
//! candidates' rows of W. When a row outside the candidates has a solved
//! column, the gaps need G_j v for it, and the load takes the path with v
//! ([`Base::Full`]).

use super::ContactSolver;
use crate::contact::active_set::{self, Load};
use crate::contact::condensed::dot_sparse;
use crate::contact::enforcement::{CORRECTION_ROUNDOFF, MAX_CORRECTIONS};
use crate::error::{FemError, Result};

/// A load's solution of K̂ v = b, as far as it was taken.
#[derive(Clone, Debug)]
pub(crate) enum Base {
    /// v = K̂⁻¹ b (free numbering).
    Full(Vec<f64>),
    /// y = L⁻¹ P b (pivot order); G_j v = W_jᵀ y on the candidates.
    Forward(Vec<f64>),
}

/// A load's recovery under way.
struct Recovering {
    z: Vec<f64>,
    u_f: Vec<f64>,
    solves: usize,
    /// The correction is below round-off, or the corrections are used up.
    done: bool,
}

/// One load of [`ContactSolver::recover_all`]: b, its solution, the
/// load data and the converged iterate.
pub(crate) type Item<'a, 'b> = (&'b [f64], &'b Base, &'b Load<'a>, &'b active_set::Converged);

impl ContactSolver {
    /// G_j v for every row j, for each base (NaN where it is not known:
    /// off the candidates with [`Base::Forward`], where no row outside
    /// them is tracked). The forward bases share one product with W.
    pub(super) fn rows_times_many(&self, bases: &[&Base]) -> Vec<Vec<f64>> {
        let ys: Vec<&[f64]> = bases
            .iter()
            .filter_map(|b| match b {
                Base::Forward(y) => Some(y.as_slice()),
                Base::Full(_) => None,
            })
            .collect();
        let mut wy = Vec::new();
        if let Some(fwd) = self.cond.forward().filter(|_| !ys.is_empty()) {
            wy = fwd.dot(&ys.concat(), ys.len());
        }
        let m = self.cond.forward().map_or(0, |f| f.n_cols());
        let mut next = wy.chunks(m.max(1));
        bases
            .iter()
            .map(|b| match b {
                Base::Full(v) => self.rows_free.iter().map(|r| dot_sparse(r, v)).collect(),
                Base::Forward(_) => {
                    let wy = next.next().expect("one product per forward base");
                    (0..self.rows_free.len())
                        .map(|j| self.cond.candidate_position(j).map_or(f64::NAN, |q| wy[q]))
                        .collect()
                }
            })
            .collect()
    }

    /// One load's recovery ([`Self::recover_all`] of one): u_f, the
    /// refined z and the solves done.
    pub(super) fn recover(
        &self,
        b: &[f64],
        base: &Base,
        load: &Load<'_>,
        conv: &active_set::Converged,
    ) -> Result<(Vec<f64>, Vec<f64>, usize)> {
        let mut r = self.recover_all(&[(b, base, load, conv)])?;
        Ok(r.pop().expect("one recovery per load"))
    }

    /// The correction of the condensed unknowns `z` from the residuals of
    /// their equations, with `gu[p]` = G_j u_f for unknown p (row j) of
    /// the recovered u_f; None when it is below round-off
    /// ([`CORRECTION_ROUNDOFF`]).
    fn correction(
        &self,
        load: &Load<'_>,
        conv: &active_set::Converged,
        z: &[f64],
        gu: &[f64],
    ) -> Result<Option<Vec<f64>>> {
        let it = &conv.iterate;
        let na = it.active.len();
        let scale = it.z.iter().map(|x| x.abs()).fold(0.0f64, f64::max);
        let mut e: Vec<f64> = it
            .unknowns
            .iter()
            .enumerate()
            .map(|(p, &j)| {
                if p < na {
                    let mut v = gu[p] + self.shift[j] + self.ops.rows[j].g0;
                    if load.penalty {
                        v += load.area[j] / load.eps[j] * (z[p] - conv.lambda_bar[j]);
                    }
                    -v
                } else {
                    -(gu[p] - z[p] / self.rho[p - na])
                }
            })
            .collect();
        if it.lu.solve(&mut e, "the condensed contact system").is_err() {
            return Err(FemError::ContactUnsupported { active: na });
        }
        let de = e.iter().map(|x| x.abs()).fold(0.0f64, f64::max);
        Ok((de > CORRECTION_ROUNDOFF * scale).then_some(e))
    }

    /// The right-hand side b + Σ G_kᵀ z_k of the recovery.
    pub(super) fn recovery_rhs(&self, b: &[f64], unknowns: &[usize], z: &[f64]) -> Vec<f64> {
        let mut u_f = b.to_vec();
        for (p, &j) in unknowns.iter().enumerate() {
            for &(i, c) in &self.rows_free[j] {
                u_f[i] += c * z[p];
            }
        }
        u_f
    }

    /// u_f = K̂⁻¹ (b + Σ_k G_kᵀ z_k) for each item, with the condensed
    /// unknowns refined by the residuals of their equations evaluated
    /// with the recovered u (the springs of C0 are stiff, so a small error
    /// in z_c would leave a spurious force on the bodies held by contact),
    /// at most [`MAX_CORRECTIONS`] times. Loads with [`Base::Forward`]
    /// refine on W and take one backward sweep each; the others take at
    /// most 1 + [`MAX_CORRECTIONS`] recovery solves. The sweeps and solves
    /// of all loads are multi-right-hand-side. Returns per load u_f, the
    /// refined z and the solves it used.
    pub(crate) fn recover_all(
        &self,
        items: &[Item<'_, '_>],
    ) -> Result<Vec<(Vec<f64>, Vec<f64>, usize)>> {
        let n = self.model.sys.n_free();
        let mut rec: Vec<Recovering> = items
            .iter()
            .map(|(_, _, _, c)| Recovering {
                z: c.iterate.z.clone(),
                u_f: Vec::new(),
                solves: 0,
                done: false,
            })
            .collect();
        let forward: Vec<usize> = (0..items.len())
            .filter(|&i| matches!(items[i].1, Base::Forward(_)))
            .collect();
        if !forward.is_empty() {
            let mut x = self.refine_on_w(items, &forward, &mut rec)?;
            if !self
                .model
                .sys
                .solver()
                .backward_in_place(&mut x, forward.len())
            {
                unreachable!("a forward base only on a supernodal factor");
            }
            for (q, &i) in forward.iter().enumerate() {
                rec[i].u_f = x[q * n..(q + 1) * n].to_vec();
                rec[i].solves = 1;
                rec[i].done = true;
            }
        }
        for round in 0..=MAX_CORRECTIONS {
            let open: Vec<usize> = (0..rec.len()).filter(|&i| !rec[i].done).collect();
            if open.is_empty() {
                break;
            }
            let mut rhs = Vec::with_capacity(n * open.len());
            for &i in &open {
                let (b, _, _, conv) = items[i];
                rhs.extend(self.recovery_rhs(b, &conv.iterate.unknowns, &rec[i].z));
            }
            self.model.sys.solve_reduced(&mut rhs, open.len())?;
            for (q, &i) in open.iter().enumerate() {
                let (_, _, load, conv) = items[i];
                let r = &mut rec[i];
                r.u_f = rhs[q * n..(q + 1) * n].to_vec();
                r.solves += 1;
                if round == MAX_CORRECTIONS {
                    r.done = true;
                    continue;
                }
                let gu: Vec<f64> = conv
                    .iterate
                    .unknowns
                    .iter()
                    .map(|&j| dot_sparse(&self.rows_free[j], &r.u_f))
                    .collect();
                match self.correction(load, conv, &r.z, &gu)? {
                    Some(e) => r.z.iter_mut().zip(e).for_each(|(z, e)| *z += e),
                    None => r.done = true,
                }
            }
        }
        Ok(rec.into_iter().map(|r| (r.u_f, r.z, r.solves)).collect())
    }

    /// X = Y + W Z for the items `idx` (all with [`Base::Forward`];
    /// pivot order, n × k), with their z refined on W: G_j u_f = W_jᵀ x
    /// for the unknowns, which are all candidates while W is kept. Every
    /// product with W serves all the items.
    fn refine_on_w(
        &self,
        items: &[Item<'_, '_>],
        idx: &[usize],
        rec: &mut [Recovering],
    ) -> Result<Vec<f64>> {
        let fwd = self
            .cond
            .forward()
            .expect("a forward base only while W is kept");
        let (m, k) = (fwd.n_cols(), idx.len());
        let cols: Vec<Vec<usize>> = idx
            .iter()
            .map(|&i| {
                let unknowns = &items[i].3.iterate.unknowns;
                unknowns
                    .iter()
                    .map(|&j| {
                        self.cond
                            .candidate_position(j)
                            .expect("the unknowns are candidates while W is kept")
                    })
                    .collect()
            })
            .collect();
        let mut y = Vec::new();
        for &i in idx {
            let Base::Forward(yi) = items[i].1 else {
                unreachable!("called for forward bases")
            };
            y.extend_from_slice(yi);
        }
        let combine = |rec: &[Recovering]| {
            let mut zm = vec![0.0; m * k];
            for (c, &i) in idx.iter().enumerate() {
                for (&q, &z) in cols[c].iter().zip(&rec[i].z) {
                    zm[c * m + q] += z;
                }
            }
            let mut x = y.clone();
            fwd.add_to(&zm, k, &mut x);
            x
        };
        let mut x = combine(rec);
        let mut open = vec![true; k];
        for _ in 0..MAX_CORRECTIONS {
            let wx = fwd.dot(&x, k);
            let mut changed = false;
            for (c, &i) in idx.iter().enumerate() {
                if !open[c] {
                    continue;
                }
                let gu: Vec<f64> = cols[c].iter().map(|&q| wx[c * m + q]).collect();
                let (_, _, load, conv) = items[i];
                match self.correction(load, conv, &rec[i].z, &gu)? {
                    Some(e) => {
                        rec[i].z.iter_mut().zip(e).for_each(|(z, e)| *z += e);
                        changed = true;
                    }
                    None => open[c] = false,
                }
            }
            if !changed {
                break;
            }
            x = combine(rec);
        }
        Ok(x)
    }
}
