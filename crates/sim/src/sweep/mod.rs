//! Randomized sweeps (`cbf sweep`): many closed-loop variants of one scenario, each drawn from
//! its own seed, run across all cores, summarised on the fly (no trace is kept).
//!
//! # What is drawn (`[sweep]`, every key optional)
//!
//! | key | default | what it does to the scenario |
//! | --- | --- | --- |
//! | `q0_spread` | `0.1` rad | every joint of `q0` plus a uniform draw in `[-spread, spread]`, then clamped into `[q_min + q0_margin, q_max - q0_margin]` (with `0`: `q0` as given) |
//! | `q0_margin` | `0.05` rad | the distance a drawn start keeps from the joint limits |
//! | `target_spread` | `0.02` | every component of the target of every `ee_position` (m), `visual_point` (image units) and `joint_posture` (rad) task plus a uniform draw in `[-spread, spread]` (a ramp's `from` and `to` alike, a sine's `center`); a number for every such task, or a table by task name (`{ position = 0.05 }`: the others unperturbed) |
//! | `event_jitter` | `0.5` s | every event's `t` plus a uniform draw in `[-jitter, jitter]`, clamped into `[0, duration]` and to no earlier than the event before it (the order of the events is kept); events at one time in the file start one transition, so they move together (one draw) |
//! | `tau` | the file's | `[min, max]`, s: every event's transition length drawn uniformly (one draw for the events at one time) |
//! | `kappa` | the file's | `[min, max]`, each `> 1`: the priority ratio drawn uniformly |
//! | `l` | the file's | `[min, max]`, each `> 0`: the slack weight drawn uniformly |
//! | `switch` | `["rotate", "jump"]` | the transition methods: every variant runs once with each, on the same draws |
//!
//! # Seeds
//!
//! Run `k` of a sweep with seed `S` draws from its own seed [`run_seed`]`(S, k)` alone (a
//! SplitMix64 hash of both), in a fixed order: `q0` joint by joint, the targets task by task,
//! each event's time then its `tau`, `kappa`, `l`. [`draw`] applies the draws of a run seed to a
//! scenario; `cbf run SCENARIO --seed R` runs that one variant with every output of `cbf run`.
//!
//! # Per run
//!
//! [`run_variant`] runs a drawn scenario through [`Simulation::untraced`] (the controller that
//! [`crate::build::build`] makes, whatever it is) and keeps only what [`RunFigures`] lists,
//! computed step by step with the same code as `summary.json` ([`CommandChecker`], the
//! [`chatter_detector`]), so the numbers are those of `cbf run --seed R`'s summary, bit for bit.

mod report;

pub use report::{
    merge, read_dir, stage_sweep, sweep_json, text_hash, MergeError, Quantiles, ShardInfo,
    StageError, SweepMeta, SweepTable, PLOT_SIZE, SWEEP_FILES,
};

use crate::limits::{CommandChecker, Peak};
use crate::scenario::schema::{SpreadSpec, SweepFile};
use crate::scenario::{Problem, Scenario, ScenarioError, SweepMethod, Target, TaskDef};
use crate::simulate::{NoObserver, RunError, RunOptions, Simulation};
use crate::summary::{chatter_detector, chatter_of, percentiles};
use std::time::Instant;

/// Default `q0_spread`, rad.
pub const DEFAULT_Q0_SPREAD: f64 = 0.1;
/// Default `q0_margin`, rad.
pub const DEFAULT_Q0_MARGIN: f64 = 0.05;
/// Default `target_spread` (each task's units).
pub const DEFAULT_TARGET_SPREAD: f64 = 0.02;
/// Default `event_jitter`, s.
pub const DEFAULT_EVENT_JITTER: f64 = 0.5;
/// A safety task's `h` below this counts as a violation in `sweep.json`.
pub const UNSAFE_BELOW: f64 = -1e-9;

/// The checked `[sweep]` table of a scenario (defaults filled in).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Half-width of the start pose's draw, rad.
    pub q0_spread: f64,
    /// Distance a drawn start keeps from the joint limits, rad.
    pub q0_margin: f64,
    /// Half-width of the target offsets, per task in scenario order (0: not perturbed).
    pub target_spread: Vec<f64>,
    /// Half-width of the event-time shifts, s.
    pub event_jitter: f64,
    /// Range of every event's `tau`, s (`None`: as in the file).
    pub tau: Option<[f64; 2]>,
    /// Range of `kappa` (`None`: as in the file).
    pub kappa: Option<[f64; 2]>,
    /// Range of `l` (`None`: as in the file).
    pub l: Option<[f64; 2]>,
    /// Methods compared.
    pub switch: Vec<SweepMethod>,
}

type FieldResult<T> = Result<T, (String, Problem)>;

impl SweepSpec {
    /// Checks the file's `[sweep]` table against the tasks; the field of an error is relative to
    /// `sweep` (`q0_spread`, `tau`, `target_spread.position`).
    ///
    /// # Errors
    /// A negative or non-finite spread, a range with `min > max` or out of its domain, a
    /// `target_spread` naming an unknown task or one without a target, an empty or repeating
    /// `switch` list.
    pub fn check(file: Option<&SweepFile>, tasks: &[TaskDef]) -> FieldResult<Self> {
        let empty = SweepFile {
            q0_spread: None,
            q0_margin: None,
            target_spread: None,
            event_jitter: None,
            tau: None,
            kappa: None,
            l: None,
            switch: None,
        };
        let file = file.unwrap_or(&empty);
        let non_negative = |key: &str, v: Option<f64>, default: f64| {
            let v = v.unwrap_or(default);
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err((key.to_owned(), Problem::Negative { value: v }))
            }
        };
        let q0_spread = non_negative("q0_spread", file.q0_spread, DEFAULT_Q0_SPREAD)?;
        let q0_margin = non_negative("q0_margin", file.q0_margin, DEFAULT_Q0_MARGIN)?;
        let event_jitter = non_negative("event_jitter", file.event_jitter, DEFAULT_EVENT_JITTER)?;
        let target_spread = match &file.target_spread {
            None | Some(SpreadSpec::All(_)) => {
                let all = match &file.target_spread {
                    Some(SpreadSpec::All(v)) => *v,
                    _ => DEFAULT_TARGET_SPREAD,
                };
                let all = non_negative("target_spread", Some(all), 0.0)?;
                tasks
                    .iter()
                    .map(|t| if t.kind.target().is_some() { all } else { 0.0 })
                    .collect()
            }
            Some(SpreadSpec::PerTask(map)) => {
                let mut spread = vec![0.0; tasks.len()];
                for (name, &v) in map {
                    let key = format!("target_spread.{name}");
                    let i = tasks.iter().position(|t| &t.name == name).ok_or_else(|| {
                        (key.clone(), Problem::UnknownTask { name: name.clone() })
                    })?;
                    if tasks[i].kind.target().is_none() {
                        return Err((
                            key,
                            Problem::BadList(format!(
                                "task '{name}' has no target to perturb (only {} tasks have one)",
                                crate::scenario::tasks::kinds_with_target()
                            )),
                        ));
                    }
                    spread[i] = non_negative(&key, Some(v), 0.0)?;
                }
                spread
            }
        };
        let range = |key: &str, r: Option<[f64; 2]>, valid: &dyn Fn(f64) -> Option<Problem>| {
            let Some([min, max]) = r else {
                return Ok(None);
            };
            for v in [min, max] {
                if let Some(p) = valid(v) {
                    return Err((key.to_owned(), p));
                }
            }
            if min > max {
                return Err((key.to_owned(), Problem::BadRange { min, max }));
            }
            Ok(Some([min, max]))
        };
        let tau = range("tau", file.tau, &|v| {
            (!(v.is_finite() && v >= 0.0)).then_some(Problem::Negative { value: v })
        })?;
        let kappa = range("kappa", file.kappa, &|v| {
            (!(v.is_finite() && v > 1.0)).then_some(Problem::TooSmall { value: v, min: 1.0 })
        })?;
        let l = range("l", file.l, &|v| {
            (!(v.is_finite() && v > 0.0)).then_some(Problem::NotPositive { value: v })
        })?;
        let switch = match &file.switch {
            None => vec![SweepMethod::Rotate, SweepMethod::Jump],
            Some(list) => {
                check_switch_list(list).map_err(|p| ("switch".to_owned(), p))?;
                list.clone()
            }
        };
        Ok(Self {
            q0_spread,
            q0_margin,
            target_spread,
            event_jitter,
            tau,
            kappa,
            l,
            switch,
        })
    }
}

/// A list of transition methods must name at least one, each once.
///
/// # Errors
/// [`Problem::BadList`] saying which.
pub fn check_switch_list(list: &[SweepMethod]) -> Result<(), Problem> {
    if list.is_empty() {
        return Err(Problem::BadList(
            "list at least one method (rotate, jump, linear, hqp)".into(),
        ));
    }
    for (i, s) in list.iter().enumerate() {
        if list[..i].contains(s) {
            return Err(Problem::BadList(format!("'{}' is listed twice", s.word())));
        }
    }
    Ok(())
}

/// SplitMix64 (Steele, Lea, Flood 2014): the sweep's generator of draws.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix(self.0)
    }

    /// Uniform in `[a, b)` (`a` when `a == b`).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        a + (b - a) * unit
    }
}

/// SplitMix64's output function.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `k` of a sweep with seed `seed`: every draw of the run comes from it alone.
pub fn run_seed(seed: u64, k: u64) -> u64 {
    mix(mix(seed).wrapping_add(mix(k ^ 0xD1B5_4A32_D192_ED03)))
}

/// One drawn parameter: its `sweep.csv` column and value.
pub type Drawn = (String, f64);

/// Applies the draws of run seed `seed` to `scenario` (see the module's table): the variant, and
/// every drawn parameter by column name (`q0.J`, `dtarget.TASK.C`, `eventI.t`, `eventI.tau`,
/// `kappa`, `l`), in the order of the columns.
///
/// # Errors
/// The robot cannot be loaded (a URDF), or the draw makes an invalid scenario
/// ([`Problem::BadDraw`]).
pub fn draw(scenario: &Scenario, seed: u64) -> Result<(Scenario, Vec<Drawn>), ScenarioError> {
    let spec = &scenario.sweep;
    let mut rng = SplitMix64::new(seed);
    let mut s = scenario.clone();
    let mut drawn = Vec::new();
    let chain = crate::build::chain(scenario)?;
    let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
    for (j, q) in s.q0.iter_mut().enumerate() {
        let d = rng.uniform(-spec.q0_spread, spec.q0_spread);
        if spec.q0_spread > 0.0 {
            *q += d;
            if let (Some(&lo), Some(&hi)) = (lo.get(j), hi.get(j)) {
                let (a, b) = (lo + spec.q0_margin, hi - spec.q0_margin);
                *q = if a <= b {
                    q.clamp(a, b)
                } else {
                    0.5 * (lo + hi)
                };
            }
        }
        drawn.push((format!("q0.{j}"), *q));
    }
    for (task, &spread) in s.tasks.iter_mut().zip(&spec.target_spread) {
        let Some(target) = task.kind.target_mut() else {
            continue;
        };
        for c in 0..target.dim() {
            let d = rng.uniform(-spread, spread);
            match target {
                Target::Constant(v) => v[c] += d,
                Target::Ramp { from, to, .. } => {
                    from[c] += d;
                    to[c] += d;
                }
                Target::Sine { center, .. } => center[c] += d,
            }
            drawn.push((format!("dtarget.{}.{c}", task.name), d));
        }
    }
    // Events at one time in the file start one transition: they move together and share a tau.
    let mut previous = 0.0_f64;
    let mut group: Option<(f64, f64, f64)> = None; // (file t, drawn t, drawn tau)
    for (i, e) in s.events.iter_mut().enumerate() {
        if let Some((t0, t, tau)) = group.filter(|g| g.0 == e.t) {
            let _ = t0;
            e.t = t;
            e.tau = tau;
        } else {
            let file_t = e.t;
            let d = rng.uniform(-spec.event_jitter, spec.event_jitter);
            if spec.event_jitter > 0.0 {
                e.t = (e.t + d).clamp(0.0, s.duration).max(previous);
            }
            if let Some([a, b]) = spec.tau {
                e.tau = rng.uniform(a, b);
            }
            group = Some((file_t, e.t, e.tau));
        }
        previous = e.t;
        drawn.push((format!("event{i}.t"), e.t));
        drawn.push((format!("event{i}.tau"), e.tau));
    }
    if let Some([a, b]) = spec.kappa {
        s.kappa = rng.uniform(a, b);
    }
    drawn.push(("kappa".into(), s.kappa));
    if let Some([a, b]) = spec.l {
        s.l = rng.uniform(a, b);
    }
    drawn.push(("l".into(), s.l));
    s.draw_seed = Some(seed);
    Ok((s, drawn))
}

/// What a sweep keeps of one run (`sweep.csv`'s figures).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFigures {
    /// Per safety task (scenario order): name, smallest `h`, and the first time it was reached.
    pub safety_h_min: Vec<(String, f64, f64)>,
    /// Per soft task (scenario order): name and `h` at the last step.
    pub soft_h_final: Vec<(String, f64)>,
    /// Steps whose QP was not optimal.
    pub non_optimal_steps: usize,
    /// The largest `|du/dt|`: value (rad/s^2), time, joint.
    pub peak_qddot: Peak,
    /// The largest `|u|`, rad/s.
    pub peak_qdot: f64,
    /// Every command within the run's limits (summary.json's `limits_ok`).
    pub limits_ok: bool,
    /// Within the Panda's data sheet (`None`: not the built-in Panda).
    pub franka_limits_ok: Option<bool>,
    /// summary.json's `chatter.chattering`.
    pub chattering: bool,
    /// Step time median and 99th percentile, microseconds (0 without timing).
    pub step_p50_us: f64,
    /// 99th percentile of the step time, microseconds.
    pub step_p99_us: f64,
    /// Wall time of the loop, s (0 without timing).
    pub wall_s: f64,
}

/// Runs `scenario` (a drawn variant) with `options` to the end without keeping a trace.
///
/// # Errors
/// Those of [`Simulation::untraced`] and [`Simulation::step`].
pub fn run_variant(scenario: &Scenario, options: &RunOptions) -> Result<RunFigures, RunError> {
    let mut sim = Simulation::untraced(scenario, options)?;
    let n = scenario.q0.len();
    let limits = sim.command_limits().clone();
    let datasheet = crate::franka::limits();
    let separate_datasheet = sim.is_panda() && datasheet != limits;
    let mut checker = CommandChecker::new(n, scenario.dt, Some(&limits));
    let mut franka = CommandChecker::new(
        if separate_datasheet { n } else { 0 },
        scenario.dt,
        Some(&datasheet),
    );
    let mut detector = chatter_detector(n);
    let m = scenario.tasks.len();
    let mut h_min = vec![(f64::INFINITY, 0.0); m];
    let mut h_final = vec![0.0; m];
    let mut times = Vec::with_capacity(if options.timing { scenario.steps } else { 0 });
    let wall = Instant::now();
    while sim.step(&mut NoObserver)? {
        let Some(step) = sim.last_step() else {
            break;
        };
        checker.push(step.t, step.u);
        if separate_datasheet {
            franka.push(step.t, step.u);
        }
        let _ = detector.push(step.t, step.u);
        for (i, &h) in step.h.iter().enumerate() {
            if h < h_min[i].0 {
                h_min[i] = (h, step.t);
            }
            h_final[i] = h;
        }
        if options.timing {
            times.push(step.step_us);
        }
    }
    let wall_s = if options.timing {
        wall.elapsed().as_secs_f64()
    } else {
        0.0
    };
    let peak_qddot = checker.peak_qddot();
    let check = checker.finish();
    let limits_ok = check.first_violation.is_none();
    let franka_limits_ok = sim.is_panda().then(|| {
        if separate_datasheet {
            franka.first_violation().is_none()
        } else {
            limits_ok
        }
    });
    let step_time = percentiles(&mut times);
    let mut safety_h_min = Vec::new();
    let mut soft_h_final = Vec::new();
    for (i, task) in scenario.tasks.iter().enumerate() {
        if task.safety {
            safety_h_min.push((task.name.clone(), h_min[i].0, h_min[i].1));
        } else {
            soft_h_final.push((task.name.clone(), h_final[i]));
        }
    }
    Ok(RunFigures {
        safety_h_min,
        soft_h_final,
        non_optimal_steps: sim.non_optimal_steps(),
        peak_qddot,
        peak_qdot: check.max_abs_qdot.iter().copied().fold(0.0, f64::max),
        limits_ok,
        franka_limits_ok,
        chattering: chatter_of(&detector).chattering,
        step_p50_us: step_time.p50,
        step_p99_us: step_time.p99,
        wall_s,
    })
}

/// One row of `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run index `k` in `0..N`.
    pub run: u64,
    /// Its seed, [`run_seed`]`(S, k)`.
    pub seed: u64,
    /// Transition method word.
    pub switch: &'static str,
    /// The drawn parameters.
    pub drawn: Vec<Drawn>,
    /// The figures.
    pub figures: RunFigures,
}

impl RunRow {
    /// The column names of the row, in order (docs/cli.md#cbf-sweep).
    pub fn header(&self) -> Vec<String> {
        let f = &self.figures;
        let mut h: Vec<String> = vec!["run".into(), "seed".into(), "switch".into()];
        h.extend(self.drawn.iter().map(|(name, _)| name.clone()));
        for (name, _, _) in &f.safety_h_min {
            h.push(format!("h_min.{name}"));
            h.push(format!("h_min_t.{name}"));
        }
        h.extend(f.soft_h_final.iter().map(|(n, _)| format!("h_final.{n}")));
        h.extend(
            [
                "non_optimal_steps",
                "peak_qddot",
                "peak_qddot_t",
                "peak_qddot_joint",
                "peak_qdot",
                "limits_ok",
                "franka_limits_ok",
                "chattering",
                "step_p50_us",
                "step_p99_us",
                "wall_s",
            ]
            .map(String::from),
        );
        h
    }

    /// The cells of the row (numbers in Rust's shortest round-trip form, so they read back bit
    /// for bit; `franka_limits_ok` empty for a robot that is not the Panda).
    pub fn cells(&self) -> Vec<String> {
        let f = &self.figures;
        let mut c = vec![
            self.run.to_string(),
            self.seed.to_string(),
            self.switch.to_owned(),
        ];
        c.extend(self.drawn.iter().map(|(_, v)| v.to_string()));
        for (_, h, t) in &f.safety_h_min {
            c.push(h.to_string());
            c.push(t.to_string());
        }
        c.extend(f.soft_h_final.iter().map(|(_, h)| h.to_string()));
        c.extend([
            f.non_optimal_steps.to_string(),
            f.peak_qddot.value.to_string(),
            f.peak_qddot.t.to_string(),
            f.peak_qddot.joint.to_string(),
            f.peak_qdot.to_string(),
            f.limits_ok.to_string(),
            f.franka_limits_ok
                .map_or_else(String::new, |b| b.to_string()),
            f.chattering.to_string(),
            f.step_p50_us.to_string(),
            f.step_p99_us.to_string(),
            f.wall_s.to_string(),
        ]);
        c
    }
}

/// The columns that hold wall-clock measurements (they differ between identical runs).
pub const TIMING_COLUMNS: [&str; 3] = ["step_p50_us", "step_p99_us", "wall_s"];

/// The run indices `[start, end)` of shard `index` (1-based) of `count` over `runs` runs:
/// contiguous blocks, `start = floor((index - 1) runs / count)`, `end = floor(index runs / count)`.
pub fn shard_range(runs: u64, index: u64, count: u64) -> (u64, u64) {
    let at = |i: u64| ((u128::from(i) * u128::from(runs)) / u128::from(count)) as u64;
    (at(index - 1), at(index))
}

/// Everything a sweep needs besides the scenario.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// Runs in the whole sweep, `N`.
    pub runs: u64,
    /// The sweep's seed `S`.
    pub seed: u64,
    /// This part: run indices `[start, end)`.
    pub range: (u64, u64),
    /// The methods (each run once per method).
    pub switch: Vec<SweepMethod>,
    /// Backend and insertion overrides (its `switch` is replaced per row).
    pub options: RunOptions,
}

/// A run of a sweep that failed: which one, and why.
#[derive(Debug, thiserror::Error)]
#[error("run {run} (seed {seed}, switch {switch}): {source}")]
pub struct SweepRunError {
    /// Run index.
    pub run: u64,
    /// Run seed (`cbf run --seed` re-runs it).
    pub seed: u64,
    /// Transition method word.
    pub switch: &'static str,
    /// What failed.
    #[source]
    pub source: Box<RunError>,
}

/// Runs the plan's rows on the current rayon pool (in parallel; the rows come back in order: run
/// index, then method in the plan's order), calling `done` after each row.
///
/// # Errors
/// The first failed row (by order), as [`SweepRunError`].
pub fn run_sweep(
    scenario: &Scenario,
    plan: &SweepPlan,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<RunRow>, SweepRunError> {
    use rayon::prelude::*;
    let jobs: Vec<(u64, SweepMethod)> = (plan.range.0..plan.range.1)
        .flat_map(|k| plan.switch.iter().map(move |&s| (k, s)))
        .collect();
    jobs.par_iter()
        .map(|&(run, switch)| {
            let seed = run_seed(plan.seed, run);
            let word = switch.word();
            let fail = |source| SweepRunError {
                run,
                seed,
                switch: word,
                source: Box::new(source),
            };
            let (variant, drawn) = draw(scenario, seed).map_err(|e| fail(e.into()))?;
            let options = switch.options(&plan.options);
            let figures = run_variant(&variant, &options).map_err(fail)?;
            done();
            Ok(RunRow {
                run,
                seed,
                switch: word,
                drawn,
                figures,
            })
        })
        .collect()
}
