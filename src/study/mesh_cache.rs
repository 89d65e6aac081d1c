//! The mesh cache: a mesh of `meshes/halfcyl.geo` is made once with
//! `scripts/mesh.sh custom` (gmsh) and found again by its parameters, which
//! its file name encodes; a `.time` file next to it keeps the meshing time.
//! The meshes of the default `latchfem fig9` family are committed in
//! `meshes/law/` (see meshes/README.md) and found there first, so that the
//! main job needs no gmsh.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};

use super::config::Config;
use super::scenes::SceneKind;

/// A halfcyl.geo mesh: the scene, the element order and the `-setnumber`
/// parameters (NAME, VALUE as text).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRequest {
    /// The scene (which bodies, which part of them).
    pub scene: SceneKind,
    /// 1 (TET4) or 2 (TET10).
    pub order: u8,
    /// `-setnumber` pairs.
    pub params: Vec<(String, String)>,
}

impl MeshRequest {
    /// File name in the cache: the scene, the element and the parameters.
    pub fn file_name(&self) -> String {
        let p: Vec<String> = self.params.iter().map(|(k, v)| format!("{k}{v}")).collect();
        format!(
            "{}_tet{}_{}.msh",
            self.scene.name().replace('-', "_"),
            if self.order == 1 { 4 } else { 10 },
            p.join("_").replace(['+', '.'], "")
        )
    }
}

/// Makes (or finds in `dir`) the mesh of `cfg`. Returns the path and the
/// meshing wall time, s (as measured when the mesh was made).
pub fn ensure_mesh(cfg: &Config, dir: &Path) -> anyhow::Result<(PathBuf, f64)> {
    let req = MeshRequest {
        scene: cfg.scene,
        order: cfg.order,
        params: cfg.mesh_params(),
    };
    debug_assert_eq!(req.file_name(), cfg.mesh_file());
    ensure(&req, dir, &cfg.label())
}

/// Where the committed meshes of the default Fig. 9 family are, relative
/// to the data directory.
pub const COMMITTED_DIR: &str = "meshes/law";

/// The meshing time of a complete cached mesh at `path` (its `.time` file
/// is written last), None when absent or incomplete.
fn cached(path: &Path) -> Option<f64> {
    if !path.is_file() {
        return None;
    }
    std::fs::read_to_string(path.with_extension("time"))
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
}

/// The complete cached mesh of `req` in `meshes/law/` or `dir`, with its
/// meshing time (s) as measured when it was made; None when gmsh must
/// make it.
pub fn find(req: &MeshRequest, dir: &Path) -> anyhow::Result<Option<(PathBuf, f64)>> {
    let committed = super::scenes::data_dir()?
        .join(COMMITTED_DIR)
        .join(req.file_name());
    Ok([committed, dir.join(req.file_name())]
        .into_iter()
        .find_map(|p| cached(&p).map(|t| (p, t))))
}

/// Makes (or finds in `meshes/law/` or `dir`) the mesh of `req`; `label` names it in
/// errors. Returns the path and the meshing wall time, s.
pub fn ensure(req: &MeshRequest, dir: &Path, label: &str) -> anyhow::Result<(PathBuf, f64)> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    if let Some(found) = find(req, dir)? {
        return Ok(found);
    }
    let path = dir.join(req.file_name());
    let time_path = path.with_extension("time");
    let script = super::scenes::data_dir()?.join("scripts/mesh.sh");
    // Written to a temporary name and renamed when complete, so that a
    // killed run leaves no half-written mesh in the cache. The name is
    // unique per call, not only per process: two threads of one process
    // (tests run concurrently) meshing the same level must not write, or
    // rename away, each other's file.
    static CALL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALL.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("tmp{}-{call}.msh", std::process::id()));
    let mut cmd = std::process::Command::new("bash");
    cmd.arg(&script)
        .arg("custom")
        .arg(&tmp)
        .arg(req.scene.name())
        .arg(req.order.to_string());
    for (k, v) in &req.params {
        cmd.arg(k).arg(v);
    }
    let t = Instant::now();
    let out = cmd
        .output()
        .with_context(|| format!("running {}", script.display()))?;
    let dt = t.elapsed().as_secs_f64();
    if !out.status.success() {
        let _ = std::fs::remove_file(&tmp);
        if let Some(sig) = std::os::unix::process::ExitStatusExt::signal(&out.status) {
            bail!("meshing {label} was stopped: gmsh (scripts/mesh.sh custom) was killed by signal {sig}");
        }
        bail!(
            "meshing {label} failed (scripts/mesh.sh custom; gmsh must be installed, see scripts/setup.sh):\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::rename(&tmp, &path)
        .with_context(|| format!("moving {} to {}", tmp.display(), path.display()))?;
    std::fs::write(&time_path, format!("{dt}\n"))?;
    Ok((path, dt))
}
