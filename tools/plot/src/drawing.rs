//! Pictures of a mechanism: a [`Scene`] of 3-D primitives (lines, dots, filled outlines,
//! labels) projected orthographically onto one or more [`View`]s, each drawn at equal
//! scale on both axes, as PNG or SVG. What the primitives are — bodies, limbs, frames —
//! is the caller's ([`crate::draw`]); this module only draws them.

use crate::crisp::Crisp;
use crate::render::{FAMILY, PlotError, Sizes, draw_error, faces, validate_size, write_with};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A point in the world frame, m.
pub type Point3 = [f64; 3];

/// A colour and opacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ink {
    /// Red, green, blue.
    pub rgb: (u8, u8, u8),
    /// Opacity, 0 (invisible) to 1.
    pub alpha: f64,
}

impl Ink {
    /// An opaque colour.
    pub const fn solid(r: u8, g: u8, b: u8) -> Self {
        Self {
            rgb: (r, g, b),
            alpha: 1.0,
        }
    }

    /// The colour at opacity `alpha`.
    pub const fn faded(self, alpha: f64) -> Self {
        Self { alpha, ..self }
    }

    fn style(self) -> RGBAColor {
        RGBColor(self.rgb.0, self.rgb.1, self.rgb.2).mix(self.alpha)
    }
}

/// One thing to draw.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// A straight line `width` px wide.
    Line {
        /// One end.
        from: Point3,
        /// The other end.
        to: Point3,
        /// Its colour.
        ink: Ink,
        /// Width, px at a 1200 px wide image.
        width: u32,
    },
    /// A dot of `radius` px, filled or a ring.
    Dot {
        /// Where.
        at: Point3,
        /// Its colour.
        ink: Ink,
        /// Radius, px at a 1200 px wide image.
        radius: u32,
        /// Filled (else a ring).
        filled: bool,
    },
    /// A small filled square (a point fixed to the base).
    Square {
        /// Where.
        at: Point3,
        /// Its colour.
        ink: Ink,
    },
    /// The convex outline of points in each view, filled (a body's shape).
    Outline {
        /// The points; their projection's convex hull is drawn.
        points: Vec<Point3>,
        /// Fill colour.
        fill: Ink,
        /// Edge colour.
        edge: Ink,
    },
    /// A text beside a point.
    Label {
        /// The point it names.
        at: Point3,
        /// The text.
        text: String,
        /// Its colour.
        ink: Ink,
        /// Bold and larger (a body's name), else small.
        bold: bool,
    },
}

/// The primitives of a picture, drawn in order (later on top).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The primitives.
    pub items: Vec<Primitive>,
}

impl Scene {
    /// Every 3-D point the scene uses (a label's too).
    fn points(&self) -> impl Iterator<Item = Point3> + '_ {
        self.items.iter().flat_map(|item| -> Vec<Point3> {
            match item {
                Primitive::Line { from, to, .. } => vec![*from, *to],
                Primitive::Dot { at, .. }
                | Primitive::Square { at, .. }
                | Primitive::Label { at, .. } => vec![*at],
                Primitive::Outline { points, .. } => points.clone(),
            }
        })
    }
}

/// An orthographic view: the picture's x and y are the world point's components along
/// `right` and `up` (unit, perpendicular).
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Caption above the view (`front (x–z)`).
    pub title: String,
    /// The world direction drawn to the right.
    pub right: Point3,
    /// The world direction drawn up.
    pub up: Point3,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
}

impl View {
    fn project(&self, p: Point3) -> (f64, f64) {
        let dot = |a: Point3| a[0] * p[0] + a[1] * p[1] + a[2] * p[2];
        (dot(self.right), dot(self.up))
    }
}

/// A picture: a title over its views, in a grid of `columns`.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// The title.
    pub title: String,
    /// The views, row by row.
    pub views: Vec<View>,
    /// Views per row.
    pub columns: usize,
    /// What to draw.
    pub scene: Scene,
}

/// Writes `drawing` to `path` as PNG, or as SVG where the path ends in `.svg`, of
/// `width`×`height` px; the file appears only when complete.
pub fn write_drawing(
    path: &Path,
    drawing: &Drawing,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    validate_size(width, height)?;
    if drawing.views.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if drawing
        .scene
        .points()
        .any(|p| p.iter().any(|v| !v.is_finite()))
    {
        return Err(PlotError::NoData {
            panel: drawing.title.clone(),
        });
    }
    let svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if svg {
        write_with(path, "svg", width, height, |tmp, size| {
            let root = SVGBackend::new(tmp, size).into_drawing_area();
            draw(&root, drawing, size)?;
            root.present().map_err(draw_error)
        })
    } else {
        let faces = faces()?;
        write_with(path, "png", width, height, |tmp, size| {
            let backend = Crisp {
                inner: BitMapBackend::new(tmp, size),
                faces,
            };
            let root = backend.into_drawing_area();
            draw(&root, drawing, size)?;
            root.present().map_err(draw_error)
        })
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    drawing: &Drawing,
    (width, _): (u32, u32),
) -> Result<(), PlotError> {
    faces()?;
    let columns = drawing.columns.clamp(1, drawing.views.len().max(1));
    let rows = drawing.views.len().div_ceil(columns);
    let sizes = Sizes::for_width(width / columns as u32 * 2 / 3 + width / 3);
    root.fill(&WHITE).map_err(draw_error)?;
    let body = root
        .titled(
            &drawing.title,
            (FAMILY, sizes.title).into_font().style(FontStyle::Bold),
        )
        .map_err(draw_error)?;
    let scale = f64::from(width) / 1200.0 / (columns as f64).sqrt();
    let areas = body.split_evenly((rows, columns));
    for (view, area) in drawing.views.iter().zip(&areas) {
        draw_view(area, view, &drawing.scene, &sizes, scale.max(0.5))?;
    }
    Ok(())
}

/// The 2-D ranges of a view holding `points`, padded, at equal scale on both axes for
/// an area of `w`×`h` px.
fn equal_ranges(points: &[(f64, f64)], w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    let pad = 0.12 * span;
    let (mut dx, mut dy) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // Widen the narrower range so that a metre is as long on both axes.
    if dx / w > dy / h {
        dy = dx * h / w;
    } else {
        dx = dy * w / h;
    }
    (
        (cx - dx / 2.0, cx + dx / 2.0),
        (cy - dy / 2.0, cy + dy / 2.0),
    )
}

/// A tick's text: up to 3 decimals, no trailing zeros, 0 for −0.
fn tick(v: f64) -> String {
    let text = format!("{:.3}", v + 0.0);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
fn hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // The chain so far turns left at its last point when adding `p`.
    let turns_left = |chain: &[(f64, f64)], p: (f64, f64)| match chain {
        [.., o, a] => cross(*o, *a, p) > 0.0,
        _ => true,
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &p in &points {
        while !turns_left(&lower, p) {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &p in points.iter().rev() {
        while !turns_left(&upper, p) {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

fn draw_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    scene: &Scene,
    sizes: &Sizes,
    scale: f64,
) -> Result<(), PlotError> {
    let projected: Vec<(f64, f64)> = scene.points().map(|p| view.project(p)).collect();
    let (w, h) = area.dim_in_pixel();
    let x_area = sizes.ticks + sizes.axis + 14;
    let y_area = sizes.ticks * 4 + sizes.axis + 10;
    let margin = sizes.ticks / 2 + 6;
    let plot_w = f64::from(w.saturating_sub(y_area + 2 * margin).max(10));
    let plot_h = f64::from(
        h.saturating_sub(x_area + sizes.caption + 2 * margin + 8)
            .max(10),
    );
    let ((x0, x1), (y0, y1)) = equal_ranges(&projected, plot_w, plot_h);
    let mut chart = ChartBuilder::on(area)
        .caption(&view.title, (FAMILY, sizes.caption))
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc(&view.x_label)
        .y_desc(&view.y_label)
        .label_style((FAMILY, sizes.ticks))
        .axis_desc_style((FAMILY, sizes.axis))
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(1))
        .light_line_style(RGBColor(245, 245, 245).stroke_width(1))
        .x_labels(7)
        .y_labels(7)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(draw_error)?;
    let px = |v: u32| ((f64::from(v) * scale).round() as u32).max(1);
    let p = |q: Point3| view.project(q);
    for item in &scene.items {
        match item {
            Primitive::Line {
                from,
                to,
                ink,
                width,
            } => {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![p(*from), p(*to)],
                        ink.style().stroke_width(px(*width)),
                    )))
                    .map_err(draw_error)?;
            }
            Primitive::Dot {
                at,
                ink,
                radius,
                filled,
            } => {
                let style = if *filled {
                    ink.style().filled()
                } else {
                    ink.style().stroke_width(px(2))
                };
                chart
                    .draw_series(std::iter::once(Circle::new(p(*at), px(*radius), style)))
                    .map_err(draw_error)?;
            }
            Primitive::Square { at, ink } => {
                let half = i32::try_from(px(5)).unwrap_or(5);
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(p(*at))
                            + Rectangle::new([(-half, -half), (half, half)], ink.style().filled()),
                    ))
                    .map_err(draw_error)?;
            }
            Primitive::Outline { points, fill, edge } => {
                let outline = hull(points.iter().map(|q| p(*q)).collect());
                if outline.len() >= 3 {
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            outline.clone(),
                            fill.style().filled(),
                        )))
                        .map_err(draw_error)?;
                    let mut closed = outline.clone();
                    closed.extend(outline.first().copied());
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            closed,
                            edge.style().stroke_width(px(1)),
                        )))
                        .map_err(draw_error)?;
                } else if outline.len() == 2 {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            outline,
                            edge.style().stroke_width(px(3)),
                        )))
                        .map_err(draw_error)?;
                }
            }
            Primitive::Label { .. } => {}
        }
    }
    draw_labels(area, &chart, view, scene, sizes, scale)
}

/// The scene's labels, each beside its point, moved down (or up) a line where it would
/// cover one drawn before (bodies whose origins coincide, points close together).
fn draw_labels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    view: &View,
    scene: &Scene,
    sizes: &Sizes,
    scale: f64,
) -> Result<(), PlotError> {
    let (base_x, base_y) = area.get_base_pixel();
    let offset = ((5.0 * scale).round() as i32).max(1);
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    for item in &scene.items {
        let Primitive::Label {
            at,
            text,
            ink,
            bold,
        } = item
        else {
            continue;
        };
        let size = if *bold { sizes.legend } else { sizes.ticks };
        let font = (FAMILY, size).into_font();
        let font = if *bold {
            font.style(FontStyle::Bold)
        } else {
            font
        };
        let colour = ink.style();
        let style = TextStyle::from(font)
            .color(&colour)
            .pos(Pos::new(HPos::Left, VPos::Bottom));
        let (x, y) = chart.backend_coord(&view.project(*at));
        let (x, y) = (x - base_x + offset, y - base_y - offset);
        let size = i32::try_from(size).unwrap_or(12);
        let width = i32::try_from(text.chars().count()).unwrap_or(0) * size * 6 / 10;
        let line = size * 12 / 10;
        let overlaps = |top: i32| {
            let (l, t, r, b) = (x, top - line, x + width, top);
            placed
                .iter()
                .any(|&(pl, pt, pr, pb)| l < pr && pl < r && t < pb && pt < b)
        };
        let shift = (0..12)
            .map(|k| if k % 2 == 0 { k / 2 } else { -(k + 1) / 2 })
            .map(|k| y + k * line)
            .find(|&top| !overlaps(top))
            .unwrap_or(y);
        placed.push((x, shift - line, x + width, shift));
        area.draw(&Text::new(text.clone(), (x, shift), style))
            .map_err(draw_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hulls_are_convex_and_counter_clockwise() {
        let square = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
        ]);
        assert_eq!(square, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(hull(vec![(0.0, 0.0), (1.0, 1.0)]).len(), 2);
    }

    #[test]
    fn views_keep_a_metre_as_long_on_both_axes() {
        let ((x0, x1), (y0, y1)) = equal_ranges(&[(0.0, 0.0), (2.0, 1.0)], 800.0, 400.0);
        assert!(((x1 - x0) / 800.0 - (y1 - y0) / 400.0).abs() < 1e-12);
        assert!(x0 < 0.0 && x1 > 2.0 && y0 < 0.0 && y1 > 1.0);
    }
}
