//! From TOML text to a checked [`Scenario`]: syntax and schema through serde, then every rule
//! that serde cannot express, each failure naming its field.

use super::schema::{
    ConflictDampingSpec, DampingWord, EventKind, EventSpec, LimitsSpec, RobotSpec, ScenarioFile,
    TargetSpec, TaskKind, TaskSpec, TrajectorySpec,
};
use super::{
    locate, Event, EventAction, Problem, RobotLimits, RobotSource, Scenario, ScenarioError, Target,
    TaskDef, TaskParams, MAX_STEPS,
};
use cbf_core::ConflictDamping;
use std::path::PathBuf;

/// Parses and checks; see [`Scenario::from_toml`].
pub(super) fn parse(
    text: &str,
    origin: &str,
    base_dir: PathBuf,
    default_name: &str,
) -> Result<Scenario, ScenarioError> {
    let file: ScenarioFile = toml::from_str(text).map_err(|e| syntax_error(text, origin, &e))?;
    let err = |field: String, problem: Problem| ScenarioError::new(origin, field, problem);

    let dt = positive(file.dt).map_err(|p| err("dt".into(), p))?;
    let duration = positive(file.duration).map_err(|p| err("duration".into(), p))?;
    let steps_f = (duration / dt).round() + 1.0;
    if steps_f > MAX_STEPS as f64 {
        return Err(err(
            "duration".into(),
            Problem::TooManySteps {
                steps: steps_f,
                max: MAX_STEPS,
            },
        ));
    }
    let l = positive(file.l).map_err(|p| err("l".into(), p))?;
    if !(file.kappa.is_finite() && file.kappa > 1.0) {
        return Err(err(
            "kappa".into(),
            Problem::TooSmall {
                value: file.kappa,
                min: 1.0,
            },
        ));
    }
    let conflict_damping = conflict_damping(file.conflict_damping)
        .map_err(|(f, p)| err(format!("conflict_damping{f}"), p))?;
    let (robot, q0) =
        robot(&file.robot, &base_dir).map_err(|(f, p)| err(format!("robot.{f}"), p))?;
    let limits = robot_limits(file.robot.limits.as_ref())
        .map_err(|(f, p)| err(format!("robot.limits.{f}"), p))?;

    let mut tasks: Vec<TaskDef> = Vec::with_capacity(file.tasks.len());
    for (i, spec) in file.tasks.iter().enumerate() {
        let task = task(spec).map_err(|(f, p)| err(format!("tasks[{i}].{f}"), p))?;
        if let Some(first) = tasks.iter().position(|t| t.name == task.name) {
            return Err(err(
                format!("tasks[{i}].name"),
                Problem::DuplicateTask {
                    name: task.name,
                    first,
                },
            ));
        }
        tasks.push(task);
    }
    let events = events(&file.events, &tasks, duration)
        .map_err(|(i, f, p)| err(format!("events[{i}].{f}"), p))?;
    let sweep = crate::sweep::SweepSpec::check(file.sweep.as_ref(), &tasks)
        .map_err(|(f, p)| err(format!("sweep.{f}"), p))?;

    Ok(Scenario {
        name: file.name.unwrap_or_else(|| default_name.to_owned()),
        origin: origin.to_owned(),
        source: text.to_owned(),
        base_dir,
        dt,
        duration,
        steps: steps_f as usize,
        integrator: file.integrator,
        backend: file.backend,
        l,
        kappa: file.kappa,
        conflict_damping,
        controller: file.controller,
        switch: file.switch,
        insertion: file.insertion,
        robot,
        q0,
        limits,
        tasks,
        events,
        sweep,
        draw_seed: None,
    })
}

/// A serde / TOML error as a [`Problem::Syntax`] at the field its span points into.
fn syntax_error(text: &str, origin: &str, e: &toml::de::Error) -> ScenarioError {
    let at = locate(text, e.span().map_or(0, |s| s.start));
    let message = e.message().trim().replace('\n', " ");
    let message = if message.contains("untagged enum TargetSpec") {
        "expected a list of numbers or a trajectory table (kind = \"ramp\" with from, to, t0, t1, or kind = \"sine\" with center, amplitude, frequency)".to_owned()
    } else {
        message
    };
    ScenarioError::new(
        origin,
        at.field,
        Problem::Syntax {
            line: at.line,
            column: at.column,
            message,
        },
    )
}

type FieldResult<T> = Result<T, (String, Problem)>;

/// The conflict damping of `conflict_damping` (the field suffix names the bad parameter).
fn conflict_damping(spec: Option<ConflictDampingSpec>) -> FieldResult<ConflictDamping> {
    let table = match spec {
        None => return Ok(ConflictDamping::recommended()),
        Some(ConflictDampingSpec::Word(DampingWord::Off)) => return Ok(ConflictDamping::off()),
        Some(ConflictDampingSpec::Table(table)) => table,
    };
    let floor = table.floor.unwrap_or(ConflictDamping::RECOMMENDED_FLOOR);
    let onset = table.onset.unwrap_or(ConflictDamping::RECOMMENDED_ONSET);
    let rate = table.rate.unwrap_or(ConflictDamping::RECOMMENDED_RATE);
    ConflictDamping::new(floor, onset, rate).map_err(|e| {
        let field = match &e {
            cbf_core::ConfigError::OutOfRange { what, .. }
            | cbf_core::ConfigError::NonFinite { what, .. } => {
                format!(".{}", what.trim_start_matches("conflict "))
            }
            _ => String::new(),
        };
        (field, Problem::Controller(e))
    })
}

fn positive(value: f64) -> Result<f64, Problem> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Problem::NotPositive { value })
    }
}

fn finite_all(field: &str, values: &[f64]) -> FieldResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err((
            format!("{field}[{k}]"),
            Problem::NotFinite { value: values[k] },
        )),
        None => Ok(()),
    }
}

fn robot(spec: &RobotSpec, base_dir: &std::path::Path) -> FieldResult<(RobotSource, Vec<f64>)> {
    finite_all("q0", &spec.q0)?;
    let source = match (&spec.builtin, &spec.urdf) {
        (Some(name), None) => {
            if name != "panda" {
                return Err((
                    "builtin".into(),
                    Problem::UnknownRobot { name: name.clone() },
                ));
            }
            for (field, given) in [("base", &spec.base), ("tip", &spec.tip)] {
                if given.is_some() {
                    return Err((field.into(), Problem::NotApplicable { kind: "builtin" }));
                }
            }
            RobotSource::Panda
        }
        (None, Some(path)) => {
            let base = spec
                .base
                .clone()
                .ok_or_else(|| ("base".to_owned(), Problem::Missing { kind: "urdf" }))?;
            let tip = spec
                .tip
                .clone()
                .ok_or_else(|| ("tip".to_owned(), Problem::Missing { kind: "urdf" }))?;
            RobotSource::Urdf {
                path: base_dir.join(path),
                base,
                tip,
            }
        }
        _ => return Err(("builtin".into(), Problem::RobotSource)),
    };
    Ok((source, spec.q0.clone()))
}

/// `[robot.limits]`: every given value finite and `> 0`.
fn robot_limits(spec: Option<&LimitsSpec>) -> FieldResult<RobotLimits> {
    let Some(spec) = spec else {
        return Ok(RobotLimits::default());
    };
    let check = |field: &str, values: &Option<Vec<f64>>| -> FieldResult<Option<Vec<f64>>> {
        if let Some(values) = values {
            for (k, &value) in values.iter().enumerate() {
                positive(value).map_err(|p| (format!("{field}[{k}]"), p))?;
            }
        }
        Ok(values.clone())
    };
    Ok(RobotLimits {
        velocity: check("velocity", &spec.velocity)?,
        acceleration: check("acceleration", &spec.acceleration)?,
        jerk: check("jerk", &spec.jerk)?,
    })
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn task(spec: &TaskSpec) -> FieldResult<TaskDef> {
    if !valid_name(&spec.name) {
        return Err((
            "name".into(),
            Problem::BadName {
                name: spec.name.clone(),
            },
        ));
    }
    let gain = positive(spec.gain).map_err(|p| ("gain".to_owned(), p))?;
    let alpha = positive(spec.alpha).map_err(|p| ("alpha".to_owned(), p))?;
    let kind = spec.kind;
    let k = kind.as_str();
    let used: &[&str] = match kind {
        TaskKind::JointLimits => &[],
        TaskKind::JointPosture => &["target"],
        TaskKind::EePosition => &["target", "offset"],
        TaskKind::VisualPoint => &["target", "camera", "point"],
        TaskKind::KeepSet => &["center", "radius", "offset"],
    };
    let given = [
        ("target", spec.target.is_some()),
        ("offset", spec.offset.is_some()),
        ("camera", spec.camera.is_some()),
        ("point", spec.point.is_some()),
        ("center", spec.center.is_some()),
        ("radius", spec.radius.is_some()),
    ];
    if let Some((field, _)) = given.iter().find(|(f, g)| *g && !used.contains(f)) {
        return Err(((*field).into(), Problem::NotApplicable { kind: k }));
    }
    let need = |field: &str, present: bool| {
        if present {
            Ok(())
        } else {
            Err((field.to_owned(), Problem::Missing { kind: k }))
        }
    };
    let offset = spec.offset.unwrap_or([0.0; 3]);
    finite_all("offset", &offset)?;
    let params = match kind {
        TaskKind::JointLimits => TaskParams::JointLimits,
        TaskKind::JointPosture => {
            need("target", spec.target.is_some())?;
            TaskParams::JointPosture {
                target: target(spec.target.as_ref(), None)?,
            }
        }
        TaskKind::EePosition => {
            need("target", spec.target.is_some())?;
            TaskParams::EePosition {
                target: target(spec.target.as_ref(), Some(3))?,
                offset,
            }
        }
        TaskKind::VisualPoint => {
            need("target", spec.target.is_some())?;
            need("camera", spec.camera.is_some())?;
            need("point", spec.point.is_some())?;
            let camera = spec
                .camera
                .as_ref()
                .map(|c| (c.xyz, c.rpy))
                .unwrap_or_default();
            finite_all("camera.xyz", &camera.0)?;
            finite_all("camera.rpy", &camera.1)?;
            let point = spec.point.unwrap_or_default();
            finite_all("point", &point)?;
            TaskParams::VisualPoint {
                camera_xyz: camera.0,
                camera_rpy: camera.1,
                point,
                target: target(spec.target.as_ref(), Some(2))?,
            }
        }
        TaskKind::KeepSet => {
            need("center", spec.center.is_some())?;
            need("radius", spec.radius.is_some())?;
            let center = spec.center.unwrap_or_default();
            finite_all("center", &center)?;
            let radius =
                positive(spec.radius.unwrap_or_default()).map_err(|p| ("radius".to_owned(), p))?;
            TaskParams::KeepSet {
                center,
                radius,
                offset,
            }
        }
    };
    let safety = spec
        .safety
        .unwrap_or(matches!(kind, TaskKind::JointLimits | TaskKind::KeepSet));
    if matches!(kind, TaskKind::JointLimits) && !safety {
        return Err((
            "safety".into(),
            Problem::NotApplicable {
                kind: "joint_limits (always safety-critical)",
            },
        ));
    }
    Ok(TaskDef {
        name: spec.name.clone(),
        gain,
        alpha,
        safety,
        kind: params,
    })
}

/// Checks a target's values and length (`dim`: required length, `None` when only the robot knows).
fn target(spec: Option<&TargetSpec>, dim: Option<usize>) -> FieldResult<Target> {
    let spec = spec.ok_or_else(|| ("target".to_owned(), Problem::Missing { kind: "this task" }))?;
    let check_len = |field: &str, v: &[f64], expected: usize| {
        if v.len() == expected {
            Ok(())
        } else {
            Err((
                field.to_owned(),
                Problem::Length {
                    expected,
                    got: v.len(),
                },
            ))
        }
    };
    let target = match spec {
        TargetSpec::Constant(v) => {
            finite_all("target", v)?;
            Target::Constant(v.clone())
        }
        TargetSpec::Trajectory(TrajectorySpec::Ramp { from, to, t0, t1 }) => {
            finite_all("target.from", from)?;
            finite_all("target.to", to)?;
            check_len("target.to", to, from.len())?;
            finite_all("target.t0", &[*t0])?;
            if !(t1.is_finite() && t1 > t0) {
                return Err(("target.t1".into(), Problem::EmptyRamp { t0: *t0, t1: *t1 }));
            }
            Target::Ramp {
                from: from.clone(),
                to: to.clone(),
                t0: *t0,
                t1: *t1,
            }
        }
        TargetSpec::Trajectory(TrajectorySpec::Sine {
            center,
            amplitude,
            frequency,
            phase,
        }) => {
            finite_all("target.center", center)?;
            finite_all("target.amplitude", amplitude)?;
            check_len("target.amplitude", amplitude, center.len())?;
            let frequency = positive(*frequency).map_err(|p| ("target.frequency".to_owned(), p))?;
            finite_all("target.phase", &[*phase])?;
            Target::Sine {
                center: center.clone(),
                amplitude: amplitude.clone(),
                frequency,
                phase: *phase,
            }
        }
    };
    if let Some(expected) = dim {
        if target.dim() != expected {
            return Err((
                "target".into(),
                Problem::Length {
                    expected,
                    got: target.dim(),
                },
            ));
        }
    }
    Ok(target)
}

/// Checks the schedule by replaying it on a stack of levels.
fn events(
    specs: &[EventSpec],
    tasks: &[TaskDef],
    duration: f64,
) -> Result<Vec<Event>, (usize, String, Problem)> {
    let mut levels: Vec<Vec<usize>> = Vec::new();
    let mut out = Vec::with_capacity(specs.len());
    let mut previous = 0.0;
    for (i, spec) in specs.iter().enumerate() {
        let fail = |field: &str, p: Problem| (i, field.to_owned(), p);
        if !spec.t.is_finite() || spec.t < 0.0 || spec.t > duration {
            return Err(fail(
                "t",
                Problem::OutsideRun {
                    t: spec.t,
                    duration,
                },
            ));
        }
        if spec.t < previous {
            return Err(fail(
                "t",
                Problem::OutOfOrder {
                    t: spec.t,
                    previous,
                },
            ));
        }
        previous = spec.t;
        if !(spec.tau.is_finite() && spec.tau >= 0.0) {
            return Err(fail("tau", Problem::NotFinite { value: spec.tau }));
        }
        let kind = spec.kind.as_str();
        let lookup = |field: &str, name: &str| -> Result<usize, (usize, String, Problem)> {
            let idx = tasks.iter().position(|t| t.name == name).ok_or_else(|| {
                fail(
                    field,
                    Problem::UnknownTask {
                        name: name.to_owned(),
                    },
                )
            })?;
            if tasks[idx].safety {
                return Err(fail(
                    field,
                    Problem::SafetyScheduled {
                        name: name.to_owned(),
                    },
                ));
            }
            Ok(idx)
        };
        let level_of =
            |levels: &[Vec<usize>], task: usize| levels.iter().position(|l| l.contains(&task));
        let forbid = |field: &str, present: bool| {
            if present {
                Err(fail(field, Problem::NotApplicable { kind }))
            } else {
                Ok(())
            }
        };
        let action = match spec.kind {
            EventKind::Insert | EventKind::Remove => {
                forbid("tasks", spec.tasks.is_some())?;
                let name = spec
                    .task
                    .as_deref()
                    .ok_or_else(|| fail("task", Problem::Missing { kind }))?;
                let task = lookup("task", name)?;
                let current = level_of(&levels, task);
                if spec.kind == EventKind::Insert {
                    if current.is_some() {
                        return Err(fail(
                            "task",
                            Problem::AlreadyInStack {
                                name: name.to_owned(),
                                t: spec.t,
                            },
                        ));
                    }
                    match spec.level {
                        Some(level) if level < levels.len() => levels[level].push(task),
                        Some(level) if level > levels.len() => {
                            return Err(fail(
                                "level",
                                Problem::NoSuchLevel {
                                    level,
                                    levels: levels.len(),
                                    t: spec.t,
                                },
                            ))
                        }
                        _ => levels.push(vec![task]),
                    }
                    EventAction::Insert {
                        task,
                        level: spec.level,
                    }
                } else {
                    forbid("level", spec.level.is_some())?;
                    let at = current.ok_or_else(|| {
                        fail(
                            "task",
                            Problem::NotInStack {
                                name: name.to_owned(),
                                t: spec.t,
                            },
                        )
                    })?;
                    levels[at].retain(|&x| x != task);
                    if levels[at].is_empty() {
                        levels.remove(at);
                    }
                    EventAction::Remove { task }
                }
            }
            EventKind::Swap => {
                forbid("task", spec.task.is_some())?;
                forbid("level", spec.level.is_some())?;
                let [na, nb] = spec
                    .tasks
                    .as_ref()
                    .ok_or_else(|| fail("tasks", Problem::Missing { kind }))?;
                if na == nb {
                    return Err(fail("tasks", Problem::SwapWithItself { name: na.clone() }));
                }
                let (a, b) = (lookup("tasks[0]", na)?, lookup("tasks[1]", nb)?);
                let la = level_of(&levels, a).ok_or_else(|| {
                    fail(
                        "tasks[0]",
                        Problem::NotInStack {
                            name: na.clone(),
                            t: spec.t,
                        },
                    )
                })?;
                let lb = level_of(&levels, b).ok_or_else(|| {
                    fail(
                        "tasks[1]",
                        Problem::NotInStack {
                            name: nb.clone(),
                            t: spec.t,
                        },
                    )
                })?;
                if la != lb {
                    levels[la].retain(|&x| x != a);
                    levels[la].push(b);
                    levels[lb].retain(|&x| x != b);
                    levels[lb].push(a);
                }
                EventAction::Swap { a, b }
            }
        };
        out.push(Event {
            t: spec.t,
            tau: spec.tau,
            profile: spec.profile,
            action,
        });
    }
    Ok(out)
}
