//! The per-step record of a run, preallocated so that recording never allocates, and its CSV form.
//!
//! Columns (CLI.md): `t`, `q0..q{n-1}` (rad), `u0..u{n-1}` (commanded joint velocities, rad/s),
//! `h_NAME` for every task (the smallest row for a multi-row task), `delta_NAME` (0 for safety
//! tasks), `solver_iterations`, `solve_us` (the QP solve alone) and `step_us` (the whole control
//! step), both in microseconds of wall time.

use std::io::{self, Write};

/// One step's values, borrowed from the simulation's buffers.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord<'a> {
    /// Time, s.
    pub t: f64,
    /// Configuration at `t`, rad.
    pub q: &'a [f64],
    /// Command computed at `t`, rad/s.
    pub u: &'a [f64],
    /// `h` per task.
    pub h: &'a [f64],
    /// Slack per task (0 for safety tasks).
    pub delta: &'a [f64],
    /// Solver iterations.
    pub iterations: u32,
    /// Solve time, microseconds (0 when timing is off).
    pub solve_us: f64,
    /// Whole control step, microseconds (0 when timing is off).
    pub step_us: f64,
}

/// A run's trace: a row-major table with a fixed number of rows reserved up front.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    n_joints: usize,
    task_names: Vec<String>,
    width: usize,
    data: Vec<f64>,
    capacity_rows: usize,
}

/// A trace that has no room left (more steps recorded than reserved).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the trace was sized for {capacity} steps; step {step} does not fit")]
pub struct TraceFull {
    /// Rows reserved.
    pub capacity: usize,
    /// Index of the refused step.
    pub step: usize,
}

impl Trace {
    /// Reserves room for `steps` rows of a robot with `n_joints` joints and the named tasks.
    pub fn new(n_joints: usize, task_names: Vec<String>, steps: usize) -> Self {
        let width = 1 + 2 * n_joints + 2 * task_names.len() + 3;
        Self {
            n_joints,
            task_names,
            width,
            data: Vec::with_capacity(width * steps),
            capacity_rows: steps,
        }
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// The task names, in column order.
    pub fn task_names(&self) -> &[String] {
        &self.task_names
    }

    /// Rows recorded so far.
    pub fn len(&self) -> usize {
        self.data.len() / self.width
    }

    /// No row recorded yet.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Appends one step. Never allocates.
    ///
    /// # Errors
    /// [`TraceFull`] when every reserved row is used.
    pub fn record(&mut self, r: &StepRecord<'_>) -> Result<(), TraceFull> {
        if self.len() >= self.capacity_rows {
            return Err(TraceFull {
                capacity: self.capacity_rows,
                step: self.len(),
            });
        }
        debug_assert_eq!(r.q.len(), self.n_joints);
        debug_assert_eq!(r.h.len(), self.task_names.len());
        self.data.push(r.t);
        self.data.extend_from_slice(r.q);
        self.data.extend_from_slice(r.u);
        self.data.extend_from_slice(r.h);
        self.data.extend_from_slice(r.delta);
        self.data.push(f64::from(r.iterations));
        self.data.push(r.solve_us);
        self.data.push(r.step_us);
        Ok(())
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.width..(i + 1) * self.width]
    }

    /// Time of row `i`, s.
    pub fn t(&self, i: usize) -> f64 {
        self.row(i)[0]
    }

    /// Configuration of row `i`.
    pub fn q(&self, i: usize) -> &[f64] {
        &self.row(i)[1..1 + self.n_joints]
    }

    /// Command of row `i`.
    pub fn u(&self, i: usize) -> &[f64] {
        let n = self.n_joints;
        &self.row(i)[1 + n..1 + 2 * n]
    }

    /// `h` per task of row `i`.
    pub fn h(&self, i: usize) -> &[f64] {
        let (n, m) = (self.n_joints, self.task_names.len());
        &self.row(i)[1 + 2 * n..1 + 2 * n + m]
    }

    /// Slack per task of row `i`.
    pub fn delta(&self, i: usize) -> &[f64] {
        let (n, m) = (self.n_joints, self.task_names.len());
        &self.row(i)[1 + 2 * n + m..1 + 2 * n + 2 * m]
    }

    /// Solver iterations of row `i`.
    pub fn iterations(&self, i: usize) -> u32 {
        self.row(i)[self.width - 3] as u32
    }

    /// Solve time of row `i`, microseconds.
    pub fn solve_us(&self, i: usize) -> f64 {
        self.row(i)[self.width - 2]
    }

    /// Whole-step time of row `i`, microseconds.
    pub fn step_us(&self, i: usize) -> f64 {
        self.row(i)[self.width - 1]
    }

    /// The CSV header names, in order.
    pub fn header(&self) -> Vec<String> {
        let n = self.n_joints;
        let mut names = Vec::with_capacity(self.width);
        names.push("t".to_owned());
        names.extend((0..n).map(|j| format!("q{j}")));
        names.extend((0..n).map(|j| format!("u{j}")));
        names.extend(self.task_names.iter().map(|t| format!("h_{t}")));
        names.extend(self.task_names.iter().map(|t| format!("delta_{t}")));
        names.extend(["solver_iterations", "solve_us", "step_us"].map(str::to_owned));
        names
    }

    /// Writes the trace as CSV: a header row, then one row per step. Numbers are written with
    /// Rust's shortest round-trip formatting, so equal runs give equal bytes and values read back
    /// exactly; the timing columns with three decimals. No field needs quoting (task names are
    /// letters, digits, `_` and `-`), so the rows are formatted straight into `out` (pass a
    /// buffered writer).
    ///
    /// # Errors
    /// The writer's I/O errors.
    pub fn write_csv<W: Write>(&self, mut out: W) -> io::Result<()> {
        writeln!(out, "{}", self.header().join(","))?;
        for i in 0..self.len() {
            let row = self.row(i);
            let (body, tail) = row.split_at(self.width - 3);
            for v in body {
                write!(out, "{v},")?;
            }
            writeln!(out, "{},{:.3},{:.3}", self.iterations(i), tail[1], tail[2])?;
        }
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_step_trace() -> Trace {
        let mut trace = Trace::new(2, vec!["limits".into(), "goal".into()], 2);
        for k in 0..2 {
            let t = k as f64 * 0.5;
            trace
                .record(&StepRecord {
                    t,
                    q: &[0.1 + t, -0.2],
                    u: &[1.0, 2.0 * t],
                    h: &[0.3, -t],
                    delta: &[0.0, 0.25],
                    iterations: 3,
                    solve_us: 1.25,
                    step_us: 2.5,
                })
                .expect("room for two rows");
        }
        trace
    }

    #[test]
    fn csv_has_the_cli_columns_and_values() {
        let mut bytes = Vec::new();
        two_step_trace()
            .write_csv(&mut bytes)
            .expect("in-memory write");
        let text = String::from_utf8(bytes).expect("utf-8");
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t,q0,q1,u0,u1,h_limits,h_goal,delta_limits,delta_goal,solver_iterations,solve_us,step_us")
        );
        assert_eq!(
            lines.next(),
            Some("0,0.1,-0.2,1,0,0.3,-0,0,0.25,3,1.250,2.500")
        );
        assert_eq!(
            lines.next(),
            Some("0.5,0.6,-0.2,1,1,0.3,-0.5,0,0.25,3,1.250,2.500")
        );
        assert_eq!(lines.next(), None);
    }

    #[test]
    fn full_trace_refuses_more_rows() {
        let mut trace = two_step_trace();
        let r = StepRecord {
            t: 1.0,
            q: &[0.0; 2],
            u: &[0.0; 2],
            h: &[0.0; 2],
            delta: &[0.0; 2],
            iterations: 0,
            solve_us: 0.0,
            step_us: 0.0,
        };
        assert_eq!(
            trace.record(&r),
            Err(TraceFull {
                capacity: 2,
                step: 2
            })
        );
        assert_eq!(trace.u(1), &[1.0, 1.0]);
        assert_eq!(trace.delta(0), &[0.0, 0.25]);
    }
}
