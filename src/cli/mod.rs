//! The `mobman` command line: `inspect`, `dynamics` and `step`.

use crate::description::roles::Named;
use crate::description::{Description, RoleOverrides, RoleSource};
use crate::model::{bias, center_of_mass, crba, gravity, Data, Model};
use crate::nonholonomic::{
    constraint_basis, constraint_matrix, reduced_dynamics, reduced_from_velocity, ReducedData,
};
use crate::plant::Analytic;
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
    /// Print M(q), h(q, v), g(q), S(q) and the reduced dynamics at one state as one JSON object.
    Dynamics {
        /// The URDF file.
        urdf: PathBuf,
        /// Generalized coordinates, comma-separated in `inspect`'s order (default: all zero).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        q: Option<Vec<f64>>,
        /// Full velocities (must satisfy the rolling constraint).
        #[arg(
            long,
            value_delimiter = ',',
            allow_negative_numbers = true,
            conflicts_with = "nu"
        )]
        v: Option<Vec<f64>>,
        /// Reduced rates ν (right wheel, left wheel, arm joints, other joints).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        nu: Option<Vec<f64>>,
        /// Gravity, m/s² along −z.
        #[arg(long, default_value_t = crate::model::STANDARD_GRAVITY)]
        gravity: f64,
        /// Roles named on the command line.
        #[command(flatten)]
        roles: RoleArgs,
    },
    /// Run a scenario file: writes log.csv, summary.json and the report's figures into --out.
    Run {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// Which plant to drive.
        #[arg(long, default_value = "analytic")]
        plant: String,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the figures.
        #[arg(long)]
        no_plots: bool,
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
        /// The scenario the log was recorded with.
        #[arg(long)]
        scenario: PathBuf,
        /// Which plant.
        #[arg(long, default_value = "rapier")]
        plant: String,
        /// Seconds to replay.
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Output folder.
        #[arg(long, default_value = "out/replay")]
        out: PathBuf,
    },
    /// Redraw the figures of a run folder from its log.csv and summary.json.
    Plot {
        /// The run folder.
        dir: PathBuf,
    },
    /// Integrate the analytic (no-slip) plant with constant torques and print the trajectory
    /// and the energy balance.
    Step {
        /// The URDF file.
        urdf: PathBuf,
        /// Torques on the reduced coordinates (right wheel, left wheel, arm joints, …), N m.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        torques: Option<Vec<f64>>,
        /// Initial reduced rates ν.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        nu: Option<Vec<f64>>,
        /// Simulated time, s.
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Integration step, s.
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// Print a row every this many seconds.
        #[arg(long, default_value_t = 0.25)]
        every: f64,
        /// Gravity, m/s² along −z.
        #[arg(long, default_value_t = crate::model::STANDARD_GRAVITY)]
        gravity: f64,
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
    #[arg(long)]
    pub wheel_radius: Option<f64>,
    /// The end-effector link.
    #[arg(long)]
    pub end_effector: Option<String>,
    /// The caster links, comma-separated (`--casters ""` for none).
    #[arg(long, value_delimiter = ',')]
    pub casters: Option<Vec<String>>,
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
        }
    }
}

/// An error of the command line, already worded for the user.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The description could not be loaded.
    #[error(transparent)]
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
    /// A run stopped early (its outputs were written).
    #[error(
        "{summary}\nerror: the run stopped early: {reason}\n(the log up to that point is in {dir})"
    )]
    RunFailed {
        /// The printed summary.
        summary: String,
        /// Why.
        reason: String,
        /// The output folder.
        dir: String,
    },
    /// Writing outputs failed.
    #[error("{0}")]
    Output(String),
}

/// Runs a parsed command line, returning what to print on standard output.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    match &cli.command {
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
        } => run_scenario(scenario, plant, out, !*no_plots),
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
        } => {
            let scenario = crate::simulation::Scenario::load(scenario)?;
            let recorded = crate::simulation::Log::read_csv(log).map_err(CliError::Output)?;
            let outcome = crate::simulation::replay(
                &scenario,
                &recorded,
                &log.display().to_string(),
                plant,
                *duration,
            )?;
            crate::simulation::write_outputs(&outcome, out).map_err(CliError::Output)?;
            let mut text = summary_text(&outcome.summary);
            text += &format!(
                "  wrote the replay's log.csv and summary.json into {}\n",
                out.display()
            );
            finish(&outcome, text, out)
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
            roles,
        } => {
            let description = Description::from_urdf_file_with(urdf, &roles.overrides())?;
            let model = Model::with_gravity(&description, *gravity);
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
        "right_wheel": {"joint": d.joints[r.right_wheel.joint].name, "source": source(&r.wheels_source)},
        "left_wheel": {"joint": d.joints[r.left_wheel.joint].name, "source": source(&r.wheels_source)},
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
            let nu = reduced_from_velocity(model, &v);
            let residual = &v - &s * &nu;
            let worst = residual.abs().max();
            if worst > 1e-9 * v.abs().max().max(1.0) {
                let a = constraint_matrix(model, &q) * &v;
                let (i, _) = residual.iter().enumerate().fold((0, 0.0), |b, (i, x)| {
                    if x.abs() > b.1 {
                        (i, x.abs())
                    } else {
                        b
                    }
                });
                return Err(CliError::Argument(format!(
                    "--v does not satisfy the rolling constraint: A(q) v = ({:.3e}, {:.3e}, {:.3e}) \
                     (lateral, right wheel, left wheel; m/s), and {} differs by {:.3e} from the \
                     velocity the wheel and joint rates allow; give --nu instead, or v = S(q) ν",
                    a[0], a[1], a[2], model.coordinate_names[i], residual[i]
                )));
            }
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
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(CliError::Argument(format!(
            "--duration must be positive, not {duration}"
        )));
    }
    let torques = match torques {
        Some(t) => sized("torques", t, &model.reduced_names)?,
        None => DVector::zeros(model.nu()),
    };
    let nu = match nu {
        Some(n) => sized("nu", n, &model.reduced_names)?,
        None => DVector::zeros(model.nu()),
    };
    let mut plant = Analytic::new(model.clone(), model.neutral(), nu, dt)?;
    plant.set_torques(torques.as_slice())?;
    let steps = (duration / dt).round() as usize;
    let every_steps = ((every / dt).round() as usize).max(1);
    let e0 = plant.energy();
    let mut work = 0.0;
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
    let row = |plant: &mut Analytic, work: f64| {
        let q = plant.q().clone();
        format!(
            "{:>8.3} {:>10.5} {:>10.5} {:>10.4} {:>12.6} {:>12.6}\n",
            plant.time(),
            q[0],
            q[1],
            q[2].to_degrees(),
            plant.energy() - e0,
            work
        )
    };
    out += &row(&mut plant, 0.0);
    for k in 1..=steps {
        let before: Vec<f64> = model
            .reduced_coordinates
            .iter()
            .map(|&c| plant.q()[c])
            .collect();
        plant.step()?;
        for (i, &c) in model.reduced_coordinates.iter().enumerate() {
            work += torques[i] * (plant.q()[c] - before[i]);
        }
        if k % every_steps == 0 || k == steps {
            out += &row(&mut plant, work);
        }
    }
    let change = plant.energy() - e0;
    out += &format!(
        "energy change {change:.9} J, work of the torques {work:.9} J, difference {:.3e} J\n",
        (change - work).abs()
    );
    Ok(out)
}

/// A short printed summary of a run.
pub fn summary_text(summary: &crate::simulation::Summary) -> String {
    let mm = |x: f64| format!("{:.3} mm", x * 1e3);
    let mut out = format!(
        "{} on the {} plant: {:.3} s, {} control steps\n",
        summary.scenario, summary.plant, summary.duration, summary.control_steps
    );
    out += &format!(
        "  end-effector error: rms {} (x {}, y {}, z {}), max {}, final {}\n",
        mm(summary.rms_error),
        mm(summary.rms_error_xyz[0]),
        mm(summary.rms_error_xyz[1]),
        mm(summary.rms_error_xyz[2]),
        mm(summary.max_error),
        mm(summary.final_error)
    );
    out += &format!(
        "  below 1 mm from t = {}\n",
        summary
            .convergence_time_1mm
            .map_or("never".to_string(), |t| format!("{t:.3} s"))
    );
    let torques: Vec<String> = summary
        .max_torque
        .iter()
        .map(|(k, v)| format!("{k} {v:.2}"))
        .collect();
    out += &format!("  max |torque| [N m]: {}\n", torques.join(", "));
    out
}

fn run_scenario(
    path: &std::path::Path,
    plant: &str,
    out: &std::path::Path,
    plots: bool,
) -> Result<String, CliError> {
    let scenario = crate::simulation::Scenario::load(path)?;
    let plants: Vec<&str> = plant
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    if let Some(bad) = plants.iter().find(|p| !["analytic", "rapier"].contains(p)) {
        return Err(CliError::Argument(format!(
            "--plant {bad}: unknown plant; the plants are analytic and rapier"
        )));
    }
    if plants.len() > 1 {
        let mut text = String::new();
        let mut dirs = Vec::new();
        let mut failures = Vec::new();
        for p in &plants {
            let dir = out.join(p);
            match run_scenario(path, p, &dir, plots) {
                Ok(t) => text += &t,
                Err(CliError::RunFailed {
                    summary, reason, ..
                }) => {
                    text += &summary;
                    failures.push(format!("{p}: {reason}"));
                }
                Err(e) => return Err(e),
            }
            dirs.push(dir);
        }
        let comparison =
            crate::compare::compare_dirs(&dirs[0], &dirs[1]).map_err(CliError::Output)?;
        text += &comparison.text();
        crate::compare::write_comparison(&comparison, &dirs[0], &dirs[1], out)
            .map_err(CliError::Output)?;
        text += &format!(
            "  wrote the comparison (comparison.json and overlay figures) into {}\n",
            out.display()
        );
        if !failures.is_empty() {
            return Err(CliError::RunFailed {
                summary: text,
                reason: failures.join("; "),
                dir: out.display().to_string(),
            });
        }
        return Ok(text);
    }
    let outcome = crate::simulation::run_on(
        &scenario,
        plants.first().copied().unwrap_or("analytic"),
        true,
    )?;
    crate::simulation::write_outputs(&outcome, out).map_err(CliError::Output)?;
    let mut text = summary_text(&outcome.summary);
    if plots {
        let files = crate::plot::plot_run(out).map_err(CliError::Output)?;
        text += &format!(
            "  wrote log.csv, summary.json and {} figures into {}\n",
            files.len(),
            out.display()
        );
    } else {
        text += &format!("  wrote log.csv and summary.json into {}\n", out.display());
    }
    finish(&outcome, text, out)
}

/// The printed text of a run, or the error that says why it stopped early (after its outputs
/// were written).
fn finish(
    outcome: &crate::simulation::RunOutcome,
    text: String,
    out: &std::path::Path,
) -> Result<String, CliError> {
    match &outcome.summary.failure {
        Some(reason) => Err(CliError::RunFailed {
            summary: text,
            reason: reason.clone(),
            dir: out.display().to_string(),
        }),
        None => Ok(text),
    }
}
