//! [`Frame`]: a frame rigidly attached to one link of a chain.

use nalgebra::IsometryMatrix3;

/// A frame rigidly attached to a link of one [`SerialChain`](crate::SerialChain) (a link frame,
/// a tool centre point, a camera mount), made by [`SerialChain::frame`](crate::SerialChain::frame),
/// [`SerialChain::link_frame`](crate::SerialChain::link_frame) or
/// [`SerialChain::tip_frame`](crate::SerialChain::tip_frame).
///
/// It is cheap to copy and is queried on a [`KinematicsCache`](crate::KinematicsCache) of the
/// same chain: its pose, and the geometric Jacobian of its origin. Two frames are equal when
/// they ride on the same joint of the same chain with the same offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    chain: u64,
    /// The internal joint frame it rides on (`None`: the base).
    joint: Option<usize>,
    /// Its constant pose in that internal frame.
    offset: IsometryMatrix3<f64>,
}

impl Frame {
    pub(crate) fn new(chain: u64, joint: Option<usize>, offset: IsometryMatrix3<f64>) -> Self {
        Self {
            chain,
            joint,
            offset,
        }
    }

    /// The same frame moved by the constant `offset` (expressed in this frame), e.g. a tool
    /// centre point on a flange frame.
    pub fn offset_by(&self, offset: IsometryMatrix3<f64>) -> Self {
        Self {
            offset: self.offset * offset,
            ..*self
        }
    }

    /// How many joints move this frame: the columns `0..moved_by()` of its Jacobian can be
    /// non-zero, the others are zero.
    pub fn moved_by(&self) -> usize {
        self.joint.map_or(0, |j| j + 1)
    }

    pub(crate) fn chain(&self) -> u64 {
        self.chain
    }

    pub(crate) fn joint(&self) -> Option<usize> {
        self.joint
    }

    pub(crate) fn offset(&self) -> &IsometryMatrix3<f64> {
        &self.offset
    }
}
