//! The set-up shared by `benches/kinematics.rs` and `examples/profile_kinematics.rs`: the built-in
//! Panda with a camera on its flange (5 cm along x and z of `panda_link8`, axes unrotated) and a
//! world point 0.5 m in front of that camera at the ready pose.

use nalgebra::{IsometryMatrix3, Point3, Translation3};
use robot_kin::{panda, Camera, KinematicsCache, SerialChain};

/// The chain, its cache filled at [`panda::READY`], the camera and the observed point (base
/// frame, m).
pub struct PandaCamera {
    pub chain: SerialChain,
    pub cache: KinematicsCache,
    pub camera: Camera,
    pub point: Point3<f64>,
}

impl PandaCamera {
    pub fn new() -> Self {
        let chain = SerialChain::panda();
        let mut cache = KinematicsCache::new(&chain);
        let mount =
            IsometryMatrix3::from_parts(Translation3::new(0.05, 0.0, 0.05), Default::default());
        let camera = Camera::new(
            chain
                .frame(panda::FLANGE_LINK, mount)
                .expect("the flange is on the chain"),
        );
        chain.forward(&panda::READY, &mut cache).expect("a valid q");
        let camera_pose = cache.pose(camera.frame()).expect("its own frame");
        let point = camera_pose * Point3::new(0.05, -0.03, 0.5);
        Self {
            chain,
            cache,
            camera,
            point,
        }
    }
}
