//! K(t) and rho(t) for 5 tasks (10 pairwise rows) at random times through overlapping events.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use priority::{
    Event, FixedPriority, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot,
    TaskSet, TransitionMethod,
};
use test_kit::SplitMix64;

fn schedule(method: TransitionMethod) -> Schedule {
    let p = Profile::Smoothstep;
    let spec = ScheduleSpec {
        tasks: TaskSet::new(["a", "b", "c", "d", "e"]).unwrap(),
        initial: vec![
            vec!["a".into()],
            vec!["b".into()],
            vec!["c".into(), "d".into()],
        ],
        events: vec![
            Event::insert(1.0, 1.0, p, "e", Slot::Bottom),
            Event::swap(1.5, 1.0, p, "a", "e"),
            Event::relocate(4.0, 0.5, p, "c", Slot::NewLevel(0)),
            Event::remove(6.0, 1.0, p, "b"),
            Event::insert(8.0, 1.0, p, "b", Slot::Join(1)),
            Event::swap(10.0, 2.0, p, "c", "d"),
        ],
        kappa: 10.0,
        method,
        insertion_form: InsertionForm::Inert,
    };
    Schedule::new(&spec).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, method) in [
        ("rotate", TransitionMethod::Rotate),
        ("linear", TransitionMethod::Linear),
    ] {
        let s = schedule(method);
        let mut rng = SplitMix64::new(42);
        let times: Vec<f64> = (0..1024).map(|_| rng.uniform(-1.0, 13.0)).collect();
        let mut k = vec![0.0; s.n_rows() * s.n_tasks()];
        let mut rho = vec![0.0; s.n_tasks()];
        let mut i = 0;
        let mut group = c.benchmark_group("schedule");
        group.sampling_mode(SamplingMode::Flat);
        group.bench_function(format!("{name}_k_and_rho_5_tasks"), |b| {
            b.iter(|| {
                let t = times[i & 1023];
                i += 1;
                s.k_at(black_box(t), &mut k);
                s.rho_at(black_box(t), &mut rho);
                black_box((&k, &rho));
            })
        });
        group.finish();
    }
}

/// Many short samples of equal size: on a shared, oversubscribed machine most of them run without
/// being preempted, so the median reflects the code rather than the scheduler.
fn config() -> Criterion {
    Criterion::default()
        .sample_size(2000)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

/// Reference point for the harness overhead on this machine: a constant K of the same size.
fn bench_fixed(c: &mut Criterion) {
    let stack =
        priority::Stack::from_indices(vec![vec![0], vec![1], vec![2, 3], vec![4]], 5).unwrap();
    let tasks = priority::TaskSet::new(["t0", "t1", "t2", "t3", "t4"]).unwrap();
    let fixed = FixedPriority::from_stack(tasks, &stack, 10.0, InsertionForm::Inert).unwrap();
    let mut rng = SplitMix64::new(42);
    let times: Vec<f64> = (0..1024).map(|_| rng.uniform(-1.0, 13.0)).collect();
    let mut k = vec![0.0; fixed.n_rows() * fixed.n_tasks()];
    let mut rho = vec![0.0; fixed.n_tasks()];
    let mut i = 0;
    let mut group = c.benchmark_group("schedule");
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function("fixed_k_and_rho_5_tasks", |b| {
        b.iter(|| {
            let t = times[i & 1023];
            i += 1;
            fixed.k_at(black_box(t), &mut k);
            fixed.rho_at(black_box(t), &mut rho);
            black_box((&k, &rho));
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench, bench_fixed
}
criterion_main!(benches);
