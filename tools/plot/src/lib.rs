//! parakin's plots and pictures. Line plots of time series as PNG or SVG: a [`Figure`] of
//! vertically stacked [`Panel`]s, each with its own axes, axis labels and a legend beside
//! it; and heat maps of a quantity over a grid as PNG: a [`HeatFigure`] of [`HeatMap`]
//! panels, each with a colour bar.
//!
//! Rendering needs no system library: the text is drawn with DejaVu Sans, embedded in the
//! binary (the `dejavu` crate) and rasterised by `ab_glyph`, so no fontconfig and no
//! installed fonts. PNGs go through a thin wrapper of plotters' bitmap backend that places
//! each glyph at its own bearing (plotters 0.3.7's `ab_glyph` text drops the left side
//! bearing, which spaces letters unevenly) and draws lines wider than a pixel with a square
//! brush of anti-aliased one-pixel lines (plotters' polygon outline of a dense polyline is
//! ragged). Points with a non-finite coordinate are left out and break the line there.
//! Series are coloured in order from a ten-colour palette (Tableau 10), the same index the
//! same colour in every panel, so a strategy keeps its colour across panels. Every file is
//! written atomically (`parakin-atomic`).
//!
//! Pictures of a mechanism at a configuration ([`draw`], what `parakin draw` writes) are
//! [`Drawing`]s: a [`Scene`] of 3-D primitives projected orthographically onto [`View`]s,
//! as PNG or SVG.
//!
//! The line plots are defined here, the heat maps and the drawings of a mechanism
//! ([`Scene`]) in submodules beside them; all three build on what they share — the error,
//! the sizes and fonts, the atomic write (`render`) and the PNG backend's wrapper
//! (`crisp`) — which knows none of them.
//!
//! ```no_run
//! use parakin_plot::{Figure, Panel, PlotSeries, write_png};
//! let t: Vec<f64> = (0..=160).map(|k| k as f64 * 0.1).collect();
//! let f: Vec<f64> = t.iter().map(|t| t.sin()).collect();
//! let figure = Figure::new("Drive forces")
//!     .with_panel(Panel::new("Drive #1", "t (s)", "f (N)").with_series(PlotSeries::new("f1", t, f)));
//! write_png("forces.png".as_ref(), &figure, 1200, 400)?;
//! # Ok::<(), parakin_plot::PlotError>(())
//! ```
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod crisp;
pub mod draw;
mod drawing;
mod heatmap;
mod render;

pub use drawing::{Drawing, Ink, Point3, Primitive, Scene, View, write_drawing};
pub use heatmap::{HeatFigure, HeatMap, Scale, write_heat_png};
pub use render::{MAX_SIZE, MIN_SIZE, PALETTE, PlotError};

use crisp::Crisp;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use render::{FAMILY, Sizes, draw_error, drawable, faces, padded, validate_size, write_with};
use std::path::Path;

/// One line: points (`xs[i]`, `ys[i]`) in order, under `name` in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSeries {
    /// Name in the legend.
    pub name: String,
    /// Abscissae.
    pub xs: Vec<f64>,
    /// Ordinates, as many as `xs`.
    pub ys: Vec<f64>,
}

impl PlotSeries {
    /// A series named `name` through the points (`xs[i]`, `ys[i]`).
    pub fn new(name: impl Into<String>, xs: Vec<f64>, ys: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            xs,
            ys,
        }
    }
}

/// One set of axes with its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the axes.
    pub title: String,
    /// Label of the x axis, with its unit, e.g. `t (s)`.
    pub x_label: String,
    /// Label of the y axis, with its unit, e.g. `f (N)`.
    pub y_label: String,
    /// The lines, coloured in order.
    pub series: Vec<PlotSeries>,
    /// The y axis's range, where it is fixed (panels of one quantity on shared axes);
    /// `None`: the data's range, padded.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    /// An empty panel with a caption and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            y_range: None,
        }
    }

    /// The panel with `series` added.
    pub fn with_series(mut self, series: PlotSeries) -> Self {
        self.series.push(series);
        self
    }
}

/// A figure: a title over panels stacked top to bottom, of equal height.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title over the whole figure (may be empty).
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl Figure {
    /// A figure with a title and no panels.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            panels: Vec::new(),
        }
    }

    /// The figure with `panel` added at the bottom.
    pub fn with_panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// The figure with the panels `from..` on one y range: the union of their data's,
    /// padded, so that their curves compare at a glance.
    pub fn with_shared_y(mut self, from: usize) -> Self {
        let shared = self
            .panels
            .iter()
            .skip(from)
            .filter_map(bounds)
            .map(|(_, y)| y)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)));
        if let Some((lo, hi)) = shared {
            let range = padded(lo, hi, 0.05);
            for panel in self.panels.iter_mut().skip(from) {
                panel.y_range = Some(range);
            }
        }
        self
    }
}

/// Writes `figure` as a `width`×`height` PNG to `path` (whatever its extension). The file
/// appears only when complete: it is drawn to a temporary file beside it and renamed.
pub fn write_png(path: &Path, figure: &Figure, width: u32, height: u32) -> Result<(), PlotError> {
    let faces = faces()?;
    validate(figure, width, height)?;
    write_with(path, "png", width, height, |tmp, size| {
        let backend = Crisp {
            inner: BitMapBackend::new(tmp, size),
            faces,
        };
        let root = backend.into_drawing_area();
        draw_figure(&root, figure, size)?;
        root.present().map_err(draw_error)
    })
}

/// Writes `figure` as an SVG of `width`×`height` px to `path`, like [`write_png`]. Its text
/// is SVG text in the `sans-serif` family, rendered by the viewer.
pub fn write_svg(path: &Path, figure: &Figure, width: u32, height: u32) -> Result<(), PlotError> {
    validate(figure, width, height)?;
    write_with(path, "svg", width, height, |tmp, size| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        draw_figure(&root, figure, size)?;
        root.present().map_err(draw_error)
    })
}

fn validate(figure: &Figure, width: u32, height: u32) -> Result<(), PlotError> {
    validate_size(width, height)?;
    if figure.panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    for panel in &figure.panels {
        for s in &panel.series {
            if s.xs.len() != s.ys.len() {
                return Err(PlotError::LengthMismatch {
                    panel: panel.title.clone(),
                    series: s.name.clone(),
                    xs: s.xs.len(),
                    ys: s.ys.len(),
                });
            }
        }
        if bounds(panel).is_none() {
            return Err(PlotError::NoData {
                panel: panel.title.clone(),
            });
        }
    }
    Ok(())
}

/// The finite points of a series.
fn finite_points(s: &PlotSeries) -> impl Iterator<Item = (f64, f64)> + '_ {
    s.xs.iter()
        .zip(&s.ys)
        .map(|(x, y)| (*x, *y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// The data range of a panel, ((x_min, x_max), (y_min, y_max)); `None` with no finite point.
fn bounds(panel: &Panel) -> Option<((f64, f64), (f64, f64))> {
    let mut points = panel.series.iter().flat_map(finite_points);
    let (x0, y0) = points.next()?;
    Some(
        points.fold(((x0, x0), (y0, y0)), |((xa, xb), (ya, yb)), (x, y)| {
            ((xa.min(x), xb.max(x)), (ya.min(y), yb.max(y)))
        }),
    )
}

fn colour(index: usize) -> RGBColor {
    PALETTE
        .get(index % PALETTE.len())
        .map_or(BLACK, |&(r, g, b)| RGBColor(r, g, b))
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    (width, _height): (u32, u32),
) -> Result<(), PlotError> {
    let sizes = Sizes::for_width(width);
    root.fill(&WHITE).map_err(draw_error)?;
    let body = if figure.title.is_empty() {
        root.clone()
    } else {
        root.titled(
            &figure.title,
            (FAMILY, sizes.title).into_font().style(FontStyle::Bold),
        )
        .map_err(draw_error)?
    };
    let rows = body.split_evenly((figure.panels.len(), 1));
    for (panel, area) in figure.panels.iter().zip(&rows) {
        draw_panel(area, panel, &sizes)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    sizes: &Sizes,
) -> Result<(), PlotError> {
    let ((x0, x1), (y0, y1)) = bounds(panel).ok_or_else(|| PlotError::NoData {
        panel: panel.title.clone(),
    })?;
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        padded(x0, x1, 0.0)
    };
    let (y0, y1) = panel.y_range.unwrap_or_else(|| padded(y0, y1, 0.05));
    if !(drawable(x0, x1) && drawable(y0, y1)) {
        return Err(PlotError::BadRange {
            panel: panel.title.clone(),
        });
    }
    // The legend sits in a column right of the axes, so it never hides a curve.
    let (area_w, _) = area.dim_in_pixel();
    let longest = panel
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0);
    let legend_w = if panel.series.is_empty() {
        0
    } else {
        (longest as u32 * sizes.legend * 62 / 100 + 3 * sizes.legend + 16).min(area_w / 3)
    };
    let (plot_area, legend_area) = area.split_horizontally(area_w - legend_w);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&panel.title, (FAMILY, sizes.caption))
        .margin(sizes.ticks / 2 + 4)
        .margin_right(sizes.ticks)
        .x_label_area_size(sizes.ticks + sizes.axis + 14)
        .y_label_area_size(sizes.ticks * 5 + sizes.axis + 10)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style((FAMILY, sizes.ticks))
        .axis_desc_style((FAMILY, sizes.axis))
        .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
        .light_line_style(RGBColor(235, 235, 235).stroke_width(1))
        .x_labels(10)
        .y_labels(6)
        .draw()
        .map_err(draw_error)?;
    for (i, s) in panel.series.iter().enumerate() {
        let style = colour(i).stroke_width(sizes.line);
        for segment in segments(s) {
            chart
                .draw_series(LineSeries::new(segment, style))
                .map_err(draw_error)?;
        }
    }
    draw_legend(&legend_area, panel, sizes)
}

/// The runs of consecutive finite points of a series.
fn segments(s: &PlotSeries) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in s.xs.iter().zip(&s.ys) {
        if x.is_finite() && y.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((*x, *y));
            }
        } else if out.last().is_some_and(|l| !l.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|l| !l.is_empty());
    out
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    sizes: &Sizes,
) -> Result<(), PlotError> {
    let n = panel.series.len();
    if n == 0 {
        return Ok(());
    }
    let (_, h) = area.dim_in_pixel();
    let h = i32::try_from(h).unwrap_or(i32::MAX);
    let legend = i32::try_from(sizes.legend).unwrap_or(14);
    // Lines 1.4 font sizes apart, closer if that would overflow the panel.
    let top = legend * 2 + 8;
    let step = ((legend * 14) / 10).min((h - top).max(0) / i32::try_from(n).unwrap_or(1));
    let step = step.max(1);
    let swatch = legend * 2;
    let text_style = TextStyle::from((FAMILY, sizes.legend).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, s) in panel.series.iter().enumerate() {
        let y = top + step * i32::try_from(i).unwrap_or(0);
        let style = colour(i).stroke_width(sizes.line + 1);
        area.draw(&PathElement::new(vec![(4, y), (4 + swatch, y)], style))
            .map_err(draw_error)?;
        area.draw(&Text::new(
            s.name.clone(),
            (swatch + 10, y),
            text_style.clone(),
        ))
        .map_err(draw_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("parakin-plot-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    fn sample_figure() -> Figure {
        let t: Vec<f64> = (0..=320).map(|k| f64::from(k) * 0.05).collect();
        let mut forces = Panel::new("Forces", "t (s)", "f (N / N·m)");
        for i in 0..7 {
            let ys = t
                .iter()
                .map(|t| (t + f64::from(i)).sin() * f64::from(i + 1))
                .collect();
            forces = forces.with_series(PlotSeries::new(format!("#{}", i + 1), t.clone(), ys));
        }
        let mut gaps: Vec<f64> = t.iter().map(|t| t.cos()).collect();
        gaps[40] = f64::NAN;
        Figure::new("Test figure").with_panel(forces).with_panel(
            Panel::new("A constant, with a gap", "t (s)", "L (m)")
                .with_series(PlotSeries::new("constant", t.clone(), vec![0.3; t.len()]))
                .with_series(PlotSeries::new("cos", t, gaps)),
        )
    }

    #[test]
    fn writes_a_png() {
        let dir = temp_dir("png");
        let path = dir.join("figure.png");
        write_png(&path, &sample_figure(), 1000, 700).expect("plot");
        let bytes = std::fs::read(&path).expect("read");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert!(bytes.len() > 10_000, "only {} bytes", bytes.len());
        // No temporary file is left beside it.
        let entries = std::fs::read_dir(&dir).expect("dir").count();
        assert_eq!(entries, 1);
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn writes_an_svg() {
        let dir = temp_dir("svg");
        let path = dir.join("figure.svg");
        write_svg(&path, &sample_figure(), 1000, 700).expect("plot");
        let text = std::fs::read_to_string(&path).expect("read");
        assert!(text.starts_with("<svg"), "{}", &text[..40.min(text.len())]);
        assert!(text.contains("Test figure") && text.contains("#7"));
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let dir = temp_dir("bad");
        let path = dir.join("bad.png");
        let good = sample_figure();
        assert_eq!(
            write_png(&path, &Figure::new("empty"), 800, 600),
            Err(PlotError::NoPanels)
        );
        assert!(matches!(
            write_png(&path, &good, 0, 600),
            Err(PlotError::BadSize { .. })
        ));
        let mut mismatch = good.clone();
        mismatch.panels[0].series[2].ys.pop();
        assert!(matches!(
            write_png(&path, &mismatch, 800, 600),
            Err(PlotError::LengthMismatch {
                xs: 321,
                ys: 320,
                ..
            })
        ));
        let nan =
            Figure::new("").with_panel(Panel::new("nan", "x", "y").with_series(PlotSeries::new(
                "s",
                vec![0.0],
                vec![f64::NAN],
            )));
        assert!(matches!(
            write_png(&path, &nan, 800, 600),
            Err(PlotError::NoData { .. })
        ));
        let missing = dir.join("no-such-dir").join("x.png");
        assert!(matches!(
            write_png(&missing, &good, 800, 600),
            Err(PlotError::Io { .. })
        ));
        assert!(!path.exists());
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    /// Values whose padded range overflows (or collapses) give axes plotters cannot draw:
    /// an error, not a panic.
    #[test]
    fn ranges_plotters_cannot_draw_are_an_error() {
        let dir = temp_dir("range");
        let path = dir.join("range.png");
        for (xs, ys) in [
            (vec![0.0, 1.0], vec![1.7e308, 1.7e308]),
            (vec![0.0, 1.0], vec![-1.7e308, 1.7e308]),
            (vec![0.0, 1.0], vec![5e-324, 5e-324]),
            (vec![1.7e308, 1.7e308], vec![0.0, 1.0]),
        ] {
            let figure = Figure::new("").with_panel(
                Panel::new("huge", "x", "y").with_series(PlotSeries::new(
                    "s",
                    xs.clone(),
                    ys.clone(),
                )),
            );
            assert!(
                matches!(
                    write_png(&path, &figure, 800, 600),
                    Err(PlotError::BadRange { .. })
                ),
                "{xs:?}, {ys:?}"
            );
        }
        assert!(!path.exists());
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn ranges_have_positive_length() {
        assert_eq!(padded(0.0, 0.0, 0.05), (-1.0, 1.0));
        let (lo, hi) = padded(0.3, 0.3, 0.05);
        assert!(lo < 0.3 && hi > 0.3);
        assert_eq!(padded(0.0, 10.0, 0.05), (-0.5, 10.5));
    }

    #[test]
    fn non_finite_points_split_a_line() {
        let s = PlotSeries::new(
            "s",
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![1.0, f64::NAN, 2.0, 3.0, f64::INFINITY],
        );
        assert_eq!(
            segments(&s),
            vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]
        );
    }
}
