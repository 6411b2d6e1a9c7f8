//! The camera model: projection by hand, the interaction matrix against a numerically moved
//! camera, the image Jacobian against finite differences and against L_s blockdiag(R, R) J_c,
//! and points at or behind the camera plane as errors.

use crate::common;

use nalgebra::{
    Dyn, IsometryMatrix3, Matrix2xX, Matrix6, Matrix6xX, Point3, Rotation3, Translation3, Vector2,
    Vector3, Vector6, U2,
};
use robot_kin::{
    interaction_matrix, Camera, Intrinsics, KinError, KinematicsCache, ModelError, SerialChain,
};
use test_kit::SplitMix64;

fn mount() -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::new(0.05, 0.0, 0.04),
        Rotation3::from_euler_angles(0.0, 0.0, -0.3),
    )
}

/// A camera on a chain with no joints, at the base: (X, Y, Z) = P.
#[test]
fn projection_by_hand() {
    let chain = common::panda_urdf("panda_link0", "panda_link0");
    let cache = KinematicsCache::new(&chain);
    let camera = Camera::new(chain.tip_frame())
        .with_intrinsics(Intrinsics::new(600.0, 500.0, 320.0, 240.0).unwrap());
    let projection = camera
        .project(&cache, &Point3::new(0.1, -0.2, 2.0))
        .unwrap();
    // s = (0.1 / 2, -0.2 / 2); pixel = (600 * 0.05 + 320, 500 * -0.1 + 240).
    assert!((projection.normalized - Vector2::new(0.05, -0.1)).amax() < 1e-15);
    assert!((projection.pixel.unwrap() - Vector2::new(350.0, 190.0)).amax() < 1e-12);
    assert_eq!(projection.depth(), 2.0);
    // A camera turned by pi about x looks down -z: the same point is now behind it.
    let flipped = Camera::new(
        chain
            .frame(
                "panda_link0",
                IsometryMatrix3::rotation(Vector3::x() * std::f64::consts::PI),
            )
            .unwrap(),
    );
    assert!(matches!(
        flipped.project(&cache, &Point3::new(0.1, -0.2, 2.0)),
        Err(KinError::PointNotInFront { .. })
    ));
}

#[test]
fn points_at_or_behind_the_camera_plane_are_errors() {
    let chain = SerialChain::panda();
    let mut cache = KinematicsCache::new(&chain);
    chain.forward(&robot_kin::panda::READY, &mut cache).unwrap();
    let camera = Camera::new(chain.frame("panda_link8", mount()).unwrap());
    let pose = cache.pose(camera.frame()).unwrap();
    let mut out = Matrix2xX::zeros(7);
    for z in [0.0, -1e-12, -0.5, 1e-10] {
        let p = pose * Point3::new(0.1, 0.1, z);
        let expected = |r: Result<_, KinError>| matches!(r, Err(KinError::PointNotInFront { depth }) if (depth - z).abs() < 1e-9);
        assert!(expected(camera.project(&cache, &p)), "z = {z}");
        assert!(
            expected(camera.image_jacobian(&cache, &p, &mut out)),
            "z = {z}"
        );
    }
    assert!(matches!(
        camera.project(&cache, &Point3::new(f64::NAN, 0.0, 1.0)),
        Err(KinError::NonFiniteInput {
            what: "world point",
            index: 0
        })
    ));
    assert!(matches!(
        interaction_matrix(&Vector2::new(0.1, 0.2), 0.0),
        Err(KinError::PointNotInFront { .. })
    ));
    assert!(matches!(
        interaction_matrix(&Vector2::new(0.1, 0.2), f64::NAN),
        Err(KinError::PointNotInFront { .. })
    ));
    assert!(matches!(
        camera.image_jacobian(
            &cache,
            &(pose * Point3::new(0.0, 0.0, 1.0)),
            &mut Matrix2xX::zeros(6)
        ),
        Err(KinError::Dimension {
            expected: 7,
            got: 6,
            ..
        })
    ));
    assert!(matches!(
        camera.image_jacobian_rows(&cache, &(pose * Point3::new(0.0, 0.0, 1.0)), &mut [0.0; 13]),
        Err(KinError::Dimension {
            expected: 14,
            got: 13,
            ..
        })
    ));
}

#[test]
fn invalid_intrinsics_are_errors() {
    for (fx, fy, cx, cy, field) in [
        (0.0, 1.0, 0.0, 0.0, "fx"),
        (1.0, -2.0, 0.0, 0.0, "fy"),
        (1.0, 1.0, f64::NAN, 0.0, "cx"),
        (1.0, 1.0, 0.0, f64::INFINITY, "cy"),
    ] {
        assert!(
            matches!(Intrinsics::new(fx, fy, cx, cy), Err(ModelError::InvalidIntrinsics { field: f, .. }) if f == field)
        );
    }
}

/// L_s against the numerical derivative of s for a camera moved with the twist (v, w) in its own
/// axes: p_c(t) = p_c + t R v, R(t) = R exp(t [w]x). Step 1e-6, tolerance 1e-8.
#[test]
fn interaction_matrix_matches_a_numerically_moved_camera() {
    let mut rng = SplitMix64::new(77);
    let h = 1e-6;
    for _ in 0..200 {
        let camera = IsometryMatrix3::from_parts(
            Translation3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            ),
            Rotation3::from_scaled_axis(Vector3::new(
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            )),
        );
        let in_camera = Point3::new(
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(0.2, 3.0),
        );
        let world = camera * in_camera;
        let twist = Vector6::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let (v, w) = (
            twist.fixed_rows::<3>(0).into_owned(),
            twist.fixed_rows::<3>(3).into_owned(),
        );
        let s_at = |t: f64| {
            let moved = IsometryMatrix3::from_parts(
                Translation3::from(camera.translation.vector + t * (camera.rotation * v)),
                camera.rotation * Rotation3::from_scaled_axis(t * w),
            );
            let x = moved.inverse_transform_point(&world);
            Vector2::new(x.x / x.z, x.y / x.z)
        };
        let numeric = (s_at(h) - s_at(-h)) / (2.0 * h);
        let s = Vector2::new(in_camera.x / in_camera.z, in_camera.y / in_camera.z);
        let analytic = interaction_matrix(&s, in_camera.z).unwrap() * twist;
        assert!(
            (analytic - numeric).amax() < 1e-8,
            "{analytic} vs {numeric}"
        );
    }
}

fn random_point_in_view(
    cache: &KinematicsCache,
    camera: &Camera,
    rng: &mut SplitMix64,
) -> Point3<f64> {
    let pose = cache.pose(camera.frame()).unwrap();
    pose * Point3::new(
        rng.uniform(-0.3, 0.3),
        rng.uniform(-0.3, 0.3),
        rng.uniform(0.2, 1.5),
    )
}

/// The image Jacobian equals both central differences of the projection (step 1e-6, tolerance
/// 1e-7: s is O(1) with 1/Z up to 5) and the product L_s blockdiag(R_cw, R_cw) J_c of
/// docs/method.md#visual-servoing-of-a-point-feature (tolerance 1e-12), on the Panda and on the exotic arm.
#[test]
fn image_jacobian_matches_finite_differences_and_the_factored_form() {
    for (chain, link, seed) in [
        (SerialChain::panda(), "panda_link8", 5_u64),
        (common::exotic(), "l5", 6),
    ] {
        let camera = Camera::new(chain.frame(link, mount()).unwrap());
        let mut cache = KinematicsCache::new(&chain);
        let n = chain.dof();
        let mut image = Matrix2xX::zeros(n);
        let mut j_c = Matrix6xX::zeros(n);
        let mut rng = SplitMix64::new(seed);
        for _ in 0..40 {
            let q = common::random_q(&chain, &mut rng);
            chain.forward(&q, &mut cache).unwrap();
            let p = random_point_in_view(&cache, &camera, &mut rng);
            let projection = camera.image_jacobian(&cache, &p, &mut image).unwrap();
            // The row-major form: the same projection and entries, bit for bit.
            let mut rows = vec![f64::NAN; 2 * n];
            let same = camera.image_jacobian_rows(&cache, &p, &mut rows).unwrap();
            assert_eq!(same.normalized, projection.normalized);
            for (i, row) in rows.chunks_exact(n).enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    assert_eq!(v, image[(i, j)], "image row {i}, column {j}");
                }
            }

            let s_at = |x: &[f64], out: &mut [f64]| {
                let mut c = KinematicsCache::new(&chain);
                chain.forward(x, &mut c).unwrap();
                let s = camera.project(&c, &p).unwrap().normalized;
                out.copy_from_slice(s.as_slice());
            };
            let numeric = test_kit::central_jacobian(s_at, &q, 2, 1e-6);
            for j in 0..n {
                for i in 0..2 {
                    assert!(
                        (image[(i, j)] - numeric[i * n + j]).abs() < 1e-7,
                        "ds[{i}]/dq[{j}]"
                    );
                }
            }

            cache.jacobian(camera.frame(), &mut j_c).unwrap();
            let r_cw = cache.pose(camera.frame()).unwrap().rotation.inverse();
            let mut block = Matrix6::zeros();
            block.fixed_view_mut::<3, 3>(0, 0).copy_from(r_cw.matrix());
            block.fixed_view_mut::<3, 3>(3, 3).copy_from(r_cw.matrix());
            let l_s = interaction_matrix(&projection.normalized, projection.depth()).unwrap();
            let factored: nalgebra::OMatrix<f64, U2, Dyn> = l_s * block * &j_c;
            assert!((&factored - &image).amax() < 1e-12);
        }
    }
}
