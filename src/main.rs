//! The `latchfem` command line: one subcommand per file of `src/cli/`.

use clap::{Parser, Subcommand};
use latchfem::cli;

/// The system allocator, with large blocks on transparent huge pages
/// (fewer page faults; not on a VM that reports free pages to its host)
/// and kept for reuse once freed (`latchfem::hugepages`).
#[global_allocator]
static ALLOC: latchfem::hugepages::HugePages = latchfem::hugepages::HugePages;

/// latchfem: contact model verification for a latching MEMS shock sensor.
#[derive(Debug, Parser)]
#[command(version = concat!(env!("CARGO_PKG_VERSION"), " (", env!("LATCHFEM_COMMIT"), ")"), about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve a scene file and write DIR/result.json.
    Run(cli::run::RunArgs),
    /// The Fig. 9 study: FEM force-deflection of the half-cylinder contact
    /// against Eq. (3), Johnson and the linear k_c (writes fig9.csv/.svg/.json).
    Fig9(cli::fig9::Fig9Args),
    /// A certified contact law for any latch design (radius, length, forces,
    /// silicon crystal): law.csv/.json/.svg, and a gate for a stiffness choice.
    Law(cli::law::LawArgs),
    /// Many `law` designs from a CSV file, locally (in parallel, resumable)
    /// or as a Slurm job array; summary.csv and summary.svg.
    Campaign(cli::campaign::CampaignArgs),
    /// Benchmarks of the FEM core (assembly, ordering, factorisation, solve).
    Bench(cli::bench::BenchArgs),
    /// Verification report (convergence, speed against error, scene needs, the laws).
    Verify(cli::verify::VerifyArgs),
    /// Write a CalculiX (ccx 2.20) input deck of a scene (um, uN, MPa).
    ExportCcx(cli::export_ccx::ExportCcxArgs),
    /// The paper's dynamic latch model (Eqs. 1-10).
    #[command(subcommand)]
    Latch(cli::latch::LatchCommand),
    /// Track the proof mass and the chip in high-speed video frames (paper
    /// §2, Fig. 4; writes track.csv/.svg/.json).
    Track(cli::track::TrackArgs),
}

/// Exit status of a failed stiffness gate (`law --k-c`), distinct from
/// the status 1 of an error, so that CI can tell a rejected k_c from a
/// broken run.
const GATE_FAILED_EXIT: u8 = 2;

fn main() -> std::process::ExitCode {
    // The memory check before a factorisation counts the blocks the
    // allocator keeps for reuse as available: a large block reuses them
    // or gives them back before it takes more (`hugepages::retain`).
    fem::memory::set_reusable(latchfem::hugepages::retained_bytes);
    // clap exits with 2 on a usage error, which is the failed gate's
    // status: a mistyped flag or value exits with 1 like every error.
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => e.exit(), // --help, --version: 0
        Err(e) => {
            let _ = e.print();
            return std::process::ExitCode::FAILURE;
        }
    };
    // Huge pages for large blocks, unless this VM's balloon reports free
    // pages to its host (`hugepages::advice`).
    if let Err(e) = latchfem::hugepages::advice::configure() {
        eprintln!("latchfem: {e}");
        return std::process::ExitCode::FAILURE;
    }
    match dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<latchfem::law::GateFailed>().is_some() => {
            eprintln!("latchfem: the stiffness gate failed: {e}");
            std::process::ExitCode::from(GATE_FAILED_EXIT)
        }
        Err(e) => {
            eprintln!("Error: {e:?}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(args) => cli::run::run(&args),
        Command::Fig9(args) => cli::fig9::run(&args),
        Command::Law(args) => cli::law::run(&args),
        Command::Campaign(args) => cli::campaign::run(&args),
        Command::Bench(args) => cli::bench::run(&args),
        Command::Verify(args) => cli::verify::run(&args),
        Command::ExportCcx(args) => cli::export_ccx::run(&args),
        Command::Latch(cmd) => cli::latch::run(cmd),
        Command::Track(args) => cli::track::run(&args),
    }
}
