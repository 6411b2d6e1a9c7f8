//! The closed loop allocates nothing per step: controller, kinematics, trace recording and the
//! Euler update all run in buffers reserved when the run is built.

use sim::scenario::default_scenario;
use sim::simulate::{NoObserver, RunOptions, Simulation};

#[test]
fn control_steps_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let scenario = default_scenario().load().expect("default scenario");
    let options = RunOptions {
        timing: true,
        ..RunOptions::default()
    };
    let mut simulation = Simulation::new(&scenario, &options).expect("builds");
    // Warm up past the first insertion, then count over both events (10 s and 20 s) and beyond.
    for _ in 0..100 {
        assert!(simulation.step(&mut NoObserver).expect("step"));
    }
    let (steps, allocations) = test_kit::allocations_during(|| {
        let mut steps = 0;
        while simulation.step(&mut NoObserver).expect("step") {
            steps += 1;
        }
        steps
    });
    assert_eq!(steps, scenario.steps - 100);
    assert_eq!(allocations, 0, "{allocations} allocations in {steps} steps");
}
