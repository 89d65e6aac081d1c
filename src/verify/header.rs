//! The head of the report: how and when it was generated, on which
//! machine, with which code (the commit and solver fingerprint embedded at
//! build time; records solved by a later `--reuse` render are named with
//! theirs), and what the times, memory and deflections mean.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::cache::RunInfo;
use super::context::Context;
use super::text::gb;
use crate::study::{GRADED_HC_M, GRADED_SLOPE};
use crate::sysinfo;

/// Configurations solved later than the run, by one commit.
pub struct Later {
    /// The commit.
    pub commit: String,
    /// Their labels.
    pub labels: Vec<String>,
    /// Whether their solver fingerprint equals the run's (None when either
    /// is unknown).
    pub same_solver: Option<bool>,
}

/// The numbers of the head.
pub struct HeaderData {
    /// The stored run.
    pub run: RunInfo,
    /// Sum of the configurations' wall times, min.
    pub minutes: f64,
    /// CPU, threads, memory.
    pub machine: String,
    /// The solves of later commits.
    pub later: Vec<Later>,
    /// Whether the rendering binary's solver fingerprint equals the run's
    /// (None when the run recorded none).
    pub renderer_same_solver: Option<bool>,
    /// `gmsh --version`.
    pub gmsh: String,
    /// The configuration with the fewest DOFs: (label, DOFs, peak bytes).
    pub smallest: Option<(String, usize, Option<u64>)>,
}

/// Collects the head's facts.
pub fn analyse(ctx: &Context, run: &RunInfo) -> HeaderData {
    let all = &ctx.solved.records;
    // (commit, label, fingerprint) of every record and certified length.
    let mut solves: Vec<(&str, String, Option<&str>)> = all
        .iter()
        .map(|r| {
            (
                r.commit.as_deref().unwrap_or(run.commit.as_str()),
                r.label.clone(),
                r.solver_fingerprint.as_deref(),
            )
        })
        .collect();
    for l in &ctx.solved.lengths {
        solves.push((
            l.commit.as_deref().unwrap_or(run.commit.as_str()),
            format!("the length study's a = {:.0} µm law", l.length_m * 1e6),
            l.solver_fingerprint.as_deref(),
        ));
    }
    let mut by_commit: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, x) in solves.iter().enumerate() {
        by_commit.entry(x.0).or_default().push(i);
    }
    let same = |fp: Option<&str>| match (fp, run.fingerprint.as_deref()) {
        (Some(a), Some(b)) => Some(a == b),
        _ => None,
    };
    let later = by_commit
        .iter()
        .filter(|(c, _)| **c != run.commit.as_str())
        .map(|(c, idx)| {
            let fps: Vec<Option<&str>> = idx.iter().map(|&i| solves[i].2).collect();
            let one = fps
                .first()
                .copied()
                .flatten()
                .filter(|f| fps.iter().all(|x| *x == Some(f)));
            Later {
                commit: c.to_string(),
                labels: idx.iter().map(|&i| solves[i].1.clone()).collect(),
                same_solver: same(one),
            }
        })
        .collect();
    HeaderData {
        run: run.clone(),
        minutes: all.iter().map(|r| r.total_s()).sum::<f64>() / 60.0,
        machine: sysinfo::machine_description(),
        later,
        renderer_same_solver: same(Some(sysinfo::SOLVER_FINGERPRINT)),
        gmsh: sysinfo::tool_version("gmsh", &["--version"]),
        smallest: all
            .iter()
            .min_by_key(|r| r.free_dofs)
            .map(|r| (r.label.clone(), r.free_dofs, r.peak_rss_bytes)),
    }
}

fn solver_text(same: Option<bool>) -> &'static str {
    match same {
        Some(true) => "fem, the scene code, the scenes and halfcyl.geo are the same at both commits (equal solver fingerprints)",
        Some(false) => "fem, the scene code, the scenes or halfcyl.geo differ between the two commits (different solver fingerprints)",
        None => "whether fem, the scene code, the scenes and halfcyl.geo differ between the two commits is unknown (verify.json holds no solver fingerprint for one of them)",
    }
}

/// The Markdown of the head (title and the three opening paragraphs).
pub fn render(d: &HeaderData, ctx: &Context) -> anyhow::Result<String> {
    let mut md = String::new();
    let run = &d.run;
    writeln!(md, "# latchfem verification report\n")?;
    let later_text: String = d
        .later
        .iter()
        .map(|l| {
            format!(
                "; {} configuration{} solved later by a `--reuse` render at commit `{}` ({}; {})",
                l.labels.len(),
                if l.labels.len() == 1 { "" } else { "s" },
                l.commit,
                l.labels.join(", "),
                solver_text(l.same_solver)
            )
        })
        .collect();
    let rendered = if run.commit == sysinfo::COMMIT {
        String::new()
    } else {
        format!(
            ", report text rendered from the stored results (`--reuse`) at commit `{}`, whose solver fingerprint {}",
            sysinfo::COMMIT,
            match d.renderer_same_solver {
                Some(true) => "equals the run's",
                Some(false) => "differs from the run's (this code may solve the stored configurations differently)",
                None => "cannot be compared with the run's (none recorded)",
            }
        )
    };
    let gmsh = d
        .gmsh
        .lines()
        .last()
        .map(|v| format!("gmsh {v}"))
        .unwrap_or_default();
    writeln!(
        md,
        "Generated by `latchfem verify{}` (run started {}; {:.0} min of configuration wall time) on {}; solved with the code of commit `{}`{later_text}{rendered}; {gmsh}.\n",
        if ctx.plan.quick { " --quick" } else { "" },
        run.started,
        d.minutes,
        d.machine,
        run.commit,
    )?;
    let smallest = d.smallest.as_ref().map_or(String::new(), |(l, n, b)| {
        format!(
            ": the smallest, {l} ({n} free DOFs), reads {} GB",
            gb(*b, 2)
        )
    });
    let m = &ctx.material;
    writeln!(md, "The machine is shared with other work while this runs: absolute times can be inflated by other jobs, so compare configurations by their ratios. Memory is the peak resident set of the process while the configuration was built and solved (Linux VmHWM, reset before each one; it includes what the process holds from earlier configurations, so small configurations read high{smallest}). Every value below comes from this one run{}. Material E = {:.0} GPa, ν = {}, r = {:.0} µm; forces are total (physical) forces; the deflection is the area-mean normal displacement of body B's loaded face relative to body A's fixed face (exact contact enforcement unless stated).\n", if d.later.is_empty() { "" } else { " (and the later solves named above, on the same machine)" }, m.youngs_modulus_pa / 1e9, m.poisson_ratio, ctx.radius_m * 1e6)?;
    writeln!(md, "Meshes: `halfcyl.geo` through `scripts/mesh.sh custom`. The graded family scales every size of the committed level 3 (h_c = {:.0} nm at the contact line, growth g = {GRADED_SLOPE}, far size h_f = 5 µm, 18 layers over a/2 with 8:1 grading) by one factor s, so the levels are self-similar, which Richardson extrapolation assumes; the committed levels 1-5 of `scripts/mesh.sh level` vary h_c, g and n_z independently (levels 4 and 5 differ by 9% in DOFs, meshes/README.md), which makes them unsuitable for an observed order. h = N^(-1/3) with N the free DOFs.\n", GRADED_HC_M * 1e9)?;
    Ok(md)
}
