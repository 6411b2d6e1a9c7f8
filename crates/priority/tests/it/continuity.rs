//! Continuity of the QP's solution as `K(t)` varies (paper Prop. 6; docs/method.md#time-varying-priorities), solved
//! with the qp-backends active-set solver on random conflicting soft tasks:
//!
//! * `Rotate`: `|u(t + dt) - u(t)| / dt` stays below `L_p * sigma'_max / (tau / 2)`, where `L_p`
//!   is the Lipschitz constant of the *static* solution along the turning path (the QP solved at
//!   `K = path(p)` on a fine grid of phases, no time involved) and `sigma'_max / (tau / 2)` the
//!   fastest a swap's phases move (each of its two stages covers one unit of phase in `tau / 2`);
//! * the same bound *fails* for `Jump` (at the switch) and for `Linear` (half-way through the swap,
//!   where the blend forces both conflicting tasks at once): the property can fail.

use crate::common;

use common::qp::{SlackQp, TaskData};
use priority::{
    Event, FixedPriority, InsertionForm, LiveSchedule, Prioritization, Profile, Schedule,
    ScheduleSpec, Slot, TaskSet, TransitionMethod,
};
use proptest::prelude::*;
use test_kit::SplitMix64;

const SWAP_AT: f64 = 1.0;
const TAU: f64 = 1.0;
const DT: f64 = 1e-3;
const KAPPA: f64 = 10.0;

/// Two soft tasks that conflict: `a_1 = -a_0 + 0.1 w`, both asking `b > 0`.
fn conflicting_tasks(seed: u64, n_u: usize) -> TaskData {
    let mut rng = SplitMix64::new(seed);
    let a0: Vec<f64> = (0..n_u).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let a1: Vec<f64> = a0
        .iter()
        .map(|v| -v + 0.1 * rng.uniform(-1.0, 1.0))
        .collect();
    let b = vec![rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0)];
    TaskData {
        n_u,
        a: [a0, a1].concat(),
        b,
        l: rng.uniform(1.0, 10.0),
    }
}

fn swap_schedule(method: TransitionMethod, profile: Profile) -> Schedule {
    Schedule::new(&ScheduleSpec {
        tasks: TaskSet::new(["first", "second"]).unwrap(),
        initial: vec![vec!["first".into()], vec!["second".into()]],
        events: vec![Event::swap(SWAP_AT, TAU, profile, "first", "second")],
        kappa: KAPPA,
        method,
        insertion_form: InsertionForm::Inert,
    })
    .unwrap()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The largest `|u(t + dt) - u(t)| / dt` over `[0, 3] s` and where it occurs.
fn peak_rate(data: &TaskData, schedule: &Schedule) -> (f64, f64) {
    let mut qp = SlackQp::new(data, schedule.n_rows());
    let mut prev = qp.solve_at(schedule, 0.0);
    let mut peak = (0.0, 0.0);
    for i in 1..=3000 {
        let t = f64::from(i) * DT;
        let u = qp.solve_at(schedule, t);
        let rate = dist(&u, &prev) / DT;
        if rate > peak.0 {
            peak = (rate, t);
        }
        prev = u;
    }
    peak
}

/// `L_p`: the largest chord slope of the static solution `U(p)` (the QP at `K = path(p)`) over a
/// phase grid of step `2.5e-4` on `[-1, 1]`. The path is read off a Rotate schedule that turns
/// linearly in time (a Linear-profile swap: `p = 1 - 2 (t - t_e) / tau`, so `t` maps to `p`).
fn phase_lipschitz(data: &TaskData) -> f64 {
    let path = swap_schedule(TransitionMethod::Rotate, Profile::Linear);
    let mut qp = SlackQp::new(data, 1);
    let steps = 8000;
    let dp = 2.0 / f64::from(steps);
    let u_at = |qp: &mut SlackQp<'_>, i: u32| {
        qp.solve_at(&path, SWAP_AT + TAU * f64::from(i) / f64::from(steps))
    };
    let mut prev = u_at(&mut qp, 0);
    let mut lip: f64 = 0.0;
    for i in 1..=steps {
        let u = u_at(&mut qp, i);
        lip = lip.max(dist(&u, &prev) / dp);
        prev = u;
    }
    lip
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0006), ..ProptestConfig::default() })]

    #[test]
    fn rotate_keeps_the_command_lipschitz_and_the_baselines_break_it(
        seed in any::<u64>(), n_u in 2_usize..=7, pidx in 0_usize..3,
    ) {
        let profile = [Profile::Linear, Profile::Smoothstep, Profile::Quintic][pidx];
        let data = conflicting_tasks(seed, n_u);
        // Margin 1.25 over the grid estimate of L_p (chords of the time grid and of the phase grid
        // differ), plus 1e-6 for solver round-off divided by dt.
        let bound = 1.25 * phase_lipschitz(&data) * profile.max_slope() / (TAU / 2.0) + 1e-6 / DT;

        let (rotate, _) = peak_rate(&data, &swap_schedule(TransitionMethod::Rotate, profile));
        prop_assert!(rotate <= bound, "rotate peak {rotate} > bound {bound}");

        let (jump, t_jump) = peak_rate(&data, &swap_schedule(TransitionMethod::Jump, profile));
        prop_assert!(jump > bound, "jump peak {jump} not above bound {bound}");
        prop_assert!((t_jump - SWAP_AT).abs() <= DT + 1e-12, "jump peak at {t_jump}");

        let (linear, t_linear) = peak_rate(&data, &swap_schedule(TransitionMethod::Linear, profile));
        prop_assert!(linear > bound, "linear peak {linear} not above bound {bound}");
        let middle = SWAP_AT + 0.5 * TAU;
        prop_assert!((t_linear - middle).abs() <= 0.15 * TAU, "linear peak at {t_linear}, not half-way");
    }
}

/// Swaps of the two conflicting tasks pushed into a [`LiveSchedule`] while the QP is solved at
/// every step, at random times (mostly while the previous swap is still turning), with random
/// `tau` and profiles: returns the peak `|du/dt|` and the bound `L_p max(sigma'_max / (tau / 2))`
/// (margin as above). Each stage of a transition moves a phase by at most 1 in at least
/// `tau / 2`, from wherever the previous one left it, so the bound holds whatever arrives when.
fn live_swaps(data: &TaskData, method: TransitionMethod, seed: u64) -> (f64, f64) {
    let mut rng = SplitMix64::new(seed);
    let tasks = TaskSet::new(["first", "second"]).unwrap();
    let mut live = LiveSchedule::new(
        tasks,
        &[["first"], ["second"]],
        KAPPA,
        method,
        InsertionForm::Inert,
    )
    .unwrap();
    let profiles = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];
    let mut qp = SlackQp::new(data, live.n_rows());
    let mut prev = qp.solve_at(&live, 0.0);
    let (mut peak, mut fastest) = (0.0_f64, 0.0_f64);
    let mut next_event = rng.uniform(0.1, 0.5);
    for i in 1..=4000 {
        let t = f64::from(i) * DT;
        if t >= next_event {
            let tau = rng.uniform(0.2, 1.0);
            let profile = profiles[(rng.next_u64() % 3) as usize];
            live.push(Event::swap(next_event, tau, profile, "first", "second"))
                .unwrap();
            fastest = fastest.max(profile.max_slope() / (tau / 2.0));
            next_event += rng.uniform(0.05, 0.6);
        }
        let u = qp.solve_at(&live, t);
        peak = peak.max(dist(&u, &prev) / DT);
        prev = u;
    }
    let bound = 1.25 * phase_lipschitz(data) * fastest + 1e-6 / DT;
    (peak, bound)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0019), ..ProptestConfig::default() })]

    /// Priorities changed while the controller runs: under `Rotate` the command stays within the
    /// Lipschitz bound of the precomputed case however the swaps overlap; the same swaps under
    /// `Jump` break it (so the check can fail).
    #[test]
    fn live_swaps_keep_the_command_lipschitz_under_rotate(seed in any::<u64>(), n_u in 2_usize..=7) {
        let data = conflicting_tasks(seed, n_u);
        let (rotate, bound) = live_swaps(&data, TransitionMethod::Rotate, seed ^ 0x11);
        prop_assert!(rotate <= bound, "rotate peak {rotate} > bound {bound}");
        let (jump, bound) = live_swaps(&data, TransitionMethod::Jump, seed ^ 0x11);
        prop_assert!(jump > bound, "jump peak {jump} not above bound {bound}");
    }
}

/// With the inert form, a task before its insertion leaves `u` exactly as the run without it; with
/// the paper's form it does not (its row still resists a decrease of `h` at `rho = 0`).
#[test]
fn inert_insertion_has_no_effect_before_it_and_the_paper_form_has_one() {
    let two = conflicting_tasks(7, 4);
    // The third task asks to keep `a_2 . u >= 0` along the direction the other two push `u` to.
    let mut alone = SlackQp::new(&two, 1);
    let fixed = FixedPriority::from_matrix(
        TaskSet::new(["first", "second"]).unwrap(),
        vec![1.0, -1.0 / KAPPA],
        1,
        InsertionForm::Inert,
    )
    .unwrap();
    let u_two = alone.solve_at(&fixed, 0.0);
    let a2: Vec<f64> = u_two.iter().map(|v| -v).collect();
    let three = TaskData {
        n_u: 4,
        a: [two.a.clone(), a2].concat(),
        b: vec![two.b[0], two.b[1], 0.5],
        l: two.l,
    };
    for (form, identical) in [(InsertionForm::Inert, true), (InsertionForm::Paper, false)] {
        let schedule = Schedule::new(&ScheduleSpec {
            tasks: TaskSet::new(["first", "second", "late"]).unwrap(),
            initial: vec![vec!["first".into()], vec!["second".into()]],
            events: vec![Event::insert(
                1.0,
                0.5,
                Profile::Smoothstep,
                "late",
                Slot::Bottom,
            )],
            kappa: KAPPA,
            method: TransitionMethod::Rotate,
            insertion_form: form,
        })
        .unwrap();
        let mut qp = SlackQp::new(&three, schedule.n_rows());
        for t in [0.0, 0.5, 0.999] {
            let diff = dist(&qp.solve_at(&schedule, t), &u_two);
            if identical {
                assert!(diff < 1e-9, "{form:?} at {t}: |du| = {diff}");
            } else {
                assert!(
                    diff > 1e-3,
                    "{form:?} at {t}: expected an effect, |du| = {diff}"
                );
            }
        }
    }
}

/// Prints the three peaks for one fixed data set (7 inputs, smoothstep, 1 s swap, 1 kHz) for the
/// crate README and docs/method.md#continuity: `cargo test -p priority --test it continuity:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn print_measured_peaks() {
    let data = conflicting_tasks(2020, 7);
    let lp = phase_lipschitz(&data);
    eprintln!(
        "L_p = {lp:.4}; bound (smoothstep) = {:.4}",
        1.25 * lp * 1.5 / (TAU / 2.0)
    );
    for method in [
        TransitionMethod::Jump,
        TransitionMethod::Linear,
        TransitionMethod::Rotate,
    ] {
        let (peak, at) = peak_rate(&data, &swap_schedule(method, Profile::Smoothstep));
        eprintln!("{method:?}: max |du/dt| = {peak:.4} at t = {at:.3} s");
    }
}
