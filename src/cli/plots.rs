//! Plots written as PNG and SVG (plotters): grids of time-history panels.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans, shipped with the program (see assets/fonts/DejaVuSans-LICENSE.txt), so text in the
/// PNG files needs no system fonts.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // A font that does not parse would be a build defect; the PNG text would then be missing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One line of a panel.
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// (time, value) points.
    pub points: Vec<(f64, f64)>,
    /// Dashed (for limits and references).
    pub dashed: bool,
}

/// One panel of a figure.
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Y-axis label with its unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// A line named `name` in colour `color` of the [`PALETTE`].
pub fn series(name: &str, color: usize, points: Vec<(f64, f64)>, dashed: bool) -> Series {
    Series { name: name.to_string(), color: PALETTE[color % PALETTE.len()], points, dashed }
}

/// Colours for up to eight series.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn range(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(x, y) in &s.points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !(x0.is_finite() && x1.is_finite()) {
        (x0, x1) = (0.0, 1.0);
    }
    if !(y0.is_finite() && y1.is_finite()) {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.08).max(1e-9 * y0.abs().max(1.0));
    ((x0, x1.max(x0 + 1e-9)), (y0 - pad, y1 + pad))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    cols: usize,
    x_label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|e| anyhow!("{e}"))?;
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (area, panel) in areas.iter().zip(panels) {
        let ((x0, x1), (y0, y1)) = range(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(62)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for s in &panel.series {
            let style = ShapeStyle::from(&s.color).stroke_width(2);
            let series = if s.dashed {
                chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), style))
            }
            .map_err(|e| anyhow!("{e}"))?;
            if !s.name.is_empty() {
                let color = s.color;
                series
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
    }
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Writes `stem.png` and `stem.svg` in `dir`: the panels (time histories) in a grid of `cols`
/// columns.
pub fn figure(dir: &Path, stem: &str, title: &str, panels: &[Panel], cols: usize) -> Result<()> {
    figure_over(dir, stem, title, panels, cols, "time (s)")
}

/// As [`figure`], over another abscissa than time.
pub fn figure_over(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &[Panel],
    cols: usize,
    x_label: &str,
) -> Result<()> {
    register_font();
    let rows = panels.len().div_ceil(cols) as u32;
    let size = (620 * cols as u32, 90 + 330 * rows);
    let png = dir.join(format!("{stem}.png"));
    draw(BitMapBackend::new(&png, size).into_drawing_area(), title, panels, cols, x_label)
        .with_context(|| format!("cannot draw {}", png.display()))?;
    let svg = dir.join(format!("{stem}.svg"));
    draw(SVGBackend::new(&svg, size).into_drawing_area(), title, panels, cols, x_label)
        .with_context(|| format!("cannot draw {}", svg.display()))?;
    Ok(())
}

/// One heat map: filled rectangles over a plane, with a legend of colours.
pub struct MapPanel {
    /// Panel title.
    pub title: String,
    /// Axis labels with their units.
    pub x_label: String,
    /// Ordinate label.
    pub y_label: String,
    /// The cells: (x0, y0, x1, y1) and colour.
    pub cells: Vec<([f64; 4], RGBColor)>,
    /// Legend entries: name and colour.
    pub legend: Vec<(String, RGBColor)>,
}

fn draw_maps<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, panels: &[MapPanel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| anyhow!("{e}"))?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, panel) in areas.iter().zip(panels) {
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (r, _) in &panel.cells {
            x0 = x0.min(r[0]);
            y0 = y0.min(r[1]);
            x1 = x1.max(r[2]);
            y1 = y1.max(r[3]);
        }
        if !(x0 < x1 && y0 < y1) {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .draw_series(
                panel.cells.iter().map(|(r, c)| Rectangle::new([(r[0], r[1]), (r[2], r[3])], c.filled())),
            )
            .map_err(|e| anyhow!("{e}"))?;
        for (name, color) in &panel.legend {
            let color = *color;
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(|e| anyhow!("{e}"))?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
        }
        if !panel.legend.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font(("sans-serif", 11))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
        }
    }
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Writes `stem.png` and `stem.svg` in `dir`: heat maps side by side.
pub fn heat_maps(dir: &Path, stem: &str, title: &str, panels: &[MapPanel]) -> Result<()> {
    register_font();
    let size = (560 * panels.len().max(1) as u32, 600);
    let png = dir.join(format!("{stem}.png"));
    draw_maps(BitMapBackend::new(&png, size).into_drawing_area(), title, panels)
        .with_context(|| format!("cannot draw {}", png.display()))?;
    let svg = dir.join(format!("{stem}.svg"));
    draw_maps(SVGBackend::new(&svg, size).into_drawing_area(), title, panels)
        .with_context(|| format!("cannot draw {}", svg.display()))?;
    Ok(())
}

/// A colour on a blue (t = 0) to yellow (t = 1) scale, for a value mapped to [0, 1].
pub fn scale_color(t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 1.0 };
    // Three stops: dark blue, teal, yellow.
    let (from, to, s) = if t < 0.5 {
        ([48.0, 18.0, 140.0], [33.0, 145.0, 140.0], 2.0 * t)
    } else {
        ([33.0, 145.0, 140.0], [253.0, 231.0, 37.0], 2.0 * t - 1.0)
    };
    let l = |k: usize| (from[k] + (to[k] - from[k]) * s).round() as u8;
    RGBColor(l(0), l(1), l(2))
}
