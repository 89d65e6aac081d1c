//! The certified Fig. 9 path as `latchfem fig9 --tolerance TOL` runs it
//! (issue 16, target 2): the paper's design family of `latchfem law`,
//! refined until every one of the 8 forces is bounded below the tolerance
//! by its own last three levels. The figure is the levels' wall time
//! (reading, assembly, analysis, factorisation, condensed system, loads)
//! with the meshes cached; gmsh's time is given as recorded when each mesh
//! was made.

/// Parses `--fig9-certified`: comma-separated tolerances in (0, 1), or
/// "none". A bad value is an error naming the flag and the value.
pub fn parse_tolerances(s: &str) -> anyhow::Result<Vec<f64>> {
    if s.trim() == "none" {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|t| {
            let v: f64 = t.trim().parse().map_err(|_| {
                anyhow::anyhow!("--fig9-certified: {:?} is not a number; expected relative tolerances in (0, 1), comma-separated, or \"none\"", t.trim())
            })?;
            if v > 0.0 && v < 1.0 {
                Ok(v)
            } else {
                anyhow::bail!("--fig9-certified: {v} is outside (0, 1); expected relative tolerances in (0, 1), comma-separated, or \"none\"")
            }
        })
        .collect()
}

/// Runs the certified path at `tolerance` with the mesh cache `mesh_dir`
/// and prints its levels.
pub fn run_and_print(tolerance: f64, mesh_dir: &std::path::Path) -> anyhow::Result<()> {
    let opts = crate::fig9::Fig9Options {
        scene: None,
        mesh: None,
        forces: None,
        enforcement: None,
        penalty_factor: None,
        tolerance,
        mesh_dir: mesh_dir.to_path_buf(),
        // `certified::run` writes nothing (`run_and_write` would write here).
        out: std::env::temp_dir(),
    };
    let s = crate::fig9::certified::run(&opts, &crate::fig9::DEFAULT_FORCES_N, tolerance)?;
    let levels = s.levels.as_deref().unwrap_or(&[]);
    // The levels' wall time (fig9 records it; the first three are solved
    // at once, so it is less than the sum of their times).
    let wall = *s
        .timings_s
        .get("levels")
        .ok_or_else(|| anyhow::anyhow!("the certified fig9 summary has no levels' time"))?;
    let meshing: f64 = levels.iter().map(|l| l.meshing_s).sum();
    let status = match s.certified_to_tolerance {
        Some(true) => "certified".to_string(),
        _ => format!(
            "NOT certified ({})",
            s.stop.as_ref().map_or("-".into(), |x| x.describe())
        ),
    };
    // Issue 16, target 2: the 1% sweep in 2 s, the 0.1% sweep in 20 s.
    let asked = if tolerance >= 1e-2 {
        "; issue 16 asks at most 2 s at 1%"
    } else if tolerance >= 1e-3 {
        "; issue 16 asks at most 20 s at 0.1%"
    } else {
        ""
    };
    println!(
        "Certified Fig. 9 path (`latchfem fig9 --tolerance {tolerance:e}`: 8 forces, each bounded by its last three levels): {status}, worst bound {}; levels {wall:.1} s (gmsh {meshing:.1} s when the meshes were made){asked}",
        s.worst_relative_bound
            .map_or("-".into(), |b| format!("{b:.2e}")),
    );
    for l in levels {
        let ph = |k: &str| l.phases_s.get(k).copied().unwrap_or(f64::NAN);
        let worst_edge = l.worst_edge_elements();
        println!(
            "  s = {:.2}: {} free DOFs, nnz(L) {:.1}M, {:.1} elements per half-width at worst: {:.2} s (assembly {:.2}, analysis {:.2}, factorisation {:.2} at {}, condensed {:.2}, loads {:.2})",
            l.scale,
            l.free_dofs,
            l.factor_nnz as f64 / 1e6,
            worst_edge,
            l.solve_s,
            ph("assembly"),
            ph("analysis"),
            ph("factorisation"),
            match (l.factor_flops, l.phases_s.get("factorisation")) {
                (Some(f), Some(t)) => format!("{:.1} GFLOP/s", f / t / 1e9),
                _ => "-".into(),
            },
            ph("condensed"),
            ph("sweep"),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// Bad tolerances name the flag and the value; "none" is empty.
    #[test]
    fn tolerances_parse_or_name_the_flag() {
        assert_eq!(
            super::parse_tolerances("1e-2, 1e-3").unwrap(),
            vec![1e-2, 1e-3]
        );
        assert!(super::parse_tolerances("none").unwrap().is_empty());
        for bad in ["0", "1.5", "x", "1e-2,"] {
            let e = super::parse_tolerances(bad).unwrap_err().to_string();
            assert!(e.contains("--fig9-certified"), "{bad}: {e}");
        }
    }
}
