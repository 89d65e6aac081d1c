//! Mixed precision: solves of the double-precision reduced system
//! A x = b with a single-precision factor M = L̃ L̃ᵀ ≈ A (half the factor's
//! memory), its accuracy restored in double precision by
//! - iterative refinement, x ← x + M⁻¹ (b − A x), which converges when
//!   ‖I − M⁻¹A‖ < 1, i.e. roughly κ(A)·2⁻²⁴ < 1 (Higham, Accuracy and
//!   Stability of Numerical Algorithms, 2nd ed., SIAM 2002, §12.1);
//! - conjugate gradients preconditioned by M, which converges for any
//!   symmetric positive definite M, in a number of steps set by the
//!   spread of the eigenvalues of M⁻¹A around 1.
//!
//! Residuals and updates are f64 (A x with the f64 values), so both reach
//! the double-precision residual floor when they converge.

use crate::error::{FemError, Result};
use crate::vec3::norm_slice as norm;

/// What a mixed-precision solve needs of a system (the reduced system with
/// its f32 factor implements it: `system::ReducedSystem::single_operator`).
pub trait Operator {
    /// Dimension.
    fn n(&self) -> usize;
    /// y = A x, in f64.
    fn apply(&self, x: &[f64], y: &mut [f64]);
    /// y = |A| |x| entrywise, the scale of the round-off of A x.
    fn apply_abs(&self, x: &[f64], y: &mut [f64]);
    /// x ← M⁻¹ x with the single-precision factor M ≈ A.
    fn precondition(&self, x: &mut [f64]);
}

/// How the single-precision factor's solves are corrected.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Correction {
    /// Iterative refinement.
    Refinement,
    /// Conjugate gradients preconditioned by the factor.
    Pcg,
}

/// A mixed-precision solve.
#[derive(Clone, Debug)]
pub struct MixedSolve {
    /// The solution.
    pub x: Vec<f64>,
    /// ‖b − A x‖/‖b‖ after each step (the first after the first solve
    /// with the single factor).
    pub residuals: Vec<f64>,
    /// True when the residual reached the tolerance.
    pub converged: bool,
    /// True when it did not, because the residual stalled (stopped halving:
    /// over one step for refinement, over the last [`STALL_STEPS`] for
    /// PCG). That is the f64 floor of b − A x when the steps before shrank
    /// it geometrically; it can also be the limit of a poor f32
    /// preconditioner (the residual is then above the f64 factor's).
    pub stalled: bool,
}

/// Solves A x = b (`sys`'s reduced values, factorised once in f32 as `f`)
/// to the relative residual `tol` in at most `max_steps` corrections;
/// `tol` ≤ 0 asks for the f64 floor, [`FLOOR_FACTOR`] · ε ‖|A||x₀| + |b|‖/‖b‖
/// with x₀ the first solve (the round-off of b − A x in f64; Higham 2002,
/// §12.1, the componentwise backward error). A non-finite residual is an
/// error; a stall (a residual that stops halving) ends the iteration with
/// `converged = false` and `stalled = true`.
pub fn solve(
    sys: &dyn Operator,
    b: &[f64],
    how: Correction,
    tol: f64,
    max_steps: usize,
) -> Result<MixedSolve> {
    let n = sys.n();
    assert_eq!(b.len(), n);
    let bn = norm(b);
    if bn == 0.0 {
        return Ok(MixedSolve {
            x: vec![0.0; n],
            residuals: vec![0.0],
            converged: true,
            stalled: false,
        });
    }
    let precond = |r: &[f64]| {
        let mut z = r.to_vec();
        sys.precondition(&mut z);
        z
    };
    let residual = |x: &[f64]| {
        let mut ax = vec![0.0; n];
        sys.apply(x, &mut ax);
        b.iter().zip(&ax).map(|(b, a)| b - a).collect::<Vec<f64>>()
    };
    let mut x = precond(b);
    let tol = if tol > 0.0 {
        tol
    } else {
        let mut ax = vec![0.0; n];
        sys.apply_abs(&x, &mut ax);
        ax.iter_mut().zip(b).for_each(|(a, b)| *a += b.abs());
        FLOOR_FACTOR * f64::EPSILON * norm(&ax) / bn
    };
    let mut r = residual(&x);
    let mut residuals = vec![norm(&r) / bn];
    let mut refine_stalled = false;
    let finite = |v: f64| {
        v.is_finite().then_some(v).ok_or(FemError::NonFinite {
            phase: "mixed-precision solve",
        })
    };
    match how {
        Correction::Refinement => {
            while residuals[residuals.len() - 1] > tol && residuals.len() <= max_steps {
                let d = precond(&r);
                let x_prev = x.clone();
                x.iter_mut().zip(&d).for_each(|(x, d)| *x += d);
                let r_new = residual(&x);
                let res = finite(norm(&r_new) / bn)?;
                let prev = residuals[residuals.len() - 1];
                residuals.push(res);
                if res > 0.5 * prev {
                    // Refinement's stall: one step that does not halve.
                    // Keep the better iterate (and report its residual).
                    if res > prev {
                        x = x_prev;
                        residuals.pop();
                    }
                    refine_stalled = true;
                    break;
                }
                r = r_new;
            }
        }
        Correction::Pcg => {
            // PCG on the correction: A e = r, from e = 0 (x is M⁻¹b). The
            // stopping test uses the true residual b − A x (one matvec per
            // step, cheap against a solve): the recurrence's residual keeps
            // falling below the f64 floor, the true one stalls there.
            let mut z = precond(&r);
            let mut p = z.clone();
            let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            let mut ap = vec![0.0; n];
            while residuals[residuals.len() - 1] > tol && residuals.len() <= max_steps {
                sys.apply(&p, &mut ap);
                let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
                let alpha = finite(rz / pap)?;
                x.iter_mut().zip(&p).for_each(|(x, p)| *x += alpha * p);
                r.iter_mut().zip(&ap).for_each(|(r, ap)| *r -= alpha * ap);
                residuals.push(finite(norm(&residual(&x)) / bn)?);
                if stalled(&residuals) {
                    break;
                }
                z = precond(&r);
                let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
                let beta = rz_new / rz;
                rz = rz_new;
                p.iter_mut().zip(&z).for_each(|(p, z)| *p = z + beta * *p);
            }
        }
    }
    let converged = residuals[residuals.len() - 1] <= tol;
    let floor = !converged && (refine_stalled || stalled(&residuals));
    Ok(MixedSolve {
        x,
        residuals,
        converged,
        stalled: floor,
    })
}

/// True when the last [`STALL_STEPS`] steps did not halve the residual:
/// the f64 floor of b − A x, where more steps cannot help.
fn stalled(residuals: &[f64]) -> bool {
    let k = residuals.len();
    k > STALL_STEPS && residuals[k - 1] > 0.5 * residuals[k - 1 - STALL_STEPS]
}

/// The f64 floor's multiple that a solve to the floor aims at: the
/// round-off of a sum of m terms grows like √m to m times ε (the rows
/// of TET10 stiffness matrices hold about 80 entries); 8 reached the
/// patch tests' 10 κ ε on their meshes.
pub const FLOOR_FACTOR: f64 = 8.0;

/// Steps over which a residual that does not halve has stalled (CG's
/// residual norm is not monotone, so one step is not enough).
const STALL_STEPS: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bc::Constraints;
    use crate::generate::box_mesh;
    use crate::linsolve::{AnalysisOptions, Numeric};
    use crate::mesh::CellKind;
    use crate::problem::{ModelSetup, StaticModel};
    use crate::Material;

    /// A clamped TET10 beam 4×1×1 (aspect ratio 4 raises κ) under a tip
    /// load, factorised with `numeric`; and its reduced load.
    fn beam(numeric: Numeric) -> (StaticModel, Vec<f64>) {
        let mesh = box_mesh([12, 3, 3], [4.0, 1.0, 1.0], CellKind::Tet10);
        let mat = Material::isotropic(169e9, 0.22).unwrap();
        let mut cons = Constraints::new(3 * mesh.n_nodes());
        cons.fix_nodes(&mesh.surface_nodes("xmin").unwrap(), [true; 3], [0.0; 3]);
        let mut f = vec![0.0; 3 * mesh.n_nodes()];
        crate::surface::add_total_force(&mesh, "xmax", [0.0, -1.0, 0.3], &mut f).unwrap();
        let setup = ModelSetup {
            analysis: AnalysisOptions {
                numeric,
                ..Default::default()
            },
            ..Default::default()
        };
        let model = StaticModel::new(&mesh, &mat, cons, &setup, |_, _| {}).unwrap();
        let b = model.sys.dof_of_free.iter().map(|&d| f[d]).collect();
        (model, b)
    }

    /// Goal: both corrections of the f32 factor reach the residual floor
    /// of the f64 direct solve and its solution, with a single factor of
    /// half the bytes.
    /// Tolerances: residual within 10× the f64 direct solve's (both are
    /// round-off of A x − b in f64, ‖A‖‖x‖·1e-16 over ‖b‖; the direct
    /// solve's is 5.1e-12 here, refinement's floor 3.8e-12), asked as the
    /// tolerance, so that a correction that does not converge fails;
    /// solution 1e-9 relative (the f64 solutions of this residual differ
    /// by about κ·5e-12 with κ ~ 1e3-1e5); refinement within 6 steps (each
    /// gains 3-4 digits from the f32 solve's 2e-3: measured 2 steps to
    /// 3.3e-11, PCG 2 steps to 2.0e-11).
    #[test]
    fn single_factor_corrections_reach_double_precision() {
        let (model, b) = beam(Numeric::Faer);
        let mut x64 = b.clone();
        model.sys.solver().solve_in_place(&mut x64, 1);
        let mut ax = vec![0.0; b.len()];
        model.sys.reduced_matvec(&x64, &mut ax);
        let r64 = norm(&b.iter().zip(&ax).map(|(b, a)| b - a).collect::<Vec<_>>()) / norm(&b);
        println!("f64 direct residual {r64:e}");
        let f = model.sys.factorize_single().unwrap();
        assert_eq!(2 * f.bytes(), 8 * model.sys.stats().stored_l);
        for how in [Correction::Refinement, Correction::Pcg] {
            let s = solve(&model.sys.single_operator(&f), &b, how, 10.0 * r64, 20).unwrap();
            println!("{how:?}: residuals {:?}", s.residuals);
            assert!(s.converged, "{how:?}: {:?}", s.residuals);
            assert!(
                s.residuals[0] > 1e-9,
                "the f32 solve alone is not f64-accurate"
            );
            if how == Correction::Refinement {
                assert!(s.residuals.len() <= 7, "{:?}", s.residuals);
            }
            let scale = x64.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let diff =
                s.x.iter()
                    .zip(&x64)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            assert!(diff < 1e-9 * scale, "{how:?}: {diff:e} of {scale:e}");
        }
        let zero = solve(
            &model.sys.single_operator(&f),
            &vec![0.0; b.len()],
            Correction::Pcg,
            1e-12,
            5,
        )
        .unwrap();
        assert!(zero.x.iter().all(|&v| v == 0.0));
    }

    /// Goal: a model factorised in [`Precision::Mixed`] (what
    /// `solve_static` falls back to when the f64 factor does not fit)
    /// keeps the f32 factor and gives the f64 factor's answer.
    /// System: the clamped TET10 beam of 40 elements on a 1×1 section, of
    /// length 4 and 40 (κ ~ L⁴ in bending: the f64 floor rises from 7e-12
    /// to 2e-9).
    /// Tolerance: u within 1e-9 relative of the f64 solution (measured
    /// 1e-12 at L = 4; at L = 40 5.0e-10 with the node-graph ordering and
    /// 6.5e-10 with the corner graph's). The residual meets what every
    /// solve must, [`crate::system::RESIDUAL_TOL`]: PCG stops below its
    /// floor estimate from |A||x| (1.1e-10 at L = 4, 2.7e-8 at L = 40), and
    /// where below it the last step lands is not controlled (at L = 40,
    /// 1.1× the f64 factor's residual with the node-graph ordering, 4.0×
    /// with the corner graph's).
    #[test]
    fn mixed_model_gives_the_double_answer() {
        use crate::system::Precision;
        for len in [4.0, 40.0] {
            let mesh = box_mesh([40, 1, 1], [len, 1.0, 1.0], CellKind::Tet10);
            let mat = Material::isotropic(169e9, 0.22).unwrap();
            let mut cons = Constraints::new(3 * mesh.n_nodes());
            cons.fix_nodes(&mesh.surface_nodes("xmin").unwrap(), [true; 3], [0.0; 3]);
            let mut f = vec![0.0; 3 * mesh.n_nodes()];
            crate::surface::add_total_force(&mesh, "xmax", [0.0, -1.0, 0.3], &mut f).unwrap();
            let double = ModelSetup::default();
            let mixed = ModelSetup {
                precision: Precision::Mixed,
                ..Default::default()
            };
            let m64 = StaticModel::new(&mesh, &mat, cons.clone(), &double, |_, _| {}).unwrap();
            let m32 = StaticModel::new(&mesh, &mat, cons, &mixed, |_, _| {}).unwrap();
            assert_eq!(m32.sys.precision(), Precision::Mixed);
            // A later f64 factorisation replaces the f32 factor.
            let mut again =
                StaticModel::new(&mesh, &mat, m32.constraints.clone(), &mixed, |_, _| {}).unwrap();
            again
                .sys
                .factorize(again.sys.reduced_values(&again.k))
                .unwrap();
            assert_eq!(again.sys.precision(), Precision::Double);
            let (r64, r32) = (m64.solve(&f).unwrap(), m32.solve(&f).unwrap());
            println!(
                "L = {len}: residual {:e} (f64 factor: {:e})",
                r32.residual, r64.residual
            );
            assert!(
                r32.residual <= crate::system::RESIDUAL_TOL,
                "L = {len}: residual {:e}",
                r32.residual
            );
            let scale = r64.u.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let diff = r32
                .u
                .iter()
                .zip(&r64.u)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(diff <= 1e-9 * scale, "L = {len}: {diff:e} of {scale:e}");
        }
    }

    /// Goal: the tree-parallel loop, which has no f32 path, is refused
    /// with a typed error naming the option.
    #[test]
    fn single_factor_of_the_tree_loop_is_refused() {
        let (model, _) = beam(Numeric::TreeParallel);
        match model.sys.factorize_single() {
            Err(FemError::InvalidParameter { name, .. }) => assert_eq!(name, "numeric"),
            other => panic!(
                "expected a typed refusal, got {:?}",
                other.map(|f| f.bytes())
            ),
        }
    }
}
