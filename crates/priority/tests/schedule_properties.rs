//! Property tests of schedules: `K(t)` well-formed at every sampled instant and at every
//! breakpoint +- eps (Rotate), `rho` in `[0, 1]`, Lipschitz bounds promised by the profile, and the
//! resting state equal to the stack the events lead to.

mod common;

use common::qp::qp_judge;
use common::{pairwise_judge, random_schedule};
use priority::{Prioritization, Schedule, TransitionMethod};
use proptest::prelude::*;

/// Sample times: a grid of step `h` over `[-0.5, settled + 1]`, plus every breakpoint +- eps.
fn sample_times(schedule: &Schedule, settled: f64, h: f64, eps: f64) -> Vec<f64> {
    let mut ts: Vec<f64> = (0..)
        .map(|i| -0.5 + h * f64::from(i))
        .take_while(|&t| t <= settled + 1.0)
        .collect();
    for &b in schedule.breakpoints() {
        ts.extend([b - eps, b, b + eps]);
    }
    ts
}

fn k_of(s: &Schedule, t: f64) -> Vec<f64> {
    let mut k = vec![0.0; s.n_rows() * s.n_tasks()];
    s.k_at(t, &mut k);
    k
}

fn rho_of(s: &Schedule, t: f64) -> Vec<f64> {
    let mut rho = vec![0.0; s.n_tasks()];
    s.rho_at(t, &mut rho);
    rho
}

/// The largest `sigma'_max / tau` over events with `tau > 0`, and whether any event has `tau = 0`.
fn rate_bound(spec: &priority::ScheduleSpec) -> (f64, bool) {
    let mut rate: f64 = 0.0;
    let mut has_instant = false;
    for e in &spec.events {
        if e.tau > 0.0 {
            rate = rate.max(e.profile.max_slope() / e.tau);
        } else {
            has_instant = true;
        }
    }
    (rate, has_instant)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0005), ..ProptestConfig::default() })]

    /// Rotate: well-formed (independent Bellman-Ford judge, tolerance 1e-9 per row) at a 5 ms grid
    /// and at every breakpoint +- 1e-9 s, and by the active-set QP judge at every breakpoint +- 1e-9 s;
    /// rho in [0, 1]; no NaN.
    #[test]
    fn rotate_is_well_formed_everywhere(seed in any::<u64>(), n in 2_usize..=5, n_events in 1_usize..=6) {
        let r = random_schedule(seed, n, n_events, TransitionMethod::Rotate);
        let s = Schedule::new(&r.spec).unwrap();
        for t in sample_times(&s, r.settled, 5e-3, 1e-9) {
            let k = k_of(&s, t);
            prop_assert!(k.iter().all(|v| v.is_finite()));
            prop_assert!(pairwise_judge(&k, s.n_rows(), n, 1e-9), "ill-formed K at t = {t}: {k:?}\nspec: {:?}", r.spec);
            let rho = rho_of(&s, t);
            prop_assert!(rho.iter().all(|v| (0.0..=1.0).contains(v)), "rho {rho:?} at {t}");
        }
        // The active-set QP judge at every breakpoint +- 1e-9 s as well.
        for &b in s.breakpoints() {
            for t in [b - 1e-9, b + 1e-9] {
                prop_assert!(qp_judge(&k_of(&s, t), s.n_rows(), n), "QP judge: ill-formed K at t = {t}");
            }
        }
    }

    /// Lipschitz constants the profiles promise (crate docs): entrywise |dK/dt| <= 4 sigma'/tau
    /// (Rotate), <= 2 sigma'/tau (Linear), |d rho/dt| <= sigma'/tau; Jump is constant between
    /// breakpoints. Checked on chords of 1 ms (mean value theorem), across intervals without an
    /// instant (tau = 0) event or a Jump switch; tolerance 1e-9.
    #[test]
    fn lipschitz_as_promised(seed in any::<u64>(), n in 2_usize..=4, n_events in 1_usize..=5, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let (rate, _) = rate_bound(&r.spec);
        let k_bound = match method { TransitionMethod::Rotate => 4.0 * rate, TransitionMethod::Linear => 2.0 * rate, _ => 0.0 };
        let instants: Vec<f64> = r.spec.events.iter().filter(|e| e.tau == 0.0 || method == TransitionMethod::Jump).map(|e| e.time).collect();
        let h = 1e-3;
        let mut t = -0.5;
        while t <= r.settled + 1.0 {
            let jumps_inside = instants.iter().any(|&ti| ti > t && ti <= t + h);
            if !jumps_inside {
                let (k0, k1) = (k_of(&s, t), k_of(&s, t + h));
                let slope = k0.iter().zip(&k1).map(|(a, b)| (b - a).abs() / h).fold(0.0, f64::max);
                prop_assert!(slope <= k_bound + 1e-9, "|dK/dt| = {slope} > {k_bound} at t = {t}");
                let instant_rho = r.spec.events.iter().any(|e| e.tau == 0.0 && e.time > t && e.time <= t + h);
                if !instant_rho {
                    let (r0, r1) = (rho_of(&s, t), rho_of(&s, t + h));
                    let slope = r0.iter().zip(&r1).map(|(a, b)| (b - a).abs() / h).fold(0.0, f64::max);
                    prop_assert!(slope <= rate + 1e-9, "|drho/dt| = {slope} > {rate} at t = {t}");
                }
            }
            t += h;
        }
    }

    /// After the last transition every method rests on the stack the generator simulated:
    /// K rows [1, -1/kappa] / [-1/kappa, 1] / [-1, -1] and rho = presence.
    #[test]
    fn rests_on_the_final_stack(seed in any::<u64>(), n in 2_usize..=5, n_events in 1_usize..=6, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let t = r.settled + 0.5;
        let (k, rho) = (k_of(&s, t), rho_of(&s, t));
        let inv = 1.0 / r.spec.kappa;
        for (row, &(i, j)) in s.pairs().iter().enumerate() {
            let expected = match (r.final_levels[i], r.final_levels[j]) {
                (Some(a), Some(b)) if a < b => [1.0, -inv],
                (Some(a), Some(b)) if a > b => [-inv, 1.0],
                _ => [-1.0, -1.0],
            };
            let got = [k[row * n + i], k[row * n + j]];
            prop_assert!((got[0] - expected[0]).abs() < 1e-12 && (got[1] - expected[1]).abs() < 1e-12, "pair ({i},{j}): {got:?} vs {expected:?}");
            prop_assert_eq!(k.iter().enumerate().filter(|(c, v)| c / n == row && **v != 0.0).count(), 2);
        }
        for (task, level) in r.final_levels.iter().enumerate() {
            prop_assert_eq!(rho[task], if level.is_some() { 1.0 } else { 0.0 });
        }
    }

    /// Steady spans, what a controller may skip reading over: each contains its `t`, and at its
    /// start, its middle, just inside its end and at every sample time inside it, `K` and `rho`
    /// are the bits they are at `t`. Spans exist before the first event and after the last
    /// transition (there the last one never ends). Sampled on a 5 ms grid and at every
    /// breakpoint +- 1e-9 s.
    #[test]
    fn steady_spans_hold_the_same_bits(seed in any::<u64>(), n in 2_usize..=4, n_events in 1_usize..=5, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let bits = |v: Vec<f64>| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
        let ts = sample_times(&s, r.settled, 5e-3, 1e-9);
        let first_event = r.spec.events.iter().map(|e| e.time).fold(f64::INFINITY, f64::min);
        for &t in &ts {
            let Some(span) = s.steady_span(t) else {
                prop_assert!(t >= first_event && t <= r.settled, "no span at t = {t}, outside every transition");
                continue;
            };
            prop_assert!(span.contains(&t), "{span:?} does not contain {t}");
            let (k, rho) = (bits(k_of(&s, t)), bits(rho_of(&s, t)));
            let lo = if span.start.is_finite() { span.start } else { t - 10.0 };
            let hi = if span.end.is_finite() { span.end } else { t + 10.0 };
            let probes = [lo, 0.5 * (lo + hi), hi - 1e-9 * (1.0 + hi.abs())];
            for u in probes.into_iter().chain(ts.iter().copied()).filter(|u| span.contains(u)) {
                prop_assert_eq!(&bits(k_of(&s, u)), &k, "K at {} differs from K at {} in {:?}", u, t, span);
                prop_assert_eq!(&bits(rho_of(&s, u)), &rho, "rho at {} differs from rho at {} in {:?}", u, t, span);
            }
            if t > r.settled {
                prop_assert_eq!(span.end, f64::INFINITY);
            }
        }
    }
}
