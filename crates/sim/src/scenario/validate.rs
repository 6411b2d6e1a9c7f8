//! From TOML text to a checked [`Scenario`]: syntax and schema through serde, then every rule
//! that serde cannot express, each failure naming its field.

use super::schema::{
    ConflictDampingSpec, DampingWord, EventKind, EventSpec, LimitsSpec, RobotSpec, ScenarioFile,
    TaskSpec,
};
use super::tasks::check::{finite_all, positive};
use super::tasks::{FieldResult, TaskKeys};
use super::{
    locate, Event, EventAction, Problem, RobotLimits, RobotSource, Scenario, ScenarioError,
    TaskDef, MAX_STEPS,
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
    // The keys of each task's kind, read as the file is (type errors before any check).
    let mut keys = Vec::with_capacity(file.tasks.len());
    for spec in &file.tasks {
        keys.push(spec.kind.read(&spec.keys, text).map_err(|e| {
            let offset = e.offset.unwrap_or(0);
            syntax_at(text, origin, offset, &e.message)
        })?);
    }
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
    let spheres = super::geometry::check_spheres(file.robot.spheres.as_ref())
        .map_err(|(f, p)| err(format!("robot.spheres{f}"), p))?;
    let obstacles = super::geometry::check_obstacles(&file.obstacles)
        .map_err(|(f, p)| err(format!("obstacles{f}"), p))?;

    let mut tasks: Vec<TaskDef> = Vec::with_capacity(file.tasks.len());
    for (i, (spec, keys)) in file.tasks.iter().zip(keys).enumerate() {
        let task = task(spec, keys).map_err(|(f, p)| err(format!("tasks[{i}].{f}"), p))?;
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
        spheres,
        obstacles,
        tasks,
        events,
        sweep,
        draw_seed: None,
    })
}

/// A serde / TOML error as a [`Problem::Syntax`] at the field its span points into.
fn syntax_error(text: &str, origin: &str, e: &toml::de::Error) -> ScenarioError {
    syntax_at(text, origin, e.span().map_or(0, |s| s.start), e.message())
}

/// A [`Problem::Syntax`] with serde's `message` at byte `offset` of `text`.
fn syntax_at(text: &str, origin: &str, offset: usize, message: &str) -> ScenarioError {
    let at = locate(text, offset);
    let message = message.trim().replace('\n', " ");
    let message = if message.contains("untagged enum TargetSpec") {
        "expected a list of numbers or a trajectory table (kind = \"ramp\" with from, to, t0, t1, or kind = \"sine\" with center, amplitude, frequency)".to_owned()
    } else if message.contains("untagged enum SpheresSpec") {
        "expected \"panda\" or [[robot.spheres]] tables with link, xyz, radius".to_owned()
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

/// A name of a task or an obstacle: letters, digits, `_` and `-` (it goes into CSV headers).
pub(super) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Checks a task: the keys every task has, then those of its kind ([`super::tasks`]), which
/// refuses the keys of other kinds.
fn task(spec: &TaskSpec, keys: TaskKeys) -> FieldResult<TaskDef> {
    if !valid_name(&spec.name) {
        return Err((
            "name".into(),
            Problem::BadName {
                name: spec.name.clone(),
            },
        ));
    }
    let kind = spec.kind;
    let (gain, alpha) = if kind.takes_gains() {
        let gain = positive(spec.gain.unwrap_or(f64::NAN)).map_err(|p| ("gain".to_owned(), p))?;
        let alpha =
            positive(spec.alpha.unwrap_or(f64::NAN)).map_err(|p| ("alpha".to_owned(), p))?;
        (gain, alpha)
    } else {
        let given = [
            ("gain", spec.gain.is_some()),
            ("alpha", spec.alpha.is_some()),
            ("safety", spec.safety.is_some()),
        ];
        if let Some((field, _)) = given.iter().find(|(_, g)| *g) {
            return Err((
                (*field).into(),
                Problem::NotApplicable {
                    kind: kind.as_str(),
                },
            ));
        }
        (1.0, 1.0)
    };
    let own = kind.keys();
    if let Some(field) = spec.keys.names().find(|k| !own.contains(k)) {
        return Err((
            field.into(),
            Problem::NotApplicable {
                kind: kind.as_str(),
            },
        ));
    }
    let params = keys.check()?;
    let safety = spec.safety.unwrap_or(kind.default_safety());
    if let Some(words) = kind.always_safety() {
        if !safety {
            return Err(("safety".into(), Problem::NotApplicable { kind: words }));
        }
    }
    Ok(TaskDef {
        name: spec.name.clone(),
        gain,
        alpha,
        safety,
        kind: params,
    })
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
