//! Helpers shared by the integration tests: an independent well-formedness judge and a generator
//! of random valid schedules (with the generator's own record of the resulting stacks).
#![allow(dead_code)] // each test binary uses a different subset

pub mod qp;

use priority::{Event, InsertionForm, Profile, ScheduleSpec, Slot, TaskSet, TransitionMethod};
use test_kit::SplitMix64;

/// Independent judge for matrices whose rows have at most two non-zero entries: is there `d > 0`
/// with `K d <= 0`? Each row `a d_i + b d_j <= 0` with `a > 0 > b` is `x_i - x_j <= ln(-b / a)`
/// in `x = ln d` (a difference constraint); rows with no positive entry bind nothing; a row with
/// a positive entry and no negative one admits no `d > 0`. Feasible iff the constraint graph has
/// no cycle of negative weight (Bellman-Ford), cycles of weight within `-tol` count as feasible.
pub fn pairwise_judge(k: &[f64], n_rows: usize, n: usize, tol: f64) -> bool {
    let mut edges = Vec::new(); // (from j, to i, weight)
    for r in 0..n_rows {
        let row = &k[r * n..(r + 1) * n];
        let nz: Vec<usize> = (0..n).filter(|&c| row[c] != 0.0).collect();
        assert!(nz.len() <= 2, "judge takes rows with at most two non-zeros");
        let pos: Vec<usize> = nz.iter().copied().filter(|&c| row[c] > 0.0).collect();
        let neg: Vec<usize> = nz.iter().copied().filter(|&c| row[c] < 0.0).collect();
        match (pos.len(), neg.len()) {
            (0, _) => {}
            (1, 1) => {
                let (i, j) = (pos[0], neg[0]);
                edges.push((j, i, (-row[j] / row[i]).ln() + tol));
            }
            _ => return false,
        }
    }
    let mut dist = vec![0.0_f64; n];
    for _ in 0..=n {
        let mut changed = false;
        for &(j, i, w) in &edges {
            if dist[j] + w < dist[i] - 1e-15 {
                dist[i] = dist[j] + w;
                changed = true;
            }
        }
        if !changed {
            return true;
        }
    }
    false
}

/// A random valid schedule and, for checking, the stack after each event (levels of indices).
pub struct RandomSchedule {
    pub spec: ScheduleSpec,
    /// Final stack as the generator simulated it (`None` = absent, `Some(level)`).
    pub final_levels: Vec<Option<usize>>,
    /// Time after which nothing moves any more.
    pub settled: f64,
}

/// The stack as the generator tracks it: levels of task indices.
#[derive(Clone)]
struct GenStack(Vec<Vec<usize>>);

impl GenStack {
    fn level(&self, t: usize) -> Option<usize> {
        self.0.iter().position(|l| l.contains(&t))
    }
    fn take(&mut self, t: usize) {
        let l = self.level(t).unwrap();
        self.0[l].retain(|&x| x != t);
        if self.0[l].is_empty() {
            self.0.remove(l);
        }
    }
    fn put(&mut self, t: usize, slot: Slot) {
        match slot {
            Slot::Join(l) => self.0[l].push(t),
            Slot::NewLevel(l) => self.0.insert(l, vec![t]),
            Slot::Bottom => self.0.push(vec![t]),
        }
    }
    fn random_slot(&self, rng: &mut SplitMix64) -> Slot {
        let n = self.0.len();
        match rng.next_u64() % 3 {
            0 if n > 0 => Slot::Join((rng.next_u64() as usize) % n),
            1 => Slot::NewLevel((rng.next_u64() as usize) % (n + 1)),
            _ => Slot::Bottom,
        }
    }
    fn names(&self, names: &[String]) -> Vec<Vec<String>> {
        self.0
            .iter()
            .map(|l| l.iter().map(|&t| names[t].clone()).collect())
            .collect()
    }
}

fn pick(rng: &mut SplitMix64, from: &[usize]) -> usize {
    from[(rng.next_u64() as usize) % from.len()]
}

/// A random schedule of `n_tasks` tasks with `n_events` events at increasing times whose gaps
/// are often shorter than the transitions (overlaps), every kind of event, every profile.
pub fn random_schedule(
    seed: u64,
    n_tasks: usize,
    n_events: usize,
    method: TransitionMethod,
) -> RandomSchedule {
    let mut rng = SplitMix64::new(seed);
    let names: Vec<String> = (0..n_tasks).map(|i| format!("t{i}")).collect();
    let mut stack = GenStack(Vec::new());
    for t in 0..n_tasks {
        if rng.unit() < 0.7 {
            let slot = stack.random_slot(&mut rng);
            stack.put(t, slot);
        }
    }
    let initial = stack.names(&names);
    let profiles = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];
    let mut events = Vec::new();
    let mut time = 0.0;
    let mut settled: f64 = 0.0;
    for _ in 0..n_events {
        time += [0.0, 0.05, 0.2, 0.5, 1.0, 2.0][(rng.next_u64() % 6) as usize];
        let tau = [0.0, 0.1, 0.5, 1.0, 1.5][(rng.next_u64() % 5) as usize];
        let profile = profiles[(rng.next_u64() % 3) as usize];
        let present: Vec<usize> = (0..n_tasks).filter(|&t| stack.level(t).is_some()).collect();
        let absent: Vec<usize> = (0..n_tasks).filter(|&t| stack.level(t).is_none()).collect();
        let kind = rng.next_u64() % 5;
        let event = match kind {
            0 if !absent.is_empty() => {
                let t = pick(&mut rng, &absent);
                let slot = stack.random_slot(&mut rng);
                stack.put(t, slot);
                Event::insert(time, tau, profile, names[t].clone(), slot)
            }
            1 if !present.is_empty() => {
                let t = pick(&mut rng, &present);
                stack.take(t);
                Event::remove(time, tau, profile, names[t].clone())
            }
            2 if present.len() >= 2 => {
                let a = pick(&mut rng, &present);
                let others: Vec<usize> = present.iter().copied().filter(|&x| x != a).collect();
                let b = pick(&mut rng, &others);
                let (la, lb) = (stack.level(a).unwrap(), stack.level(b).unwrap());
                for (l, from, to) in [(la, a, b), (lb, b, a)] {
                    let pos = stack.0[l].iter().position(|&x| x == from).unwrap();
                    stack.0[l][pos] = to;
                }
                Event::swap(time, tau, profile, names[a].clone(), names[b].clone())
            }
            3 if !present.is_empty() => {
                let t = pick(&mut rng, &present);
                stack.take(t);
                let slot = stack.random_slot(&mut rng);
                stack.put(t, slot);
                Event::relocate(time, tau, profile, names[t].clone(), slot)
            }
            _ => {
                // Replace: a random shuffle into random levels of a random subset.
                let mut fresh = GenStack(Vec::new());
                for t in 0..n_tasks {
                    if rng.unit() < 0.75 {
                        let slot = fresh.random_slot(&mut rng);
                        fresh.put(t, slot);
                    }
                }
                stack = fresh;
                Event::replace(time, tau, profile, &stack.names(&names))
            }
        };
        // Events are at distinct times unless the gap drawn was 0: then nudge to keep them apart
        // (same-instant composition has its own tests).
        if let Some(last) = events.last() {
            let last: &Event = last;
            if last.time == event.time {
                time += 0.01;
                let mut e = event;
                e.time = time;
                settled = settled.max(time + tau);
                events.push(e);
                continue;
            }
        }
        settled = settled.max(time + tau);
        events.push(event);
    }
    let final_levels = (0..n_tasks).map(|t| stack.level(t)).collect();
    let kappa = [1.5, 3.0, 10.0][(rng.next_u64() % 3) as usize];
    let spec = ScheduleSpec {
        tasks: TaskSet::new(names).unwrap(),
        initial,
        events,
        kappa,
        method,
        insertion_form: InsertionForm::Inert,
    };
    RandomSchedule {
        spec,
        final_levels,
        settled,
    }
}
