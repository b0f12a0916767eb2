//! The plants over the whole experiment (`parakin bench`'s `plant` figures): the default
//! integrator's and the reference's (RK4 at 10 substeps, 0.1 ms) real-time factors over
//! the paper's experiment (`parakin paper`: its gains, both scenarios, every strategy), and
//! the accuracy contract of the default — the largest relative deviation of any figure of
//! the experiment from the reference's.
//!
//! The contract is measured with sensor noise and encoder quantisation off. With them on,
//! a rounding-level change of the state can flip an encoder count, and the noise-level
//! figures then move by several per cent between any two integrators (RK4 at 0.05 ms
//! against 0.1 ms included): that deviation is reported beside it
//! ([`PlantFigures::accuracy_with_noise`]) but measures the figures' sensitivity, not the
//! integrator.

use super::timer::thread_time;
use crate::cli::CliError;
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{GainRule, RunOptions, Scenario, run_reference};
use parakin_sim::plant::Integrator;
use serde_json::Value;

/// The largest relative deviation the accuracy contract allows.
pub(super) const CONTRACT: f64 = 0.005;

/// The plants over the experiment.
#[derive(Debug, Clone)]
pub(super) struct PlantFigures {
    /// The default integrator and its substeps.
    pub(super) integrator: (Integrator, usize),
    /// Simulated seconds per second of the thread's CPU time ([`super::timer::CLOCK`]) of
    /// the noise-free runs with the default integrator (the identified-model runs, whose
    /// time is mostly their identification, excluded).
    pub(super) real_time_factor: f64,
    /// The same with RK4 at 10 substeps.
    pub(super) reference_real_time_factor: f64,
    /// The largest relative deviation of a figure from the reference's, noise off.
    pub(super) accuracy: f64,
    /// Which figure that is (its path in paper.json's layout).
    pub(super) worst: String,
    /// The same deviation with noise and quantisation on.
    pub(super) accuracy_with_noise: f64,
}

/// The experiment run with the default integrator and with the reference, noise off and
/// on, timed and compared.
pub(super) fn figures() -> Result<PlantFigures, CliError> {
    // The paper's experiment: its gains (no synthesis in the runs' time), noise off.
    let default = RunOptions {
        gains: GainRule::Paper,
        noise: false,
        ..RunOptions::default()
    };
    let reference = RunOptions {
        integrator: Integrator::Rk4,
        substeps: 10,
        ..default
    };
    let (figures, real_time_factor) = experiment(&default)?;
    let (reference_figures, reference_real_time_factor) = experiment(&reference)?;
    let (accuracy, worst) = largest_deviation(&figures, &reference_figures)?;
    let noisy = |o: RunOptions| RunOptions { noise: true, ..o };
    let (noisy_figures, _) = experiment(&noisy(default))?;
    let (noisy_reference, _) = experiment(&noisy(reference))?;
    let (accuracy_with_noise, _) = largest_deviation(&noisy_figures, &noisy_reference)?;
    Ok(PlantFigures {
        integrator: (default.integrator, default.substeps),
        real_time_factor,
        reference_real_time_factor,
        accuracy,
        worst,
        accuracy_with_noise,
    })
}

/// Every strategy in both scenarios with `options`: the figures of every run as numbers
/// with their paths (`/scenarios/SCENARIO/STRATEGY/figure`), and the real-time factor.
fn experiment(options: &RunOptions) -> Result<(Vec<(String, f64)>, f64), CliError> {
    let (mut figures, mut simulated, mut cpu) = (Vec::new(), 0.0, 0.0);
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in Strategy::ALL {
            let start = thread_time();
            let result = run_reference(strategy, scenario, ControlConfig::default(), options)
                .map_err(|e| CliError::Message(format!("experiment: {e}")))?;
            if strategy != Strategy::IdentifiedModel {
                cpu += thread_time().saturating_sub(start).as_secs_f64();
                simulated += options.end - options.start;
            }
            let json = crate::report::json(std::slice::from_ref(&result));
            flatten_numbers(&json, String::new(), &mut figures);
        }
    }
    Ok((figures, simulated / cpu))
}

/// The largest relative deviation of `figures` from `reference` (the absolute value where
/// the reference is 0) and the figure's path; an error where the two differ in shape.
fn largest_deviation(
    figures: &[(String, f64)],
    reference: &[(String, f64)],
) -> Result<(f64, String), CliError> {
    if figures.len() != reference.len() {
        return Err(CliError::Message(format!(
            "the experiment's figures differ in number: {} against {}",
            figures.len(),
            reference.len()
        )));
    }
    let mut worst = (0.0f64, String::from("—"));
    for ((path, value), (reference_path, reference_value)) in figures.iter().zip(reference) {
        if path != reference_path {
            return Err(CliError::Message(format!(
                "the experiment's figures differ in shape: {path} against {reference_path}"
            )));
        }
        let deviation = if *reference_value == 0.0 {
            value.abs()
        } else {
            (value - reference_value).abs() / reference_value.abs()
        };
        // `!(≤)`: a NaN deviation is the worst.
        if !(deviation <= worst.0) {
            worst = (deviation, path.clone());
        }
    }
    Ok(worst)
}

/// Every number in `value` with its path (`PREFIX/key/key/...`), in document order.
fn flatten_numbers(value: &Value, path: String, out: &mut Vec<(String, f64)>) {
    match value {
        Value::Number(n) => out.push((path, n.as_f64().unwrap_or(f64::NAN))),
        Value::Object(map) => {
            for (k, v) in map {
                flatten_numbers(v, format!("{path}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                flatten_numbers(v, format!("{path}/{i}"), out);
            }
        }
        Value::Null | Value::Bool(_) | Value::String(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn deviations_are_relative_and_located() {
        let mut a = Vec::new();
        flatten_numbers(
            &json!({"x": {"peak": 1.01, "rms": [2.0, 0.0]}}),
            "n".into(),
            &mut a,
        );
        let mut b = Vec::new();
        flatten_numbers(
            &json!({"x": {"peak": 1.0, "rms": [2.0, 0.0]}}),
            "n".into(),
            &mut b,
        );
        assert_eq!(a[0].0, "n/x/peak");
        let (d, path) = largest_deviation(&a, &b).unwrap();
        assert!((d - 0.01).abs() < 1e-12 && path == "n/x/peak", "{d} {path}");
        assert!(largest_deviation(&a, &b[..2]).is_err());
    }
}
