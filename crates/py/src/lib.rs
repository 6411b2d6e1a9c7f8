//! Python bindings of cbf-stack: the extension module `cbf_stack._cbf_stack`, which the Python
//! package `cbf_stack` (`python/cbf_stack`) re-exports with its task constructors, docstrings
//! and type stubs. See docs/python.md.
//!
//! Tasks reach the controller through the scenario code path ([`sim::scenario::Scenario`]'s
//! parsing and checks, [`sim::build::controller_builder`]), so that their keys, checks and error
//! messages are those of scenario files. Every Rust error becomes a Python exception with the
//! Rust message: `ValueError` for bad input, `TypeError` for an argument of the wrong type,
//! `RuntimeError` for a control step that fails.

use std::path::PathBuf;

use cbf_core::robot::RobotSystem;
use cbf_core::Controller as CoreController;
use nalgebra::{Dyn, OMatrix, U6};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use priority::{Event, InsertionForm, LiveSchedule, Profile, Slot, TaskSet, TransitionMethod};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use qp_backends::{AnySettings, AnySolver};
use robot_kin::{KinematicsCache, SerialChain};
use serde::de::DeserializeOwned;
use sim::build::{build, controller_builder, Built};
use sim::scenario::{ControllerSpec, Scenario, ScenarioError};
use sim::simulate::{run_scenario as sim_run, NoObserver, RunOptions};

/// A `ValueError` with `e`'s message.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A scenario word (`"rotate"`, `"inert"`, ...) read as the scenario files read it (serde's
/// message on an unknown word).
fn word<T: DeserializeOwned>(what: &str, value: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(value.to_owned()))
        .map_err(|e| value_error(format!("{what}: {e}")))
}

/// Reads a 1-D float64 array of length `n` as a slice, without a copy, and hands it to `f`; a
/// list or tuple of numbers is converted (one copy). Wrong shape, dtype, a non-contiguous
/// array, a NaN or infinite entry: an error naming `what`.
fn with_vector<R>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    n: usize,
    f: impl FnOnce(&[f64]) -> PyResult<R>,
) -> PyResult<R> {
    let check = |v: &[f64]| -> PyResult<()> {
        if v.len() != n {
            return Err(value_error(format!(
                "{what} has {} entries, expected {n}",
                v.len()
            )));
        }
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(value_error(format!("{what}[{i}] is {x}: must be finite")));
        }
        Ok(())
    };
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        let ro = array.try_readonly().map_err(value_error)?;
        let slice = ro.as_slice().map_err(|_| {
            value_error(format!(
                "{what} is not contiguous: pass np.ascontiguousarray({what})"
            ))
        })?;
        check(slice)?;
        return f(slice);
    }
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        let shape = array.shape();
        if shape.len() != 1 {
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            let comma = if dims.len() == 1 { "," } else { "" };
            return Err(value_error(format!(
                "{what} has shape ({}{comma}), expected ({n},)",
                dims.join(", ")
            )));
        }
        return Err(PyTypeError::new_err(format!(
            "{what} has dtype {}, expected float64: pass {what}.astype(np.float64)",
            array.dtype().str()?
        )));
    }
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "{what} must be a float64 array or a sequence of numbers, got a str"
        )));
    }
    let v: Vec<f64> = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a float64 array or a sequence of numbers, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    check(&v)?;
    f(&v)
}

/// A finite time `t`, s.
fn check_time(t: f64) -> PyResult<()> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(value_error(format!("t is {t}: must be finite")))
    }
}

/// A Python value (dict, list, tuple, str, bool, int, float) as a TOML value.
fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d)?));
    }
    if obj.is_instance_of::<PyUntypedArray>() || obj.hasattr("tolist")? {
        // A numpy array or scalar: its Python value.
        return to_toml(&obj.call_method0("tolist")?, key);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = obj.extract()?;
        let values = (items.iter().map(|item| to_toml(item, key))).collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(values));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: cannot be given as {} (numbers, strings, lists and dicts only)",
        obj.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    )))
}

/// A Python dict (string keys; `None` values left out) as a TOML table.
fn to_table(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("keys must be strings"))?;
        if v.is_none() {
            continue;
        }
        let value = to_toml(&v, &key)?;
        table.insert(key, value);
    }
    Ok(table)
}

/// A serial chain: the built-in Franka Emika Panda or a chain of a URDF, from `base` to `tip`.
///
/// Joint values are rad (m for a prismatic joint); poses and Jacobians are in the base frame.
#[pyclass(frozen, module = "cbf_stack")]
struct Robot {
    chain: SerialChain,
    panda: bool,
}

impl Robot {
    fn forward(&self, q: &Bound<'_, PyAny>) -> PyResult<KinematicsCache> {
        let mut cache = KinematicsCache::new(&self.chain);
        with_vector(q, "q", self.chain.dof(), |q| {
            self.chain.forward(q, &mut cache).map_err(value_error)
        })?;
        Ok(cache)
    }
}

#[pymethods]
impl Robot {
    /// The built-in Franka Emika Panda: 7 joints, base `panda_link0`, tip the flange.
    #[staticmethod]
    fn panda() -> Self {
        Self {
            chain: SerialChain::panda(),
            panda: true,
        }
    }

    /// The chain of the URDF file at `path` from link `base` to link `tip`.
    #[staticmethod]
    fn from_urdf_file(path: PathBuf, base: &str, tip: &str) -> PyResult<Self> {
        let chain = SerialChain::from_urdf_file(&path, base, tip)
            .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
        Ok(Self {
            chain,
            panda: false,
        })
    }

    /// The chain of the URDF document `xml` from link `base` to link `tip`.
    #[staticmethod]
    fn from_urdf_string(xml: &str, base: &str, tip: &str) -> PyResult<Self> {
        let chain = SerialChain::from_urdf_str(xml, base, tip).map_err(value_error)?;
        Ok(Self {
            chain,
            panda: false,
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Whether this is the built-in Panda.
    #[getter]
    fn is_panda(&self) -> bool {
        self.panda
    }

    /// The joints' names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joint_names().to_vec()
    }

    /// The base link.
    #[getter]
    fn base_link(&self) -> &str {
        self.chain.base_link()
    }

    /// The tip link.
    #[getter]
    fn tip_link(&self) -> &str {
        self.chain.tip_link()
    }

    /// Lower joint limits, rad (m).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.chain.lower_limits())
    }

    /// Upper joint limits, rad (m).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.chain.upper_limits())
    }

    /// Joint velocity limits, rad/s (m/s).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.chain.velocity_limits())
    }

    /// Forward kinematics: the tip pose at `q` as a 4 x 4 homogeneous matrix (m), base frame.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pose = self.forward(q)?.tip_pose().to_homogeneous();
        let rows: Vec<Vec<f64>> = (0..4)
            .map(|r| (0..4).map(|c| pose[(r, c)]).collect())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(value_error)
    }

    /// The tip's 6 x n geometric Jacobian at `q`: rows 0..3 the linear velocity of the tip
    /// origin (m/s), rows 3..6 its angular velocity (rad/s), base-frame axes, per unit joint
    /// velocity.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cache = self.forward(q)?;
        let n = self.chain.dof();
        let mut j = OMatrix::<f64, U6, Dyn>::zeros(n);
        cache.tip_jacobian(&mut j).map_err(value_error)?;
        let rows: Vec<Vec<f64>> = (0..6)
            .map(|r| (0..n).map(|c| j[(r, c)]).collect())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        if self.panda {
            "Robot.panda()".to_owned()
        } else {
            format!(
                "Robot(URDF chain {} -> {}, {} joints)",
                self.chain.base_link(),
                self.chain.tip_link(),
                self.chain.dof()
            )
        }
    }
}

/// One task after the latest step.
#[pyclass(frozen, get_all, module = "cbf_stack")]
struct TaskReport {
    /// The task's name.
    name: String,
    /// `True` for a safety-critical task (no slack).
    safety: bool,
    /// `h` per row, in the task's units.
    h: Py<PyArray1<f64>>,
    /// The task's slack `delta` (0 for a safety task).
    slack: f64,
    /// The insertion gain `rho(t)` (1 for a safety task, 0 for a task not in the stack).
    rho: f64,
    /// Whether some row of the task is active (its constraint met with equality).
    active: bool,
    /// The weight of its slack in the step's cost, after the conflict damping.
    slack_weight: f64,
}

#[pymethods]
impl TaskReport {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "TaskReport(name={:?}, h={}, slack={}, rho={}, active={})",
            self.name,
            self.h
                .bind(py)
                .repr()
                .map(|r| r.to_string())
                .unwrap_or_default(),
            self.slack,
            self.rho,
            if self.active { "True" } else { "False" }
        )
    }
}

/// Relative tolerance under which a velocity limit counts as active (binding), as cbf-core's
/// diagnostics count a row: `max_i - |u_i| <= 1e-7 (1 + max_i)`.
const BOUND_ACTIVE_TOLERANCE: f64 = 1e-7;

/// The reports of every task of `controller` after its latest step, in the order of `tasks`
/// (the scenario's: name and whether it is the QP's input bounds, `velocity_limits`).
///
/// A `velocity_limits` task is no row of the QP but its bounds `|u_i| <= max_i`: its report, as
/// its column of the `cbf run` trace, has `h` the input-limit margin `min_i (max_i - |u_i|)`
/// ([`CoreController::input_limit_margin`], rad/s), one value; it is safety-critical (no slack,
/// `rho = 1`, slack weight 0) and active when some `|u_i|` is at its bound.
fn task_reports<P: priority::Prioritization>(
    py: Python<'_>,
    controller: &CoreController<RobotSystem, AnySolver, P>,
    tasks: &[(String, bool)],
) -> Vec<TaskReport> {
    let mut reports = controller.reports();
    let bounds = |name: &str| {
        let limits = controller.input_limits();
        let margin = controller.input_limit_margin().unwrap_or(f64::INFINITY);
        let active = limits.is_some_and(|l| {
            (l.max().iter().zip(controller.u()))
                .any(|(m, u)| m - u.abs() <= BOUND_ACTIVE_TOLERANCE * (1.0 + m))
        });
        TaskReport {
            name: name.to_owned(),
            safety: true,
            h: PyArray1::from_slice(py, &[margin]).unbind(),
            slack: 0.0,
            rho: 1.0,
            active,
            slack_weight: 0.0,
        }
    };
    let mut out = Vec::with_capacity(tasks.len());
    for (name, is_bounds) in tasks {
        if *is_bounds {
            out.push(bounds(name));
            continue;
        }
        let Some(r) = reports.next() else { break };
        out.push(TaskReport {
            name: r.name.to_owned(),
            safety: r.slack_index.is_none(),
            h: PyArray1::from_slice(py, r.h).unbind(),
            slack: r.delta,
            rho: r.rho,
            active: r.any_active(),
            slack_weight: r.slack_weight,
        });
    }
    out
}

/// The tasks of `scenario` in order: name, and whether the kind is the QP's input bounds
/// (`velocity_limits`, no task of the controller).
fn scenario_tasks(scenario: &Scenario) -> Vec<(String, bool)> {
    (scenario.tasks.iter())
        .map(|t| (t.name.clone(), !t.kind.kind().is_task()))
        .collect()
}

/// Whether `Controller.step` releases the GIL during the step. Measured with
/// benches/python/step.py (docs/python.md#benchmark): releasing it cost about 0.06 us of a
/// 1.5 us step and saves nothing in a single-threaded control loop, so the step holds it.
const RELEASE_GIL: bool = false;

/// What a controller runs.
enum Inner {
    /// Tasks, a stack and events that can be pushed while it runs.
    Live(Box<CoreController<RobotSystem, AnySolver, LiveSchedule>>),
    /// A scenario's controller with its precomputed schedule (or its strict hierarchy).
    Scenario(Box<Built>),
}

/// The paper's controller over a robot and tasks.
///
/// Controller(robot, tasks, stack, *, kappa=30.0, l=1000.0, insertion="inert", backend=None,
/// switch="rotate", conflict_damping=None, events=None, q0=None, obstacles=None, spheres=None)
///
/// * tasks: Task objects (cbf_stack.ee_position(...), ...) or dicts of a scenario file's
///   [[tasks]] keys;
/// * stack: the soft tasks' initial priority levels, highest first, e.g.
///   [["visual"], ["position"]]; soft tasks not in it are absent (rho = 0) until an event
///   inserts them; safety tasks are never in it;
/// * kappa > 1: the priority ratio of the rows delta_i - delta_j / kappa <= 0; l > 0: the slack
///   weight in the cost |u|^2 + l |delta|^2;
/// * insertion: "inert" or "paper"; switch: "rotate", "linear" or "jump"; backend: one of
///   cbf_stack.backends() (default "active-set"); conflict_damping: "off" or
///   {"floor": .., "onset": .., "rate": ..};
/// * events: priority changes given up front, dicts with the keys of push_event (kind, t, ...);
/// * q0: if given, the visual tasks' points must be in front of their cameras there;
/// * obstacles: what collision tasks avoid, a scenario file's [[obstacles]] as dicts:
///   {"name": .., "kind": "sphere", "center": [x, y, z], "radius": r} (m, base frame) or
///   {"name": .., "kind": "plane", "normal": [nx, ny, nz], "offset": d} (unit normal, m; the
///   free side is normal . x >= offset);
/// * spheres: the spheres on the robot's links for the collision and self_collision tasks,
///   [robot] spheres: "panda" (the built-in Panda's set) or a list of
///   {"link": .., "xyz": [x, y, z], "radius": r} (xyz in the link's frame, m; radius m).
///
/// The defaults of kappa, l, insertion and switch are the paper configuration's (the embedded
/// scenario paper-fig3). The arguments are checked as a scenario file is: errors name the key
/// (`Controller: tasks[1].gain: must be a finite number > 0, got -1`; the spheres are the
/// file's `robot.spheres[k]`, the obstacles `obstacles[k]`).
#[pyclass(unsendable, module = "cbf_stack")]
struct Controller {
    inner: Inner,
    n: usize,
    /// The tasks in the order given: name, and whether it is the input bounds.
    tasks: Vec<(String, bool)>,
    scenario: Option<Scenario>,
}

/// A profile word as scenario files spell it.
fn profile(word_: &str) -> PyResult<Profile> {
    word::<Profile>("profile", word_)
}

/// An event from the keys of a scenario file's `[[events]]` entry (and `move`).
#[allow(clippy::too_many_arguments)]
fn event(
    kind: &str,
    t: f64,
    task: Option<String>,
    tasks: Option<Vec<String>>,
    level: Option<usize>,
    new_level: bool,
    tau: f64,
    profile_: &str,
) -> PyResult<Event> {
    let profile = profile(profile_)?;
    let slot = match level {
        Some(l) if new_level => Slot::NewLevel(l),
        Some(l) => Slot::Join(l),
        None => Slot::Bottom,
    };
    let need_task = || {
        task.clone()
            .ok_or_else(|| value_error(format!("a {kind} event needs task=")))
    };
    Ok(match kind {
        "insert" => Event::insert(t, tau, profile, need_task()?, slot),
        "remove" => Event::remove(t, tau, profile, need_task()?),
        "move" => Event::relocate(t, tau, profile, need_task()?, slot),
        "swap" => {
            let Some([a, b]) = tasks.and_then(|t| <[String; 2]>::try_from(t).ok()) else {
                return Err(value_error(
                    "a swap event needs tasks=(a, b), two task names",
                ));
            };
            Event::swap(t, tau, profile, a, b)
        }
        other => {
            return Err(value_error(format!(
                "unknown event kind {other:?}, expected one of insert, remove, swap, move"
            )))
        }
    })
}

/// A scenario by path, embedded name, or the default.
fn load_scenario(path: Option<PathBuf>, name: Option<&str>) -> PyResult<Scenario> {
    match (path, name) {
        (Some(_), Some(_)) => Err(value_error("give path= or name=, not both")),
        (Some(path), None) => Scenario::from_file(&path).map_err(value_error),
        (None, Some(name)) => match sim::scenario::embedded(name) {
            Some(e) => e.load().map_err(value_error),
            None => Err(value_error(format!(
                "no embedded scenario named {name:?}; embedded: {}",
                sim::scenario::EMBEDDED
                    .iter()
                    .map(|e| e.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        },
        (None, None) => sim::scenario::default_scenario()
            .load()
            .map_err(value_error),
    }
}

impl Controller {
    fn live(&mut self) -> PyResult<&mut CoreController<RobotSystem, AnySolver, LiveSchedule>> {
        match &mut self.inner {
            Inner::Live(c) => Ok(c),
            Inner::Scenario(_) => Err(value_error(
                "a scenario's controller runs the scenario's schedule: build a Controller(robot, \
                 tasks, stack, ...) to push events",
            )),
        }
    }

    fn u_slice(&self) -> &[f64] {
        match &self.inner {
            Inner::Live(c) => c.u(),
            Inner::Scenario(b) => b.u(),
        }
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (robot, tasks, stack, *, kappa=30.0, l=1000.0, insertion="inert", backend=None, switch="rotate", conflict_damping=None, events=None, q0=None, obstacles=None, spheres=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &Bound<'_, Robot>,
        tasks: &Bound<'_, PyAny>,
        stack: Vec<Vec<String>>,
        kappa: f64,
        l: f64,
        insertion: &str,
        backend: Option<String>,
        switch: &str,
        conflict_damping: Option<&Bound<'_, PyAny>>,
        events: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        spheres: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let robot = robot.get();
        let chain = &robot.chain;
        let n = chain.dof();
        // The scenario file these arguments make: parsed and checked as one.
        let mut specs = Vec::new();
        for task in tasks.try_iter()? {
            let task = task?;
            let spec = match task.cast::<PyDict>() {
                Ok(d) => d.clone(),
                Err(_) => task
                    .getattr("spec")
                    .and_then(|s| s.cast_into::<PyDict>().map_err(PyErr::from))
                    .map_err(|_| {
                        PyTypeError::new_err(
                            "tasks must be cbf_stack task objects (cbf_stack.ee_position(...)) \
                             or dicts of a scenario file's [[tasks]] keys",
                        )
                    })?,
            };
            specs.push(toml::Value::Table(to_table(&spec)?));
        }
        let mut file = toml::Table::new();
        file.insert("name".into(), "Controller".into());
        file.insert("dt".into(), 0.001.into());
        file.insert("duration".into(), 1.0.into());
        file.insert("l".into(), l.into());
        file.insert("kappa".into(), kappa.into());
        file.insert("insertion".into(), insertion.into());
        file.insert("switch".into(), switch.into());
        if let Some(b) = &backend {
            file.insert("backend".into(), b.as_str().into());
        }
        if let Some(cd) = conflict_damping {
            if !cd.is_none() {
                file.insert("conflict_damping".into(), to_toml(cd, "conflict_damping")?);
            }
        }
        let mut robot_table = toml::Table::new();
        robot_table.insert("builtin".into(), "panda".into());
        robot_table.insert(
            "q0".into(),
            toml::Value::Array(vec![toml::Value::Float(0.0); n]),
        );
        // The collision geometry, as `[robot] spheres` and `[[obstacles]]` (checked by the
        // scenario code: errors name `robot.spheres[k].radius`, `obstacles[k].normal`).
        if let Some(spheres) = spheres.filter(|s| !s.is_none()) {
            robot_table.insert("spheres".into(), to_toml(spheres, "spheres")?);
        }
        if let Some(obstacles) = obstacles.filter(|o| !o.is_none()) {
            file.insert("obstacles".into(), to_toml(obstacles, "obstacles")?);
        }
        file.insert("robot".into(), toml::Value::Table(robot_table));
        file.insert("tasks".into(), toml::Value::Array(specs));
        let text = toml::to_string(&file).map_err(value_error)?;
        let scenario = Scenario::from_toml(&text, "Controller", PathBuf::new(), "Controller")
            .map_err(value_error)?;

        let q0: Option<Vec<f64>> = match q0 {
            Some(q) if !q.is_none() => Some(with_vector(q, "q0", n, |q| Ok(q.to_vec()))?),
            _ => None,
        };
        let (builder, backend) = controller_builder(
            &scenario,
            chain,
            q0.as_deref(),
            &RunOptions::default(),
            true,
        )
        .map_err(value_error)?;
        let soft: Vec<&str> = (scenario.tasks.iter())
            .filter(|t| !t.safety)
            .map(|t| t.name.as_str())
            .collect();
        let method = scenario.switch;
        let form = scenario.insertion;
        let set = TaskSet::new(soft.iter().copied()).map_err(value_error)?;
        let schedule =
            LiveSchedule::new(set, &stack, scenario.kappa, method, form).map_err(value_error)?;
        let controller = builder
            .build::<AnySolver, _>(schedule, AnySettings::for_backend(backend))
            .map_err(|e: cbf_core::ConfigError| {
                value_error(ScenarioError::new(
                    "Controller",
                    "tasks",
                    sim::scenario::Problem::Controller(e),
                ))
            })?;
        let mut this = Self {
            inner: Inner::Live(Box::new(controller)),
            n,
            tasks: scenario_tasks(&scenario),
            scenario: None,
        };
        if let Some(events) = events {
            if !events.is_none() {
                for e in events.try_iter()? {
                    let e = e?;
                    let d = e.cast::<PyDict>().map_err(|_| {
                        PyTypeError::new_err("events must be dicts of an event's keys")
                    })?;
                    // A copy: the caller's dict is left as it was.
                    let kwargs = d.copy()?;
                    let kind: String = d
                        .get_item("kind")?
                        .ok_or_else(|| value_error("an event needs a kind"))?
                        .extract()?;
                    kwargs.del_item("kind")?;
                    let t: f64 = d
                        .get_item("t")?
                        .ok_or_else(|| value_error("an event needs t"))?
                        .extract()?;
                    kwargs.del_item("t")?;
                    let get = |k: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
                        Ok(kwargs.get_item(k)?.filter(|v| !v.is_none()))
                    };
                    for key in kwargs.keys() {
                        let key: String = key.extract()?;
                        if !["task", "tasks", "level", "new_level", "tau", "profile"]
                            .contains(&key.as_str())
                        {
                            return Err(value_error(format!(
                                "unknown event key {key:?} (kind, t, task, tasks, level, \
                                 new_level, tau, profile)"
                            )));
                        }
                    }
                    let ev = event(
                        &kind,
                        t,
                        get("task")?.map(|v| v.extract()).transpose()?,
                        get("tasks")?.map(|v| v.extract()).transpose()?,
                        get("level")?.map(|v| v.extract()).transpose()?,
                        get("new_level")?
                            .map(|v| v.extract())
                            .transpose()?
                            .unwrap_or(false),
                        get("tau")?.map(|v| v.extract()).transpose()?.unwrap_or(1.0),
                        &get("profile")?
                            .map(|v| v.extract::<String>())
                            .transpose()?
                            .unwrap_or_else(|| "smoothstep".to_owned()),
                    )?;
                    this.live()?.push_event(ev).map_err(value_error)?;
                }
            }
        }
        Ok(this)
    }

    /// The controller of a scenario file (`path`) or an embedded scenario (`name`; neither:
    /// the default, paper-fig3), its robot and schedule included, for the caller to step.
    /// `q0`, `dt` and `steps` give the scenario's start configuration, period and number of
    /// steps: `u = step(q, k * dt)` then `q = q + dt * u` for k in range(steps) reproduces its
    /// run (Euler integrator). Its schedule and targets are the scenario's: push_event and
    /// set_target are refused (build a Controller(robot, tasks, stack, ...) for those).
    #[staticmethod]
    #[pyo3(signature = (path=None, name=None))]
    fn from_scenario(path: Option<PathBuf>, name: Option<String>) -> PyResult<Self> {
        let scenario = load_scenario(path, name.as_deref())?;
        let built = build(&scenario, &RunOptions::default()).map_err(value_error)?;
        Ok(Self {
            n: scenario.q0.len(),
            inner: Inner::Scenario(Box::new(built)),
            tasks: scenario_tasks(&scenario),
            scenario: Some(scenario),
        })
    }

    /// One control step: the joint velocities u (rad/s) at configuration q and time t (s), as a
    /// new float64 array, or written into `out` (a float64 array of dof entries) and returned.
    ///
    /// q: a contiguous 1-D float64 array of dof entries (read in place, no copy), or a list or
    /// tuple of numbers (converted). Another dtype raises TypeError; another shape, a
    /// non-contiguous array, a NaN or infinite entry raise ValueError. A failed step (for
    /// example an observed point behind its camera) raises RuntimeError.
    #[pyo3(signature = (q, t, out=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        t: f64,
        out: Option<&Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        check_time(t)?;
        let n = self.n;
        let inner = &mut self.inner;
        with_vector(q, "q", n, |q| {
            let mut run = move || match inner {
                Inner::Live(c) => c.step(q, t),
                Inner::Scenario(b) => {
                    if let Some(h) = &mut b.hierarchy {
                        h.advance(t);
                    }
                    b.step(q, t)
                }
            };
            let result = if RELEASE_GIL { py.detach(run) } else { run() };
            result
                .map(|_| ())
                .map_err(|e| PyRuntimeError::new_err(format!("control step at t = {t} s: {e}")))
        })?;
        let u = self.u_slice();
        match out {
            Some(out) => {
                let mut w = out.try_readwrite().map_err(value_error)?;
                let slice = w.as_slice_mut().map_err(|_| {
                    value_error("out is not contiguous: pass a contiguous float64 array")
                })?;
                if slice.len() != u.len() {
                    return Err(value_error(format!(
                        "out has {} entries, expected {}",
                        slice.len(),
                        u.len()
                    )));
                }
                slice.copy_from_slice(u);
                drop(w);
                Ok(out.clone())
            }
            None => Ok(PyArray1::from_slice(py, u)),
        }
    }

    /// A priority change starting at t (s, not before the latest step), over tau s (0: at once)
    /// along profile ("linear", "smoothstep", "quintic"):
    ///
    /// * "insert", task=: the task enters level `level` (joins it), or a new level at index
    ///   `level` with new_level=True, or a new lowest level (level=None);
    /// * "remove", task=: the task leaves;
    /// * "swap", tasks=(a, b): the two tasks exchange their levels;
    /// * "move", task=, level=: the task moves (slots as for insert, counted once the task is
    ///   taken out).
    ///
    /// Errors (ValueError) are the priority library's: an unknown task, one not in the stack,
    /// an event before the latest step.
    #[pyo3(signature = (kind, t, *, task=None, tasks=None, level=None, new_level=false, tau=1.0, profile="smoothstep"))]
    #[allow(clippy::too_many_arguments)]
    fn push_event(
        &mut self,
        kind: &str,
        t: f64,
        task: Option<String>,
        tasks: Option<Vec<String>>,
        level: Option<usize>,
        new_level: bool,
        tau: f64,
        profile: &str,
    ) -> PyResult<()> {
        let ev = event(kind, t, task, tasks, level, new_level, tau, profile)?;
        self.live()?.push_event(ev).map_err(value_error)
    }

    /// Sets the target of the tracking task `task` (one with a constant target) between steps:
    /// `position` in the task's units and frame (m, base frame for ee_position; rad for
    /// joint_posture; normalised image units for visual_point; roll, pitch, yaw, rad, base
    /// frame for ee_orientation; x, y, z (m) then roll, pitch, yaw (rad) for ee_pose),
    /// `velocity` (units/s, default 0; for the angles their rates, rad/s) the feed-forward
    /// sigma_d' of its row. An ee_pose target with a moving xyz or rpy is not settable.
    #[pyo3(signature = (task, position, velocity=None))]
    fn set_target(
        &mut self,
        task: &str,
        position: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let to_vec = |obj: &Bound<'_, PyAny>, what: &str| -> PyResult<Vec<f64>> {
            let n: usize = obj.len().unwrap_or(0);
            with_vector(obj, what, n, |v| Ok(v.to_vec()))
        };
        let position = to_vec(position, "position")?;
        let velocity = match velocity {
            Some(v) if !v.is_none() => Some(to_vec(v, "velocity")?),
            _ => None,
        };
        match &mut self.inner {
            Inner::Live(c) => c
                .set_target(task, &position, velocity.as_deref())
                .map_err(value_error),
            Inner::Scenario(_) => Err(value_error(
                "a scenario's controller keeps the scenario's targets: build a \
                 Controller(robot, tasks, stack, ...) to set them",
            )),
        }
    }

    /// Per task, after the latest step: a TaskReport (name, safety, h (one per row, the task's
    /// units), slack, rho, active, slack_weight).
    fn reports(&self, py: Python<'_>) -> PyResult<Vec<TaskReport>> {
        match &self.inner {
            Inner::Live(c) => Ok(task_reports(py, c, &self.tasks)),
            Inner::Scenario(b) => {
                if b.hierarchy.is_some() {
                    return Err(value_error(
                        "the strict hierarchy (controller = \"hqp\") has no per-task reports",
                    ));
                }
                Ok(task_reports(py, &b.controller, &self.tasks))
            }
        }
    }

    /// The tasks' names, in the order they were given (a velocity_limits task included).
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.tasks.iter().map(|(name, _)| name.clone()).collect()
    }

    /// Number of joints (the length of `q` and `u`).
    #[getter]
    fn dof(&self) -> usize {
        self.n
    }

    /// The command of the latest step, rad/s (a copy).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.u_slice())
    }

    /// The scenario's start configuration (`from_scenario` only; `None` otherwise).
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.scenario
            .as_ref()
            .map(|s| PyArray1::from_slice(py, &s.q0))
    }

    /// The scenario's control period, s (`from_scenario` only; `None` otherwise).
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.scenario.as_ref().map(|s| s.dt)
    }

    /// The scenario's number of steps (`from_scenario` only; `None` otherwise).
    #[getter]
    fn steps(&self) -> Option<usize> {
        self.scenario.as_ref().map(|s| s.steps)
    }

    fn __repr__(&self) -> String {
        format!("Controller(tasks={:?}, dof={})", self.task_names(), self.n)
    }
}

/// Runs a scenario file (`path`) or an embedded scenario (`name`; neither: the default,
/// paper-fig3) to the end, as `cbf run` does.
///
/// overrides: backend, switch, insertion, controller (the words of the `cbf run` flags) and
/// timing (default False: the timing columns are 0, as with `cbf run --no-timing`). Returns
/// (trace, summary): trace a dict of 1-D numpy arrays keyed by the trace.csv column names,
/// summary the summary.json object as a dict.
#[pyfunction]
#[pyo3(signature = (path=None, name=None, **overrides))]
fn run_scenario<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    name: Option<String>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let scenario = load_scenario(path, name.as_deref())?;
    let mut options = RunOptions::default();
    if let Some(overrides) = overrides {
        for (k, v) in overrides.iter() {
            let key: String = k.extract()?;
            if v.is_none() {
                continue;
            }
            match key.as_str() {
                "backend" => options.backend = Some(v.extract()?),
                "switch" => {
                    options.switch =
                        Some(word::<TransitionMethod>("switch", &v.extract::<String>()?)?)
                }
                "insertion" => {
                    options.insertion =
                        Some(word::<InsertionForm>("insertion", &v.extract::<String>()?)?)
                }
                "controller" => {
                    options.controller = Some(word::<ControllerSpec>(
                        "controller",
                        &v.extract::<String>()?,
                    )?)
                }
                "timing" => options.timing = v.extract()?,
                other => {
                    return Err(PyTypeError::new_err(format!(
                        "run_scenario() got an unexpected keyword argument '{other}' \
                         (overrides: backend, switch, insertion, controller, timing)"
                    )))
                }
            }
        }
    }
    let output = py
        .detach(|| sim_run(&scenario, &options, &mut NoObserver))
        .map_err(value_error)?;
    let trace = &output.trace;
    let header = trace.header();
    let rows = trace.len();
    let n = trace.n_joints();
    let m = trace.task_names().len();
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(rows); header.len()];
    for i in 0..rows {
        let mut c = 0;
        let mut push = |v: f64| {
            columns[c].push(v);
            c += 1;
        };
        push(trace.t(i));
        trace.q(i).iter().for_each(|&v| push(v));
        trace.u(i).iter().for_each(|&v| push(v));
        trace.h(i).iter().for_each(|&v| push(v));
        trace.delta(i).iter().for_each(|&v| push(v));
        push(f64::from(trace.iterations(i)));
        push(trace.solve_us(i));
        push(trace.step_us(i));
    }
    debug_assert_eq!(header.len(), 1 + 2 * n + 2 * m + 3);
    let dict = PyDict::new(py);
    for (name, column) in header.iter().zip(columns) {
        if name == "solver_iterations" {
            let ints: Vec<i64> = column.iter().map(|&v| v as i64).collect();
            dict.set_item(name, PyArray1::from_vec(py, ints))?;
        } else {
            dict.set_item(name, PyArray1::from_vec(py, column))?;
        }
    }
    let json = serde_json::to_string(&output.summary).map_err(value_error)?;
    let summary = py.import("json")?.call_method1("loads", (json,))?;
    Ok((dict, summary))
}

/// The names of the embedded scenarios.
#[pyfunction]
fn embedded_scenarios() -> Vec<&'static str> {
    sim::scenario::EMBEDDED.iter().map(|e| e.name).collect()
}

/// The QP backends this build has.
#[pyfunction]
fn backends() -> Vec<&'static str> {
    qp_backends::available_backends().to_vec()
}

/// The extension module.
#[pymodule]
fn _cbf_stack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Controller>()?;
    m.add_class::<TaskReport>()?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(embedded_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(backends, m)?)?;
    Ok(())
}
