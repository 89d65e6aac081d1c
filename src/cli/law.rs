//! `latchfem law`: arguments and dispatch.

use std::path::PathBuf;

use crate::law::request::{parse_material, parse_orientation};
use crate::law::{LawRequest, MaterialChoice, Setup, StiffnessGate};

/// Arguments of `latchfem law`. Numeric flags take negative numbers as
/// values (`allow_hyphen_values`: a value after a numeric flag is always
/// its value), so that `--radius -4e-5` reaches the
/// typed check that names it instead of reading as an unknown flag.
#[derive(Debug, Clone, clap::Args)]
pub struct LawArgs {
    /// Radius of both quarter-round surfaces, m.
    #[arg(long, allow_hyphen_values = true)]
    pub radius: f64,
    /// Full axial contact length (device-layer thickness), m.
    #[arg(long, allow_hyphen_values = true)]
    pub length: f64,
    /// Total contact forces, N, comma-separated.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_delimiter = ',',
        required = true
    )]
    pub forces: Vec<f64>,
    /// Young's modulus of an isotropic material, Pa (default 169e9 with --nu 0.22).
    #[arg(long = "E", allow_hyphen_values = true, conflicts_with = "material")]
    pub e: Option<f64>,
    /// Poisson's ratio of an isotropic material.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "material")]
    pub nu: Option<f64>,
    /// A cubic crystal: `silicon` (c11 = 165.7, c12 = 63.9, c44 = 79.6 GPa;
    /// Hopcroft et al. 2010) or its constants `c11=V,c12=V,c44=V` in Pa.
    #[arg(long)]
    pub material: Option<String>,
    /// Crystal orientation of the mesh axes (x across the contact line, y the
    /// contact normal, z the cylinder axis): `110` (a (100) wafer, motion along
    /// ⟨110⟩: the paper's device), `100`, or `x=[1,-1,0],y=[1,1,0]`.
    #[arg(long, default_value = "110", requires = "material")]
    pub orientation: String,
    /// Relative error bound to certify at every force.
    #[arg(long, allow_hyphen_values = true, default_value_t = 1e-3)]
    pub tolerance: f64,
    /// `two-body` (both half-cylinders: the Fig. 9 deflection) or `symmetric`
    /// (one body on the pair's symmetry plane, twice its approach).
    #[arg(long, default_value = "two-body")]
    pub setup: String,
    /// A linear contact stiffness to gate, N/m (exit status 2 when it is
    /// off the certified secant by more than --k-c-tolerance; 1 is an
    /// error).
    #[arg(long = "k-c", allow_hyphen_values = true)]
    pub k_c: Option<f64>,
    /// Force of the gate's secant, N.
    #[arg(long = "k-c-at", allow_hyphen_values = true, default_value_t = 5e-3)]
    pub k_c_at: f64,
    /// Allowed |k_c/k_FEM − 1|.
    #[arg(
        long = "k-c-tolerance",
        allow_hyphen_values = true,
        default_value_t = 0.05
    )]
    pub k_c_tolerance: f64,
    /// Finest size scale the refinement may reach (1 is the certified law).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.5)]
    pub min_scale: f64,
    /// Mesh cache.
    #[arg(long, default_value = "out/meshes")]
    pub mesh_dir: PathBuf,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

impl LawArgs {
    /// The typed request of these flags.
    pub fn request(&self) -> anyhow::Result<LawRequest> {
        let material = match &self.material {
            Some(m) => MaterialChoice::Cubic {
                constants: parse_material(m)?,
                orientation: parse_orientation(&self.orientation)?,
            },
            None => MaterialChoice::Isotropic {
                youngs_modulus_pa: self
                    .e
                    .unwrap_or(crate::contact_law::DEFAULT_YOUNGS_MODULUS_PA),
                poisson_ratio: self.nu.unwrap_or(crate::contact_law::DEFAULT_POISSON_RATIO),
            },
        };
        let setup = match self.setup.as_str() {
            "two-body" => Setup::TwoBody,
            "symmetric" => Setup::Symmetric,
            s => {
                return Err(crate::law::LawError::Invalid {
                    flag: "--setup".into(),
                    value: s.into(),
                    expected: "two-body or symmetric".into(),
                }
                .into())
            }
        };
        Ok(LawRequest {
            radius_m: self.radius,
            length_m: self.length,
            forces_n: self.forces.clone(),
            material,
            tolerance: self.tolerance,
            setup,
            gate: self.k_c.map(|k| StiffnessGate {
                k_c_n_per_m: k,
                at_n: self.k_c_at,
                tolerance: self.k_c_tolerance,
            }),
            out: self.out.clone(),
            mesh_dir: self.mesh_dir.clone(),
            min_scale: self.min_scale,
        })
    }
}

/// Runs `latchfem law`.
pub fn run(args: &LawArgs) -> anyhow::Result<()> {
    crate::law::run(&args.request()?).map(|_| ())
}
