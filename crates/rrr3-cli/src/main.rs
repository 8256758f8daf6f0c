//! The `rrr3` command: `ik`, `fk`, `run`, `init`, `atlas`, `animate`, `sweep`, `corridor`.

// First: its `println!`/`eprintln!` shadow the standard ones in every module below.
#[macro_use]
mod out;
mod cmd;
mod common;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd::{animate, atlas, corridor, design, fk, ik, init, run, sweep};

#[derive(Parser)]
#[command(
    name = "rrr3",
    version,
    about = "Planar 3-RRR parallel manipulator: kinematics, dynamics, singularity-avoiding control",
    long_about = "Planar 3-RRR parallel manipulator: kinematics, dynamics, singularity-avoiding control.\n\n\
        `rrr3 run` with no arguments reproduces the paper's section 5 (Nasa & Bandyopadhyay) into ./rrr3-out/.\n\
        `rrr3 init` writes that scenario as a commented TOML file to edit and run with --config."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inverse kinematics of a pose (centroid x, y and orientation α).
    Ik {
        /// The pose `X,Y,ALPHA` (metres, radians; degrees with --deg).
        #[arg(long, allow_hyphen_values = true, value_name = "X,Y,ALPHA")]
        pose: String,
        /// Working mode (`+-+`, `+,-,+`) or `all` for the eight modes. Default: the scenario's.
        #[arg(long = "mode", allow_hyphen_values = true)]
        mode: Option<String>,
        /// Angles in degrees (input and table).
        #[arg(long)]
        deg: bool,
        /// JSON output.
        #[arg(long)]
        json: bool,
        /// Take the manipulator from a scenario file (default: the paper's).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Forward kinematics: every assembly mode for given active angles.
    Fk {
        /// Active angles `T1,T2,T3` (radians; degrees with --deg).
        #[arg(long, allow_hyphen_values = true, value_name = "T1,T2,T3")]
        theta: String,
        /// Angles in degrees (input and table).
        #[arg(long)]
        deg: bool,
        /// JSON output.
        #[arg(long)]
        json: bool,
        /// Take the manipulator from a scenario file (default: the paper's).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Run a scenario (default: the paper's circle) and write timeseries.csv, summary.json,
    /// scenario.toml and the figures (SVG and PNG; see docs/figures.md).
    Run(run::RunArgs),
    /// The singularity atlas: S(x, y) at one α and working mode, all eight modes, and |S|
    /// over (path position, α) with the α the controller took.
    Atlas(atlas::AtlasArgs),
    /// Animate a run as a GIF: legs, platform, path, trace and the moving S = 0 curve.
    Animate(animate::AnimateArgs),
    /// Run a scenario over a grid of values of any scenario keys (`--set KEY=VALUES`,
    /// repeatable) on all cores, or one shard of it, and tabulate where it works; `--out`
    /// writes sweep.csv, sweep.json and the figures; `rrr3 sweep merge` joins shards.
    Sweep(sweep::SweepArgs),
    /// The orientation corridor: whether any orientation profile takes the scenario's path
    /// through without meeting S = 0, with what margin, and where it is tightest (exit 0 if
    /// a corridor exists, 1 if none does).
    Corridor(corridor::CorridorArgs),
    /// Optimise the manipulator's geometry (`--vary KEY=LO:HI`, repeatable) for the corridor
    /// margin of one or more tasks (`--config`, repeatable), by a seeded particle swarm on
    /// all cores; `--out` writes best.toml, evaluations.csv, pareto.csv and the figures (exit
    /// 0 if a design with a corridor through every task was found, 1 if none).
    Design(design::DesignArgs),
    /// Write the paper's scenario as a commented TOML file (`-` for stdout).
    Init {
        /// Where to write it.
        #[arg(default_value = "rrr3-scenario.toml")]
        file: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Ik {
            pose,
            mode,
            deg,
            json,
            config,
        } => ik::cmd_ik(pose, mode.as_deref(), *deg, *json, config.as_deref())
            .map(|()| ExitCode::SUCCESS),
        Command::Fk {
            theta,
            deg,
            json,
            config,
        } => fk::cmd_fk(theta, *deg, *json, config.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Run(a) => run::cmd_run(a),
        Command::Atlas(a) => atlas::cmd_atlas(a).map(|()| ExitCode::SUCCESS),
        Command::Animate(a) => animate::cmd_animate(a).map(|()| ExitCode::SUCCESS),
        Command::Sweep(a) => sweep::cmd_sweep(a),
        Command::Corridor(a) => corridor::cmd_corridor(a),
        Command::Design(a) => design::cmd_design(a),
        Command::Init { file, force } => init::cmd_init(file, *force).map(|()| ExitCode::SUCCESS),
    };
    let res = res.and_then(|code| match out::stdout_error() {
        // A closed pipe is a quiet end; another failed write to stdout is an error.
        Some(e) => Err(anyhow::Error::new(e).context("writing to stdout")),
        None => Ok(code),
    });
    match res {
        Ok(code) => code,
        Err(e) => {
            // One line: the error and its causes, each printed once (no error in the
            // workspace repeats its source in its own message).
            eprintln!("rrr3: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
