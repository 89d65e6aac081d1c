//! Contact verification: Hertz on a plane-strain slab, penalty → exact,
//! force balance and KKT conditions, symmetry reduction, bad input.
//!
//! Material throughout: silicon-like isotropic E = 169 GPa, ν = 0.22; the
//! cylinder radius is r = 40 µm (meshes/README.md).

use std::path::{Path, PathBuf};

use fem::bc::Constraints;
use fem::contact::{
    half_width, Candidates, Condensation, ContactOptions, ContactPair, ContactSolver, Enforcement,
    Master, MortarOperator,
};
use fem::linsolve::Ordering;
use fem::{FemError, Material, Mesh};

const E: f64 = 169e9;
const NU: f64 = 0.22;
const R: f64 = 40e-6;

fn mesh(name: &str) -> Mesh {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("meshes")
        .join(name);
    fem::io::gmsh::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn fix(mesh: &Mesh, c: &mut Constraints, group: &str, mask: [bool; 3]) {
    c.fix_nodes(&mesh.surface_nodes(group).unwrap(), mask, [0.0; 3]);
}

fn plane_pair() -> Vec<ContactPair> {
    vec![ContactPair {
        slave: "contact_b".into(),
        master: Master::RigidPlane {
            point: [0.0; 3],
            normal: [0.0, 1.0, 0.0],
        },
    }]
}

/// Slab z-thickness of the hertz_slab meshes, m (meshes/README.md: tslab).
const T_SLAB: f64 = 0.2e-6;

struct HertzResult {
    b_fem: f64,
    /// Area-weighted RMS of the nodal pressure error against the Hertz
    /// profile, relative to p0.
    p_rms: f64,
    p0_fem: f64,
    b_hertz: f64,
    p0_hertz: f64,
    /// Element size at the contact edge, m (the resolution of b_fem).
    h_edge: f64,
    balance: f64,
}

/// Plane-strain Hertz: the half-cylinder B of the hertz_slab mesh (x ≥ 0,
/// symmetry u_x = 0 on x = 0, u_z = 0 on both slab faces) pressed on a rigid
/// frictionless plane y = 0 by a uniform traction on its flat face with a
/// load P per unit length (N/m). Hertz for a cylinder on a rigid plane
/// (Johnson 1985, §4.2, Eq. 4.43-4.45): b² = 4 P r / (π E*), E* = E/(1−ν²),
/// p0 = 2P/(πb).
fn hertz(name: &str, p_per_length: f64) -> HertzResult {
    let mat = Material::isotropic(E, NU).unwrap();
    hertz_with(name, p_per_length, &mat, E / (1.0 - NU * NU))
}

/// As [`hertz`] for any material whose planes x = 0 and z = 0 are mirror
/// planes (so that the half model and u_z = 0 are exact), with the
/// plane-strain modulus `e_star` (Pa) in place of E/(1−ν²).
fn hertz_with(name: &str, p_per_length: f64, mat: &Material, e_star: f64) -> HertzResult {
    let m = mesh(name);
    let mut c = Constraints::new(3 * m.n_nodes());
    fix(&m, &mut c, "sym_x_b", [true, false, false]);
    fix(&m, &mut c, "slab_z0_b", [false, false, true]);
    fix(&m, &mut c, "slab_z1_b", [false, false, true]);
    let ops = MortarOperator::new(&m, &plane_pair()).unwrap();
    let (mut s, _) =
        ContactSolver::new(&m, mat, E, c, ops, Ordering::Metis, Default::default()).unwrap();
    // Half model in x: half of P t.
    let f_model = 0.5 * p_per_length * T_SLAB;
    let mut f = vec![0.0; 3 * m.n_nodes()];
    fem::surface::add_total_force(&m, "load_b", [0.0, -f_model, 0.0], &mut f).unwrap();
    let (_u, rep) = s
        .solve(&f, Enforcement::Exact, ContactOptions::default())
        .unwrap();
    let b_fem =
        half_width(s.rows(), &rep, 2, 0, 0.0, 0.0, 1e-12).expect("an active row in the slice");
    let p0_fem = rep.pressure.iter().fold(0.0f64, |a, b| a.max(*b));
    let b_hertz = (4.0 * p_per_length * R / (std::f64::consts::PI * e_star)).sqrt();
    let p0_hertz = 2.0 * p_per_length / (std::f64::consts::PI * b_hertz);
    // Resolution: distance between the slice's rows around the edge.
    let mut xs: Vec<f64> = s
        .rows()
        .rows
        .iter()
        .filter(|r| r.x[2].abs() < 1e-12)
        .map(|r| r.x[0])
        .collect();
    xs.sort_by(f64::total_cmp);
    let h_edge = xs
        .windows(2)
        .filter(|w| w[0] <= b_hertz && w[1] >= b_hertz)
        .map(|w| w[1] - w[0])
        .next()
        .unwrap_or(f64::NAN);
    let balance = (rep.contact_force[1] - f_model).abs() / f_model;
    // RMS of the nodal pressure error against the Hertz profile over the
    // slab's rows within 1.5 b (weights: the rows' areas), relative to p0.
    let (mut num, mut den) = (0.0, 0.0);
    for (r, p) in s.rows().rows.iter().zip(&rep.pressure) {
        if r.x[0] <= 1.5 * b_hertz {
            let ph = p0_hertz * (1.0 - (r.x[0] / b_hertz).powi(2)).max(0.0).sqrt();
            num += r.area * (p - ph).powi(2);
            den += r.area;
        }
    }
    let p_rms = (num / den).sqrt() / p0_hertz;
    HertzResult {
        b_fem,
        p_rms,
        p0_fem,
        b_hertz,
        p0_hertz,
        h_edge,
        balance,
    }
}

/// Goal: contact half-width and peak pressure of a plane-strain cylinder on
/// a rigid plane converge to Hertz under refinement.
/// Meshes: hertz_conv_tet10_1..3 (scripts/mesh.sh: h_c = 40, 20, 10 nm and
/// growth g = 0.2, 0.1, 0.05, so the size at the contact edge halves each
/// level: about 130, 67, 36 nm at b).
/// Load: P = 866 N/m, for which b_Hertz ≈ 0.50 µm.
/// Tolerances: the FEM half-width is located between the last active and
/// the first inactive row, so |b_fem − b| ≤ h_edge/2 plus the discretisation
/// error; we assert |b_fem − b| ≤ h_edge. The peak pressure must converge
/// (error shrinking each level) and be within 0.1% on the finest mesh
/// (measured 4.9e-4, 2.9e-4, 1.7e-4; Hertz's half-space idealisation of the
/// r = 40 µm body is good to O((b/r)²) ≈ 1.6e-4, so the finest level is at
/// the model error and 0.1% leaves room for platform round-off, not for a
/// regression). Force balance: exact enforcement balances the load to the
/// linear solver's residual (1e-8 relative, the requirement).
#[test]
fn hertz_plane_strain_slab_converges() {
    let p = 866.0;
    let mut errs_p0 = Vec::new();
    for name in [
        "hertz_conv_tet10_1.msh",
        "hertz_conv_tet10_2.msh",
        "hertz_conv_tet10_3.msh",
    ] {
        let h = hertz(name, p);
        let eb = (h.b_fem - h.b_hertz).abs();
        let ep = (h.p0_fem - h.p0_hertz).abs() / h.p0_hertz;
        println!("{name}: p_rms {:.3e}; b_fem {:.4e} b_hertz {:.4e} (h_edge {:.2e}), p0_fem {:.4e} p0_hertz {:.4e} rel {:.3e}, balance {:.1e}", h.p_rms, h.b_fem, h.b_hertz, h.h_edge, h.p0_fem, h.p0_hertz, ep, h.balance);
        assert!(eb <= h.h_edge, "{name}: half-width {:.4e} vs Hertz {:.4e} off by more than the local element size {:.2e}", h.b_fem, h.b_hertz, h.h_edge);
        // Force balance: exact enforcement balances to the linear solver's residual.
        assert!(h.balance <= 1e-8, "{name}: force balance {:.2e}", h.balance);
        errs_p0.push(ep);
    }
    assert!(
        errs_p0[1] < errs_p0[0] && errs_p0[2] < errs_p0[1],
        "peak-pressure error does not shrink with refinement: {errs_p0:?}"
    );
    assert!(
        errs_p0[2] < 1e-3,
        "peak-pressure error on the finest slab {:.3e} >= 0.1%",
        errs_p0[2]
    );
}

/// Goal: the anisotropic plane-strain modulus E' of `latchfem::contact_law::anisotropic`
/// governs line contact of a crystal: a plane-strain cylinder of cubic
/// silicon (Hopcroft et al. 2010) on a rigid plane follows 2D Hertz with
/// E* = E', for the paper's device (contact normal y ∥ [110], cylinder axis
/// z ∥ [001], x ∥ [1-10]) and for the ⟨100⟩ in-plane orientation (x ∥ [100],
/// y ∥ [010]). E' = 162.86 GPa for both (the 4-fold axis [001] makes the
/// in-plane surface compliance isotropic) although their bulk tensors
/// differ; the paper's isotropic 169 GPa / 0.22 has E/(1−ν²) = 177.6 GPa,
/// 9% stiffer.
/// Model: the hertz slab of `hertz_plane_strain_slab_converges` (half
/// cylinder x ≥ 0 with u_x = 0 on x = 0, one layer with u_z = 0 on both
/// faces). Both are exact only if x = 0 and z = 0 are mirror planes of the
/// rotated tensor, which is asserted with `Material::is_mirror_plane`.
/// Meshes: hertz_conv_tet10_2 and _3 (contact-edge sizes 67 and 36 nm).
/// Load: P chosen per material so that the Hertz half-width is the same
/// b = 0.498 µm as the isotropic run's P = 866 N/m (P = 866 E'/E*_iso), so
/// that each mesh resolves the same contact and the isotropic run on it
/// calibrates the discretisation error.
/// Tolerances: those the isotropic test achieves on these meshes:
/// |b_fem − b| ≤ h_edge (the half-width is located between an active and an
/// inactive row), peak pressure within 1e-3 on the finer mesh (isotropic
/// 1.7e-4; Hertz's half-space idealisation is good to O((b/r)²) = 1.6e-4).
/// The calibration: on each mesh the anisotropic peak-pressure error must be
/// of the isotropic error's size, |e_aniso| ≤ 2 |e_iso| + 1e-4 (the
/// discretisation error depends on the field below the surface, which
/// differs between the materials; 1e-4 is the model error above), and the
/// RMS error of the whole pressure profile at most twice the isotropic one.
/// Measured peak-pressure errors (isotropic / [110] / [100]): −2.9e-4 /
/// −3.1e-4 / −2.8e-4 on _2 and +1.7e-4 / +1.5e-4 / +1.8e-4 on _3; RMS
/// 4.6e-3 / 4.8e-3 / 4.7e-3 and 2.5e-2 for all three. The test
/// can tell the moduli apart: Hertz with the isotropic 177.6 GPa would put
/// p0 4.4% above the anisotropic Hertz value, 40 times the tolerance.
#[test]
fn hertz_plane_strain_slab_cubic_silicon() {
    use fem::material::{Axis, CrystalOrientation, CubicConstants};
    let p_iso = 866.0;
    let e_iso = E / (1.0 - NU * NU);
    let iso = Material::isotropic(E, NU).unwrap();
    let orientations = [
        ("x ∥ [1-10], y ∥ [110]", CrystalOrientation::wafer100_110()),
        ("x ∥ [100], y ∥ [010]", CrystalOrientation::crystal_axes()),
    ];
    for name in ["hertz_conv_tet10_2.msh", "hertz_conv_tet10_3.msh"] {
        let hi = hertz_with(name, p_iso, &iso, e_iso);
        let signed_iso = (hi.p0_fem - hi.p0_hertz) / hi.p0_hertz;
        println!("{name} isotropic: b_fem {:.4e} b_hertz {:.4e} (h_edge {:.2e}), p0 error {signed_iso:+.3e}, p_rms {:.3e}", hi.b_fem, hi.b_hertz, hi.h_edge, hi.p_rms);
        for (oname, o) in orientations {
            let mat = Material::cubic_oriented(&CubicConstants::silicon(), &o);
            assert!(
                mat.is_mirror_plane(Axis::X) && mat.is_mirror_plane(Axis::Z),
                "{oname}: the half slab is not exact"
            );
            let ep = latchfem::contact_law::anisotropic::plane_strain_modulus(
                &mat,
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            )
            .unwrap();
            let p = p_iso * ep / e_iso;
            let h = hertz_with(name, p, &mat, ep);
            let signed = (h.p0_fem - h.p0_hertz) / h.p0_hertz;
            let p0_iso_formula = (p * e_iso / (std::f64::consts::PI * R)).sqrt();
            println!("{name} {oname}: E' {:.4} GPa, P {p:.2} N/m: b_fem {:.4e} b_hertz {:.4e} (h_edge {:.2e}), p0_fem {:.5e} p0_hertz {:.5e} error {signed:+.3e} (isotropic-E* Hertz {:.5e}: {:+.3e}), p_rms {:.3e}, balance {:.1e}", ep / 1e9, h.b_fem, h.b_hertz, h.h_edge, h.p0_fem, h.p0_hertz, p0_iso_formula, (h.p0_fem - p0_iso_formula) / p0_iso_formula, h.p_rms, h.balance);
            assert!((h.b_fem - h.b_hertz).abs() <= h.h_edge, "{name} {oname}: half-width {:.4e} vs Hertz(E') {:.4e} off by more than h_edge {:.2e}", h.b_fem, h.b_hertz, h.h_edge);
            assert!(
                h.balance <= 1e-8,
                "{name} {oname}: force balance {:.2e}",
                h.balance
            );
            assert!(signed.abs() <= 2.0 * signed_iso.abs() + 1e-4, "{name} {oname}: peak-pressure error {signed:.3e} not of the isotropic run's size {signed_iso:.3e}");
            assert!(h.p_rms <= 2.0 * hi.p_rms, "{name} {oname}: RMS pressure error {:.3e} against Hertz(E') vs the isotropic run's {:.3e}", h.p_rms, hi.p_rms);
            if name.ends_with("_3.msh") {
                assert!(
                    signed.abs() < 1e-3,
                    "{name} {oname}: peak pressure off Hertz(E') by {signed:.3e}"
                );
            }
        }
    }
}

/// A quarter (x ≥ 0, z ≥ 0) contact model of the pair or plane scene with
/// the scene files' boundary conditions; `total_force` (N) is the physical
/// force, a quarter of which is applied.
fn quarter(name: &str, plane: bool) -> (Mesh, ContactSolver) {
    quarter_with(name, plane, Default::default())
}

/// [`quarter`] with the candidate rule `cands`.
fn quarter_with(name: &str, plane: bool, cands: Candidates) -> (Mesh, ContactSolver) {
    let m = mesh(name);
    let mat = Material::isotropic(E, NU).unwrap();
    let mut c = Constraints::new(3 * m.n_nodes());
    if !plane {
        fix(&m, &mut c, "fixed_a", [true; 3]);
        fix(&m, &mut c, "sym_x_a", [true, false, false]);
        fix(&m, &mut c, "sym_z_a", [false, false, true]);
    }
    fix(&m, &mut c, "sym_x_b", [true, false, false]);
    fix(&m, &mut c, "sym_z_b", [false, false, true]);
    let pairs = if plane {
        plane_pair()
    } else {
        vec![ContactPair {
            slave: "contact_b".into(),
            master: Master::Surface("contact_a".into()),
        }]
    };
    let ops = MortarOperator::new(&m, &pairs).unwrap();
    let (s, _) = ContactSolver::new(&m, &mat, E, c, ops, Ordering::Metis, cands).unwrap();
    (m, s)
}

/// Exact, penalty factor 1 and augmented Lagrangian (factor 1, FTOLN 0.1):
/// the scene files' three enforcements.
fn enforcements() -> [Enforcement; 3] {
    [
        Enforcement::Exact,
        Enforcement::Penalty { factor: 1.0 },
        Enforcement::Augmented {
            factor: 1.0,
            ftoln: 0.1,
        },
    ]
}

/// The largest |u1 − u2| and the largest |u1| (m), for relative
/// comparisons of two displacement fields.
fn max_diff(u1: &[f64], u2: &[f64]) -> (f64, f64) {
    let scale = u1.iter().map(|x| x.abs()).fold(0.0f64, f64::max);
    let diff = u1
        .iter()
        .zip(u2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    (diff, scale)
}

fn load(m: &Mesh, model_force: f64) -> Vec<f64> {
    let mut f = vec![0.0; 3 * m.n_nodes()];
    fem::surface::add_total_force(m, "load_b", [0.0, -model_force, 0.0], &mut f).unwrap();
    f
}

fn deflection(m: &Mesh, u: &[f64], reference: bool) -> f64 {
    let a = fem::surface::mean_displacement(m, "load_b", u).unwrap()[1];
    let b = if reference {
        fem::surface::mean_displacement(m, "fixed_a", u).unwrap()[1]
    } else {
        0.0
    };
    -(a - b)
}

/// Goal: as the penalty factor grows over five decades, the penalty
/// deflection converges to the exact-enforcement deflection and the
/// penetration falls like 1/penalty.
/// Mesh: plane_quarter_small_tet10 (body B on the rigid plane), 5 mN total.
/// Reference: the same model with exact enforcement.
/// Tolerances: for a penalty ε the contact adds a compliance ∝ 1/ε, so
/// the deflection error and the penetration both scale like 1/factor once
/// the active set has settled (from factor 10 on; measured); over a decade
/// the ratio must be 10 within 20% (an edge row may still switch), and at factor
/// 1e4 the deflection must agree with exact to 1e-4 relative.
#[test]
fn penalty_converges_to_exact() {
    let (m, mut s) = quarter("plane_quarter_small_tet10.msh", true);
    let f = load(&m, 5e-3 / 4.0);
    let (u, rep) = s
        .solve(&f, Enforcement::Exact, ContactOptions::default())
        .unwrap();
    let d_exact = deflection(&m, &u, false);
    assert!(
        rep.max_penetration_m <= 1e-12 * d_exact,
        "exact enforcement penetrates {:.3e} m",
        rep.max_penetration_m
    );
    let mut prev: Option<(f64, f64)> = None;
    for factor in [1.0, 10.0, 100.0, 1e3, 1e4] {
        let (u, rep) = s
            .solve(
                &f,
                Enforcement::Penalty { factor },
                ContactOptions::default(),
            )
            .unwrap();
        let err = (deflection(&m, &u, false) - d_exact).abs() / d_exact;
        let pen = rep.max_penetration_m;
        println!(
            "factor {factor:e}: deflection error {err:.3e}, penetration {pen:.3e} m, active {}",
            rep.active_points
        );
        // From factor 10 on the active set has settled (at factor 1 the
        // penetration of 1 nm spreads contact over 3 more rows).
        if let (Some((e0, p0)), true) = (prev, factor > 10.0) {
            assert!(
                (e0 / err - 10.0).abs() < 2.0,
                "deflection error ratio over a decade {:.2} (want ~10)",
                e0 / err
            );
            assert!(
                (p0 / pen - 10.0).abs() < 2.0,
                "penetration ratio over a decade {:.2} (want ~10)",
                p0 / pen
            );
        }
        prev = Some((err, pen));
    }
    assert!(
        prev.unwrap().0 < 1e-4,
        "penalty 1e4 still {:.2e} from exact",
        prev.unwrap().0
    );
}

/// Goal: KKT conditions and force balance at convergence, for the three
/// enforcements, on the two-body pair-quarter (small mesh) over the Fig. 9
/// forces. Conditions: no tensile pressure (λ ≥ 0: by construction of the
/// active set, asserted anyway); exact: no penetration beyond round-off
/// (1e-12 of the deflection); augmented: penetration ≤ ftoln·depth of every
/// row; contact resultant = applied load to 1e-8 (the bound, the
/// linear solver's residual tolerance); active sets grow with the load.
#[test]
fn kkt_and_force_balance_pair_quarter() {
    let (m, mut s) = quarter("pair_quarter_small_tet10.msh", false);
    let depth_min = s
        .rows()
        .rows
        .iter()
        .map(|r| r.depth)
        .fold(f64::INFINITY, f64::min);
    for enf in enforcements() {
        let mut last_active = 0;
        s.reset_active_set();
        for ftot in [0.1e-3, 1e-3, 5e-3, 10e-3] {
            let fm = ftot / 4.0;
            let (u, rep) = s
                .solve(&load(&m, fm), enf, ContactOptions::default())
                .unwrap();
            let d = deflection(&m, &u, true);
            assert!(d > 0.0, "{enf:?} {ftot}: deflection {d}");
            assert!(
                rep.pressure.iter().all(|p| *p >= 0.0),
                "{enf:?}: tensile contact pressure"
            );
            let bal = (rep.contact_force[1] - fm).abs() / fm;
            assert!(bal <= 1e-8, "{enf:?} F = {ftot}: force balance {bal:.2e}");
            match enf {
                Enforcement::Exact => assert!(
                    rep.max_penetration_m <= 1e-12 * d,
                    "exact: penetration {:.2e}",
                    rep.max_penetration_m
                ),
                Enforcement::Augmented { ftoln, .. } => {
                    for (j, g) in rep.gap.iter().enumerate() {
                        assert!(
                            -g <= ftoln * s.rows().rows[j].depth * (1.0 + 1e-12),
                            "augmented: row {j} penetrates {:.2e} > {ftoln}·depth",
                            -g
                        );
                    }
                }
                _ => assert!(
                    rep.max_penetration_m > 0.0 && rep.max_penetration_m < depth_min * 1e3,
                    "penalty penetration {:.2e}",
                    rep.max_penetration_m
                ),
            }
            assert!(
                rep.active_points >= last_active,
                "{enf:?}: active set shrank with a larger load"
            );
            last_active = rep.active_points;
        }
    }
}

/// Goal: the symmetry-reduced pair-quarter equals the full pair.
/// Meshes: pair_small_tet10 (full, x in [−r, r], z in [−a/2, a/2]) and
/// pair_quarter_small_tet10, generated with the same size parameters
/// (scripts/mesh.sh), so their cross-sections are graded alike but not
/// identical (separate Delaunay meshes). The full pair has a statically
/// determinate support of the four modes contact cannot hold (scenes/pair.toml).
/// Tolerance: 1% on the deflection at 5 mN — the difference between two
/// meshes of this size, estimated from the change of the small pair-quarter
/// deflection against the level-3 mesh (9.834 vs 9.809 nm, 0.3%) with a
/// factor of three for the different triangulation. The support reactions
/// must vanish to 1e-5 of the load: a balanced body loads a statically
/// determinate support only through the asymmetry of the discretisation
/// (A and B are meshed independently, not as mirror images); measured
/// 1.2e-6 of the load.
#[test]
fn pair_quarter_equals_pair() {
    let ftot = 5e-3;
    let (mq, mut sq) = quarter("pair_quarter_small_tet10.msh", false);
    let (uq, _) = sq
        .solve(
            &load(&mq, ftot / 4.0),
            Enforcement::Exact,
            ContactOptions::default(),
        )
        .unwrap();
    let dq = deflection(&mq, &uq, true);

    let m = mesh("pair_small_tet10.msh");
    let mat = Material::isotropic(E, NU).unwrap();
    let mut c = Constraints::new(3 * m.n_nodes());
    fix(&m, &mut c, "fixed_a", [true; 3]);
    let nearest = |group: &str, p: [f64; 3]| {
        let nodes = m.surface_nodes(group).unwrap();
        *nodes
            .iter()
            .min_by(|&&a, &&b| {
                let d = |n: usize| (0..3).map(|k| (m.nodes[n][k] - p[k]).powi(2)).sum::<f64>();
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    let supports = [
        (nearest("load_b", [0.0, R, 0.0]), [true, false, true]),
        (nearest("load_b", [0.0, R, 11.4e-6]), [true, false, false]),
        (
            nearest(
                "curved_b",
                [
                    R * std::f64::consts::FRAC_1_SQRT_2,
                    R * (1.0 - std::f64::consts::FRAC_1_SQRT_2),
                    0.0,
                ],
            ),
            [true, false, false],
        ),
    ];
    for (n, mask) in supports {
        c.fix_nodes(&[n], mask, [0.0; 3]);
    }
    let ops = MortarOperator::new(
        &m,
        &[ContactPair {
            slave: "contact_b".into(),
            master: Master::Surface("contact_a".into()),
        }],
    )
    .unwrap();
    let (mut s, _) =
        ContactSolver::new(&m, &mat, E, c, ops, Ordering::Metis, Default::default()).unwrap();
    let f = load(&m, ftot);
    let (u, rep) = s
        .solve(&f, Enforcement::Exact, ContactOptions::default())
        .unwrap();
    let d = deflection(&m, &u, true);
    println!(
        "pair {d:.5e} m, pair-quarter {dq:.5e} m, rel {:.3e}",
        (d - dq) / dq
    );
    assert!(
        ((d - dq) / dq).abs() < 0.01,
        "pair {d:.4e} vs pair-quarter {dq:.4e}"
    );
    let bal = (rep.contact_force[1] - ftot).abs() / ftot;
    assert!(bal < 1e-8, "pair: force balance {bal:.2e}");
    let r = s.reaction(&u, &f);
    for (n, mask) in supports {
        for k in 0..3 {
            if mask[k] {
                assert!(
                    r[3 * n + k].abs() < 1e-5 * ftot,
                    "support reaction {:.2e} N at node {n} component {k}",
                    r[3 * n + k]
                );
            }
        }
    }
}

/// Bad input: a contact pair whose surfaces never meet.
#[test]
fn contact_pair_that_never_meets_is_an_error() {
    let m = mesh("pair_quarter_small_tet10.msh");
    let err = MortarOperator::new(
        &m,
        &[ContactPair {
            slave: "load_b".into(),
            master: Master::Surface("fixed_a".into()),
        }],
    )
    .unwrap_err();
    assert!(matches!(err, FemError::ContactNoOverlap { .. }), "{err}");
    assert!(
        err.to_string().contains("load_b") && err.to_string().contains("never meet"),
        "{err}"
    );
}

/// Bad input: a contact group that is not in the mesh.
#[test]
fn missing_contact_group_is_an_error() {
    let m = mesh("pair_quarter_small_tet10.msh");
    let err = MortarOperator::new(
        &m,
        &[ContactPair {
            slave: "contact_c".into(),
            master: Master::Surface("contact_a".into()),
        }],
    )
    .unwrap_err();
    assert!(
        matches!(err, FemError::MissingGroup { ref name, .. } if name == "contact_c"),
        "{err}"
    );
}

/// Bad input: an iteration cap too small for the active set to settle gives
/// ContactNotConverged, not a wrong answer. (From the initially touching
/// rows, 10 mN needs several iterations: measured 2-4 on this mesh.)
#[test]
fn iteration_cap_is_reported() {
    let (m, mut s) = quarter("pair_quarter_small_tet10.msh", false);
    let err = s
        .solve(
            &load(&m, 10e-3 / 4.0),
            Enforcement::Exact,
            ContactOptions { max_iterations: 1 },
        )
        .unwrap_err();
    assert!(matches!(err, FemError::ContactNotConverged { .. }), "{err}");
}

/// Bad input: without the x = 0 symmetry plane on body B, nothing holds it
/// sideways (frictionless contact): detected before factorisation, naming
/// the free mode.
#[test]
fn body_free_sideways_is_under_constrained() {
    let m = mesh("pair_quarter_small_tet10.msh");
    let mat = Material::isotropic(E, NU).unwrap();
    let mut c = Constraints::new(3 * m.n_nodes());
    fix(&m, &mut c, "fixed_a", [true; 3]);
    fix(&m, &mut c, "sym_x_a", [true, false, false]);
    fix(&m, &mut c, "sym_z_a", [false, false, true]);
    fix(&m, &mut c, "sym_z_b", [false, false, true]);
    let ops = MortarOperator::new(
        &m,
        &[ContactPair {
            slave: "contact_b".into(),
            master: Master::Surface("contact_a".into()),
        }],
    )
    .unwrap();
    let err =
        ContactSolver::new(&m, &mat, E, c, ops, Ordering::Metis, Default::default()).unwrap_err();
    assert!(matches!(err, FemError::UnderConstrained { .. }), "{err}");
    assert!(
        err.to_string().contains("body_b") && err.to_string().contains("translation along x"),
        "{err}"
    );
}

/// Body B of the plane-quarter small mesh on a rigid plane at height
/// `plane_y` (m): the plane y = 0 touches B along its contact line.
fn plane_at(plane_y: f64) -> (Mesh, ContactSolver) {
    let m = mesh("plane_quarter_small_tet10.msh");
    let mat = Material::isotropic(E, NU).unwrap();
    let mut c = Constraints::new(3 * m.n_nodes());
    fix(&m, &mut c, "sym_x_b", [true, false, false]);
    fix(&m, &mut c, "sym_z_b", [false, false, true]);
    let pairs = vec![ContactPair {
        slave: "contact_b".into(),
        master: Master::RigidPlane {
            point: [0.0, plane_y, 0.0],
            normal: [0.0, 1.0, 0.0],
        },
    }];
    let ops = MortarOperator::new(&m, &pairs).unwrap();
    let (s, _) =
        ContactSolver::new(&m, &mat, E, c, ops, Ordering::Metis, Default::default()).unwrap();
    (m, s)
}

/// Goal: C0, the rows regularised by springs, are the rows at the
/// smallest initial gap, whether the bodies touch, stand apart or overlap,
/// and the springs change nothing: with the plane moved by −g (a gap) or
/// +g (an overlap), body B's solution is the touching one shifted rigidly
/// by −g or +g (small strain, fixed geometry: every row's gap shifts by
/// exactly g along the plane normal, so the discrete solutions differ by
/// the rigid translation exactly).
/// Mesh: plane_quarter_small_tet10 (body B held sideways by its symmetry
/// planes only, in y only by contact), 5 mN total, exact enforcement,
/// g = 1 nm (a tenth of the approach).
/// Tolerance: 1e-6 of g on the mean displacement of the loaded face (the
/// three solves share the factorisation pattern; they differ by the
/// round-off of solves of different right-hand sides, 1e-12 of the 9 nm
/// displacement, i.e. 1e-11 m, 1e-2 of g at worst; measured far below);
/// the rows of C0 at every offset are the same rows, those whose initial
/// gap is the smallest.
#[test]
fn regularised_rows_are_the_rows_at_the_smallest_gap() {
    let g = 1e-9;
    let mut uy = Vec::new();
    let mut c0s = Vec::new();
    for plane_y in [0.0, -g, g] {
        let (m, mut s) = plane_at(plane_y);
        let min_gap = s
            .rows()
            .rows
            .iter()
            .map(|r| r.nodal_gap)
            .fold(f64::INFINITY, f64::min);
        // The initial gap of the closest rows: 0, g or −g.
        assert!((min_gap + plane_y).abs() <= 1e-12 * R, "{min_gap:e}");
        for &j in s.initial_rows() {
            let r = &s.rows().rows[j];
            assert!(r.nodal_gap - min_gap <= 1e-6 * r.depth);
        }
        c0s.push(s.initial_rows().to_vec());
        let (u, rep) = s
            .solve(
                &load(&m, 1.25e-3),
                Enforcement::Exact,
                ContactOptions::default(),
            )
            .unwrap();
        assert!(rep.residual < 1e-8);
        uy.push(fem::surface::mean_displacement(&m, "load_b", &u).unwrap()[1]);
    }
    assert_eq!(c0s[0], c0s[1], "C0 with a gap");
    assert_eq!(c0s[0], c0s[2], "C0 with an overlap");
    let (touch, gap, overlap) = (uy[0], uy[1], uy[2]);
    assert!(
        ((gap - touch) + g).abs() <= 1e-6 * g,
        "gap: {:e}",
        gap - touch
    );
    assert!(
        ((overlap - touch) - g).abs() <= 1e-6 * g,
        "overlap: {:e}",
        overlap - touch
    );
}

/// Goal: a batch of loads (`solve_many`: the iterations one after the
/// other, the recovery solves as one multi-right-hand-side solve) gives
/// the answers of the same loads solved one by one, for every
/// enforcement, and a load outside the candidates' reach still solves.
/// Mesh: pair_quarter_small_tet10 at 0.1-10 mN (physical).
/// Tolerance: both paths solve the same equations with the same factor;
/// the multi-RHS triangular solve sums in another order, so they agree to
/// round-off amplified by the condition of the system (~1e-10 relative on
/// u, measured at or below 3.3e-15); the active sets are identical.
#[test]
fn batched_loads_equal_loads_one_by_one() {
    let (m, mut s) = quarter("pair_quarter_small_tet10.msh", false);
    let forces = [0.1e-3, 1e-3, 2e-3, 5e-3, 10e-3];
    let fs: Vec<Vec<f64>> = forces.iter().map(|f| load(&m, f / 4.0)).collect();
    for enf in enforcements() {
        s.reset_active_set();
        let one: Vec<_> = fs
            .iter()
            .map(|f| s.solve(f, enf, ContactOptions::default()).unwrap())
            .collect();
        s.reset_active_set();
        let many = s.solve_many(&fs, enf, ContactOptions::default()).unwrap();
        assert_eq!(many.len(), fs.len());
        for (k, ((u1, r1), (u2, r2))) in one.iter().zip(&many).enumerate() {
            let (diff, scale) = max_diff(u1, u2);
            println!(
                "{enf:?} F = {}: relative difference {:.1e}",
                forces[k],
                diff / scale
            );
            assert!(
                diff <= 1e-10 * scale,
                "{enf:?} F = {}: |u_batch − u_single| = {diff:.2e} of {scale:.2e}",
                forces[k]
            );
            assert_eq!(r1.active_points, r2.active_points, "{enf:?} active set");
            let d1 = deflection(&m, u1, true);
            let d2 = deflection(&m, u2, true);
            assert!((d1 - d2).abs() <= 1e-10 * d1, "{enf:?}: {d1} vs {d2}");
        }
    }
    // A load in another direction (not a multiple of the last one, so its
    // own load solve) in the same batch still matches.
    let mut mixed = fs.clone();
    let mut tilted = vec![0.0; 3 * m.n_nodes()];
    fem::surface::add_total_force(&m, "load_b", [0.0, -0.5e-3, 0.1e-3], &mut tilted).unwrap();
    mixed.push(tilted);
    s.reset_active_set();
    let many = s
        .solve_many(&mixed, Enforcement::Exact, ContactOptions::default())
        .unwrap();
    let (u1, _) = s
        .solve(&mixed[5], Enforcement::Exact, ContactOptions::default())
        .unwrap();
    let d1 = deflection(&m, &u1, true);
    let d2 = deflection(&m, &many[5].0, true);
    assert!((d1 - d2).abs() <= 1e-10 * d1, "{d1} vs {d2}");
}

/// Goal: with few candidates (only the rows at the smallest initial gap),
/// the rows outside them that a load closes join with their columns
/// solved in full, and the answers equal those with every row a candidate:
/// a load that starts on the one-solve path (W kept, y = L⁻¹ P b) and
/// needs such a row moves to the path with v = K̂⁻¹ b, and the loads after
/// it, one by one and batched, stay on that path.
/// Mesh: pair_quarter_small_tet10 at 1-10 mN (physical), exact enforcement.
/// Tolerance: the same equations and factor; S_jk of the joining rows
/// comes from full solves instead of the pruned forward solve, so the
/// answers differ by round-off amplified by the condition of K̂ and S
/// (~1e-10 relative on u at most, as in `condensations_agree`).
#[test]
fn rows_outside_the_candidates_join_and_agree() {
    let name = "pair_quarter_small_tet10.msh";
    let (m, mut all) = quarter(name, false);
    let few = Candidates {
        gap_m: Some(0.0),
        ..Default::default()
    };
    let (_, mut s) = quarter_with(name, false, few);
    assert!(s.candidate_rows().len() < all.candidate_rows().len());
    let forces = [1e-3, 5e-3, 10e-3];
    let fs: Vec<Vec<f64>> = forces.iter().map(|f| load(&m, f / 4.0)).collect();
    let opts = ContactOptions::default();
    let compare = |u1: &[f64], u2: &[f64], what: &str| {
        let (diff, scale) = max_diff(u1, u2);
        println!("{what}: relative difference {:.1e}", diff / scale);
        assert!(diff <= 1e-10 * scale, "{what}: {diff:.2e} of {scale:.2e}");
    };
    for (k, f) in fs.iter().enumerate() {
        let (u1, r1) = all.solve(f, Enforcement::Exact, opts).unwrap();
        let (u2, r2) = s.solve(f, Enforcement::Exact, opts).unwrap();
        compare(&u1, &u2, &format!("one by one, F = {}", forces[k]));
        assert_eq!(r1.active_points, r2.active_points);
    }
    assert!(s.solved_columns() > 0, "rows outside the candidates joined");
    all.reset_active_set();
    s.reset_active_set();
    let many1 = all.solve_many(&fs, Enforcement::Exact, opts).unwrap();
    let many2 = s.solve_many(&fs, Enforcement::Exact, opts).unwrap();
    for (k, ((u1, _), (u2, _))) in many1.iter().zip(&many2).enumerate() {
        compare(u1, u2, &format!("batched, F = {}", forces[k]));
    }
}

/// Goal: bad loads in a batch are refused like a single bad load (a
/// non-finite entry, a vector of the wrong length).
#[test]
fn batched_non_finite_load_is_an_error() {
    let (m, mut s) = quarter("pair_quarter_small_tet10.msh", false);
    let mut f = load(&m, 1e-3);
    f[0] = f64::NAN;
    let e = s
        .solve_many(
            &[load(&m, 1e-3), f],
            Enforcement::Exact,
            ContactOptions::default(),
        )
        .unwrap_err();
    assert!(matches!(e, FemError::NonFinite { .. }), "{e}");
    // A load vector of the wrong length names what was expected, for the
    // batch and for the single solve, instead of an index panic.
    let short = vec![0.0; 5];
    for e in [
        s.solve_many(
            &[short.clone()],
            Enforcement::Exact,
            ContactOptions::default(),
        )
        .unwrap_err(),
        s.solve(&short, Enforcement::Exact, ContactOptions::default())
            .unwrap_err(),
    ] {
        assert!(
            matches!(e, FemError::InvalidParameter { .. }) && e.to_string().contains("5 entries"),
            "{e}"
        );
    }
}

/// Goal: the two condensations of the candidate rows (the default pruned
/// forward solve on the plain METIS ordering, and the trailing block of a
/// factor with the candidates' DOFs ordered last) give the same contact
/// solution, for every enforcement, and only the second orders DOFs last.
/// Mesh: pair_quarter_small_tet10 at 0.1-10 mN (physical), every row a
/// candidate.
/// Tolerance: both compute S = G K̂⁻¹ Gᵀ exactly in exact arithmetic, from
/// factors of the same matrix in two orderings; they differ by round-off
/// amplified by the condition of K̂ and of S (~1e-10 relative on u at
/// most; measured 6.8e-14 to 1.6e-13); the active sets are identical.
#[test]
fn condensations_agree() {
    let name = "pair_quarter_small_tet10.msh";
    let (m, mut fwd) = quarter(name, false);
    let trailing = Candidates {
        condensation: Condensation::TrailingBlock,
        ..Default::default()
    };
    let (_, mut tb) = quarter_with(name, false, trailing);
    assert_eq!(
        fwd.trailing_dofs(),
        0,
        "the forward solve condenses from no trailing block (it orders only C0's nodes last)"
    );
    assert!(
        tb.trailing_dofs() > 0,
        "the trailing block orders the candidates last"
    );
    assert_eq!(fwd.candidate_rows(), tb.candidate_rows());
    assert_eq!(
        fwd.candidate_rows().len(),
        fwd.rows().rows.len(),
        "every row"
    );
    for enf in enforcements() {
        for f in [0.1e-3, 1e-3, 5e-3, 10e-3] {
            let b = load(&m, f / 4.0);
            let (u1, r1) = fwd.solve(&b, enf, ContactOptions::default()).unwrap();
            let (u2, r2) = tb.solve(&b, enf, ContactOptions::default()).unwrap();
            let (diff, scale) = max_diff(&u1, &u2);
            println!("{enf:?} F = {f}: relative difference {:.1e}", diff / scale);
            assert!(
                diff <= 1e-10 * scale,
                "{enf:?} F = {f}: {diff:.2e} of {scale:.2e}"
            );
            assert_eq!(r1.active_points, r2.active_points, "{enf:?} F = {f}");
        }
    }
}
