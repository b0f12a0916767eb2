//! Draws the figure of the dyad's angle and branch conventions in docs/spec.md, with the
//! project's own plotting code: `cargo run --release -p parakin --example dyad_figure --
//! docs/figures/dyad.png`.
//!
//! A planar dyad seen down its axis n (out of the page): the pivot B at the origin, the zero
//! direction z along x, w = n × z along y, a crank of a = 1, a distal link of b = 1.3 and
//! the far point P = (0.6, 1.8). Both assemblies are drawn from the closed form of
//! `codegen/src/derive/dyads.rs`; θ of the positive one is marked by an arc.

use parakin_plot::{Figure, Panel, PlotSeries, write_png};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: dyad_figure OUT.png")?;
    let (a, b) = (1.0f64, 1.3f64);
    let p = [0.6f64, 1.8f64];
    // d = P − B in the (z, w) plane; k = (|d|² + a² − b²)/(2a), s = √(ρ² − k²).
    let (dz, dw) = (p[0], p[1]);
    let rho2 = dz * dz + dw * dw;
    let k = (rho2 + a * a - b * b) / (2.0 * a);
    let s = (rho2 - k * k).sqrt();
    let tip = |sigma: f64| {
        let (c, sn) = (
            (k * dz + sigma * s * dw) / rho2,
            (k * dw - sigma * s * dz) / rho2,
        );
        [a * c, a * sn]
    };
    let (positive, negative) = (tip(1.0), tip(-1.0));
    // n·(r × (P − C)) for the check that the positive tip is the positive branch.
    let cross = |c: [f64; 2]| c[0] * (p[1] - c[1]) - c[1] * (p[0] - c[0]);
    assert!(cross(positive) > 0.0 && cross(negative) < 0.0);
    let theta = positive[1].atan2(positive[0]);
    let line = |name: &str, from: [f64; 2], to: [f64; 2]| {
        PlotSeries::new(name, vec![from[0], to[0]], vec![from[1], to[1]])
    };
    let circle: Vec<f64> = (0..=120)
        .map(|i| i as f64 * std::f64::consts::TAU / 120.0)
        .collect();
    let arc: Vec<f64> = (0..=40).map(|i| theta * i as f64 / 40.0).collect();
    let origin = [0.0, 0.0];
    let panel = Panel::new(
        "n out of the page; B at the origin, P = (0.6, 1.8), a = 1, b = 1.3",
        "along z = `zero` (m)",
        "along w = n × z (m)",
    )
    .with_series(line(
        "crank, branch = \"positive\": n·(crank × (P − C)) > 0",
        origin,
        positive,
    ))
    .with_series(line("its distal link C → P", positive, p))
    .with_series(line("crank, branch = \"negative\"", origin, negative))
    .with_series(line("its distal link C → P", negative, p))
    .with_series(line("θ = 0: the crank along z", origin, [1.25, 0.0]))
    .with_series(PlotSeries::new(
        format!("θ = {theta:.2} rad (positive branch), from z towards w"),
        arc.iter().map(|t| 0.45 * t.cos()).collect(),
        arc.iter().map(|t| 0.45 * t.sin()).collect(),
    ))
    .with_series(PlotSeries::new(
        "circle of the crank tip, radius a",
        circle.iter().map(|t| a * t.cos()).collect(),
        circle.iter().map(|t| a * t.sin()).collect(),
    ))
    .with_series(PlotSeries::new(
        "circle of radius b about P",
        circle.iter().map(|t| p[0] + b * t.cos()).collect(),
        circle.iter().map(|t| p[1] + b * t.sin()).collect(),
    ));
    let figure = Figure::new("The dyad limb: crank angle θ and branch").with_panel(panel);
    write_png(path.as_ref(), &figure, 1500, 1000)?;
    Ok(())
}
