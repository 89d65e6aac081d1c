//! Unit tests of the solver layer against dense references (nalgebra).

use nalgebra::DMatrix;

use super::*;

/// The 5-point Laplacian of an nx×ny grid plus a unit diagonal (SPD),
/// as an upper CSC pattern with values, one "node" per equation.
fn grid(nx: usize, ny: usize) -> (UpperCsc, Vec<f64>, DMatrix<f64>) {
    let n = nx * ny;
    let mut dense = DMatrix::<f64>::zeros(n, n);
    for y in 0..ny {
        for x in 0..nx {
            let i = y * nx + x;
            dense[(i, i)] = 5.0;
            if x + 1 < nx {
                dense[(i, i + 1)] = -1.0;
                dense[(i + 1, i)] = -1.0;
            }
            if y + 1 < ny {
                dense[(i, i + nx)] = -1.0;
                dense[(i + nx, i)] = -1.0;
            }
        }
    }
    let (mut col_ptr, mut row_idx, mut vals) = (vec![0], vec![], vec![]);
    for j in 0..n {
        for i in 0..=j {
            if dense[(i, j)] != 0.0 {
                row_idx.push(i);
                vals.push(dense[(i, j)]);
            }
        }
        col_ptr.push(row_idx.len());
    }
    (
        UpperCsc {
            n,
            col_ptr,
            row_idx,
        },
        vals,
        dense,
    )
}

/// Goal: the trailing block of a factor with nodes ordered last is the
/// Cholesky factor of the Schur complement on them, in the order asked.
/// Reference: nalgebra's dense Schur complement A_cc − A_ci A_ii⁻¹ A_ic.
/// Tolerance 1e-12 relative: both are backward stable in f64 on this
/// well-conditioned matrix (κ ≈ 3).
#[test]
fn trailing_block_is_the_schur_factor() {
    let (pat, vals, a) = grid(12, 9);
    let n = pat.n;
    let node_of: Vec<usize> = (0..n).collect();
    // A scattered set, not a separator, in a chosen order.
    let last = vec![50usize, 3, 77, 20, 21, 105, 64];
    let opts = AnalysisOptions {
        ordering: Ordering::Metis,
        last_nodes: last.clone(),
        ..Default::default()
    };
    let mut ch = SparseCholesky::analyse(pat, &node_of, &opts).unwrap();
    ch.factorize(&vals).unwrap();
    assert_eq!(ch.n_last(), last.len());
    assert_eq!(ch.last_equations(), last);
    let m = last.len();
    let l22 = ch.trailing_block();
    let l = DMatrix::from_column_slice(m, m, &l22);
    let s_fem = &l * l.transpose();
    let rest: Vec<usize> = (0..n).filter(|i| !last.contains(i)).collect();
    let sub = |r: &[usize], c: &[usize]| DMatrix::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])]);
    let aii = sub(&rest, &rest);
    let aic = sub(&rest, &last);
    let s_ref = sub(&last, &last) - aic.transpose() * aii.try_inverse().unwrap() * &aic;
    let err = (&s_fem - &s_ref).amax() / s_ref.amax();
    assert!(err < 1e-12, "Schur complement error {err:e}");
    // L22 is lower triangular.
    for j in 0..m {
        for i in 0..j {
            assert_eq!(l22[j * m + i], 0.0);
        }
    }
}

/// Goal: the condition estimate of the dense LU is within the factor
/// that Hager's lower bound usually achieves (3; we allow 10) of the
/// true κ₁ of the 8×8 Hilbert matrix (κ₁ = 3.387e10, Higham, Accuracy
/// and Stability, Table 28.1), and a singular matrix is refused with
/// the error naming the system.
#[test]
fn dense_lu_condition_and_singularity() {
    let n = 8;
    let h: Vec<f64> = (0..n * n)
        .map(|k| 1.0 / ((k % n + k / n + 1) as f64))
        .collect();
    let lu = DenseLu::new(&h, n);
    let kappa = 1.0 / lu.rcond();
    assert!(
        kappa > 3.387e10 / 10.0 && kappa < 3.387e10 * 1.01,
        "κ estimate {kappa:e}"
    );
    let mut b = vec![1.0; n];
    lu.solve(&mut b, "Hilbert").unwrap();
    // Rank 1: every column equal.
    let s = vec![1.0; 9];
    let lu = DenseLu::new(&s, 3);
    let e = lu.solve(&mut [1.0; 3], "the test system").unwrap_err();
    assert!(e.to_string().contains("the test system"), "{e}");
}

/// Goal: the triangular solve and Gram product agree with nalgebra.
/// Tolerance 1e-13: a few roundings on O(1) values.
#[test]
fn lower_solve_and_gram() {
    let m = 5;
    let l: Vec<f64> = (0..m * m)
        .map(|k| {
            let (i, j) = (k % m, k / m);
            if i == j {
                2.0 + i as f64
            } else if i > j {
                0.3 * (i + 2 * j) as f64 - 1.0
            } else {
                123.0 // the strict upper triangle must not be read
            }
        })
        .collect();
    let mut b: Vec<f64> = (0..m * 2).map(|k| (k as f64).sin()).collect();
    let b0 = DMatrix::from_column_slice(m, 2, &b);
    lower_solve(&l, m, &mut b, 2);
    let lm = DMatrix::from_fn(m, m, |i, j| if i >= j { l[j * m + i] } else { 0.0 });
    let x = DMatrix::from_column_slice(m, 2, &b);
    assert!((&lm * &x - &b0).amax() < 1e-13);
    let g = gram(&b, m, 2);
    let gr = x.transpose() * &x;
    assert!((DMatrix::from_column_slice(2, 2, &g) - gr).amax() < 1e-13);
}

/// A 3-DOF-per-node SPD matrix on an nx×ny×nz grid: (Laplacian + 0.1 I)
/// ⊗ B with B a fixed SPD 3×3 block, upper CSC with values, and the node
/// of every equation. Its eigenvalues lie in [0.1, 12.1] × eig(B)
/// (B's in [1.6, 2.7]), so κ ≤ 210.
fn grid3(nx: usize, ny: usize, nz: usize) -> (UpperCsc, Vec<f64>, Vec<usize>) {
    let b = [[2.0, 0.5, 0.2], [0.5, 2.0, 0.3], [0.2, 0.3, 2.0]];
    let nn = nx * ny * nz;
    let id = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
    // Node neighbours (lower-or-equal index), with the Laplacian value.
    let mut col_ptr = vec![0];
    let (mut row_idx, mut vals) = (Vec::new(), Vec::new());
    for node in 0..nn {
        let (x, y, z) = (node % nx, (node / nx) % ny, node / (nx * ny));
        let mut nb: Vec<(usize, f64)> = vec![(node, 6.1)];
        if x > 0 {
            nb.push((id(x - 1, y, z), -1.0));
        }
        if y > 0 {
            nb.push((id(x, y - 1, z), -1.0));
        }
        if z > 0 {
            nb.push((id(x, y, z - 1), -1.0));
        }
        nb.sort_unstable_by_key(|p| p.0);
        for c in 0..3 {
            for &(j, l) in &nb {
                for (r, brow) in b.iter().enumerate() {
                    if j < node || r <= c {
                        row_idx.push(3 * j + r);
                        vals.push(l * brow[c]);
                    }
                }
            }
            col_ptr.push(row_idx.len());
        }
    }
    let n = 3 * nn;
    let node_of = (0..n).map(|e| e / 3).collect();
    (
        UpperCsc {
            n,
            col_ptr,
            row_idx,
        },
        vals,
        node_of,
    )
}

/// `pat` with `vals` analysed with `ordering` and factorised by `numeric`.
fn factored(
    pat: &UpperCsc,
    vals: &[f64],
    node_of: &[usize],
    ordering: Ordering,
    numeric: Numeric,
) -> SparseCholesky {
    let opts = AnalysisOptions {
        ordering,
        numeric,
        ..Default::default()
    };
    let mut ch = SparseCholesky::analyse(pat.clone(), node_of, &opts).unwrap();
    ch.factorize(vals).unwrap();
    ch
}

/// Runs `f` on a rayon pool of `threads` threads (so that the tree is
/// cut into units and a top part whatever the machine's cores).
fn on_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool for the test")
        .install(f)
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let s: f64 = b.iter().map(|y| y * y).sum();
    (d / s).sqrt()
}

/// Goal: the tree-parallel numeric loop computes the same factor as
/// faer's loop: the same solutions of several right-hand sides, and the
/// same trailing block (nodes ordered last), on a 4-thread pool (so that
/// the tree is cut into units and a top part even on a smaller machine)
/// with the column-parallel updates forced on every top supernode and
/// every unit supernode allowed to take the idle threads.
/// Tolerance 1e-12 relative: both are backward-stable Cholesky
/// factorisations with the same ordering, differing only in the order of
/// floating-point sums (and the node-level amalgamation); κ ≤ 210 (see
/// `grid3`) bounds the difference near 210 · 1e-16 · a small growth
/// factor (measured 2.7e-16 and 2.3e-16, trailing block 1.3e-16).
#[test]
fn tree_parallel_matches_faer_loop() {
    on_pool(4, || {
        let (pat, vals, node_of) = grid3(11, 10, 9);
        let n = pat.n;
        let last: Vec<usize> = vec![17, 400, 3, 989];
        for last_nodes in [Vec::new(), last] {
            let mut res = Vec::new();
            for numeric in [Numeric::Faer, Numeric::TreeParallel] {
                let opts = AnalysisOptions {
                    ordering: Ordering::Metis,
                    last_nodes: last_nodes.clone(),
                    numeric,
                    ..Default::default()
                };
                let mut ch = SparseCholesky::analyse(pat.clone(), &node_of, &opts).unwrap();
                assert_eq!(ch.numeric(), numeric);
                if let Some(plan) = ch.plan_mut() {
                    plan.parallel_update_flops = 0.0;
                    // Every unit supernode may take the threads of the
                    // workers out of units (on this 4-thread pool, shared
                    // out among the running workers).
                    plan.help = tree::Help::WhenIdle(0.0);
                    let (units, top, _) = plan.summary();
                    assert!(units >= 4 && top >= 1, "{units} units, {top} top");
                }
                ch.factorize(&vals).unwrap();
                let ncols = 3;
                let mut x: Vec<f64> = (0..n * ncols)
                    .map(|k| ((k * 37) % 23) as f64 - 11.0)
                    .collect();
                ch.solve_in_place(&mut x, ncols);
                let l22 = if last_nodes.is_empty() {
                    Vec::new()
                } else {
                    ch.trailing_block()
                };
                res.push((x, l22));
            }
            let ex = rel_diff(&res[1].0, &res[0].0);
            assert!(ex < 1e-12, "solutions differ by {ex:e}");
            if !last_nodes.is_empty() {
                let el = rel_diff(&res[1].1, &res[0].1);
                assert!(el < 1e-12, "trailing blocks differ by {el:e}");
            }
        }
    });
}

/// Goal: a unit supernode that runs parallel kernels (as it does once a
/// worker has run out of units) computes the same bits as on one thread,
/// so that the factor does not depend on which worker ran out first.
/// Exact equality, no tolerance: the kernels the units use split their
/// output among the threads and keep each entry's sums in order (a
/// one-column product, which faer splits along its inner dimension,
/// stays on one thread). The top part's column-parallel updates are
/// forced on as well. What this grid does not reach: a one-column product
/// large enough for faer to split it (rows × inner dimension of at least
/// 256², where a unit's update ends on one column); nor does it tell the
/// column-parallel updates from the sequential loop (run inside the units
/// as a mutation, they gave the same bits here).
#[test]
fn tree_parallel_help_changes_no_bit() {
    on_pool(2, || {
        let (pat, vals, node_of) = grid3(18, 17, 16);
        let n = pat.n;
        let mut res = Vec::new();
        for help in [tree::Help::Never, tree::Help::Always] {
            let mut ch =
                SparseCholesky::analyse(pat.clone(), &node_of, &Default::default()).unwrap();
            let plan = ch.plan_mut().expect("a tree-parallel plan");
            plan.help = help;
            plan.parallel_update_flops = 0.0;
            ch.factorize(&vals).unwrap();
            let helped = ch.numeric_profile().map(|p| p.helped);
            assert_eq!(helped == Some(0), help == tree::Help::Never, "{helped:?}");
            let ncols = 2;
            let mut x: Vec<f64> = (0..n * ncols)
                .map(|k| ((k * 37) % 23) as f64 - 11.0)
                .collect();
            ch.solve_in_place(&mut x, ncols);
            res.push(x);
        }
        let same = res[0]
            .iter()
            .zip(&res[1])
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "differ by {:e}", rel_diff(&res[1], &res[0]));
    });
}

/// Goal: a matrix that is not positive definite is refused by the
/// tree-parallel loop at the same equation as by faer's loop (the first
/// failing pivot in elimination order), although two units fail.
/// Two diagonal entries are made negative; their pivots are then
/// negative whatever the ordering (the updates only subtract squares).
#[test]
fn tree_parallel_reports_the_first_bad_pivot() {
    on_pool(4, || {
        let (pat, mut vals, node_of) = grid3(10, 9, 8);
        for eq in [4usize, pat.n - 7] {
            let p = pat.col_ptr[eq + 1] - 1; // the diagonal ends its column
            assert_eq!(pat.row_idx[p], eq);
            vals[p] = -1.0;
        }
        let mut errs = Vec::new();
        for numeric in [Numeric::Faer, Numeric::TreeParallel] {
            let opts = AnalysisOptions {
                numeric,
                ..Default::default()
            };
            let mut ch = SparseCholesky::analyse(pat.clone(), &node_of, &opts).unwrap();
            errs.push(ch.factorize(&vals).unwrap_err());
        }
        assert_eq!(errs[0], errs[1]);
        assert!(
            matches!(errs[0], FactorError::NonPositivePivot { equation } if equation == 4 || equation == pat.n - 7)
        );
    });
}

/// Goal: METIS orderings are reproducible when analyses run at once (the
/// studies and the tests analyse on several threads). GKlib's random
/// generator is one process-wide state; without the lock in `ordering`,
/// concurrent calls interleaved on it and the orderings differed from run
/// to run (seen as a flaky first-bad-pivot test). Eight concurrent
/// orderings of one graph must all equal the one computed alone.
#[test]
fn concurrent_metis_orderings_are_identical() {
    use rayon::prelude::*;
    let (pat, _, node_of) = grid3(14, 12, 10);
    let alone = node_metis_perm(&pat, &node_of, &[], None).unwrap();
    let all: Vec<Vec<usize>> = on_pool(4, || {
        (0..8)
            .into_par_iter()
            .map(|_| node_metis_perm(&pat, &node_of, &[], None).unwrap())
            .collect()
    });
    for (k, p) in all.iter().enumerate() {
        assert!(
            p == &alone,
            "ordering {k} differs from the one computed alone"
        );
    }
}

/// Sparse columns for `inverse_gram`: a few local ones (one or two nodes,
/// so that the forward solve is pruned to their tree paths), one spread
/// over many equations, and one repeated equation (entries add).
fn sparse_columns(n: usize) -> Vec<Vec<(usize, f64)>> {
    vec![
        vec![(0, 1.0)],
        vec![(n / 2, 0.7), (n / 2 + 1, -0.4)],
        vec![(n - 1, 2.0), (n - 3, 0.5)],
        (0..n).step_by(7).map(|i| (i, (i as f64).cos())).collect(),
        vec![(n / 3, 1.0), (n / 3, 0.5)],
    ]
}

/// Bᵀ A⁻¹ B by full solves of B's columns: the reference of
/// `inverse_gram`'s pruned forward solve.
fn gram_by_solves(ch: &SparseCholesky, n: usize, cols: &[Vec<(usize, f64)>]) -> Vec<f64> {
    let m = cols.len();
    let mut x = vec![0.0; n * m];
    for (q, c) in cols.iter().enumerate() {
        for &(i, v) in c {
            x[q * n + i] += v;
        }
    }
    let b = x.clone();
    ch.solve_in_place(&mut x, m);
    let mut s = vec![0.0; m * m];
    for p in 0..m {
        for q in 0..m {
            s[q * m + p] = (0..n).map(|i| b[p * n + i] * x[q * n + i]).sum();
        }
    }
    s
}

/// Goal: `inverse_gram` gives Bᵀ A⁻¹ B for sparse B on every structure:
/// faer's supernodal factor with METIS and with AMD, the node-graph one
/// of the tree-parallel loop, and faer's simplicial factor of a small
/// matrix (the fallback by full solves), against full solves of the same
/// factor, and on the small matrix against nalgebra's dense inverse.
/// Tolerance 1e-12 relative: the pruned forward solve and the Gram product
/// differ from the full solves only in the order of the sums, on matrices
/// with κ ≤ 210 (`grid3`) and κ ≈ 3 (`grid`).
#[test]
fn inverse_gram_is_bt_ainv_b() {
    let (pat, vals, node_of) = grid3(11, 10, 9);
    let n = pat.n;
    let cols = sparse_columns(n);
    for (ordering, numeric) in [
        (Ordering::Metis, Numeric::Faer),
        (Ordering::Amd, Numeric::Faer),
        (Ordering::Metis, Numeric::TreeParallel),
    ] {
        let ch = factored(&pat, &vals, &node_of, ordering, numeric);
        let got = ch.inverse_gram(&cols);
        let want = gram_by_solves(&ch, n, &cols);
        let d = rel_diff(&got, &want);
        assert!(d < 1e-12, "{ordering:?}/{numeric:?}: {d:e}");
    }
    let (pat, vals, a) = grid(12, 9);
    let n = pat.n;
    let node_of: Vec<usize> = (0..n).collect();
    let mut ch = SparseCholesky::analyse(pat, &node_of, &AnalysisOptions::default()).unwrap();
    ch.factorize(&vals).unwrap();
    let cols = sparse_columns(n);
    let got = ch.inverse_gram(&cols);
    let mut bm = DMatrix::<f64>::zeros(n, cols.len());
    for (q, c) in cols.iter().enumerate() {
        for &(i, v) in c {
            bm[(i, q)] += v;
        }
    }
    let want = bm.transpose() * a.try_inverse().unwrap() * &bm;
    let d = rel_diff(&got, want.as_slice());
    assert!(d < 1e-12, "small grid: {d:e}");
    assert!(ch.inverse_gram(&[]).is_empty());
}

/// Goal: several right-hand sides split between the threads
/// (`super::solve::sweep_in_place`) give each column the solution it
/// gets alone, on both structures, and solve the system. Tolerances:
/// 1e-13 between the split and the single solves (the same factor and
/// backward-stable triangular solves that differ only in the order of
/// floating-point sums; κ ≤ 210, `grid3`), 1e-13 for the relative
/// residual (backward stability: a small multiple of n·ε·κ would allow
/// more; measured near 1e-16).
#[test]
fn split_columns_solve_like_single_columns() {
    on_pool(3, || {
        let (pat, vals, node_of) = grid3(9, 8, 7);
        let n = pat.n;
        let ncols = 7;
        let b: Vec<f64> = (0..n * ncols)
            .map(|k| ((k * 53) % 29) as f64 - 14.0)
            .collect();
        for numeric in [Numeric::Faer, Numeric::TreeParallel] {
            let ch = factored(&pat, &vals, &node_of, Ordering::Metis, numeric);
            let mut all = b.clone();
            ch.solve_in_place(&mut all, ncols);
            for c in 0..ncols {
                let (x, bc) = (&all[c * n..(c + 1) * n], &b[c * n..(c + 1) * n]);
                let mut one = bc.to_vec();
                ch.solve_in_place(&mut one, 1);
                let d = rel_diff(x, &one);
                assert!(d < 1e-13, "{numeric:?} column {c}: {d:e}");
                // r = b − A x with A's upper triangle.
                let mut r = bc.to_vec();
                for j in 0..n {
                    for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                        let i = pat.row_idx[p];
                        r[i] -= vals[p] * x[j];
                        if i != j {
                            r[j] -= vals[p] * x[i];
                        }
                    }
                }
                let res = r.iter().map(|v| v * v).sum::<f64>().sqrt()
                    / bc.iter().map(|v| v * v).sum::<f64>().sqrt();
                assert!(res < 1e-13, "{numeric:?} column {c}: residual {res:e}");
            }
        }
    });
}

/// Goal: the kept forward columns W = L⁻¹ P B (`ForwardColumns`) of
/// enough sparse columns to make several groups (7 of 16 columns, spread
/// over the grid, so that both passes of `super::partial` run on two
/// threads, in spans of several groups whose paths cross a supernode in
/// runs with gaps between them) give, on both structures and against full solves of the same
/// factor: Bᵀ A⁻¹ B = Wᵀ W; Bᵀ A⁻¹ b = Wᵀ y with y from the forward sweep;
/// and A⁻¹ (b + B z) from the backward sweep of y + W z; and the
/// products of several vectors at once equal those one at a time.
/// Tolerance 1e-12
/// relative, as for `inverse_gram_is_bt_ainv_b`: the same factor, sums
/// taken in another order, κ ≤ 210 (`grid3`).
#[test]
fn forward_columns_and_sweeps_are_partial_solves() {
    on_pool(2, || {
        let (pat, vals, node_of) = grid3(11, 10, 9);
        let n = pat.n;
        let cols: Vec<Vec<(usize, f64)>> = (0..100)
            .map(|k| {
                let i = (k * 97) % n;
                vec![(i, 1.0), ((i + 3) % n, -0.5)]
            })
            .collect();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) as f64).sin()).collect();
        for numeric in [Numeric::Faer, Numeric::TreeParallel] {
            let ch = factored(&pat, &vals, &node_of, Ordering::Metis, numeric);
            let w = ch.forward_columns(&cols).expect("a supernodal factor");
            assert_eq!(w.n_cols(), cols.len());
            let d = rel_diff(&ch.gram(&w), &gram_by_solves(&ch, n, &cols));
            assert!(d < 1e-12, "{numeric:?} gram: {d:e}");
            let mut y = b.clone();
            assert!(ch.forward_in_place(&mut y, 1));
            let mut v = b.clone();
            ch.solve_in_place(&mut v, 1);
            let bv: Vec<f64> = cols
                .iter()
                .map(|c| c.iter().map(|&(i, x)| x * v[i]).sum())
                .collect();
            let d = rel_diff(&w.dot(&y, 1), &bv);
            assert!(d < 1e-12, "{numeric:?} Bᵀ A⁻¹ b: {d:e}");
            let z: Vec<(usize, f64)> = (0..cols.len())
                .map(|q| (q, 0.1 * (q as f64 + 1.0)))
                .collect();
            let zs: Vec<f64> = z.iter().map(|&(_, v)| v).collect();
            let mut x = y.clone();
            w.add_to(&zs, 1, &mut x);
            assert!(ch.backward_in_place(&mut x, 1));
            let mut want = b.clone();
            for &(q, zq) in &z {
                for &(i, c) in &cols[q] {
                    want[i] += c * zq;
                }
            }
            ch.solve_in_place(&mut want, 1);
            let d = rel_diff(&x, &want);
            assert!(d < 1e-12, "{numeric:?} A⁻¹ (b + B z): {d:e}");
            // Three vectors at once: the columns of one product.
            let y3: Vec<f64> = [1.0, -2.0, 0.5]
                .iter()
                .flat_map(|a| y.iter().map(move |v| a * v))
                .collect();
            let wy1 = w.dot(&y, 1);
            let wy3 = w.dot(&y3, 3);
            for (c, a) in [1.0, -2.0, 0.5].iter().enumerate() {
                let want: Vec<f64> = wy1.iter().map(|v| a * v).collect();
                let d = rel_diff(&wy3[c * cols.len()..(c + 1) * cols.len()], &want);
                assert!(d < 1e-12, "{numeric:?} Wᵀ Y column {c}: {d:e}");
            }
            let z3: Vec<f64> = [0.0, 1.0, 2.0]
                .iter()
                .flat_map(|a| zs.iter().map(move |v| a * v))
                .collect();
            let mut x3 = vec![0.0; 3 * n];
            w.add_to(&z3, 3, &mut x3);
            let mut x1 = vec![0.0; n];
            w.add_to(&zs, 1, &mut x1);
            for (c, a) in [0.0, 1.0, 2.0].iter().enumerate() {
                let want: Vec<f64> = x1.iter().map(|v| a * v).collect();
                let got = &x3[c * n..(c + 1) * n];
                let err = got
                    .iter()
                    .zip(&want)
                    .map(|(g, w)| (g - w).abs())
                    .fold(0.0, f64::max);
                let scale = x1.iter().map(|v| v.abs()).fold(0.0, f64::max);
                assert!(err <= 1e-12 * scale, "{numeric:?} W Z column {c}: {err:e}");
            }
        }
    });
}

/// Goal: `balanced_spans` covers the items with at most `parts`
/// contiguous spans, in order, each ending where the cumulative work
/// first reaches its share (a span of one item may pass several shares),
/// so that no span's work exceeds its share of the total by more than its
/// last item; and items of no work still make spans that cover them. Exact: sums of small integers in f64.
#[test]
fn balanced_spans_cover_the_items_with_their_shares() {
    use super::partial::balanced_spans;
    let work = [5.0, 1.0, 1.0, 1.0, 4.0, 0.0, 2.0, 2.0];
    for parts in 1..=10 {
        let spans = balanced_spans(&work, parts);
        assert!(
            !spans.is_empty() && spans.len() <= parts,
            "{parts}: {spans:?}"
        );
        assert_eq!(spans[0].0, 0);
        assert_eq!(spans.last().unwrap().1, work.len());
        for pair in spans.windows(2) {
            assert_eq!(pair[0].1, pair[1].0, "{parts}: {spans:?}");
        }
        let total: f64 = work.iter().sum();
        let mut acc = 0.0;
        for (k, &(a, b)) in spans.iter().enumerate() {
            assert!(a < b, "{parts}: empty span in {spans:?}");
            acc += work[a..b].iter().sum::<f64>();
            let share = total * (k + 1) as f64 / parts as f64;
            if k + 1 < spans.len() {
                assert!(acc >= share, "{parts}: span {k} ends before its share");
                assert!(
                    b - a == 1 || acc - work[b - 1] < share,
                    "{parts}: span {k} ends after its share"
                );
            }
        }
    }
    assert_eq!(
        balanced_spans(&[5.0, 1.0, 1.0, 1.0, 4.0, 0.0, 2.0, 2.0], 2),
        vec![(0, 4), (4, 8)]
    );
    assert_eq!(balanced_spans(&[0.0; 3], 2), vec![(0, 1), (1, 3)]);
}
