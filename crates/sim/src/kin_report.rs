//! `cbf kin`: forward kinematics and geometric Jacobians of a URDF chain at given configurations,
//! as the JSON object of docs/cli.md#cbf-kin.
//!
//! `position` and `rotation` are the tip link frame in the base link frame (m, a rotation matrix
//! whose columns are the tip axes in base coordinates); `jacobian` has rows `(vx, vy, vz, wx, wy,
//! wz)` of the tip frame origin per unit joint velocity, in the base frame's axes.

use nalgebra::Matrix6xX;
use robot_kin::{KinError, KinematicsCache, SerialChain};
use serde::Serialize;

/// The tip frame at one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KinFrame {
    /// The configuration (rad / m).
    pub q: Vec<f64>,
    /// Tip origin in the base frame, m.
    pub position: [f64; 3],
    /// Tip rotation in the base frame, three rows of three.
    pub rotation: [[f64; 3]; 3],
    /// 6 x n geometric Jacobian, six rows of n.
    pub jacobian: Vec<Vec<f64>>,
}

/// The whole `cbf kin` answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KinReport {
    /// Variable joints of the chain, base to tip.
    pub joints: Vec<String>,
    /// One entry per configuration, in input order.
    pub frames: Vec<KinFrame>,
}

/// A configuration that cannot be evaluated: which one (0-based) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("configuration {index}: {source}")]
pub struct KinInputError {
    /// Index of the configuration in the input list.
    pub index: usize,
    /// The kinematics library's error (wrong length, NaN).
    #[source]
    pub source: KinError,
}

/// Evaluates `chain` at every configuration of `qs`.
///
/// # Errors
/// [`KinInputError`] for the first configuration of the wrong length or with a non-finite entry.
pub fn kin_report(chain: &SerialChain, qs: &[Vec<f64>]) -> Result<KinReport, KinInputError> {
    let mut cache = KinematicsCache::new(chain);
    let mut jac = Matrix6xX::zeros(chain.dof());
    let mut frames = Vec::with_capacity(qs.len());
    for (index, q) in qs.iter().enumerate() {
        let at = |source| KinInputError { index, source };
        chain.forward(q, &mut cache).map_err(at)?;
        cache.tip_jacobian(&mut jac).map_err(at)?;
        let pose = cache.tip_pose();
        let r = pose.rotation.matrix();
        let t = pose.translation.vector;
        frames.push(KinFrame {
            q: q.clone(),
            position: [t.x, t.y, t.z],
            rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
            jacobian: (0..6)
                .map(|i| jac.row(i).iter().copied().collect())
                .collect(),
        });
    }
    Ok(KinReport {
        joints: chain.joint_names().to_vec(),
        frames,
    })
}
