//! `K(t)` and `rho(t)` allocate nothing (the controller calls them at every step of a transition).

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

use priority::{
    Event, FixedPriority, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot,
    TaskSet, TransitionMethod,
};

#[test]
fn evaluation_does_not_allocate() {
    assert!(test_kit::allocator_is_counting());
    for method in [
        TransitionMethod::Rotate,
        TransitionMethod::Linear,
        TransitionMethod::Jump,
    ] {
        let spec = ScheduleSpec {
            tasks: TaskSet::new(["a", "b", "c", "d", "e"]).unwrap(),
            initial: vec![
                vec!["a".into()],
                vec!["b".into(), "c".into()],
                vec!["d".into()],
            ],
            events: vec![
                Event::insert(1.0, 1.0, Profile::Quintic, "e", Slot::Join(1)),
                Event::swap(1.5, 1.0, Profile::Smoothstep, "a", "d"),
                Event::remove(3.0, 0.5, Profile::Linear, "b"),
            ],
            kappa: 5.0,
            method,
            insertion_form: InsertionForm::Inert,
        };
        let schedule = Schedule::new(&spec).unwrap();
        let fixed =
            FixedPriority::from_matrix(vec![1.0, -0.5], 1, 2, InsertionForm::Paper).unwrap();
        let mut k = vec![0.0; schedule.n_rows() * 5];
        let mut rho = vec![0.0; 5];
        let mut k2 = vec![0.0; 2];
        let mut rho2 = vec![0.0; 2];
        let ((), n) = test_kit::allocations_during(|| {
            for i in 0..5000 {
                let t = f64::from(i) * 1e-3 - 0.5;
                schedule.k_at(t, &mut k);
                schedule.rho_at(t, &mut rho);
                fixed.k_at(t, &mut k2);
                fixed.rho_at(t, &mut rho2);
            }
            schedule.k_at(f64::NAN, &mut k);
        });
        assert_eq!(n, 0, "{method:?}");
        assert!(k.iter().chain(&rho).all(|v| v.is_finite()));
    }
}
