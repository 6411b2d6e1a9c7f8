//! `cbf replay TRACE_DIR [--out FILE]`: replay.html from a run's output directory.

use crate::fail::Failure;
use clap::Args;
use sim::output::Staging;
use sim::replay::{load_run_dir, replay_html, REPLAY_FILE};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Output directory of `cbf run`: its trace.csv and the scenario it recorded (scenario.toml,
    /// or for an older run without it the embedded scenario its summary.json names).
    trace_dir: PathBuf,
    /// Where to write the page (default: TRACE_DIR/replay.html). Written to a temporary file
    /// next to it and renamed when complete; no other file is touched.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn replay(args: &ReplayArgs) -> Result<(), Failure> {
    let run = load_run_dir(&args.trace_dir).map_err(Failure::input)?;
    // Every failure here is the directory's content: a trace of another scenario, a row whose
    // configuration has no kinematics.
    let page = replay_html(&run.scenario, &run.trace, &run.trace_name, &run.title)
        .map_err(Failure::input)?;
    let target = args
        .out
        .clone()
        .unwrap_or_else(|| args.trace_dir.join(REPLAY_FILE));
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut staging = Staging::new();
    staging
        .prepare_dir(parent)
        .map_err(|e| Failure::input(format!("--out: {e}")))?;
    staging
        .write(&target, |w| w.write_all(page.as_bytes()))
        .map_err(|e| Failure::input(format!("--out: {e}")))?;
    staging.commit().map_err(Failure::runtime)?;
    println!(
        "{}: {} frames of {} rows; wrote {} ({} bytes)",
        run.scenario.name,
        sim::replay::frame_rows(run.trace.len(), run.scenario.dt).len(),
        run.trace.len(),
        target.display(),
        page.len()
    );
    Ok(())
}
