//! The `mobman` command line: a thin layer over the library that parses flags, maps them onto
//! library calls and formats the results.

use crate::compare::{cases_table, run_cases, Case, StudyError};
use crate::description::roles::Named;
use crate::description::{Description, RoleOverrides, RoleSource};
use crate::model::{bias, center_of_mass, crba, gravity, Data, Model};
use crate::nonholonomic::{checked_reduced_rates, constraint_basis, reduced_dynamics, ReducedData};
use crate::plant::PlantKind;
use crate::simulation::{Scenario, Summary};
use clap::{Args, Parser, Subcommand};
use nalgebra::{DMatrix, DVector};
use serde_json::{json, Value};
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
    Check {
        /// The URDF file.
        urdf: PathBuf,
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
        urdf: PathBuf,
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
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the figures.
        #[arg(long)]
        no_plots: bool,
        /// Also write animation.gif (all plants overlaid for several).
        #[arg(long)]
        animate: bool,
        /// Roles named on the command line (they win over the scenario's [robot.roles]).
        #[command(flatten)]
        roles: RoleArgs,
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
        /// The log.csv to replay.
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
    },
    /// Run a grid of variations of a scenario in parallel: one row per run in sweep.csv and a
    /// figure of the chosen metric. `mobman sweep merge DIR... --out DIR` joins shards.
    Sweep {
        /// The sweep file (TOML); or `merge` followed by the shard folders to join.
        #[arg(required = true, num_args = 1..)]
        sweep: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Keep the finished rows of an interrupted sweep in --out and run only the others.
        #[arg(long)]
        resume: bool,
        /// Run only the K-th of N disjoint slices of the grid (K from 0), for a cluster.
        #[arg(long)]
        shard: Option<crate::sweep::Shard>,
        /// Write a Slurm job array (one shard a task) and a dependent merge job into
        /// --out/slurm instead of running.
        #[arg(long)]
        slurm: bool,
        /// Number of shards of --slurm.
        #[arg(long, default_value_t = 4)]
        shards: usize,
    },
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
}

impl RoleArgs {
    fn overrides(&self) -> RoleOverrides {
        let named = |flag: &str, value: &Option<String>| {
            value.clone().map(|value| Named {
                value,
                origin: format!("--{flag}"),
            })
        };
        RoleOverrides {
            right_wheel: named("right-wheel", &self.right_wheel),
            left_wheel: named("left-wheel", &self.left_wheel),
            wheel_radius: self.wheel_radius.map(|value| Named {
                value,
                origin: "--wheel-radius".into(),
            }),
            end_effector: named("end-effector", &self.end_effector),
            casters: self.casters.clone().map(|value| Named {
                value: value.into_iter().filter(|s| !s.is_empty()).collect(),
                origin: "--casters".into(),
            }),
            repair_inertia: self.repair_inertia.then(|| Named {
                value: true,
                origin: "--repair-inertia".into(),
            }),
            package_paths: crate::description::mesh::PackagePaths {
                folders: self.package_path.clone(),
            },
        }
    }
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
    /// Writing outputs failed.
    #[error("{0}")]
    Output(String),
    /// A sweep could not run, or was interrupted.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// The rolling constraint does not allow a given velocity.
    #[error("--v: {0}")]
    Constraint(#[from] crate::nonholonomic::ConstraintViolation),
}

/// The exit status of a command that did not succeed: [`EXIT_ERROR`] for bad input or an
/// output that could not be written, [`EXIT_RUN_FAILED`] for a run that stopped early (its
/// outputs were written) and [`EXIT_INTERRUPTED`] for one a signal stopped.
impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::RunFailed {
                interrupted: true, ..
            } => EXIT_INTERRUPTED,
            CliError::RunFailed { .. } => EXIT_RUN_FAILED,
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

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        match e {
            StudyError::Scenario(e) => CliError::Scenario(e),
            StudyError::Output(e) => CliError::Output(e),
        }
    }
}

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

/// Runs a parsed command line, returning what to print on standard output. Ctrl-C, SIGTERM
/// and SIGHUP stop a run or a sweep cleanly: what it has written is kept.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    crate::simulation::interrupt::install_handler().map_err(CliError::Output)?;
    match &cli.command {
        Command::Check { urdf, json, roles } => {
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let report = crate::check::check(&description);
            Ok(if *json {
                serde_json::to_string_pretty(&report).unwrap_or_default()
            } else {
                report.text()
            })
        }
        Command::Inspect { urdf, json, roles } => {
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let report = inspect(&description);
            Ok(if *json {
                serde_json::to_string_pretty(&report).unwrap_or_default()
            } else {
                inspect_text(&report)
            })
        }
        Command::Dynamics {
            urdf,
            q,
            v,
            nu,
            gravity,
            roles,
        } => {
            check_gravity(*gravity)?;
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let model = Model::with_gravity(&description, *gravity);
            let value = dynamics(&model, q.as_deref(), v.as_deref(), nu.as_deref())?;
            Ok(serde_json::to_string_pretty(&value).unwrap_or_default())
        }
        Command::Run {
            scenario,
            plant,
            out,
            no_plots,
            animate,
            roles,
        } => {
            let scenario = Scenario::load_with(scenario, &roles.overrides())?;
            let result = run_scenario(&scenario, plant, out, !*no_plots);
            let wrote_outputs = matches!(result, Ok(_) | Err(CliError::RunFailed { .. }));
            if *animate && wrote_outputs {
                let gif = out.join("animation.gif");
                let frames = crate::plot::animate(out, &gif, 25.0).map_err(CliError::Output)?;
                let line = format!("  wrote {frames} frames into {}\n", gif.display());
                return match result {
                    Ok(text) => Ok(text + &line),
                    Err(CliError::RunFailed {
                        summary,
                        reason,
                        interrupted,
                        dir,
                    }) => Err(CliError::RunFailed {
                        summary: summary + &line,
                        reason,
                        interrupted,
                        dir,
                    }),
                    Err(e) => Err(e),
                };
            }
            result
        }
        Command::Compare { a, b, out } => {
            let c = crate::compare::compare_dirs(a, b).map_err(CliError::Output)?;
            let out = out
                .clone()
                .unwrap_or_else(|| b.parent().map_or_else(|| PathBuf::from("."), PathBuf::from));
            crate::compare::write_comparison(&c, a, b, &out).map_err(CliError::Output)?;
            Ok(format!(
                "{}  wrote comparison.json and overlay figures into {}",
                c.text(),
                out.display()
            ))
        }
        Command::Replay {
            log,
            scenario,
            plant,
            duration,
            out,
            roles,
        } => {
            if !(*duration > 0.0 && duration.is_finite()) {
                return Err(CliError::Argument(format!(
                    "--duration {duration}: give a positive time in seconds"
                )));
            }
            let scenario = Scenario::load_with(scenario, &roles.overrides())?;
            let recorded = crate::log::Log::read_csv(log).map_err(CliError::Output)?;
            let outcome =
                scenario.replay(&recorded, &log.display().to_string(), *plant, *duration)?;
            let out = out.clone().unwrap_or_else(|| {
                log.parent()
                    .unwrap_or(std::path::Path::new("."))
                    .join(format!("replay_{plant}"))
            });
            crate::simulation::write_outputs(&outcome, &out).map_err(CliError::Output)?;
            let mut text = outcome.summary.text();
            text += &format!(
                "  wrote the replay's log.csv, signals.json and summary.json into {}\n",
                out.display()
            );
            finish(&outcome.summary, text, &out)
        }
        Command::Sweep {
            sweep,
            out,
            threads,
            resume,
            shard,
            slurm,
            shards,
        } => sweep_command(sweep, out, *threads, *resume, *shard, *slurm, *shards),
        Command::Animate { dir, out, fps } => {
            let out = out.clone().unwrap_or_else(|| dir.join("animation.gif"));
            let frames = crate::plot::animate(dir, &out, *fps).map_err(CliError::Output)?;
            Ok(format!("wrote {frames} frames into {}", out.display()))
        }
        Command::Plot { dir } => {
            let files = crate::plot::plot_run(dir).map_err(CliError::Output)?;
            Ok(format!(
                "wrote {} figures (PNG and SVG) into {}",
                files.len(),
                dir.display()
            ))
        }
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
            if let Some(kind) = plant {
                return step_on_plant(
                    &description,
                    &model,
                    *kind,
                    torques.as_deref(),
                    nu.as_deref(),
                    (*duration, *dt),
                    out.as_deref(),
                );
            }
            step(
                &model,
                torques.as_deref(),
                nu.as_deref(),
                *duration,
                *dt,
                *every,
            )
        }
    }
}

fn names(d: &Description, joints: &[usize]) -> Vec<String> {
    joints.iter().map(|&j| d.joints[j].name.clone()).collect()
}

fn source(s: &RoleSource) -> String {
    s.to_string()
}

/// The facts `mobman inspect` prints, as JSON.
pub fn inspect(d: &Description) -> Value {
    let model = Model::new(d);
    let mut data = Data::new(&model);
    let r = &d.roles;
    let com = center_of_mass(&model, &mut data, &model.neutral());
    let mimic: Vec<Value> = d
        .joints
        .iter()
        .filter_map(|j| {
            j.mimic.as_ref().map(|m| {
                json!({"joint": j.name, "follows": m.joint, "multiplier": m.multiplier, "offset": m.offset})
            })
        })
        .collect();
    json!({
        "robot": d.robot_name,
        "file": d.source,
        "root_link": d.links[d.root].name,
        "right_wheel": {"joint": d.joints[r.right_wheel.joint].name, "source": source(&r.right_wheel_source)},
        "left_wheel": {"joint": d.joints[r.left_wheel.joint].name, "source": source(&r.left_wheel_source)},
        "wheel_radius": {"value": r.right_wheel.radius, "left": r.left_wheel.radius, "source": source(&r.radius_source)},
        "axle_width": 2.0 * model.half_axle_width(),
        "base_height": if model.base_height.abs() < 1e-12 { 0.0 } else { model.base_height },
        "casters": {"links": r.casters.iter().map(|&l| d.links[l].name.clone()).collect::<Vec<_>>(), "source": source(&r.casters_source)},
        "locked_joints": names(d, &r.locked_joints),
        "arm": names(d, &r.arm),
        "end_effector": {"link": r.end_effector.map(|l| d.links[l].name.clone()), "source": source(&r.end_effector_source)},
        "other_joints": names(d, &r.other_joints),
        "mimic": mimic,
        "coordinates": model.coordinate_names,
        "reduced_coordinates": model.reduced_names,
        "dofs": {"coordinates": model.nv(), "reduced": model.nu()},
        "total_mass": model.total_mass(),
        "center_of_mass": [com.x, com.y, com.z],
        "notes": d.notes,
    })
}

fn inspect_text(v: &Value) -> String {
    let s = |v: &Value| match v {
        Value::String(s) => s.clone(),
        Value::Null => "-".to_string(),
        Value::Array(a) if a.is_empty() => "-".to_string(),
        Value::Array(a) => a
            .iter()
            .map(|x| x.as_str().map_or(x.to_string(), str::to_string))
            .collect::<Vec<_>>()
            .join(", "),
        other => other.to_string(),
    };
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mimic: Vec<String> = v["mimic"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|m| {
                    format!(
                        "{} = {}·{} + {}",
                        s(&m["joint"]),
                        m["multiplier"],
                        s(&m["follows"]),
                        m["offset"]
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let com = &v["center_of_mass"];
    let mut out = String::new();
    out += &format!("robot {} ({})\n", s(&v["robot"]), s(&v["file"]));
    out += &format!("  root link       {}\n", s(&v["root_link"]));
    out += &format!(
        "  right wheel     {}  ({})\n",
        s(&v["right_wheel"]["joint"]),
        s(&v["right_wheel"]["source"])
    );
    out += &format!(
        "  left wheel      {}  ({})\n",
        s(&v["left_wheel"]["joint"]),
        s(&v["left_wheel"]["source"])
    );
    out += &format!(
        "  wheel radius    {:.4} m  ({})\n",
        f(&v["wheel_radius"]["value"]),
        s(&v["wheel_radius"]["source"])
    );
    out += &format!(
        "  axle width      {:.4} m  (d1 = {:.4} m)\n",
        f(&v["axle_width"]),
        0.5 * f(&v["axle_width"])
    );
    out += &format!(
        "  base height     {:.4} m  (root link frame above the ground)\n",
        f(&v["base_height"])
    );
    out += &format!(
        "  casters         {}  ({})\n",
        s(&v["casters"]["links"]),
        s(&v["casters"]["source"])
    );
    out += &format!("  locked joints   {}\n", s(&v["locked_joints"]));
    out += &format!("  arm             {}\n", s(&v["arm"]));
    out += &format!(
        "  end effector    {}  ({})\n",
        s(&v["end_effector"]["link"]),
        s(&v["end_effector"]["source"])
    );
    out += &format!("  other joints    {}\n", s(&v["other_joints"]));
    out += &format!(
        "  mimic           {}\n",
        if mimic.is_empty() {
            "-".to_string()
        } else {
            mimic.join("; ")
        }
    );
    out += &format!(
        "  coordinates     {} : {}\n",
        v["dofs"]["coordinates"],
        s(&v["coordinates"])
    );
    out += &format!(
        "  reduced (ν)     {} : {}\n",
        v["dofs"]["reduced"],
        s(&v["reduced_coordinates"])
    );
    out += &format!("  total mass      {:.4} kg\n", f(&v["total_mass"]));
    out += &format!(
        "  centre of mass  ({:.4}, {:.4}, {:.4}) m  (zero configuration, world frame, root above the origin)\n",
        f(&com[0]),
        f(&com[1]),
        f(&com[2])
    );
    if let Some(notes) = v["notes"].as_array().filter(|n| !n.is_empty()) {
        out += "notes (what loading decided, repaired or could not use)\n";
        for n in notes {
            out += &format!("  - {}\n", s(n));
        }
    }
    out
}

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>()))
            .collect(),
    )
}

fn vector(v: &DVector<f64>) -> Value {
    json!(v.iter().copied().collect::<Vec<_>>())
}

fn sized(what: &str, values: &[f64], names: &[String]) -> Result<DVector<f64>, CliError> {
    if values.len() != names.len() {
        return Err(CliError::Argument(format!(
            "--{what} has {} values, the model needs {}: {}",
            values.len(),
            names.len(),
            names.join(", ")
        )));
    }
    if let Some((i, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(CliError::Argument(format!(
            "--{what}: {} = {x} is not finite",
            names[i]
        )));
    }
    Ok(DVector::from_column_slice(values))
}

/// `mobman dynamics`: the JSON object of the dynamics at one state.
pub fn dynamics(
    model: &Model,
    q: Option<&[f64]>,
    v: Option<&[f64]>,
    nu: Option<&[f64]>,
) -> Result<Value, CliError> {
    let q = match q {
        Some(q) => sized("q", q, &model.coordinate_names)?,
        None => model.neutral(),
    };
    let s = constraint_basis(model, &q);
    let (v, nu) = match (v, nu) {
        (Some(v), _) => {
            let v = sized("v", v, &model.coordinate_names)?;
            let nu = checked_reduced_rates(model, &q, &v)?;
            (v, nu)
        }
        (None, Some(nu)) => {
            let nu = sized("nu", nu, &model.reduced_names)?;
            (&s * &nu, nu)
        }
        (None, None) => (DVector::zeros(model.nv()), DVector::zeros(model.nu())),
    };
    let mut data = Data::new(model);
    let mut reduced = ReducedData::new(model);
    let m = crba(model, &mut data, &q).clone();
    let h = bias(model, &mut data, &q, &v).clone();
    let g = gravity(model, &mut data, &q).clone();
    reduced_dynamics(model, &mut data, &mut reduced, &q, &nu);
    Ok(json!({
        "coordinates": model.coordinate_names,
        "q": vector(&q),
        "v": vector(&v),
        "mass_matrix": rows(&m),
        "bias": vector(&h),
        "gravity": vector(&g),
        "constraint_basis": rows(&s),
        "reduced_coordinates": model.reduced_names,
        "nu": vector(&nu),
        "reduced_mass_matrix": rows(&reduced.mass_matrix),
        "reduced_bias": vector(&reduced.bias),
        "gravity_acceleration": -model.gravity.z,
    }))
}

/// `mobman step`: integrate with constant torques and print a table and the energy balance.
pub fn step(
    model: &Model,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    duration: f64,
    dt: f64,
    every: f64,
) -> Result<String, CliError> {
    let (torques, nu) = step_inputs(model, torques, nu, duration, dt, every)?;
    let rows =
        crate::simulation::open_loop::energy_balance(model, &torques, &nu, duration, dt, every)?;
    let mut out = format!(
        "{} on the analytic (no-slip) plant, dt = {dt} s, torques ({}) = ({})\n",
        model.name,
        model.reduced_names.join(", "),
        torques
            .iter()
            .map(|t| format!("{t}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    out += &format!(
        "{:>8} {:>10} {:>10} {:>10} {:>12} {:>12}\n",
        "t [s]", "x [m]", "y [m]", "yaw [deg]", "energy [J]", "work [J]"
    );
    for r in &rows {
        out += &format!(
            "{:>8.3} {:>10.5} {:>10.5} {:>10.4} {:>12.6} {:>12.6}\n",
            r.time,
            r.x,
            r.y,
            r.yaw.to_degrees(),
            r.energy_change,
            r.work
        );
    }
    if let Some(last) = rows.last() {
        out += &format!(
            "energy change {:.9} J, work of the torques {:.9} J, difference {:.3e} J\n",
            last.energy_change,
            last.work,
            (last.energy_change - last.work).abs()
        );
    }
    Ok(out)
}

/// The checked inputs of `mobman step`: positive times with a step no longer than the run, and
/// the torques and initial rates (zero when not given), one per reduced coordinate.
fn step_inputs(
    model: &Model,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    duration: f64,
    dt: f64,
    every: f64,
) -> Result<(DVector<f64>, DVector<f64>), CliError> {
    for (flag, value) in [("duration", duration), ("dt", dt), ("every", every)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(CliError::Argument(format!(
                "--{flag} {value}: give a positive time in seconds"
            )));
        }
    }
    if dt > duration {
        return Err(CliError::Argument(format!(
            "--dt {dt} is longer than --duration {duration}: the run would have no step; give a \
             step of at most the duration"
        )));
    }
    let values = |flag: &str, given: Option<&[f64]>| match given {
        Some(v) => sized(flag, v, &model.reduced_names),
        None => Ok(DVector::zeros(model.nu())),
    };
    Ok((values("torques", torques)?, values("nu", nu)?))
}

/// `mobman step --plant`: constant torques on any plant, open loop, from rest at the zero
/// configuration (or with reduced rates `nu`), with the outputs of a run in `out`.
fn step_on_plant(
    description: &Description,
    model: &Model,
    kind: PlantKind,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    (duration, dt): (f64, f64),
    out: Option<&std::path::Path>,
) -> Result<String, CliError> {
    let (torques, nu) = step_inputs(model, torques, nu, duration, dt, dt)?;
    let q0 = model.neutral();
    let setup = crate::plant::PlantSetup::new(description, model, &q0, &nu, dt);
    let mut plant =
        crate::plant::build_plant(kind, &setup, &crate::plant::PlantSettings::default())?;
    // The torques held from t = 0: a one-row history replayed.
    let mut history = crate::log::Log {
        columns: vec!["t".to_string()],
        rows: vec![vec![0.0]],
    };
    for (name, tau) in model.reduced_names.iter().zip(torques.iter()) {
        history.columns.push(format!("tau_{name}"));
        history.rows[0].push(*tau);
    }
    let mut controller =
        crate::controller::Replay::from_log(&history, &model.reduced_names, "--torques")
            .map_err(CliError::Argument)?;
    let mut config = crate::simulation::RunConfig::new("step", model, duration);
    config.plant_label = crate::plant::PlantSettings::default().label(kind);
    config.progress = true;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Output(format!("{}: {e}", dir.display())))?;
        config.stream = Some(dir.join("log.csv"));
    }
    let outcome = crate::simulation::run(
        plant.as_mut(),
        &mut controller,
        &crate::trajectory::Trajectory::default(),
        &config,
    );
    let q = plant.sense().q;
    let mut text = outcome.summary.text();
    text += &format!(
        "  platform at x = {:.5} m, y = {:.5} m, yaw = {:.4}° after {:.3} s\n",
        q[0],
        q[1],
        q[2].to_degrees(),
        plant.time()
    );
    if let Some(dir) = out {
        crate::simulation::write_outputs(&outcome, dir).map_err(CliError::Output)?;
        let record = crate::simulation::RunRecord::of(&outcome, dir)
            .map_err(|e| CliError::Output(e.to_string()))?;
        let files = crate::plot::plot_record(&record).map_err(CliError::Output)?;
        text += &format!(
            "  wrote log.csv, signals.json, summary.json and {} figures into {}\n",
            files.len(),
            dir.display()
        );
    }
    finish(
        &outcome.summary,
        text,
        out.unwrap_or(std::path::Path::new(".")),
    )
}

/// `mobman run`: one plant into `out`, or several into `out/<plant>`, each compared with the
/// first (into `out` for two plants, `out/<first>_vs_<other>` for more).
fn run_scenario(
    scenario: &Scenario,
    plants: &[PlantKind],
    out: &std::path::Path,
    plots: bool,
) -> Result<String, CliError> {
    let mut plants = plants.to_vec();
    plants.dedup();
    if let [plant] = plants.as_slice() {
        let outcome = scenario.run_into(*plant, true, out)?;
        crate::simulation::write_outputs(&outcome, out).map_err(CliError::Output)?;
        let mut text = outcome.summary.text();
        if plots {
            let record = crate::simulation::RunRecord::of(&outcome, out)
                .map_err(|e| CliError::Output(e.to_string()))?;
            let files = crate::plot::plot_record(&record).map_err(CliError::Output)?;
            text += &format!(
                "  wrote log.csv, signals.json, summary.json and {} figures into {}\n",
                files.len(),
                out.display()
            );
        } else {
            text += &format!(
                "  wrote log.csv, signals.json and summary.json into {}\n",
                out.display()
            );
        }
        return finish(&outcome.summary, text, out);
    }
    let first = plants.first().copied().unwrap_or(PlantKind::Analytic);
    let cases: Vec<Case> = plants
        .iter()
        .map(|&p| Case {
            label: scenario.config.plant_settings().label(p),
            scenario,
            plant: p,
            dir: out.join(p.name()),
            comparison_dir: if plants.len() == 2 {
                out.to_path_buf()
            } else {
                out.join(format!("{first}_vs_{p}"))
            },
        })
        .collect();
    let results = run_cases(&cases, plots, true)?;
    let mut text = String::new();
    for r in &results {
        text += &r.outcome.summary.text();
    }
    for (r, case) in results.iter().zip(&cases) {
        if let Some(c) = &r.comparison {
            text += &c.text();
            text += &format!(
                "  wrote the comparison (comparison.json and overlay figures) into {}\n",
                case.comparison_dir.display()
            );
        }
    }
    text += "\n";
    text += &cases_table(&results);
    let failures: Vec<&crate::simulation::RunFailure> = results
        .iter()
        .filter_map(|r| r.outcome.summary.failure.as_ref())
        .collect();
    if failures.is_empty() {
        return Ok(text);
    }
    let reasons: Vec<String> = results
        .iter()
        .filter_map(|r| {
            let s = &r.outcome.summary;
            s.failure.as_ref().map(|f| format!("{}: {f}", s.plant))
        })
        .collect();
    Err(CliError::RunFailed {
        summary: text,
        reason: reasons.join("; "),
        interrupted: failures.iter().any(|f| f.is_interruption()),
        dir: out.display().to_string(),
    })
}

/// `mobman sweep`: run (all or one shard), merge shards, or write Slurm scripts.
fn sweep_command(
    paths: &[PathBuf],
    out: &std::path::Path,
    threads: usize,
    resume: bool,
    shard: Option<crate::sweep::Shard>,
    slurm: bool,
    shards: usize,
) -> Result<String, CliError> {
    let output = CliError::Sweep;
    if paths.first().is_some_and(|p| p.as_os_str() == "merge") {
        let rows = crate::sweep::merge(&paths[1..], out).map_err(output)?;
        return Ok(sweep_text(&rows, out));
    }
    let [file] = paths else {
        return Err(CliError::Argument(
            "give one sweep file, or `merge` and the shard folders".to_string(),
        ));
    };
    let loaded = crate::sweep::Sweep::load(file).map_err(output)?;
    if slurm {
        if shards == 0 {
            return Err(CliError::Argument(
                "--shards 0: give at least one shard".into(),
            ));
        }
        let mobman = std::env::current_exe().map_err(|e| CliError::Output(e.to_string()))?;
        let dir = crate::sweep::slurm_scripts(file, out, shards, &mobman).map_err(output)?;
        return Ok(format!(
            "wrote array.sh ({shards} tasks, one shard each), merge.sh and submit.sh into {}; \
             submit with `bash {}/submit.sh`",
            dir.display(),
            dir.display()
        ));
    }
    let rows =
        crate::sweep::run_sweep_with(&loaded, out, threads, true, resume, shard).map_err(output)?;
    Ok(sweep_text(&rows, out))
}

/// The rows of a sweep as a short table.
fn sweep_text(rows: &[crate::sweep::Row], out: &std::path::Path) -> String {
    let mut text = format!(
        "{:>5} {:<8} {:>6} {:>6} {:>8} {:<17} {:>10} {:>12} {:>12} {:>10}\n",
        "run",
        "plant",
        "μ",
        "speed",
        "payload",
        "platform",
        "rms [mm]",
        "settle [s]",
        "platform [mm]",
        "slip [m/s]"
    );
    let mm = |x: Option<f64>| x.map_or(f64::NAN, |x| x * 1e3);
    let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    for r in rows {
        let v = &r.variation;
        let m = &r.metrics;
        text += &format!(
            "{:>5} {:<8} {:>6} {:>6} {:>8} {:<17} {:>10.3} {:>12.3} {:>12.3} {:>10.2e}\n",
            v.index,
            v.plant.name(),
            v.mu.map_or("-".to_string(), |x| x.to_string()),
            v.speed,
            v.payload,
            v.platform.map_or("-", |p| p.name()),
            mm(m.rms_error),
            nan(m.convergence_time_10mm),
            mm(m.platform_tracking_rms),
            nan(m.slip_rms)
        );
        if let Some(f) = &r.failure {
            text += &format!("      stopped early ({}): {}\n", f.kind, f.message);
        }
    }
    let failed = rows.iter().filter(|r| r.failure.is_some()).count();
    text += &format!(
        "{} runs ({failed} stopped early); wrote sweep.csv (and, for a whole sweep, sweep.png/svg) into {}\n",
        rows.len(),
        out.display()
    );
    text
}

/// The printed text of a run, or the error that says why it stopped early (after its outputs
/// were written).
fn finish(summary: &Summary, text: String, out: &std::path::Path) -> Result<String, CliError> {
    match &summary.failure {
        Some(failure) => Err(CliError::RunFailed {
            summary: text,
            reason: failure.to_string(),
            interrupted: failure.is_interruption(),
            dir: out.display().to_string(),
        }),
        None => Ok(text),
    }
}
