//! The integration tests of `cbf-core`, in one test binary so that a fresh build links one
//! executable instead of one per file. Each module is one group of tests; run a group with
//! `cargo test -p cbf-core --test it against_clarabel::` (a test name filter), list them with
//! `cargo test -p cbf-core --test it -- --list`.
//!
//! The allocation tests share the binary: [`test_kit::CountingAllocator`] counts per thread,
//! so tests running in parallel on other threads do not disturb their counts.

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

mod common;

mod against_clarabel;
mod bad_input;
mod closed_loop;
mod collision;
mod deep_stacks;
mod diagnostics;
mod input_limits;
mod insertion;
mod jacobians;
mod live_loop;
mod no_alloc;
mod pose_tasks;
mod proptest_feasible;
mod robot;
mod section_iii_d;
mod steady_span;
mod warm_hand_back;
