//! The `deep-stack` example: 16 conflicting position tasks of the Panda, one per level, with
//! `kappa = 30` asked for. The schedule lowers the ratio so that the chain stays within
//! `priority::MAX_CHAIN_RATIO`, both backends solve every QP, and the priorities decide: at the
//! end every task is nearer its target than every task below it.

use sim::scenario::Scenario;
use sim::simulate::{run_scenario, NoObserver, RunOptions};
use std::path::Path;

#[test]
fn sixteen_levels_solve_on_both_backends_and_keep_their_order() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/deep-stack.toml");
    let scenario = Scenario::from_file(&path).expect("the example loads");
    let mut finals = Vec::new();
    for backend in ["active-set", "clarabel"] {
        let options = RunOptions {
            backend: Some(backend.to_owned()),
            ..RunOptions::default()
        };
        let run = run_scenario(&scenario, &options, &mut NoObserver).expect("it runs");
        let s = &run.summary;
        assert_eq!(s.non_optimal_steps, 0, "{backend}: {:?}", s.first_fallback);
        assert_eq!(s.priority.levels, 16);
        let expected = priority::MAX_CHAIN_RATIO.powf(1.0 / 15.0);
        assert!(
            (s.priority.kappa_used - expected).abs() < 1e-12,
            "{backend}"
        );
        assert_eq!(s.priority.kappa, 30.0);
        assert!(!s.chatter.chattering, "{backend}: {:?}", s.chatter);
        // The distances to the targets (h = -|p - p_d|^2) at the end, highest task first.
        let h = run.trace.h(run.trace.len() - 1);
        let names = run.trace.task_names();
        let distance: Vec<f64> = (0..16)
            .map(|i| {
                let column = names.iter().position(|n| *n == format!("p{i}")).unwrap();
                (-h[column]).sqrt()
            })
            .collect();
        for i in 0..15 {
            assert!(
                distance[i] < distance[i + 1],
                "{backend}: p{i} ends {:.4} m from its target, p{} {:.4} m",
                distance[i],
                i + 1,
                distance[i + 1]
            );
        }
        assert!(
            distance[0] < 0.02,
            "{backend}: the top task {:.4} m away",
            distance[0]
        );
        finals.push(distance);
    }
    // The two backends end at the same place (to the interior-point method's accuracy).
    for (a, b) in finals[0].iter().zip(&finals[1]) {
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }
}

/// Six position tasks with targets on a 10 cm circle, all inserted at t = 0 on levels of their
/// own (chain ratio at the bound): during the insertion, the rows grow with `rho(t)` by orders
/// of magnitude, and Clarabel updated in place once stalled at 0.581 s on a QP a fresh solver
/// solves. Every QP of the first 0.6 s is solved.
#[test]
fn clarabel_solves_every_qp_of_an_insertion_of_six_conflicting_tasks() {
    let mut text = String::from(
        "dt = 0.001\nduration = 0.6\nl = 1000.0\nkappa = 30.0\n\
         [robot]\nbuiltin = \"panda\"\n\
         q0 = [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]\n\
         [[tasks]]\nname = \"limits\"\nkind = \"joint_limits\"\ngain = 1.0\nalpha = 5.0\n",
    );
    for i in 0..6 {
        let angle = std::f64::consts::TAU * f64::from(i) / 6.0;
        let (x, y) = (0.4 + 0.1 * angle.cos(), 0.1 * angle.sin());
        text.push_str(&format!(
            "[[tasks]]\nname = \"p{i}\"\nkind = \"ee_position\"\ngain = 1.0\nalpha = 1.0\n\
             target = [{x}, {y}, 0.5]\n"
        ));
    }
    for i in 0..6 {
        text.push_str(&format!(
            "[[events]]\nt = 0.0\nkind = \"insert\"\ntask = \"p{i}\"\n"
        ));
    }
    let scenario = Scenario::from_toml(&text, "six", ".".into(), "six").expect("valid");
    let options = RunOptions {
        backend: Some("clarabel".to_owned()),
        ..RunOptions::default()
    };
    let run = run_scenario(&scenario, &options, &mut NoObserver).expect("it runs");
    assert_eq!(run.summary.priority.levels, 6);
    assert_eq!(
        run.summary.non_optimal_steps, 0,
        "{:?}",
        run.summary.first_fallback
    );
}
