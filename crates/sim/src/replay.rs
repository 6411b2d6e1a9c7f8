//! `replay.html`: one self-contained page that replays a run in 3-D in any current browser,
//! without network access (the data, the style and the viewer, `viewer/replay.js`, are inline).
//!
//! The page holds decimated frames of the trace (at most [`MAX_FRAME_RATE`] frames per second of
//! simulated time and [`MAX_FRAMES`] in all, the last row always included): `t`, `q`, `u`, `h`
//! and `delta` exactly as in `trace.csv` at those rows, and the geometry the chain's forward
//! kinematics give there (rounded to a micrometre): the origin of every link frame, the tip's
//! axes, each task's controlled point and target, the camera's pose and the image point of a
//! visual task, the arm at a posture task's target, the frame of a pose or orientation task, the
//! camera of a field-of-view task; and the scenario's obstacles. [`replay_html`] builds it from a scenario
//! and its trace; [`load_run_dir`] reads both back from a `cbf run` output directory, for
//! `cbf replay`.

use crate::build::chain;
use crate::scenario::geometry::Shape;
use crate::scenario::{embedded, EventAction, RobotSource, Scenario, ScenarioError};
use crate::trace::{CsvError, Trace};
use nalgebra::IsometryMatrix3;
use robot_kin::{Frame, KinError, KinematicsCache, SerialChain};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The page's file name in an output directory.
pub const REPLAY_FILE: &str = "replay.html";
/// The scenario as `cbf run` records it in its output directory (the TOML text it ran).
pub const SCENARIO_FILE: &str = "scenario.toml";
/// Most frames per second of simulated time.
pub const MAX_FRAME_RATE: f64 = 50.0;
/// Most frames in one page (long runs are decimated further).
pub const MAX_FRAMES: usize = 6000;

const TEMPLATE: &str = include_str!("../viewer/replay.html");
const STYLE: &str = include_str!("../viewer/replay.css");
const VIEWER: &str = include_str!("../viewer/replay.js");

/// Why a replay cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A file or directory of the run cannot be read.
    #[error("cannot read '{}': {reason}", path.display())]
    Unreadable {
        /// The file or directory.
        path: PathBuf,
        /// The operating system's message, or what is missing.
        reason: String,
    },
    /// `trace.csv` is not a trace.
    #[error("{}: {source}", path.display())]
    Trace {
        /// The trace file.
        path: PathBuf,
        /// Line and problem.
        #[source]
        source: CsvError,
    },
    /// The trace does not belong to the scenario (other joints or tasks).
    #[error("{trace}: does not match the scenario {scenario}: {what}")]
    Mismatch {
        /// The trace, as error messages name it.
        trace: String,
        /// The scenario's origin.
        scenario: String,
        /// What differs.
        what: String,
    },
    /// The scenario cannot be read or built (its robot).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The forward kinematics failed at a row of the trace.
    #[error("{trace}: forward kinematics at t = {t} s: {source}")]
    Kinematics {
        /// The trace, as error messages name it.
        trace: String,
        /// Time of the row, s.
        t: f64,
        /// The kinematics' error.
        #[source]
        source: KinError,
    },
}

/// The rows of a trace of `len` rows at period `dt` that become frames: every `stride`-th row,
/// the last one always included.
pub fn frame_rows(len: usize, dt: f64) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let by_rate = (1.0 / (dt * MAX_FRAME_RATE)).ceil().max(1.0) as usize;
    let stride = by_rate.max(len.div_ceil(MAX_FRAMES - 1)).max(1);
    let mut rows: Vec<usize> = (0..len).step_by(stride).collect();
    if rows.last() != Some(&(len - 1)) {
        rows.push(len - 1);
    }
    rows
}

/// A length rounded to a micrometre (or a direction cosine to 1e-6), for the page's geometry.
pub(crate) fn r6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// A point as the page's `[x, y, z]`, rounded by [`r6`].
pub(crate) fn point(p: &nalgebra::Vector3<f64>) -> Value {
    json!([r6(p.x), r6(p.y), r6(p.z)])
}

/// Origin then the x, y and z axes of a pose, 12 numbers.
pub(crate) fn pose_values(pose: &IsometryMatrix3<f64>) -> Vec<f64> {
    let m = pose.rotation.matrix();
    let o = pose.translation.vector;
    let mut v = vec![r6(o.x), r6(o.y), r6(o.z)];
    for c in 0..3 {
        v.extend((0..3).map(|r| r6(m[(r, c)])));
    }
    v
}

/// One frame of the page as a task kind's module sees it
/// ([`crate::scenario::tasks`]): the chain's forward kinematics at the frame's row, and the
/// task's data of the page, which it adds to.
pub(crate) struct ReplayFrame<'a> {
    /// The chain.
    pub chain: &'a SerialChain,
    /// The frames of its links, in chain order.
    pub links: &'a [Frame],
    /// The forward kinematics at the row.
    pub cache: &'a KinematicsCache,
    /// Time of the row, s.
    pub t: f64,
    /// Half-width of the image panel (normalised image units) that the frames need so far.
    pub extent: &'a mut f64,
    /// The task's data: each key one list, one entry per frame.
    map: &'a mut serde_json::Map<String, Value>,
}

impl ReplayFrame<'_> {
    /// Appends `value` to the task's list `key`.
    pub fn push(&mut self, key: &str, value: Value) {
        self.map
            .entry(key)
            .or_insert_with(|| Value::Array(Vec::new()))
            .as_array_mut()
            .expect("an array")
            .push(value);
    }

    /// The pose of `frame` (a frame of the chain) in the base frame.
    pub fn pose(&self, frame: &Frame) -> IsometryMatrix3<f64> {
        self.cache.pose(frame).expect("a frame of the chain")
    }
}

/// Builds the page for `scenario`'s run recorded in `trace` (named `trace_name` in errors),
/// with `title` at its top.
///
/// # Errors
/// [`ReplayError::Scenario`] when the robot cannot be built, [`ReplayError::Mismatch`] when the
/// trace has other joints or tasks than the scenario, [`ReplayError::Kinematics`] when a row's
/// configuration has no forward kinematics.
pub fn replay_html(
    scenario: &Scenario,
    trace: &Trace,
    trace_name: &str,
    title: &str,
) -> Result<String, ReplayError> {
    let chain = chain(scenario)?;
    let n = chain.dof();
    let mismatch = |what: String| ReplayError::Mismatch {
        trace: trace_name.to_owned(),
        scenario: scenario.origin.clone(),
        what,
    };
    if trace.n_joints() != n {
        return Err(mismatch(format!(
            "{} joints in the trace, {n} in the robot",
            trace.n_joints()
        )));
    }
    let names: Vec<&str> = scenario.tasks.iter().map(|t| t.name.as_str()).collect();
    if trace.task_names() != names.as_slice() {
        return Err(mismatch(format!(
            "tasks {} in the trace, {} in the scenario",
            trace.task_names().join(", "),
            names.join(", ")
        )));
    }
    if trace.is_empty() {
        return Err(mismatch("the trace has no rows".into()));
    }
    let links: Vec<_> = chain
        .link_names()
        .map(|l| chain.link_frame(l).expect("a link of the chain"))
        .collect();
    let mut cache = KinematicsCache::new(&chain);
    let rows = frame_rows(trace.len(), scenario.dt);
    let fk = |cache: &mut KinematicsCache, q: &[f64], t: f64| {
        chain
            .forward(q, cache)
            .map_err(|source| ReplayError::Kinematics {
                trace: trace_name.to_owned(),
                t,
                source,
            })
    };

    let mut frames =
        json!({"t": [], "q": [], "u": [], "h": [], "delta": [], "links": [], "tip_rot": []});
    let mut per_task: Vec<serde_json::Map<String, Value>> =
        vec![serde_json::Map::new(); scenario.tasks.len()];
    let mut extent = 0.5_f64;
    for &k in &rows {
        let t = trace.t(k);
        fk(&mut cache, trace.q(k), t)?;
        for (key, v) in [
            ("t", json!(t)),
            ("q", json!(trace.q(k))),
            ("u", json!(trace.u(k))),
            ("h", json!(trace.h(k))),
            ("delta", json!(trace.delta(k))),
        ] {
            frames[key].as_array_mut().expect("array").push(v);
        }
        let mut flat = Vec::with_capacity(3 * links.len());
        for frame in &links {
            let o = cache
                .pose(frame)
                .expect("a frame of the chain")
                .translation
                .vector;
            flat.extend([r6(o.x), r6(o.y), r6(o.z)]);
        }
        frames["links"]
            .as_array_mut()
            .expect("array")
            .push(json!(flat));
        let tip = pose_values(&cache.tip_pose());
        frames["tip_rot"]
            .as_array_mut()
            .expect("array")
            .push(json!(tip[3..]));

        for (task, map) in scenario.tasks.iter().zip(per_task.iter_mut()) {
            task.kind.replay_frame(&mut ReplayFrame {
                chain: &chain,
                links: &links,
                cache: &cache,
                t,
                extent: &mut extent,
                map,
            });
        }
    }
    let extent = extent.min(2.0);

    let tasks: Vec<Value> = scenario
        .tasks
        .iter()
        .zip(per_task)
        .map(|(task, mut map)| {
            map.insert("name".into(), json!(task.name));
            map.insert("kind".into(), json!(task.kind.kind().as_str()));
            map.insert("safety".into(), json!(task.safety));
            map.insert("unit".into(), json!(task.kind.h_unit()));
            task.kind.replay_info(&mut map, extent);
            Value::Object(map)
        })
        .collect();
    let name = |i: usize| scenario.tasks[i].name.as_str();
    let events: Vec<Value> = scenario
        .events
        .iter()
        .map(|e| {
            let label = match e.action {
                EventAction::Insert { task, .. } => format!("insert {}", name(task)),
                EventAction::Remove { task } => format!("remove {}", name(task)),
                EventAction::Swap { a, b } => format!("swap {} / {}", name(a), name(b)),
            };
            json!({"t": e.t, "tau": e.tau, "kind": e.action.kind().as_str(), "label": label})
        })
        .collect();
    let robot = json!({
        "source": match &scenario.robot {
            RobotSource::Panda => "panda".to_owned(),
            // The file name only: the same page whichever directory the run was started from.
            RobotSource::Urdf { path, .. } => path
                .file_name()
                .map_or_else(String::new, |f| f.to_string_lossy().into_owned()),
        },
        "links": chain.link_names().collect::<Vec<_>>(),
        "joints": chain.joint_names(),
        "lower": chain.lower_limits(),
        "upper": chain.upper_limits(),
        "tip": chain.tip_link(),
    });
    let mut data = json!({
        "title": title,
        "scenario": scenario.name,
        "dt": scenario.dt,
        "rows": trace.len(),
        "robot": robot,
        "tasks": tasks,
        "events": events,
        "frames": frames,
    });
    if !scenario.obstacles.is_empty() {
        // Only when there are some, so that the pages of scenarios without stay as they were.
        let obstacles: Vec<Value> = (scenario.obstacles.iter())
            .map(|o| match o.shape {
                Shape::Sphere { center, radius } => {
                    json!({"name": o.name, "kind": "sphere", "center": center, "radius": radius})
                }
                Shape::Plane { normal, offset } => {
                    json!({"name": o.name, "kind": "plane", "normal": normal, "offset": offset})
                }
            })
            .collect();
        data["obstacles"] = json!(obstacles);
    }
    // Inside <script>, "</" could close the element: JSON allows "<\/" for it in strings (the
    // only place it can occur).
    let data = data.to_string().replace("</", "<\\/");
    Ok(TEMPLATE
        .replacen("@TITLE@", &html_escape(title), 1)
        .replacen("@CSS@", STYLE, 1)
        .replacen("@DATA@", &data, 1)
        .replacen("@JS@", VIEWER, 1))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A run's output directory read back for [`replay_html`]: its scenario, its trace, the name
/// errors give the trace, and the page title.
#[derive(Debug)]
pub struct RunDir {
    /// The scenario: `scenario.toml` of the directory, or for a run without one (written before
    /// `cbf run` recorded it) the embedded scenario its `summary.json` names.
    pub scenario: Scenario,
    /// `trace.csv`.
    pub trace: Trace,
    /// The trace's path, as error messages spell it.
    pub trace_name: String,
    /// Scenario, switch, insertion and backend, from `summary.json` where it has them.
    pub title: String,
}

/// Reads a `cbf run` output directory: `trace.csv`, `summary.json` (optional: the scenario's
/// name, directory and the title) and `scenario.toml` (else the embedded scenario the summary
/// names). Relative paths of the scenario (a URDF) resolve against the directory the summary
/// records (`scenario_dir`), else against `dir`.
///
/// # Errors
/// [`ReplayError::Unreadable`] for a missing or unreadable directory, trace or scenario,
/// [`ReplayError::Trace`] for a malformed trace, [`ReplayError::Scenario`] for a bad scenario.
pub fn load_run_dir(dir: &Path) -> Result<RunDir, ReplayError> {
    let unreadable = |path: &Path, reason: String| ReplayError::Unreadable {
        path: path.to_owned(),
        reason,
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(unreadable(dir, "not a directory".into())),
        Err(e) => return Err(unreadable(dir, e.to_string())),
    }
    let trace_path = dir.join("trace.csv");
    let text =
        std::fs::read_to_string(&trace_path).map_err(|e| unreadable(&trace_path, e.to_string()))?;
    let trace = Trace::from_csv(&text).map_err(|source| ReplayError::Trace {
        path: trace_path.clone(),
        source,
    })?;
    // The summary is optional; an unreadable or foreign one is ignored.
    let summary: Option<Value> = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok());
    let field = |key: &str| {
        summary
            .as_ref()
            .and_then(|s| s.get(key))
            .and_then(Value::as_str)
            .map(str::to_owned)
    };
    let scenario_path = dir.join(SCENARIO_FILE);
    let scenario = match std::fs::read_to_string(&scenario_path) {
        Ok(toml) => {
            let base = field("scenario_dir")
                .map(PathBuf::from)
                .filter(|d| d.is_dir())
                .unwrap_or_else(|| dir.to_owned());
            let name = field("scenario").unwrap_or_else(|| "scenario".into());
            Scenario::from_toml(&toml, &scenario_path.display().to_string(), base, &name)?
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let name = field("scenario");
            match name.as_deref().and_then(embedded) {
                Some(e) => e.load()?,
                None => {
                    return Err(unreadable(
                        &scenario_path,
                        format!(
                            "missing, and summary.json names no embedded scenario ({})",
                            name.map_or("no summary".into(), |n| format!("it names '{n}'"))
                        ),
                    ))
                }
            }
        }
        Err(e) => return Err(unreadable(&scenario_path, e.to_string())),
    };
    // A `cbf run --seed` run: the variant that ran, not the file's scenario.
    let seed = summary
        .as_ref()
        .and_then(|s| s.get("sweep_seed"))
        .and_then(Value::as_u64);
    let scenario = match seed {
        Some(seed) => crate::sweep::draw(&scenario, seed)?.0,
        None => scenario,
    };
    let title = match (field("switch"), field("insertion"), field("backend")) {
        (Some(s), Some(i), Some(b)) => format!(
            "{}: switch = {s}, insertion = {i}, backend = {b}",
            scenario.name
        ),
        _ => scenario.name.clone(),
    };
    Ok(RunDir {
        scenario,
        trace,
        trace_name: trace_path.display().to_string(),
        title,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_decimated_to_the_rate_and_keep_the_last_row() {
        let rows = frame_rows(30_001, 0.001);
        assert_eq!(rows.len(), 1501);
        assert_eq!(rows[1], 20);
        assert_eq!(*rows.last().unwrap(), 30_000);
        assert_eq!(frame_rows(5, 0.001), [0, 4]);
        assert_eq!(frame_rows(1, 0.001), [0]);
        assert!(frame_rows(20_000_000, 0.001).len() <= MAX_FRAMES);
        assert_eq!(frame_rows(0, 0.001), Vec::<usize>::new());
    }
}
