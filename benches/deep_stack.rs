//! The control step against the depth of the stack: `N` conflicting position tasks of the
//! Panda (targets on a 10 cm circle, the `conflict` scenario's `kappa = 30`, `l = 1000` and
//! joint limits), all inserted at t = 0, either each on a level of its own (`chain-N`: `N`
//! levels) or half on each of two levels (`two-level-N`), active-set backend.
//!
//! As in `control_step`, the states are those of the closed-loop run, visited in order at their
//! own times; only the steady part after the one-second insertion is timed (t from 1 s to 3 s),
//! so the figure is what the stack costs while it holds.

use criterion::{criterion_group, criterion_main, Criterion};
use sim::build::build;
use sim::scenario::Scenario;
use sim::simulate::{run_scenario, NoObserver, RunOptions};
use std::fmt::Write as _;
use std::hint::black_box;

/// The scenario of `n` position tasks, on `n` levels or on two.
fn deep_scenario(n: usize, two_levels: bool) -> String {
    let mut s = String::from(
        "dt = 0.001\nduration = 3.0\nl = 1000.0\nkappa = 30.0\n\
         [robot]\nbuiltin = \"panda\"\n\
         q0 = [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]\n\
         [[tasks]]\nname = \"limits\"\nkind = \"joint_limits\"\ngain = 1.0\nalpha = 5.0\n",
    );
    for i in 0..n {
        let angle = std::f64::consts::TAU * i as f64 / n as f64;
        let (x, y) = (0.4 + 0.1 * angle.cos(), 0.1 * angle.sin());
        write!(
            s,
            "[[tasks]]\nname = \"p{i}\"\nkind = \"ee_position\"\ngain = 1.0\nalpha = 1.0\n\
             target = [{x}, {y}, 0.5]\n"
        )
        .unwrap();
    }
    for i in 0..n {
        // Two levels: the first task of each half opens its level at the bottom, the others join it.
        let level = match (two_levels, i) {
            (false, _) => String::new(),
            (true, i) if i == 0 || i == n / 2 => String::new(),
            (true, i) => format!("level = {}\n", usize::from(i >= n / 2)),
        };
        write!(
            s,
            "[[events]]\nt = 0.0\nkind = \"insert\"\ntask = \"p{i}\"\n{level}"
        )
        .unwrap();
    }
    s
}

fn deep_stack(c: &mut Criterion) {
    let mut group = c.benchmark_group("deep_stack");
    for (layout, two_levels) in [("chain", false), ("two-level", true)] {
        for n in [1, 2, 4, 8, 16] {
            if two_levels && n < 2 {
                continue;
            }
            let text = deep_scenario(n, two_levels);
            let name = format!("{layout}-{n}");
            let scenario = Scenario::from_toml(&text, &name, ".".into(), &name)
                .expect("the generated scenario is valid");
            let options = RunOptions {
                backend: Some("active-set".to_owned()),
                ..RunOptions::default()
            };
            let run = run_scenario(&scenario, &options, &mut NoObserver).expect("it runs");
            let dof = run.trace.q(0).len();
            let first = (1.0 / scenario.dt).round() as usize;
            let states: Vec<f64> = (first..run.trace.len())
                .flat_map(|k| run.trace.q(k).iter().copied())
                .collect();
            let n_states = run.trace.len() - first;
            let mut controller = build(&scenario, &options).expect("it builds").controller;
            // Up to the first timed state, as in the loop (the schedule's insertion included).
            for k in 0..first {
                controller
                    .step(run.trace.q(k), k as f64 * scenario.dt)
                    .expect("a valid state");
            }
            let mut k = 0;
            group.bench_function(&name, |b| {
                b.iter(|| {
                    k = if k + 1 == n_states { 0 } else { k + 1 };
                    let t = (first + k) as f64 * scenario.dt;
                    black_box(
                        controller
                            .step(&states[k * dof..(k + 1) * dof], t)
                            .expect("a valid state"),
                    )
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, deep_stack);
criterion_main!(benches);
