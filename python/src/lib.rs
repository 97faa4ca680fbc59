//! The native part of mobman's Python package: thin PyO3 wrappers of the library's own types.
//! Every number comes from the library's code path that the command line uses (`inspect`,
//! `check`, `pose`, `dynamics`, `run`, `compare`, `sweep`), so Python and the command line
//! cannot disagree; reports cross as JSON text (parsed by `mobman/__init__.py`), arrays as
//! NumPy arrays. The Python-facing API, with its documentation, is `mobman/__init__.py`.

use mobman::controller::Controller;
use mobman::description::roles::{RoleOrigin, RoleTable};
use mobman::description::Description;
use mobman::log::{RowSink, Schema, SchemaBuilder};
use mobman::model::Model;
use mobman::plant::PlantKind;
use mobman::reports::{evaluate, Rates};
use mobman::sensing::Sensed;
use mobman::simulation::batch::{Batch, BatchError, BatchMember};
use mobman::simulation::stepper::Stepper;
use mobman::simulation::{task_point, RunFailure, RunOutcome, Scenario};
use nalgebra::{DMatrix, DVector};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

pyo3::create_exception!(mobman, Error, PyException, "Every error mobman raises.");
pyo3::create_exception!(
    mobman,
    RobotError,
    Error,
    "A URDF (or its sidecar, meshes, xacro) that cannot be loaded as a mobile manipulator."
);
pyo3::create_exception!(
    mobman,
    ScenarioError,
    Error,
    "A scenario file (or an override) that does not load: a typo, a value out of range."
);
pyo3::create_exception!(
    mobman,
    PlantError,
    Error,
    "A plant that refuses its setup or fails to step (its model's limits, a divergence)."
);
pyo3::create_exception!(
    mobman,
    ArgumentError,
    Error,
    "An argument of the wrong size, or not finite (a configuration, rates, torques)."
);
pyo3::create_exception!(
    mobman,
    RunStopped,
    Error,
    "A simulation that stopped: the torques passed a limit, the state diverged, or the model \
     monitor found the plant outside its model (its `failure` says which, typed)."
);

fn robot_error(e: impl std::fmt::Display) -> PyErr {
    RobotError::new_err(e.to_string())
}

fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

fn plant_error(e: impl std::fmt::Display) -> PyErr {
    PlantError::new_err(e.to_string())
}

fn argument_error(e: impl std::fmt::Display) -> PyErr {
    ArgumentError::new_err(e.to_string())
}

fn file_error(e: impl std::fmt::Display) -> PyErr {
    Error::new_err(e.to_string())
}

fn json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(file_error)
}

/// A stopped run as a Python exception carrying its failure (JSON, `summary.json`'s form).
fn stopped(py: Python<'_>, failure: &RunFailure) -> PyErr {
    let err = RunStopped::new_err(failure.to_string());
    if let Ok(text) = serde_json::to_string(failure) {
        let _ = err.value(py).setattr("failure_json", text);
    }
    err
}

fn plant_kind(name: &str) -> PyResult<PlantKind> {
    PlantKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            let names: Vec<String> = PlantKind::ALL
                .iter()
                .map(|k| format!("\"{}\"", k.name()))
                .collect();
            argument_error(format!(
                "plant '{name}' is not one of mobman's plants: give {}",
                names.join(", ")
            ))
        })
}

fn vector<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    // nalgebra is column-major; NumPy's default is row-major.
    let t = m.transpose();
    PyArray1::from_slice(py, t.as_slice()).reshape([m.nrows(), m.ncols()])
}

/// A vector of `names.len()` finite values named `what`, from a NumPy array or a sequence.
fn sized(what: &str, value: &Bound<'_, PyAny>, names: &[String]) -> PyResult<DVector<f64>> {
    // A complex array would be cut to its real parts by float(): refused, not truncated.
    let complex = value
        .getattr("dtype")
        .and_then(|d| d.getattr("kind"))
        .and_then(|k| k.extract::<String>())
        .is_ok_and(|k| k == "c")
        || value.is_instance_of::<pyo3::types::PyComplex>();
    if complex {
        return Err(argument_error(format!(
            "{what}: give {} real numbers; a complex array would lose its imaginary parts",
            names.len()
        )));
    }
    let values: Vec<f64> = match value.extract::<PyReadonlyArray1<'_, f64>>() {
        // A strided view (a[::2], a column of a 2-D array) is read element by element.
        Ok(a) => a
            .as_slice()
            .map_or_else(|_| a.as_array().iter().copied().collect(), <[f64]>::to_vec),
        Err(_) => value.extract::<Vec<f64>>().map_err(|_| {
            argument_error(format!(
                "{what}: give {} numbers (a sequence or a 1-D float array)",
                names.len()
            ))
        })?,
    };
    if values.len() != names.len() {
        return Err(argument_error(format!(
            "{what} has {} values, the model needs {}: {}",
            values.len(),
            names.len(),
            names.join(", ")
        )));
    }
    if let Some((i, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(argument_error(format!(
            "{what}: {} = {x} is not finite",
            names[i]
        )));
    }
    Ok(DVector::from_vec(values))
}

/// Roles from a JSON object with the keys of a sidecar's `[roles]` table.
fn role_table(roles_json: Option<&str>) -> PyResult<RoleTable> {
    match roles_json {
        None => Ok(RoleTable::default()),
        Some(text) => serde_json::from_str(text).map_err(|e| {
            robot_error(format!(
                "roles: {e} (the keys are a sidecar's [roles]: right_wheel, left_wheel, \
                 wheel_radius, end_effector, casters, supports, repair_inertia, package_path, \
                 xacro_args)"
            ))
        }),
    }
}

/// A robot loaded from a URDF, with its model.
#[pyclass(module = "mobman._native", name = "Robot")]
struct NativeRobot {
    description: Description,
    model: Model,
}

#[pymethods]
impl NativeRobot {
    #[new]
    #[pyo3(signature = (urdf, roles_json=None, gravity=mobman::model::STANDARD_GRAVITY))]
    fn new(urdf: PathBuf, roles_json: Option<&str>, gravity: f64) -> PyResult<Self> {
        if !(gravity.is_finite() && gravity >= 0.0) {
            return Err(argument_error(format!(
                "gravity = {gravity}: give a non-negative acceleration in m/s²"
            )));
        }
        guarded(|| {
            let table = role_table(roles_json)?;
            let overrides = table.overrides(&RoleOrigin::Caller("Python roles".into()));
            let description =
                Description::from_urdf_file_with(&urdf, &overrides).map_err(robot_error)?;
            let model = Model::with_gravity(&description, gravity);
            Ok(Self { description, model })
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.description.robot_name.clone()
    }

    #[getter]
    fn file(&self) -> String {
        self.description.source.clone()
    }

    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.model.coordinate_names.clone()
    }

    #[getter]
    fn reduced_coordinates(&self) -> Vec<String> {
        self.model.reduced_names.clone()
    }

    #[getter]
    fn gravity(&self) -> f64 {
        -self.model.gravity.z
    }

    /// `K`: the platform's velocity `(v_x, v_y, ω)` in its own frame per unit wheel rates
    /// `(φ'_right, φ'_left)`, the rolling constraints solved for this robot's wheels.
    fn base_from_wheels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = &self.model.base_from_wheels;
        let m = DMatrix::from_iterator(3, 2, k.iter().copied());
        matrix(py, &m)
    }

    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.model.neutral())
    }

    fn inspect_json(&self) -> PyResult<String> {
        json(&mobman::reports::InspectReport::of(&self.description))
    }

    fn check_json(&self) -> PyResult<String> {
        json(&mobman::check::check(&self.description))
    }

    #[pyo3(signature = (q=None))]
    fn pose_json(&self, q: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        let q = match q {
            Some(q) => sized("q", q, &self.model.coordinate_names)?,
            None => self.model.neutral(),
        };
        json(&mobman::reports::PoseReport::of(&self.model, &q))
    }

    /// `M(q)`, `h(q, v)`, `g(q)`, `S(q)` and the reduced model, as `mobman dynamics` computes
    /// them (`v` the full rates, or `nu` the reduced ones; none: at rest).
    #[pyo3(signature = (q=None, v=None, nu=None))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        v: Option<&Bound<'py, PyAny>>,
        nu: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = &self.model;
        let q = match q {
            Some(q) => sized("q", q, &model.coordinate_names)?,
            None => model.neutral(),
        };
        let rates = match (v, nu) {
            (Some(_), Some(_)) => return Err(argument_error("give v or nu, not both")),
            (Some(v), None) => Rates::Full(sized("v", v, &model.coordinate_names)?),
            (None, Some(nu)) => Rates::Reduced(sized("nu", nu, &model.reduced_names)?),
            (None, None) => Rates::Rest,
        };
        let d = evaluate(model, q, rates).map_err(argument_error)?;
        let out = PyDict::new(py);
        out.set_item("q", vector(py, &d.q))?;
        out.set_item("v", vector(py, &d.v))?;
        out.set_item("nu", vector(py, &d.nu))?;
        out.set_item("mass_matrix", matrix(py, &d.mass_matrix)?)?;
        out.set_item("bias", vector(py, &d.bias))?;
        out.set_item("gravity", vector(py, &d.gravity))?;
        out.set_item("constraint_basis", matrix(py, &d.constraint_basis)?)?;
        out.set_item("reduced_mass_matrix", matrix(py, &d.reduced_mass_matrix)?)?;
        out.set_item("reduced_bias", vector(py, &d.reduced_bias))?;
        Ok(out)
    }
}

/// A Python override value as TOML: a bool, an int, a float (inf and nan too), a string, or a
/// list or dict of them; nested at most [`MAX_OVERRIDE_DEPTH`] deep (checked here, before the
/// recursion could exhaust the stack).
fn toml_of(key: &str, value: &Bound<'_, PyAny>, depth: usize) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
    if depth > MAX_OVERRIDE_DEPTH {
        return Err(scenario_error(format!(
            "override '{}' nests deeper than {MAX_OVERRIDE_DEPTH} levels: a scenario's tables \
             are a few levels deep",
            key.chars().take(40).collect::<String>()
        )));
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(match value.extract::<i64>() {
            Ok(i) => toml::Value::Integer(i),
            Err(_) => toml::Value::Float(value.extract()?),
        });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value.try_iter()?;
        let values = items
            .map(|item| toml_of(key, &item?, depth + 1))
            .collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(values));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            table.insert(k.str()?.to_string(), toml_of(key, &v, depth + 1)?);
        }
        return Ok(toml::Value::Table(table));
    }
    Err(scenario_error(format!(
        "override {key} = {}: give a number, a string, a boolean or a list or table of them",
        value
            .repr()
            .map_or_else(|_| "?".to_string(), |r| r.to_string())
    )))
}

/// The deepest an override may nest (the library's bound).
const MAX_OVERRIDE_DEPTH: usize = mobman::simulation::overrides::MAX_OVERRIDE_DEPTH;

/// A loaded, checked scenario.
#[pyclass(module = "mobman._native", name = "Scenario")]
struct NativeScenario {
    scenario: Scenario,
    text: String,
}

impl NativeScenario {
    /// Loads `path` with `overrides` (key → value) set by the library's own override function,
    /// the one `mobman run --set` uses.
    fn load_checked(path: &Path, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut list = Vec::new();
        for (key, value) in overrides.into_iter().flat_map(|d| d.iter()) {
            let key = key.str()?.to_string();
            let value = toml_of(&key, &value, 1)?;
            list.push(mobman::simulation::Override { key, value });
        }
        let (scenario, text) =
            Scenario::load_overridden(path, &Default::default(), &list).map_err(scenario_error)?;
        Ok(Self { scenario, text })
    }
}

#[pymethods]
impl NativeScenario {
    /// Loads `path` with `overrides` (a dict of key → value; see `load_checked`).
    #[staticmethod]
    #[pyo3(signature = (path, overrides=None))]
    fn load(path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        guarded(|| Self::load_checked(&path, overrides))
    }

    /// The deprecated keys the file gives, each a sentence saying what to write instead.
    #[getter]
    fn deprecations(&self) -> Vec<String> {
        let notes = &self.scenario.config.deprecations;
        notes.iter().map(ToString::to_string).collect()
    }

    #[getter]
    fn name(&self) -> String {
        self.scenario.config.name.clone()
    }

    #[getter]
    fn file(&self) -> String {
        self.scenario.file.clone()
    }

    /// The scenario's text, overrides applied.
    #[getter]
    fn text(&self) -> String {
        self.text.clone()
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.config.simulation.duration
    }

    #[getter]
    fn control_period(&self) -> f64 {
        self.scenario.timing.control_period()
    }

    #[getter]
    fn plant_step(&self) -> f64 {
        self.scenario.timing.plant_step()
    }

    #[getter]
    fn controller_kind(&self) -> &'static str {
        self.scenario.config.controller.kind()
    }

    /// The robot the plants simulate (the scenario's URDF and roles, its gravity).
    fn robot(&self) -> NativeRobot {
        NativeRobot {
            description: self.scenario.description.clone(),
            model: self.scenario.plant_model.clone(),
        }
    }

    fn initial<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        (
            vector(py, &self.scenario.q0),
            vector(py, &self.scenario.nu0),
        )
    }
}

/// A finished run: its log, schema and summary.
#[pyclass(module = "mobman._native", name = "Run")]
struct NativeRun {
    outcome: RunOutcome,
    plant: PlantKind,
    scenario: Scenario,
}

#[pymethods]
impl NativeRun {
    #[getter]
    fn plant(&self) -> String {
        self.plant.name().to_string()
    }

    #[getter]
    fn columns(&self) -> Vec<String> {
        self.outcome.log.columns.clone()
    }

    /// The log as one (rows × columns) array.
    fn log_array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let log = &self.outcome.log;
        let flat: Vec<f64> = log.rows.iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([log.rows.len(), log.columns.len()])
    }

    fn signals_json(&self) -> PyResult<String> {
        json(&self.outcome.schema)
    }

    fn summary_json(&self) -> PyResult<String> {
        json(&self.outcome.summary)
    }

    /// Why the run stopped early, in words (none: it ran to its end).
    fn failure_text(&self) -> Option<String> {
        self.outcome.summary.failure.as_ref().map(|f| f.to_string())
    }

    fn summary_text(&self) -> String {
        self.outcome.summary.text()
    }

    /// Writes what `mobman run` writes into `dir` (`log.csv`, `signals.json`, `summary.json`,
    /// with `parquet` also `log.parquet`, and with `plots` the figures); returns the figures.
    #[pyo3(signature = (dir, plots=true, parquet=false))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        plots: bool,
        parquet: bool,
    ) -> PyResult<Vec<String>> {
        py.detach(|| {
            mobman::simulation::write_outputs(&self.outcome, &dir).map_err(file_error)?;
            if parquet {
                let path = dir.join(mobman::log::parquet::LOG_PARQUET);
                (self.outcome.log)
                    .write_parquet(&path, &self.outcome.schema)
                    .map_err(file_error)?;
            }
            if !plots {
                return Ok(Vec::new());
            }
            let record =
                mobman::simulation::RunRecord::of(&self.outcome, &dir).map_err(file_error)?;
            let files = mobman::plot::plot_record(&record).map_err(file_error)?;
            Ok(files.iter().map(|f| f.display().to_string()).collect())
        })
    }

    #[getter]
    fn scenario(&self) -> NativeScenario {
        NativeScenario {
            scenario: self.scenario.clone(),
            text: String::new(),
        }
    }
}

/// Runs `work` on its own thread with the GIL released, watching for Python's signals: on
/// Ctrl-C (any signal handler that raises) it asks the run to stop at its next step, as the
/// command line's handler does, waits for it and returns the exception with what `work`
/// returned (its log up to the stop).
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send + 'static,
) -> (PyResult<T>, Option<PyErr>) {
    use mobman::simulation::interrupt;
    use std::sync::mpsc;
    interrupt::clear();
    let (sender, receiver) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        // A panic of the work (a bug) is caught here and raised as mobman.Error, never as a
        // PanicException. The receiver outlives the loop below; a send cannot fail while it
        // waits.
        let _ = sender.send(mobman::safety::guard::catch(work));
    });
    let mut raised = None;
    let mut receiver = receiver;
    let value = loop {
        // Back as soon as the work is done; every 10 ms otherwise, to look at the signals.
        let (received, back) = py.detach(move || {
            let received = receiver.recv_timeout(std::time::Duration::from_millis(10));
            (received, receiver)
        });
        receiver = back;
        match received {
            Ok(value) => break value.map_err(|panic| internal(&panic.message)),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if raised.is_none() {
                    if let Err(e) = py.check_signals() {
                        interrupt::request_stop();
                        raised = Some(e);
                    }
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                break Err(internal("the worker thread ended without a result"));
            }
        }
    };
    let _ = handle.join();
    interrupt::clear();
    (value, raised)
}

/// A panic inside mobman (a bug, never the input's fault) as a `mobman.Error`.
fn internal(message: &str) -> PyErr {
    Error::new_err(format!(
        "internal error in mobman (a bug; please report it with the input that caused it): \
         {message}"
    ))
}

/// Runs `f` with a panic turned into a `mobman.Error` (the boundary of the calls that read
/// files: URDFs, meshes, scenarios).
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    mobman::safety::guard::catch(f).unwrap_or_else(|panic| Err(internal(&panic.message)))
}

/// Runs `scenario` on `plant` (the GIL released meanwhile; Ctrl-C stops it at its next step and
/// raises `KeyboardInterrupt` with the run so far as its `run`).
#[pyfunction]
#[pyo3(signature = (scenario, plant, allow_large = false))]
fn run(
    py: Python<'_>,
    scenario: &NativeScenario,
    plant: &str,
    allow_large: bool,
) -> PyResult<NativeRun> {
    let kind = plant_kind(plant)?;
    let mut s = scenario.scenario.clone();
    s.allow_large = allow_large;
    let (outcome, raised) =
        interruptible(py, move || s.run(kind, false).map_err(|e| e.to_string()));
    let outcome = outcome?.map_err(scenario_error)?;
    let run = NativeRun {
        outcome,
        plant: kind,
        scenario: scenario.scenario.clone(),
    };
    match raised {
        None => Ok(run),
        Some(e) => {
            let _ = e.value(py).setattr("run", Py::new(py, run)?);
            Err(e)
        }
    }
}

/// `mobman compare` of two runs (B against A), as JSON.
#[pyfunction]
fn compare_json(a: &NativeRun, b: &NativeRun) -> PyResult<String> {
    let label_a = format!("{} ({})", a.scenario.config.name, a.plant);
    let label_b = format!("{} ({})", b.scenario.config.name, b.plant);
    let comparison = mobman::compare::compare_runs(
        mobman::compare::Run {
            log: &a.outcome.log,
            schema: &a.outcome.schema,
            label: &label_a,
            plant: Some(a.plant),
        },
        mobman::compare::Run {
            log: &b.outcome.log,
            schema: &b.outcome.schema,
            label: &label_b,
            plant: Some(b.plant),
        },
    )
    .map_err(file_error)?;
    json(&comparison)
}

/// Runs a sweep file into `out` on `threads` threads (0: all cores); returns `sweep.csv`'s
/// path. Ctrl-C stops it after the runs under way, keeping its finished rows in `out`, and
/// raises `KeyboardInterrupt`.
#[pyfunction]
fn sweep(py: Python<'_>, path: PathBuf, out: PathBuf, threads: usize) -> PyResult<String> {
    let loaded = mobman::sweep::Sweep::load(&path).map_err(scenario_error)?;
    let folder = out.clone();
    let (result, raised) = interruptible(py, move || {
        mobman::sweep::run_sweep(&loaded, &folder, threads, false).map_err(|e| e.to_string())
    });
    if let Some(e) = raised {
        return Err(e);
    }
    result?.map_err(file_error)?;
    Ok(out.join("sweep.csv").display().to_string())
}

/// A plant stepped from Python: sense, set torques, step one control period; the same checks
/// as `mobman run`'s loop (divergence, torque limits, the model monitor).
#[pyclass(module = "mobman._native", name = "Simulation", unsendable)]
struct NativeSimulation {
    /// The plant and the stages of a control step, the loop's own (`simulation::step`), with
    /// its monitor, stepped with the torques Python gives.
    stepper: Stepper,
    signals: Schema,
    row: RowSink,
    stability_signals: Schema,
    stability_row: RowSink,
    drive_signals: Schema,
    drive_row: RowSink,
    coordinate_names: Vec<String>,
    reduced_names: Vec<String>,
}

impl NativeSimulation {
    fn create(scenario: &NativeScenario, plant: &str) -> PyResult<Self> {
        let kind = plant_kind(plant)?;
        let mut stepper = Stepper::new(&scenario.scenario, kind).map_err(plant_error)?;
        let mut builder = SchemaBuilder::new();
        stepper.plant_mut().declare_signals(&mut builder);
        let signals = builder.finish();
        let row = RowSink::for_schema(&signals);
        // The monitor assesses only once its signals are declared (as `run` declares them).
        let (plant, step) = stepper.parts_mut();
        let mut builder = SchemaBuilder::new();
        step.monitor.declare(&mut builder, plant);
        let stability_signals = builder.finish();
        let stability_row = RowSink::for_schema(&stability_signals);
        let mut builder = SchemaBuilder::new();
        step.declare_drive(&mut builder, plant);
        let drive_signals = builder.finish();
        let drive_row = RowSink::for_schema(&drive_signals);
        let coordinate_names = stepper.plant().coordinate_names().to_vec();
        let reduced_names = stepper.plant().reduced_names().to_vec();
        Ok(Self {
            stepper,
            signals,
            row,
            stability_signals,
            stability_row,
            drive_signals,
            drive_row,
            coordinate_names,
            reduced_names,
        })
    }

    /// One control period with the torques set, through the stepper; a failure raised.
    fn advance(&mut self, py: Python<'_>) -> PyResult<()> {
        self.stepper.advance().map_err(|f| stopped(py, &f))
    }
}

#[pymethods]
impl NativeSimulation {
    #[new]
    fn new(scenario: &NativeScenario, plant: &str) -> PyResult<Self> {
        guarded(|| Self::create(scenario, plant))
    }

    #[getter]
    fn plant(&self) -> String {
        self.stepper.kind().name().to_string()
    }

    #[getter]
    fn t(&self) -> f64 {
        self.stepper.plant().time()
    }

    #[getter]
    fn control_period(&self) -> f64 {
        self.stepper.config().timing.control_period()
    }

    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.coordinate_names.clone()
    }

    #[getter]
    fn reduced_coordinates(&self) -> Vec<String> {
        self.reduced_names.clone()
    }

    #[getter]
    fn signal_names(&self) -> Vec<String> {
        self.signals.names()
    }

    /// The model monitor's assessment at the start of the last step, with its torques:
    /// `(names, values)` (the force-angle margin, its edge, the centre of pressure, the
    /// platform's roll and pitch, each support's load; NaN before the first step).
    fn stability<'py>(&mut self, py: Python<'py>) -> (Vec<String>, Bound<'py, PyArray1<f64>>) {
        self.stability_row.start_row();
        self.stepper
            .control_step()
            .monitor
            .write(&mut self.stability_row);
        (
            self.stability_signals.names(),
            PyArray1::from_slice(py, self.stability_row.values()),
        )
    }

    /// The interface each reduced coordinate's command is in (`effort`, `velocity`,
    /// `position`: the scenario's `[actuators]`), in `reduced_coordinates` order.
    #[getter]
    fn command_interfaces(&self) -> Vec<String> {
        (0..self.reduced_names.len())
            .map(|j| {
                let interface = self
                    .stepper
                    .control_step()
                    .drivetrain()
                    .map_or(mobman::drivetrain::CommandInterface::Effort, |d| {
                        d.interface(j)
                    });
                interface.name().to_string()
            })
            .collect()
    }

    /// The drivetrain at the start of the last step: `(names, values)` of each driven joint's
    /// `command_`, `current_`, `voltage_` and `saturation_` (empty without one).
    fn drive<'py>(&mut self, py: Python<'py>) -> (Vec<String>, Bound<'py, PyArray1<f64>>) {
        self.drive_row.start_row();
        self.stepper.control_step().write_drive(&mut self.drive_row);
        (
            self.drive_signals.names(),
            PyArray1::from_slice(py, self.drive_row.values()),
        )
    }

    /// What the sensors read at the start of the last step (`[sensors]`: encoders, odometry):
    /// `(t, q, v, nu)`; none without sensors.
    #[allow(clippy::type_complexity)]
    fn sensed<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<(
        f64,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let s = self.stepper.control_step().sensors()?.sensed();
        Some((
            s.time,
            vector(py, &s.q),
            vector(py, &s.v),
            vector(py, &s.nu),
        ))
    }

    /// The IMU's last reading `(gyro_z, [accel_x, accel_y, accel_z])`, if there is an IMU.
    fn imu(&self) -> Option<(f64, [f64; 3])> {
        let r = self.stepper.control_step().sensors()?.imu()?;
        Some((r.gyro_z, r.accel))
    }

    /// How long each driven joint was at each limit so far (JSON list).
    fn saturation_json(&self) -> PyResult<String> {
        json(&self.stepper.control_step().saturation())
    }

    /// The supports' names, in the order the tip edge's signals index.
    fn support_names(&self) -> Vec<String> {
        self.stepper.control_step().monitor.supports().to_vec()
    }

    /// The failure that stopped the simulation (JSON), if one did.
    fn failure_json(&self) -> PyResult<Option<String>> {
        self.stepper.failure().map(json).transpose()
    }

    /// Model violations recorded in `on_model_violation = "warn"` mode (JSON list).
    fn violations_json(&self) -> PyResult<String> {
        json(&self.stepper.control_step().monitor.violations)
    }

    /// `(t, q, v, nu, signals, end_effector)` now: coordinates, full rates, reduced rates, the
    /// plant's own signals (loads, slip, … in `signal_names` order) and the end effector.
    #[allow(clippy::type_complexity)]
    fn sense<'py>(
        &mut self,
        py: Python<'py>,
    ) -> (
        f64,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Option<Bound<'py, PyArray1<f64>>>,
    ) {
        self.stepper.refresh();
        let ee = self.stepper.plant_mut().end_effector_position();
        self.row.start_row();
        self.stepper.plant_mut().write_signals(&mut self.row);
        let sensed = self.stepper.sensed();
        (
            sensed.time,
            vector(py, &sensed.q),
            vector(py, &sensed.v),
            vector(py, &sensed.nu),
            PyArray1::from_slice(py, self.row.values()),
            ee.map(|p| PyArray1::from_slice(py, p.as_slice())),
        )
    }

    /// Holds the reduced torques `tau` for one control period.
    fn step(&mut self, py: Python<'_>, tau: &Bound<'_, PyAny>) -> PyResult<()> {
        // The hot path: a contiguous float array is read in place.
        let ok = match tau.extract::<PyReadonlyArray1<'_, f64>>() {
            Ok(a) => match a.as_slice() {
                Ok(s)
                    if s.len() == self.stepper.torques().len()
                        && s.iter().all(|x| x.is_finite()) =>
                {
                    self.stepper.torques_mut().as_mut_slice().copy_from_slice(s);
                    true
                }
                _ => false,
            },
            Err(_) => false,
        };
        if !ok {
            *self.stepper.torques_mut() = sized("tau", tau, &self.reduced_names)?;
        }
        match mobman::safety::guard::catch(|| self.stepper.advance()) {
            Ok(done) => done.map_err(|f| stopped(py, &f)),
            Err(panic) => Err(internal(&panic.message)),
        }
    }

    /// `n` control periods with `tau` held, all in Rust: the baseline of the overhead
    /// benchmark (the same work as `n` calls of `step`).
    fn step_many(&mut self, py: Python<'_>, tau: &Bound<'_, PyAny>, n: i64) -> PyResult<()> {
        let n = usize::try_from(n).map_err(|_| {
            argument_error(format!(
                "step_many(tau, n = {n}): give a number of control periods n >= 0"
            ))
        })?;
        *self.stepper.torques_mut() = sized("tau", tau, &self.reduced_names)?;
        for _ in 0..n {
            self.advance(py)?;
        }
        Ok(())
    }
}

/// A batch member from its dict: `overrides` (key → value) and `seed`; `what` names it in
/// messages.
fn batch_member(what: &str, member: &Bound<'_, PyDict>) -> PyResult<BatchMember> {
    let mut overrides = Vec::new();
    if let Some(given) = member.get_item("overrides")? {
        if !given.is_none() {
            let given = given
                .cast_into::<PyDict>()
                .map_err(|_| argument_error(format!("{what}[\"overrides\"]: give a dict")))?;
            for (key, value) in given.iter() {
                let key = key.str()?.to_string();
                let value = toml_of(&key, &value, 1)?;
                overrides.push(mobman::simulation::Override { key, value });
            }
        }
    }
    let seed = match member.get_item("seed")? {
        Some(seed) if !seed.is_none() => Some(
            seed.extract::<u64>()
                .map_err(|_| argument_error(format!("{what}[\"seed\"]: give an integer ≥ 0")))?,
        ),
        _ => None,
    };
    Ok(BatchMember { overrides, seed })
}

/// Many simulations of one scenario stepped in lockstep across cores (`simulation::batch`):
/// NumPy arrays of shape (N, …) in and out, the GIL released while the members step.
#[pyclass(module = "mobman._native", name = "Batch", unsendable)]
struct NativeBatch {
    batch: Batch,
    running: Vec<bool>,
    t: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    nu: Vec<f64>,
}

impl NativeBatch {
    fn create(
        path: &Path,
        plant: &str,
        members: &Bound<'_, pyo3::types::PyList>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let kind = plant_kind(plant)?;
        let mut list = Vec::with_capacity(members.len());
        for (i, member) in members.iter().enumerate() {
            let member = member.cast_into::<PyDict>().map_err(|_| {
                argument_error(format!(
                    "members[{i}]: give a dict of {{\"overrides\": {{key: value}}, \"seed\": int}}"
                ))
            })?;
            list.push(batch_member(&format!("members[{i}]"), &member)?);
        }
        let batch = Batch::load(path, kind, &list, threads).map_err(|e| match e {
            BatchError::Count(_) | BatchError::Shape { .. } => argument_error(e),
            e => scenario_error(e),
        })?;
        let n = batch.len();
        Ok(Self {
            running: vec![true; n],
            t: vec![0.0; n],
            q: vec![0.0; n * batch.nq()],
            v: vec![0.0; n * batch.nv()],
            nu: vec![0.0; n * batch.nu()],
            batch,
        })
    }

    /// The torques `tau` of shape (N, nu) as one contiguous row-major slice.
    fn torques<'a>(&self, tau: &'a PyReadonlyArray2<'_, f64>) -> PyResult<&'a [f64]> {
        let shape = tau.shape();
        let (n, nu) = (self.batch.len(), self.batch.nu());
        if shape != [n, nu] {
            return Err(argument_error(format!(
                "tau: shape ({}, {}) where the batch needs ({n}, {nu})",
                shape[0], shape[1]
            )));
        }
        tau.as_slice()
            .map_err(|_| argument_error("tau: give a C-contiguous array (numpy.ascontiguousarray)"))
    }
}

#[pymethods]
impl NativeBatch {
    #[new]
    #[pyo3(signature = (path, plant, members, threads=None))]
    fn new(
        path: PathBuf,
        plant: &str,
        members: &Bound<'_, pyo3::types::PyList>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        guarded(|| Self::create(&path, plant, members, threads))
    }

    #[getter]
    fn size(&self) -> usize {
        self.batch.len()
    }

    #[getter]
    fn threads(&self) -> usize {
        self.batch.threads()
    }

    #[getter]
    fn plant(&self) -> String {
        self.batch.kind().name().to_string()
    }

    /// `(nq, nv, nu)`: coordinates, velocities and reduced coordinates per member.
    #[getter]
    fn dimensions(&self) -> (usize, usize, usize) {
        (self.batch.nq(), self.batch.nv(), self.batch.nu())
    }

    #[getter]
    fn coordinates(&self) -> Vec<String> {
        (self.batch.member(0)).map_or_else(Vec::new, |m| m.plant().coordinate_names().to_vec())
    }

    #[getter]
    fn reduced_coordinates(&self) -> Vec<String> {
        (self.batch.member(0)).map_or_else(Vec::new, |m| m.plant().reduced_names().to_vec())
    }

    #[getter]
    fn control_period(&self) -> f64 {
        (self.batch.member(0)).map_or(f64::NAN, |m| m.config().timing.control_period())
    }

    /// One control period of every running member with the torques `tau` (N, nu); returns
    /// which members still run (N,). The GIL is released while they step.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        tau: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        self.step_many(py, tau, 1)
    }

    /// `n` control periods with `tau` held, all in Rust (the baseline of the overhead
    /// benchmark: the same work as `n` calls of `step`); returns which members still run.
    fn step_many<'py>(
        &mut self,
        py: Python<'py>,
        tau: PyReadonlyArray2<'py, f64>,
        n: usize,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let tau = self.torques(&tau)?;
        let (batch, running) = (&mut self.batch, &mut self.running);
        let stepped = py.detach(|| {
            mobman::safety::guard::catch(|| (0..n).try_for_each(|_| batch.step(tau, running)))
        });
        match stepped {
            Ok(result) => result.map_err(argument_error)?,
            Err(panic) => return Err(internal(&panic.message)),
        }
        Ok(PyArray1::from_slice(py, &self.running))
    }

    /// `(t, q, v, nu)` of every member now: shapes (N,), (N, nq), (N, nv), (N, nu).
    #[allow(clippy::type_complexity)]
    fn sense<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let (batch, t, q, v, nu) = (
            &mut self.batch,
            &mut self.t,
            &mut self.q,
            &mut self.v,
            &mut self.nu,
        );
        py.detach(|| batch.sense_into(t, q, v, nu))
            .map_err(argument_error)?;
        let n = self.batch.len();
        let matrix =
            |values: &[f64], columns: usize| PyArray1::from_slice(py, values).reshape([n, columns]);
        Ok((
            PyArray1::from_slice(py, &self.t),
            matrix(&self.q, self.batch.nq())?,
            matrix(&self.v, self.batch.nv())?,
            matrix(&self.nu, self.batch.nu())?,
        ))
    }

    /// Starts member `i` again from its scenario's initial state.
    fn reset(&mut self, i: usize) -> PyResult<()> {
        guarded(|| {
            self.batch.reset(i).map_err(|e| match e {
                BatchError::NoSuchMember(..) => argument_error(e),
                e => plant_error(e),
            })?;
            if let Some(r) = self.running.get_mut(i) {
                *r = true;
            }
            Ok(())
        })
    }

    /// Starts member `i` again with `member`'s overrides and seed (a dict as in `members`).
    fn reset_with(&mut self, i: usize, member: &Bound<'_, PyDict>) -> PyResult<()> {
        let member = batch_member(&format!("reset_with({i})"), member)?;
        guarded(|| {
            self.batch.reset_with(i, &member).map_err(|e| match e {
                BatchError::NoSuchMember(..) | BatchError::Shape { .. } => argument_error(e),
                e => scenario_error(e),
            })?;
            if let Some(r) = self.running.get_mut(i) {
                *r = true;
            }
            Ok(())
        })
    }

    /// Every member's end-effector position now, (N, 3) (NaN without an arm).
    fn end_effectors<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.batch.len();
        let mut out = vec![0.0; 3 * n];
        self.batch
            .end_effectors_into(&mut out)
            .map_err(argument_error)?;
        PyArray1::from_slice(py, &out).reshape([n, 3])
    }

    /// The largest |τ| of each reduced coordinate (infinite: none).
    #[getter]
    fn torque_limits(&self) -> Vec<f64> {
        self.batch.torque_limits()
    }

    /// Member `i`'s failure (JSON, `summary.json`'s form), if it stopped.
    fn failure_json(&self, i: usize) -> PyResult<Option<String>> {
        if i >= self.batch.len() {
            return Err(argument_error(format!(
                "member {i} of a batch of {}",
                self.batch.len()
            )));
        }
        self.batch.failure(i).map(json).transpose()
    }
}

/// The scenario's controller (any shipped one, by its `kind`), fed from a simulation.
#[pyclass(module = "mobman._native", name = "Controller", unsendable)]
struct NativeController {
    controller: Box<dyn Controller>,
    trajectory: mobman::trajectory::Trajectory,
    period: f64,
    sensed: Option<Sensed>,
    tau: DVector<f64>,
}

#[pymethods]
impl NativeController {
    #[new]
    fn new(scenario: &NativeScenario) -> PyResult<Self> {
        let s = &scenario.scenario;
        let controller = s.controller().map_err(scenario_error)?;
        let nu = s.controller_model.nu();
        Ok(Self {
            controller,
            trajectory: s.config.trajectory.clone(),
            period: s.config.simulation.control_period,
            sensed: None,
            tau: DVector::zeros(nu),
        })
    }

    /// The reduced torques for the simulation's current state (the task's clock as the
    /// command line's loop keeps it).
    fn torques<'py>(
        &mut self,
        py: Python<'py>,
        simulation: &mut NativeSimulation,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        simulation.stepper.refresh();
        // What the scenario's controller reads: the sensors' reading, or the truth.
        let view = simulation.stepper.controller_view();
        let sensed = self.sensed.get_or_insert_with(|| view.clone());
        sensed.clone_from(view);
        let desired = task_point(&self.trajectory, sensed.time, self.controller.task_clock());
        self.controller
            .control_into(sensed, &desired, self.period, &mut self.tau)
            .map_err(|e| stopped(py, &RunFailure::from_control(sensed.time, e)))?;
        Ok(vector(py, &self.tau))
    }
}

/// `mobman check URDF --json`: the plausibility report of a URDF, a non-physical inertia or
/// mass checked as repaired (the library's `check::check_file`, the command line's policy).
#[pyfunction]
#[pyo3(signature = (urdf, roles_json=None))]
fn check_file_json(urdf: PathBuf, roles_json: Option<&str>) -> PyResult<String> {
    guarded(|| {
        let overrides =
            role_table(roles_json)?.overrides(&RoleOrigin::Caller("Python roles".into()));
        let report = mobman::check::check_file(&urdf, &overrides).map_err(robot_error)?;
        json(&report)
    })
}

/// The names of the controllers a scenario's `[controller] kind` can give (the library's).
#[pyfunction]
fn controller_kinds() -> Vec<&'static str> {
    mobman::controller::ControllerConfig::KINDS.to_vec()
}

/// The plants' names, in the order a multi-plant run compares them (the library's).
#[pyfunction]
fn plant_names() -> Vec<&'static str> {
    PlantKind::ALL.iter().map(|k| k.name()).collect()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("PlantError", py.get_type::<PlantError>())?;
    m.add("ArgumentError", py.get_type::<ArgumentError>())?;
    m.add("RunStopped", py.get_type::<RunStopped>())?;
    m.add_class::<NativeRobot>()?;
    m.add_class::<NativeScenario>()?;
    m.add_class::<NativeRun>()?;
    m.add_class::<NativeSimulation>()?;
    m.add_class::<NativeController>()?;
    m.add_class::<NativeBatch>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(read_log, m)?)?;
    m.add_function(wrap_pyfunction!(compare_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(controller_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(plant_names, m)?)?;
    m.add_function(wrap_pyfunction!(check_file_json, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

/// A run folder's log (`log.csv`, or `log.parquet` where the CSV is gone), as its column names
/// and one (rows × columns) array: `RunRecord::read`, as `mobman plot` reads it.
#[pyfunction]
fn read_log<'py>(
    py: Python<'py>,
    dir: PathBuf,
) -> PyResult<(Vec<String>, Bound<'py, PyArray2<f64>>)> {
    let record = py
        .detach(|| mobman::simulation::RunRecord::read(&dir).map_err(|e| e.to_string()))
        .map_err(file_error)?;
    let log = &record.log;
    let flat: Vec<f64> = log.rows.iter().flatten().copied().collect();
    let array = PyArray1::from_vec(py, flat).reshape([log.rows.len(), log.columns.len()])?;
    Ok((log.columns.clone(), array))
}
