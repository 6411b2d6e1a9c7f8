//! The per-step record of a run, preallocated so that recording never allocates, and its CSV form.
//!
//! Columns (docs/cli.md#tracecsv): `t`, `q0..q{n-1}` (rad), `u0..u{n-1}` (commanded joint velocities, rad/s),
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

/// A `trace.csv` that cannot be read back: the 1-based line and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct CsvError {
    /// 1-based line of the file (1 = the header).
    pub line: usize,
    /// What is wrong there.
    pub problem: String,
}

impl Trace {
    /// Reads back the CSV of [`Trace::write_csv`]: the header must have its columns in order
    /// (`t`, `q0..`, `u0..` as many, `h_NAME..`, `delta_NAME..` of the same names, the three
    /// solver columns), every row as many fields, each a finite number.
    ///
    /// # Errors
    /// [`CsvError`] naming the line: an empty file, a header of another layout, a short or long
    /// row, a field that is not a finite number.
    pub fn from_csv(text: &str) -> Result<Self, CsvError> {
        let at = |line: usize, problem: String| CsvError { line, problem };
        let mut lines = text.lines();
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| at(1, "empty file, expected the header row".into()))?
            .split(',')
            .collect();
        let count = |prefix: &str, from: usize| {
            header[from.min(header.len())..]
                .iter()
                .take_while(|c| c.starts_with(prefix))
                .count()
        };
        let bad_header = |what: &str| at(1, format!("not a trace.csv header: {what}"));
        if header.first() != Some(&"t") {
            return Err(bad_header("the first column is not 't'"));
        }
        let n = count("q", 1);
        let q_ok = (0..n).all(|j| header[1 + j] == format!("q{j}"));
        let u_ok = (0..n).all(|j| header.get(1 + n + j) == Some(&format!("u{j}").as_str()));
        if n == 0 || !q_ok || !u_ok {
            return Err(bad_header(
                "expected columns q0.. and as many u0.. after 't'",
            ));
        }
        let m = count("h_", 1 + 2 * n);
        let names: Vec<String> = header[1 + 2 * n..1 + 2 * n + m]
            .iter()
            .map(|c| c["h_".len()..].to_owned())
            .collect();
        let expected_tail: Vec<String> = names
            .iter()
            .map(|t| format!("delta_{t}"))
            .chain(["solver_iterations", "solve_us", "step_us"].map(str::to_owned))
            .collect();
        if header[1 + 2 * n + m..] != expected_tail[..] {
            return Err(bad_header(
                "expected h_NAME.., delta_NAME.. of the same names, solver_iterations, solve_us, step_us",
            ));
        }
        let rows: Vec<(usize, &str)> = lines
            .enumerate()
            .map(|(i, l)| (i + 2, l))
            .filter(|(_, l)| !l.is_empty())
            .collect();
        let mut trace = Trace::new(n, names, rows.len());
        let width = trace.width;
        for (line, row) in rows {
            let fields: Vec<&str> = row.split(',').collect();
            if fields.len() != width {
                return Err(at(
                    line,
                    format!("{} fields, the header has {width}", fields.len()),
                ));
            }
            for (c, field) in fields.iter().enumerate() {
                match field.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => trace.data.push(v),
                    _ => {
                        return Err(at(
                            line,
                            format!("column '{}': '{field}' is not a finite number", header[c]),
                        ))
                    }
                }
            }
        }
        Ok(trace)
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
    fn csv_reads_back_exactly_and_bad_files_name_the_line() {
        let trace = two_step_trace();
        let mut bytes = Vec::new();
        trace.write_csv(&mut bytes).expect("in-memory write");
        let text = String::from_utf8(bytes).expect("utf-8");
        assert_eq!(Trace::from_csv(&text), Ok(trace));
        let line = |text: &str| Trace::from_csv(text).expect_err("refused").line;
        assert_eq!(line(""), 1);
        assert_eq!(line("t,x\n"), 1);
        assert_eq!(line(&text.replace("delta_goal", "delta_other")), 1);
        assert_eq!(line(&text.replace("0.6,-0.2", "0.6")), 3);
        assert_eq!(line(&text.replace("0.6,-0.2", "0.6,NaN")), 3);
        assert_eq!(line(&text.replace("0.6,-0.2", "0.6,abc")), 3);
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
