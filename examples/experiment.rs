//! The experiment loop of `docs/experiment.md` on rendered frames:
//!
//! 1. the tracking-error study (RMS error of the tracked relative motion
//!    against the noise level and the stripe width), printed as a Markdown
//!    table and written to `OUT/tracking_error.{md,json}`, and the
//!    systematic floor on noise-free frames (`OUT/systematic_error.md`:
//!    background divided out or subtracted, with and without vignetting);
//! 2. the frames of a known model run (design 1, 30 g for 3 ms, the pulse
//!    starting at 0.5 ms video time) written to `OUT/frames/` as 16-bit
//!    PNGs, for `latchfem track` and `latchfem latch compare`.
//!
//! Run: `cargo run --release --example experiment -- [OUT]` (default
//! `out/experiment`).

use latchfem::experiment::study::{
    render_scenario, standard_cases, study_markdown, systematic_cases, systematic_markdown,
    tracking_error, ModelScenario,
};
use latchfem::experiment::synth::{ImageFormat, SynthScene};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/experiment".into()),
    );
    std::fs::create_dir_all(&out)?;
    let rows = standard_cases()
        .into_iter()
        .map(|c| tracking_error(c, 48))
        .collect::<Result<Vec<_>, _>>()?;
    let md = study_markdown(&rows);
    println!("Tracking error on the standard motion (48 frames, default synthetic scene):\n\n{md}");
    std::fs::write(out.join("tracking_error.md"), &md)?;
    std::fs::write(
        out.join("tracking_error.json"),
        serde_json::to_string_pretty(&rows)?,
    )?;
    let sys = systematic_cases()
        .into_iter()
        .map(|c| tracking_error(c, 48))
        .collect::<Result<Vec<_>, _>>()?;
    let md = systematic_markdown(&sys);
    println!("Systematic error on noise-free frames (16-bit quantisation only):\n\n{md}");
    std::fs::write(out.join("systematic_error.md"), &md)?;

    let sc = ModelScenario::default();
    let (sim, motion) = render_scenario(&sc)?;
    let dir = out.join("frames");
    let paths = SynthScene::default().write_sequence(
        &dir,
        &motion.mass_px,
        &motion.chip_px,
        ImageFormat::Png,
    )?;
    let s = &sim.summary;
    let ms = |v: Option<f64>| v.map_or("-".into(), |t| format!("{:.4} ms", t * 1e3));
    println!(
        "Model run (design {}, {} g, {} ms half-sine): first contact {}, past the latch {} after the pulse start; pulse starts at {} ms video time",
        sc.design,
        sc.amplitude_g,
        sc.duration_s * 1e3,
        ms(s.first_contact_s),
        ms(s.past_latch_s),
        sc.t0_s * 1e3
    );
    println!("wrote {} frames to {}", paths.len(), dir.display());
    Ok(())
}
