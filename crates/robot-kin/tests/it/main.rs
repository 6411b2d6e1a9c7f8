//! The integration tests of `robot-kin`, in one test binary so that a fresh build links one
//! executable instead of one per file. Each module is one group of tests; run a group with
//! `cargo test -p robot-kin --test it allocations::` (a test name filter), list them with
//! `cargo test -p robot-kin --test it -- --list`.
//!
//! The allocation tests share the binary: [`test_kit::CountingAllocator`] counts per thread,
//! so tests running in parallel on other threads do not disturb their counts.

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

mod common;

mod allocations;
mod camera;
mod collision_spheres;
mod jacobians;
mod malformed;
mod panda;
mod robustness;
mod subchain;
