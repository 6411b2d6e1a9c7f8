//! `check_well_formed` against two independent judges (the Bellman-Ford difference-constraint
//! judge for two-entry rows and the active-set QP `min |d|^2 s.t. K d <= 0, d >= 1`), and the
//! naive linear blend shown ill-formed half-way through a swap.

use crate::common;

use common::pairwise_judge;
use common::qp::qp_judge;
use priority::{
    check_well_formed, Event, InsertionForm, Prioritization, PriorityError, Profile, Schedule,
    ScheduleSpec, TaskSet, TransitionMethod,
};
use proptest::prelude::*;
use test_kit::SplitMix64;

/// The certificate really is one: every entry `>= 1`, `K d <= 1e-9 * sum |K_rj| d_j`.
fn is_certificate(k: &[f64], n: usize, d: &[f64]) -> bool {
    d.len() == n
        && d.iter().all(|&v| v >= 1.0 - 1e-12)
        && k.chunks_exact(n).all(|row| {
            let value: f64 = row.iter().zip(d).map(|(a, b)| a * b).sum();
            let scale: f64 = row.iter().zip(d).map(|(a, b)| a.abs() * b).sum();
            value <= 1e-9 * scale
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0007), ..ProptestConfig::default() })]

    /// Random pairwise rows `[a, b]` on random pairs (cycles are common): same verdict as the
    /// Bellman-Ford judge, and a valid certificate when well-formed.
    #[test]
    fn agrees_with_the_difference_constraint_judge(seed in any::<u64>(), n in 2_usize..=6, n_rows in 1_usize..=8) {
        let mut rng = SplitMix64::new(seed);
        let mut k = vec![0.0; n_rows * n];
        for r in 0..n_rows {
            let i = (rng.next_u64() as usize) % n;
            let j = (i + 1 + (rng.next_u64() as usize) % (n - 1)) % n;
            k[r * n + i] = rng.uniform(0.05, 1.0);
            k[r * n + j] = -rng.uniform(0.05, 1.5);
            if rng.unit() < 0.1 { k[r * n + j] = -k[r * n + j]; } // a row forcing both to 0
        }
        let judge = pairwise_judge(&k, n_rows, n, 0.0);
        match check_well_formed(&k, n_rows, n) {
            Ok(d) => { prop_assert!(judge, "LP says well-formed, judge disagrees: {k:?}"); prop_assert!(is_certificate(&k, n, &d), "{d:?}"); }
            Err(PriorityError::NotWellFormed { rows, .. }) => {
                prop_assert!(!judge, "LP says ill-formed, judge disagrees: {k:?}");
                // The named rows alone are already ill-formed.
                let sub: Vec<f64> = rows.iter().flat_map(|&r| k[r * n..(r + 1) * n].to_vec()).collect();
                prop_assert!(!pairwise_judge(&sub, rows.len(), n, 0.0), "rows {rows:?} alone are fine");
            }
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    /// Random dense `K` (entries in [-1, 1], a third of them zero): same verdict as the QP judge.
    #[test]
    fn agrees_with_the_qp_judge(seed in any::<u64>(), n in 1_usize..=5, n_rows in 1_usize..=6) {
        let mut rng = SplitMix64::new(seed);
        let k: Vec<f64> = (0..n_rows * n).map(|_| if rng.unit() < 0.33 { 0.0 } else { rng.uniform(-1.0, 1.0) }).collect();
        let judge = qp_judge(&k, n_rows, n);
        let verdict = check_well_formed(&k, n_rows, n);
        prop_assert_eq!(verdict.is_ok(), judge, "K = {:?}: LP {:?}", k, verdict);
        if let Ok(d) = verdict { prop_assert!(is_certificate(&k, n, &d)); }
    }
}

fn swap(method: TransitionMethod) -> Schedule {
    Schedule::new(&ScheduleSpec {
        tasks: TaskSet::new(["i", "j"]).unwrap(),
        initial: vec![vec!["i".into()], vec!["j".into()]],
        events: vec![Event::swap(1.0, 1.0, Profile::Linear, "i", "j")],
        kappa: 4.0,
        method,
        insertion_form: InsertionForm::Inert,
    })
    .unwrap()
}

/// docs/method.md#time-varying-priorities: the blend half-way is `(1 - 1/kappa)/2 [1, 1]`, i.e. `delta_i + delta_j <= 0`;
/// the rotation half-way is `[-1, -1]`. Both judges and the LP agree.
#[test]
fn linear_blend_is_ill_formed_half_way_and_rotation_is_not() {
    let mut k = [0.0; 2];
    swap(TransitionMethod::Linear).k_at(1.5, &mut k);
    assert_eq!(k, [0.375, 0.375]);
    assert!(
        check_well_formed(&k, 1, 2).is_err()
            && !qp_judge(&k, 1, 2)
            && !pairwise_judge(&k, 1, 2, 0.0)
    );
    swap(TransitionMethod::Rotate).k_at(1.5, &mut k);
    assert_eq!(k, [-1.0, -1.0]);
    assert!(check_well_formed(&k, 1, 2).is_ok() && qp_judge(&k, 1, 2));
    // The linear blend is ill-formed on a whole interval around the middle, not just at one point:
    // its row is [1 - 1.25 s, -0.25 + 1.25 s], both positive for 0.2 < s < 0.8.
    for t in [1.25, 1.5, 1.75] {
        swap(TransitionMethod::Linear).k_at(t, &mut k);
        assert!(!qp_judge(&k, 1, 2), "t = {t}: {k:?}");
    }
}
