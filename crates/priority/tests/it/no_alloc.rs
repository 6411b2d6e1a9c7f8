//! `K(t)` and `rho(t)` allocate nothing (the controller calls them at every step of a transition).

use priority::{
    Event, FixedPriority, InsertionForm, LiveSchedule, Prioritization, Profile, Schedule,
    ScheduleSpec, Slot, TaskSet, TransitionMethod,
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
        let fixed = FixedPriority::from_matrix(
            TaskSet::new(["a", "b"]).unwrap(),
            vec![1.0, -0.5],
            1,
            InsertionForm::Paper,
        )
        .unwrap();
        // The same events pushed into a live schedule as the reads reach them.
        let mut live = LiveSchedule::new(
            spec.tasks.clone(),
            &spec.initial,
            5.0,
            method,
            spec.insertion_form,
        )
        .unwrap();
        let mut k = vec![0.0; schedule.n_rows() * 5];
        let mut rho = vec![0.0; 5];
        let mut k2 = vec![0.0; 2];
        let mut rho2 = vec![0.0; 2];
        let mut k3 = vec![0.0; schedule.n_rows() * 5];
        let mut rho3 = vec![0.0; 5];
        let mut reads = 0;
        let mut pending = spec.events.iter().peekable();
        for i in 0..5000 {
            let t = f64::from(i) * 1e-3 - 0.5;
            if let Some(event) = pending.next_if(|e| e.time <= t) {
                live.push(event.clone()).unwrap();
            }
            let ((), n) = test_kit::allocations_during(|| {
                schedule.k_at(t, &mut k);
                schedule.rho_at(t, &mut rho);
                fixed.k_at(t, &mut k2);
                fixed.rho_at(t, &mut rho2);
                live.k_at(t, &mut k3);
                live.rho_at(t, &mut rho3);
                let _ = live.steady_span(t);
            });
            assert_eq!(n, 0, "{method:?} at t = {t}");
            assert_eq!((&k3, &rho3), (&k, &rho), "{method:?} at t = {t}");
            reads += 1;
        }
        let ((), n) = test_kit::allocations_during(|| {
            schedule.k_at(f64::NAN, &mut k);
            live.k_at(f64::NAN, &mut k3);
        });
        assert_eq!(n, 0, "{method:?}");
        assert_eq!(reads, 5000);
        assert!(k.iter().chain(&rho).all(|v| v.is_finite()));
    }
}
