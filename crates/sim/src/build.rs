//! From a checked [`Scenario`] to a running controller: the kinematic chain, the tasks, the
//! schedule `K(t), rho(t)` and the QP backend. What needs the robot (the length of `q0`, a camera
//! that sees its point from the front at `q0`) is checked here, with errors naming the field.

use crate::limits::CommandLimits;
use crate::scenario::{
    ControllerSpec, EventAction, Problem, RobotSource, Scenario, ScenarioError, Target, TaskDef,
};
use crate::simulate::RunOptions;
use cbf_core::robot::RobotSystem;
use cbf_core::{
    Barrier, CbfTask, ClassK, Controller, ControllerBuilder, FixedTarget, HqpController, StepError,
    StepInfo, Tracking,
};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3};
use priority::{Event, InsertionForm, Schedule, ScheduleSpec, Slot, TaskSet, TransitionMethod};
use qp_backends::{AnySettings, AnySolver, Backend};
use robot_kin::{Camera, Frame, KinematicsCache, SerialChain};

/// The controller type every scenario runs.
pub type ScenarioController = Controller<RobotSystem, AnySolver, Schedule>;

/// A scenario made ready to run.
pub struct Built {
    /// The controller, tasks in scenario order.
    pub controller: ScenarioController,
    /// With `controller = "hqp"`: the strict hierarchy that runs instead (over a controller of
    /// its own with the same tasks), and the levels the events give it over time.
    pub hierarchy: Option<Hierarchy>,
    /// The backend's name.
    pub backend: &'static str,
    /// The transition method word.
    pub switch: &'static str,
    /// The insertion form word.
    pub insertion: &'static str,
    /// The robot is the built-in Panda.
    pub panda: bool,
    /// What the summary checks the commands against (`limits_ok`).
    pub limits: CommandLimits,
}

/// The strict hierarchy of a scenario: an [`HqpController`] and the levels of its soft tasks,
/// switched at each event's start time (an insertion adds the task at once, a removal takes it
/// out, a swap exchanges two levels; `tau` and the profile play no part).
pub struct Hierarchy {
    /// The hierarchy of QPs.
    pub hqp: HqpController<RobotSystem, AnySolver, Schedule>,
    /// The events, in time order: start time and action.
    events: Vec<(f64, EventAction)>,
    /// Events applied so far.
    applied: usize,
    /// The current levels (task indices), highest first.
    levels: Vec<Vec<usize>>,
    /// Task names, by index.
    names: Vec<String>,
}

impl Hierarchy {
    fn new(
        scenario: &Scenario,
        hqp: HqpController<RobotSystem, AnySolver, Schedule>,
    ) -> Result<Self, ScenarioError> {
        let mut hierarchy = Self {
            hqp,
            events: scenario
                .events
                .iter()
                .map(|e| (e.t, e.action.clone()))
                .collect(),
            applied: 0,
            levels: Vec::new(),
            names: scenario.tasks.iter().map(|t| t.name.clone()).collect(),
        };
        // Every hierarchy the events lead to, set once here, so that `advance` cannot fail.
        let refused = |e| scenario.error("controller", Problem::Controller(e));
        hierarchy.set().map_err(refused)?;
        for k in 0..hierarchy.events.len() {
            apply(&mut hierarchy.levels, &hierarchy.events[k].1);
            hierarchy.set().map_err(refused)?;
        }
        hierarchy.levels.clear();
        hierarchy.set().map_err(refused)?;
        Ok(hierarchy)
    }

    /// Applies the events that start at or before `t`; sets the new levels if they changed
    /// (allocates then, at event times only). A `t` before the last event applied starts again
    /// from the empty hierarchy.
    pub fn advance(&mut self, t: f64) {
        if self.applied > 0 && t < self.events[self.applied - 1].0 {
            self.applied = 0;
            self.levels.clear();
            self.set()
                .expect("every hierarchy of the events was set at build");
        }
        let before = self.applied;
        while let Some((start, action)) = self.events.get(self.applied) {
            if *start > t {
                break;
            }
            apply(&mut self.levels, action);
            self.applied += 1;
        }
        if self.applied != before {
            self.set()
                .expect("every hierarchy of the events was set at build");
        }
    }

    fn set(&mut self) -> Result<(), cbf_core::ConfigError> {
        let names: Vec<Vec<&str>> = (self.levels.iter())
            .map(|l| l.iter().map(|&i| self.names[i].as_str()).collect())
            .collect();
        self.hqp.set_levels(&names)
    }

    /// The current levels (task indices), highest first.
    pub fn levels(&self) -> &[Vec<usize>] {
        &self.levels
    }
}

/// The levels of the soft tasks (task indices, highest first) once every event of `scenario`
/// has taken effect.
pub fn final_levels(scenario: &Scenario) -> Vec<Vec<usize>> {
    let mut levels = Vec::new();
    for e in &scenario.events {
        apply(&mut levels, &e.action);
    }
    levels
}

/// One event on a stack of levels (task indices, highest first), at once.
fn apply(levels: &mut Vec<Vec<usize>>, action: &EventAction) {
    match *action {
        EventAction::Insert { task, level } => match level {
            Some(l) if l < levels.len() => levels[l].push(task),
            _ => levels.push(vec![task]),
        },
        EventAction::Remove { task } => {
            for level in levels.iter_mut() {
                level.retain(|&x| x != task);
            }
            levels.retain(|l| !l.is_empty());
        }
        EventAction::Swap { a, b } => {
            let find = |x: usize| levels.iter().position(|l| l.contains(&x));
            if let (Some(la), Some(lb)) = (find(a), find(b)) {
                if la != lb {
                    for x in levels[la].iter_mut().filter(|x| **x == a) {
                        *x = b;
                    }
                    for x in levels[lb].iter_mut().filter(|x| **x == b) {
                        *x = a;
                    }
                }
            }
        }
    }
}

impl Built {
    /// One control step of whichever controller the scenario runs.
    ///
    /// # Errors
    /// The controller's [`cbf_core::StepError`].
    pub fn step(&mut self, x: &[f64], t: f64) -> Result<StepInfo, StepError> {
        match &mut self.hierarchy {
            Some(h) => h.hqp.step(x, t),
            None => self.controller.step(x, t),
        }
    }

    /// The command of the last step.
    pub fn u(&self) -> &[f64] {
        match &self.hierarchy {
            Some(h) => h.hqp.u(),
            None => self.controller.u(),
        }
    }
}

impl std::fmt::Debug for Built {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Built")
            .field("backend", &self.backend)
            .field("switch", &self.switch)
            .finish_non_exhaustive()
    }
}

impl cbf_core::Target for Target {
    fn dim(&self) -> usize {
        Target::dim(self)
    }
    fn at(&self, t: f64, position: &mut [f64], velocity: &mut [f64]) {
        self.value_at(t, position);
        self.rate_at(t, velocity);
    }
    /// A finite constant is read in place; a non-finite one goes through
    /// [`at`](cbf_core::Target::at), whose check names it ("tracking target").
    fn constant(&self) -> Option<&[f64]> {
        match self {
            Target::Constant(v) if v.iter().all(|x| x.is_finite()) => Some(v),
            _ => None,
        }
    }
}

/// Builds the controller of `scenario` with the overrides of `options`.
///
/// # Errors
/// A [`ScenarioError`] naming the field: an unreadable or invalid URDF, a `q0` or target of the
/// wrong length, a point behind the camera at `q0`, an unknown backend.
pub fn build(scenario: &Scenario, options: &RunOptions) -> Result<Built, ScenarioError> {
    let mut built = build_slack(scenario, options)?;
    if options.controller.unwrap_or(scenario.controller) == ControllerSpec::Hqp {
        // The hierarchy owns a controller of its own (the same tasks and rows); `controller`
        // stays for its kinematics and names.
        let inner = build_slack(scenario, options)?.controller;
        let settings = AnySettings::for_backend(
            Backend::from_name(built.backend).expect("the backend was resolved"),
        );
        let hqp = HqpController::new(inner, settings)
            .map_err(|e| scenario.error("controller", Problem::Controller(e)))?;
        built.hierarchy = Some(Hierarchy::new(scenario, hqp)?);
    }
    Ok(built)
}

/// The slack controller of `scenario` (the paper's QP), as [`build`] without the hierarchy.
fn build_slack(scenario: &Scenario, options: &RunOptions) -> Result<Built, ScenarioError> {
    let chain = chain(scenario)?;
    let n = chain.dof();
    if scenario.q0.len() != n {
        return Err(scenario.error(
            "robot.q0",
            Problem::Length {
                expected: n,
                got: scenario.q0.len(),
            },
        ));
    }
    let limits = command_limits(scenario, &chain)?;
    let (builder, backend) =
        controller_builder(scenario, &chain, Some(&scenario.q0), options, false)?;
    let switch = options.switch.unwrap_or(scenario.switch);
    let insertion = options.insertion.unwrap_or(scenario.insertion);

    let schedule = schedule(scenario, switch, insertion)?;
    let settings = AnySettings::for_backend(backend);
    // Warm starts on (the builder's default): the controller uses them when the backend can
    // (the active-set method); an interior-point method starts afresh anyway.
    let controller = builder
        .build::<AnySolver, _>(schedule, settings)
        .map_err(|e| scenario.error("tasks", Problem::Controller(e)))?;
    Ok(Built {
        controller,
        hierarchy: None,
        backend: backend.name(),
        switch: switch.as_str(),
        insertion: insertion.as_str(),
        panda: scenario.robot == RobotSource::Panda,
        limits,
    })
}

/// The tasks of `scenario` on `chain`, in scenario order, in a [`ControllerBuilder`] with the
/// scenario's slack weight and conflict damping, and the backend that `options` or the scenario
/// names: what [`build`] turns into a controller with the scenario's schedule, for a caller that
/// brings a prioritization of its own (a `priority::LiveSchedule` fed events while it runs). The
/// checks and error messages are those of [`build`]: a visual task's point must be in front of
/// its camera at `check_q` (`None`: not checked). With `settable_targets`, every constant target is a
/// [`cbf_core::FixedTarget`], which `Controller::set_target` can change between steps (the
/// scenario's own runs keep theirs as read).
///
/// # Errors
/// A [`ScenarioError`] naming the field, as [`build`].
pub fn controller_builder(
    scenario: &Scenario,
    chain: &SerialChain,
    check_q: Option<&[f64]>,
    options: &RunOptions,
    settable_targets: bool,
) -> Result<(ControllerBuilder<RobotSystem>, Backend), ScenarioError> {
    let backend_name = options
        .backend
        .as_deref()
        .or(scenario.backend.as_deref())
        .unwrap_or(Backend::DEFAULT.name());
    let field = if options.backend.is_some() {
        "--backend"
    } else {
        "backend"
    };
    let backend = Backend::from_name(backend_name).map_err(|_| {
        scenario.error(
            field,
            Problem::UnknownBackend {
                name: backend_name.to_owned(),
                available: qp_backends::available_backends().join(", "),
            },
        )
    })?;
    let mut cache = KinematicsCache::new(chain);
    if let Some(q) = check_q {
        chain
            .forward(q, &mut cache)
            .map_err(|e| scenario.error("robot.q0", Problem::Kinematics(e)))?;
    }
    let system = RobotSystem::new(chain.clone());
    let mut builder = ControllerBuilder::new(system)
        .slack_weight(scenario.l)
        .conflict_damping(scenario.conflict_damping)
        .time_solves(options.timing);
    let checked = check_q.map(|_| &cache);
    for (index, task) in scenario.tasks.iter().enumerate() {
        let cx = TaskContext {
            scenario,
            chain,
            checked,
            settable_targets,
            index,
            task,
        };
        builder = task.kind.add_to(&cx, builder)?;
    }
    Ok((builder, backend))
}

/// What a task kind's construction ([`crate::scenario::tasks`]) works with: the scenario, the
/// chain, the task, and the helpers that name its fields in errors.
pub(crate) struct TaskContext<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Its chain.
    pub chain: &'a SerialChain,
    /// The forward kinematics at the configuration to check against (`None`: not checked).
    pub checked: Option<&'a KinematicsCache>,
    /// Constant targets become settable ([`controller_builder`]).
    pub settable_targets: bool,
    /// The task's index in the scenario.
    pub index: usize,
    /// The task.
    pub task: &'a TaskDef,
}

impl TaskContext<'_> {
    /// `tasks[i].KEY`.
    pub fn field(&self, key: &str) -> String {
        format!("tasks[{}].{key}", self.index)
    }

    /// An error about `key` of the task.
    pub fn error(&self, key: &str, problem: Problem) -> ScenarioError {
        self.scenario.error(self.field(key), problem)
    }

    /// The controller's refusal of `key` of the task.
    pub fn bad(&self, key: &str, e: cbf_core::ConfigError) -> ScenarioError {
        self.error(key, Problem::Controller(e))
    }

    /// The class-K function `alpha h` of the task.
    pub fn gamma(&self) -> Result<ClassK, ScenarioError> {
        ClassK::linear(self.task.alpha).map_err(|e| self.bad("alpha", e))
    }

    /// The tracking barrier `-gain |y - y_d(t)|^2` of `target` (settable when the context says).
    pub fn tracking(&self, target: &Target) -> Result<Tracking<TaskTarget>, ScenarioError> {
        let target =
            task_target(target, self.settable_targets).map_err(|e| self.bad("target", e))?;
        Tracking::new(self.task.gain, target).map_err(|e| self.bad("target", e))
    }

    /// The target of a task (settable when the context says; see [`controller_builder`]).
    pub fn target(&self, target: &Target) -> Result<TaskTarget, ScenarioError> {
        task_target(target, self.settable_targets).map_err(|e| self.bad("target", e))
    }

    /// The task, safety-critical or soft as the scenario says.
    pub fn criticality<O, B: Barrier>(
        &self,
        output: O,
        barrier: B,
        gamma: ClassK,
    ) -> CbfTask<O, B> {
        criticality(self.task.safety, output, barrier, gamma)
    }

    /// The frame of `link` (the tip when `None`) moved by `offset` (m, in the link frame): a
    /// link that is not on the chain is an error naming the task's `link`.
    pub fn frame_on(&self, link: Option<&str>, offset: &[f64; 3]) -> Result<Frame, ScenarioError> {
        frame_on_link(self.chain, link, offset).map_err(|p| self.error("link", p))
    }

    /// The criticality of the task (its `safety`).
    pub fn criticality_word(&self) -> cbf_core::Criticality {
        if self.task.safety {
            cbf_core::Criticality::Safety
        } else {
            cbf_core::Criticality::Soft
        }
    }

    /// `builder` with the task added under its name.
    pub fn add(
        &self,
        builder: ControllerBuilder<RobotSystem>,
        task: impl cbf_core::Task<RobotSystem> + 'static,
    ) -> ControllerBuilder<RobotSystem> {
        builder.task(&self.task.name, task)
    }
}

/// The target of a tracking task: as the scenario has it, or settable (a constant only).
fn task_target(target: &Target, settable: bool) -> Result<TaskTarget, cbf_core::ConfigError> {
    Ok(match target {
        Target::Constant(value) if settable => {
            TaskTarget::Settable(FixedTarget::new(value.clone())?)
        }
        other => TaskTarget::Scenario(other.clone()),
    })
}

/// A tracking task's target: the scenario's, or one that can be set between steps.
#[derive(Debug, Clone)]
pub(crate) enum TaskTarget {
    Scenario(Target),
    Settable(FixedTarget),
    /// A pose's position (3) then roll, pitch, yaw (3), one of them moving.
    Pose(Box<(Target, Target)>),
}

impl cbf_core::Target for TaskTarget {
    fn dim(&self) -> usize {
        match self {
            TaskTarget::Scenario(t) => cbf_core::Target::dim(t),
            TaskTarget::Settable(t) => t.dim(),
            TaskTarget::Pose(pose) => pose.0.dim() + pose.1.dim(),
        }
    }
    fn at(&self, t: f64, position: &mut [f64], velocity: &mut [f64]) {
        match self {
            TaskTarget::Scenario(x) => cbf_core::Target::at(x, t, position, velocity),
            TaskTarget::Settable(x) => x.at(t, position, velocity),
            TaskTarget::Pose(pose) => {
                let k = pose.0.dim();
                let (p, r) = position.split_at_mut(k);
                let (v, w) = velocity.split_at_mut(k);
                cbf_core::Target::at(&pose.0, t, p, v);
                cbf_core::Target::at(&pose.1, t, r, w);
            }
        }
    }
    fn constant(&self) -> Option<&[f64]> {
        match self {
            TaskTarget::Scenario(t) => cbf_core::Target::constant(t),
            TaskTarget::Settable(t) => t.constant(),
            TaskTarget::Pose(_) => None,
        }
    }
    fn set(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), cbf_core::SetTargetError> {
        match self {
            TaskTarget::Scenario(t) => cbf_core::Target::set(t, position, velocity),
            TaskTarget::Settable(t) => t.set(position, velocity),
            // Built only when the position or the orientation moves: a function of time.
            TaskTarget::Pose(_) => Err(cbf_core::SetTargetError::NotSettable {
                why: "the pose target is a function of time",
            }),
        }
    }
}

/// The controlled point of a position or keep-set task: `offset` (m) in the tip frame.
pub(crate) fn point_on_tip(chain: &SerialChain, offset: &[f64; 3]) -> Frame {
    chain.tip_frame().offset_by(IsometryMatrix3::from_parts(
        Translation3::new(offset[0], offset[1], offset[2]),
        Rotation3::identity(),
    ))
}

/// The frame of `link` of `chain` (the tip when `None`) moved by `offset` (m, link frame).
///
/// # Errors
/// [`Problem::UnknownLink`] (listing the chain's links) for a link that is not on the chain.
pub(crate) fn frame_on_link(
    chain: &SerialChain,
    link: Option<&str>,
    offset: &[f64; 3],
) -> Result<Frame, Problem> {
    let Some(link) = link else {
        return Ok(point_on_tip(chain, offset));
    };
    let offset = IsometryMatrix3::from_parts(
        Translation3::new(offset[0], offset[1], offset[2]),
        Rotation3::identity(),
    );
    chain.frame(link, offset).map_err(|e| match e {
        robot_kin::ModelError::LinkNotOnChain { .. } => Problem::UnknownLink {
            name: link.to_owned(),
            links: chain.link_names().collect::<Vec<_>>().join(", "),
        },
        other => Problem::Urdf(other),
    })
}

/// The camera of a visual task: mounted at `xyz` (m), `rpy` (rad) in the tip frame.
pub(crate) fn camera_on_tip(chain: &SerialChain, xyz: &[f64; 3], rpy: &[f64; 3]) -> Camera {
    let mount = IsometryMatrix3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    );
    Camera::new(chain.tip_frame().offset_by(mount))
}

/// The limits the summary checks the commands against: each list of `[robot.limits]` where the
/// scenario gives it (one value per joint of the chain), else the robot's own: the velocity
/// limits of the URDF's `<limit>` elements (no acceleration or jerk limits), or the built-in
/// Panda's data sheet.
fn command_limits(
    scenario: &Scenario,
    chain: &SerialChain,
) -> Result<CommandLimits, ScenarioError> {
    let own = match scenario.robot {
        RobotSource::Panda => crate::franka::limits(),
        RobotSource::Urdf { .. } => CommandLimits {
            velocity: chain.velocity_limits().to_vec(),
            acceleration: None,
            jerk: None,
        },
    };
    let n = chain.dof();
    let pick = |key: &str, given: &Option<Vec<f64>>, own: Option<Vec<f64>>| match given {
        Some(values) if values.len() != n => Err(scenario.error(
            format!("robot.limits.{key}"),
            Problem::Length {
                expected: n,
                got: values.len(),
            },
        )),
        Some(values) => Ok(Some(values.clone())),
        None => Ok(own),
    };
    let given = &scenario.limits;
    Ok(CommandLimits {
        velocity: pick("velocity", &given.velocity, Some(own.velocity))?.unwrap_or_default(),
        acceleration: pick("acceleration", &given.acceleration, own.acceleration)?,
        jerk: pick("jerk", &given.jerk, own.jerk)?,
    })
}

fn criticality<O, B: Barrier>(safety: bool, output: O, barrier: B, gamma: ClassK) -> CbfTask<O, B> {
    if safety {
        CbfTask::safety(output, barrier, gamma)
    } else {
        CbfTask::soft(output, barrier, gamma)
    }
}

/// The kinematic chain of `scenario`'s robot (the built-in Panda or its URDF).
pub(crate) fn chain(scenario: &Scenario) -> Result<SerialChain, ScenarioError> {
    match &scenario.robot {
        RobotSource::Panda => Ok(SerialChain::panda()),
        RobotSource::Urdf { path, base, tip } => {
            if let Err(e) = std::fs::metadata(path) {
                return Err(scenario.error(
                    "robot.urdf",
                    Problem::Unreadable {
                        path: path.display().to_string(),
                        reason: e.to_string(),
                    },
                ));
            }
            SerialChain::from_urdf_file(path, base, tip)
                .map_err(|e| scenario.error("robot.urdf", Problem::Urdf(e)))
        }
    }
}

/// The schedule: soft tasks in scenario order are the columns of `K`; the stack starts empty and
/// the events insert, remove and swap.
fn schedule(
    scenario: &Scenario,
    switch: TransitionMethod,
    insertion: InsertionForm,
) -> Result<Schedule, ScenarioError> {
    let soft: Vec<&str> = scenario
        .tasks
        .iter()
        .filter(|t| !t.safety)
        .map(|t| t.name.as_str())
        .collect();
    let bad = |e| scenario.error("events", Problem::Schedule(e));
    let tasks = TaskSet::new(soft.iter().copied()).map_err(bad)?;
    let name = |i: usize| scenario.tasks[i].name.clone();
    let events = scenario
        .events
        .iter()
        .map(|e| {
            let profile = e.profile;
            match e.action {
                EventAction::Insert { task, level } => Event::insert(
                    e.t,
                    e.tau,
                    profile,
                    name(task),
                    level.map_or(Slot::Bottom, Slot::Join),
                ),
                EventAction::Remove { task } => Event::remove(e.t, e.tau, profile, name(task)),
                EventAction::Swap { a, b } => Event::swap(e.t, e.tau, profile, name(a), name(b)),
            }
        })
        .collect();
    let spec = ScheduleSpec {
        tasks,
        initial: Vec::new(),
        events,
        kappa: scenario.kappa,
        method: switch,
        insertion_form: insertion,
    };
    Schedule::new(&spec).map_err(bad)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A finite constant target is read in place, with the same value `at` writes; a moving or a
    /// non-finite one is not (the latter is then reported by the tracking barrier's check).
    #[test]
    fn only_finite_constant_targets_are_read_in_place() {
        let constant = Target::Constant(vec![0.4, -0.1, 0.6]);
        let (mut position, mut velocity) = ([9.0; 3], [9.0; 3]);
        cbf_core::Target::at(&constant, 3.0, &mut position, &mut velocity);
        assert_eq!(cbf_core::Target::constant(&constant), Some(&position[..]));
        assert_eq!(velocity, [0.0; 3]);
        let ramp = Target::Ramp {
            from: vec![0.0],
            to: vec![1.0],
            t0: 0.0,
            t1: 1.0,
        };
        assert_eq!(cbf_core::Target::constant(&ramp), None);
        let bad = Target::Constant(vec![0.0, f64::NAN]);
        assert_eq!(cbf_core::Target::constant(&bad), None);
    }

    /// The default scenario's controller warm-starts on the active-set backend and not on
    /// Clarabel, as each backend answers for itself (no name is compared); and on the active-set
    /// backend the warm start shows: after the first steps, most solves need no dual iteration.
    #[cfg(all(feature = "active-set", feature = "clarabel"))]
    #[test]
    fn the_controller_warm_starts_where_the_backend_can() {
        let scenario = crate::scenario::default_scenario().load().unwrap();
        for backend in [Backend::ActiveSet, Backend::Clarabel] {
            let options = RunOptions {
                backend: Some(backend.name().to_owned()),
                ..RunOptions::default()
            };
            let mut controller = build(&scenario, &options).unwrap().controller;
            assert_eq!(
                controller.warm_starts(),
                backend == Backend::ActiveSet,
                "{backend}"
            );
            let mut q = scenario.q0.clone();
            let mut without_iterations = 0;
            for k in 0..200 {
                let info = controller.step(&q, k as f64 * scenario.dt).unwrap();
                assert!(info.is_solved(), "{backend} step {k}");
                without_iterations += usize::from(info.iterations == 0);
                for (qi, ui) in q.iter_mut().zip(controller.u()) {
                    *qi += scenario.dt * ui;
                }
            }
            match backend {
                Backend::ActiveSet => assert!(without_iterations > 150, "{without_iterations}"),
                _ => assert_eq!(without_iterations, 0),
            }
        }
    }
}
