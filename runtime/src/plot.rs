//! Time-series plots to PNG and SVG, with an embedded font.
//!
//! A [`Figure`] is a title, an x-axis label and one or more stacked
//! [`Panel`]s, each with its own y label, legend and named [`Series`].
//! [`Figure::save`] draws it through plotters to both a PNG and an SVG.
//! Text uses DejaVu Sans compiled into the binary (from the `dejavu` crate),
//! registered with plotters once, so nothing depends on system fonts. Files
//! are written to a temporary name beside the target and renamed into place,
//! and every failure is an error value, never a panic.
//!
//! ```no_run
//! use lagrangian_runtime::plot::{Figure, Panel, Series};
//!
//! let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
//! let x: Vec<f64> = t.iter().map(|t| t.sin()).collect();
//! Figure::new("Brick-rod")
//!     .x_label("t [s]")
//!     .panel(Panel::new("Brick").y_label("x [m]").series(Series::new("x", t.clone(), x)))
//!     .save("out.png", "out.svg")
//!     .unwrap();
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::csv::create_temp;

/// Why a figure could not be drawn or saved.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure has nothing to draw.
    #[error("figure `{title}` has no panels")]
    NoPanels {
        /// The figure's title.
        title: String,
    },
    /// A series has different numbers of x and y values.
    #[error("series `{series}` has {x} x values but {y} y values")]
    LengthMismatch {
        /// The series name.
        series: String,
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// The figure is too small to draw.
    #[error("figure size {width}×{height} is too small (at least 64×64 per panel)")]
    TooSmall {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// The embedded font could not be registered with plotters.
    #[error("embedded DejaVu Sans font could not be registered")]
    Font,
    /// Plotters reported an error while drawing.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// Plotters' message.
        message: String,
    },
    /// Creating, writing or renaming the file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The temporary file could not be created.
    #[error(transparent)]
    Create(#[from] crate::csv::CsvError),
}

/// A named curve y(x).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Abscissae (usually times).
    pub x: Vec<f64>,
    /// Ordinates; non-finite points are skipped when drawing.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from x and y values of equal length.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
        }
    }
}

/// One chart: a title, a y-axis label, a legend and its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel caption.
    pub title: String,
    /// Y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

impl Panel {
    /// An empty panel with a caption.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Sets the y-axis label.
    pub fn y_label(mut self, label: impl Into<String>) -> Self {
        self.y_label = label.into();
        self
    }

    /// Adds a curve.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
}

/// Stacked panels sharing an x-axis label.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above all panels.
    pub title: String,
    /// X-axis label of every panel.
    pub x_label: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels (default 1200).
    pub width: u32,
    /// Height in pixels of each panel (default 360); the title adds 50.
    pub panel_height: u32,
}

/// Distinct line colours (Tableau 10), cycled over a panel's series.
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

/// Height of the figure title band, pixels.
const TITLE_HEIGHT: u32 = 50;

/// Registers the embedded DejaVu Sans with plotters once per process, under
/// the families plotters' defaults ask for.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let regular = dejavu::sans::regular();
        let bold = dejavu::sans::bold();
        ["sans-serif", "serif", "monospace"].iter().all(|family| {
            plotters::style::register_font(family, FontStyle::Normal, regular).is_ok()
                && plotters::style::register_font(family, FontStyle::Bold, bold).is_ok()
        })
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Finite min and max of `values`, widened so the range is never empty.
fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let margin = if span > 1e-300 * lo.abs().max(hi.abs()).max(1.0) {
        span * pad
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - margin, hi + margin)
}

/// At most this many labelled ticks on an axis (plotters' default too).
const MAX_TICKS: usize = 10;

/// Labels in fixed notation for axes whose largest tick has a decimal
/// exponent in this range (10⁻³ ≤ |x| < 10⁶); others share one power of ten.
const FIXED_EXPONENTS: std::ops::RangeInclusive<i32> = -3..=5;

/// The ticks of an axis over [lo, hi]: every multiple of a step s·10^e
/// (s = 1, 2 or 5, the smallest giving at most `max` ticks), the minor
/// ticks between them, and one label format for all of them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ticks {
    /// The labelled ticks, ascending.
    pub(crate) values: Vec<f64>,
    /// The light grid lines: a fifth of the step (a quarter for s = 2).
    pub(crate) minor: Vec<f64>,
    format: TickFormat,
}

/// How every label of one axis is written.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TickFormat {
    /// `{:.decimals}`.
    Fixed { decimals: usize },
    /// The mantissa x / 10^exponent with `decimals`, then `e{exponent}`.
    Scientific { exponent: i32, decimals: usize },
}

/// k·s·10^e, as the double nearest the decimal when 10^|e| is exact
/// (|e| ≤ 22), so that 3 × 0.1 is 0.3 and not 0.30000000000000004.
fn decimal(k: f64, s: f64, e: i32) -> f64 {
    let v = if e < 0 {
        (k * s) / 10f64.powi(-e)
    } else {
        (k * s) * 10f64.powi(e)
    };
    // No `-0`.
    v + 0.0
}

/// The multiples of s·10^e within [lo, hi].
fn multiples(lo: f64, hi: f64, s: f64, e: i32) -> Vec<f64> {
    let step = s * 10f64.powi(e);
    // A multiple within a billionth of a step of an end is on it: lo / step
    // may round to just above an integer.
    let slack = 1e-9;
    let (first, last) = ((lo / step - slack).ceil(), (hi / step + slack).floor());
    if !(first.is_finite() && last.is_finite()) || last - first > 1e4 {
        return Vec::new();
    }
    let mut k = first;
    let mut out = Vec::new();
    while k <= last {
        out.push(decimal(k, s, e));
        k += 1.0;
    }
    out
}

impl Ticks {
    /// The ticks of [lo, hi] (finite, lo < hi), at most `max` (≥ 2) of them.
    pub(crate) fn new(lo: f64, hi: f64, max: usize) -> Self {
        let span = hi - lo;
        let smallest = span / (max.max(2) - 1) as f64;
        let e0 = smallest.log10().floor() as i32;
        let (s, e) = [
            (1.0, e0),
            (2.0, e0),
            (5.0, e0),
            (1.0, e0 + 1),
            (2.0, e0 + 1),
        ]
        .into_iter()
        .find(|&(s, e)| s * 10f64.powi(e) >= smallest)
        .unwrap_or((5.0, e0 + 1));
        // A step too fine for the offset of the range (|lo| / step past 2^53)
        // leaves no representable multiples: label the two ends instead.
        let values = match multiples(lo, hi, s, e) {
            v if v.len() >= 2 => v,
            _ => vec![lo, hi],
        };
        let (minor_s, minor_e) = match s as u8 {
            1 => (2.0, e - 1),
            2 => (5.0, e - 1),
            _ => (1.0, e),
        };
        let minor = multiples(lo, hi, minor_s, minor_e);
        let largest = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let magnitude = largest.log10().floor() as i32;
        let decimals = |from: i32| usize::try_from(from - e).unwrap_or(0).min(16);
        let format = if largest == 0.0 || FIXED_EXPONENTS.contains(&magnitude) {
            TickFormat::Fixed {
                decimals: decimals(0),
            }
        } else {
            TickFormat::Scientific {
                exponent: magnitude,
                decimals: decimals(magnitude),
            }
        };
        Self {
            values,
            minor,
            format,
        }
    }

    /// The label of a tick value.
    pub(crate) fn label(&self, v: f64) -> String {
        if v == 0.0 {
            return "0".into();
        }
        match self.format {
            TickFormat::Fixed { decimals } => format!("{v:.decimals$}"),
            TickFormat::Scientific { exponent, decimals } => {
                let mantissa = v / 10f64.powi(exponent);
                format!("{mantissa:.decimals$}e{exponent}")
            }
        }
    }

    /// The labels of the ticks, in order.
    #[cfg(test)]
    fn labels(&self) -> Vec<String> {
        self.values.iter().map(|&v| self.label(v)).collect()
    }
}

/// An f64 axis whose ticks are [`Ticks`]: plotters maps the values, we
/// choose where the ticks go (plotters' own rounding degrades for spans below
/// `f64::EPSILON`, leaving ticks at unround values) and label them.
struct Axis {
    coord: RangedCoordf64,
    ticks: Ticks,
}

impl Axis {
    fn new(lo: f64, hi: f64, max: usize) -> Self {
        Self {
            coord: (lo..hi).into(),
            ticks: Ticks::new(lo, hi, max),
        }
    }
}

impl Ranged for Axis {
    // The labels are formatted by the mesh's formatters, from `ticks`.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.coord.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.minor.clone()
        } else {
            self.ticks.values.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.coord.range()
    }
}

fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = root
        .titled(
            &figure.title,
            ("sans-serif", 30).into_font().style(FontStyle::Bold),
        )
        .map_err(|e| e.to_string())?;
    let areas = body.split_evenly((figure.panels.len(), 1));
    for (panel, area) in figure.panels.iter().zip(areas) {
        let x = range(panel.series.iter().flat_map(|s| s.x.iter().copied()), 0.0);
        let y = range(panel.series.iter().flat_map(|s| s.y.iter().copied()), 0.05);
        let (x_axis, y_axis) = (
            Axis::new(x.0, x.1, MAX_TICKS),
            Axis::new(y.0, y.1, MAX_TICKS),
        );
        let (x_ticks, y_ticks) = (x_axis.ticks.clone(), y_axis.ticks.clone());
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_axis, y_axis)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| x_ticks.label(*v))
            .y_label_formatter(&|v| y_ticks.label(*v))
            .x_desc(&figure.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, series) in panel.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let points = series
                .x
                .iter()
                .zip(&series.y)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(&a, &b)| (a, b));
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(series.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        if !panel.series.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 15))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Runs `draw`, turning a panic inside plotters into an error message.
fn guarded(draw: impl FnOnce() -> Result<(), String>) -> Result<(), String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(draw)).unwrap_or_else(|panic| {
        let message = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Err(format!("plotters panicked: {message}"))
    })
}

fn rename_into_place(temp: &Path, path: &Path) -> Result<(), PlotError> {
    std::fs::rename(temp, path).map_err(|source| {
        let _ = std::fs::remove_file(temp);
        PlotError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

impl Figure {
    /// An empty figure with a title and the default size.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "t [s]".into(),
            panels: Vec::new(),
            width: 1200,
            panel_height: 360,
        }
    }

    /// Sets the x-axis label (default `t [s]`).
    pub fn x_label(mut self, label: impl Into<String>) -> Self {
        self.x_label = label.into();
        self
    }

    /// Adds a panel below the others.
    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Sets the width and the height of each panel, in pixels.
    pub fn size(mut self, width: u32, panel_height: u32) -> Self {
        self.width = width;
        self.panel_height = panel_height;
        self
    }

    /// Total size in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        let n = u32::try_from(self.panels.len()).unwrap_or(u32::MAX);
        (
            self.width,
            TITLE_HEIGHT.saturating_add(self.panel_height.saturating_mul(n)),
        )
    }

    fn validate(&self) -> Result<(), PlotError> {
        if self.panels.is_empty() {
            return Err(PlotError::NoPanels {
                title: self.title.clone(),
            });
        }
        if self.width < 64 || self.panel_height < 64 {
            let (width, height) = self.dimensions();
            return Err(PlotError::TooSmall { width, height });
        }
        for s in self.panels.iter().flat_map(|p| &p.series) {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    series: s.name.clone(),
                    x: s.x.len(),
                    y: s.y.len(),
                });
            }
        }
        ensure_font()
    }

    /// Draws the figure to `png` and `svg`.
    pub fn save(&self, png: impl AsRef<Path>, svg: impl AsRef<Path>) -> Result<(), PlotError> {
        self.save_png(png)?;
        self.save_svg(svg)
    }

    /// Draws the figure to a PNG file (written to a temporary file, then renamed).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        self.validate()?;
        // The image encoder picks the format from the extension: keep `.png`.
        let (file, temp) = create_temp(path, ".png")?;
        drop(file);
        let size = self.dimensions();
        let drawn = guarded(|| render(&BitMapBackend::new(&temp, size).into_drawing_area(), self));
        if let Err(message) = drawn {
            let _ = std::fs::remove_file(&temp);
            return Err(PlotError::Draw {
                path: path.to_path_buf(),
                message,
            });
        }
        rename_into_place(&temp, path)
    }

    /// Draws the figure to an SVG file (written to a temporary file, then renamed).
    pub fn save_svg(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        self.validate()?;
        let mut text = String::new();
        let size = self.dimensions();
        guarded(|| {
            render(
                &SVGBackend::with_string(&mut text, size).into_drawing_area(),
                self,
            )
        })
        .map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })?;
        let (mut file, temp) = create_temp(path, ".svg")?;
        let written = file
            .write_all(text.as_bytes())
            .and_then(|()| file.sync_all());
        drop(file);
        if let Err(source) = written {
            let _ = std::fs::remove_file(&temp);
            return Err(PlotError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
        rename_into_place(&temp, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The labels of the ticks of [lo, hi], at most ten.
    fn labels(lo: f64, hi: f64) -> Vec<String> {
        Ticks::new(lo, hi, MAX_TICKS).labels()
    }

    #[test]
    fn round_off_level_values_get_distinct_labels() {
        // An energy balance between −1.3e-12 and 1.6e-12: plotters' own
        // format printed `-0.0` and `0.0` at every tick.
        assert_eq!(
            labels(-1.3e-12, 1.6e-12),
            ["-1.0e-12", "-0.5e-12", "0", "0.5e-12", "1.0e-12", "1.5e-12"]
        );
        assert_eq!(
            labels(2.05e-9, 2.31e-9),
            [
                "2.05e-9", "2.10e-9", "2.15e-9", "2.20e-9", "2.25e-9", "2.30e-9"
            ]
        );
    }

    #[test]
    fn ordinary_ranges_get_the_decimals_their_step_needs() {
        assert_eq!(labels(0.0, 2.0), ["0", "0.5", "1.0", "1.5", "2.0"]);
        assert_eq!(labels(-3.2, 3.2), ["-3", "-2", "-1", "0", "1", "2", "3"]);
        assert_eq!(labels(0.0, 30.0), ["0", "5", "10", "15", "20", "25", "30"]);
        assert_eq!(labels(0.0011, 0.0042)[..2], ["0.0015", "0.0020"]);
        assert_eq!(
            labels(0.0, 2.5e7),
            ["0", "0.5e7", "1.0e7", "1.5e7", "2.0e7", "2.5e7"]
        );
        // A narrow window far from zero.
        assert_eq!(
            labels(1.0, 1.0 + 4e-9)[..2],
            ["1.0000000000", "1.0000000005"]
        );
    }

    /// Over ranges of every magnitude and offset: 2 to 10 ticks, labels all
    /// distinct, each reading back as its tick to within a millionth of the
    /// step (the decimals written are enough to tell the ticks apart).
    #[test]
    fn labels_are_distinct_and_read_back_as_the_ticks() {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            // xorshift64*: a fixed stream, so the test is deterministic.
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            (x.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20_000 {
            let span = 10f64.powf(-15.0 + 23.0 * uniform());
            let offset = span * 10f64.powf(-2.0 + 6.0 * uniform()) * (uniform() - 0.5);
            let (lo, hi) = (offset, offset + span);
            let ticks = Ticks::new(lo, hi, MAX_TICKS);
            let labels = ticks.labels();
            assert!(
                (2..=MAX_TICKS).contains(&labels.len()),
                "[{lo:e}, {hi:e}]: {labels:?}"
            );
            let step = ticks.values[1] - ticks.values[0];
            for (label, &v) in labels.iter().zip(&ticks.values) {
                let read: f64 = label.parse().unwrap();
                assert!(
                    (read - v).abs() <= 1e-6 * step,
                    "[{lo:e}, {hi:e}]: {label} for {v:e}"
                );
            }
            let mut sorted = labels.clone();
            sorted.dedup();
            assert_eq!(sorted.len(), labels.len(), "[{lo:e}, {hi:e}]: {labels:?}");
        }
    }
}
