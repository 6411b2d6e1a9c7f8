//! The default collision spheres of the built-in Panda: on the chain, derived from
//! franka_description's self-collision capsules as documented, and not overlapping at the ready
//! pose between links at least two joints apart.

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};
use robot_kin::{panda, KinematicsCache, SerialChain};

/// The frame of a sphere's centre on `chain`.
fn centre_frame(chain: &SerialChain, link: &str, xyz: [f64; 3]) -> robot_kin::Frame {
    let offset = IsometryMatrix3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::identity(),
    );
    chain.frame(link, offset).expect("sphere link on the chain")
}

#[test]
fn every_sphere_is_on_a_link_of_the_built_in_chain_and_valid() {
    let chain = SerialChain::panda();
    let links: Vec<&str> = chain.link_names().collect();
    for (link, xyz, radius) in panda::COLLISION_SPHERES {
        assert!(
            links.contains(link),
            "{link} is not on the chain ({links:?})"
        );
        assert!(
            xyz.iter().all(|v| v.is_finite() && v.abs() < 0.5),
            "{xyz:?}"
        );
        assert!(*radius > 0.0 && *radius < 0.1, "{link}: radius {radius}");
    }
    // Every link of the chain carries at least one sphere, in chain order.
    let mut on: Vec<&str> = panda::COLLISION_SPHERES.iter().map(|s| s.0).collect();
    on.dedup();
    assert_eq!(on, links);
}

/// The published capsules (franka_description, franka_arm.xacro, safety_distance 0): link,
/// centre, axis (0 x, 2 z), cylinder length L, radius r, the turn of the link's `_sc` frame
/// about z, and the number of pieces k.
/// `(link, centre, axis, L, r, turn, k)`.
type Capsule = (&'static str, [f64; 3], usize, f64, f64, f64, usize);

const CAPSULES: [Capsule; 10] = [
    ("panda_link0", [-0.075, 0.0, 0.06], 0, 0.03, 0.06, 0.0, 1),
    ("panda_link1", [0.0, 0.0, -0.1915], 2, 0.283, 0.06, 0.0, 2),
    ("panda_link2", [0.0, 0.0, 0.0], 2, 0.12, 0.06, 0.0, 2),
    ("panda_link3", [0.0, 0.0, -0.145], 2, 0.15, 0.06, 0.0, 2),
    ("panda_link4", [0.0, 0.0, 0.0], 2, 0.12, 0.06, 0.0, 2),
    ("panda_link5", [0.0, 0.0, -0.26], 2, 0.10, 0.06, 0.0, 2),
    ("panda_link5", [0.0, 0.08, -0.13], 2, 0.14, 0.025, 0.0, 2),
    ("panda_link6", [0.0, 0.0, -0.03], 2, 0.08, 0.05, 0.0, 2),
    (
        "panda_link7",
        [0.0, 0.0, 0.01],
        2,
        0.14,
        0.04,
        std::f64::consts::FRAC_PI_4,
        2,
    ),
    (
        "panda_link7",
        [0.06, 0.0, 0.082],
        0,
        0.01,
        0.03,
        std::f64::consts::FRAC_PI_4,
        1,
    ),
];

/// The table of `COLLISION_SPHERES` recomputed from the capsules by the documented rule: `k`
/// pieces, sphere at each piece's midpoint, radius `sqrt(r^2 + (L / 2k)^2)` rounded up to 0.1 mm
/// (tolerance 1e-12 m on centres, radius within [exact, exact + 1e-4]).
#[test]
fn spheres_follow_from_the_published_capsules() {
    let mut expected = Vec::new();
    for (link, c, axis, length, r, turn, k) in CAPSULES {
        let half_piece = length / (2.0 * k as f64);
        for i in 0..k {
            let mut p = Vector3::from(c);
            p[axis] += -length / 2.0 + half_piece * (2 * i + 1) as f64;
            let p = Rotation3::from_axis_angle(&Vector3::z_axis(), turn) * p;
            expected.push((link, p, (r * r + half_piece * half_piece).sqrt()));
        }
    }
    let published = &panda::COLLISION_SPHERES[..panda::COLLISION_SPHERES.len() - 1];
    assert_eq!(published.len(), expected.len());
    for ((link, xyz, radius), (e_link, e_p, e_r)) in published.iter().zip(&expected) {
        assert_eq!(link, e_link);
        assert!(
            (Vector3::from(*xyz) - e_p).amax() < 1e-12,
            "{link}: {xyz:?} vs {e_p}"
        );
        assert!(
            *radius >= *e_r && *radius <= e_r + 1e-4,
            "{link}: {radius} vs {e_r}"
        );
    }
    // The last one is the flange stand-in.
    let (link, xyz, radius) = panda::COLLISION_SPHERES[panda::COLLISION_SPHERES.len() - 1];
    assert_eq!((link, xyz, radius), (panda::FLANGE_LINK, [0.0; 3], 0.04));
}

/// At the ready pose (and at q = 0) no two spheres of links at least two joints apart overlap:
/// the smallest gap `|c_i - c_j| - r_i - r_j` over those pairs is positive.
#[test]
fn spheres_of_distant_links_do_not_overlap_at_the_ready_pose() {
    let chain = SerialChain::panda();
    let mut cache = KinematicsCache::new(&chain);
    let spheres: Vec<_> = panda::COLLISION_SPHERES
        .iter()
        .map(|&(link, xyz, r)| (link, centre_frame(&chain, link, xyz), r))
        .collect();
    for q in [panda::READY, [0.0; 7]] {
        chain.forward(&q, &mut cache).unwrap();
        let mut smallest = (f64::INFINITY, "", "");
        let mut pairs = 0;
        for (i, (link_a, a, ra)) in spheres.iter().enumerate() {
            for (link_b, b, rb) in &spheres[i + 1..] {
                if a.moved_by().abs_diff(b.moved_by()) < 2 {
                    continue;
                }
                pairs += 1;
                let ca = cache.pose(a).unwrap().translation.vector;
                let cb = cache.pose(b).unwrap().translation.vector;
                let gap = (ca - cb).norm() - ra - rb;
                if gap < smallest.0 {
                    smallest = (gap, link_a, link_b);
                }
            }
        }
        assert!(pairs > 0);
        eprintln!("q {q:?}: {pairs} pairs, smallest gap {smallest:?}");
        assert!(smallest.0 > 0.0, "q {q:?}: {smallest:?}");
    }
}
