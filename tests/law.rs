//! `latchfem law`: bad input, the stiffness gate's exit status both ways,
//! law.csv read by the latch model, and the honesty of the certified
//! bound against a finer solve on two designs other than the paper's.
//!
//! The solving tests mesh with gmsh (scripts/setup.sh installs it) into a
//! cache under the target directory, shared by the tests and kept between
//! runs.

use std::path::PathBuf;
use std::process::Command;

use latchfem::law::certify::{bounds, certify, certify_deflections, ladder, Stop};
use latchfem::law::request::{parse_material, parse_orientation};
use latchfem::law::{LawError, LawRequest, MaterialChoice, Setup};

fn mesh_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("law-meshes")
}

/// Design A: r = 25 µm, a = 10 µm, isotropic 130 GPa / 0.28, 1 and 3 mN.
fn design_a(tolerance: f64) -> LawRequest {
    LawRequest {
        radius_m: 25e-6,
        length_m: 10e-6,
        forces_n: vec![1e-3, 3e-3],
        material: MaterialChoice::Isotropic {
            youngs_modulus_pa: 130e9,
            poisson_ratio: 0.28,
        },
        tolerance,
        setup: Setup::TwoBody,
        gate: None,
        out: PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("law-a"),
        mesh_dir: mesh_dir(),
        min_scale: 0.5,
    }
}

/// Design B: r = 60 µm, a = 15 µm, cubic silicon with ⟨100⟩ in-plane
/// (mesh axes along the cube axes), 2 and 8 mN.
fn design_b(tolerance: f64) -> LawRequest {
    LawRequest {
        radius_m: 60e-6,
        length_m: 15e-6,
        forces_n: vec![2e-3, 8e-3],
        material: MaterialChoice::Cubic {
            constants: parse_material("silicon").unwrap(),
            orientation: parse_orientation("100").unwrap(),
        },
        tolerance,
        setup: Setup::TwoBody,
        gate: None,
        out: PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("law-b"),
        mesh_dir: mesh_dir(),
        min_scale: 0.5,
    }
}

fn invalid_flag(e: LawError) -> (String, String) {
    match e {
        LawError::Invalid { flag, value, .. } => (flag, value),
        other => panic!("expected LawError::Invalid, got {other:?}"),
    }
}

/// Goal: every bad value of the list is a typed error naming the
/// flag and the value; a force beyond the small-strain range is a warning.
/// No tolerances: the checks are exact.
#[test]
fn bad_requests_name_the_flag_and_the_value() {
    let check = |edit: &dyn Fn(&mut LawRequest), flag: &str, value: &str| {
        let mut r = design_a(1e-2);
        edit(&mut r);
        let (f, v) = invalid_flag(r.validate().unwrap_err());
        assert_eq!((f.as_str(), v.as_str()), (flag, value));
    };
    check(&|r| r.radius_m = 0.0, "--radius", "0");
    check(&|r| r.length_m = -1e-6, "--length", "-0.000001");
    check(&|r| r.forces_n = vec![1e-3, -2e-3], "--forces", "-0.002");
    check(&|r| r.forces_n.clear(), "--forces", "[]");
    check(&|r| r.tolerance = 1.5, "--tolerance", "1.5");
    // Above the coarsest level s = 2 no level would be solved.
    check(&|r| r.min_scale = 3.0, "--min-scale", "3");
    let nu = |v: f64| {
        move |r: &mut LawRequest| {
            r.material = MaterialChoice::Isotropic {
                youngs_modulus_pa: 169e9,
                poisson_ratio: v,
            }
        }
    };
    check(&nu(0.5), "--nu", "0.5");
    check(&nu(-1.0), "--nu", "-1");
    // A cubic tensor that is not positive definite: c11 − c12 < 0.
    let (f, v) = invalid_flag(parse_material("c11=60e9,c12=70e9,c44=80e9").unwrap_err());
    assert_eq!(
        (f.as_str(), v.as_str()),
        ("--material", "`c11=60e9,c12=70e9,c44=80e9`")
    );
    let e = parse_material("c11=60e9,c12=70e9,c44=80e9")
        .unwrap_err()
        .to_string();
    assert!(e.contains("positive definite"), "{e}");
    assert!(parse_material("c11=165.7e9,c12=63.9e9,c44=79.6e9").is_ok());
    assert!(parse_material("c11=165.7e9,c12=63.9e9").is_err());
    // Orientations: not orthogonal, not integer Miller directions.
    for bad in [
        "x=[1,1,0],y=[1,0,0]",
        "x=[0.707,0.707,0],y=[-0.707,0.707,0]",
        "111",
    ] {
        let (f, v) = invalid_flag(parse_orientation(bad).unwrap_err());
        assert_eq!((f.as_str(), v), ("--orientation", format!("`{bad}`")));
    }
    assert!(parse_orientation("x=[1,-1,0],y=[1,1,0]").is_ok());
    // 0.5 N on r = 25 µm, a = 10 µm: b/r ≈ 0.13, beyond the stated 0.05.
    let mut r = design_a(1e-2);
    r.forces_n = vec![1e-3, 0.5];
    let w = r.validate().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("small-strain"), "{}", w[0]);
}

/// Goal: the CLI reports a bad flag with exit status 1 and the flag's name
/// (before any meshing), distinct from a failed gate's status 2.
#[test]
fn cli_bad_flag_exits_1_naming_it() {
    let out = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args([
            "law",
            "--radius=-4e-5",
            "--length",
            "25e-6",
            "--forces",
            "5e-3",
        ])
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--radius = -0.00004 is invalid"), "{err}");
    // Usage errors that the argument parser catches (a value that is no
    // number, a mistyped flag) exit 1 too, not clap's 2, which a CI gate
    // would read as a rejected k_c; a negative value written as a separate
    // argument is a value, and reaches the typed check.
    for (args, names) in [
        (&["--radius", "abc"][..], "abc"),
        (&["--raduis", "4e-5"][..], "--raduis"),
        (&["--radius", "-4e-5"][..], "--radius = -0.00004 is invalid"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_latchfem"))
            .arg("law")
            .args(args)
            .args(["--length", "25e-6", "--forces", "5e-3", "--out"])
            .arg(out.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
    }
    let help = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args(["law", "--help"])
        .output()
        .unwrap();
    assert_eq!(help.status.code(), Some(0));
}

fn law_cli(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args([
            "law",
            "--radius",
            "25e-6",
            "--length",
            "10e-6",
            "--forces",
            "1e-3,3e-3",
        ])
        .args(["--E", "130e9", "--nu", "0.28", "--tolerance", "5e-2"])
        .arg("--mesh-dir")
        .arg(mesh_dir())
        .arg("--out")
        .arg(dir)
        .args(extra)
        .output()
        .unwrap()
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Goal: the k_c gate exits 0 when the choice is within its tolerance of
/// the certified secant and 2 when it is not, naming the numbers; law.csv
/// is read unchanged by `latch simulate --contact table:`.
/// Design A at 5e-2 (three levels). Tolerances: the passing choice is the
/// certified secant itself (ratio 1 up to the printed digits) with a 5%
/// gate; the failing one is 1.2 × the secant with a 10% gate (off by 20%,
/// far outside the bound of at most 5e-2 × δ).
#[test]
fn gate_exit_status_both_ways_and_law_csv_feeds_the_latch_model() {
    let dir = tempfile::tempdir().unwrap();
    let first = law_cli(dir.path(), &[]);
    assert!(
        first.status.success(),
        "law failed (gmsh is needed: bash scripts/setup.sh): {}",
        String::from_utf8_lossy(&first.stderr)
    );
    let j = json(&dir.path().join("law.json"));
    let secant_at_3mn = j["rows"][1]["secant_N_per_m"].as_f64().unwrap();
    assert_eq!(j["rows"][1]["force_N"].as_f64(), Some(3e-3));

    let pass_dir = tempfile::tempdir().unwrap();
    let k = format!("{secant_at_3mn:e}");
    let pass = law_cli(pass_dir.path(), &["--k-c", &k, "--k-c-at", "3e-3"]);
    let text = String::from_utf8_lossy(&pass.stdout);
    assert_eq!(
        pass.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&pass.stderr)
    );
    let g = &json(&pass_dir.path().join("law.json"))["gate"];
    assert_eq!(g["pass"], serde_json::json!(true), "{g}");

    let fail_dir = tempfile::tempdir().unwrap();
    let k = format!("{:e}", 1.2 * secant_at_3mn);
    let fail = law_cli(
        fail_dir.path(),
        &["--k-c", &k, "--k-c-at", "3e-3", "--k-c-tolerance", "0.1"],
    );
    let err = String::from_utf8_lossy(&fail.stderr);
    assert_eq!(fail.status.code(), Some(2), "{err}");
    assert!(err.contains("stiffness gate failed"), "{err}");
    let g = &json(&fail_dir.path().join("law.json"))["gate"];
    assert_eq!(g["pass"], serde_json::json!(false), "{g}");
    // law.csv with the linear column still reads as a table law.
    let law_csv = fail_dir.path().join("law.csv");
    let sim = Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .args(["latch", "simulate", "--design", "2", "--accel-g", "120"])
        .arg("--contact")
        .arg(format!("table:{}", law_csv.display()))
        .arg("--out")
        .arg(dir.path().join("sim"))
        .output()
        .unwrap();
    assert!(
        sim.status.success(),
        "latch simulate on law.csv: {}",
        String::from_utf8_lossy(&sim.stderr)
    );
}

/// Goal: the bound is honest. For two designs other than the paper's
/// (A: r = 25 µm, a = 10 µm, isotropic 130 GPa / 0.28, 1-3 mN; B: r = 60
/// µm, a = 15 µm, silicon ⟨100⟩, 2-8 mN), the bound of the level s = 1
/// (from s = 2, 1.41, 1) must contain the change to the finer level
/// s = 0.71: |δ(0.71) − δ(1)| ≤ bound(1) at every force. (This test
/// found the plain remaining change too optimistic on design A at 3 mN,
/// see `law::certify::level_bound`, and a layer law without a new layer
/// on every level, see `law::design::DesignMesh::layers`.) Measured on
/// 2026-12-23 (1, 2, 3 and 4 layers on s = 2 … 0.71): A 1 mN bound 5.4
/// pm, change 3.2 pm; A 3 mN 30 pm, 3.8 pm; B 2 mN 45 pm, 2.8 pm; B 8 mN
/// 71 pm, 4.8 pm. The finer level has half the cross-section's element
/// area and one more layer, so its own error is below that of s = 1 and
/// the change estimates the error of s = 1 from below; no extra tolerance
/// is added to the bound.
#[test]
fn bound_contains_the_finer_solve_on_two_designs() {
    for (name, mut req) in [("A", design_a(1e-12)), ("B", design_b(1e-12))] {
        req.min_scale = ladder(3);
        let cert = certify(&req, &|_| {}).unwrap();
        assert_eq!(cert.stop, Stop::FinestScale(ladder(3)), "design {name}");
        assert_eq!(cert.levels.len(), 4, "design {name}");
        for l in &cert.levels {
            eprintln!(
                "design {name}: s = {:.3}, {} free DOFs, δ = {:?} m",
                l.scale, l.free_dofs, l.deflection_m
            );
        }
        let b = bounds(&cert.levels[..3]);
        let (coarse, fine) = (&cert.levels[2], &cert.levels[3]);
        for (i, f) in req.forces_n.iter().enumerate() {
            let change = (fine.deflection_m[i] - coarse.deflection_m[i]).abs();
            let bound = b[i].unwrap();
            eprintln!(
                "design {name}, F = {f:e} N: δ(1) = {:e} m, bound {bound:.3e} m ({:.2e} rel), change to s = 0.71 {change:.3e} m",
                coarse.deflection_m[i],
                bound / coarse.deflection_m[i]
            );
            assert!(
                change <= bound,
                "design {name}, F = {f:e} N: the finer level moved by {change:e} m, beyond the bound {bound:e} m"
            );
        }
    }
}

/// Goal: `fig9`'s path without the tangent loads (one load per force
/// instead of F(1 − ε), F, F(1 + ε)) gives the same deflections on every
/// level, and no tangents rather than made-up ones. Only the warm start of
/// each load's active set differs; each load's set is converged and its
/// recovery refined until the correction is below 1e-11 of z, so 1e-10
/// relative covers the round-off (measured on the paper's design: 8e-15).
#[test]
fn deflections_without_the_tangent_loads_agree() {
    let mut req = design_a(1e-12);
    req.min_scale = ladder(1);
    let with = certify(&req, &|_| {}).unwrap();
    let without = certify_deflections(&req, &|_| {}).unwrap();
    assert_eq!(with.tangent_n_per_m.len(), req.forces_n.len());
    assert!(without.tangent_n_per_m.is_empty());
    assert_eq!(with.levels.len(), without.levels.len());
    for (a, b) in with.levels.iter().zip(&without.levels) {
        assert_eq!(a.free_dofs, b.free_dofs);
        for (x, y) in a.deflection_m.iter().zip(&b.deflection_m) {
            assert!(
                (x - y).abs() <= 1e-10 * x.abs(),
                "s = {}: {x:e} m with the tangent loads, {y:e} m without",
                a.scale
            );
        }
    }
}

/// Goal: the mesh cache stays sound when threads of one process mesh the
/// same level at once (tests run concurrently; this raced on 2026-12-23:
/// the threads shared one temporary file name, and one renamed the other's
/// file away). Four threads ask for one small mesh; every call must
/// succeed with the same cached file, and no temporary file may remain.
/// No tolerances: the checks are exact.
#[test]
fn concurrent_calls_mesh_the_same_level_safely() {
    use latchfem::study::{ensure, MeshRequest, SceneKind};
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("concurrent-meshes");
    let _ = std::fs::remove_dir_all(&dir);
    let req = MeshRequest {
        scene: SceneKind::PlaneQuarter,
        order: 1,
        params: [("hc", "2e-6"), ("g", "0.5"), ("hf", "10e-6"), ("nz", "2")]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    };
    let paths: Vec<PathBuf> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..4)
            .map(|_| sc.spawn(|| ensure(&req, &dir, "the concurrent test mesh").map(|p| p.0)))
            .collect();
        hs.into_iter()
            .map(|h| {
                h.join()
                    .expect("no panic")
                    .expect("every call meshes or finds the mesh")
            })
            .collect()
    });
    assert!(paths.iter().all(|p| p == &paths[0]), "{paths:?}");
    assert!(paths[0].is_file());
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}
