//! `latchfem bench`: arguments and dispatch.

use crate::bench::{self, BenchOptions};

/// Options of `latchfem bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Hexahedra per side of the TET10 box of the main benchmark (20 gives
    /// 206,763 DOFs).
    #[arg(long, default_value_t = 20)]
    pub n: usize,
    /// Hexahedra per side of the AMD-versus-METIS comparison (12 gives
    /// 46,875 DOFs; AMD fills several times more, so keep it small).
    #[arg(long, default_value_t = 12)]
    pub n_compare: usize,
    /// Skip the AMD comparison.
    #[arg(long)]
    pub no_compare: bool,
    /// Mesh of the Fig. 9 sweep (pair-quarter TET10, made with gmsh into
    /// `--mesh-dir` on first use): `plateau:HC_NM:G` (the plateau family of
    /// `latchfem verify` §1b), `tiered:HCI_NM:HC_NM:G` (its tiered meshes)
    /// or `graded:S` (its graded family). Default: the cheapest pair
    /// configuration certified to 0.1% that resolves every contact
    /// half-width (`FIG9_MESH`).
    #[arg(long, default_value = crate::study::FIG9_MESH, value_parser = crate::study::parse_fig9_mesh)]
    pub fig9_mesh: crate::study::MeshSpec,
    /// Skip the Fig. 9 sweep.
    #[arg(long)]
    pub no_fig9: bool,
    /// Tolerances at which the certified Fig. 9 path runs as `latchfem fig9
    /// --tolerance TOL` does (issue 16, target 2: 1% in 2 s, 0.1% in 20
    /// s), comma-separated, or "none".
    #[arg(long, default_value = "1e-2,1e-3")]
    pub fig9_certified: String,
    /// Mesh cache of the Fig. 9 sweep.
    #[arg(long, default_value = "out/verify/meshes")]
    pub mesh_dir: std::path::PathBuf,
    /// Interleaved pairs of runs (faer's numeric loop, the tree-parallel
    /// loop) comparing the factorisations on the box of side `--n`; 0
    /// skips the comparison.
    #[arg(long, default_value_t = 3)]
    pub factor_repeats: usize,
    /// Interleaved pairs of runs (one exact contact load of the default
    /// scene, the elasticity solve of its mesh with both bodies held); 0
    /// skips the comparison.
    #[arg(long, default_value_t = 2)]
    pub contact_pairs: usize,
    /// Interleaved pairs of load sweeps on one factorisation of the
    /// default scene (one by one, batched); 0 skips the comparison.
    #[arg(long, default_value_t = 2)]
    pub sweep_pairs: usize,
    /// Pair-quarter meshes (the `--fig9-mesh` syntax, comma-separated) on
    /// which a single-precision factor with double-precision refinement
    /// and preconditioned CG is measured against the f64 factor (their
    /// elasticity twins, both bodies held), after the box of side `--n`;
    /// "none" skips the measurement.
    #[arg(long, default_value = "none")]
    pub mixed: String,
}

impl TryFrom<&BenchArgs> for BenchOptions {
    type Error = anyhow::Error;

    /// The options, with `--fig9-certified` parsed; a bad tolerance (or a
    /// bad mesh in `--mixed`) is an error naming the flag, before any
    /// benchmark runs.
    fn try_from(a: &BenchArgs) -> anyhow::Result<Self> {
        let opts = BenchOptions {
            n: a.n,
            n_compare: a.n_compare,
            no_compare: a.no_compare,
            fig9_mesh: a.fig9_mesh,
            no_fig9: a.no_fig9,
            fig9_certified: crate::bench::certified::parse_tolerances(&a.fig9_certified)?,
            mesh_dir: a.mesh_dir.clone(),
            factor_repeats: a.factor_repeats,
            contact_pairs: a.contact_pairs,
            sweep_pairs: a.sweep_pairs,
            mixed: a.mixed.clone(),
        };
        opts.mixed_meshes()?;
        Ok(opts)
    }
}

/// Runs `latchfem bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    bench::run(&BenchOptions::try_from(args)?)
}
