//! The integration tests of `sim`, in one test binary so that a fresh build links one
//! executable instead of one per file. Each module is one group of tests; run a group with
//! `cargo test -p sim --test it bad_scenarios::` (a test name filter), list them with
//! `cargo test -p sim --test it -- --list`.
//!
//! The allocation tests share the binary: [`test_kit::CountingAllocator`] counts per thread,
//! so tests running in parallel on other threads do not disturb their counts.

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

mod bad_scenarios;
mod chatter;
mod cli_qp_kin;
mod cli_run;
mod closed_loop;
mod deep_stack;
mod no_alloc;
mod scenario_variants;
