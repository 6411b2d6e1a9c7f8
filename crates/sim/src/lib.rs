//! Closed-loop simulation of multi-task robot control with control barrier functions and
//! time-varying priorities (Notomista, Mayya, Selvaggio, Santos, Secchi, ICRA 2020), and the
//! library behind the `cbf` program: scenarios, traces, summaries and the paper's Fig. 3.
//!
//! # The loop
//!
//! A [`scenario::Scenario`] names a robot (the built-in Franka Emika Panda or a URDF chain), a
//! start configuration `q0`, tasks and a schedule. [`simulate::run_scenario`] builds the
//! controller ([`build`]) and runs the velocity-resolved arm `x = q`, `u = q'`
//! at the period `dt`: at `t_k = k dt` the controller solves the paper's QP (eq. 10, 12, 13)
//!
//! ```text
//! minimize |u|^2 + l |delta|^2
//! s.t.     dh_m/dt + dh_m/dq u + alpha_m h_m >= -delta_m   soft task m (row scaled by rho_m(t), eq. 13)
//!          dh_s/dt + dh_s/dq u + alpha_s h_s >= 0          safety task s (joint limits)
//!          K(t) delta <= 0                                  priorities, T_i above T_j: delta_i - delta_j / kappa <= 0
//! ```
//!
//! and `q` is integrated with `u` held over the period (`q_{k+1} = q_k + dt u_k`, exact for a
//! velocity-controlled arm; `integrator = "rk4"` re-solves the QP at the Runge-Kutta stages).
//! `K(t)` and `rho(t)` come from a `priority::Schedule` (Prop. 6, 7; Remark 8): `--switch jump`
//! makes `K` jump at an event, `linear` blends it entrywise, `rotate` turns each pairwise row
//! through the directions where it binds nothing, so `K` stays well-formed at every instant.
//!
//! Tasks (paper Section IV and Example 2), `gamma_T` the scenario's `gain`:
//!
//! * joint limits, safety-critical: `h_i = gamma_T (q_max_i - q_i)(q_i - q_min_i)`, rad^2;
//! * joint posture: `h = -gamma_T |q - q_d(t)|^2`, rad^2;
//! * end-effector position: `h = -gamma_T |p - p_d(t)|^2`, m^2, `p` the tip (plus an offset in
//!   the tip frame) in the base frame;
//! * visual servoing of a point: `h = -gamma_T |s - s_d|^2`, `s = (X/Z, Y/Z)` the normalised image
//!   coordinates of a world point `P` in a camera on the tip (z optical axis; MATH.md section 7);
//! * keep-set: `h = gamma_T (r^2 - |p - c|^2)`, m^2, the tip inside a ball.
//!
//! # Outputs (CLI.md)
//!
//! * [`trace::Trace`] (`trace.csv`): per step `t`, `q`, `u`, `h` and `delta` per task, solver
//!   iterations and wall times; reserved up front, so recording never allocates;
//! * [`summary::Summary`] (`summary.json`): step-time percentiles, per-task extremes, the
//!   schedule, and [`limits`]: the commanded velocity and its finite-difference acceleration and
//!   jerk against the robot's limits (`limits_ok`, with the first joint and time that broke one):
//!   the velocity limits of any robot's URDF, acceleration and jerk where the robot has limits
//!   for them (the built-in Panda's data sheet, [`franka`], which also gives `franka_limits_ok`,
//!   or a scenario's `[robot.limits]` table);
//! * [`plot::Figure`] (`fig3.png`, `fig3.svg`): `h` (top), `u` (middle), `delta` (bottom), a
//!   vertical line per event, drawn with an embedded font;
//! * [`replay`] (`replay.html`): the run in 3-D in a browser, one self-contained page of
//!   decimated frames (the trace's numbers at those rows) and the geometry of every task;
//!   `scenario.toml` records the scenario's text, so that `cbf replay DIR` can rebuild it;
//! * [`output::Staging`]: the output directory is created if missing and never replaced or
//!   emptied; only the files of [`simulate::OUTPUT_FILES`] (and the CLI's `--dump-qps` file) are
//!   written, each to a temporary file next to it that is flushed to disk and renamed over the
//!   old one once every output is complete. Anything else in the directory is left alone, and a
//!   run that fails leaves the previous outputs as they were.
//!
//! # Features
//!
//! `active-set` and `clarabel` (both default) choose the QP backends compiled in; the first of
//! them is the default backend (`qp_backends::Backend::DEFAULT`). Built with only one, the other
//! backend's code (and its dependency, faer or Clarabel) is not built at all, and the `cbf`
//! program lists and accepts only that one:
//! `cargo run --release -p sim --no-default-features --features clarabel --bin cbf -- run`.
//!
//! # Determinism
//!
//! A run is a pure function of its scenario: same scenario, same `trace.csv` bytes, except the
//! two wall-time columns (`solve_us`, `step_us`), which `RunOptions::timing = false` (the CLI's
//! `--no-timing`) writes as 0.
//!
//! # Example
//!
//! ```no_run
//! use sim::scenario::default_scenario;
//! use sim::simulate::{run_scenario, write_outputs, NoObserver, OutputOptions, RunOptions};
//!
//! let scenario = default_scenario().load()?;          // the paper's experiment
//! let options = RunOptions { timing: true, ..RunOptions::default() };
//! let output = run_scenario(&scenario, &options, &mut NoObserver)?;
//! assert_eq!(output.summary.franka_limits_ok, Some(true));
//! write_outputs("out".as_ref(), &scenario, &output, &OutputOptions { plot: true, replay: true })?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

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
