//! Heat maps: a quantity over a rectangular grid of cells, coloured on a [`Scale`] (viridis,
//! linear or logarithmic, or two colours for a yes/no flag), with a colour bar beside the
//! axes. A cell whose value has no colour on its scale (not finite; not positive on a log
//! scale) has no data and is drawn light grey, so a missing value never looks like a
//! small one.
//!
//! ```no_run
//! use parakin_plot::{HeatFigure, HeatMap, Scale, write_heat_png};
//! let xs: Vec<f64> = (0..=20).map(|k| f64::from(k) * 0.05).collect();
//! let ys = xs.clone();
//! let values = ys.iter().flat_map(|y| xs.iter().map(move |x| x * y)).collect();
//! let map = HeatMap {
//!     title: "x·y".into(),
//!     x_label: "x (m)".into(),
//!     y_label: "y (m)".into(),
//!     value_label: "x·y (m²)".into(),
//!     xs,
//!     ys,
//!     values,
//!     scale: Scale::Linear,
//! };
//! write_heat_png("xy.png".as_ref(), &HeatFigure::new("Products", 1).with_map(map), 900, 700)?;
//! # Ok::<(), parakin_plot::PlotError>(())
//! ```

use super::crisp::Crisp;
use super::render::{
    FAMILY, PlotError, Sizes, draw_error, drawable, faces, padded, validate_size, write_with,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// How a heat map's values map to colours.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// Viridis from the smallest to the largest finite value.
    Linear,
    /// Viridis from the smallest to the largest positive finite value, logarithmically.
    Log,
    /// A flag: 1 is `yes`, 0 is `no` (anything else has no data), two colours, the bar
    /// labelled with the two words.
    Flag {
        /// The meaning of 1.
        yes: String,
        /// The meaning of 0.
        no: String,
    },
}

/// One panel: `values[j·nx + i]` at (`xs[i]`, `ys[j]`), nx = `xs.len()`. Each value fills a
/// cell centred on its grid point, reaching halfway to the neighbouring points.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Caption above the axes.
    pub title: String,
    /// Label of the x axis, with its unit.
    pub x_label: String,
    /// Label of the y axis, with its unit.
    pub y_label: String,
    /// Label of the colour bar: the quantity and its unit.
    pub value_label: String,
    /// Cell centres along x, strictly increasing and finite.
    pub xs: Vec<f64>,
    /// Cell centres along y, strictly increasing and finite.
    pub ys: Vec<f64>,
    /// The values, x fastest: `xs.len() · ys.len()` of them.
    pub values: Vec<f64>,
    /// How they are coloured.
    pub scale: Scale,
}

/// A figure of heat maps in a grid of `columns` columns, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatFigure {
    /// Title over the whole figure (may be empty).
    pub title: String,
    /// Number of columns (at least 1).
    pub columns: usize,
    /// The maps, row by row.
    pub maps: Vec<HeatMap>,
}

impl HeatFigure {
    /// A figure with a title, `columns` columns and no maps.
    pub fn new(title: impl Into<String>, columns: usize) -> Self {
        Self {
            title: title.into(),
            columns,
            maps: Vec::new(),
        }
    }

    /// The figure with `map` added after the others.
    pub fn with_map(mut self, map: HeatMap) -> Self {
        self.maps.push(map);
        self
    }
}

/// Viridis (matplotlib's default colour map), at eight evenly spaced stops.
const VIRIDIS: [(u8, u8, u8); 8] = [
    (68, 1, 84),
    (70, 50, 127),
    (54, 92, 141),
    (39, 127, 143),
    (31, 162, 136),
    (74, 194, 110),
    (160, 219, 57),
    (254, 232, 37),
];
/// The colour of a cell without data.
const NO_DATA: RGBColor = RGBColor(215, 215, 215);
/// The colours of a flag's yes and no.
const YES: RGBColor = RGBColor(44, 160, 44);
const NO: RGBColor = RGBColor(214, 39, 40);
/// Steps of a colour bar's gradient.
const BAR_STEPS: usize = 128;

/// Viridis at `t` ∈ [0, 1] (clamped).
fn viridis(t: f64) -> RGBColor {
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    // In 0..=7 after the clamp: the cast cannot truncate anything but the fraction.
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    // k ≤ 6: the stops k and k + 1 exist.
    let Some(&[a, b]) = VIRIDIS.windows(2).nth(k) else {
        return NO_DATA;
    };
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Where a value sits on a scale's axis: itself, or its log10 on a log scale; `None` for
/// a value without a colour there.
fn position(scale: &Scale, v: f64) -> Option<f64> {
    match scale {
        Scale::Linear => v.is_finite().then_some(v),
        Scale::Log => (v.is_finite() && v > 0.0).then(|| v.log10()),
        Scale::Flag { .. } => (v == 0.0 || v == 1.0).then_some(v),
    }
}

/// The range of the positions of a map's values (padded when constant); `None` with no
/// data.
fn value_range(map: &HeatMap) -> Option<(f64, f64)> {
    let mut positions = map.values.iter().filter_map(|v| position(&map.scale, *v));
    let first = positions.next()?;
    let (lo, hi) = positions.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
    Some(if hi > lo {
        (lo, hi)
    } else {
        padded(lo, hi, 0.0)
    })
}

/// The colour of value `v` on the map's scale, positions spanning `range`.
fn colour_of(scale: &Scale, v: f64, (lo, hi): (f64, f64)) -> RGBColor {
    match (scale, position(scale, v)) {
        (_, None) => NO_DATA,
        (Scale::Flag { .. }, Some(p)) => {
            if p == 1.0 {
                YES
            } else {
                NO
            }
        }
        (_, Some(p)) => viridis((p - lo) / (hi - lo)),
    }
}

/// The cell edges of centres `c` (strictly increasing): halfway between neighbours, half
/// a step beyond the ends (±0.5 around a single centre).
fn edges(c: &[f64]) -> Vec<f64> {
    match (c, c) {
        ([x], _) => vec![x - 0.5, x + 0.5],
        ([a, b, ..], [.., y, z]) => {
            let mut e = Vec::with_capacity(c.len() + 1);
            e.push(a - 0.5 * (b - a));
            e.extend(c.iter().zip(c.iter().skip(1)).map(|(l, r)| 0.5 * (l + r)));
            e.push(z + 0.5 * (z - y));
            e
        }
        _ => Vec::new(),
    }
}

/// The (low, high) edges of each cell: consecutive pairs of `edges`.
fn spans(edges: &[f64]) -> Vec<(f64, f64)> {
    edges
        .iter()
        .copied()
        .zip(edges.iter().copied().skip(1))
        .collect()
}

fn validate_map(map: &HeatMap) -> Result<(), PlotError> {
    let bad = |message: String| {
        Err(PlotError::BadGrid {
            panel: map.title.clone(),
            message,
        })
    };
    for (axis, c) in [("x", &map.xs), ("y", &map.ys)] {
        if c.is_empty() {
            return bad(format!("no {axis} values"));
        }
        if c.iter().any(|v| !v.is_finite()) || c.iter().zip(c.iter().skip(1)).any(|(l, r)| !(l < r))
        {
            return bad(format!("the {axis} values are not finite and increasing"));
        }
    }
    let cells = map.xs.len() * map.ys.len();
    if map.values.len() != cells {
        return bad(format!(
            "{} values for {}×{} cells",
            map.values.len(),
            map.xs.len(),
            map.ys.len()
        ));
    }
    Ok(())
}

/// Writes `figure` as a `width`×`height` PNG to `path`, like [`super::write_png`]: the file
/// appears only when complete.
pub fn write_heat_png(
    path: &Path,
    figure: &HeatFigure,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let faces = faces()?;
    validate_size(width, height)?;
    if figure.maps.is_empty() || figure.columns == 0 {
        return Err(PlotError::NoPanels);
    }
    figure.maps.iter().try_for_each(validate_map)?;
    write_with(path, "png", width, height, |tmp, size| {
        let backend = Crisp {
            inner: BitMapBackend::new(tmp, size),
            faces,
        };
        let root = backend.into_drawing_area();
        draw_heat_figure(&root, figure, size)?;
        root.present().map_err(draw_error)
    })
}

fn draw_heat_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &HeatFigure,
    (width, _): (u32, u32),
) -> Result<(), PlotError> {
    let columns = figure.columns.min(figure.maps.len()).max(1);
    let rows = figure.maps.len().div_ceil(columns);
    // Panels are about half as wide as a line plot's, so the text is sized for that.
    let sizes = Sizes::for_width(width.saturating_mul(2) / u32::try_from(columns).unwrap_or(1));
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
    let areas = body.split_evenly((rows, columns));
    for (map, area) in figure.maps.iter().zip(&areas) {
        draw_map(area, map, &sizes)?;
    }
    Ok(())
}

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &HeatMap,
    sizes: &Sizes,
) -> Result<(), PlotError> {
    let (area_w, _) = area.dim_in_pixel();
    let bar_w = (sizes.ticks * 6 + sizes.axis * 2 + 40).min(area_w / 3);
    let (plot_area, bar_area) = area.split_horizontally(area_w - bar_w);
    let (x_edges, y_edges) = (edges(&map.xs), edges(&map.ys));
    // Non-empty, finite and increasing, else plotters' axes have no range.
    let ends = |e: &[f64]| match (e.first(), e.last()) {
        (Some(&lo), Some(&hi)) if drawable(lo, hi) => Some((lo, hi)),
        _ => None,
    };
    let (Some((x0, x1)), Some((y0, y1))) = (ends(&x_edges), ends(&y_edges)) else {
        return Err(PlotError::BadGrid {
            panel: map.title.clone(),
            message: "the cells' edges are not finite".into(),
        });
    };
    let margin = sizes.ticks / 2 + 4;
    let x_label_area = sizes.ticks + sizes.axis + 14;
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&map.title, (FAMILY, sizes.caption))
        .margin(margin)
        .x_label_area_size(x_label_area)
        .y_label_area_size(sizes.ticks * 4 + sizes.axis + 10)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&map.x_label)
        .y_desc(&map.y_label)
        .label_style((FAMILY, sizes.ticks))
        .axis_desc_style((FAMILY, sizes.axis))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&axis_tick)
        .y_label_formatter(&axis_tick)
        .draw()
        .map_err(draw_error)?;
    let range = value_range(map).unwrap_or((0.0, 1.0));
    let (x_cells, y_cells) = (spans(&x_edges), spans(&y_edges));
    // x fastest, as the values are laid out.
    let cells = y_cells
        .iter()
        .flat_map(|&(y0, y1)| x_cells.iter().map(move |&(x0, x1)| [(x0, y0), (x1, y1)]))
        .zip(&map.values)
        .map(|(corners, v)| Rectangle::new(corners, colour_of(&map.scale, *v, range).filled()));
    chart.draw_series(cells).map_err(draw_error)?;
    // The bar lines up with the axes: the caption's and the x labels' room left out.
    let top = i32::try_from(sizes.caption + margin + 10).unwrap_or(0);
    let bottom = i32::try_from(x_label_area + margin).unwrap_or(0);
    draw_bar(&bar_area, map, range, sizes, top, bottom)
}

/// The colour bar in `area`, from `top` to `bottom` pixels in from its ends.
fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &HeatMap,
    (lo, hi): (f64, f64),
    sizes: &Sizes,
    top: i32,
    bottom: i32,
) -> Result<(), PlotError> {
    let text = |size: u32| {
        TextStyle::from((FAMILY, size).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center))
    };
    let swatch = i32::try_from(sizes.legend).unwrap_or(14) * 2;
    if let Scale::Flag { yes, no } = &map.scale {
        for (k, (colour, word)) in [(YES, yes), (NO, no)].into_iter().enumerate() {
            let y = top + swatch / 2 + i32::try_from(k).unwrap_or(0) * (swatch + 8);
            area.draw(&Rectangle::new(
                [(4, y - swatch / 2), (4 + swatch, y + swatch / 2)],
                colour.filled(),
            ))
            .map_err(draw_error)?;
            area.draw(&Text::new(
                word.clone(),
                (swatch + 10, y),
                text(sizes.legend),
            ))
            .map_err(draw_error)?;
        }
        let y = top + swatch / 2 + 2 * (swatch + 8);
        area.draw(&Rectangle::new(
            [(4, y - swatch / 2), (4 + swatch, y + swatch / 2)],
            NO_DATA.filled(),
        ))
        .map_err(draw_error)?;
        return area
            .draw(&Text::new("no data", (swatch + 10, y), text(sizes.legend)))
            .map_err(draw_error);
    }
    let (_, h) = area.dim_in_pixel();
    let bar_h = i32::try_from(h).unwrap_or(i32::MAX) - top - bottom;
    if bar_h < 10 {
        return Ok(());
    }
    let no_data = value_range(map).is_none();
    // The gradient, top (high) to bottom (low), then tick labels at six values.
    for k in 0..BAR_STEPS {
        let y_hi = top + bar_h * i32::try_from(k).unwrap_or(0) / BAR_STEPS as i32;
        let y_lo = top + bar_h * i32::try_from(k + 1).unwrap_or(0) / BAR_STEPS as i32;
        let t = 1.0 - (k as f64 + 0.5) / BAR_STEPS as f64;
        let colour = if no_data { NO_DATA } else { viridis(t) };
        area.draw(&Rectangle::new(
            [(4, y_hi), (4 + swatch, y_lo)],
            colour.filled(),
        ))
        .map_err(draw_error)?;
    }
    area.draw(&Rectangle::new(
        [(4, top), (4 + swatch, top + bar_h)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_error)?;
    if no_data {
        return area
            .draw(&Text::new(
                "no data",
                (swatch + 10, top + bar_h / 2),
                text(sizes.ticks),
            ))
            .map_err(draw_error);
    }
    const TICKS: i32 = 5;
    for k in 0..=TICKS {
        let p = lo + (hi - lo) * f64::from(k) / f64::from(TICKS);
        let value = if map.scale == Scale::Log {
            10f64.powf(p)
        } else {
            p
        };
        let y = top + bar_h - bar_h * k / TICKS;
        area.draw(&PathElement::new(
            vec![(4 + swatch, y), (8 + swatch, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_error)?;
        area.draw(&Text::new(tick(value), (swatch + 12, y), text(sizes.ticks)))
            .map_err(draw_error)?;
    }
    // The quantity's label, written upwards along the right edge.
    let (w, _) = area.dim_in_pixel();
    let x = i32::try_from(w).unwrap_or(0) - i32::try_from(sizes.axis).unwrap_or(15);
    let label = TextStyle::from(
        (FAMILY, sizes.axis)
            .into_font()
            .transform(FontTransform::Rotate270),
    )
    .color(&BLACK)
    .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(
        map.value_label.clone(),
        (x, top + bar_h / 2),
        label,
    ))
    .map_err(draw_error)
}

/// An axis label: the tick value to 9 decimals, so that the rounding of the cell edges
/// shows neither as digits nor as `-0`.
fn axis_tick(v: &f64) -> String {
    format!("{}", (v * 1e9).round() / 1e9 + 0.0)
}

/// A colour-bar label: three significant digits, in exponent notation when very small or
/// large.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = if a >= 100.0 {
            0
        } else if a >= 10.0 {
            1
        } else if a >= 1.0 {
            2
        } else {
            3
        };
        format!("{v:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(scale: Scale, values: Vec<f64>) -> HeatMap {
        HeatMap {
            title: "m".into(),
            x_label: "x (m)".into(),
            y_label: "y (rad)".into(),
            value_label: "v".into(),
            xs: vec![0.0, 1.0, 2.0],
            ys: vec![-1.0, 1.0],
            values,
            scale,
        }
    }

    #[test]
    fn cells_reach_halfway_to_their_neighbours() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0]), vec![1.5, 2.5]);
        assert_eq!(axis_tick(&-1e-17), "0");
        assert_eq!(axis_tick(&0.30000000000000004), "0.3");
    }

    #[test]
    fn colours_follow_the_scale_and_missing_values_are_grey() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        let log = map(Scale::Log, vec![1.0, 10.0, 100.0, 0.0, -1.0, f64::NAN]);
        assert_eq!(value_range(&log), Some((0.0, 2.0)));
        assert_eq!(colour_of(&Scale::Log, 10.0, (0.0, 2.0)), viridis(0.5));
        assert_eq!(colour_of(&Scale::Log, 0.0, (0.0, 2.0)), NO_DATA);
        assert_eq!(
            colour_of(&Scale::Linear, f64::INFINITY, (0.0, 2.0)),
            NO_DATA
        );
        let flag = Scale::Flag {
            yes: "yes".into(),
            no: "no".into(),
        };
        assert_eq!(colour_of(&flag, 1.0, (0.0, 1.0)), YES);
        assert_eq!(colour_of(&flag, 0.0, (0.0, 1.0)), NO);
        assert_eq!(colour_of(&flag, 0.5, (0.0, 1.0)), NO_DATA);
        // A constant map still has a range of positive length.
        let (lo, hi) = value_range(&map(Scale::Linear, vec![3.0; 6])).unwrap_or((0.0, 0.0));
        assert!(lo < 3.0 && 3.0 < hi);
        assert_eq!(value_range(&map(Scale::Linear, vec![f64::NAN; 6])), None);
    }

    #[test]
    fn writes_a_png_and_rejects_bad_grids() {
        let dir = std::env::temp_dir().join(format!("parakin-heat-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("heat.png");
        let figure = HeatFigure::new("Heat", 2)
            .with_map(map(Scale::Linear, vec![0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0]))
            .with_map(map(Scale::Log, vec![1e-3, 1e-2, 1.0, 10.0, 1e3, 0.0]))
            .with_map(map(
                Scale::Flag {
                    yes: "reachable".into(),
                    no: "unreachable".into(),
                },
                vec![1.0, 0.0, 1.0, 1.0, f64::NAN, 0.0],
            ))
            .with_map(map(Scale::Linear, vec![f64::NAN; 6]));
        write_heat_png(&path, &figure, 1000, 800).expect("plot");
        let bytes = std::fs::read(&path).expect("read");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let mut short = figure.clone();
        short.maps[1].values.pop();
        assert!(matches!(
            write_heat_png(&path, &short, 1000, 800),
            Err(PlotError::BadGrid { .. })
        ));
        let mut unordered = figure.clone();
        unordered.maps[0].xs = vec![0.0, 2.0, 1.0];
        assert!(matches!(
            write_heat_png(&path, &unordered, 1000, 800),
            Err(PlotError::BadGrid { .. })
        ));
        assert_eq!(
            write_heat_png(&path, &HeatFigure::new("", 2), 1000, 800),
            Err(PlotError::NoPanels)
        );
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }
}
