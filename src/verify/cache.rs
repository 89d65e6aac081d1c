//! The `--reuse` cache: the records of `DIR/verify.json`, reused instead
//! of solving a configuration again when label, forces and enforcements
//! match, and the file itself, written at the end of every run.
//!
//! A record carries the commit that solved it and the solver fingerprint
//! of that binary ([`crate::sysinfo::SOLVER_FINGERPRINT`]: fem, the scene
//! code, the scenes and `halfcyl.geo`), so that a `--reuse` render can say
//! whether later solves used the same numerical code as the run, without
//! git. Files written before these fields were kept read them as absent.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::checks::Check;
use super::references::References;
use crate::law::{certify, certify::Certified, LawRequest};
use crate::study::{self, Config, Record};
use crate::sysinfo;
use fem::contact::Enforcement;

/// What the run that solved the stored records was.
#[derive(Clone, Debug)]
pub struct RunInfo {
    /// When it started ("YYYY-MM-DD HH:MM UTC").
    pub started: String,
    /// The commit of its solves (with `--reuse`: the one recorded by the
    /// run, or a sentence saying that none was).
    pub commit: String,
    /// The solver fingerprint of its solves; None when the stored run
    /// recorded none.
    pub fingerprint: Option<String>,
    /// The report is rendered from stored results (`--reuse`).
    pub reused: bool,
}

/// One length of §5 certified through the path of `latchfem law`, as
/// `verify.json` stores it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LengthLaw {
    /// Radius of both cylinders, m (0 in files written before it was
    /// stored: such a law answers no request and is certified again).
    #[serde(default)]
    pub radius_m: f64,
    /// The material ([`crate::law::MaterialChoice::label`]; empty in files
    /// written before it was stored).
    #[serde(default)]
    pub material: String,
    /// Full contact length, m.
    pub length_m: f64,
    /// Forces, N.
    pub forces_n: Vec<f64>,
    /// The relative bound asked for at every force.
    pub tolerance: f64,
    /// The finest size scale allowed.
    pub min_scale: f64,
    /// Commit of the binary that certified it.
    pub commit: Option<String>,
    /// Solver fingerprint of that binary.
    pub solver_fingerprint: Option<String>,
    /// Wall time of the certification, s (as measured when it ran).
    pub total_s: f64,
    /// The levels, bounds and why the refinement stopped.
    pub certified: Certified,
}

impl LengthLaw {
    /// The stored form of `certified`, the answer to `req`, solved by this
    /// build in `total_s` (s).
    fn new(req: &LawRequest, certified: Certified, total_s: f64) -> Self {
        LengthLaw {
            radius_m: req.radius_m,
            material: req.material.label(),
            length_m: req.length_m,
            forces_n: req.forces_n.clone(),
            tolerance: req.tolerance,
            min_scale: req.min_scale,
            commit: Some(sysinfo::COMMIT.to_string()),
            solver_fingerprint: Some(sysinfo::SOLVER_FINGERPRINT.to_string()),
            total_s,
            certified,
        }
    }

    /// Whether this stored law is the certification `req` asks for (same
    /// design, forces, tolerance and finest scale; exact comparisons: the
    /// plan's constants, not measured values) on the current mesh family:
    /// every stored level's mesh file is the one the family's size law
    /// names for that level (the name holds every halfcyl.geo parameter),
    /// so a change of `law::design` certifies the law again.
    fn answers(&self, req: &LawRequest) -> bool {
        let same_meshes = self.certified.levels.iter().all(|l| {
            certify::level_mesh(req, l.scale).is_ok_and(|m| {
                std::path::Path::new(&l.mesh)
                    .file_name()
                    .and_then(|n| n.to_str())
                    == Some(m.request().file_name().as_str())
            })
        });
        self.radius_m == req.radius_m
            && self.material == req.material.label()
            && self.length_m == req.length_m
            && self.forces_n == req.forces_n
            && self.tolerance == req.tolerance
            && self.min_scale == req.min_scale
            && same_meshes
    }
}

/// The records of an earlier run and where new solves find their meshes.
pub struct Cache {
    previous: Vec<Record>,
    previous_laws: Vec<LengthLaw>,
    mesh_dir: PathBuf,
    /// The run the records come from (this one without `--reuse`).
    pub run: RunInfo,
}

#[derive(Deserialize)]
struct Stored {
    records: Vec<Record>,
    #[serde(default)]
    started: Option<String>,
    #[serde(default)]
    commit: Option<String>,
    #[serde(default)]
    solver_fingerprint: Option<String>,
    #[serde(default)]
    length_laws: Vec<LengthLaw>,
}

impl Cache {
    /// A cache over `out/verify.json` when `reuse`, else an empty one.
    pub fn open(out: &Path, mesh_dir: &Path, reuse: bool) -> anyhow::Result<Self> {
        let mut run = RunInfo {
            started: sysinfo::utc_now(),
            commit: sysinfo::COMMIT.to_string(),
            fingerprint: Some(sysinfo::SOLVER_FINGERPRINT.to_string()),
            reused: reuse,
        };
        let mut previous = Vec::new();
        let mut previous_laws = Vec::new();
        if reuse {
            let p = out.join("verify.json");
            let text = std::fs::read_to_string(&p)
                .with_context(|| format!("--reuse: reading {}", p.display()))?;
            let prev = serde_json::from_str::<Stored>(&text)
                .with_context(|| format!("--reuse: parsing {}", p.display()))?;
            if let Some(s) = prev.started {
                run.started = s;
            }
            run.commit = prev
                .commit
                .unwrap_or_else(|| "not recorded in verify.json".to_string());
            run.fingerprint = prev.solver_fingerprint;
            previous = prev.records;
            previous_laws = prev.length_laws;
        }
        Ok(Cache {
            previous,
            previous_laws,
            mesh_dir: mesh_dir.to_path_buf(),
            run,
        })
    }

    /// Where new solves find and make their meshes.
    pub fn mesh_dir(&self) -> &Path {
        &self.mesh_dir
    }

    /// The stored certified law of `req` (same length, forces, tolerance
    /// and finest scale), or a new certification.
    pub fn law(&self, req: &LawRequest) -> anyhow::Result<LengthLaw> {
        self.certified(req, true)
    }

    /// The stored certified path of `latchfem fig9` (deflections only, no
    /// tangent loads) for `req`, or a new certification.
    pub fn fig9_path(&self, req: &LawRequest) -> anyhow::Result<LengthLaw> {
        self.certified(req, false)
    }

    fn certified(&self, req: &LawRequest, tangents: bool) -> anyhow::Result<LengthLaw> {
        eprintln!(
            "verify: {} a = {:.1} um, tolerance {:.0e}, min scale {} ...",
            if tangents { "law" } else { "fig9 path" },
            req.length_m * 1e6,
            req.tolerance,
            req.min_scale
        );
        let stored = self
            .previous_laws
            .iter()
            .find(|l| l.answers(req) && l.certified.tangent_n_per_m.is_empty() != tangents);
        let l = match stored {
            Some(l) => l.clone(),
            None => {
                let t = std::time::Instant::now();
                let progress = |m: &str| eprintln!("  law: {m}");
                let certified = if tangents {
                    certify::certify(req, &progress)
                } else {
                    certify::certify_deflections(req, &progress)
                }
                .with_context(|| format!("certifying a = {:e} m", req.length_m))?;
                LengthLaw::new(req, certified, t.elapsed().as_secs_f64())
            }
        };
        let f = l.certified.finest();
        eprintln!(
            "  {} levels, finest s = {:.2} ({} free DOFs), {:.1} s; worst bound {:?}; {:?}",
            l.certified.levels.len(),
            f.scale,
            f.free_dofs,
            l.total_s,
            l.certified.worst_relative(),
            l.certified.stop
        );
        Ok(l)
    }

    /// The stored record of `cfg` at these forces and enforcements, or a
    /// new solve.
    pub fn solve(
        &self,
        cfg: &Config,
        forces: &[f64],
        extra: &[(String, Enforcement)],
    ) -> anyhow::Result<Record> {
        eprintln!("verify: {} ...", cfg.label());
        let cached = self.previous.iter().find(|r| {
            r.label == cfg.label()
                && r.forces_n == forces
                && r.extra.iter().map(|x| x.name.as_str()).collect::<Vec<_>>()
                    == extra.iter().map(|x| x.0.as_str()).collect::<Vec<_>>()
        });
        let r = match cached {
            Some(r) => {
                let mut r = r.clone();
                if r.commit.is_none() {
                    // Stored before records kept their commit: the run's.
                    r.commit = Some(self.run.commit.clone());
                    r.solver_fingerprint = self.run.fingerprint.clone();
                }
                r
            }
            None => {
                let mut r = study::solve(cfg, &self.mesh_dir, forces, extra)?;
                r.commit = Some(sysinfo::COMMIT.to_string());
                r.solver_fingerprint = Some(sysinfo::SOLVER_FINGERPRINT.to_string());
                r
            }
        };
        eprintln!(
            "  {} free DOFs, {:.1} s (factorisation {:.1} s, contact {:.1} s), peak {} GB; deflection {:?} nm",
            r.free_dofs,
            r.total_s(),
            r.factorisation_s,
            r.contact_s,
            super::text::gb(r.peak_rss_bytes, 2),
            r.deflection_m.iter().map(|d| (d * 1e12).round() / 1e3).collect::<Vec<_>>()
        );
        Ok(r)
    }
}

/// Writes `out/verify.json`: the run, every record, the references and
/// the checks.
pub fn write_json(
    out: &Path,
    run: &RunInfo,
    records: &[Record],
    laws: &[LengthLaw],
    refs: &References,
    checks: &[Check],
) -> anyhow::Result<()> {
    #[derive(Serialize)]
    struct Out<'a> {
        started: &'a str,
        commit: &'a str,
        solver_fingerprint: Option<&'a str>,
        records: &'a [Record],
        length_laws: &'a [LengthLaw],
        references: Vec<&'a super::references::Reference>,
        length_references: Vec<&'a super::references::Reference>,
        checks: &'a [Check],
    }
    let json = Out {
        started: &run.started,
        commit: &run.commit,
        solver_fingerprint: run.fingerprint.as_deref(),
        records,
        length_laws: laws,
        references: refs.graded.values().collect(),
        length_references: refs.lengths.iter().map(|x| &x.1).collect(),
        checks,
    };
    let p = out.join("verify.json");
    std::fs::write(&p, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("writing {}", p.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Cache, LengthLaw};
    use crate::law::certify::{Certified, Stop};

    /// Goal: a stored certified length is reused only for the same design,
    /// forces, tolerance and finest scale; a change of any of them (here
    /// the material, the radius, the tolerance) asks for a new solve.
    #[test]
    fn stored_length_law_answers_only_its_own_request() {
        let plan = super::super::plan::Plan::new(true);
        let dir = std::path::Path::new("unused");
        let req = super::super::plan::length_request(&plan, 25e-6, dir);
        let empty = Certified {
            levels: vec![],
            bound_m: vec![],
            tangent_n_per_m: vec![],
            stop: Stop::Certified,
            levels_wall_s: None,
        };
        let stored = LengthLaw::new(&req, empty, 0.0);
        assert!(stored.answers(&req));
        let mut other = req.clone();
        other.material = crate::law::MaterialChoice::Isotropic {
            youngs_modulus_pa: 130e9,
            poisson_ratio: 0.28,
        };
        assert!(!stored.answers(&other));
        let mut other = req.clone();
        other.radius_m *= 2.0;
        assert!(!stored.answers(&other));
        let mut other = req.clone();
        other.tolerance /= 2.0;
        assert!(!stored.answers(&other));
        // A law stored before radius and material were: read, not reused.
        let mut v = serde_json::to_value(&stored).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("radius_m");
        o.remove("material");
        let old: LengthLaw = serde_json::from_value(v).unwrap();
        assert!(!old.answers(&req));
    }

    /// Goal: a stored law is reused only on the current mesh family: a
    /// level whose mesh file is not the one `law::design` names for its
    /// scale (here the s = 2 name of the family before 2026-12-23, 3
    /// layers instead of 1) asks for a new certification.
    #[test]
    fn stored_length_law_answers_only_on_its_mesh_family() {
        use crate::law::certify::{level_mesh, Level};
        let plan = super::super::plan::Plan::new(true);
        let dir = std::path::Path::new("unused");
        let req = super::super::plan::length_request(&plan, 25e-6, dir);
        let name = level_mesh(&req, 2.0).unwrap().request().file_name();
        let level = |mesh: String| Level {
            scale: 2.0,
            free_dofs: 1,
            factor_nnz: 1,
            factor_flops: None,
            h_inner_m: 1e-9,
            h_outer_m: 1e-9,
            edge_elements: vec![],
            deflection_m: vec![],
            contact: vec![],
            meshing_s: 0.0,
            solve_s: 0.0,
            phases_s: Default::default(),
            peak_rss_bytes: None,
            mesh,
        };
        let law = |mesh: String| {
            let c = Certified {
                levels: vec![level(mesh)],
                bound_m: vec![],
                tangent_n_per_m: vec![],
                stop: Stop::Certified,
                levels_wall_s: None,
            };
            LengthLaw::new(&req, c, 0.0)
        };
        assert!(law(format!("/somewhere/{name}")).answers(&req));
        let old = name.replace("_nz1000000e0_", "_nz3000000e0_");
        assert_ne!(old, name, "the s = 2 level of this design has 1 layer");
        assert!(!law(format!("/somewhere/{old}")).answers(&req));
    }
    use fem::contact::Enforcement;

    /// Goal: verify.json files written before records kept a solver
    /// fingerprint (and the run its own) still read, with the missing
    /// fields None; a null peak memory reads as not measured; a stored
    /// record without a commit is reused with the run's commit and (here
    /// unknown) fingerprint, without solving. Data: the first record of the
    /// committed docs/verification/verify.json with the newer keys removed.
    #[test]
    fn old_verify_json_reads_with_absent_fields() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/verification/verify.json");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut old = v["records"][0].clone();
        let o = old.as_object_mut().unwrap();
        o.remove("solver_fingerprint");
        o.remove("commit");
        let mut unmeasured = old.clone();
        unmeasured["peak_rss_bytes"] = serde_json::Value::Null;
        unmeasured["label"] = "not a configuration".into();
        let stored = serde_json::json!({
            "records": [old, unmeasured],
            "started": "2026-12-16 19:04 UTC",
            "commit": "abc1234",
        });
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("verify.json"), stored.to_string()).unwrap();
        let c = Cache::open(dir.path(), dir.path(), true).unwrap();
        assert_eq!(c.run.commit, "abc1234");
        assert_eq!(c.run.started, "2026-12-16 19:04 UTC");
        assert_eq!(c.run.fingerprint, None);
        assert!(c.previous[0].peak_rss_bytes.is_some());
        assert_eq!(c.previous[0].solver_fingerprint, None);
        assert_eq!(c.previous[1].peak_rss_bytes, None);
        let r = c.previous[0].clone();
        let extra: Vec<(String, Enforcement)> = r
            .extra
            .iter()
            .map(|x| (x.name.clone(), Enforcement::Penalty { factor: 1.0 }))
            .collect();
        let got = c.solve(&r.config, &r.forces_n, &extra).unwrap();
        assert_eq!(got.commit.as_deref(), Some("abc1234"));
        assert_eq!(got.solver_fingerprint, None);
        assert_eq!(got.deflection_m, r.deflection_m);
    }

    /// Goal: the committed docs/verification/verify.json reads back as
    /// `--reuse` reads it, including the uniform meshes' half-widths that
    /// no contact zone gave (written as null, read as NaN, not 0).
    #[test]
    fn committed_verify_json_reads_back_with_absent_half_widths() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/verification/verify.json");
        let dir = tempfile::tempdir().unwrap();
        std::fs::copy(path, dir.path().join("verify.json")).unwrap();
        let c = Cache::open(dir.path(), dir.path(), true).unwrap();
        assert!(!c.previous.is_empty());
        let absent: usize = c
            .previous
            .iter()
            .map(|r| r.half_width_m.iter().filter(|h| h.is_nan()).count())
            .sum();
        assert!(
            absent > 0,
            "the uniform meshes find no half-width at some forces"
        );
        assert!(c
            .previous
            .iter()
            .flat_map(|r| &r.half_width_m)
            .all(|h| h.is_nan() || *h > 0.0));
    }
}
