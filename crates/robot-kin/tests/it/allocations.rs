//! After setup, a control step's kinematics allocates nothing: forward pass, poses, Jacobians,
//! projection, image Jacobian (column and row-major forms), and their error paths.

use nalgebra::{IsometryMatrix3, Matrix2xX, Matrix6xX, Point3};
use robot_kin::{panda, Camera, KinematicsCache, SerialChain};

#[test]
fn evaluation_allocates_nothing_after_setup() {
    assert!(test_kit::allocator_is_counting());
    let chain = SerialChain::panda();
    let mut cache = KinematicsCache::new(&chain);
    let mut jacobian = Matrix6xX::zeros(7);
    let mut image = Matrix2xX::zeros(7);
    let mut rows = [0.0; 21];
    let tip = chain.tip_frame();
    let middle = chain
        .frame("panda_link4", IsometryMatrix3::translation(0.0, 0.1, 0.0))
        .unwrap();
    let camera = Camera::new(
        chain
            .frame("panda_link8", IsometryMatrix3::translation(0.05, 0.0, 0.0))
            .unwrap(),
    );
    let mut q = panda::READY;
    let (_, allocations) = test_kit::allocations_during(|| {
        for step in 0..100 {
            q[0] = 0.01 * step as f64;
            chain.forward(&q, &mut cache).unwrap();
            let _ = cache.tip_pose();
            let _ = cache.pose(&middle).unwrap();
            cache.jacobian(&tip, &mut jacobian).unwrap();
            cache.jacobian(&middle, &mut jacobian).unwrap();
            let point = cache.pose(camera.frame()).unwrap() * Point3::new(0.0, 0.0, 0.5);
            camera.project(&cache, &point).unwrap();
            camera.image_jacobian(&cache, &point, &mut image).unwrap();
            cache.position_jacobian(&tip, &mut rows).unwrap();
            camera
                .image_jacobian_rows(&cache, &point, &mut rows[..14])
                .unwrap();
            // Errors carry no heap data either.
            assert!(chain.forward(&q[..6], &mut cache).is_err());
            assert!(camera
                .project(
                    &cache,
                    &cache
                        .pose(camera.frame())
                        .unwrap()
                        .translation
                        .vector
                        .into()
                )
                .is_err());
        }
    });
    assert_eq!(allocations, 0);
}
