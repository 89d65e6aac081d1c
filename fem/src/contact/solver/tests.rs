//! The fallback of the one-sweep recovery: a load whose recovered
//! displacement fails the equilibrium residual check is solved again on
//! the path with v = K̂⁻¹ b, alone and in a batch. And the factor's
//! ordering: the nodes of C0 last, so that the bodies factorise apart.
//!
//! No well-posed mesh of the suite makes the unrefined one-sweep recovery
//! fail (its residual is round-off), so the tests spoil the kept
//! W = L⁻¹ P Gᵀ by a relative 1e-5 after the condensed system was formed
//! from it: the one-sweep recovery then leaves an equilibrium residual of
//! that order, far above `RESIDUAL_TOL` = 1e-8, while the other path never
//! reads W (its gaps are G v and its recovery solves are refined).

use super::{separator_nodes, ContactSolver};
use crate::bc::Constraints;
use crate::contact::{ContactOptions, ContactPair, Enforcement, Master, MortarOperator};
use crate::linsolve::Ordering;
use crate::material::Material;
use crate::mesh::Mesh;

const E: f64 = 169e9;

/// The small pair-quarter mesh of the suite (two TET10 bodies touching
/// on their round faces; body B held only by contact).
fn mesh() -> Mesh {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../meshes/pair_quarter_small_tet10.msh");
    crate::io::gmsh::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The pair-quarter scene's contact model (body A clamped, both symmetry
/// planes), W spoiled by the factor `spoil` (1 keeps it).
fn model(m: &Mesh, spoil: f64) -> ContactSolver {
    let mut c = Constraints::new(3 * m.n_nodes());
    for (group, mask) in [
        ("fixed_a", [true; 3]),
        ("sym_x_a", [true, false, false]),
        ("sym_z_a", [false, false, true]),
        ("sym_x_b", [true, false, false]),
        ("sym_z_b", [false, false, true]),
    ] {
        c.fix_nodes(&m.surface_nodes(group).unwrap(), mask, [0.0; 3]);
    }
    let pairs = [ContactPair {
        slave: "contact_b".into(),
        master: Master::Surface("contact_a".into()),
    }];
    let ops = MortarOperator::new(m, &pairs).unwrap();
    let mat = Material::isotropic(E, 0.22).unwrap();
    let (mut s, _) =
        ContactSolver::new(m, &mat, E, c, ops, Ordering::Metis, Default::default()).unwrap();
    let w = s.cond.forward_mut_for_test().expect("W is kept by default");
    w.scale_for_test(spoil);
    s
}

/// A quarter of the force `total` (N) on body B's loaded face, toward A.
fn load(m: &Mesh, total: f64) -> Vec<f64> {
    let mut f = vec![0.0; 3 * m.n_nodes()];
    crate::surface::add_total_force(m, "load_b", [0.0, -total / 4.0, 0.0], &mut f).unwrap();
    f
}

/// max |u − v| / max |v|.
fn rel_diff(u: &[f64], v: &[f64]) -> f64 {
    let scale = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let d = u
        .iter()
        .zip(v)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    d / scale
}

/// Both accepted solutions have an equilibrium residual below
/// RESIDUAL_TOL = 1e-8 on the same factor and the same active set, so they
/// differ by the conditioning of this small model times their residuals;
/// measured 3.6e-15 and 7.5e-15, so 1e-9 leaves a wide margin and
/// still fails for a fallback that kept the spoiled W's answer (1e-5).
const SAME: f64 = 1e-9;

#[test]
fn a_failed_one_sweep_recovery_falls_back_to_the_full_path() {
    let m = mesh();
    let (fa, fb) = (load(&m, 5e-3), load(&m, 1e-2));
    let opts = ContactOptions::default();
    let mut good = model(&m, 1.0);
    let (ua, ra) = good.solve(&fa, Enforcement::Exact, opts).unwrap();
    let (ub, _) = good.solve(&fb, Enforcement::Exact, opts).unwrap();
    // The premise: the unspoiled model recovers in one solve per load.
    assert_eq!(ra.solves, 1, "the one-sweep path was not taken");

    let mut bad = model(&m, 1.0 + 1e-5);
    let (u, r) = bad.solve(&fa, Enforcement::Exact, opts).unwrap();
    let d = rel_diff(&u, &ua);
    assert!(d <= SAME, "fallback differs by {d:.1e}");
    assert!(r.residual <= crate::system::RESIDUAL_TOL);
    // v in full, then at least one refined recovery solve.
    assert!(
        r.solves >= 2,
        "{} solves: the fallback was not taken",
        r.solves
    );
    assert!(
        !bad.forward_recovery,
        "later loads would retry the spoiled W"
    );
    // The next load takes the full path at once (reusing v scaled: this
    // load is parallel to the last).
    let (u, r) = bad.solve(&fb, Enforcement::Exact, opts).unwrap();
    let d = rel_diff(&u, &ub);
    assert!(d <= SAME, "the next load differs by {d:.1e}");
    assert!(r.residual <= crate::system::RESIDUAL_TOL);
}

#[test]
fn a_batch_falls_back_load_by_load() {
    let m = mesh();
    let fs = vec![load(&m, 5e-3), load(&m, 1e-2)];
    let opts = ContactOptions::default();
    let mut good = model(&m, 1.0);
    let want = good.solve_many(&fs, Enforcement::Exact, opts).unwrap();
    let mut bad = model(&m, 1.0 + 1e-5);
    let got = bad.solve_many(&fs, Enforcement::Exact, opts).unwrap();
    assert!(
        want.iter().all(|(_, r)| r.solves == 1),
        "the premise: one solve per load without the spoil"
    );
    assert!(!bad.forward_recovery, "the fallback was not taken");
    for ((u, r), (v, _)) in got.iter().zip(&want) {
        let d = rel_diff(u, v);
        assert!(d <= SAME, "fallback differs by {d:.1e}");
        assert!(r.residual <= crate::system::RESIDUAL_TOL);
    }
}

/// The nodes of C0 are the trailing equations of the factor, the bodies'
/// separator: below them the bodies factorise apart. With P K̂ Pᵀ = L Lᵀ
/// and no column of L below the separator reaching the other body, a unit
/// load on one body, swept forward, cut off at the separator's pivots and
/// swept back, is exactly zero on the other body (those entries are only
/// ever products with zeros). With the ordering left to METIS nothing is
/// ordered last, and the sweeps give the full K̂⁻¹ e, which the stiff C0
/// springs spread over both bodies: checked to fail.
#[test]
fn the_bodies_factorise_apart_below_the_nodes_of_c0() {
    let m = mesh();
    let s = model(&m, 1.0);
    assert_eq!(s.trailing_dofs(), 0, "no trailing-block condensation here");
    let mut nodes: Vec<usize> =
        s.c0.iter()
            .flat_map(|&j| s.ops.rows[j].dofs.iter().map(|d| d / 3))
            .collect();
    nodes.sort_unstable();
    nodes.dedup();
    let sys = &s.model.sys;
    let want: std::collections::BTreeSet<usize> = nodes
        .iter()
        .flat_map(|&n| (0..3).map(move |c| 3 * n + c))
        .filter(|&d| sys.free_of_dof[d] != crate::system::FIXED)
        .map(|d| sys.free_of_dof[d])
        .collect();
    let tail: std::collections::BTreeSet<usize> = sys.last_equations().into_iter().collect();
    assert!(!want.is_empty(), "the premise: C0 has free equations");
    assert_eq!(tail, want, "the trailing equations are C0's");
    let body = crate::contact::post::node_bodies(&m);
    let body_of = |f: usize| body[sys.dof_of_free[f] / 3];
    let (n, n_last) = (sys.n_free(), sys.solver().n_last());
    let bodies: std::collections::BTreeSet<usize> = (0..n).map(body_of).collect();
    assert_eq!(bodies.len(), 2, "the premise: two bodies");
    for &b in &bodies {
        let own: Vec<usize> = (0..n)
            .filter(|&f| body_of(f) == b && !tail.contains(&f))
            .collect();
        for &i in &[own[0], own[own.len() / 2], own[own.len() - 1]] {
            let mut y = vec![0.0; n];
            y[i] = 1.0;
            assert!(sys.solver().forward_in_place(&mut y, 1));
            y[n - n_last..].fill(0.0);
            assert!(sys.solver().backward_in_place(&mut y, 1));
            assert!(y[i] > 0.0, "the premise: the load's own entry");
            let other = (0..n).filter(|&f| body_of(f) != b && !tail.contains(&f));
            let leak = other.map(|f| y[f].abs()).fold(0.0f64, f64::max);
            assert_eq!(leak, 0.0, "body {b}'s equation {i} reaches the other body");
        }
    }
}

/// The nodes of C0 are ordered last only where they separate bodies and
/// are few: nodes of one body (a body on a rigid plane) give no
/// separator, and neither do more equations than (3 × nodes)^(2/3).
#[test]
fn the_separator_needs_two_bodies_and_few_nodes() {
    // 1000 nodes: the cap is 3000^(2/3) ≈ 208 equations, 69 nodes.
    let mut body = vec![0usize; 1000];
    body[500..].fill(1);
    let two = vec![vec![3, 1, 600], vec![600, 601]];
    assert_eq!(separator_nodes(&body, &two), vec![1, 3, 600, 601]);
    let one = vec![vec![3, 1], vec![2]];
    assert!(separator_nodes(&body, &one).is_empty(), "one body");
    let many: Vec<Vec<usize>> = (0..35).map(|i| vec![i, 500 + i]).collect();
    assert!(
        separator_nodes(&body, &many).is_empty(),
        "70 nodes, 210 equations"
    );
    let fits: Vec<Vec<usize>> = (0..34).map(|i| vec![i, 500 + i]).collect();
    assert_eq!(separator_nodes(&body, &fits).len(), 68, "204 equations");
}
