//! Runs the per-step kinematics of the bench (`benches/kinematics.rs`: the Panda's forward pass,
//! the flange pose and 6 x 7 Jacobian, the image Jacobian of one point) many times, on
//! configurations that change a little each time, as in a control loop. Meant for instruction
//! counting, which stays repeatable on a loaded machine:
//!
//! ```text
//! cargo build --release -p robot-kin --example profile_kinematics
//! valgrind --tool=callgrind target/release/examples/profile_kinematics 1000
//! valgrind --tool=callgrind target/release/examples/profile_kinematics 11000
//! ```
//!
//! The argument is the number of steps (default 10000); `rows` before it uses the row-major
//! queries a controller uses instead ([`robot_kin::KinematicsCache::position_jacobian`] and
//! [`robot_kin::Camera::image_jacobian_rows`]). The difference of two runs' totals over the difference of
//! their step counts is the instruction count of one step without the set-up.

// A command-line tool: it reports on stdout and stderr.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::hint::black_box;

#[path = "../benches/panda_camera/mod.rs"]
mod panda_camera;

use nalgebra::{Matrix2xX, Matrix6xX};
use panda_camera::PandaCamera;
use robot_kin::panda;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let row_major = args.first().is_some_and(|a| a == "rows");
    if row_major {
        args.remove(0);
    }
    let count: usize = match args.first().map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(k)) => k,
        Some(Err(e)) => {
            eprintln!("profile_kinematics: the step count must be a whole number ({e})");
            std::process::exit(2);
        }
    };
    let PandaCamera {
        chain,
        mut cache,
        camera,
        point,
    } = PandaCamera::new();
    let mut jacobian = Matrix6xX::zeros(chain.dof());
    let mut image = Matrix2xX::zeros(chain.dof());
    let (mut position_rows, mut image_rows) =
        (vec![0.0; 3 * chain.dof()], vec![0.0; 2 * chain.dof()]);
    let tip = chain.tip_frame();
    let mut q = panda::READY;
    let mut checksum = 0.0;
    for k in 0..count {
        // 1 mrad per step on every joint (as at 1 kHz and 1 rad/s), back and forth over 0.1 rad.
        let offset = 1e-3 * (k % 100) as f64;
        for (qj, ready) in q.iter_mut().zip(panda::READY) {
            *qj = ready + offset;
        }
        chain.forward(black_box(&q), &mut cache).expect("a valid q");
        checksum += if row_major {
            let position = cache
                .position_jacobian(&tip, &mut position_rows)
                .expect("3 x 7");
            let projection = camera
                .image_jacobian_rows(&cache, black_box(&point), &mut image_rows)
                .expect("in front of the camera");
            position.x + position_rows[0] + image_rows[0] + projection.depth()
        } else {
            let pose = cache.pose(&tip).expect("its own frame");
            cache.jacobian(&tip, &mut jacobian).expect("6 x 7");
            let projection = camera
                .image_jacobian(&cache, black_box(&point), &mut image)
                .expect("in front of the camera");
            pose.translation.x + jacobian[(0, 0)] + image[(0, 0)] + projection.depth()
        };
    }
    println!("{count} steps, checksum {checksum:.6}");
}
