//! Per-control-step kinematics of the built-in Panda: FK of the flange plus its 6 x 7 Jacobian
//! (target median <= 0.3 us), and the same plus the image Jacobian of one point (<= 0.5 us).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
mod panda_camera;

use nalgebra::{Matrix2xX, Matrix6xX};
use panda_camera::PandaCamera;
use robot_kin::panda;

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
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
