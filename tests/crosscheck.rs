//! Cross-check tier: latchfem against scikit-fem and CalculiX on the same
//! meshes and scenes (docs/crosscheck.md has the results, the tolerances'
//! derivations and the timings).
//!
//! Run in release: `cargo test --release -p latchfem --test crosscheck`.
//! Needs the external tools that `bash scripts/setup-crosscheck.sh`
//! installs (the scikit-fem venv at `target/venv-skfem`, Debian's
//! `calculix-ccx`). A missing tool FAILS the test with the command that
//! installs it: CI installs them, so a silent pass would hide a broken
//! set-up. `LATCHFEM_SKFEM_PYTHON` and `LATCHFEM_CCX` override the paths.
//!
//! Scenes live in `scripts/skfem/scenes/` and are read by all three codes.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene_path(name: &str) -> PathBuf {
    repo()
        .join("scripts/skfem/scenes")
        .join(format!("{name}.toml"))
}

/// The interpreter of the scikit-fem venv; panics with the set-up command
/// if it is missing.
fn skfem_python() -> PathBuf {
    let p = std::env::var_os("LATCHFEM_SKFEM_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/venv-skfem/bin/python"));
    assert!(
        p.is_file(),
        "the scikit-fem cross-check needs its venv, but {} does not exist: \
         run `bash scripts/setup-crosscheck.sh` (or set LATCHFEM_SKFEM_PYTHON)",
        p.display()
    );
    p
}

/// Runs `python scripts/skfem/SCRIPT args... --out OUT` and parses OUT.
fn run_skfem(script: &str, args: &[&str], out: &Path) -> Value {
    let py = skfem_python();
    let o = Command::new(&py)
        .arg(repo().join("scripts/skfem").join(script))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", py.display()));
    assert!(
        o.status.success(),
        "scikit-fem script {script} {args:?} failed ({}):\n{}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprint!("{}", String::from_utf8_lossy(&o.stdout));
    let text = std::fs::read_to_string(out).expect("scikit-fem output");
    serde_json::from_str(&text).expect("scikit-fem output is JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// A raw little-endian float64 array written by the scripts
/// (`json["array_files"][name]`): exact doubles, where parsing JSON text
/// may be off by an ulp.
fn array(json: &Value, name: &str) -> Vec<f64> {
    let path = json["array_files"][name]
        .as_str()
        .unwrap_or_else(|| panic!("no array {name} in the script's output"));
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {path}: {e}"));
    assert_eq!(bytes.len() % 8, 0, "{path}: not a float64 array");
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// max_i |a_i − b_i| / max_i |a_i|.
fn rel_max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    d / max_abs(a)
}

// ---------------------------------------------------------------------------
// Elasticity: identical discrete system against scikit-fem
// ---------------------------------------------------------------------------

/// Tolerance of the identical-system comparison, relative to max |u|.
///
/// Both codes assemble the same K and f up to round-off (same element, same
/// quadrature points on curved cells, exact rules on straight ones) and
/// solve them with a direct Cholesky factorisation. The classical bound on
/// the difference is κ(K)·ε: κ of the reduced K is 2.6e6 (cantilever TET4
/// h1), 1.9e7 (cantilever TET10 h1) and 2.3e4 (thick cylinder TET10 h1),
/// so κ·ε ≤ 4e-9, a pessimistic bound; observed: 3e-11 and less. Any
/// discretisation difference is at least 2.4e-7 (another degree-5 rule on
/// curved cells; a swapped mid-node or a wrong load area is of order 1),
/// so 1e-9 separates the two by a factor 30 or more on either side
/// (docs/crosscheck.md).
const IDENTICAL_TOL: f64 = 1e-9;

/// Bound on the effect of the stiffness quadrature rule on curved TET10
/// (thick cylinder h1, 5 µm cells on radii of 20-40 µm): the 4-point rule
/// is exact for straight cells only; on these curved cells it moved the
/// displacements by 7.1e-5 of max|u| against the degree-5 rule (latchfem
/// vs ccx, and latchfem vs scikit-fem with the 4-point rule; 9.2e-5 without
/// the pressure load). The bound, 1e-3, leaves a factor 10 over that and is
/// still below the mesh's discretisation error (docs/crosscheck.md).
const QUADRATURE_TOL: f64 = 1e-3;

/// Goal: latchfem and scikit-fem 12.0.2 solve the identical discrete system.
/// Mesh: `scripts/skfem/scenes/NAME.toml` (cantilever h1, thick cylinder h1).
/// Checks: node coordinates in the same order (exactly), nodal displacements
/// to [`IDENTICAL_TOL`] of max |u|, area-mean displacements and reactions to
/// the same relative tolerance.
fn identical_system(name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let (res, u) = latchfem::scene::run(&ls).expect("latchfem solve");
    let sk = run_skfem(
        "elasticity.py",
        &[scene.to_str().unwrap()],
        &dir.path().join("skfem.json"),
    );
    // Same nodes in the same order: both readers compact unused nodes and
    // keep the file order.
    let pts = array(&sk, "points");
    assert_eq!(
        pts.len(),
        3 * ls.mesh.n_nodes(),
        "{name}: node counts differ"
    );
    for (i, p) in ls.mesh.nodes.iter().enumerate() {
        assert_eq!(
            &pts[3 * i..3 * i + 3],
            &p[..],
            "{name}: node {i} has different coordinates in scikit-fem"
        );
    }
    let u_sk = array(&sk, "displacement");
    let d = rel_max_diff(&u, &u_sk);
    eprintln!(
        "{name}: {} DOFs, max|u| = {:.6e} m, max|Δu|/max|u| = {d:.2e}",
        res.dofs,
        max_abs(&u)
    );
    assert!(
        d <= IDENTICAL_TOL,
        "{name}: nodal displacements differ by {d:.3e} of max|u| (tolerance {IDENTICAL_TOL:e})"
    );
    let scale_u = max_abs(&u);
    for (g, u) in &res.mean_displacement {
        let s = floats(&sk["mean_displacement"][g]);
        for k in 0..3 {
            assert!(
                (u[k] - s[k]).abs() <= IDENTICAL_TOL * scale_u,
                "{name}: mean displacement of {g}[{k}]: latchfem {:e}, scikit-fem {:e}",
                u[k],
                s[k]
            );
        }
    }
    let scale_r = res
        .reaction
        .values()
        .flat_map(|r| r.iter())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    for (g, r) in &res.reaction {
        let s = floats(&sk["reaction"][g]);
        for k in 0..3 {
            assert!(
                (r[k] - s[k]).abs() <= IDENTICAL_TOL * scale_r,
                "{name}: reaction on {g}[{k}]: latchfem {:e}, scikit-fem {:e}",
                r[k],
                s[k]
            );
        }
    }
}

#[test]
fn skfem_identical_system_cantilever_tet4() {
    identical_system("cantilever_tet4_h1");
}

#[test]
fn skfem_identical_system_cantilever_tet10() {
    identical_system("cantilever_tet10_h1");
}

#[test]
fn skfem_identical_system_thick_cylinder_tet4() {
    identical_system("thick_cylinder_tet4_h1");
}

#[test]
fn skfem_identical_system_thick_cylinder_tet10_curved() {
    identical_system("thick_cylinder_tet10_h1");
}

// ---------------------------------------------------------------------------
// Elasticity against CalculiX
// ---------------------------------------------------------------------------

/// Runs `python3 scripts/ccx/ccx.py DECK --out OUT` (panics with the set-up
/// command if ccx is missing).
fn run_ccx(deck: &Path, out: &Path) -> Value {
    let ccx = std::env::var_os("LATCHFEM_CCX")
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("PATH").and_then(|p| {
                std::env::split_paths(&p)
                    .map(|d| d.join("ccx"))
                    .find(|c| c.is_file())
            })
        });
    assert!(
        ccx.as_ref().is_some_and(|c| c.is_file()),
        "the CalculiX cross-check needs ccx (Debian calculix-ccx 2.20), but {} does not exist: \
         run `bash scripts/setup-crosscheck.sh` (or set LATCHFEM_CCX)",
        ccx.map_or_else(|| "ccx on PATH".to_string(), |c| c.display().to_string())
    );
    let o = Command::new("python3")
        .arg(repo().join("scripts/ccx/ccx.py"))
        .arg(deck)
        .arg("--out")
        .arg(out)
        .output()
        .expect("cannot start python3");
    assert!(
        o.status.success(),
        "ccx run on {} failed ({}):\n{}\n{}",
        deck.display(),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprint!("{}", String::from_utf8_lossy(&o.stdout));
    serde_json::from_str(&std::fs::read_to_string(out).expect("ccx output")).expect("JSON")
}

/// Relative precision of ccx's `.dat` output: E13.6, 7 significant digits,
/// so a printed value is within half a unit of the 7th digit, 5e-7 of
/// itself.
const CCX_DAT_REL: f64 = 5e-7;

/// Asserts |a_i − b_i| ≤ 5e-7·|a_i| + IDENTICAL_TOL·max|a| for every
/// component (the printed rounding plus the solvers' round-off); returns
/// the largest |a_i − b_i| / (|a_i| + IDENTICAL_TOL·max|a|).
fn assert_printed_precision(what: &str, a: &[f64], b: &[f64]) -> f64 {
    let floor = IDENTICAL_TOL * max_abs(a);
    let mut worst: f64 = 0.0;
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let d = (x - y).abs();
        assert!(
            d <= CCX_DAT_REL * x.abs() + floor,
            "{what}: DOF {i} (node {}, {}): {x:e} vs ccx {y:e}, off by {d:e} \
             (printed precision {CCX_DAT_REL:e} relative)",
            i / 3,
            ["x", "y", "z"][i % 3]
        );
        worst = worst.max(d / (x.abs() + floor));
    }
    worst
}

/// Goal: the CalculiX deck of `latchfem export-ccx` reproduces latchfem's
/// solution to the precision of ccx's printed output where the discrete
/// systems are identical: TET4 (1-point rule in both), and TET10 on
/// straight cells (ccx's 4-point C3D10 rule is exact there, as latchfem's).
/// Mesh/scene: `scripts/skfem/scenes/NAME.toml`.
fn ccx_identical(name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let (_, u) = latchfem::scene::run(&ls).expect("latchfem solve");
    let deck = dir.path().join(format!("{name}.inp"));
    latchfem::export_ccx::write_deck(&scene, &deck, &Default::default()).expect("export-ccx");
    let cx = run_ccx(&deck, &dir.path().join("ccx.json"));
    let u_ccx = array(&cx, "displacement");
    assert_eq!(
        u_ccx.len(),
        u.len(),
        "{name}: ccx printed another node count"
    );
    let w = assert_printed_precision(name, &u, &u_ccx);
    eprintln!(
        "{name}: ccx .dat agrees with latchfem to {w:.2e} relative per component (bound {CCX_DAT_REL:e}), \
         max|Δu|/max|u| = {:.2e}",
        rel_max_diff(&u, &u_ccx)
    );
}

#[test]
fn ccx_identical_cantilever_tet4() {
    ccx_identical("cantilever_tet4_h1");
}

#[test]
fn ccx_identical_cantilever_tet10() {
    ccx_identical("cantilever_tet10_h1");
}

#[test]
fn ccx_identical_thick_cylinder_tet4() {
    ccx_identical("thick_cylinder_tet4_h1");
}

/// Goal: on curved TET10 cells CalculiX's C3D10 integrates the stiffness
/// with the 4-point rule where latchfem uses the 14-point degree-5 rule,
/// so the systems differ by quadrature error. Three-way check on the
/// curved thick cylinder: scikit-fem with the 4-point rule on every cell
/// must reproduce ccx to its printed precision (so the deck is right and
/// the only difference is the rule), and latchfem must differ from ccx by
/// no more than the quadrature sensitivity bound [`QUADRATURE_TOL`].
#[test]
fn ccx_curved_tet10_thick_cylinder_three_way() {
    let name = "thick_cylinder_tet10_h1";
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let (_, u) = latchfem::scene::run(&ls).expect("latchfem solve");
    let deck = dir.path().join(format!("{name}.inp"));
    latchfem::export_ccx::write_deck(&scene, &deck, &Default::default()).expect("export-ccx");
    let u_ccx = array(
        &run_ccx(&deck, &dir.path().join("ccx.json")),
        "displacement",
    );
    let sk = run_skfem(
        "elasticity.py",
        &[scene.to_str().unwrap(), "--quadrature", "deg2"],
        &dir.path().join("skfem_deg2.json"),
    );
    let u_sk2 = array(&sk, "displacement");
    let w = assert_printed_precision("scikit-fem (4-point rule) vs ccx", &u_sk2, &u_ccx);
    let d = rel_max_diff(&u, &u_ccx);
    eprintln!(
        "{name}: scikit-fem(4-point) vs ccx {w:.2e} per component; latchfem(14-point) vs ccx \
         max|Δu|/max|u| = {d:.2e}"
    );
    assert!(
        d <= QUADRATURE_TOL,
        "{name}: latchfem and ccx differ by {d:.3e} of max|u|, more than the quadrature bound {QUADRATURE_TOL:e}"
    );
}

/// Development aid (ignored): compares latchfem, scikit-fem with the
/// 4-point rule and ccx on the scene named by `LATCHFEM_XC_SCENE`.
#[test]
#[ignore]
fn ccx_skfem_deg2_on_any_scene() {
    let scene = PathBuf::from(std::env::var("LATCHFEM_XC_SCENE").expect("LATCHFEM_XC_SCENE"));
    let dir = tempfile::tempdir().unwrap();
    let ls = latchfem::scene::load(&scene).expect("scene");
    let (_, u) = latchfem::scene::run(&ls).expect("latchfem solve");
    let deck = dir.path().join("deck.inp");
    latchfem::export_ccx::write_deck(&scene, &deck, &Default::default()).expect("export-ccx");
    let u_ccx = array(
        &run_ccx(&deck, &dir.path().join("ccx.json")),
        "displacement",
    );
    let sk = run_skfem(
        "elasticity.py",
        &[scene.to_str().unwrap(), "--quadrature", "deg2"],
        &dir.path().join("skfem_deg2.json"),
    );
    let u_sk2 = array(&sk, "displacement");
    eprintln!(
        "{}: skfem(4-point) vs ccx {:.2e}, latchfem vs ccx {:.2e}, latchfem vs skfem(4-point) {:.2e} (of max|u|)",
        scene.display(),
        rel_max_diff(&u_sk2, &u_ccx),
        rel_max_diff(&u, &u_ccx),
        rel_max_diff(&u, &u_sk2)
    );
}

/// Development aid (ignored): writes the ccx deck of `LATCHFEM_XC_SCENE`
/// to `LATCHFEM_XC_DECK`.
#[test]
#[ignore]
fn export_ccx_any_scene() {
    let scene = PathBuf::from(std::env::var("LATCHFEM_XC_SCENE").expect("LATCHFEM_XC_SCENE"));
    let deck = PathBuf::from(std::env::var("LATCHFEM_XC_DECK").expect("LATCHFEM_XC_DECK"));
    latchfem::export_ccx::write_deck(&scene, &deck, &Default::default()).expect("export-ccx");
}

// ---------------------------------------------------------------------------
// Contact: deflection at 0.5, 5 and 10 mN
// ---------------------------------------------------------------------------

/// Total (physical) forces of the contact checks, N.
const CONTACT_LOADS_N: [f64; 3] = [0.5e-3, 5e-3, 10e-3];
/// Radius and axial length of the half-cylinders, m (meshes/README.md §3).
const RADIUS: f64 = 40e-6;
const LENGTH_A: f64 = 22.8e-6;
/// Size field of the small CI meshes near the contact line:
/// h(d) = HC + G·d (meshes/README.md, `*_small_*`: hc 20e-9, g 0.35).
const HC: f64 = 20e-9;
const G: f64 = 0.35;

/// latchfem's deflection −(mean u_y of `load_b`) (m) and contact
/// half-width at z = 0 (m) at each total force of [`CONTACT_LOADS_N`],
/// with the scene's enforcement; plus the wall time (s) of the model build
/// and all solves.
fn latchfem_contact(scene: &Path) -> (Vec<(f64, f64)>, f64) {
    let t = std::time::Instant::now();
    let ls = latchfem::scene::load(scene).expect("scene");
    let mut model = latchfem::scene::contact_model(&ls).expect("contact model");
    let per_scale = scene_total_force(&ls);
    let out = CONTACT_LOADS_N
        .iter()
        .map(|&ft| {
            let r = model.solve(&ls, ft / per_scale).expect("contact solve");
            let m = fem::surface::mean_displacement(&ls.mesh, "load_b", &r.u).unwrap();
            (-m[1], r.summary.half_width_m.expect("a half-width"))
        })
        .collect();
    (out, t.elapsed().as_secs_f64())
}

/// The physical total force (N) of the scene's loads at scale 1: |F_y| of
/// the load on `load_b` times the symmetry factor.
fn scene_total_force(ls: &latchfem::scene::LoadedScene) -> f64 {
    let f = ls
        .scene
        .load
        .iter()
        .find(|l| l.group == "load_b")
        .and_then(|l| l.force)
        .expect("a force on load_b");
    f[1].abs() * ls.scene.symmetry_factor.unwrap_or(1.0)
}

/// Tolerance on the deflection between two contact discretisations on the
/// same mesh, m: the edge of the contact zone is resolved to one element
/// size h_e = h(b) in each (latchfem: P1 multipliers on the slave corner
/// nodes; scikit-fem: collocation at every slave node; ccx: penalty at the
/// slave faces' integration points), so their contact widths may differ by
/// up to h_e. For line contact, Johnson (1985) Eq. (5.36),
/// δ = Σᵢ P(1−νᵢ²)/(πEᵢ)·(2 ln(4rᵢ/b) − 1), so at a fixed load
/// |∂δ/∂b| = 2P/(πE* b) and
///
///     tol = 2 P h_e / (π E* b),   P = F/a (N/m), b² = 4 P R*/(π E*)
///
/// (Johnson §4.2), with E* = E/(1−ν²), R* = r for the rigid plane and
/// E* = E/(2(1−ν²)), R* = r/2 for two identical cylinders. The bulk
/// discretisation is identical in the codes and cancels. At 5 mN on the
/// small meshes this is about 7 % of the deflection, where the codes were
/// measured to agree to 0.3-0.4 % (docs/crosscheck.md): the bound is what
/// can be justified a priori, not a fit.
fn edge_tolerance(total_force: f64, pair: bool, e: f64, nu: f64) -> (f64, f64) {
    let p = total_force / LENGTH_A;
    let (es, rs) = if pair {
        (e / (2.0 * (1.0 - nu * nu)), RADIUS / 2.0)
    } else {
        (e / (1.0 - nu * nu), RADIUS)
    };
    let b = (4.0 * p * rs / (std::f64::consts::PI * es)).sqrt();
    let he = HC + G * b;
    (2.0 * p * he / (std::f64::consts::PI * es * b), he)
}

/// Goal: deflection of the plane-quarter and pair-quarter scenes, exact
/// enforcement, latchfem (mortar, P1 multipliers) against scikit-fem
/// (node-to-surface collocation, active set on the slave face's nodes) on
/// the same small TET10 mesh, at 0.5, 5 and 10 mN total. Tolerance:
/// [`edge_tolerance`] on the deflection, h_e on the half-width at z = 0.
fn skfem_contact(name: &str, pair: bool) {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let per_scale = scene_total_force(&ls);
    let (lf, t_lf) = latchfem_contact(&scene);
    let scales: Vec<String> = CONTACT_LOADS_N
        .iter()
        .map(|f| format!("{}", f / per_scale))
        .collect();
    let sk = run_skfem(
        "contact.py",
        &[scene.to_str().unwrap(), "--scales", &scales.join(",")],
        &dir.path().join("skfem_contact.json"),
    );
    let e = ls.scene.material.e.expect("an isotropic scene");
    let nu = ls.scene.material.nu.expect("an isotropic scene");
    for (k, &ft) in CONTACT_LOADS_N.iter().enumerate() {
        let r = &sk["results"][k];
        let d_sk = -r["mean_displacement"]["load_b"][1].as_f64().unwrap();
        let b_sk = r["half_width_z0_m"].as_f64().unwrap();
        let (d_lf, b_lf) = lf[k];
        let (tol, he) = edge_tolerance(ft, pair, e, nu);
        eprintln!(
            "{name} at {:.1} mN: deflection latchfem {d_lf:.6e} m, scikit-fem {d_sk:.6e} m, \
             difference {:.2} % (tolerance {:.2} %); half-width {b_lf:.4e} / {b_sk:.4e} m (h_e {he:.2e} m)",
            ft * 1e3,
            100.0 * (d_lf - d_sk).abs() / d_lf,
            100.0 * tol / d_lf
        );
        assert!(
            (d_lf - d_sk).abs() <= tol,
            "{name} at {} mN: deflection latchfem {d_lf:e} m vs scikit-fem {d_sk:e} m, \
             beyond the contact-edge tolerance {tol:e} m",
            ft * 1e3
        );
        assert!(
            (b_lf - b_sk).abs() <= he,
            "{name} at {} mN: half-width latchfem {b_lf:e} m vs scikit-fem {b_sk:e} m, more than h_e = {he:e} m apart",
            ft * 1e3
        );
    }
    let t_sk = sk["timings_s"]["total"].as_f64().unwrap();
    eprintln!("{name}: wall time latchfem {t_lf:.2} s, scikit-fem {t_sk:.2} s (3 loads)");
}

#[test]
fn skfem_contact_plane_quarter_exact() {
    skfem_contact("plane_quarter_small_tet10", false);
}

#[test]
fn skfem_contact_pair_quarter_exact() {
    skfem_contact("pair_quarter_small_tet10", true);
}

/// Penalty factors (× E/h) of the CalculiX sweep in CI; override with
/// `LATCHFEM_CCX_PENALTY_FACTORS=0.1,1,10,100` for the full sweep of
/// docs/crosscheck.md.
const CCX_PENALTY_FACTORS: [f64; 2] = [1.0, 10.0];

/// Goal: pair-quarter (small TET10 mesh) in CalculiX 2.20, frictionless
/// surface-to-surface penalty contact with a linear pressure-overclosure
/// law, over a sweep of the penalty slope K = factor·E/h (h the smallest
/// slave-face depth), at 0.5, 5 and 10 mN total (three load steps of one
/// ccx run per slope), against latchfem's exact (mortar) deflection.
///
/// The penalty adds a compliance: d(K) = d∞ + c/K to first order, so the
/// two largest slopes are extrapolated to d∞ (Richardson in 1/K). Deck:
/// `latchfem::export_ccx` with the 0.5 nm initial overclosure added back
/// (body B is free along y, so the shift is a rigid re-parametrisation).
/// Tolerance: [`edge_tolerance`] (the contact discretisations differ at
/// the zone's edge) plus the extrapolation's own uncertainty, taken as
/// |d∞ − d(K_max)|.
#[test]
fn ccx_contact_pair_quarter_penalty_sweep() {
    let name = "pair_quarter_small_tet10";
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let per_scale = scene_total_force(&ls);
    let (lf, t_lf) = latchfem_contact(&scene);
    let factors: Vec<f64> = match std::env::var("LATCHFEM_CCX_PENALTY_FACTORS") {
        Ok(s) => s
            .split(',')
            .map(|x| x.trim().parse().expect("a factor"))
            .collect(),
        Err(_) => CCX_PENALTY_FACTORS.to_vec(),
    };
    assert!(factors.len() >= 2, "the sweep needs at least two slopes");
    let scales: Vec<f64> = CONTACT_LOADS_N.iter().map(|f| f / per_scale).collect();
    // Base slope: factor 1 (the deck's default for this scene).
    let (_, base) =
        latchfem::export_ccx::deck(&ls, &latchfem::export_ccx::Options::default()).expect("export");
    let k1 = base.penalty_slope_pa_per_m.expect("a contact scene");
    let mut sweep = Vec::new(); // (K, deflections per load, wall time)
    for &fac in &factors {
        let opts = latchfem::export_ccx::Options {
            penalty_slope_pa_per_m: Some(fac * k1),
            load_scales: scales.clone(),
            ..Default::default()
        };
        let deck = dir.path().join(format!("{name}_k{fac}.inp"));
        let (text, info) = latchfem::export_ccx::deck(&ls, &opts).expect("export");
        std::fs::write(&deck, text).unwrap();
        let cx = run_ccx(&deck, &dir.path().join(format!("ccx_k{fac}.json")));
        let mut d = Vec::new();
        for k in 0..scales.len() {
            let mut u = array(&cx, &format!("displacement_step{}", k + 1));
            for &n in &info.shifted_nodes {
                for c in 0..3 {
                    u[3 * n + c] += info.shift_m[c];
                }
            }
            let m = fem::surface::mean_displacement(&ls.mesh, "load_b", &u).unwrap();
            d.push(-m[1]);
        }
        sweep.push((fac * k1, d, cx["wall_s"].as_f64().unwrap()));
    }
    let e = ls.scene.material.e.expect("an isotropic scene");
    let nu = ls.scene.material.nu.expect("an isotropic scene");
    let n = sweep.len();
    let (ka, da, _) = &sweep[n - 2];
    let (kb, db, _) = &sweep[n - 1];
    for (k, &ft) in CONTACT_LOADS_N.iter().enumerate() {
        // d = d∞ + c/K through the two largest slopes.
        let c = (da[k] - db[k]) / (1.0 / ka - 1.0 / kb);
        let d_inf = db[k] - c / kb;
        let (tol_edge, _) = edge_tolerance(ft, true, e, nu);
        let tol = tol_edge + (d_inf - db[k]).abs();
        let d_lf = lf[k].0;
        let line: Vec<String> = sweep
            .iter()
            .map(|(kk, d, _)| format!("K {:.2e} Pa/m: {:.6e}", kk, d[k]))
            .collect();
        eprintln!(
            "{name} at {:.1} mN: ccx {}; extrapolated {d_inf:.6e} m; latchfem exact {d_lf:.6e} m; \
             difference {:.2} % (tolerance {:.2} %)",
            ft * 1e3,
            line.join(", "),
            100.0 * (d_inf - d_lf).abs() / d_lf,
            100.0 * tol / d_lf
        );
        assert!(
            (d_inf - d_lf).abs() <= tol,
            "{name} at {} mN: ccx extrapolated deflection {d_inf:e} m vs latchfem {d_lf:e} m, beyond {tol:e} m",
            ft * 1e3
        );
        // The penalty error must shrink as K grows (ccx converges).
        assert!(
            (db[k] - d_lf).abs() <= (da[k] - d_lf).abs() + tol_edge,
            "{name} at {} mN: ccx does not approach latchfem as the slope grows",
            ft * 1e3
        );
    }
    let t_ccx: Vec<String> = sweep.iter().map(|(_, _, t)| format!("{t:.1}")).collect();
    eprintln!(
        "{name}: wall time latchfem {t_lf:.2} s (exact, 3 loads), ccx {} s (per slope, 3 loads)",
        t_ccx.join(" / ")
    );
}

// ---------------------------------------------------------------------------
// Side-by-side wall times (ignored: run by hand for docs/crosscheck.md)
// ---------------------------------------------------------------------------

/// CPU time (user + system, s) of this process so far, from
/// /proc/self/stat (Linux; clock ticks of 1/100 s).
fn process_cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime, stime are the
    // 14th and 15th fields of the line.
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// Runs `f`; returns its result, wall time and this process's CPU time, s.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let c = process_cpu_s();
    let t = std::time::Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64(), process_cpu_s() - c)
}

/// Wall times of latchfem, scikit-fem and CalculiX on the same meshes in
/// one run, as a Markdown table on stderr (and in `LATCHFEM_TIMING_OUT` if
/// set). latchfem runs in this process (mesh read included); scikit-fem and
/// ccx are timed as processes (interpreter start-up included for
/// scikit-fem; ccx's own run for CalculiX, OMP_NUM_THREADS=1). Run with
/// `RAYON_NUM_THREADS=1` to compare one thread against one thread:
///
///     RAYON_NUM_THREADS=1 cargo test --release -p latchfem --test crosscheck \
///         timing_table -- --ignored --nocapture
#[test]
#[ignore]
fn timing_table() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = Vec::new();
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "all".into());
    // Elasticity.
    for name in [
        "cantilever_tet10_h1",
        "cantilever_tet10_h2",
        "cantilever_tet10_h3",
        "thick_cylinder_tet10_h2",
    ] {
        let scene = scene_path(name);
        if !scene.is_file() {
            continue;
        }
        let ((res, u), t_lf, c_lf) = timed(|| {
            let ls = latchfem::scene::load(&scene).expect("scene");
            latchfem::scene::run(&ls).expect("solve")
        });
        let (sk, t_sk, _) = timed(|| {
            run_skfem(
                "elasticity.py",
                &[scene.to_str().unwrap()],
                &dir.path().join(format!("{name}_sk.json")),
            )
        });
        let deck = dir.path().join(format!("{name}.inp"));
        latchfem::export_ccx::write_deck(&scene, &deck, &Default::default()).expect("export");
        let cx = run_ccx(&deck, &dir.path().join(format!("{name}_ccx.json")));
        let t_cx = cx["wall_s"].as_f64().unwrap();
        let c_cx = cx["cpu_s"].as_f64().unwrap();
        let c_sk = sk["timings_s"]["cpu"].as_f64().unwrap();
        let d_sk = rel_max_diff(&u, &array(&sk, "displacement"));
        let d_cx = rel_max_diff(&u, &array(&cx, "displacement"));
        rows.push(format!(
            "| elasticity | {name} | {} | {t_lf:.2} s / {c_lf:.2} s | {:.1} / {:.1} | {:.1} / {:.1} | {d_sk:.0e} / {d_cx:.0e} |",
            res.dofs,
            t_sk / t_lf,
            c_sk / c_lf,
            t_cx / t_lf,
            c_cx / c_lf
        ));
    }
    // Contact, three loads (0.5, 5, 10 mN).
    let name = "pair_quarter_small_tet10";
    let scene = scene_path(name);
    let ls = latchfem::scene::load(&scene).expect("scene");
    let per_scale = scene_total_force(&ls);
    let scales: Vec<f64> = CONTACT_LOADS_N.iter().map(|f| f / per_scale).collect();
    let ((lf, _), t_lf, c_lf) = timed(|| latchfem_contact(&scene));
    let scale_arg: Vec<String> = scales.iter().map(|s| s.to_string()).collect();
    let (sk, t_sk, _) = timed(|| {
        run_skfem(
            "contact.py",
            &[scene.to_str().unwrap(), "--scales", &scale_arg.join(",")],
            &dir.path().join("contact_sk.json"),
        )
    });
    let (_, base) =
        latchfem::export_ccx::deck(&ls, &latchfem::export_ccx::Options::default()).unwrap();
    let mut t_cx = Vec::new();
    for fac in [1.0, 10.0] {
        let opts = latchfem::export_ccx::Options {
            penalty_slope_pa_per_m: Some(fac * base.penalty_slope_pa_per_m.unwrap()),
            load_scales: scales.clone(),
            ..Default::default()
        };
        let deck = dir.path().join(format!("contact_k{fac}.inp"));
        std::fs::write(&deck, latchfem::export_ccx::deck(&ls, &opts).unwrap().0).unwrap();
        let cx = run_ccx(&deck, &dir.path().join(format!("contact_k{fac}.json")));
        t_cx.push((
            cx["wall_s"].as_f64().unwrap(),
            cx["cpu_s"].as_f64().unwrap(),
        ));
    }
    let c_sk = sk["timings_s"]["cpu"].as_f64().unwrap();
    let d_sk = -sk["results"][1]["mean_displacement"]["load_b"][1]
        .as_f64()
        .unwrap();
    rows.push(format!(
        "| contact, 3 loads | {name} | {} | {t_lf:.2} s / {c_lf:.2} s | {:.0} / {:.0} | {:.0} / {:.0} (K = E/h), {:.0} / {:.0} (K = 10 E/h) | {:.1e} (5 mN, scikit-fem) |",
        3 * ls.mesh.n_nodes(),
        t_sk / t_lf,
        c_sk / c_lf,
        t_cx[0].0 / t_lf,
        t_cx[0].1 / c_lf,
        t_cx[1].0 / t_lf,
        t_cx[1].1 / c_lf,
        (d_sk - lf[1].0).abs() / lf[1].0
    ));
    let table = format!(
        "latchfem threads: {threads}; scikit-fem and ccx: one thread\n\n\
         | problem | mesh | DOFs | latchfem wall / CPU | scikit-fem / latchfem (wall / CPU) | CalculiX / latchfem (wall / CPU) | difference to latchfem (scikit-fem / ccx) |\n\
         |---|---|---|---|---|---|---|\n{}\n",
        rows.join("\n")
    );
    eprintln!("{table}");
    if let Ok(p) = std::env::var("LATCHFEM_TIMING_OUT") {
        std::fs::write(p, &table).unwrap();
    }
}

/// One exact contact load of the default scene (pair-quarter TET10,
/// 212,625 free DOFs) against CalculiX 2.20 on the same mesh, both on 2
/// threads (issue 16, target 4; docs/crosscheck.md §4). ccx runs the
/// penalty slopes `LATCHFEM_CCX_FACTORS` × E/h (default 10 and 100) as
/// processes; latchfem runs `scene::run` in this process, timed before and
/// after them. Prints each slope's wall time, its deflection at the
/// scene's 5 mN and the difference to latchfem's exact one (the penalty
/// error, which shrinks like 1/K), and the ratios. `LATCHFEM_CCX_REUSE`
/// (a directory) reuses `k<F>.json` results of an earlier run there.
///
///     cargo test --release -p latchfem --test crosscheck ccx_contact_at_size -- --ignored --nocapture
#[test]
#[ignore]
fn ccx_contact_at_size() {
    let scene = repo().join("scenes/pair_quarter.toml");
    let ls = latchfem::scene::load(&scene).expect("scene");
    let run_lf = || {
        let t = std::time::Instant::now();
        let (r, _) = latchfem::scene::run(&ls).expect("latchfem");
        (
            r.deflection_m.expect("a deflection"),
            t.elapsed().as_secs_f64(),
        )
    };
    let (d_lf, t_before) = run_lf();
    let factors: Vec<f64> = std::env::var("LATCHFEM_CCX_FACTORS")
        .unwrap_or_else(|_| "10,100".into())
        .split(',')
        .map(|x| x.trim().parse().expect("a factor"))
        .collect();
    let reuse = std::env::var_os("LATCHFEM_CCX_REUSE").map(PathBuf::from);
    let dir = tempfile::tempdir().unwrap();
    let (_, base) =
        latchfem::export_ccx::deck(&ls, &latchfem::export_ccx::Options::default()).expect("export");
    let k1 = base.penalty_slope_pa_per_m.expect("a contact scene");
    let mut rows = Vec::new();
    for fac in factors {
        let opts = latchfem::export_ccx::Options {
            penalty_slope_pa_per_m: Some(fac * k1),
            ..Default::default()
        };
        let (text, info) = latchfem::export_ccx::deck(&ls, &opts).expect("export");
        let json = match &reuse {
            Some(d) => d.join(format!("k{fac}.json")),
            None => {
                let deck = dir.path().join(format!("k{fac}.inp"));
                std::fs::write(&deck, text).unwrap();
                let out = dir.path().join(format!("k{fac}.json"));
                let o = Command::new("python3")
                    .arg(repo().join("scripts/ccx/ccx.py"))
                    .arg(&deck)
                    .args(["--threads", "2", "--out"])
                    .arg(&out)
                    .output()
                    .expect("cannot start python3");
                assert!(
                    o.status.success(),
                    "ccx failed: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                out
            }
        };
        let mut cx: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        // Array files sit beside the JSON (`{--out}.{name}.f64`), named
        // relative to wherever ccx.py ran: take their file names.
        let base = json.parent().expect("a folder").to_path_buf();
        if let Some(files) = cx["array_files"].as_object_mut() {
            for v in files.values_mut() {
                let name = v
                    .as_str()
                    .and_then(|p| Path::new(p).file_name().map(|f| f.to_owned()));
                if let Some(f) = name {
                    *v = Value::String(base.join(f).display().to_string());
                }
            }
        }
        let mut u = array(&cx, "displacement");
        for &n in &info.shifted_nodes {
            for c in 0..3 {
                u[3 * n + c] += info.shift_m[c];
            }
        }
        let d = latchfem::scene::deflection(&ls, &u)
            .unwrap()
            .expect("a deflection");
        rows.push((fac, cx["wall_s"].as_f64().unwrap(), d));
    }
    let (d_lf2, t_after) = run_lf();
    assert!(
        (d_lf - d_lf2).abs() <= 1e-12 * d_lf,
        "latchfem is deterministic"
    );
    let t_lf = t_before.min(t_after);
    eprintln!(
        "latchfem exact: {:.6e} m, {t_before:.2} s before and {t_after:.2} s after ccx",
        d_lf
    );
    for (fac, t, d) in &rows {
        eprintln!(
            "ccx K = {fac} E/h: {t:.1} s, deflection {d:.6e} m ({:+.3} % from latchfem): {:.0}x latchfem's time",
            100.0 * (d - d_lf) / d_lf,
            t / t_lf
        );
    }
}
