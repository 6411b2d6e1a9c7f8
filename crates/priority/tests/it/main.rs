//! The integration tests of `priority`, in one test binary so that a fresh build links one
//! executable instead of one per file. Each module is one group of tests; run a group with
//! `cargo test -p priority --test it bad_input::` (a test name filter), list them with
//! `cargo test -p priority --test it -- --list`.
//!
//! The allocation tests share the binary: [`test_kit::CountingAllocator`] counts per thread,
//! so tests running in parallel on other threads do not disturb their counts.

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

mod common;

mod bad_input;
mod continuity;
mod no_alloc;
mod schedule_properties;
mod smoothness;
mod well_formed_judges;
#[cfg(feature = "serde")]
mod words;
