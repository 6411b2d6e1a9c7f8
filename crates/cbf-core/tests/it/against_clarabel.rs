//! The QP the controller builds, handed to the other backend (Clarabel), gives the same command.

use crate::common;

use cbf_core::{
    AffineOutput, BoxSet, CbfTask, ClassK, ControllerBuilder, FixedTarget, JointLimits, Tracking,
    VelocityResolved,
};
use common::ConstPriority;
use qp_backends::{ActiveSetSolver, ClarabelSolver, QpSolution, QpSolver, QpStatus};
use test_kit::SplitMix64;

#[test]
fn clarabel_solves_the_controllers_qp_to_the_same_u() {
    let mut rng = SplitMix64::new(42);
    let n = 7;
    let gamma = ClassK::linear(1.0).unwrap();
    let mut c =
        |rows: usize| -> Vec<f64> { (0..rows * n).map(|_| rng.uniform(-1.0, 1.0)).collect() };
    let (c3, c2, c_box) = (c(3), c(2), c(2));
    let position = CbfTask::soft(
        AffineOutput::new(c3, [0.0; 3]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.4, -0.2, 0.3]).unwrap()).unwrap(),
        gamma.clone(),
    );
    let image = CbfTask::soft(
        AffineOutput::new(c2, [0.0; 2]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.1, 0.2]).unwrap()).unwrap(),
        gamma.clone(),
    );
    let fov = CbfTask::safety(
        AffineOutput::new(c_box, [0.0; 2]).unwrap(),
        BoxSet::new([-0.5, -0.5], [0.5, 0.5], 1.0).unwrap(),
        gamma.clone(),
    );
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(n))
        .task(
            "limits",
            JointLimits::new([-0.3; 7], [0.3; 7], 1.0, ClassK::linear(5.0).unwrap()).unwrap(),
        )
        .task("fov", fov)
        .task("position", position)
        .task("image", image)
        .slack_weight(3.0)
        .build::<ActiveSetSolver, _>(
            ConstPriority::chain(&[1, 0], 2, 10.0).named(&["position", "image"]),
            Default::default(),
        )
        .unwrap();
    let mut clarabel = None;
    let mut out = None;
    for trial in 0..20 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.25, 0.25)).collect();
        let info = ctl.step(&x, 0.0).unwrap();
        assert!(info.is_solved(), "trial {trial}: {info:?}");
        let qp = ctl.last_qp();
        let dims = ctl.last_solution();
        let solver: &mut ClarabelSolver = clarabel.get_or_insert_with(|| {
            ClarabelSolver::new(
                qp_backends::QpDims {
                    n: qp.p.nrows(),
                    m_ineq: qp.g.nrows(),
                    m_eq: 0,
                },
                Default::default(),
            )
            .unwrap()
        });
        let sol: &mut QpSolution = out.get_or_insert_with(|| QpSolution::new(solver.dims()));
        let status = solver.solve(&qp, sol).unwrap().status;
        assert_eq!(status, QpStatus::Optimal);
        assert_eq!(dims.x.len(), sol.x.len());
        // Interior-point accuracy: 1e-6 on u (rad/s).
        for (a, b) in ctl.u().iter().zip(&sol.x) {
            assert!(
                (a - b).abs() < 1e-6,
                "trial {trial}: active-set {a} vs clarabel {b}"
            );
        }
    }
}
