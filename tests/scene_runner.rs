//! The scene runner as a user meets it: the built `latchfem` binary run on
//! the scene files in `tests/data/scenes/` (meshes from `meshes/`, paths
//! relative to each scene file).
//!
//! Run: `cargo test --release -p latchfem --test scene_runner`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenes")
        .join(name)
}

/// Runs `latchfem run SCENE --out DIR [extra...]` from a directory other
/// than the scene's (so that relative mesh paths must be resolved against
/// the scene file, not the working directory).
fn run_scene(name: &str, out: &Path, extra: &[&str]) -> Output {
    run_scene_with(name, out, extra, &[])
}

/// [`run_scene`] with environment variables `env` set.
fn run_scene_with(name: &str, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let cwd = out.parent().expect("temp dir has a parent");
    Command::new(env!("CARGO_BIN_EXE_latchfem"))
        .current_dir(cwd)
        .envs(env.iter().copied())
        .arg("run")
        .arg(scene(name))
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("the latchfem binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn vec3(v: &serde_json::Value, what: &str) -> [f64; 3] {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what} is not an array: {v}"));
    assert_eq!(a.len(), 3, "{what} has {} components", a.len());
    std::array::from_fn(|i| {
        a[i].as_f64()
            .unwrap_or_else(|| panic!("{what}[{i}] not a number"))
    })
}

/// Scene runner, the example form.
///
/// Goal: the scene form of issue 2 (`tests/data/scenes/cantilever.toml`:
/// only the mesh path differs) runs, exits 0, and writes `result.json`
/// with the keys the issue lists: `dofs`, `mean_displacement.tip`,
/// `reaction.clamp`, `timings_s.{assembly, analysis, factorisation,
/// solve}`; the reaction balances the load; the tip deflection is the
/// cantilever's.
/// Mesh: `meshes/cantilever_tet10_h1.msh` (L = 400 µm, 40 µm square
/// section). BCs: "clamp" fixed in x, y, z. Load: (0, −1 mN, 0) on "tip".
/// Parameters: E = 169 GPa, ν = 0.22.
/// Tolerances:
/// - reaction + load = 0 to 1e-9 of |F|: the solve's residual is refined
///   below 1e-12 ‖f‖ and the reaction sums ≤ √n_free ≈ 140 such components
///   (≤ 1.4e-10 |F|); measured 2.4e-11 in `tests/verification.rs`;
/// - tip deflection within 1% of the Timoshenko & Goodier (1970, §21)
///   value P L³/(3EI) + 1.5 P L/(G A) = 5.971e-7 m: the 3D clamp lies
///   between T&G's two clamp conditions (0.9% apart), and this mesh's
///   discretisation error is 0.04% (see `tests/verification.rs`); this is a
///   check that the binary wires units, signs and groups correctly;
/// - the tip's mean x and z displacements are zero by symmetry up to the
///   mesh's asymmetry: below 1% of |u_y| (x: the axial shortening of a
///   bent beam is second order; z: the unstructured mesh is not exactly
///   symmetric).
#[test]
fn example_scene_writes_result_json() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run_scene("cantilever.toml", &out, &[]);
    assert!(o.status.success(), "latchfem run failed: {}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("wrote"), "{stdout}");
    let r = read_json(&out.join("result.json"));
    let dofs = r["dofs"].as_u64().expect("dofs is an integer");
    assert_eq!(dofs, 19389, "DOFs of cantilever_tet10_h1 (3 × 6463 nodes)");
    let u = vec3(&r["mean_displacement"]["tip"], "mean_displacement.tip");
    let reaction = vec3(&r["reaction"]["clamp"], "reaction.clamp");
    for k in ["assembly", "analysis", "factorisation", "solve"] {
        let t = r["timings_s"][k]
            .as_f64()
            .unwrap_or_else(|| panic!("timings_s.{k} missing: {r}"));
        assert!(t >= 0.0 && t.is_finite(), "timings_s.{k} = {t}");
    }
    let f = [0.0, -1e-3, 0.0];
    let fnorm = 1e-3;
    let bal = ((reaction[0] + f[0]).powi(2)
        + (reaction[1] + f[1]).powi(2)
        + (reaction[2] + f[2]).powi(2))
    .sqrt();
    assert!(
        bal <= 1e-9 * fnorm,
        "reaction {reaction:?} does not balance the load {f:?}: |R + F| = {bal:e} N"
    );
    let (e, nu, p, l, h): (f64, f64, f64, f64, f64) = (169e9, 0.22, 1e-3, 400e-6, 40e-6);
    let i = h.powi(4) / 12.0;
    let g = e / (2.0 * (1.0 + nu));
    let d_ref = p * l.powi(3) / (3.0 * e * i) + 1.5 * p * l / (g * h * h);
    assert!(
        (-u[1] - d_ref).abs() <= 0.01 * d_ref,
        "tip deflection {:e} m vs Timoshenko {d_ref:e} m",
        -u[1]
    );
    assert!(
        u[0].abs() <= 0.01 * u[1].abs() && u[2].abs() <= 0.01 * u[1].abs(),
        "{u:?}"
    );
}

/// Scene runner, pressure load and per-component symmetry conditions.
///
/// Goal: a scene with a `pressure` load and one-component fixes
/// (`thick_cylinder_pressure.toml`) runs and reproduces Lamé's thick
/// cylinder in plane strain; the reactions of the fixed groups balance
/// the pressure.
/// Mesh: `meshes/thick_cylinder_tet10_h1.msh` (quarter annulus a = 20 µm,
/// b = 40 µm, t = 10 µm). BCs: u_x = 0 on "sym_x", u_y = 0 on "sym_y",
/// u_z = 0 on "end_z0" and "end_z1". Load: p = 10 MPa on "inner".
/// Parameters: E = 169 GPa, ν = 0.22.
/// References (Timoshenko & Goodier 1970, §28, plane strain):
/// - u_r(r) = a²p/(E(b²−a²)) [(1+ν)(1−2ν) r + (1+ν) b²/r]; the area mean of
///   u over the quarter surface r = R is (2/π) u_r(R) in x and y, 0 in z;
/// - the x reaction on "sym_x" is −p a t: the pressure's x resultant is
///   p a t exactly also on the discrete surface (see `tests/unit.rs`,
///   `load_resultants`), and only "sym_x" fixes u_x; likewise y on "sym_y";
/// - the z reactions on the end faces are ∓ σ_zz · π(b²−a²)/4 with
///   σ_zz = 2ν p a²/(b²−a²), i.e. ∓ ν p a² π/2, and sum to zero.
/// Tolerances:
/// - means: 3.3e-3 relative. On TRI6 faces the area mean is a weighted mean
///   of nodal errors with weights ≥ 0 (∫ N = 0 for corners, A/3 for
///   mid-edge nodes), so it is bounded by the largest nodal error, measured
///   2.04e-3 u_r(a) on this mesh in `tests/verification.rs`, i.e. π/2 ×
///   2.1e-3 relative to (2/π) u_r(a) (measured −1.6e-4 and −1.4e-4);
/// - x/y reactions and the sum of z reactions: 1e-9 of p a t (residual and
///   round-off, as in the cantilever scene);
/// - z reactions: 1e-3 relative (measured 7e-6; the consistent reaction is
///   far more accurate than nodal stresses, whose σ_zz error on this mesh
///   is ~9% at worst).
#[test]
fn pressure_scene_matches_lame() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run_scene("thick_cylinder_pressure.toml", &out, &[]);
    assert!(o.status.success(), "latchfem run failed: {}", stderr(&o));
    let r = read_json(&out.join("result.json"));
    let (a, b, t, p, e, nu): (f64, f64, f64, f64, f64, f64) =
        (20e-6, 40e-6, 10e-6, 10e6, 169e9, 0.22);
    let ur = |rr: f64| {
        a * a * p / (e * (b * b - a * a))
            * ((1.0 + nu) * (1.0 - 2.0 * nu) * rr + (1.0 + nu) * b * b / rr)
    };
    for (g, rr) in [("inner", a), ("outer", b)] {
        let u = vec3(&r["mean_displacement"][g], g);
        let m = 2.0 / std::f64::consts::PI * ur(rr);
        for (d, ud) in u.iter().take(2).enumerate() {
            assert!(
                (ud - m).abs() <= 3.3e-3 * m,
                "{g}: mean u_{d} = {ud:e}, Lamé {m:e}"
            );
        }
        assert!(u[2].abs() <= 3.3e-3 * m, "{g}: mean u_z = {:e}", u[2]);
    }
    let pat = p * a * t;
    let rx = vec3(&r["reaction"]["sym_x"], "reaction.sym_x");
    let ry = vec3(&r["reaction"]["sym_y"], "reaction.sym_y");
    assert!(
        (rx[0] + pat).abs() <= 1e-9 * pat,
        "sym_x R_x = {:e}, expected {:e}",
        rx[0],
        -pat
    );
    assert!(
        (ry[1] + pat).abs() <= 1e-9 * pat,
        "sym_y R_y = {:e}, expected {:e}",
        ry[1],
        -pat
    );
    let rz0 = vec3(&r["reaction"]["end_z0"], "reaction.end_z0")[2];
    let rz1 = vec3(&r["reaction"]["end_z1"], "reaction.end_z1")[2];
    let rz = nu * p * a * a * std::f64::consts::PI / 2.0;
    assert!(
        (rz0 + rz1).abs() <= 1e-9 * pat,
        "z reactions {rz0:e} + {rz1:e} ≠ 0"
    );
    assert!(
        (rz1 - rz).abs() <= 1e-3 * rz,
        "end_z1 R_z = {rz1:e}, plane strain {rz:e}"
    );
    assert!(
        (rz0 + rz).abs() <= 1e-3 * rz,
        "end_z0 R_z = {rz0:e}, plane strain {:e}",
        -rz
    );
}

/// Scene runner, reactions of groups that share nodes.
///
/// Goal: the reaction reported for a fixed group is the force of that
/// group's constraints, so the components the group does not fix are zero:
/// "end_z0" and "end_z1" fix only u_z, "sym_x" only u_x, "sym_y" only u_y.
/// Scene and mesh: as [`pressure_scene_matches_lame`].
/// Before the fix, `src/scene.rs` summed the whole reaction vector over a
/// group's nodes, so the edges an end face shares with a symmetry plane
/// added the plane's x/y reactions to the end face (measured −1.34e-4 N in
/// x on "end_z0", 7% of p a t).
#[test]
fn reactions_count_only_the_components_a_group_fixes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run_scene("thick_cylinder_pressure.toml", &out, &[]);
    assert!(o.status.success(), "latchfem run failed: {}", stderr(&o));
    let r = read_json(&out.join("result.json"));
    let pat = 10e6 * 20e-6 * 10e-6;
    for (g, fixed) in [
        ("sym_x", [true, false, false]),
        ("sym_y", [false, true, false]),
        ("end_z0", [false, false, true]),
        ("end_z1", [false, false, true]),
    ] {
        let v = vec3(&r["reaction"][g], g);
        for d in 0..3 {
            if !fixed[d] {
                assert!(
                    v[d].abs() <= 1e-9 * pat,
                    "reaction.{g}[{d}] = {:e} N, but {g} does not fix component {d}",
                    v[d]
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------
// A minimal XML well-formedness checker (no XML crate is a dependency): the
// prolog, comments, elements with quoted, unique attributes, properly nested
// end tags, text without '<', and a single root. It returns each element
// with its attributes and its direct text.
// ---------------------------------------------------------------------------

#[derive(Debug)]
struct XmlElement {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
    parent: Option<usize>,
}

impl XmlElement {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ':')
}

fn parse_xml(s: &str) -> Result<Vec<XmlElement>, String> {
    let mut els: Vec<XmlElement> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut roots = 0;
    let mut rest = s;
    if let Some(r) = rest.strip_prefix("<?xml") {
        let end = r.find("?>").ok_or("unterminated XML declaration")?;
        rest = &r[end + 2..];
    }
    loop {
        let lt = rest.find('<');
        let text = &rest[..lt.unwrap_or(rest.len())];
        if text.contains('>') {
            return Err(format!(
                "stray '>' in text near {:?}",
                &text[..text.len().min(40)]
            ));
        }
        match stack.last() {
            Some(&top) => els[top].text.push_str(text),
            None if !text.trim().is_empty() => {
                return Err(format!(
                    "text outside the root: {:?}",
                    &text[..text.len().min(40)]
                ))
            }
            None => {}
        }
        let Some(lt) = lt else { break };
        rest = &rest[lt + 1..];
        if let Some(r) = rest.strip_prefix("!--") {
            let end = r.find("-->").ok_or("unterminated comment")?;
            rest = &r[end + 3..];
            continue;
        }
        if let Some(r) = rest.strip_prefix('/') {
            let end = r.find('>').ok_or("unterminated end tag")?;
            let name = r[..end].trim();
            let top = stack
                .pop()
                .ok_or(format!("end tag </{name}> without a start"))?;
            if els[top].name != name {
                return Err(format!("</{name}> closes <{}>", els[top].name));
            }
            rest = &r[end + 1..];
            continue;
        }
        let name_len = rest.find(|c: char| !is_name_char(c)).unwrap_or(rest.len());
        if name_len == 0 {
            return Err(format!("bad tag near {:?}", &rest[..rest.len().min(40)]));
        }
        let name = rest[..name_len].to_string();
        rest = &rest[name_len..];
        let mut attrs = Vec::new();
        let self_closing;
        loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix("/>") {
                rest = r;
                self_closing = true;
                break;
            }
            if let Some(r) = rest.strip_prefix('>') {
                rest = r;
                self_closing = false;
                break;
            }
            let klen = rest.find(|c: char| !is_name_char(c)).unwrap_or(rest.len());
            if klen == 0 {
                return Err(format!(
                    "bad attribute in <{name}> near {:?}",
                    &rest[..rest.len().min(40)]
                ));
            }
            let key = rest[..klen].to_string();
            let r = rest[klen..].trim_start();
            let r = r
                .strip_prefix('=')
                .ok_or(format!("attribute {key} of <{name}> has no '='"))?;
            let r = r.trim_start();
            let q = r.chars().next().ok_or("unterminated tag")?;
            if q != '"' && q != '\'' {
                return Err(format!("attribute {key} of <{name}> is not quoted"));
            }
            let end = r[1..]
                .find(q)
                .ok_or(format!("unterminated value of {key}"))?;
            let value = r[1..1 + end].to_string();
            if value.contains('<') {
                return Err(format!("'<' in the value of {key}"));
            }
            if attrs.iter().any(|(k, _)| *k == key) {
                return Err(format!("duplicate attribute {key} in <{name}>"));
            }
            attrs.push((key, value));
            rest = &r[end + 2..];
        }
        if stack.is_empty() {
            roots += 1;
        }
        els.push(XmlElement {
            name,
            attrs,
            text: String::new(),
            parent: stack.last().copied(),
        });
        if !self_closing {
            stack.push(els.len() - 1);
        }
    }
    if let Some(&top) = stack.last() {
        return Err(format!("<{}> is never closed", els[top].name));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(els)
}

/// Goal: the XML checker itself rejects malformed documents (so that the
/// VTU test below is not vacuous).
#[test]
fn xml_checker_rejects_malformed_documents() {
    assert!(parse_xml("<?xml version=\"1.0\"?>\n<a x=\"1\"><b/>t</a>\n").is_ok());
    for bad in [
        "<a><b></a></b>",
        "<a>",
        "<a x=1></a>",
        "<a x=\"1\" x=\"2\"></a>",
        "<a></a><b></b>",
        "</a>",
        "<a>1 > 2</a>",
        "text<a></a>",
    ] {
        assert!(parse_xml(bad).is_err(), "accepted {bad:?}");
    }
}

/// Scene runner, `--vtu`.
///
/// Goal: `--vtu` writes `DIR/result.vtu`, a well-formed VTK XML
/// UnstructuredGrid whose Piece declares as many points as the mesh has
/// nodes (DOFs / 3 from result.json) and as many cells as it has, whose
/// Points array holds 3 numbers per point, whose cell arrays have the right
/// lengths and VTK types (TET4: 10, 4 nodes; TET10: 24, 10 nodes), and
/// whose point data hold displacement (3), stress (6) and von Mises stress
/// (1) per point, all finite. For TET10 the node order must be VTK's
/// (mid-edge nodes 4..9 on edges (0,1), (1,2), (2,0), (0,3), (1,3), (2,3);
/// VTK file-format documentation, VTK_QUADRATIC_TETRA): the cantilever is
/// straight-sided, so each mid-edge point must be its edge's midpoint
/// (to 1e-6 of the edge: the ASCII writer's `{:e}` keeps all digits, so
/// this is loose; a node swap moves a point by ~half an edge).
/// Meshes: `meshes/cantilever_tet4_h1.msh` (`cantilever_tet4_vtu.toml`) and
/// `meshes/cantilever_tet10_h1.msh` (the example scene `cantilever.toml`).
#[test]
fn vtu_output_is_well_formed_with_the_right_point_count() {
    for (scene_name, vtk_type, k) in [
        ("cantilever_tet4_vtu.toml", 10.0, 4),
        ("cantilever.toml", 24.0, 10),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let o = run_scene(scene_name, &out, &["--vtu"]);
        assert!(
            o.status.success(),
            "latchfem run --vtu failed: {}",
            stderr(&o)
        );
        let r = read_json(&out.join("result.json"));
        let n_points = (r["dofs"].as_u64().unwrap() / 3) as usize;
        let n_cells = r["cells"].as_u64().expect("cells in result.json") as usize;
        let text = std::fs::read_to_string(out.join("result.vtu")).expect("result.vtu written");
        let els = parse_xml(&text)
            .unwrap_or_else(|e| panic!("{scene_name}: result.vtu is not well-formed XML: {e}"));
        assert_eq!(els[0].name, "VTKFile");
        assert_eq!(els[0].attr("type"), Some("UnstructuredGrid"));
        let piece = els.iter().find(|e| e.name == "Piece").expect("a Piece");
        assert_eq!(
            piece.attr("NumberOfPoints"),
            Some(n_points.to_string().as_str())
        );
        assert_eq!(
            piece.attr("NumberOfCells"),
            Some(n_cells.to_string().as_str())
        );
        let numbers = |e: &XmlElement| -> Vec<f64> {
            e.text
                .split_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .unwrap_or_else(|_| panic!("not a number: {t}"))
                })
                .collect()
        };
        let parent_name = |e: &XmlElement| e.parent.map(|p| els[p].name.as_str());
        let arrays: Vec<&XmlElement> = els.iter().filter(|e| e.name == "DataArray").collect();
        let points = arrays
            .iter()
            .find(|e| parent_name(e) == Some("Points"))
            .expect("Points/DataArray");
        let xyz = numbers(points);
        assert_eq!(xyz.len(), 3 * n_points);
        let by_name = |n: &str| {
            arrays
                .iter()
                .find(|e| e.attr("Name") == Some(n))
                .unwrap_or_else(|| panic!("no DataArray {n}"))
        };
        let conn = numbers(by_name("connectivity"));
        assert_eq!(conn.len(), k * n_cells);
        assert!(conn.iter().all(|&i| i >= 0.0 && (i as usize) < n_points));
        let offsets = numbers(by_name("offsets"));
        assert_eq!(offsets.len(), n_cells);
        assert!(offsets
            .iter()
            .enumerate()
            .all(|(c, &o)| o as usize == k * (c + 1)));
        let types = numbers(by_name("types"));
        assert!(types.len() == n_cells && types.iter().all(|&t| t == vtk_type));
        if k == 10 {
            const VTK_EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]];
            let pt = |i: f64| -> [f64; 3] {
                let i = i as usize;
                [xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]]
            };
            for c in conn.chunks(10) {
                for (m, [a, b]) in VTK_EDGES.iter().enumerate() {
                    let (pa, pb, pm) = (pt(c[*a]), pt(c[*b]), pt(c[4 + m]));
                    let len = (0..3).map(|d| (pa[d] - pb[d]).powi(2)).sum::<f64>().sqrt();
                    let off = (0..3)
                        .map(|d| (pm[d] - 0.5 * (pa[d] + pb[d])).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(
                        off <= 1e-6 * len,
                        "cell {c:?}: point {} is not the midpoint of edge ({a},{b})",
                        4 + m
                    );
                }
            }
        }
        let point_data: Vec<&&XmlElement> = arrays
            .iter()
            .filter(|e| parent_name(e) == Some("PointData"))
            .collect();
        assert_eq!(point_data.len(), 3, "displacement, stress, von Mises");
        let mut components: Vec<usize> = Vec::new();
        for a in point_data {
            let c: usize = a.attr("NumberOfComponents").unwrap_or("1").parse().unwrap();
            let v = numbers(a);
            assert_eq!(v.len(), c * n_points, "{:?}", a.attr("Name"));
            assert!(v.iter().all(|x| x.is_finite()));
            components.push(c);
        }
        components.sort_unstable();
        assert_eq!(components, vec![1, 3, 6]);
    }
}

// ---------------------------------------------------------------------------
// Bad scenes: non-zero exit and a message naming the key
// ---------------------------------------------------------------------------

/// Runs a bad scene; asserts failure, no result.json, and that stderr
/// contains every one of `needles`.
fn assert_fails(name: &str, needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run_scene(name, &out, &[]);
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "{name}: expected a non-zero exit; stderr: {err}"
    );
    assert!(
        !out.join("result.json").exists(),
        "{name}: a failed run wrote result.json"
    );
    for n in needles {
        assert!(
            err.contains(n),
            "{name}: stderr does not contain {n:?}:\n{err}"
        );
    }
    // The message names the scene file.
    assert!(
        err.contains(name),
        "{name}: stderr does not name the scene file:\n{err}"
    );
}

/// Goal: an unknown key is rejected, naming the key (and the section's
/// allowed keys). Scene: `bad_unknown_key.toml` ("density" in [material]).
#[test]
fn unknown_key_is_rejected() {
    assert_fails("bad_unknown_key.toml", &["density", "`E`", "`nu`"]);
}

/// Goal: a group missing from the mesh is rejected, naming the key, the
/// group and the surfaces that exist. Scene: `bad_missing_group.toml`
/// (fix group "clamped"; the mesh has "clamp", "tip", "sides").
#[test]
fn missing_group_is_rejected() {
    assert_fails(
        "bad_missing_group.toml",
        &["fix[0].group", "\"clamped\"", "clamp", "tip"],
    );
}

/// Goal: a missing mesh file is rejected, naming the key `mesh`, the file
/// as written and the path it resolved to (relative to the scene file).
/// Scene: `bad_missing_mesh.toml`.
#[test]
fn missing_mesh_file_is_rejected() {
    let resolved = scene("no_such_mesh.msh").display().to_string();
    assert_fails(
        "bad_missing_mesh.toml",
        &["mesh", "no_such_mesh.msh", "not found", &resolved],
    );
}

/// Goal: E <= 0 is rejected, naming `material.E` and the valid range.
/// Scenes: `bad_e_zero.toml` (E = 0), `bad_e_negative.toml` (E = −169e9).
#[test]
fn non_positive_young_modulus_is_rejected() {
    assert_fails("bad_e_zero.toml", &["material.E", "= 0", "> 0"]);
    assert_fails(
        "bad_e_negative.toml",
        &["material.E", "-169000000000", "> 0"],
    );
}

/// Goal: ν = 0.5 is rejected, naming `material.nu` and the open interval.
/// Scene: `bad_nu_half.toml`.
#[test]
fn incompressible_poisson_ratio_is_rejected() {
    assert_fails("bad_nu_half.toml", &["material.nu", "0.5", "(-1, 0.5)"]);
}

/// Goal: a component other than "x", "y", "z" is rejected, naming the key
/// and the bad value. Scene: `bad_component.toml` (components ["x", "w"]).
#[test]
fn bad_component_name_is_rejected() {
    assert_fails("bad_component.toml", &["fix[0].components", "\"w\""]);
}

/// Goal: a scene whose body can move freely fails with the under-constrained
/// error naming the free modes, before any factorisation.
/// Scenes: `bad_free_body.toml` (no [[fix]]: all six modes) and
/// `bad_rotation_free.toml` (only x fixed on "clamp": translations along y
/// and z and the rotation about the beam axis x remain, each named once).
#[test]
fn free_body_scene_is_rejected() {
    assert_fails(
        "bad_free_body.toml",
        &[
            "under-constrained",
            "body 'beam'",
            "translation along x",
            "translation along y",
            "translation along z",
            "rotation about x",
            "rotation about y",
            "rotation about z",
        ],
    );
    assert_fails(
        "bad_rotation_free.toml",
        &[
            "under-constrained",
            "(translation along y, translation along z, rotation about x)",
        ],
    );
    let tmp = tempfile::tempdir().unwrap();
    let o = run_scene("bad_rotation_free.toml", &tmp.path().join("out"), &[]);
    let err = stderr(&o);
    for m in [
        "translation along x",
        "rotation about y",
        "rotation about z",
    ] {
        assert!(
            !err.contains(m),
            "names a mode the clamp removes ({m}):\n{err}"
        );
    }
}

/// Goal: a contact condensation other than the two methods is rejected,
/// naming the key, the bad value and the choices. Scene:
/// `bad_condensation.toml` (condensation = "schur").
#[test]
fn unknown_condensation_is_rejected() {
    assert_fails(
        "bad_condensation.toml",
        &[
            "contact[0].condensation",
            "\"schur\"",
            "\"forward-solve\" or \"trailing-block\"",
        ],
    );
}

/// Goal: a wrong value of the huge-page setting (`LATCHFEM_HUGE_PAGES`)
/// stops the run before any work, naming the variable, the value and the
/// words it takes; `never` runs the scene to the same answer as the
/// default (the advice changes how memory is backed, never a value).
#[test]
fn huge_page_setting_is_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |value: &str, dir: &str| {
        let out = tmp.path().join(dir);
        let o = run_scene_with(
            "cantilever.toml",
            &out,
            &[],
            &[("LATCHFEM_HUGE_PAGES", value)],
        );
        (o, out)
    };
    let (o, out) = run("sometimes", "bad");
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "expected a non-zero exit; stderr: {err}"
    );
    assert!(
        !out.join("result.json").exists(),
        "a failed run wrote result.json"
    );
    for n in [
        "LATCHFEM_HUGE_PAGES",
        "\"sometimes\"",
        "auto, advise or never",
    ] {
        assert!(err.contains(n), "stderr does not contain {n:?}:\n{err}");
    }
    let mut answers = Vec::new();
    for v in ["never", "advise"] {
        let (o, out) = run(v, v);
        assert!(o.status.success(), "{v}: {}", stderr(&o));
        let r = read_json(&out.join("result.json"));
        answers.push(vec3(
            &r["mean_displacement"]["tip"],
            "mean_displacement.tip",
        ));
    }
    // Bit for bit: the same arithmetic on the same values.
    assert_eq!(
        answers[0], answers[1],
        "tip displacement, never against advise"
    );
}
