#![doc = include_str!("../README.md")]

pub mod bench;
pub mod build;
pub mod franka;
pub mod kin_report;
pub mod limits;
pub mod output;
pub mod plot;
pub mod qp_file;
pub mod replay;
pub mod scenario;
pub mod simulate;
pub mod summary;
pub mod sweep;
pub mod trace;
