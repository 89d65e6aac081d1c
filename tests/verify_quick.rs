//! `latchfem verify --quick` as a CI gate: the CI-sized verification runs
//! end to end (gmsh meshes, 20-odd configurations and the four lengths
//! of §5 certified through the path of `law`; 210 s on 2 cores in the CI
//! run of 2026-12-18), every gating check passes, and the report, CSVs and plots it
//! promises exist with the columns.
//!
//! Needs gmsh on PATH (scripts/setup.sh installs it; scripts/test.sh runs
//! setup first).

use std::process::Command;

/// Goal: the quick verification passes and writes its files.
/// Checks: exit status 0 (no gating check failed; the command names the
/// failing checks otherwise), `verification.md` lists the checks,
/// `length_study.csv` has exactly the columns and one row per
/// length and force (4 lengths x 8 forces), the CSV and SVG files linked
/// by the report exist.
#[test]
fn verify_quick_passes_and_writes_the_report() {
    let out = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args(["verify", "--quick", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}\n{stderr}");
    assert!(
        o.status.success(),
        "latchfem verify --quick failed:\n{}",
        stderr
            .lines()
            .filter(|l| l.contains("FAILED") || l.starts_with("Error"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    println!("verify --quick took {:.1} s", t.elapsed().as_secs_f64());
    let md = std::fs::read_to_string(out.path().join("verification.md")).unwrap();
    assert!(md.contains("## Checks"));
    assert!(md.contains("## 1. Mesh convergence"));
    assert!(md.contains("## 5. Analytical laws"));
    assert!(md.contains("## 5b. What the contact law does to latching"));
    assert!(md.contains("latch.kc_choice.design2.threshold"));
    for f in [
        "convergence.csv",
        "convergence.svg",
        "speed_error.csv",
        "error_time.svg",
        "error_dofs.svg",
        "laws.csv",
        "length_study.svg",
        "sensitivity.csv",
        "sensitivity.svg",
        "verify.json",
    ] {
        assert!(out.path().join(f).is_file(), "{f} missing");
        if f != "verify.json" {
            assert!(md.contains(f), "the report does not link {f}");
        }
    }
    let csv = std::fs::read_to_string(out.path().join("length_study.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "length_m,force_N,deflection_fem_m,deflection_fem_error_m,deflection_pt_m,deflection_johnson_m"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4 * 8);
    for r in &rows {
        assert_eq!(r.len(), 6);
        assert!(r.iter().all(|x| x.is_finite()));
        assert!(r[2] > 0.0 && r[3] >= 0.0 && r[3] < r[2]);
    }
    let lengths: std::collections::BTreeSet<u64> =
        rows.iter().map(|r| (r[0] * 1e9).round() as u64).collect();
    assert_eq!(
        lengths.into_iter().collect::<Vec<_>>(),
        vec![10_000, 25_000, 50_000, 100_000]
    );
}
