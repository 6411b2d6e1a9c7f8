#![doc = include_str!("../README.md")]

mod cache;
mod camera;
mod chain;
mod error;
mod frame;
mod geometry;
pub mod panda;
mod spec;
mod tree;
mod trig;
mod urdf;

pub use cache::KinematicsCache;
pub use camera::{interaction_matrix, Camera, Intrinsics, Projection, MIN_DEPTH};
pub use chain::{SerialChain, MAX_COORDINATE};
pub use error::{ChainEnd, JointField, KinError, LinkRef, ModelError};
pub use frame::Frame;
pub use spec::JointKind;
pub use urdf::AXIS_NORM_TOLERANCE;
