//! Per-control-step kinematics of the built-in Panda: FK of the flange plus its 6 x 7 Jacobian
//! (target median <= 0.3 us), the same plus the image Jacobian of one point (<= 0.5 us), and FK
//! plus the 6 x 7 Jacobians of 20 link-attached points, the centres of
//! `panda::COLLISION_SPHERES` and a tool centre point (<= 1.5 us).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
mod panda_camera;

use nalgebra::{IsometryMatrix3, Matrix2xX, Matrix6xX, Rotation3, Translation3};
use panda_camera::PandaCamera;
use robot_kin::{panda, Frame, SerialChain};

/// Twenty frames on the Panda: the 19 sphere centres of `panda::COLLISION_SPHERES` (links 0 to
/// 8) and a tool centre point 0.1034 m beyond the flange.
fn link_points(chain: &SerialChain) -> Vec<Frame> {
    let at = |xyz: [f64; 3]| {
        IsometryMatrix3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            Rotation3::identity(),
        )
    };
    let mut frames: Vec<Frame> = panda::COLLISION_SPHERES
        .iter()
        .map(|&(link, xyz, _)| chain.frame(link, at(xyz)).expect("on the chain"))
        .collect();
    frames.push(
        chain
            .frame(panda::FLANGE_LINK, at([0.0, 0.0, 0.1034]))
            .expect("on the chain"),
    );
    assert_eq!(frames.len(), 20);
    frames
}

fn kinematics(c: &mut Criterion) {
    let PandaCamera {
        chain,
        mut cache,
        camera,
        point,
    } = PandaCamera::new();
    let mut jacobian = Matrix6xX::zeros(chain.dof());
    let mut image = Matrix2xX::zeros(chain.dof());
    let tip = chain.tip_frame();
    let q = panda::READY;

    // The parts, for profiling: the forward pass alone, the Jacobian query alone.
    c.bench_function("panda_forward", |b| {
        b.iter(|| chain.forward(black_box(&q), &mut cache).expect("valid q"))
    });
    c.bench_function("panda_tip_jacobian_query", |b| {
        b.iter(|| {
            cache
                .jacobian(black_box(&tip), &mut jacobian)
                .expect("6 x 7")
        })
    });

    c.bench_function("panda_fk_tip_and_jacobian", |b| {
        b.iter(|| {
            chain.forward(black_box(&q), &mut cache).expect("valid q");
            let pose = cache.pose(&tip).expect("own frame");
            cache.jacobian(&tip, &mut jacobian).expect("6 x 7");
            black_box((&pose, &jacobian));
        })
    });

    c.bench_function("panda_fk_tip_jacobian_and_image_jacobian", |b| {
        b.iter(|| {
            chain.forward(black_box(&q), &mut cache).expect("valid q");
            let pose = cache.pose(&tip).expect("own frame");
            cache.jacobian(&tip, &mut jacobian).expect("6 x 7");
            let projection = camera
                .image_jacobian(&cache, black_box(&point), &mut image)
                .expect("in front");
            black_box((&pose, &jacobian, &projection, &image));
        })
    });

    // All joint frames, then the 6 x n Jacobian of each of 20 points fixed in links 0 to 8.
    let points = link_points(&chain);
    let mut jacobians = vec![Matrix6xX::zeros(chain.dof()); points.len()];
    c.bench_function("panda_fk_and_20_point_jacobians", |b| {
        b.iter(|| {
            chain.forward(black_box(&q), &mut cache).expect("valid q");
            for (point, jacobian) in points.iter().zip(&mut jacobians) {
                cache.jacobian(point, jacobian).expect("6 x 7");
            }
            black_box(&jacobians);
        })
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
