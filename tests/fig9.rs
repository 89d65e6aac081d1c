//! The main job on a small scene, as a test: `latchfem fig9` on the small
//! pair-quarter mesh writes the CSV, SVG and JSON the README promises, with
//! physically sane values.

use std::process::Command;

/// Goal: the Fig. 9 command runs end to end and its outputs hold together.
/// Mesh: meshes/pair_quarter_small_tet10.msh (23k free DOFs); default forces.
/// Checks and tolerances:
/// - the CSV starts with the columns of the issue, in order, units in the names;
/// - deflection grows with force, and the secant F/δ grows with force (a
///   Hertzian line contact stiffens: δ ∝ F ln(c/F));
/// - FEM and Eq. (3) agree within 15% over 0.1-10 mN: the two differ by the
///   bulk compliance of the half-cylinders that Eq. (3) models only
///   approximately (measured 6-9% on this mesh, 0.3% from the converged
///   value; 15% flags a broken solver, not a modelling change);
/// - the FEM half-width is within 35% of Hertz's: it is located at the
///   midpoint between the last active and the first inactive row, and the
///   row spacing at b on this coarse mesh is up to 40% of b (e.g. rows at
///   205 and 309 nm around b = 251 nm at 5 mN), so the location alone can
///   be 20% off; measured worst 23%;
/// - force balance to 1e-8 for every load (the bound).
#[test]
fn fig9_runs_on_the_small_scene() {
    let out = tempfile::tempdir().unwrap();
    let mesh = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/meshes/pair_quarter_small_tet10.msh"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args(["fig9", "--mesh", mesh, "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "fig9 failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("secant stiffness at 5 mN"), "{stdout}");
    let csv = std::fs::read_to_string(out.path().join("fig9.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let want = [
        "force_N",
        "deflection_fem_m",
        "deflection_pt_m",
        "deflection_johnson_m",
        "deflection_linear_m",
        "half_width_fem_m",
        "half_width_hertz_m",
    ];
    assert_eq!(&header[..want.len()], &want, "fig9.csv header");
    // Empty cells (values not computed, e.g. `deflection_error_m` of a
    // single mesh) read as NaN here, so that using one fails the checks.
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    if v.is_empty() {
                        f64::NAN
                    } else {
                        v.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect();
    let err = header
        .iter()
        .position(|h| *h == "deflection_error_m")
        .expect("fig9.csv has deflection_error_m");
    assert!(
        rows.iter().all(|r| r[err].is_nan()),
        "a single mesh has no bound: deflection_error_m must be empty"
    );
    assert_eq!(rows.len(), 8, "default sweep has 8 forces");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for w in rows.windows(2) {
        let (f0, d0, f1, d1) = (w[0][0], w[0][1], w[1][0], w[1][1]);
        assert!(f1 > f0 && d1 > d0, "deflection must grow with force");
        assert!(f1 / d1 > f0 / d0, "secant must stiffen with force");
    }
    for r in &rows {
        let rel = (r[col("deflection_fem_m")] - r[col("deflection_pt_m")]).abs()
            / r[col("deflection_pt_m")];
        assert!(rel < 0.15, "FEM vs Eq. (3) {rel:.3} at F = {}", r[0]);
        let hw = (r[col("half_width_fem_m")] - r[col("half_width_hertz_m")]).abs()
            / r[col("half_width_hertz_m")];
        assert!(hw < 0.35, "half-width vs Hertz {hw:.3} at F = {}", r[0]);
        assert!(
            r[col("force_balance_rel")] <= 1e-8,
            "force balance at F = {}",
            r[0]
        );
    }
    let svg = std::fs::read_to_string(out.path().join("fig9.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("Eq. (3)"),
        "fig9.svg"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("fig9.json")).unwrap())
            .unwrap();
    assert!(json["secant_fem_n_per_m"].as_f64().unwrap() > 0.0);
}

/// Goal: the main job's default path is the certified one: every row of
/// fig9.csv carries its bound, below the tolerance, and the 5 mN value
/// agrees with the verification report's independent reference.
/// Mesh: the paper's design family of `latchfem law` (gmsh), forces 1 and
/// 5 mN, tolerance 5e-2 (three levels s = 2, 1.41, 1: the fewest that give
/// a bound; about 25 s on 2 cores).
/// Checks and tolerances:
/// - `deflection_error_m` is present and at most 5e-2 × δ at both forces,
///   and fig9.json says certified with three levels;
/// - δ(5 mN) lies within its own bound plus the reference's uncertainty
///   of δ∞(5 mN) = 9.8062 ± 0.0408 nm: the Richardson-extrapolated value of
///   the graded pair-quarter TET10 levels in docs/verification.md §1 (a
///   different mesh family, solved by `latchfem verify` at commit f5bb10f,
///   2026-12-18; 9.8093 ± 0.0384 nm at a35149b; a regression value with
///   that provenance, not an output of this path).
#[test]
fn fig9_default_path_is_certified() {
    let out = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args(["fig9", "--forces", "1e-3,5e-3", "--tolerance", "5e-2"])
        .arg("--mesh-dir")
        .arg(out.path().join("meshes"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "fig9 failed (gmsh is needed for the certified path: bash scripts/setup.sh): {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut rd = csv::Reader::from_path(out.path().join("fig9.csv")).unwrap();
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let d: f64 = r[col("deflection_fem_m")].parse().unwrap();
        let e: f64 = r[col("deflection_error_m")]
            .parse()
            .expect("the certified path fills deflection_error_m");
        assert!(e > 0.0 && e <= 5e-2 * d, "bound {e:e} of δ = {d:e}");
        if r[col("force_N")].parse::<f64>().unwrap() == 5e-3 {
            let (reference, u) = (9.8062e-9, 0.0408e-9);
            assert!(
                (d - reference).abs() <= e + u,
                "δ(5 mN) = {d:e} ± {e:e} m against the report's {reference:e} ± {u:e} m"
            );
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("fig9.json")).unwrap())
            .unwrap();
    assert_eq!(json["certified_to_tolerance"], serde_json::json!(true));
    assert_eq!(json["levels"].as_array().unwrap().len(), 3);
    assert!(json["secant_fem_error_n_per_m"].as_f64().unwrap() > 0.0);
}
