//! The sweep's files: `sweep.csv` (a [`SweepTable`]), `sweep.json` (its [`SweepMeta`] and the
//! counts and quantiles per method) and `sweep.png` (the empirical CDF of peak `|du/dt|` per
//! method); and [`merge`], which joins the directories of a sharded sweep.

use super::{run_seed, UNSAFE_BELOW};
use crate::output::{OutputError, Staging};
use crate::plot::{color, register_font, PlotError, FONT};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The files a sweep writes into its output directory (and the only ones it replaces there;
/// `sweep.png` not with `--no-plot`).
pub const SWEEP_FILES: [&str; 3] = ["sweep.csv", "sweep.json", "sweep.png"];

/// Which part of a sharded sweep a directory holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// 1-based shard number `i` of `--shard i/n`.
    pub index: u64,
    /// Number of shards `n`.
    pub count: u64,
    /// First run index of the shard.
    pub first_run: u64,
    /// One past its last run index.
    pub end_run: u64,
}

/// What a sweep was: `sweep.json`'s first keys, checked by [`merge`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    /// Scenario name.
    pub scenario: String,
    /// Where it came from (a path or `embedded:NAME`).
    pub origin: String,
    /// FNV-1a 64 of the scenario's TOML text, hexadecimal (shards of one sweep share it).
    pub scenario_hash: String,
    /// Runs in the whole sweep, `N`.
    pub runs: u64,
    /// The sweep's seed `S`.
    pub seed: u64,
    /// The part this directory holds (`null`: every run, unsharded or merged).
    pub shard: Option<ShardInfo>,
    /// The transition methods, in row order.
    pub switch: Vec<String>,
    /// The QP backend (`null`: the scenario's or the default).
    pub backend: Option<String>,
    /// The directories merged into this one (`cbf sweep --merge`; empty otherwise).
    #[serde(default)]
    pub merged_from: Vec<String>,
}

/// FNV-1a 64 of `text`, as 16 hexadecimal digits.
pub fn text_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `sweep.csv` in memory: the header and the rows' cells as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepTable {
    /// Column names.
    pub header: Vec<String>,
    /// One row per run and method.
    pub rows: Vec<Vec<String>>,
}

impl SweepTable {
    /// The table of `rows` (all of one scenario, so of one header); an empty header without rows.
    pub fn from_rows(rows: &[super::RunRow]) -> Self {
        Self {
            header: rows.first().map(super::RunRow::header).unwrap_or_default(),
            rows: rows.iter().map(super::RunRow::cells).collect(),
        }
    }

    /// Index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Writes the CSV (no cell needs quoting: numbers, words, task names).
    ///
    /// # Errors
    /// The writer's.
    pub fn write_csv(&self, w: &mut dyn Write) -> io::Result<()> {
        writeln!(w, "{}", self.header.join(","))?;
        for row in &self.rows {
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    }

    /// Reads a CSV of [`SweepTable::write_csv`].
    ///
    /// # Errors
    /// A message naming the line: an empty file, a row of the wrong width.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .filter(|l| !l.is_empty())
            .ok_or("empty file, no header")?
            .split(',')
            .map(str::to_owned)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row: Vec<String> = line.split(',').map(str::to_owned).collect();
            if row.len() != header.len() {
                return Err(format!(
                    "line {}: {} cells, the header has {}",
                    i + 2,
                    row.len(),
                    header.len()
                ));
            }
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    fn numbers(&self, col: usize, rows: &[&Vec<String>]) -> Vec<f64> {
        rows.iter()
            .map(|r| r[col].parse::<f64>().unwrap_or(f64::NAN))
            .collect()
    }
}

/// Nearest-rank quantiles of a set of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantiles {
    /// Median.
    pub p50: f64,
    /// 90th percentile.
    pub p90: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Quantiles {
    /// Of `values` (sorted in place; NaN sorts last); zeros for none.
    pub fn of(values: &mut [f64]) -> Self {
        if values.is_empty() {
            return Self {
                p50: 0.0,
                p90: 0.0,
                p99: 0.0,
                max: 0.0,
            };
        }
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let rank = |p: f64| values[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Self {
            p50: rank(0.5),
            p90: rank(0.9),
            p99: rank(0.99),
            max: values[n - 1],
        }
    }
}

/// `sweep.json`'s figures of one method.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct MethodStats {
    switch: String,
    runs: usize,
    runs_unsafe: usize,
    runs_non_optimal: usize,
    runs_chattering: usize,
    runs_limits_ok: usize,
    runs_franka_limits_ok: Option<usize>,
    peak_qddot: Quantiles,
    h_final_abs: std::collections::BTreeMap<String, Quantiles>,
    step_p50_us: Quantiles,
    step_p99_us: Quantiles,
    wall_s_total: f64,
}

#[derive(Debug, Clone, Serialize)]
struct SweepJson<'a> {
    #[serde(flatten)]
    meta: &'a SweepMeta,
    rows: usize,
    unsafe_below: f64,
    methods: Vec<MethodStats>,
}

fn stats(table: &SweepTable, switch: &str) -> MethodStats {
    let col = |name: &str| table.column(name);
    let rows: Vec<&Vec<String>> = match col("switch") {
        Some(c) => table.rows.iter().filter(|r| r[c] == switch).collect(),
        None => Vec::new(),
    };
    let count = |name: &str, pred: &dyn Fn(&str) -> bool| {
        col(name).map_or(0, |c| rows.iter().filter(|r| pred(&r[c])).count())
    };
    let safety: Vec<usize> = table
        .header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("h_min."))
        .map(|(i, _)| i)
        .collect();
    let runs_unsafe = rows
        .iter()
        .filter(|r| {
            safety.iter().any(|&c| {
                let h = r[c].parse::<f64>().unwrap_or(f64::NAN);
                h.is_nan() || h < UNSAFE_BELOW
            })
        })
        .count();
    let quant = |name: &str, abs: bool| {
        let mut v = col(name).map_or_else(Vec::new, |c| table.numbers(c, &rows));
        if abs {
            v.iter_mut().for_each(|x| *x = x.abs());
        }
        Quantiles::of(&mut v)
    };
    let h_final_abs = table
        .header
        .iter()
        .filter_map(|h| h.strip_prefix("h_final."))
        .map(|task| (task.to_owned(), quant(&format!("h_final.{task}"), true)))
        .collect();
    let franka_known =
        col("franka_limits_ok").is_some_and(|c| rows.iter().all(|r| !r[c].is_empty()));
    MethodStats {
        switch: switch.to_owned(),
        runs: rows.len(),
        runs_unsafe,
        runs_non_optimal: count("non_optimal_steps", &|s| s != "0"),
        runs_chattering: count("chattering", &|s| s == "true"),
        runs_limits_ok: count("limits_ok", &|s| s == "true"),
        runs_franka_limits_ok: franka_known.then(|| count("franka_limits_ok", &|s| s == "true")),
        peak_qddot: quant("peak_qddot", false),
        h_final_abs,
        step_p50_us: quant("step_p50_us", false),
        step_p99_us: quant("step_p99_us", false),
        wall_s_total: col("wall_s").map_or(0.0, |c| table.numbers(c, &rows).iter().sum()),
    }
}

/// `sweep.json`'s text.
///
/// # Errors
/// serde_json's (none in practice).
pub fn sweep_json(meta: &SweepMeta, table: &SweepTable) -> serde_json::Result<String> {
    let doc = SweepJson {
        meta,
        rows: table.rows.len(),
        unsafe_below: UNSAFE_BELOW,
        methods: meta.switch.iter().map(|s| stats(table, s)).collect(),
    };
    let mut text = serde_json::to_string_pretty(&doc)?;
    text.push('\n');
    Ok(text)
}

/// A sweep's files could not be produced.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StageError {
    /// A file or directory.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The plot.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Stages `sweep.csv`, `sweep.json` and (with `plot`) `sweep.png` in `dir` (made ready by
/// [`Staging::prepare_dir`]); [`Staging::commit`] puts them in place.
///
/// # Errors
/// [`StageError`] naming the file.
pub fn stage_sweep(
    staging: &mut Staging,
    dir: &Path,
    meta: &SweepMeta,
    table: &SweepTable,
    plot: bool,
) -> Result<(), StageError> {
    let [csv, json, png] = SWEEP_FILES.map(|f| dir.join(f));
    staging.write(&csv, |w| table.write_csv(w))?;
    let text = sweep_json(meta, table).map_err(|e| OutputError {
        path: json.clone(),
        source: e.into(),
    })?;
    staging.write(&json, |w| w.write_all(text.as_bytes()))?;
    if plot {
        let temp = staging.create_path(&png)?;
        draw_cdf(&temp, meta, table).map_err(|message| PlotError {
            path: png.clone(),
            message,
        })?;
    }
    Ok(())
}

/// Size of sweep.png, pixels.
pub const PLOT_SIZE: (u32, u32) = (1200, 760);

/// The empirical CDF of peak `|du/dt|` per method, log x axis.
fn draw_cdf(path: &Path, meta: &SweepMeta, table: &SweepTable) -> Result<(), String> {
    register_font();
    let (Some(sc), Some(pc)) = (table.column("switch"), table.column("peak_qddot")) else {
        return Err("the table has no switch or peak_qddot column".into());
    };
    const FLOOR: f64 = 1e-3;
    let curves: Vec<(String, Vec<f64>)> = meta
        .switch
        .iter()
        .map(|s| {
            let mut v: Vec<f64> = table
                .rows
                .iter()
                .filter(|r| &r[sc] == s)
                .filter_map(|r| r[pc].parse::<f64>().ok())
                .map(|x| x.max(FLOOR))
                .collect();
            v.sort_by(f64::total_cmp);
            (s.clone(), v)
        })
        .collect();
    let all = curves.iter().flat_map(|(_, v)| v.iter().copied());
    let (lo, hi) = all.fold((f64::INFINITY, 0.0_f64), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    let (lo, hi) = if lo.is_finite() && hi > 0.0 {
        (lo / 1.5, (hi * 1.5).max(lo * 3.0))
    } else {
        (FLOOR, 1.0)
    };
    let root = BitMapBackend::new(path, PLOT_SIZE).into_drawing_area();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let shard = meta
        .shard
        .map_or_else(String::new, |s| format!(", shard {}/{}", s.index, s.count));
    let caption = format!(
        "{}: peak |du/dt| of {} runs per method (seed {}{shard})",
        meta.scenario,
        curves.first().map_or(0, |c| c.1.len()),
        meta.seed
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (FONT, 24))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(70)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.02)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("peak |du/dt| over the run and the joints (rad/s^2, log scale)")
        .y_desc("fraction of runs with a smaller peak")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(BLACK.mix(0.06))
        .draw()
        .map_err(e)?;
    for (i, (name, v)) in curves.iter().enumerate() {
        let n = v.len().max(1) as f64;
        let mut points = Vec::with_capacity(2 * v.len());
        for (k, &x) in v.iter().enumerate() {
            points.push((x, k as f64 / n));
            points.push((x, (k + 1) as f64 / n));
        }
        let style = color(i).stroke_width(3);
        let median = v.get(v.len().saturating_sub(1) / 2).copied().unwrap_or(0.0);
        chart
            .draw_series(LineSeries::new(points, style))
            .map_err(e)?
            .label(format!("{name} (median {median:.3} rad/s^2)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 18))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(e)?;
    root.present().map_err(|e| e.to_string())
}

/// Why directories cannot be merged (or read): one line naming the directory or file.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct MergeError {
    /// The directory or file at fault.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// Reads a sweep directory's `sweep.json` (its [`SweepMeta`]) and `sweep.csv`.
///
/// # Errors
/// [`MergeError`] naming the file: missing, unreadable, not a sweep's.
pub fn read_dir(dir: &Path) -> Result<(SweepMeta, SweepTable), MergeError> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).map_err(|e| MergeError {
            message: e.to_string(),
            path,
        })
    };
    let json = read("sweep.json")?;
    let meta: SweepMeta = serde_json::from_str(&json).map_err(|e| MergeError {
        path: dir.join("sweep.json"),
        message: format!("not a sweep's sweep.json: {e}"),
    })?;
    let table = SweepTable::parse(&read("sweep.csv")?).map_err(|message| MergeError {
        path: dir.join("sweep.csv"),
        message,
    })?;
    Ok((meta, table))
}

/// Joins the shards in `dirs` into one sweep: the same scenario (hash), seed, `N`, methods and
/// header in every one, each `(run, switch)` exactly once, every run of `0..N` present for every
/// method, each row's seed that of its run. The rows come out in run, then method order.
///
/// # Errors
/// [`MergeError`] naming the directory at fault and what differs, is repeated or is missing.
pub fn merge(dirs: &[PathBuf]) -> Result<(SweepMeta, SweepTable), MergeError> {
    let Some(first) = dirs.first() else {
        return Err(MergeError {
            path: PathBuf::from("--merge"),
            message: "no directory given".into(),
        });
    };
    let (mut meta, mut table) = read_dir(first)?;
    let bad = |dir: &Path, message: String| MergeError {
        path: dir.to_owned(),
        message,
    };
    for dir in &dirs[1..] {
        let (m, t) = read_dir(dir)?;
        let differs = |what: &str, a: &dyn std::fmt::Debug, b: &dyn std::fmt::Debug| {
            bad(
                dir,
                format!("{what} {b:?} differs from {}'s {a:?}", first.display()),
            )
        };
        if m.scenario_hash != meta.scenario_hash || m.scenario != meta.scenario {
            return Err(differs(
                "scenario",
                &(&meta.scenario, &meta.scenario_hash),
                &(&m.scenario, &m.scenario_hash),
            ));
        }
        if m.seed != meta.seed {
            return Err(differs("seed", &meta.seed, &m.seed));
        }
        if m.runs != meta.runs {
            return Err(differs("runs", &meta.runs, &m.runs));
        }
        if m.switch != meta.switch {
            return Err(differs("switch", &meta.switch, &m.switch));
        }
        if m.backend != meta.backend {
            return Err(differs("backend", &meta.backend, &m.backend));
        }
        if t.header != table.header {
            return Err(bad(
                &dir.join("sweep.csv"),
                format!(
                    "its header differs from {}'s",
                    first.join("sweep.csv").display()
                ),
            ));
        }
        table.rows.extend(t.rows);
    }
    let (Some(rc), Some(sc), Some(seedc)) = (
        table.column("run"),
        table.column("switch"),
        table.column("seed"),
    ) else {
        return Err(bad(
            &first.join("sweep.csv"),
            "no run, seed or switch column".into(),
        ));
    };
    let methods = meta.switch.len();
    let mut keyed = Vec::with_capacity(table.rows.len());
    for row in table.rows {
        let run: u64 = row[rc].parse().map_err(|_| {
            bad(
                Path::new("--merge"),
                format!("run index '{}' is not a number", row[rc]),
            )
        })?;
        let method = meta
            .switch
            .iter()
            .position(|s| *s == row[sc])
            .ok_or_else(|| {
                bad(
                    Path::new("--merge"),
                    format!("run {run}: switch '{}' is not one of the sweep's", row[sc]),
                )
            })?;
        if run >= meta.runs {
            return Err(bad(
                Path::new("--merge"),
                format!("run {run} is beyond the sweep's {} runs", meta.runs),
            ));
        }
        if row[seedc] != run_seed(meta.seed, run).to_string() {
            return Err(bad(
                Path::new("--merge"),
                format!(
                    "run {run}: seed {} is not that of seed {} run {run}",
                    row[seedc], meta.seed
                ),
            ));
        }
        keyed.push(((run, method), row));
    }
    keyed.sort_by_key(|(k, _)| *k);
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            let (run, m) = w[0].0;
            return Err(bad(
                Path::new("--merge"),
                format!("run {run} ({}) is in more than one shard", meta.switch[m]),
            ));
        }
    }
    let expected = meta.runs as usize * methods;
    if keyed.len() != expected {
        let mut next = (0u64, 0usize);
        for (k, _) in &keyed {
            if *k != next {
                break;
            }
            next = if next.1 + 1 == methods {
                (next.0 + 1, 0)
            } else {
                (next.0, next.1 + 1)
            };
        }
        return Err(bad(
            Path::new("--merge"),
            format!(
                "the shards hold {} of the {expected} rows: run {} ({}) is missing",
                keyed.len(),
                next.0,
                meta.switch[next.1]
            ),
        ));
    }
    meta.shard = None;
    meta.merged_from = dirs.iter().map(|d| d.display().to_string()).collect();
    let table = SweepTable {
        header: table.header,
        rows: keyed.into_iter().map(|(_, r)| r).collect(),
    };
    Ok((meta, table))
}
