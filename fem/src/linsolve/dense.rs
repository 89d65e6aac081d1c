//! Dense linear algebra on column-major slices: LU with a condition
//! estimate for the condensed contact systems, and the triangular solve
//! and Gram product that turn the factor's trailing block into the
//! contact Schur complement.

use faer::linalg::solvers::SolveCore;
use faer::{Conj, MatMut};

use crate::error::{FemError, Result};

/// Reciprocal condition number below which a dense system counts as
/// singular to working precision: about n·ε (LAPACK's convention for
/// `xGECON`-based checks): below it the solution has no correct digit.
pub fn singular_rcond(n: usize) -> f64 {
    n.max(1) as f64 * f64::EPSILON
}

/// LU with partial pivoting of a dense n×n matrix (column-major), with an
/// estimate of its reciprocal 1-norm condition number.
pub struct DenseLu {
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    n: usize,
    rcond: f64,
}

impl DenseLu {
    /// Factorises `a` (n×n, column-major) and estimates 1/κ₁(A) with
    /// Hager's method as refined by Higham (1988, ACM TOMS 14:381; LAPACK
    /// `xLACON`): a lower bound of ‖A⁻¹‖₁ from a few solves with A and Aᵀ.
    pub fn new(a: &[f64], n: usize) -> Self {
        assert_eq!(a.len(), n * n);
        let m = faer::MatRef::from_column_major_slice(a, n, n);
        let lu = m.partial_piv_lu();
        let norm_a = (0..n)
            .map(|j| a[j * n..(j + 1) * n].iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0f64, f64::max);
        let mut me = DenseLu { lu, n, rcond: 0.0 };
        let inv = me.inverse_norm1_estimate();
        me.rcond = if norm_a > 0.0 && inv.is_finite() && inv > 0.0 {
            1.0 / (norm_a * inv)
        } else {
            0.0
        };
        me
    }

    /// Estimated reciprocal 1-norm condition number (0 when singular).
    pub fn rcond(&self) -> f64 {
        self.rcond
    }

    fn solve_vec(&self, x: &mut [f64], transpose: bool) {
        let m = MatMut::from_column_major_slice_mut(x, self.n, 1);
        if transpose {
            self.lu.solve_transpose_in_place_with_conj(Conj::No, m);
        } else {
            self.lu.solve_in_place_with_conj(Conj::No, m);
        }
    }

    fn inverse_norm1_estimate(&self) -> f64 {
        let n = self.n;
        if n == 0 {
            return 0.0;
        }
        let norm1 = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
        let mut x = vec![1.0 / n as f64; n];
        let mut est = 0.0f64;
        for iter in 0..5 {
            let mut y = x.clone();
            self.solve_vec(&mut y, false);
            let ny = norm1(&y);
            if !ny.is_finite() {
                return f64::INFINITY;
            }
            if iter > 0 && ny <= est {
                break;
            }
            est = ny;
            let mut z: Vec<f64> = y
                .iter()
                .map(|v| if *v >= 0.0 { 1.0 } else { -1.0 })
                .collect();
            self.solve_vec(&mut z, true);
            let (j, zj) = z.iter().enumerate().fold((0, 0.0f64), |b, (i, v)| {
                if v.abs() > b.1 {
                    (i, v.abs())
                } else {
                    b
                }
            });
            let ztx: f64 = z.iter().zip(&x).map(|(a, b)| a * b).sum();
            if iter > 0 && zj <= ztx {
                break;
            }
            x.fill(0.0);
            x[j] = 1.0;
        }
        // Higham's safeguard against the estimate missing large entries.
        let mut alt: Vec<f64> = (0..n)
            .map(|i| {
                let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                s * (1.0 + i as f64 / (n.max(2) - 1) as f64)
            })
            .collect();
        self.solve_vec(&mut alt, false);
        est.max(2.0 * norm1(&alt) / (3.0 * n as f64))
    }

    /// Solves A x = b in place; `what` names the system in the error when
    /// A is singular to working precision ([`singular_rcond`]).
    pub fn solve(&self, b: &mut [f64], what: &'static str) -> Result<()> {
        assert_eq!(b.len(), self.n);
        let tolerance = singular_rcond(self.n);
        if !(self.rcond > tolerance) {
            return Err(FemError::SingularDense {
                what,
                n: self.n,
                rcond: self.rcond,
                tolerance,
            });
        }
        self.solve_vec(b, false);
        Ok(())
    }
}

/// Solves L X = B in place for a dense lower-triangular L (m×m,
/// column-major; its strict upper triangle is not read) and `ncols`
/// right-hand sides B (m×ncols, column-major).
pub fn lower_solve(l: &[f64], m: usize, b: &mut [f64], ncols: usize) {
    assert_eq!(l.len(), m * m);
    assert_eq!(b.len(), m * ncols);
    if m == 0 || ncols == 0 {
        return;
    }
    let lm = faer::MatRef::from_column_major_slice(l, m, m);
    let bm = MatMut::from_column_major_slice_mut(b, m, ncols);
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(lm, bm, faer::Par::rayon(0));
}

/// The Gram matrix WᵀW (k×k, column-major) of W (m×k, column-major).
pub fn gram(w: &[f64], m: usize, k: usize) -> Vec<f64> {
    assert_eq!(w.len(), m * k);
    let mut g = vec![0.0; k * k];
    if m == 0 || k == 0 {
        return g;
    }
    let wm = faer::MatRef::from_column_major_slice(w, m, k);
    let gm = MatMut::from_column_major_slice_mut(&mut g, k, k);
    faer::linalg::matmul::matmul(
        gm,
        faer::Accum::Replace,
        wm.transpose(),
        wm,
        1.0,
        faer::Par::rayon(0),
    );
    g
}

/// The rate of faer's dense product C (m×n) = A (m×k) B (k×n) on
/// `threads` threads (1: sequential), in GFLOP/s (2mkn operations per
/// product): the best of `reps` timed products after one warm-up. The
/// supernodal factorisations spend most of their time in these kernels,
/// so this is their ceiling on the machine (`latchfem bench`). NaN (not
/// measured) for an empty shape or no timed repetition.
pub fn gemm_rate(m: usize, k: usize, n: usize, threads: usize, reps: usize) -> f64 {
    if m == 0 || k == 0 || n == 0 || reps == 0 {
        return f64::NAN;
    }
    use faer::linalg::matmul::matmul;
    let a = faer::Mat::<f64>::from_fn(m, k, |i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1);
    let b = faer::Mat::<f64>::from_fn(k, n, |i, j| ((i * 5 + j) % 13) as f64 * 0.1);
    let mut c = faer::Mat::<f64>::zeros(m, n);
    let par = if threads > 1 {
        faer::Par::rayon(threads)
    } else {
        faer::Par::Seq
    };
    let mut best = f64::INFINITY;
    for r in 0..=reps {
        let t = std::time::Instant::now();
        matmul(
            c.as_mut(),
            faer::Accum::Replace,
            a.as_ref(),
            b.as_ref(),
            1.0,
            par,
        );
        if r > 0 {
            best = best.min(t.elapsed().as_secs_f64());
        }
    }
    std::hint::black_box(c[(0, 0)]);
    2.0 * (m * k * n) as f64 / best / 1e9
}
