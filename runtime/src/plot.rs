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
    Create(#[from] crate::CsvError),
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
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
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
