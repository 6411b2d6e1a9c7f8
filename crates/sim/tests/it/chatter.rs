//! Chattering in conflicts (issue 15): the paper's Panda scenario plus a joint posture task, with
//! random schedules of insert / remove / swap events whose transitions overlap. Where two soft
//! tasks' rows turn antiparallel, a dear slack (`l = 1000`) used to make the command flip sign
//! every step; the controller's conflict damping ([`cbf_core::ConflictDamping::recommended`],
//! the default) keeps it smooth and within the Panda's velocity limits.
//!
//! The comparison table of the candidate cures over 200 schedules (docs/benchmarks.md#conflicts-chattering-and-the-conflict-damping
//! records it):
//! `cargo test --release -p sim --test it chatter:: -- --ignored --nocapture` (set
//! `CHATTER_SCHEDULES` for another count and `CHATTER_ONLY` to keep the candidates whose name
//! contains it).

#![allow(clippy::print_stdout)] // the ignored test prints its table

use std::time::Instant;

use cbf_core::{ChatterDetector, ConflictDamping};
use priority::Profile;
use robot_kin::panda::{ACCELERATION_LIMITS, JERK_LIMITS};
use sim::build::build;
use sim::scenario::tasks::JointPosture;
use sim::scenario::{default_scenario, Event, EventAction, Scenario, Target, TaskDef, TaskParams};
use sim::simulate::RunOptions;

/// The Panda's joint velocity limits, rad/s.
const PANDA_QDOT_MAX: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
/// A run chatters when some joint reverses its change (`|du| > 0.01` rad/s per step) this often.
const CHATTER_REVERSALS: usize = 10;
const LIMITS: usize = 0;
const VISUAL: usize = 1;
const POSITION: usize = 2;
const POSTURE: usize = 3;

/// The paper's scenario (its tasks, gains, `l = 1000`, `kappa = 30`, `rotate`) with a joint
/// posture task, run for 6 s under `events`.
fn scenario(events: Vec<Event>) -> Scenario {
    let mut s = default_scenario()
        .load()
        .expect("the embedded scenario loads");
    assert_eq!(s.tasks[LIMITS].name, "limits");
    assert_eq!(s.tasks[VISUAL].name, "visual");
    assert_eq!(s.tasks[POSITION].name, "position");
    s.tasks.push(TaskDef {
        name: "posture".into(),
        gain: 1.0,
        alpha: 1.0,
        safety: false,
        kind: TaskParams::JointPosture(JointPosture {
            target: Target::Constant(vec![0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.5]),
        }),
    });
    s.events = events;
    s.duration = 6.0;
    s.steps = (s.duration / s.dt).round() as usize + 1;
    s
}

fn ev(t: f64, tau: f64, profile: Profile, action: EventAction) -> Event {
    Event {
        t,
        tau,
        profile,
        action,
    }
}

fn insert(task: usize, level: Option<usize>) -> EventAction {
    EventAction::Insert { task, level }
}

fn swap(a: usize, b: usize) -> EventAction {
    EventAction::Swap { a, b }
}

/// Case A of the issue (chattered from about 1.97 s with `l = 1000` and no cure).
fn case_a() -> Scenario {
    use Profile::{Quintic, Smoothstep};
    scenario(vec![
        ev(0.0, 0.5, Quintic, insert(POSITION, None)),
        ev(0.3, 1.0, Smoothstep, insert(POSTURE, None)),
        ev(1.0, 0.2, Smoothstep, swap(POSITION, POSTURE)),
        ev(1.3, 0.5, Quintic, swap(POSITION, POSTURE)),
    ])
}

/// Case B of the issue (`|u|` up to 39 rad/s from about 2.4 s with `l = 1000` and no cure).
fn case_b() -> Scenario {
    use Profile::{Linear, Quintic};
    scenario(vec![
        ev(0.0, 0.5, Linear, insert(VISUAL, None)),
        ev(0.05, 1.0, Linear, insert(POSITION, None)),
        ev(1.2, 0.2, Quintic, EventAction::Remove { task: POSITION }),
        ev(1.25, 1.0, Linear, insert(POSITION, Some(0))),
        ev(1.3, 1.0, Quintic, insert(POSTURE, None)),
        ev(1.95, 0.5, Linear, swap(POSTURE, VISUAL)),
        ev(2.65, 0.5, Linear, swap(POSITION, POSTURE)),
    ])
}

/// SplitMix64: a small seeded generator, so that the schedules are the same on every machine.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `0..n`.
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A random schedule of 4 to 7 events over the three soft tasks: the first inserts a task at
/// 0 s, the next ones follow 0.05 to 0.8 s apart (so their transitions, 0.2 to 1 s, overlap),
/// each an insertion (at a new lowest level or joining an existing one), a removal or a swap of
/// two tasks on different levels, valid for the stack the earlier events leave.
fn random_schedule(seed: u64) -> Scenario {
    let mut rng = Rng(seed);
    let profiles = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];
    let soft = [VISUAL, POSITION, POSTURE];
    let n_events = 4 + rng.below(4);
    // The stack as levels of tasks, highest first.
    let mut levels: Vec<Vec<usize>> = Vec::new();
    let mut events = Vec::new();
    let mut t = 0.0;
    while events.len() < n_events {
        let present: Vec<usize> = levels.iter().flatten().copied().collect();
        let absent: Vec<usize> = soft
            .iter()
            .copied()
            .filter(|x| !present.contains(x))
            .collect();
        let action = match rng.below(3) {
            _ if present.is_empty() => 0,
            0 if !absent.is_empty() => 0,
            1 if present.len() > 1 || absent.is_empty() => 1,
            2 if levels.len() > 1 => 2,
            _ => continue,
        };
        let action = match action {
            0 => {
                let task = absent[rng.below(absent.len())];
                let level =
                    (!levels.is_empty() && rng.below(4) == 0).then(|| rng.below(levels.len()));
                match level {
                    Some(l) => levels[l].push(task),
                    None => levels.push(vec![task]),
                }
                insert(task, level)
            }
            1 => {
                let task = present[rng.below(present.len())];
                for level in &mut levels {
                    level.retain(|&x| x != task);
                }
                levels.retain(|l| !l.is_empty());
                EventAction::Remove { task }
            }
            _ => {
                let la = rng.below(levels.len());
                let mut lb = rng.below(levels.len() - 1);
                if lb >= la {
                    lb += 1;
                }
                let a = levels[la][rng.below(levels[la].len())];
                let b = levels[lb][rng.below(levels[lb].len())];
                levels[la].retain(|&x| x != a);
                levels[lb].retain(|&x| x != b);
                levels[la].push(b);
                levels[lb].push(a);
                swap(a, b)
            }
        };
        let tau = rng.uniform(0.2, 1.0);
        let profile = profiles[rng.below(3)];
        events.push(ev(t, tau, profile, action));
        t += rng.uniform(0.05, 0.8);
    }
    scenario(events)
}

/// What one closed-loop run gives.
#[derive(Debug, Clone)]
struct Outcome {
    /// The largest reversal count over the joints.
    reversals: usize,
    /// The largest `|u_j|` of the run, rad/s.
    max_u: f64,
    /// Whether every `|u_j| <=` the Panda's limit of joint `j`.
    within_panda: bool,
    /// `|h|` at the end of the run of the task that ends on the highest soft level (mean over
    /// a level's tasks), in its own units.
    top_h: f64,
    /// The lowest soft task's `|h|` at the end (0 with one level).
    bottom_h: f64,
    /// Mean wall time of `Controller::step`, us.
    step_us: f64,
    /// The most antiparallel pair's cosine at the first reversal (or at the end), for the report.
    cos_at_first: Option<f64>,
    /// Time of the first reversal, s.
    first_reversal: Option<f64>,
}

/// The task ending on the highest soft level of `s`'s schedule (the last of them on a tie).
/// The first task of the top level and of the bottom level of the schedule's final stack.
fn top_task(s: &Scenario) -> Option<usize> {
    final_levels(s).and_then(|levels| levels.first().and_then(|l| l.last().copied()))
}

fn bottom_task(s: &Scenario) -> Option<usize> {
    final_levels(s).and_then(|levels| match levels.len() {
        0 | 1 => None,
        n => levels[n - 1].last().copied(),
    })
}

fn final_levels(s: &Scenario) -> Option<Vec<Vec<usize>>> {
    let mut levels: Vec<Vec<usize>> = Vec::new();
    for e in &s.events {
        match e.action {
            EventAction::Insert { task, level } => match level {
                Some(l) => levels[l].push(task),
                None => levels.push(vec![task]),
            },
            EventAction::Remove { task } => {
                for level in &mut levels {
                    level.retain(|&x| x != task);
                }
                levels.retain(|l| !l.is_empty());
            }
            EventAction::Swap { a, b } => {
                let la = levels.iter().position(|l| l.contains(&a))?;
                let lb = levels.iter().position(|l| l.contains(&b))?;
                levels[la].retain(|&x| x != a);
                levels[lb].retain(|&x| x != b);
                levels[la].push(b);
                levels[lb].push(a);
            }
        }
    }
    Some(levels)
}

/// Runs `s` (explicit Euler at its `dt`, as the scenario's `integrator = "euler"`) with the
/// controller's conflict rule `damping`; panics if a QP fails or the joint limits break.
fn run(s: &Scenario, damping: ConflictDamping) -> Outcome {
    // CHATTER_BACKEND=clarabel runs the comparison on the other backend.
    let options = RunOptions {
        backend: std::env::var("CHATTER_BACKEND").ok(),
        ..RunOptions::default()
    };
    let mut built = build(s, &options).expect("the scenario builds");
    let ctl = &mut built.controller;
    ctl.set_conflict_damping(damping);
    let mut q = s.q0.clone();
    let mut det = ChatterDetector::new(q.len(), ChatterDetector::DEFAULT_THRESHOLD).unwrap();
    let mut step_time = 0.0;
    let mut cos_at_first = None;
    for k in 0..s.steps {
        let t = k as f64 * s.dt;
        let start = Instant::now();
        let info = ctl.step(&q, t).expect("a valid step");
        step_time += start.elapsed().as_secs_f64();
        assert!(
            info.is_solved(),
            "{}: QP not solved at t = {t}: {info:?}",
            s.name
        );
        let limits = ctl.report(LIMITS).unwrap().h_min();
        assert!(limits > 0.0, "joint limits broken at t = {t}: h = {limits}");
        det.push(t, ctl.u()).unwrap();
        if cos_at_first.is_none() && det.max_reversals() > 0 {
            ctl.measure_conflicts();
            cos_at_first = Some(
                ctl.reports()
                    .filter_map(|r| r.conflict.map(|c| c.cos))
                    .fold(1.0, f64::min),
            );
        }
        for (qj, uj) in q.iter_mut().zip(ctl.u()) {
            *qj += s.dt * uj;
        }
    }
    let top_h = top_task(s).map_or(0.0, |i| ctl.report(i).unwrap().h_min().abs());
    let bottom_h = bottom_task(s).map_or(0.0, |i| ctl.report(i).unwrap().h_min().abs());
    Outcome {
        reversals: det.max_reversals(),
        max_u: det.max_abs_u().iter().copied().fold(0.0, f64::max),
        within_panda: det
            .max_abs_u()
            .iter()
            .zip(PANDA_QDOT_MAX)
            .all(|(u, m)| *u <= m),
        top_h,
        bottom_h,
        step_us: step_time / s.steps as f64 * 1e6,
        cos_at_first,
        first_reversal: det
            .first_reversal()
            .iter()
            .flatten()
            .copied()
            .reduce(f64::min),
    }
}

fn assert_smooth(name: &str, out: &Outcome) {
    assert!(
        out.reversals < CHATTER_REVERSALS,
        "{name} chatters: {} reversals from t = {:?} s (cos {:?}), max |u| = {} rad/s",
        out.reversals,
        out.first_reversal,
        out.cos_at_first,
        out.max_u
    );
    assert!(
        out.within_panda,
        "{name}: max |u| = {} rad/s over the Panda's limits",
        out.max_u
    );
}

#[test]
fn case_a_does_not_chatter_and_the_uncured_loop_does() {
    let cured = run(&case_a(), ConflictDamping::recommended());
    assert_smooth("case A", &cured);
    // The detector sees the chattering without the cure (it is a real test of both).
    let raw = run(&case_a(), ConflictDamping::off());
    assert!(raw.reversals >= 100, "case A without the cure: {raw:?}");
    let cos = raw.cos_at_first.expect("a reversal");
    assert!(cos < -0.95, "case A's conflict: cos = {cos}");
}

#[test]
fn case_b_does_not_chatter_and_the_uncured_loop_does() {
    let cured = run(&case_b(), ConflictDamping::recommended());
    assert_smooth("case B", &cured);
    let raw = run(&case_b(), ConflictDamping::off());
    assert!(
        raw.reversals >= 100 && raw.max_u > 5.0,
        "case B without the cure: {raw:?}"
    );
}

/// Seeded random schedules: none chatters under the default settings, and `|u|` stays within
/// the Panda's velocity limits (no velocity-limit task).
#[test]
fn random_schedules_do_not_chatter() {
    for seed in 0..12 {
        let out = run(&random_schedule(seed), ConflictDamping::recommended());
        assert_smooth(&format!("schedule {seed}"), &out);
    }
}

/// `|h_visual(9.9 s)|` and `|h_position(29.9 s)|` of the paper's run with slack weight `l` and
/// the conflict rule `damping` (explicit Euler, as the scenario).
fn paper_accuracy(l: f64, damping: ConflictDamping) -> (f64, f64, f64, f64, f64) {
    let mut s = default_scenario().load().expect("loads");
    s.l = l;
    let mut built = build(&s, &RunOptions::default()).expect("builds");
    let ctl = &mut built.controller;
    ctl.set_conflict_damping(damping);
    let mut q = s.q0.clone();
    let (mut hv, mut hp, mut hv19, mut hp19) = (f64::NAN, f64::NAN, f64::NAN, f64::NAN);
    // The largest |du/dt| and |d2u/dt2| of the run against the Panda's limits (ratio).
    let (mut last_u, mut last_du, mut worst) = (None::<Vec<f64>>, vec![0.0; 7], 0.0_f64);
    for k in 0..s.steps {
        let t = k as f64 * s.dt;
        assert!(ctl.step(&q, t).expect("steps").is_solved());
        if let Some(prev) = &last_u {
            for j in 0..7 {
                let du = (ctl.u()[j] - prev[j]) / s.dt;
                worst = worst.max(du.abs() / ACCELERATION_LIMITS[j]);
                if k >= 2 {
                    worst = worst.max(((du - last_du[j]) / s.dt).abs() / JERK_LIMITS[j]);
                }
                last_du[j] = du;
            }
        }
        last_u = Some(ctl.u().to_vec());
        if k == 9900 {
            hv = ctl.report(VISUAL).unwrap().h_min().abs();
        }
        if k == 19900 {
            hv19 = ctl.report(VISUAL).unwrap().h_min().abs();
            hp19 = ctl.report(POSITION).unwrap().h_min().abs();
        }
        if k == 29900 {
            hp = ctl.report(POSITION).unwrap().h_min().abs();
        }
        for (qj, uj) in q.iter_mut().zip(ctl.u()) {
            *qj += s.dt * uj;
        }
    }
    (hv, hp, hv19, worst, hp19)
}

/// The paper's run keeps the accuracy the issue asks for under the recommended rule:
/// `|h_visual(9.9 s)| <= 1e-3` and `|h_position(29.9 s)| <= 3e-3`. (Its property that the
/// visual task, on top from 10 to 20 s, stays within 1e-3 does not hold: 1.9e-3 at 19.9 s.)
#[test]
fn paper_run_keeps_its_accuracy() {
    let (hv, hp, hv19, limits, _) = paper_accuracy(1000.0, ConflictDamping::recommended());
    assert!(hv <= 1e-3, "|h_visual(9.9 s)| = {hv}");
    assert!(hp <= 3e-3, "|h_position(29.9 s)| = {hp}");
    assert!(hv19 <= 1e-3, "|h_visual(19.9 s)| = {hv19}");
    assert!(limits <= 1.0, "the Panda's limits: {limits} of the largest");
    // Without the rule the run is the paper run as it was.
    let (hv, hp, hv19, limits, _) = paper_accuracy(1000.0, ConflictDamping::off());
    assert!(hv <= 2e-4 && hp <= 1e-3 && hv19 <= 1e-3, "{hv} {hp} {hv19}");
    assert!(limits <= 1.0, "{limits}");
}

/// The comparison of the candidate cures on the same 200 schedules (and cases A and B).
#[test]
#[ignore = "prints the comparison table (release mode: a minute or two)"]
fn compare_candidates() {
    let n: u64 = std::env::var("CHATTER_SCHEDULES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let d = |f, o, r| ConflictDamping::new(f, o, r).unwrap();
    let candidates: Vec<(String, f64, ConflictDamping)> = vec![
        ("l=1000, off".into(), 1000.0, ConflictDamping::off()),
        ("l=100, off".into(), 100.0, ConflictDamping::off()),
        ("l=10, off".into(), 10.0, ConflictDamping::off()),
        ("l=1, off".into(), 1.0, ConflictDamping::off()),
        (
            "floor 1e-2 onset 1 rate 50".into(),
            1000.0,
            d(1e-2, 1.0, 50.0),
        ),
        (
            "floor 1e-3 onset 1 rate 50".into(),
            1000.0,
            d(1e-3, 1.0, 50.0),
        ),
        (
            "floor 1e-6 onset 1 rate 50".into(),
            1000.0,
            d(1e-6, 1.0, 50.0),
        ),
        (
            "floor 1e-4 onset 0.3 rate 50".into(),
            1000.0,
            d(1e-4, 0.3, 50.0),
        ),
        (
            "floor 1e-4 onset 0.5 rate 50".into(),
            1000.0,
            d(1e-4, 0.5, 50.0),
        ),
        (
            "floor 1e-4 onset 1 rate inf".into(),
            1000.0,
            d(1e-4, 1.0, f64::INFINITY),
        ),
        (
            "floor 1e-4 onset 1 rate 10".into(),
            1000.0,
            d(1e-4, 1.0, 10.0),
        ),
        (
            "floor 1e-4 onset 1 rate 50 (recommended)".into(),
            1000.0,
            ConflictDamping::recommended(),
        ),
    ];
    println!(
        "| candidate | chattering runs / {n} | max reversals | runs over Panda limits | largest |u| rad/s | A: rev, max|u| | B: rev, max|u| | top |h| median | bottom |h| median | paper |h_v(9.9)|, |h_v(19.9)|, |h_p(29.9)| | paper lower |h_p(19.9)| | paper du/dt, d2u/dt2 / Panda limit | step us |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    // CHATTER_ONLY=text keeps the candidates whose name contains it.
    let only = std::env::var("CHATTER_ONLY").unwrap_or_default();
    for (name, l, damping) in candidates.into_iter().filter(|c| c.0.contains(&only)) {
        let with_l = |mut s: Scenario| {
            s.l = l;
            s
        };
        let (mut chatter, mut over, mut max_u, mut max_rev, mut step) = (0, 0, 0.0_f64, 0, 0.0);
        let mut tops = Vec::new();
        let mut bottoms = Vec::new();
        let mut worst = Vec::new();
        for seed in 0..n {
            let out = run(&with_l(random_schedule(seed)), damping);
            if out.reversals >= CHATTER_REVERSALS {
                chatter += 1;
                worst.push(seed);
            }
            over += usize::from(!out.within_panda);
            max_u = max_u.max(out.max_u);
            max_rev = max_rev.max(out.reversals);
            step += out.step_us;
            tops.push(out.top_h);
            if out.bottom_h > 0.0 {
                bottoms.push(out.bottom_h);
            }
        }
        tops.sort_by(f64::total_cmp);
        bottoms.sort_by(f64::total_cmp);
        let (hv, hp, hv19, limits, hp19) = paper_accuracy(l, damping);
        let a = run(&with_l(case_a()), damping);
        let b = run(&with_l(case_b()), damping);
        println!(
            "| {name} | {chatter} | {max_rev} | {over} | {max_u:.3} | {}, {:.3} | {}, {:.3} | {:.2e} | {:.2e} | {hv:.2e}, {hv19:.2e}, {hp:.2e} | {hp19:.2e} | {limits:.2} | {:.2} |",
            a.reversals,
            a.max_u,
            b.reversals,
            b.max_u,
            tops[tops.len() / 2],
            bottoms.get(bottoms.len() / 2).copied().unwrap_or(0.0),
            step / n as f64
        );
        if !worst.is_empty() {
            println!(
                "|   chattering seeds: {:?} |",
                &worst[..worst.len().min(12)]
            );
        }
    }
}
