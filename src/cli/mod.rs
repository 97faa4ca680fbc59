//! The `mobman` command line: a thin layer over the library that parses flags, maps them onto
//! library calls and formats the results. This file holds the flags, the errors and the
//! dispatch; each command's body is in a file of its own.
//!
//! - `dynamics.rs`: `mobman dynamics` and `pose.rs`: `mobman pose` (the reports themselves are
//!   the library's, [`crate::reports`], which Python calls too);
//! - `step.rs`: `mobman step` (open loop, the energy balance or any plant);
//! - `run.rs`: `mobman run` (one plant or several, compared) and the end of every run command;
//! - `sweep.rs`: `mobman sweep` and its `merge` and `slurm` subcommands.

mod dynamics;
mod folder;
mod pose;
mod rerun;
mod run;
mod step;
mod sweep;

pub use dynamics::dynamics;
pub use step::step;

use crate::compare::StudyError;
use crate::description::roles::{Named, RoleOrigin};
use crate::description::{Description, RoleOverrides};
use crate::model::Model;
use crate::plant::PlantKind;
use crate::simulation::Scenario;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// mobman: co-simulation of wheeled mobile manipulators.
#[derive(Parser, Debug)]
#[command(name = "mobman", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print the roles (wheels, casters, arm, end effector), wheel radius and axle width,
    /// coordinates, total mass and centre of mass of a robot.
    Inspect {
        /// The URDF file.
        urdf: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
    },
    /// A plausibility report before trusting a simulation: inertias against geometry, loads
    /// at rest, tip-over margins, effort limits against gravity, suspicious <dynamics>.
    /// With `--scenario S`: whether the Rapier plant's contact solve has converged on that
    /// scenario, by its run at four times the substeps (how far the platform path, the heading
    /// and the end effector move).
    Check {
        /// The URDF file.
        #[arg(required_unless_present = "scenario")]
        urdf: Option<PathBuf>,
        /// Check the Rapier plant's convergence on this scenario instead of a URDF.
        #[arg(long, conflicts_with = "urdf")]
        scenario: Option<PathBuf>,
        /// With --scenario: compare only the first this many seconds.
        #[arg(long)]
        duration: Option<f64>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
        /// With --scenario: set a scenario key, as `KEY=VALUE` (`rapier.solver_substeps=4`, `mu=0.3`,
        /// `controller.k1=[25,25,25]`; repeatable): the library's overrides, as Python's.
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
        set: Vec<crate::simulation::Override>,
    },
    /// Print every link frame, the end effector's position and orientation, and its Jacobians
    /// J and J S at one configuration (a URDF's zero configuration or --q; a scenario's initial
    /// one with --scenario): where a trajectory starts.
    Pose {
        /// The URDF file.
        #[arg(required_unless_present = "scenario")]
        urdf: Option<PathBuf>,
        /// Generalized coordinates, comma-separated in `inspect`'s order (default: all zero).
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            conflicts_with = "scenario"
        )]
        q: Option<Vec<f64>>,
        /// The robot and initial configuration of this scenario instead.
        #[arg(long, conflicts_with = "urdf")]
        scenario: Option<PathBuf>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
    },
    /// Print M(q), h(q, v), g(q), S(q) and the reduced dynamics at one state as one JSON object.
    Dynamics {
        /// The URDF file.
        #[arg(required_unless_present = "scenario")]
        urdf: Option<PathBuf>,
        /// The plant's model of this scenario instead (its gravity, its `[actuators]`' rotor
        /// inertia as armature), at its initial state unless --q, --v or --nu say otherwise.
        #[arg(long, conflicts_with_all = ["urdf", "gravity"])]
        scenario: Option<PathBuf>,
        /// Generalized coordinates, comma-separated in `inspect`'s order (default: all zero).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
        /// Full velocities (must satisfy the rolling constraint).
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            conflicts_with = "nu"
        )]
        v: Option<Vec<f64>>,
        /// Reduced rates ν (right wheel, left wheel, arm joints, other joints).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        nu: Option<Vec<f64>>,
        /// Gravity g, m/s², acting along −z.
        #[arg(long, default_value_t = crate::model::STANDARD_GRAVITY, allow_hyphen_values = true)]
        gravity: f64,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
    },
    /// Run a scenario file: writes log.csv, signals.json, summary.json and the report's
    /// figures into --out. Several plants (`--plant analytic,rapier`) run one after the other
    /// into --out/<plant>, each compared with the first.
    Run {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// Which plants to drive, comma-separated.
        #[arg(long, value_enum, value_delimiter = ',', default_value = "analytic")]
        plant: Vec<PlantKind>,
        /// Output folder (default: `out/<scenario name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a folder that another scenario's or sweep's outputs are in, replacing them.
        #[arg(long)]
        force: bool,
        /// Skip the figures.
        #[arg(long)]
        no_plots: bool,
        /// Also write animation.gif (all plants overlaid for several).
        #[arg(long)]
        animate: bool,
        /// Also write view.html, the run in 3D (all plants for several).
        #[arg(long)]
        view: bool,
        /// Also write the log as log.parquet (typed columns with their units; as
        /// `[simulation] parquet = true`).
        #[arg(long)]
        parquet: bool,
        /// Also write run.mcap, the run (all plants) for Foxglove or Rerun (as `mobman export
        /// --mcap`).
        #[arg(long)]
        mcap: bool,
        /// Serve the run as it goes to the Foxglove app on a local WebSocket (127.0.0.1 only;
        /// in the app: Open connection, ws://127.0.0.1:PORT).
        #[arg(long)]
        live: bool,
        /// The live stream's port (0: one the system chooses, printed).
        #[arg(long, default_value_t = 8765)]
        live_port: u16,
        /// Before running, wait up to this many seconds for a client to subscribe to the live
        /// stream (then run anyway).
        #[arg(long, default_value_t = 0.0)]
        live_wait: f64,
        /// Run even where the log's estimated size passes the stated limit of 2 GB or the free
        /// disk (docs/cli.md, "Limits").
        #[arg(long)]
        allow_large: bool,
        /// Roles named on the command line (they win over the scenario's [robot.roles]).
        #[command(flatten)]
        roles: RoleArgs,
        /// Set a scenario key, as `KEY=VALUE` (`rapier.solver_substeps=4`, `mu=0.3`,
        /// `controller.k1=[25,25,25]`; repeatable): the library's overrides, as Python's.
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
        set: Vec<crate::simulation::Override>,
    },
    /// Run a run folder's scenario again from the manifest in its summary.json (its file, hash,
    /// overrides, seeds and plant) and say whether the new log is the old one, bit for bit; a
    /// scenario or robot edited since is reported as changed, by its hash (exit status 4).
    Rerun {
        /// The run folder (or a multi-plant run's folder: each plant's).
        dir: PathBuf,
        /// Run even where the log's estimated size passes the stated limit (as `run`'s).
        #[arg(long)]
        allow_large: bool,
    },
    /// Compare two runs of one scenario (e.g. out/analytic and out/rapier): prints the
    /// differences and writes comparison.json and overlay figures.
    Compare {
        /// Run A.
        a: PathBuf,
        /// Run B.
        b: PathBuf,
        /// Where to write the comparison (default: next to run B).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Replay the torques recorded in a run's log open loop on a plant, from the scenario's
    /// initial state.
    Replay {
        /// The log.csv (or log.parquet) to replay.
        log: PathBuf,
        /// The scenario the log was recorded with (its robot, initial state and plant settings;
        /// its controller is not used).
        #[arg(long)]
        scenario: PathBuf,
        /// Which plant.
        #[arg(long, value_enum, default_value = "rapier")]
        plant: PlantKind,
        /// Seconds to replay.
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Output folder (default: `replay_<plant>` beside the log).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
        /// Set a scenario key, as `KEY=VALUE` (`rapier.solver_substeps=4`, `mu=0.3`,
        /// `controller.k1=[25,25,25]`; repeatable): the library's overrides, as Python's.
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
        set: Vec<crate::simulation::Override>,
    },
    /// Run a grid of variations of a scenario in parallel: one row per run in sweep.csv and a
    /// figure of the chosen metric. `mobman sweep merge DIR... --out DIR` joins shards;
    /// `mobman sweep slurm SWEEP --shards N` writes Slurm job scripts.
    Sweep(SweepArgs),
    /// Write an animated GIF of a run (or of the plants of a multi-plant run, overlaid): a top
    /// and a side view of the robot, the paths, the wheels' slip.
    Animate {
        /// The run folder (or a folder of plant runs, as `run --plant a,b` writes).
        dir: PathBuf,
        /// The GIF (default: animation.gif in the folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Frames per simulated second.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
    },
    /// Write the run in 3D (or the plants of a multi-plant run, in one scene): one
    /// self-contained HTML file that opens offline in any browser.
    View {
        /// The run folder (or a folder of plant runs, as `run --plant a,b` writes).
        dir: PathBuf,
        /// The page (default: view.html in the folder).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Export a run folder (or a multi-plant run's, each plant on its own topics) as one MCAP
    /// file for Foxglove or Rerun: the robot, every link's transform at every row, joint
    /// states, the platform's pose and twist, every logged signal, the model violations.
    Export {
        /// The run folder.
        dir: PathBuf,
        /// Write MCAP (the one export format).
        #[arg(long)]
        mcap: bool,
        /// The file (default: run.mcap in the folder).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Redraw the figures of a run folder from its log.csv and summary.json.
    Plot {
        /// The run folder.
        dir: PathBuf,
    },
    /// Integrate a plant with constant torques from rest: the analytic (no-slip) plant with its
    /// trajectory and energy balance, or with --plant any plant, with the log and figures of a
    /// run in --out.
    Step {
        /// The URDF file.
        urdf: PathBuf,
        /// Torques on the reduced coordinates (right wheel, left wheel, arm joints, …), N m.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        torques: Option<Vec<f64>>,
        /// Initial reduced rates ν.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        nu: Option<Vec<f64>>,
        /// Simulated time, s.
        #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
        duration: f64,
        /// Integration step, s.
        #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
        dt: f64,
        /// Print a row every this many seconds.
        #[arg(long, default_value_t = 0.25, allow_hyphen_values = true)]
        every: f64,
        /// Gravity g, m/s², acting along −z.
        #[arg(long, default_value_t = crate::model::STANDARD_GRAVITY, allow_hyphen_values = true)]
        gravity: f64,
        /// Drive this plant open loop (default settings) instead of printing the energy balance.
        #[arg(long, value_enum)]
        plant: Option<PlantKind>,
        /// With --plant: write log.csv, signals.json, summary.json and the figures here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
    },
}

/// `mobman sweep`: run a sweep file, or one of its subcommands.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// Join shards, or write Slurm job scripts, instead of running.
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// The sweep file (TOML).
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// Output folder (default: `out/<sweep file name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into a folder that another sweep's or scenario's outputs are in, replacing them.
    #[arg(long)]
    pub force: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Keep the finished rows of an interrupted sweep in --out and run only the others.
    #[arg(long)]
    pub resume: bool,
    /// Run only the K-th of N disjoint slices of the grid (K from 0), for a cluster.
    #[arg(long)]
    pub shard: Option<crate::sweep::Shard>,
    /// Write the Slurm job scripts instead of running (as `mobman sweep slurm`).
    #[arg(long)]
    pub slurm: bool,
    /// Number of shards of --slurm.
    #[arg(long, default_value_t = 4)]
    pub shards: usize,
    /// Run a grid beyond the stated limit of 10⁶ points (docs/cli.md, "Limits").
    #[arg(long)]
    pub allow_large: bool,
}

/// The subcommands of `mobman sweep`.
#[derive(Subcommand, Debug)]
pub enum SweepAction {
    /// Join the shard folders of one `--shard K/N` split (each written by `mobman sweep
    /// --shard K/N`) into the sweep.csv and figure of the whole sweep.
    Merge {
        /// The shard folders.
        #[arg(required = true, num_args = 1..)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// Write a Slurm job array (one shard a task) and a dependent merge job into --out/slurm.
    Slurm {
        /// The sweep file (TOML).
        sweep: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Number of shards.
        #[arg(long, default_value_t = 4)]
        shards: usize,
        /// Allow a grid beyond the stated limit of 10⁶ points (docs/cli.md, "Limits").
        #[arg(long)]
        allow_large: bool,
    },
}

/// Roles named on the command line (they override the sidecar file and detection).
#[derive(Args, Debug, Default)]
pub struct RoleArgs {
    /// The right driven wheel joint.
    #[arg(long)]
    pub right_wheel: Option<String>,
    /// The left driven wheel joint.
    #[arg(long)]
    pub left_wheel: Option<String>,
    /// The wheel radius, m (for wheels with mesh collisions).
    #[arg(long, allow_hyphen_values = true)]
    pub wheel_radius: Option<f64>,
    /// The end-effector link.
    #[arg(long)]
    pub end_effector: Option<String>,
    /// The caster links, comma-separated (`--casters ""` for none).
    #[arg(long, value_delimiter = ',')]
    pub casters: Option<Vec<String>>,
    /// Make non-physical inertias physical by the smallest change (printed per link) instead
    /// of refusing them.
    #[arg(long)]
    pub repair_inertia: bool,
    /// A folder to search first for `package://` meshes (repeatable).
    #[arg(long)]
    pub package_path: Vec<PathBuf>,
    /// An argument `name:=value` of a `.xacro` robot's expansion (repeatable).
    #[arg(long)]
    pub xacro_arg: Vec<String>,
    /// A support declared for a caster that exists only in a mesh or not at all:
    /// `LINK:X,Y,Z:RADIUS` (a frictionless ball of RADIUS m centred at X, Y, Z m in the link's
    /// frame; repeatable).
    #[arg(long, value_parser = parse_support)]
    pub support: Vec<crate::description::roles::DeclaredSupport>,
}

/// `LINK:X,Y,Z:RADIUS` as a declared support.
fn parse_support(text: &str) -> Result<crate::description::roles::DeclaredSupport, String> {
    let usage = || {
        format!(
            "'{text}': give LINK:X,Y,Z:RADIUS (m, in the link's frame), e.g. \
             base_link:-0.2,0,-0.03:0.02"
        )
    };
    let parts: Vec<&str> = text.split(':').collect();
    let [link, xyz, radius] = parts[..] else {
        return Err(usage());
    };
    let numbers: Vec<f64> = xyz
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| usage())?;
    let [x, y, z] = numbers[..] else {
        return Err(usage());
    };
    let radius: f64 = radius.trim().parse().map_err(|_| usage())?;
    if link.trim().is_empty() || ![x, y, z, radius].iter().all(|v| v.is_finite()) {
        return Err(usage());
    }
    Ok(crate::description::roles::DeclaredSupport {
        link: link.trim().to_string(),
        xyz: [x, y, z],
        radius,
    })
}

impl RoleArgs {
    fn overrides(&self) -> RoleOverrides {
        let named = |flag: &str, value: &Option<String>| {
            value.clone().map(|value| Named {
                value,
                origin: RoleOrigin::Flag(format!("--{flag}")),
            })
        };
        RoleOverrides {
            right_wheel: named("right-wheel", &self.right_wheel),
            left_wheel: named("left-wheel", &self.left_wheel),
            wheel_radius: self.wheel_radius.map(|value| Named {
                value,
                origin: RoleOrigin::Flag("--wheel-radius".into()),
            }),
            end_effector: named("end-effector", &self.end_effector),
            casters: self.casters.clone().map(|value| Named {
                value: value.into_iter().filter(|s| !s.is_empty()).collect(),
                origin: RoleOrigin::Flag("--casters".into()),
            }),
            supports: (!self.support.is_empty()).then(|| Named {
                value: self.support.clone(),
                origin: RoleOrigin::Flag("--support".into()),
            }),
            repair_inertia: self.repair_inertia.then(|| Named {
                value: true,
                origin: RoleOrigin::Flag("--repair-inertia".into()),
            }),
            package_paths: crate::description::mesh::PackagePaths {
                folders: self.package_path.clone(),
            },
            xacro_args: self.xacro_arg.clone(),
        }
    }
}

/// The line that says what `view` wrote.
pub(super) fn view_line(
    stats: &crate::plot::view::ViewStats,
    out: &std::path::Path,
    secs: f64,
) -> String {
    format!(
        "wrote {} ({} run{}, {} frames at {:.0} per second, {:.1} MB, in {:.2} s); open it in a browser",
        out.display(),
        stats.runs,
        if stats.runs == 1 { "" } else { "s" },
        stats.frames,
        stats.fps,
        stats.bytes as f64 / 1e6,
        secs
    )
}

/// An error of the command line, already worded for the user.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The description could not be loaded.
    #[error("{0}{hint}", hint = role_flags(.0))]
    Description(#[from] crate::description::DescriptionError),
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] crate::plant::PlantError),
    /// An argument is wrong.
    #[error("{0}")]
    Argument(String),
    /// A scenario is wrong.
    #[error(transparent)]
    Scenario(#[from] crate::simulation::ScenarioError),
    /// A run stopped early (its outputs were written); `summary` is what to print on standard
    /// output before the error.
    #[error("the run stopped early: {reason}\n(the log up to that point is in {dir})")]
    RunFailed {
        /// The printed summary.
        summary: String,
        /// Why.
        reason: String,
        /// Whether a signal stopped it.
        interrupted: bool,
        /// The output folder.
        dir: String,
    },
    /// A file could not be read or written.
    #[error(transparent)]
    File(#[from] crate::log::FileError),
    /// A run folder could not be read.
    #[error(transparent)]
    Record(#[from] crate::simulation::RecordError),
    /// A figure or an animation could not be made.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Two runs could not be compared.
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    /// The signal handler could not be installed.
    #[error(transparent)]
    Signals(#[from] crate::safety::interrupt::HandlerError),
    /// A sweep could not run, or was interrupted.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// A report could not be written as JSON.
    #[error("cannot write the report as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A study of several runs (a multi-plant run and its comparisons) could not finish.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The rolling constraint does not allow a given velocity.
    #[error("--v: {0}")]
    Constraint(#[from] crate::nonholonomic::ConstraintViolation),
    /// `mobman rerun`: a run again gave another log, or what produced it changed; `report` is
    /// what to print on standard output before the error.
    #[error("the rerun is not the run: a log differs, or its scenario or robot changed (above)")]
    RerunDiffers {
        /// The printed report.
        report: String,
    },
}

/// The exit status of a command that did not succeed: [`EXIT_ERROR`] for bad input or an
/// output that could not be written, [`EXIT_RUN_FAILED`] for a run that stopped early (its
/// outputs were written) and [`EXIT_INTERRUPTED`] for one a signal stopped.
impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        // Whatever failed after a signal asked the process to stop failed because of it.
        if crate::simulation::interrupt::interrupted() {
            return EXIT_INTERRUPTED;
        }
        match self {
            CliError::RunFailed {
                interrupted: true, ..
            } => EXIT_INTERRUPTED,
            CliError::RunFailed { .. } => EXIT_RUN_FAILED,
            CliError::RerunDiffers { .. } => EXIT_RERUN_DIFFERS,
            CliError::Sweep(crate::sweep::SweepError::Interrupted { .. }) => EXIT_INTERRUPTED,
            _ => EXIT_ERROR,
        }
    }
}

/// Exit status of bad input (a URDF, a scenario, a flag) or an output that could not be
/// written: nothing ran, or what ran could not be kept. (Clap's own usage errors exit with 2.)
pub const EXIT_ERROR: u8 = 1;
/// Exit status of a run (or a plant of a multi-plant run) that stopped early: its outputs were
/// written and its summary says why (`failure` in `summary.json`).
pub const EXIT_RUN_FAILED: u8 = 3;
/// Exit status of a run or sweep stopped by a signal (128 + SIGINT), its outputs kept.
pub const EXIT_INTERRUPTED: u8 = 130;
/// Exit status of `mobman rerun` when a log came out different or what produced the run
/// changed since.
pub const EXIT_RERUN_DIFFERS: u8 = 4;

/// The flags that name the roles a description error asks for.
fn role_flags(e: &crate::description::DescriptionError) -> &'static str {
    use crate::description::DescriptionError as E;
    match e {
        E::NoWheelPair { .. } | E::SeveralWheelPairs { .. } => {
            " (flags: --right-wheel JOINT --left-wheel JOINT)"
        }
        E::AmbiguousArm { .. } => " (flag: --end-effector LINK)",
        _ => "",
    }
}

/// `Ok` for a finite gravity g ≥ 0.
fn check_gravity(g: f64) -> Result<(), CliError> {
    if g.is_finite() && g >= 0.0 {
        Ok(())
    } else {
        Err(CliError::Argument(format!(
            "--gravity {g}: give g ≥ 0, the magnitude of gravity in m/s² (it acts along −z; 9.81 \
             on Earth, 0 for none)"
        )))
    }
}
/// `value` as indented JSON, the form every `--json` report prints.
pub(crate) fn pretty_json(value: &impl serde::Serialize) -> Result<String, CliError> {
    Ok(serde_json::to_string_pretty(value)?)
}

/// `--plant`'s values: the registry's plants by name, with what each models (clap stays in
/// the command line; the library's `PlantKind` knows nothing of it).
impl clap::ValueEnum for PlantKind {
    fn value_variants<'a>() -> &'a [Self] {
        &[PlantKind::Analytic, PlantKind::Rapier, PlantKind::Slip]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.description()))
    }
}

/// Runs a parsed command line, returning what to print on standard output. Ctrl-C, SIGTERM
/// and SIGHUP stop a run or a sweep cleanly: what it has written is kept.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    crate::simulation::interrupt::install_handler()?;
    match &cli.command {
        Command::Check {
            urdf,
            scenario,
            duration,
            json,
            roles,
            set,
        } => check_command(
            urdf.as_deref(),
            scenario.as_deref(),
            *duration,
            *json,
            roles,
            set,
        ),
        Command::Inspect { urdf, json, roles } => {
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let report = crate::reports::InspectReport::of(&description);
            printed(&report, *json, report.text())
        }
        Command::Pose {
            urdf,
            q,
            scenario,
            json,
            roles,
        } => pose_command(
            urdf.as_deref(),
            q.as_deref(),
            scenario.as_deref(),
            *json,
            roles,
        ),
        Command::Dynamics {
            urdf,
            scenario,
            q,
            v,
            nu,
            gravity,
            roles,
        } => dynamics_command(
            (urdf.as_deref(), scenario.as_deref()),
            [q.as_deref(), v.as_deref(), nu.as_deref()],
            *gravity,
            roles,
        ),
        Command::Run {
            scenario: file,
            plant,
            out,
            force,
            no_plots,
            animate,
            view,
            allow_large,
            parquet,
            mcap,
            live,
            live_port,
            live_wait,
            roles,
            set,
        } => {
            let mut scenario = load_scenario(file, roles, set)?;
            scenario.allow_large = *allow_large;
            scenario.config.simulation.parquet |= *parquet;
            let stream = if *live {
                if !(live_wait.is_finite() && (0.0..=3600.0).contains(live_wait)) {
                    return Err(CliError::Argument(format!(
                        "--live-wait {live_wait}: give seconds from 0 to 3600"
                    )));
                }
                let names: Vec<&str> = plant.iter().map(|p| p.name()).collect();
                let model = scenario.plant_model.clone();
                let stream = crate::plot::live::LiveStream::start(*live_port, model, &names)
                    .map_err(|e| CliError::Argument(e.to_string()))?;
                eprintln!(
                    "live: ws://127.0.0.1:{} (in the Foxglove app: Open connection)",
                    stream.port()
                );
                if *live_wait > 0.0 {
                    let came =
                        stream.wait_for_client(std::time::Duration::from_secs_f64(*live_wait));
                    if !came {
                        eprintln!("live: no client subscribed within {live_wait} s; running");
                    }
                }
                scenario.observer = Some(stream.observer());
                Some(stream)
            } else {
                None
            };
            let outputs = run::Outputs {
                plots: !*no_plots,
                animate: *animate,
                view: *view,
                mcap: *mcap,
            };
            let result = run::run_command(&scenario, file, plant, out.as_deref(), *force, outputs);
            if let Some(stream) = stream {
                stream.stop();
            }
            result
        }
        Command::Compare { a, b, out } => compare_command(a, b, out.as_deref()),
        Command::Rerun { dir, allow_large } => rerun::rerun_command(dir, *allow_large),
        Command::Replay {
            log,
            scenario,
            plant,
            duration,
            out,
            roles,
            set,
        } => {
            let scenario = load_scenario(scenario, roles, set)?;
            replay_command(log, &scenario, *plant, *duration, out.as_deref())
        }
        Command::Sweep(args) => sweep::sweep_command(args),
        Command::Animate { dir, out, fps } => {
            let out = out.clone().unwrap_or_else(|| dir.join("animation.gif"));
            eprintln!("animate: drawing {} into {}", dir.display(), out.display());
            let frames = crate::plot::animate(dir, &out, *fps)?;
            Ok(format!("wrote {frames} frames into {}", out.display()))
        }
        Command::View { dir, out } => view_command(dir, out.as_deref()),
        Command::Export { dir, mcap, out } => export_command(dir, *mcap, out.as_deref()),
        Command::Plot { dir } => plot_command(dir),
        Command::Step {
            urdf,
            torques,
            nu,
            duration,
            dt,
            every,
            gravity,
            plant,
            out,
            roles,
        } => {
            check_gravity(*gravity)?;
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let model = Model::with_gravity(&description, *gravity);
            let (torques, nu, out) = (torques.as_deref(), nu.as_deref(), out.as_deref());
            let times = (*duration, *dt);
            match plant {
                Some(kind) => {
                    step::step_on_plant(&description, &model, *kind, torques, nu, times, out)
                }
                None => step(&model, torques, nu, *duration, *dt, *every),
            }
        }
    }
}

/// `mobman dynamics URDF`: the dynamics at one state as JSON.
fn dynamics_command(
    (urdf, scenario): (Option<&std::path::Path>, Option<&std::path::Path>),
    [q, v, nu]: [Option<&[f64]>; 3],
    gravity: f64,
    roles: &RoleArgs,
) -> Result<String, CliError> {
    let value = match (scenario, urdf) {
        (Some(path), _) => {
            let scenario = load_scenario(path, roles, &[])?;
            let start = scenario.q0.as_slice().to_vec();
            let nu0 = scenario.nu0.as_slice().to_vec();
            let (q, nu) = match (q, v, nu) {
                (None, None, None) => (Some(start.as_slice()), Some(nu0.as_slice())),
                _ => (q.or(Some(start.as_slice())), nu),
            };
            dynamics(&scenario.plant_model, q, v, nu)?
        }
        (None, Some(urdf)) => {
            check_gravity(gravity)?;
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let model = Model::with_gravity(&description, gravity);
            dynamics(&model, q, v, nu)?
        }
        (None, None) => return Err(CliError::Argument("give a URDF or --scenario".into())),
    };
    pretty_json(&value)
}

/// `mobman view DIR`: the run in 3D.
fn view_command(dir: &std::path::Path, out: Option<&std::path::Path>) -> Result<String, CliError> {
    let out = out.map_or_else(|| dir.join("view.html"), PathBuf::from);
    eprintln!("view: drawing {} into {}", dir.display(), out.display());
    let started = std::time::Instant::now();
    let stats = crate::plot::view::view(dir, &out)?;
    Ok(view_line(&stats, &out, started.elapsed().as_secs_f64()))
}

/// `mobman export DIR --mcap`.
fn export_command(
    dir: &std::path::Path,
    mcap: bool,
    out: Option<&std::path::Path>,
) -> Result<String, CliError> {
    if !mcap {
        return Err(CliError::Argument(
            "export: name a format: --mcap (for Foxglove and Rerun)".into(),
        ));
    }
    let out = out.map_or_else(|| dir.join("run.mcap"), PathBuf::from);
    let stats = crate::plot::mcap::export_mcap(dir, &out)?;
    Ok(mcap_line(&stats, &out))
}

/// The line that says what an MCAP export wrote.
fn mcap_line(stats: &crate::plot::mcap::McapStats, out: &std::path::Path) -> String {
    format!(
        "wrote {} ({} messages of {} run(s), {:.1} MB): open it in Foxglove or Rerun",
        out.display(),
        stats.messages,
        stats.runs,
        stats.bytes as f64 / 1e6
    )
}

/// A scenario as the command line loads it: its roles and `--set` keys applied, its
/// deprecated keys noted on standard error.
fn load_scenario(
    path: &std::path::Path,
    roles: &RoleArgs,
    set: &[crate::simulation::Override],
) -> Result<Scenario, CliError> {
    let (scenario, _) = Scenario::load_overridden(path, &roles.overrides(), set)?;
    for note in &scenario.config.deprecations {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(scenario)
}

/// A report as JSON (`--json`) or as its text.
fn printed(report: &impl serde::Serialize, json: bool, text: String) -> Result<String, CliError> {
    if json {
        pretty_json(report)
    } else {
        Ok(text)
    }
}

/// `mobman check`: a URDF's report (with repair and retry), or a scenario's Rapier convergence.
fn check_command(
    urdf: Option<&std::path::Path>,
    scenario: Option<&std::path::Path>,
    duration: Option<f64>,
    json: bool,
    roles: &RoleArgs,
    set: &[crate::simulation::Override],
) -> Result<String, CliError> {
    if let Some(path) = scenario {
        let scenario = load_scenario(path, roles, set)?;
        let report = crate::compare::rapier_convergence(&scenario, duration)?;
        return printed(&report, json, report.text());
    }
    let Some(urdf) = urdf else {
        return Err(CliError::Argument("give a URDF or --scenario".into()));
    };
    let report = crate::check::check_file(urdf, &roles.overrides())?;
    printed(&report, json, report.text())
}

/// `mobman pose`: a scenario's initial configuration, or a URDF's at `--q`.
fn pose_command(
    urdf: Option<&std::path::Path>,
    q: Option<&[f64]>,
    scenario: Option<&std::path::Path>,
    json: bool,
    roles: &RoleArgs,
) -> Result<String, CliError> {
    let report = match (scenario, urdf) {
        (Some(path), _) => {
            let scenario = load_scenario(path, roles, &[])?;
            crate::reports::PoseReport::of(&scenario.plant_model, &scenario.q0)
        }
        (None, Some(urdf)) => {
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let model = Model::new(&description);
            let q = pose::configuration(&model, q)?;
            crate::reports::PoseReport::of(&model, &q)
        }
        (None, None) => {
            return Err(CliError::Argument("give a URDF or --scenario".into()));
        }
    };
    printed(&report, json, report.text())
}

/// `mobman compare A B`.
fn compare_command(
    a: &std::path::Path,
    b: &std::path::Path,
    out: Option<&std::path::Path>,
) -> Result<String, CliError> {
    let c = crate::compare::compare_dirs(a, b)?;
    if let Some(w) = &c.warning {
        eprintln!("warning: {w}");
    }
    let out = out.map_or_else(
        || b.parent().map_or_else(|| PathBuf::from("."), PathBuf::from),
        PathBuf::from,
    );
    crate::compare::write_comparison(&c, a, b, &out)?;
    Ok(format!(
        "{}  wrote comparison.json and overlay figures into {}",
        c.text(),
        out.display()
    ))
}

/// `mobman replay LOG --scenario S`: the log's torques open loop on a plant.
fn replay_command(
    log: &std::path::Path,
    scenario: &Scenario,
    plant: PlantKind,
    duration: f64,
    out: Option<&std::path::Path>,
) -> Result<String, CliError> {
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(CliError::Argument(format!(
            "--duration {duration}: give a positive time in seconds"
        )));
    }
    // A run's log.csv, or its log.parquet.
    let recorded = if log.extension().is_some_and(|e| e == "parquet") {
        crate::log::Log::read_parquet(log, usize::MAX)?
    } else {
        crate::log::Log::read_csv(log)?
    };
    let outcome = scenario.replay(&recorded, &log.display().to_string(), plant, duration)?;
    let out = out.map_or_else(
        || {
            log.parent()
                .unwrap_or(std::path::Path::new("."))
                .join(format!("replay_{plant}"))
        },
        PathBuf::from,
    );
    crate::simulation::write_outputs(&outcome, &out)?;
    let mut text = outcome.summary.text();
    text += &format!(
        "  wrote the replay's log.csv, signals.json and summary.json into {}\n",
        out.display()
    );
    run::finish(&outcome.summary, text, &out)
}

/// `mobman plot DIR`: a run folder, or a multi-plant run's folder of them.
fn plot_command(dir: &std::path::Path) -> Result<String, CliError> {
    let mut text = String::new();
    for run in crate::plot::run_dirs(dir)? {
        eprintln!("plot: drawing the figures of {}", run.display());
        let files = crate::plot::plot_run(&run)?;
        text += &format!(
            "wrote {} figures (PNG and SVG) into {}\n",
            files.len(),
            run.display()
        );
    }
    Ok(text.trim_end().to_string())
}

/// `KEY=VALUE` as a scenario override.
fn parse_override(text: &str) -> Result<crate::simulation::Override, String> {
    crate::simulation::Override::parse(text).map_err(|e| e.to_string())
}
