//! Collision and self-collision barriers: every row's `dh/dq` against central finite differences
//! of `h` along random motions (the Panda with its default spheres, and an awkward URDF chain),
//! coincident centres, typed errors on bad input, the default pairs, and a closed loop where a
//! soft flange task pushes the arm into a sphere obstacle and the safety rows hold it off, on
//! both backends.
#![cfg(feature = "robot")]

use cbf_core::robot::{
    joint_limits, Collision, FramePosition, Obstacle, RobotSphere, RobotSystem, SelfCollision,
    SphereTableError,
};
use cbf_core::{
    CbfTask, ClassK, ConfigError, ControlAffine, ControllerBuilder, Criticality, FixedTarget, Task,
    TaskRowsMut, Tracking,
};
use nalgebra::{IsometryMatrix3, Vector3};
use priority::{FixedPriority, InsertionForm, TaskSet};
use qp_backends::{ActiveSetSolver, ClarabelSolver, QpSolver};
use robot_kin::{panda, KinematicsCache, SerialChain};
use test_kit::SplitMix64;

fn linear(alpha: f64) -> ClassK {
    ClassK::linear(alpha).unwrap()
}

fn panda_spheres(chain: &SerialChain) -> Vec<RobotSphere> {
    RobotSphere::table(chain, panda::COLLISION_SPHERES).unwrap()
}

/// The awkward URDF arm of robot-kin's fixtures (revolute, prismatic and continuous joints,
/// odd axes, fixed joints folded in), world to tool.
fn exotic() -> SerialChain {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robot-kin/tests/fixtures/exotic.urdf"
    );
    SerialChain::from_urdf_file(path, "world", "tool").unwrap()
}

/// A few spheres on the exotic arm's links, off their origins.
const EXOTIC_SPHERES: [(&str, [f64; 3], f64); 7] = [
    ("base", [0.02, 0.0, 0.05], 0.05),
    ("l1", [0.0, 0.03, 0.1], 0.04),
    ("l2", [0.1, -0.02, 0.0], 0.035),
    ("l2b", [0.05, 0.05, 0.02], 0.03),
    ("l3", [0.0, 0.0, 0.12], 0.03),
    ("l5", [0.04, 0.01, -0.03], 0.025),
    ("tool", [0.0, 0.0, 0.02], 0.02),
];

/// Obstacles around both arms: two balls and two half-spaces (one slanted).
fn obstacles() -> Vec<Obstacle> {
    let s = (1.0f64 / 3.0).sqrt();
    vec![
        Obstacle::sphere([0.45, 0.1, 0.5], 0.08).unwrap(),
        Obstacle::sphere([-0.2, 0.3, 0.2], 0.05).unwrap(),
        Obstacle::plane([0.0, 0.0, 1.0], -0.05).unwrap(),
        Obstacle::plane([s, -s, s], -0.7).unwrap(),
    ]
}

/// `h` and `dh/dq` (row-major) of `task` at `q`.
fn rows_at(
    task: &mut (impl Task<RobotSystem> + ?Sized),
    system: &mut RobotSystem,
    q: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let (m, n) = (task.n_rows(), q.len());
    let (mut h, mut dh_dx, mut dh_dt) = (vec![0.0; m], vec![0.0; m * n], vec![f64::NAN; m]);
    system.prepare(q).unwrap();
    task.evaluate(
        system,
        q,
        0.0,
        TaskRowsMut {
            h: &mut h,
            dh_dx: &mut dh_dx,
            dh_dt: &mut dh_dt,
        },
    )
    .unwrap();
    assert!(
        dh_dt.iter().all(|&v| v == 0.0),
        "static obstacles: dh/dt = 0"
    );
    (h, dh_dx)
}

/// A configuration uniform within the limits (+-pi for continuous joints).
fn random_q(chain: &SerialChain, rng: &mut SplitMix64) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    let lower = chain.lower_limits().iter();
    lower
        .zip(chain.upper_limits())
        .map(|(&lo, &hi)| {
            let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-pi, pi) };
            rng.uniform(lo, hi)
        })
        .collect()
}

/// Along `motions` random motions (q uniform in the limits, qdot uniform in [-1, 1]^n), every
/// row's `dh/dq . qdot` against `(h(q + e qdot) - h(q - e qdot)) / 2e`, `e = 1e-6`; tolerance
/// `1e-7 (1 + |fd|)` (the difference's truncation error is ~e^2 |h'''| ~ 1e-12, its rounding
/// ~1e-16 |h| / e ~ 1e-10). Returns the largest error seen.
fn check_rows(
    mut task: impl Task<RobotSystem>,
    mut system: RobotSystem,
    motions: usize,
    seed: u64,
    what: &str,
) -> f64 {
    task.setup(&system).unwrap();
    let mut rng = SplitMix64::new(seed);
    let (n, e) = (system.chain().dof(), 1e-6);
    let mut worst: f64 = 0.0;
    for motion in 0..motions {
        let q = random_q(system.chain(), &mut rng);
        let qdot: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let shifted =
            |s: f64| -> Vec<f64> { q.iter().zip(&qdot).map(|(q, v)| q + s * v).collect() };
        let (_, dh_dq) = rows_at(&mut task, &mut system, &q);
        let (h_plus, _) = rows_at(&mut task, &mut system, &shifted(e));
        let (h_minus, _) = rows_at(&mut task, &mut system, &shifted(-e));
        for r in 0..task.n_rows() {
            let analytic: f64 = (0..n).map(|j| dh_dq[r * n + j] * qdot[j]).sum();
            let fd = (h_plus[r] - h_minus[r]) / (2.0 * e);
            let error = (analytic - fd).abs();
            assert!(
                error <= 1e-7 * (1.0 + fd.abs()),
                "{what}: motion {motion}, row {r}: dh/dq.qdot = {analytic}, finite difference {fd}"
            );
            worst = worst.max(error);
        }
    }
    worst
}

#[test]
fn collision_rows_match_finite_differences_on_the_panda() {
    let system = RobotSystem::panda();
    let spheres = panda_spheres(system.chain());
    let obstacles = obstacles();
    let pairs = Collision::all_pairs(spheres.len(), obstacles.len());
    assert_eq!(pairs.len(), 19 * 4);
    let task = Collision::new(
        spheres,
        obstacles,
        pairs,
        2.0,
        0.01,
        linear(5.0),
        Criticality::Safety,
    )
    .unwrap();
    let worst = check_rows(task, system, 40, 11, "panda collision");
    eprintln!("panda collision: largest |dh/dq.qdot - fd| {worst:e}");
}

#[test]
fn self_collision_rows_match_finite_differences_on_the_panda() {
    let system = RobotSystem::panda();
    let spheres = panda_spheres(system.chain());
    let pairs = SelfCollision::default_pairs(&spheres);
    let task =
        SelfCollision::new(spheres, pairs, 3.0, 0.005, linear(5.0), Criticality::Safety).unwrap();
    let worst = check_rows(task, system, 40, 12, "panda self-collision");
    eprintln!("panda self-collision: largest |dh/dq.qdot - fd| {worst:e}");
}

#[test]
fn collision_rows_match_finite_differences_on_a_urdf_chain() {
    let chain = exotic();
    let spheres = RobotSphere::table(&chain, &EXOTIC_SPHERES).unwrap();
    let system = RobotSystem::new(chain);
    let obstacles = obstacles();
    let pairs = Collision::all_pairs(spheres.len(), obstacles.len());
    let collision = Collision::new(
        spheres.clone(),
        obstacles,
        pairs,
        1.0,
        0.0,
        linear(1.0),
        Criticality::Soft,
    )
    .unwrap();
    let worst = check_rows(collision, system.clone(), 40, 13, "exotic collision");
    eprintln!("exotic collision: largest |dh/dq.qdot - fd| {worst:e}");
    let pairs = SelfCollision::default_pairs(&spheres);
    assert!(!pairs.is_empty());
    let own = SelfCollision::new(spheres, pairs, 1.0, 0.0, linear(1.0), Criticality::Safety);
    let worst = check_rows(own.unwrap(), system, 40, 14, "exotic self-collision");
    eprintln!("exotic self-collision: largest |dh/dq.qdot - fd| {worst:e}");
}

/// A robot sphere centred exactly on an obstacle's centre, and two spheres on one centre: `h`
/// is the (negative) clearance, and `dh/dq` uses the base `+z` direction (the z row of the
/// position Jacobian, times the gain); nothing is NaN.
#[test]
fn coincident_centres_give_the_documented_direction() {
    let mut system = RobotSystem::panda();
    let chain = system.chain().clone();
    let frame = chain
        .frame(
            "panda_link4",
            IsometryMatrix3::translation(0.01, 0.02, 0.03),
        )
        .unwrap();
    let mut cache = KinematicsCache::new(&chain);
    chain.forward(&panda::READY, &mut cache).unwrap();
    let mut jac = vec![0.0; 21];
    let centre = cache.position_jacobian(&frame, &mut jac).unwrap();
    let sphere = RobotSphere::new(frame, 0.05).unwrap();
    let obstacle = Obstacle::sphere(centre.into(), 0.1).unwrap();
    let (gain, margin) = (2.0, 0.01);
    let mut task = Collision::new(
        vec![sphere],
        vec![obstacle],
        vec![(0, 0)],
        gain,
        margin,
        linear(1.0),
        Criticality::Safety,
    )
    .unwrap();
    task.setup(&system).unwrap();
    let (h, dh_dq) = rows_at(&mut task, &mut system, &panda::READY);
    assert_eq!(h[0], gain * (0.0 - 0.05 - 0.1 - margin));
    for j in 0..7 {
        assert_eq!(dh_dq[j], gain * jac[14 + j], "column {j}");
    }
    // Two spheres on one frame: the direction is +z for both, so dh/dq = gain z^T (J - J) = 0.
    let twin = RobotSphere::new(frame, 0.02).unwrap();
    let mut own = SelfCollision::new(
        vec![sphere, twin],
        vec![(0, 1)],
        1.0,
        0.0,
        linear(1.0),
        Criticality::Safety,
    )
    .unwrap();
    own.setup(&system).unwrap();
    let (h, dh_dq) = rows_at(&mut own, &mut system, &panda::READY);
    assert_eq!(h[0], 0.0 - 0.05 - 0.02);
    assert!(dh_dq.iter().all(|&v| v == 0.0), "{dh_dq:?}");
    // Almost coincident (1e-13 m apart): still the +z direction, still finite.
    let near = Obstacle::sphere((centre + Vector3::new(1e-13, 0.0, 0.0)).into(), 0.1).unwrap();
    let mut task = Collision::new(
        vec![sphere],
        vec![near],
        vec![(0, 0)],
        1.0,
        0.0,
        linear(1.0),
        Criticality::Safety,
    )
    .unwrap();
    task.setup(&system).unwrap();
    let (h, dh_dq) = rows_at(&mut task, &mut system, &panda::READY);
    assert!(h[0].is_finite() && dh_dq.iter().all(|v| v.is_finite()));
    assert_eq!(&dh_dq[..], &jac[14..]);
}

#[test]
fn bad_input_gives_typed_config_errors() {
    let system = RobotSystem::panda();
    let chain = system.chain();
    let frame = chain.link_frame("panda_link3").unwrap();
    let ok = RobotSphere::new(frame, 0.05).unwrap();
    let nan = f64::NAN;
    for radius in [0.0, -0.1] {
        assert!(matches!(
            RobotSphere::new(frame, radius),
            Err(ConfigError::NotPositive {
                what: "robot sphere radius",
                ..
            })
        ));
        assert!(matches!(
            Obstacle::sphere([0.0; 3], radius),
            Err(ConfigError::NotPositive {
                what: "obstacle sphere radius",
                ..
            })
        ));
    }
    assert!(matches!(
        RobotSphere::new(frame, nan),
        Err(ConfigError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::sphere([0.0, nan, 0.0], 0.1),
        Err(ConfigError::NonFinite {
            what: "obstacle sphere center",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        Obstacle::plane([0.0, 0.0, 1.0 + 2e-9], 0.0),
        Err(ConfigError::OutOfRange {
            what: "obstacle plane normal length",
            ..
        })
    ));
    assert!(Obstacle::plane([0.0, 0.0, 1.0 + 5e-10], 0.0).is_ok());
    assert!(matches!(
        Obstacle::plane([0.0, 0.0, 1.0], f64::INFINITY),
        Err(ConfigError::NonFinite {
            what: "obstacle plane offset",
            ..
        })
    ));
    // Unchecked enum values are checked again by the task.
    let collision = |obstacle: Obstacle, pairs: Vec<(usize, usize)>, gain: f64, margin: f64| {
        Collision::new(
            vec![ok],
            vec![obstacle],
            pairs,
            gain,
            margin,
            linear(1.0),
            Criticality::Safety,
        )
    };
    let plane = Obstacle::Plane {
        normal: [0.0, 0.6, 0.6],
        offset: 0.0,
    };
    assert!(matches!(
        collision(plane, vec![(0, 0)], 1.0, 0.0),
        Err(ConfigError::OutOfRange {
            what: "obstacle plane normal length",
            ..
        })
    ));
    let ball = Obstacle::Sphere {
        center: [0.0; 3],
        radius: -1.0,
    };
    assert!(matches!(
        collision(ball, vec![(0, 0)], 1.0, 0.0),
        Err(ConfigError::NotPositive { .. })
    ));
    let ball = Obstacle::sphere([0.5, 0.0, 0.5], 0.1).unwrap();
    assert!(matches!(
        collision(ball, vec![(1, 0)], 1.0, 0.0),
        Err(ConfigError::IndexOutOfRange {
            index: 1,
            size: 1,
            ..
        })
    ));
    assert!(matches!(
        collision(ball, vec![(0, 0), (0, 3)], 1.0, 0.0),
        Err(ConfigError::IndexOutOfRange {
            what: "collision pair's obstacle",
            index: 3,
            size: 1
        })
    ));
    for gain in [0.0, -1.0, nan] {
        assert!(
            collision(ball, vec![(0, 0)], gain, 0.0).is_err(),
            "gain {gain}"
        );
    }
    assert!(matches!(
        collision(ball, vec![(0, 0)], 1.0, -0.01),
        Err(ConfigError::OutOfRange {
            what: "collision margin (m)",
            ..
        })
    ));
    let own = |pairs: Vec<(usize, usize)>| {
        SelfCollision::new(
            vec![ok, ok],
            pairs,
            1.0,
            0.0,
            linear(1.0),
            Criticality::Safety,
        )
    };
    assert!(matches!(
        own(vec![(0, 2)]),
        Err(ConfigError::IndexOutOfRange {
            index: 2,
            size: 2,
            ..
        })
    ));
    assert!(matches!(
        own(vec![(1, 1)]),
        Err(ConfigError::IndexOutOfRange { index: 1, .. })
    ));
    assert!(own(vec![(1, 0)]).is_ok());
    // A table entry on a link that is not on the chain, or with a bad radius.
    let table = [
        ("panda_link3", [0.0; 3], 0.05),
        ("panda_hand", [0.0; 3], 0.05),
    ];
    assert!(matches!(
        RobotSphere::table(chain, &table),
        Err(SphereTableError::Link { index: 1, .. })
    ));
    let table = [("panda_link3", [0.0; 3], 0.0)];
    assert!(matches!(
        RobotSphere::table(chain, &table),
        Err(SphereTableError::Sphere { index: 0, .. })
    ));
    // A sphere on another chain's frame: refused when the controller is built.
    let other = RobotSystem::panda();
    let foreign = RobotSphere::new(other.chain().link_frame("panda_link5").unwrap(), 0.05).unwrap();
    let task = Collision::new(
        vec![foreign],
        vec![ball],
        vec![(0, 0)],
        1.0,
        0.0,
        linear(1.0),
        Criticality::Safety,
    )
    .unwrap();
    let own = RobotSystem::panda();
    let reach = reach(&own, [0.4, 0.0, 0.4]);
    let r = ControllerBuilder::new(own)
        .task("collision", task)
        .task("reach", reach)
        .build::<ActiveSetSolver, _>(alone("reach"), Default::default());
    let foreign_frame = |e: &ConfigError| match e {
        ConfigError::Task { source, .. } => matches!(**source, ConfigError::ForeignChain { .. }),
        _ => false,
    };
    assert!(r.as_ref().is_err_and(foreign_frame), "{:?}", r.err());
}

/// One soft task `name`, alone in the stack.
fn alone(name: &str) -> FixedPriority {
    let tasks = TaskSet::new([name]).unwrap();
    FixedPriority::new(tasks, &[[name]], 10.0, InsertionForm::Inert).unwrap()
}

/// The flange tracked to `target` (m, base frame), soft.
fn reach(system: &RobotSystem, target: [f64; 3]) -> impl Task<RobotSystem> {
    CbfTask::soft(
        FramePosition::new(system.chain().tip_frame()),
        Tracking::new(1.0, FixedTarget::new(target).unwrap()).unwrap(),
        linear(2.0),
    )
}

#[test]
fn default_pairs_skip_spheres_on_one_link_and_on_neighbouring_links() {
    let chain = SerialChain::panda();
    let spheres = panda_spheres(&chain);
    let pairs = SelfCollision::default_pairs(&spheres);
    // By hand from the table: spheres per joint count moved_by = 0..7 are
    // [1, 2, 2, 2, 2, 4, 2, 4] (links 7 and 8 ride on joint 7), 19 in all; all cross pairs
    // (19^2 - 53) / 2 = 154 minus the neighbours' 2+4+4+4+8+8+8 = 38.
    assert_eq!(pairs.len(), 116);
    let link = |i: usize| panda::COLLISION_SPHERES[i].0;
    let joint = |i: usize| link(i)[10..].parse::<usize>().unwrap().min(7);
    for &(i, j) in &pairs {
        assert!(i < j);
        assert!(joint(j) - joint(i) >= 2, "{} and {}", link(i), link(j));
    }
    // Every pair two joints apart is there.
    let expected = (0..19)
        .flat_map(|i| (i + 1..19).map(move |j| (i, j)))
        .filter(|&(i, j)| joint(j) - joint(i) >= 2)
        .count();
    assert_eq!(pairs.len(), expected);
    assert!(!pairs
        .iter()
        .any(|&(i, j)| link(i) == "panda_link7" && link(j) == "panda_link8"));
}

/// The smallest clearance (m) at `q` of every sphere to the ball `(centre, radius)` and of the
/// spheres moved by joint 2 and beyond to the floor `z >= 0`, computed from the poses (not by
/// the task).
fn clearances(
    chain: &SerialChain,
    spheres: &[RobotSphere],
    ball: ([f64; 3], f64),
    q: &[f64],
) -> (f64, f64) {
    let mut cache = KinematicsCache::new(chain);
    chain.forward(q, &mut cache).unwrap();
    let c_o = Vector3::from(ball.0);
    let (mut to_ball, mut to_floor) = (f64::INFINITY, f64::INFINITY);
    for s in spheres {
        let c = cache.pose(s.frame()).unwrap().translation.vector;
        to_ball = to_ball.min((c - c_o).norm() - s.radius() - ball.1);
        if s.frame().moved_by() >= 2 {
            to_floor = to_floor.min(c.z - s.radius());
        }
    }
    (to_ball, to_floor)
}

/// The flange, tracked (soft) to a point behind a ball obstacle, with the joint limits and the
/// collision rows of all 19 default spheres against the ball and of the moving ones against the
/// floor (safety): over 3 s
/// (dt = 1 ms) every QP is solved, the clearance of every sphere to the ball and to the floor
/// stays `>= margin - 1e-4` m, computed from the poses, and the arm does come close to the ball
/// (within 5 mm of the margin), on `Q`.
fn flange_pushed_into_a_ball<Q: QpSolver>(settings: Q::Settings) -> (f64, f64) {
    let system = RobotSystem::panda();
    let chain = system.chain().clone();
    let spheres = panda_spheres(&chain);
    let ball = ([0.45, 0.0, 0.47], 0.06);
    let obstacles = vec![
        Obstacle::sphere(ball.0, ball.1).unwrap(),
        Obstacle::plane([0.0, 0.0, 1.0], 0.0).unwrap(),
    ];
    let margin = 0.02;
    // Every sphere against the ball; those moved by joint 2 and beyond against the floor (the
    // base's and the shoulder column's spheres sit on it, and do not move).
    let mut pairs = Collision::all_pairs(spheres.len(), 1);
    pairs.extend(
        (0..spheres.len())
            .filter(|&i| spheres[i].frame().moved_by() >= 2)
            .map(|i| (i, 1)),
    );
    let collision = Collision::new(
        spheres.clone(),
        obstacles,
        pairs,
        1.0,
        margin,
        linear(10.0),
        Criticality::Safety,
    )
    .unwrap();
    let limits = joint_limits(&chain, 1.0, linear(10.0)).unwrap();
    let reach = reach(&system, [0.6, 0.0, 0.35]);
    let prio = alone("reach");
    let mut ctl = ControllerBuilder::new(system)
        .task("limits", limits)
        .task("collision", collision)
        .task("reach", reach)
        .slack_weight(10.0)
        .build::<Q, _>(prio, settings)
        .unwrap();
    let mut q = panda::READY;
    let dt = 1e-3;
    let start = clearances(&chain, &spheres, ball, &q);
    assert!(start.0 > margin && start.1 > margin, "{start:?}");
    let mut closest = f64::INFINITY;
    for k in 0..3000 {
        let info = ctl.step(&q, k as f64 * dt).unwrap();
        assert!(info.is_solved(), "step {k}: {info:?}");
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += dt * ui;
        }
        let (d, floor) = clearances(&chain, &spheres, ball, &q);
        assert!(d >= margin - 1e-4, "step {k}: {d} m from the ball");
        assert!(
            floor >= margin - 1e-4,
            "step {k}: {floor} m above the floor"
        );
        closest = closest.min(d);
    }
    assert!(
        closest < margin + 5e-3,
        "the arm never came near the ball: {closest} m"
    );
    let tip = {
        let mut cache = KinematicsCache::new(&chain);
        chain.forward(&q, &mut cache).unwrap();
        cache.tip_pose().translation.vector
    };
    (closest, (tip - Vector3::new(0.6, 0.0, 0.35)).norm())
}

/// Both backends keep the margin, and end the same run at the same place (1e-6 m).
#[test]
fn flange_pushed_into_a_ball_keeps_the_margin_on_both_backends() {
    let active = flange_pushed_into_a_ball::<ActiveSetSolver>(Default::default());
    let clarabel = flange_pushed_into_a_ball::<ClarabelSolver>(Default::default());
    eprintln!("closest clearance, final distance to the target (m): active set {active:?}");
    eprintln!("closest clearance, final distance to the target (m): clarabel {clarabel:?}");
    assert!((active.0 - clarabel.0).abs() < 1e-6 && (active.1 - clarabel.1).abs() < 1e-6);
}

/// `evaluate` of both tasks allocates nothing (after `setup`), and neither does a control step
/// with the default spheres' self-collision rows, collision rows and a soft flange task
/// (active-set backend).
#[test]
fn evaluation_and_steps_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let mut system = RobotSystem::panda();
    let spheres = panda_spheres(system.chain());
    let obstacles = obstacles();
    let pairs = Collision::all_pairs(spheres.len(), obstacles.len());
    let safety = Criticality::Safety;
    let mut collision = Collision::new(
        spheres.clone(),
        obstacles,
        pairs,
        1.0,
        0.0,
        linear(5.0),
        safety,
    )
    .unwrap();
    let pairs = SelfCollision::default_pairs(&spheres);
    let mut own = SelfCollision::new(spheres, pairs, 1.0, 0.0, linear(5.0), safety).unwrap();
    collision.setup(&system).unwrap();
    own.setup(&system).unwrap();
    let q = panda::READY;
    system.prepare(&q).unwrap();
    let m = collision.n_rows().max(own.n_rows());
    let (mut h, mut dh_dx, mut dh_dt) = (vec![0.0; m], vec![0.0; 7 * m], vec![0.0; m]);
    let ((), n) = test_kit::allocations_during(|| {
        for task in [&mut collision as &mut dyn Task<RobotSystem>, &mut own] {
            let r = task.n_rows();
            let rows = TaskRowsMut {
                h: &mut h[..r],
                dh_dx: &mut dh_dx[..7 * r],
                dh_dt: &mut dh_dt[..r],
            };
            task.evaluate(&system, &q, 0.0, rows).unwrap();
        }
    });
    assert_eq!(n, 0);

    let reach = reach(&system, [0.5, 0.1, 0.4]);
    let mut ctl = ControllerBuilder::new(system)
        .task("collision", collision)
        .task("self", own)
        .task("reach", reach)
        .build::<ActiveSetSolver, _>(alone("reach"), Default::default())
        .unwrap();
    let mut q = panda::READY;
    for k in 0..50 {
        let (info, n) = test_kit::allocations_during(|| ctl.step(&q, k as f64 * 1e-3).unwrap());
        assert!(info.is_solved(), "step {k}: {info:?}");
        assert!(k == 0 || n == 0, "step {k}: {n} allocations");
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += 1e-3 * ui;
        }
    }
}

/// A safety row that the step's bounds imply (`a . u >= b` for every `u` inside them) is handed
/// to the backend as `0 <= +inf`: at 40 random configurations of the Panda with the default
/// spheres' self-collision rows, collision rows against two balls and two planes, joint and
/// velocity limits and a soft flange task, every row left out holds over the whole box
/// (recomputed here from the task's own rows), and the solution is the one of the full QP
/// (every row put back) solved from scratch by both backends.
#[test]
fn rows_the_bounds_imply_are_left_out_without_changing_the_solution() {
    use cbf_core::InputLimits;
    use qp_backends::{QpRef, RowMajor};
    let system = RobotSystem::panda();
    let chain = system.chain().clone();
    let spheres = panda_spheres(&chain);
    let obstacles = obstacles();
    let collision = || {
        let pairs = Collision::all_pairs(spheres.len(), obstacles.len());
        let (spheres, obstacles) = (spheres.clone(), obstacles.clone());
        Collision::new(
            spheres,
            obstacles,
            pairs,
            1.0,
            0.01,
            linear(5.0),
            Criticality::Safety,
        )
        .unwrap()
    };
    let self_collision = || {
        let pairs = SelfCollision::default_pairs(&spheres);
        SelfCollision::new(
            spheres.clone(),
            pairs,
            1.0,
            0.01,
            linear(5.0),
            Criticality::Safety,
        )
        .unwrap()
    };
    let velocity = InputLimits::new([1.0, 1.0, 1.0, 1.0, 1.3, 1.3, 1.3]).unwrap();
    let mut ctl = ControllerBuilder::new(system.clone())
        .task("limits", joint_limits(&chain, 1.0, linear(5.0)).unwrap())
        .task("collision", collision())
        .task("self", self_collision())
        .task("reach", reach(&system, [0.3, 0.4, 0.3]))
        .input_limits(velocity)
        .slack_weight(10.0)
        .build::<ActiveSetSolver, _>(alone("reach"), Default::default())
        .unwrap();
    let (mut rng, mut probe) = (SplitMix64::new(5), system.clone());
    let (mut probe_c, mut probe_s) = (collision(), self_collision());
    probe_c.setup(&probe).unwrap();
    probe_s.setup(&probe).unwrap();
    let (mut left_out, mut kept, mut solved) = (0, 0, 0);
    for k in 0..40 {
        let q = random_q(&chain, &mut rng);
        let info = ctl.step(&q, 0.1 * k as f64).unwrap();
        // A configuration where the spheres already overlap may leave no feasible command.
        if !info.is_solved() {
            continue;
        }
        solved += 1;
        // The safety rows as the tasks give them: `a = dh/dq`, `b = -gamma(h)` (dh/dt = 0).
        let (h_c, a_c) = rows_at(&mut probe_c, &mut probe, &q);
        let (h_s, a_s) = rows_at(&mut probe_s, &mut probe, &q);
        let (h, a) = ([h_c, h_s].concat(), [a_c, a_s].concat());
        let qp = ctl.last_qp();
        let (n_z, n) = (qp.g.ncols(), q.len());
        let (lb, ub) = (qp.lb.unwrap(), qp.ub.unwrap());
        let (mut g_full, mut h_full) = (qp.g.as_slice().to_vec(), qp.h.to_vec());
        for (r, &h_r) in h.iter().enumerate() {
            let (row, b) = (&a[r * n..(r + 1) * n], -5.0 * h_r);
            if qp.h[r] == f64::INFINITY {
                left_out += 1;
                assert!(qp.g.row(r).iter().all(|&v| v == 0.0), "row {r}");
                let least: f64 = (row.iter().enumerate())
                    .map(|(i, &a)| if a > 0.0 { a * lb[i] } else { a * ub[i] })
                    .sum();
                assert!(least >= b, "row {r} can bind: {least} < {b}");
                for (i, &a) in row.iter().enumerate() {
                    g_full[r * n_z + i] = -a;
                }
                h_full[r] = -b;
            } else {
                kept += 1;
            }
        }
        let full = QpRef {
            g: RowMajor::new("G", &g_full, h_full.len(), n_z).unwrap(),
            h: &h_full,
            ..qp
        };
        let x = &ctl.last_solution().x;
        let gap = solved_from_scratch::<ActiveSetSolver>(&full, x);
        assert!(
            gap < 1e-8,
            "step {k}: active set on the full QP differs by {gap}"
        );
        let gap = solved_from_scratch::<ClarabelSolver>(&full, x);
        assert!(
            gap < 1e-5,
            "step {k}: Clarabel on the full QP differs by {gap}"
        );
    }
    eprintln!("{solved} steps solved; safety rows left out: {left_out}, kept: {kept}");
    assert!(solved >= 30, "{solved} of 40 steps solved");
    assert!(left_out > 10 * kept, "left out {left_out}, kept {kept}");
    assert!(kept > 0, "no row was kept");
}

/// The largest `|x_i - y_i|` between `x` and the solution `y` of `qp` solved optimally by a new
/// `Q` (default settings).
fn solved_from_scratch<Q: QpSolver>(qp: &qp_backends::QpRef<'_>, x: &[f64]) -> f64 {
    let mut out = qp_backends::QpSolution::new(qp.dims());
    let mut solver = Q::new(qp.dims(), Default::default()).unwrap();
    let status = solver.solve(qp, &mut out).unwrap().status;
    assert_eq!(status, qp_backends::QpStatus::Optimal);
    (x.iter().zip(&out.x))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// With input limits (`Task::limit_inputs`), a row that holds for every command within them is
/// written with `dh/dq = 0`: at 40 random configurations of the Panda (its 19 spheres against
/// two balls and two planes, and its 116 self-collision pairs) and of the exotic URDF arm, every
/// row written as 0 holds over the whole box `|u_k| <= max_k` (`sum_k |a_k| max_k <= gamma(h)`,
/// `a` the row of the same task without limits), every other row and every `h` is bit for bit
/// the task's without limits, and both kinds of row occur.
#[test]
fn rows_that_hold_within_the_input_limits_are_written_as_zero() {
    let cases: Vec<(RobotSystem, Vec<RobotSphere>, Vec<f64>)> = {
        let panda = RobotSystem::panda();
        let spheres = panda_spheres(panda.chain());
        let chain = exotic();
        let exotic_spheres = RobotSphere::table(&chain, &EXOTIC_SPHERES).unwrap();
        let n = chain.dof();
        vec![
            (
                panda.clone(),
                spheres.clone(),
                vec![1.0, 1.0, 1.0, 1.0, 1.3, 1.3, 1.3],
            ),
            // An unlimited wrist: rows of spheres it does not move are still written as 0.
            (
                panda,
                spheres,
                vec![1.0, 1.0, 1.0, 1.0, 1.3, 1.3, f64::INFINITY],
            ),
            (RobotSystem::new(chain), exotic_spheres, vec![0.5; n]),
        ]
    };
    for (system, spheres, max) in cases {
        let gamma = 5.0;
        let collision = || {
            let pairs = Collision::all_pairs(spheres.len(), obstacles().len());
            let task = Collision::new(
                spheres.clone(),
                obstacles(),
                pairs,
                2.0,
                0.01,
                linear(gamma),
                Criticality::Safety,
            );
            task.unwrap()
        };
        let self_collision = || {
            let pairs = SelfCollision::default_pairs(&spheres);
            let task = SelfCollision::new(
                spheres.clone(),
                pairs,
                2.0,
                0.01,
                linear(gamma),
                Criticality::Safety,
            );
            task.unwrap()
        };
        // Each task twice: without and with the limits.
        type Twice = (Box<dyn Task<RobotSystem>>, Box<dyn Task<RobotSystem>>);
        let tasks: [Twice; 2] = [
            (Box::new(collision()), Box::new(collision())),
            (Box::new(self_collision()), Box::new(self_collision())),
        ];
        for (mut plain, mut limited) in tasks {
            let mut probe = system.clone();
            plain.setup(&probe).unwrap();
            limited.setup(&probe).unwrap();
            limited.limit_inputs(&max);
            let (n, mut rng) = (max.len(), SplitMix64::new(21));
            let (mut zeroed, mut kept) = (0, 0);
            for _ in 0..40 {
                let q = random_q(system.chain(), &mut rng);
                let (h, a) = rows_at(&mut *plain, &mut probe, &q);
                let (h_l, a_l) = rows_at(&mut *limited, &mut probe, &q);
                assert_eq!(h, h_l);
                for r in 0..h.len() {
                    let (row, row_l) = (&a[r * n..(r + 1) * n], &a_l[r * n..(r + 1) * n]);
                    if row_l.iter().all(|&v| v == 0.0) && row.iter().any(|&v| v != 0.0) {
                        zeroed += 1;
                        // (A joint that moves neither sphere adds 0, even unlimited.)
                        let speed =
                            |(a, m): (&f64, &f64)| if *a == 0.0 { 0.0 } else { a.abs() * m };
                        let fastest: f64 = row.iter().zip(&max).map(speed).sum();
                        assert!(
                            fastest <= gamma * h[r],
                            "row {r}: {fastest} > {}",
                            gamma * h[r]
                        );
                    } else {
                        kept += 1;
                        assert_eq!(row, row_l, "row {r}");
                    }
                }
            }
            eprintln!(
                "{} rows: {zeroed} written as 0, {kept} kept",
                plain.n_rows()
            );
            assert!(zeroed > 0 && kept > 0, "{zeroed} written as 0, {kept} kept");
        }
    }
}

/// A soft collision task keeps every row whatever the input limits: its row
/// `a . u + delta >= rho b` can bind even where the safety row could not.
#[test]
fn soft_collision_tasks_keep_their_rows_within_the_input_limits() {
    let mut system = RobotSystem::panda();
    let spheres = panda_spheres(system.chain());
    let pairs = SelfCollision::default_pairs(&spheres);
    let soft = || {
        let task = SelfCollision::new(
            spheres.clone(),
            pairs.clone(),
            2.0,
            0.01,
            linear(5.0),
            Criticality::Soft,
        );
        task.unwrap()
    };
    let (mut plain, mut limited) = (soft(), soft());
    plain.setup(&system).unwrap();
    limited.setup(&system).unwrap();
    limited.limit_inputs(&[1.0; 7]);
    let mut rng = SplitMix64::new(22);
    for _ in 0..10 {
        let q = random_q(system.chain(), &mut rng);
        assert_eq!(
            rows_at(&mut plain, &mut system, &q),
            rows_at(&mut limited, &mut system, &q)
        );
    }
}
