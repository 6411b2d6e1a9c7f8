//! The paper's Fig. 3 for a run, as PNG and SVG, against time with a vertical line at every event:
//! `h` of every task (top, linear as in the paper); the soft tasks' `|h|` on a log scale (the
//! priority effect spans orders of magnitude that a linear axis flattens); the joint velocities;
//! the slacks (bottom).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary, so plots render on a machine
//! without any font installed. Long runs are thinned to at most [`MAX_POINTS`] points per curve by
//! keeping each bucket's minimum and maximum, so spikes stay visible.

use crate::trace::Trace;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Points kept per curve (each bucket contributes its minimum and maximum).
pub const MAX_POINTS: usize = 4000;

/// Smallest `|h|` shown on the log panel (an `h` of exactly 0 is drawn there).
const LOG_FLOOR: f64 = 1e-12;

pub(crate) const FONT: &str = "sans-serif";
static DEJAVU: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// A figure that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw '{}': {message}", path.display())]
pub struct PlotError {
    /// The image file.
    pub path: PathBuf,
    /// The drawing backend's description.
    pub message: String,
}

/// One curve: a legend label, a colour index and its points.
struct Series {
    label: String,
    color: usize,
    points: Vec<(f64, f64)>,
}

/// One panel: a title, a y-axis description and its curves.
struct Panel {
    title: String,
    y_desc: &'static str,
    series: Vec<Series>,
    /// The y values are `log10` of the quantity: ticks are labelled `10^y`.
    log10: bool,
}

/// What the figure shows.
pub struct Figure {
    title: String,
    duration: f64,
    events: Vec<(f64, String)>,
    panels: Vec<Panel>,
}

impl Figure {
    /// Builds the three panels from a trace. `units[m]` is the unit of task `m`'s `h`;
    /// `soft[m]` says whether it has a slack; `events` are `(t, label)` pairs.
    pub fn from_trace(
        title: &str,
        trace: &Trace,
        units: &[&str],
        soft: &[bool],
        events: Vec<(f64, String)>,
    ) -> Self {
        let steps = trace.len();
        let duration = if steps > 0 { trace.t(steps - 1) } else { 0.0 };
        let names = trace.task_names();
        let curve = |label: String, color: usize, value: &dyn Fn(usize) -> f64| Series {
            label,
            color,
            points: thin(steps, |k| (trace.t(k), value(k))),
        };
        let h = names
            .iter()
            .enumerate()
            .map(|(m, n)| curve(format!("h_{n} ({})", units[m]), m, &|k| trace.h(k)[m]))
            .collect();
        let soft_tasks = || names.iter().enumerate().filter(|(m, _)| soft[*m]);
        let log_h = soft_tasks()
            .map(|(m, n)| {
                curve(format!("|h_{n}|"), m, &|k| {
                    trace.h(k)[m].abs().max(LOG_FLOOR).log10()
                })
            })
            .collect();
        let u = (0..trace.n_joints())
            .map(|j| curve(format!("u{j}"), j, &|k| trace.u(k)[j]))
            .collect();
        let delta = soft_tasks()
            .map(|(m, n)| curve(format!("delta_{n}"), m, &|k| trace.delta(k)[m]))
            .collect();
        let panel = |title: &str, y_desc, series, log10| Panel {
            title: title.to_owned(),
            y_desc,
            series,
            log10,
        };
        Self {
            title: title.to_owned(),
            duration,
            events,
            panels: vec![
                panel("task barrier functions h", "h (task units)", h, false),
                panel(
                    "soft tasks: distance to their set, |h| (log scale)",
                    "|h| (task units)",
                    log_h,
                    true,
                ),
                panel("commanded joint velocities", "u (rad/s)", u, false),
                panel("slack variables", "delta (task units/s)", delta, false),
            ],
        }
    }

    /// Writes a PNG of `width x height` pixels.
    ///
    /// # Errors
    /// The backend's errors (an unwritable file, for instance).
    pub fn write_png(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        register_font();
        let root = BitMapBackend::new(path, size).into_drawing_area();
        self.draw(&root)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|message| PlotError {
                path: path.to_owned(),
                message,
            })
    }

    /// Writes an SVG of `width x height` user units.
    ///
    /// # Errors
    /// The backend's errors.
    pub fn write_svg(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        register_font();
        let root = SVGBackend::new(path, size).into_drawing_area();
        self.draw(&root)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|message| PlotError {
                path: path.to_owned(),
                message,
            })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let (title_area, body) = root.split_vertically(40);
        title_area
            .draw_text(
                &self.title,
                &(FONT, 22).into_text_style(&title_area).color(&BLACK),
                (12, 10),
            )
            .map_err(err)?;
        let panels = body.split_evenly((self.panels.len(), 1));
        for (panel, area) in self.panels.iter().zip(panels.iter()) {
            let (width, _) = area.dim_in_pixel();
            let (plot_area, legend_area) = area.split_horizontally(width.saturating_sub(190));
            self.draw_panel(panel, &plot_area).map_err(err)?;
            draw_legend(panel, &legend_area).map_err(err)?;
        }
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        panel: &Panel,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (y0, y1) = y_range(&panel.series);
        let x1 = if self.duration > 0.0 {
            self.duration
        } else {
            1.0
        };
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(&panel.title, (FONT, 17))
            .x_label_area_size(38)
            .y_label_area_size(72)
            .build_cartesian_2d(0.0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc(panel.y_desc)
            .y_label_formatter(&|y: &f64| {
                if panel.log10 {
                    format!("{:.0e}", 10f64.powf(*y))
                } else {
                    tick_label(*y, y1 - y0)
                }
            })
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        for (t, _) in &self.events {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(*t, y0), (*t, y1)],
                BLACK.mix(0.45).stroke_width(1),
            )))?;
        }
        for s in &panel.series {
            chart.draw_series(LineSeries::new(
                s.points.iter().copied(),
                color(s.color).stroke_width(2),
            ))?;
        }
        Ok(())
    }
}

fn draw_legend<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = (FONT, 13).into_text_style(area).color(&BLACK);
    for (i, s) in panel.series.iter().enumerate() {
        let y = 40 + 20 * i as i32;
        area.draw(&PathElement::new(
            vec![(6, y + 7), (30, y + 7)],
            color(s.color).stroke_width(3),
        ))?;
        area.draw_text(&s.label, &style, (36, y))?;
    }
    Ok(())
}

/// A short label for a tick at `y` on an axis spanning `span`: four significant decimals, no
/// float noise (a tick within `1e-9 span` of zero, which the axis's steps put at `-2.8e-17`
/// rather than 0, is labelled `0`).
fn tick_label(y: f64, span: f64) -> String {
    let y = if y.abs() <= 1e-9 * span.abs() { 0.0 } else { y };
    if y != 0.0 && y.abs() < 1e-3 {
        return format!("{y:.1e}");
    }
    let text = format!("{y:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

pub(crate) fn color(i: usize) -> RGBColor {
    const COLORS: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    COLORS[i % COLORS.len()]
}

/// The data's range padded by 6 % (so no curve touches the frame), or [-1, 1] without data.
fn y_range(series: &[Series]) -> (f64, f64) {
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * (1.0 + hi.abs().max(lo.abs())));
    (lo - 0.06 * span, hi + 0.06 * span)
}

/// At most [`MAX_POINTS`] points of `point(0..n)`: every point if few, else each bucket's
/// minimum and maximum in time order.
fn thin(n: usize, point: impl Fn(usize) -> (f64, f64)) -> Vec<(f64, f64)> {
    if n <= MAX_POINTS {
        return (0..n).map(point).collect();
    }
    let buckets = MAX_POINTS / 2;
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for b in 0..buckets {
        let (start, end) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            if point(k).1 < point(lo).1 {
                lo = k;
            }
            if point(k).1 > point(hi).1 {
                hi = k;
            }
        }
        let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(point(first));
        if second != first {
            out.push(point(second));
        }
    }
    if out.last().map(|p| p.0) != Some(point(n - 1).0) {
        out.push(point(n - 1));
    }
    out
}

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is a valid TrueType file; a failure would only mean text is skipped.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_extremes_and_the_last_point() {
        let n = 100_000;
        let spike = 54_321;
        let pts = thin(n, |k| {
            (
                k as f64,
                if k == spike {
                    10.0
                } else {
                    (k as f64 * 1e-3).sin()
                },
            )
        });
        assert!(pts.len() <= MAX_POINTS + 1);
        assert!(pts.contains(&(spike as f64, 10.0)), "the spike survives");
        assert_eq!(pts.last().map(|p| p.0), Some((n - 1) as f64));
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "time order");
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.6000000000000001, 1.0), "0.6");
        assert_eq!(tick_label(-0.2, 1.0), "-0.2");
        assert_eq!(tick_label(0.0, 1.0), "0");
        assert_eq!(tick_label(2.5e-5, 1e-4), "2.5e-5");
        assert_eq!(tick_label(15.0, 30.0), "15");
        // The axis's own step noise at zero.
        assert_eq!(tick_label(-2.8e-17, 0.5), "0");
        assert_eq!(tick_label(-5.6e-17, 1.0), "0");
    }

    #[test]
    fn range_holds_every_point() {
        let s = [Series {
            label: "a".into(),
            color: 0,
            points: vec![(0.0, -2.0), (1.0, 3.0)],
        }];
        let (lo, hi) = y_range(&s);
        assert!(lo < -2.0 && hi > 3.0);
    }
}
