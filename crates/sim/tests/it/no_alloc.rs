//! The closed loop allocates nothing per step: controller, kinematics, trace recording and the
//! Euler update all run in buffers reserved when the run is built.

use sim::scenario::default_scenario;
use sim::simulate::{NoObserver, RunOptions, Simulation};

#[test]
fn control_steps_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let scenario = default_scenario().load().expect("default scenario");
    count_allocations(&scenario);
}

/// `panda-pose`: the pose task, ten collision pairs, the self-collision pairs of the Panda's
/// sphere set, joint and velocity limits, and a posture task.
#[test]
fn panda_pose_steps_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let scenario = sim::scenario::embedded("panda-pose")
        .expect("embedded")
        .load()
        .expect("panda-pose");
    count_allocations(&scenario);
}

/// Runs 100 steps, then counts the allocations of the rest of the run (none expected).
fn count_allocations(scenario: &sim::scenario::Scenario) {
    let options = RunOptions {
        timing: true,
        ..RunOptions::default()
    };
    let mut simulation = Simulation::new(scenario, &options).expect("builds");
    // Warm up past the first steps (the default scenario: its first insertion), then count over
    // the rest of the run (the default scenario: both events, at 10 s and 20 s, and beyond).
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

/// The task kinds of issue 16 allocate nothing per step either: a pose and an orientation task
/// on links, a position task on the elbow, the field of view and the velocity limits, through
/// their insertions.
#[test]
fn the_pose_orientation_fov_and_velocity_limit_steps_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let scenario = sim::scenario::Scenario::from_toml(
        NEW_KINDS,
        "no_alloc:new-kinds",
        std::path::PathBuf::from("."),
        "new-kinds",
    )
    .expect("the scenario loads");
    count_allocations(&scenario);
}

const NEW_KINDS: &str = r#"
dt = 0.001
duration = 3.0
l = 1000.0
kappa = 30.0

[robot]
builtin = "panda"
q0 = [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]

[[tasks]]
name = "limits"
kind = "joint_limits"
gain = 1.0
alpha = 5.0

[[tasks]]
name = "velocity"
kind = "velocity_limits"
scale = 0.5

[[tasks]]
name = "view"
kind = "field_of_view"
gain = 1.0
alpha = 2.0
camera = { xyz = [0.0, 0.0, 0.05] }
point = [0.5, 0.0, 0.0]
half_angle = 0.8

[[tasks]]
name = "pose"
kind = "ee_pose"
gain = 1.0
alpha = 1.0
target = { xyz = [0.5, 0.2, 0.4], rpy = { kind = "sine", center = [3.1, 0.0, 0.0], amplitude = [0.0, 0.1, 0.0], frequency = 0.5 } }
position_weight = 10.0

[[tasks]]
name = "orientation"
kind = "ee_orientation"
gain = 1.0
alpha = 1.0
link = "panda_link7"
target = [3.0, 0.1, 0.2]

[[tasks]]
name = "elbow"
kind = "ee_position"
gain = 1.0
alpha = 1.0
link = "panda_link4"
target = [0.1, 0.0, 0.6]

[[events]]
t = 0.0
kind = "insert"
task = "pose"

[[events]]
t = 1.0
kind = "insert"
task = "orientation"

[[events]]
t = 1.5
kind = "insert"
task = "elbow"
"#;
