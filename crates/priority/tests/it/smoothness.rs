//! The profiles' promise at the breakpoints of an uninterrupted schedule: with `Smoothstep` and
//! `Quintic` the derivative of `K(t)` and `rho(t)` is continuous across every breakpoint (C^1);
//! with `Linear` it jumps there (only Lipschitz), which shows the check can fail.

use priority::{
    Event, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot, TaskSet,
    TransitionMethod,
};

fn schedule(profile: Profile) -> Schedule {
    Schedule::new(&ScheduleSpec {
        tasks: TaskSet::new(["a", "b", "c"]).unwrap(),
        initial: vec![vec!["a".into()], vec!["b".into()]],
        events: vec![
            Event::insert(1.0, 1.0, profile, "c", Slot::Join(0)),
            Event::swap(3.0, 1.0, profile, "a", "b"),
            Event::remove(5.0, 0.5, profile, "a"),
        ],
        kappa: 3.0,
        method: TransitionMethod::Rotate,
        insertion_form: InsertionForm::Inert,
    })
    .unwrap()
}

/// Largest jump of the one-sided difference quotients (step `h`) of `K` and `rho` across any
/// breakpoint.
fn derivative_jump(s: &Schedule, h: f64) -> f64 {
    let n = s.n_tasks();
    let eval = |t: f64| {
        let mut k = vec![0.0; s.n_rows() * n];
        let mut rho = vec![0.0; n];
        s.k_at(t, &mut k);
        s.rho_at(t, &mut rho);
        k.extend(rho);
        k
    };
    let mut worst: f64 = 0.0;
    for &b in s.breakpoints() {
        let (left, mid, right) = (eval(b - h), eval(b), eval(b + h));
        for ((l, m), r) in left.iter().zip(&mid).zip(&right) {
            worst = worst.max(((r - m) / h - (m - l) / h).abs());
        }
    }
    worst
}

#[test]
fn smooth_profiles_are_c1_and_linear_is_not() {
    let h = 1e-6;
    // A C^1 map with bounded second derivative (here <= 4 * 6 / (tau/2)^2 = 96 for smoothstep,
    // and about 1.5 times that for the quintic) changes its difference quotient by O(h * 100).
    for profile in [Profile::Smoothstep, Profile::Quintic] {
        let jump = derivative_jump(&schedule(profile), h);
        assert!(jump < 1e-3, "{profile:?}: derivative jumps by {jump}");
    }
    // Linear: the swap's first stage starts with slope 2 * 2 / (tau / 2) = 8 on some entry.
    let jump = derivative_jump(&schedule(Profile::Linear), h);
    assert!(jump > 1.0, "linear profile: derivative jump only {jump}");
}
