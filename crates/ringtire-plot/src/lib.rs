//! Plotting helpers for ringtire: one small data model ([`Chart`], [`Series`]) rendered to both PNG
//! and SVG with [plotters].
//!
//! The PNG text uses DejaVu Sans embedded from the `dejavu` crate (no system font lookup), so the
//! output is identical on a headless CI machine. Units belong in the axis labels (e.g.
//! `"frequency [Hz]"`); this crate never guesses them.
//!
//! ```no_run
//! use ringtire_plot::{Chart, Series, Style, save};
//! let chart = Chart {
//!     title: "GL073A, 0.8 MPa".into(),
//!     x_label: "circumferential order n [-]".into(),
//!     y_label: "frequency [Hz]".into(),
//!     series: vec![Series::new("family 1", vec![(1.0, 54.6), (2.0, 82.0)], Style::LineAndPoints)],
//!     ..Chart::default()
//! };
//! let files = save(&chart, std::path::Path::new("out/modes")).unwrap(); // out/modes.png, out/modes.svg
//! ```

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Style {
    /// Polyline through the points in the given order.
    #[default]
    Line,
    /// Markers only (e.g. stabilisation diagram poles, measured frequencies).
    Points,
    /// Polyline with a marker on every point.
    LineAndPoints,
}

/// One data series: `points` are `(x, y)` in the units of the chart's axis labels.
///
/// Non-finite points are skipped; on a `log_y` chart points with `y <= 0` are skipped too.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
        }
    }
}

/// A 2-D chart. Axis ranges are taken from the data (with 5 % padding; decades on a log axis).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chart {
    pub title: String,
    /// Axis label, with the unit in brackets, e.g. `"time [s]"`.
    pub x_label: String,
    pub y_label: String,
    /// Logarithmic y axis (e.g. FRF magnitude).
    pub log_y: bool,
    pub series: Vec<Series>,
    /// Vertical marker lines at x (e.g. modal frequencies on an FRF), with a short text label.
    pub vlines: Vec<(f64, String)>,
}

impl Chart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// Plotting failure; every variant names the file or chart concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("chart '{title}': no finite data point to plot{hint}")]
    NoData { title: String, hint: &'static str },
    #[error("cannot create directory '{path}': {source}")]
    CreateDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write '{path}': {message}")]
    Backend { path: PathBuf, message: String },
    #[error("invalid grid: {0}")]
    Grid(String),
    #[error("embedded font could not be loaded")]
    Font,
    /// The plot path, or a file it names, is not a file that can be written.
    #[error("plot path '{path}': {reason}")]
    NotAFile { path: PathBuf, reason: &'static str },
}

/// Pixel size of one chart in the PNG (the SVG uses the same user units).
pub const CHART_SIZE: (u32, u32) = (960, 600);
/// Pixel size of one panel in [`save_grid`].
pub const PANEL_SIZE: (u32, u32) = (800, 480);

const PALETTE: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// Colour of the `i`-th series (cycled), exposed so callers/tests can relate pixels to series.
pub fn series_color(i: usize) -> (u8, u8, u8) {
    let c = PALETTE[i % PALETTE.len()];
    (c.0, c.1, c.2)
}

fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<bool> = OnceLock::new();
    let ok = *FONT.get_or_init(|| {
        let regular = dejavu::sans::regular();
        let bold = dejavu::sans::bold();
        let mut ok = true;
        // plotters resolves FontFamily::SansSerif/Serif/Monospace by these names.
        for name in ["sans-serif", "serif", "monospace"] {
            ok &= plotters::style::register_font(name, FontStyle::Normal, regular).is_ok();
            ok &= plotters::style::register_font(name, FontStyle::Bold, bold).is_ok();
        }
        ok
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Writes `<path>.png` and `<path>.svg` (any extension on `path` is replaced) and returns both paths.
/// Parent directories are created.
pub fn save(chart: &Chart, path_without_ext: &Path) -> Result<Vec<PathBuf>, PlotError> {
    save_grid(std::slice::from_ref(chart), 1, path_without_ext)
}

/// Multi-panel figure: `charts` laid out row by row in `cols` columns (e.g. FRF magnitude above
/// phase with `cols = 1`). Writes `<path>.png` and `<path>.svg`.
pub fn save_grid(
    charts: &[Chart],
    cols: usize,
    path_without_ext: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    if charts.is_empty() {
        return Err(PlotError::Grid(format!(
            "no chart given for '{}'",
            path_without_ext.display()
        )));
    }
    if cols == 0 {
        return Err(PlotError::Grid(format!(
            "cols must be >= 1 for '{}'",
            path_without_ext.display()
        )));
    }
    // Validate every panel before touching the file system.
    let prepared = charts
        .iter()
        .map(Prepared::new)
        .collect::<Result<Vec<_>, _>>()?;
    ensure_font()?;
    let [png, svg] = targets(path_without_ext)?;
    if let Some(dir) = path_without_ext
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
    {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    // Nothing half-written stays behind: a file this call created is removed when a later
    // one fails.
    let existed = [png.exists(), svg.exists()];
    let written = render_both(&prepared, cols, &png, &svg);
    if written.is_err() {
        for (f, was) in [&png, &svg].into_iter().zip(existed) {
            if !was && f.is_file() {
                let _ = std::fs::remove_file(f);
            }
        }
    }
    written.map(|()| vec![png, svg])
}

/// Whether `p` exists as something other than a regular file (a device, a directory, a pipe,
/// a socket); a link is followed.
fn not_a_regular_file(p: &Path) -> bool {
    std::fs::metadata(p).is_ok_and(|m| !m.is_file())
}

/// `<path>.png` and `<path>.svg` of a plot path, refused (before anything is written) when the
/// path does not name a file: it ends in a separator, `.` or `..`, or it or either target
/// exists and is not a regular file (`/dev/full` would otherwise put `full.png` into `/dev`).
pub fn targets(path_without_ext: &Path) -> Result<[PathBuf; 2], PlotError> {
    let refuse = |path: &Path, reason| {
        Err(PlotError::NotAFile {
            path: path.to_path_buf(),
            reason,
        })
    };
    let text = path_without_ext.as_os_str().to_string_lossy();
    if path_without_ext.file_name().is_none() || text.ends_with('/') || text.ends_with("/.") {
        return refuse(
            path_without_ext,
            "names a folder, not a file (give a file name such as out/modes)",
        );
    }
    if not_a_regular_file(path_without_ext) {
        return refuse(
            path_without_ext,
            "exists and is not a regular file (a device, folder or pipe): a plot path names a file",
        );
    }
    let png = path_without_ext.with_extension("png");
    let svg = path_without_ext.with_extension("svg");
    for t in [&png, &svg] {
        if not_a_regular_file(t) {
            return refuse(
                t,
                "exists and is not a regular file (a device, folder or pipe)",
            );
        }
    }
    Ok([png, svg])
}

/// Draws every panel into `png` and `svg`, `cols` panels a row.
fn render_both(
    prepared: &[Prepared<'_>],
    cols: usize,
    png: &Path,
    svg: &Path,
) -> Result<(), PlotError> {
    let cols = cols.min(prepared.len());
    let rows = prepared.len().div_ceil(cols);
    let (pw, ph) = if prepared.len() == 1 {
        CHART_SIZE
    } else {
        PANEL_SIZE
    };
    let size = (pw * cols as u32, ph * rows as u32);

    {
        let root = BitMapBackend::new(png, size).into_drawing_area();
        draw_all(&root, prepared, rows, cols).map_err(|m| PlotError::Backend {
            path: png.to_path_buf(),
            message: m,
        })?;
        root.present().map_err(|e| PlotError::Backend {
            path: png.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    {
        let root = SVGBackend::new(svg, size).into_drawing_area();
        draw_all(&root, prepared, rows, cols).map_err(|m| PlotError::Backend {
            path: svg.to_path_buf(),
            message: m,
        })?;
        root.present().map_err(|e| PlotError::Backend {
            path: svg.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    Ok(())
}

/// A chart with its filtered data and axis ranges.
struct Prepared<'a> {
    chart: &'a Chart,
    series: Vec<Vec<(f64, f64)>>,
    x: (f64, f64),
    y: (f64, f64),
}

impl<'a> Prepared<'a> {
    fn new(chart: &'a Chart) -> Result<Self, PlotError> {
        let keep =
            |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!chart.log_y || y > 0.0);
        let series: Vec<Vec<(f64, f64)>> = chart
            .series
            .iter()
            .map(|s| s.points.iter().copied().filter(keep).collect())
            .collect();
        let all = series.iter().flatten();
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in all {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            let hint = if chart.log_y {
                " (log axis: y must be > 0)"
            } else {
                ""
            };
            return Err(PlotError::NoData {
                title: chart.title.clone(),
                hint,
            });
        }
        for &(v, _) in &chart.vlines {
            if v.is_finite() {
                x0 = x0.min(v);
                x1 = x1.max(v);
            }
        }
        let x = pad(x0, x1);
        let y = if chart.log_y {
            // Whole decades keep the log ticks readable.
            let lo = 10f64.powf(y0.log10().floor());
            let hi = 10f64.powf(y1.log10().ceil());
            if hi > lo { (lo, hi) } else { (lo, lo * 10.0) }
        } else {
            pad(y0, y1)
        };
        Ok(Self {
            chart,
            series,
            x,
            y,
        })
    }
}

/// Compact tick text: `20`, `0.25`, `1e-6`, `2.5e4` (plotters' default prints `9.999999e-5`).
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{:.4}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.to_string() }
    } else {
        let s = format!("{:.2e}", v);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    }
}

fn pad(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 && span.is_finite() {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let d = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 1.0 };
        (lo - d, hi + d)
    }
}

fn draw_all<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    charts: &[Prepared],
    rows: usize,
    cols: usize,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((rows, cols));
    for (p, area) in charts.iter().zip(panels.iter()) {
        draw_one(area, p).map_err(|e| e.to_string())?;
    }
    Ok(())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Shared body of the linear and log-y variants (their coordinate types differ).
macro_rules! draw_body {
    ($chart:ident, $p:ident) => {{
        $chart
            .configure_mesh()
            .x_desc($p.chart.x_label.as_str())
            .y_desc($p.chart.y_label.as_str())
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let (ylo, yhi) = $p.y;
        for (x, text) in &$p.chart.vlines {
            if !x.is_finite() {
                continue;
            }
            let grey = RGBColor(120, 120, 120);
            $chart.draw_series(std::iter::once(PathElement::new(
                vec![(*x, ylo), (*x, yhi)],
                grey.stroke_width(1),
            )))?;
            if !text.is_empty() {
                $chart.draw_series(std::iter::once(Text::new(
                    text.clone(),
                    (*x, yhi),
                    ("sans-serif", 12).into_font().color(&grey),
                )))?;
            }
        }
        let mut any_label = false;
        for (i, (s, pts)) in $p.chart.series.iter().zip($p.series.iter()).enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let line = matches!(s.style, Style::Line | Style::LineAndPoints);
            let marks = matches!(s.style, Style::Points | Style::LineAndPoints);
            let legend = !s.label.is_empty();
            any_label |= legend;
            if line {
                let a = $chart
                    .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?;
                if legend {
                    a.label(s.label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                }
            }
            if marks {
                let a =
                    $chart.draw_series(pts.iter().map(|&pt| Circle::new(pt, 3, color.filled())))?;
                if legend && !line {
                    a.label(s.label.as_str())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
                }
            }
        }
        if any_label {
            $chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(legend_corner($p))
                .draw()?;
        }
        Ok(())
    }};
}

/// The corner whose 45 % × 45 % box holds the fewest data points (legend placement).
fn legend_corner(p: &Prepared) -> SeriesLabelPosition {
    let (x0, x1) = p.x;
    let (y0, y1) = p.y;
    let ny = |y: f64| {
        if p.chart.log_y {
            (y.log10() - y0.log10()) / (y1.log10() - y0.log10())
        } else {
            (y - y0) / (y1 - y0)
        }
    };
    let mut count = [0usize; 4]; // UR, UL, LR, LL
    for &(x, y) in p.series.iter().flatten() {
        let (u, v) = ((x - x0) / (x1 - x0), ny(y));
        let (right, left, top, bottom) = (u > 0.55, u < 0.45, v > 0.55, v < 0.45);
        count[0] += usize::from(right && top);
        count[1] += usize::from(left && top);
        count[2] += usize::from(right && bottom);
        count[3] += usize::from(left && bottom);
    }
    let best = (0..4).min_by_key(|&i| count[i]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

fn draw_one<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Prepared) -> DrawResult<DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(p.chart.title.as_str(), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72);
    let (x0, x1) = p.x;
    let (y0, y1) = p.y;
    if p.chart.log_y {
        let mut chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
        draw_body!(chart, p)
    } else {
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
        draw_body!(chart, p)
    }
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn tick_text_is_compact_and_round_trips() {
        assert_eq!(tick(20.0), "20");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(-180.0), "-180");
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(9.999999e-5), "1e-4");
        assert_eq!(tick(25000.0), "25000");
        assert_eq!(tick(2.5e6), "2.5e6");
        for v in [1e-9, 3.3e-7, 0.0123, 7.5, 1234.5, 8.0e7] {
            let back: f64 = tick(v).parse().unwrap();
            assert!((back - v).abs() <= 5e-3 * v.abs(), "{v} -> {}", tick(v));
        }
    }
}
