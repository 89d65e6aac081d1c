//! `latchfem run SCENE.toml`: arguments and dispatch.

use std::path::PathBuf;

use anyhow::Context;

/// Arguments of `latchfem run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Also write DIR/result.vtu (displacement, stress, von Mises).
    #[arg(long)]
    pub vtu: bool,
}

/// Solves the scene, writes DIR/result.json (and result.vtu) and prints a
/// summary.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let (scene, out, vtu) = (&args.scene, &args.out, args.vtu);
    let ls = crate::scene::load(scene)?;
    let (res, u) =
        crate::scene::run(&ls).with_context(|| format!("solving {}", scene.display()))?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let json = out.join("result.json");
    std::fs::write(&json, serde_json::to_string_pretty(&res)?)
        .with_context(|| format!("writing {}", json.display()))?;
    println!(
        "{}: {} {} cells, {} DOFs ({} free)",
        scene.display(),
        res.cells,
        res.element,
        res.dofs,
        res.free_dofs
    );
    for (g, u) in &res.mean_displacement {
        println!(
            "  mean displacement of {g:>12}: [{:+.6e}, {:+.6e}, {:+.6e}] m",
            u[0], u[1], u[2]
        );
    }
    for (g, r) in &res.reaction {
        println!(
            "  reaction on         {g:>12}: [{:+.6e}, {:+.6e}, {:+.6e}] N",
            r[0], r[1], r[2]
        );
    }
    println!(
        "  residual {:.1e}; times: assembly {:.3} s, analysis {:.3} s, factorisation ({}) {:.3} s, solve {:.3} s",
        res.residual, res.timings_s["assembly"], res.timings_s["analysis"], res.factor_precision, res.timings_s["factorisation"], res.timings_s["solve"]
    );
    if let Some(c) = &res.contact {
        let opt = |v: Option<f64>, unit: &str| match v {
            Some(x) => format!("{x:.4e}{unit}"),
            None => "not computed".to_string(),
        };
        println!(
            "  contact ({}): {} iterations, {} of {} points active ({} candidates, {} trailing DOFs, {} full-solve columns), max penetration {:.3e} m, force balance {}, half-width {}, peak pressure {:.4e} Pa",
            c.enforcement,
            c.iterations,
            c.active_points,
            c.candidate_points,
            c.candidate_rows,
            c.trailing_dofs,
            c.full_solve_columns,
            c.max_penetration_m,
            opt(c.force_balance_rel, ""),
            opt(c.half_width_m, " m"),
            c.max_pressure_pa
        );
        for l in &c.log {
            eprintln!(
                "    iteration {:>3}: {:>5} active, +{} -{}, max penetration {:.2e} m, condensed residual {:.1e}{}",
                l.iteration,
                l.active,
                l.entering,
                l.leaving,
                l.max_penetration_m,
                l.condensed_residual,
                if l.added_rows > 0 {
                    format!(", {} rows added", l.added_rows)
                } else {
                    String::new()
                }
            );
        }
    }
    if vtu {
        let path = out.join("result.vtu");
        crate::scene::write_vtu(&ls, &u, &path)?;
        println!("  wrote {}", path.display());
    }
    println!("  wrote {}", json.display());
    Ok(())
}
