//! A run's files: one CSV row per grid point and one heat-map figure per slice.

use super::map::SliceMap;
use crate::floats::format_float;
use parakin_plot::{HeatFigure, HeatMap, Scale};
use std::io::Write;

/// The CSV header.
pub const CSV_HEADER: &str = "first,second,first_value,second_value,reachable,why_not,\
sigma_min_J_nr,condition_J_nr,sigma_min_J_r,condition_J_r,max_force,max_force_actuator,\
force_utilisation";

/// A number for the CSV: shortest exact form, `inf` for +∞, empty when absent.
fn cell(v: Option<f64>) -> String {
    match v {
        None => String::new(),
        Some(x) if x == f64::INFINITY => "inf".into(),
        Some(x) => format_float(x),
    }
}

/// Writes every point of every slice as CSV: the pair's names, its two values, whether
/// reachable (`true`/`false`) and why not (`;`-separated tokens), σ_min and condition of
/// J_nr and J_r, max |f_r,i|, its actuator (1-based) and max |f_r,i| / limit_i. A value
/// that cannot be computed at a point is an empty cell.
pub fn write_csv(out: &mut dyn Write, maps: &[SliceMap], names: &[String]) -> std::io::Result<()> {
    writeln!(out, "{CSV_HEADER}")?;
    for map in maps {
        let (a, b) = map.pair.names(names).map_err(std::io::Error::other)?;
        if map.points.len() != map.xs.len() * map.ys.len() {
            return Err(std::io::Error::other(format!(
                "slice {a} × {b}: {} points on a {}×{} grid",
                map.points.len(),
                map.xs.len(),
                map.ys.len()
            )));
        }
        for ((x, y), p) in map.coordinates().zip(&map.points) {
            let why: Vec<String> = p.blockers.iter().map(|b| b.token()).collect();
            writeln!(
                out,
                "{a},{b},{},{},{},{},{},{},{},{},{},{},{}",
                format_float(x),
                format_float(y),
                p.reachable(),
                why.join(";"),
                cell(p.non_redundant.map(|c| c.sigma_min)),
                cell(p.non_redundant.map(|c| c.condition)),
                cell(p.redundant.map(|c| c.sigma_min)),
                cell(p.redundant.map(|c| c.condition)),
                cell(p.holding.map(|h| h.max_force)),
                p.holding
                    .map_or(String::new(), |h| (h.actuator + 1).to_string()),
                cell(p.holding.map(|h| h.utilisation)),
            )?;
        }
    }
    Ok(())
}

/// Names and units of the mapped coordinates, for the axis labels.
pub struct Axes<'a> {
    /// Coordinate names, in the order of q.
    pub names: &'a [String],
    /// Their units.
    pub units: &'a [&'static str],
}

/// The figure of one slice: reachable region, σ_min of J_nr, condition number of J_nr
/// (log scale) and the largest drive force, in a 2×2 grid. An error where the axes name
/// fewer coordinates than the pair needs.
pub fn slice_figure(
    map: &SliceMap,
    axes: &Axes<'_>,
    title: &str,
    force_unit: &str,
) -> Result<HeatFigure, String> {
    let label = |i: usize| -> Result<String, String> {
        match (axes.names.get(i), axes.units.get(i)) {
            (Some(name), Some(unit)) => Ok(format!("{name} ({unit})")),
            _ => Err(format!(
                "slice q{} × q{}: no name or unit for coordinate q{}",
                map.pair.first + 1,
                map.pair.second + 1,
                i + 1
            )),
        }
    };
    let (x_label, y_label) = (label(map.pair.first)?, label(map.pair.second)?);
    let panel = |title: &str, value_label: &str, values: Vec<f64>, scale: Scale| HeatMap {
        title: title.into(),
        x_label: x_label.clone(),
        y_label: y_label.clone(),
        value_label: value_label.into(),
        xs: map.xs.clone(),
        ys: map.ys.clone(),
        values,
        scale,
    };
    let each = |f: &dyn Fn(&super::point::PointReport) -> Option<f64>| -> Vec<f64> {
        map.points
            .iter()
            .map(|p| f(p).unwrap_or(f64::NAN))
            .collect()
    };
    Ok(HeatFigure::new(title, 2)
        .with_map(panel(
            "Reachable: strokes, force limits, J_nr and J_r regular",
            "reachable",
            each(&|p| Some(if p.reachable() { 1.0 } else { 0.0 })),
            Scale::Flag {
                yes: "reachable".into(),
                no: "not reachable".into(),
            },
        ))
        .with_map(panel(
            "Smallest singular value of J_nr",
            "σ_min(J_nr)",
            each(&|p| p.non_redundant.map(|c| c.sigma_min)),
            Scale::Linear,
        ))
        .with_map(panel(
            "Condition number of J_nr (log scale)",
            "cond(J_nr)",
            each(&|p| p.non_redundant.map(|c| c.condition)),
            Scale::Log,
        ))
        .with_map(panel(
            "Largest drive force holding the payload (minimum-norm f_r)",
            &format!("max |f_r,i| ({force_unit})"),
            each(&|p| p.holding.map(|h| h.max_force)),
            Scale::Linear,
        )))
}
