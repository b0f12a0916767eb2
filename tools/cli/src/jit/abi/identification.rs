//! [`Request::Identify`](super::Request::Identify)'s options and its answer: the encodings
//! of the identification's `Options` and of its `Report`.

use super::codec::{Decoder, Encoder, static_name};
use parakin_sim::experiment::GainRule;
use parakin_sim::identification::consistency::Consistency;
use parakin_sim::identification::report::{Estimate, ForceComparison, Report};
use parakin_sim::identification::{ExcitationOptions, Options, PredictionError};

pub(super) fn identification_options(e: &mut Encoder, o: &Options) {
    let Options {
        excitation,
        gains,
        dt,
        substeps,
        start,
        duration,
        cutoff,
        edge,
        row_step,
        noise,
        seed,
        coulomb_velocity,
        layout_states,
        reversal_velocity,
        max_cutoff,
        band_fraction,
        prior_relative,
    } = *o;
    let ExcitationOptions {
        period,
        harmonics,
        fill,
        candidates,
        sweeps,
        instants,
        seed: excitation_seed,
    } = excitation;
    e.f64(period)
        .usize(harmonics)
        .f64(fill)
        .usize(candidates)
        .usize(sweeps)
        .usize(instants)
        .u64(excitation_seed);
    e.f64(dt)
        .usize(substeps)
        .f64(start)
        .f64(duration)
        .f64(cutoff)
        .f64(edge)
        .f64(row_step)
        .bool(noise)
        .u64(seed)
        .f64(coulomb_velocity)
        .usize(layout_states)
        .f64(reversal_velocity)
        .f64(prior_relative)
        .f64(max_cutoff)
        .f64(band_fraction)
        .u64(match gains {
            GainRule::Synthesised => 0,
            GainRule::Paper => 1,
        });
}

pub(super) fn get_identification_options(d: &mut Decoder<'_>) -> Result<Options, String> {
    let excitation = ExcitationOptions {
        period: d.f64()?,
        harmonics: d.usize()?,
        fill: d.f64()?,
        candidates: d.usize()?,
        sweeps: d.usize()?,
        instants: d.usize()?,
        seed: d.u64()?,
    };
    Ok(Options {
        excitation,
        dt: d.f64()?,
        substeps: d.usize()?,
        start: d.f64()?,
        duration: d.f64()?,
        cutoff: d.f64()?,
        edge: d.f64()?,
        row_step: d.f64()?,
        noise: d.bool()?,
        seed: d.u64()?,
        coulomb_velocity: d.f64()?,
        layout_states: d.usize()?,
        reversal_velocity: d.f64()?,
        prior_relative: d.f64()?,
        max_cutoff: d.f64()?,
        band_fraction: d.f64()?,
        gains: match d.u64()? {
            0 => GainRule::Synthesised,
            1 => GainRule::Paper,
            v => return Err(format!("unknown gain rule {v}")),
        },
    })
}

fn estimates(e: &mut Encoder, v: &[Estimate]) {
    e.usize(v.len());
    for x in v {
        let Estimate {
            name,
            value,
            standard_deviation,
            truth,
        } = x;
        e.str(name).f64(*value).f64(*standard_deviation).f64(*truth);
    }
}

fn get_estimates(d: &mut Decoder<'_>) -> Result<Vec<Estimate>, String> {
    (0..d.len()?)
        .map(|_| {
            Ok(Estimate {
                name: d.string()?,
                value: d.f64()?,
                standard_deviation: d.f64()?,
                truth: d.f64()?,
            })
        })
        .collect()
}

fn prediction(e: &mut Encoder, p: &PredictionError) {
    let PredictionError {
        joint_rms,
        joint_relative,
        force_drive_torque_rms,
        force_drive_torque_relative,
    } = *p;
    e.f64(joint_rms)
        .f64(joint_relative)
        .f64(force_drive_torque_rms)
        .f64(force_drive_torque_relative);
}

fn get_prediction(d: &mut Decoder<'_>) -> Result<PredictionError, String> {
    Ok(PredictionError {
        joint_rms: d.f64()?,
        joint_relative: d.f64()?,
        force_drive_torque_rms: d.f64()?,
        force_drive_torque_relative: d.f64()?,
    })
}

/// The encoded identification report.
pub fn encode_report(r: &Report) -> Vec<u8> {
    let Report {
        mechanism,
        scenario: sc,
        parameters,
        base_parameters,
        friction,
        excitation_condition_number,
        condition_number,
        residual_rms,
        fit_residual_rms,
        noise_sigma,
        cutoff,
        consistency,
        validation,
        validation_nominal,
        validation_forces,
        truth_error_base,
        truth_error_sigmas,
        truth_error_friction,
        rows,
        samples,
        saturated_samples,
        identification_seconds,
        design_seconds,
    } = r;
    let Consistency {
        violations,
        base_shift,
        projections,
    } = consistency;
    let ForceComparison {
        drives,
        times,
        measured,
        identified,
        nominal,
    } = validation_forces;
    let mut e = Encoder::default();
    e.str(mechanism).str(sc).usize(parameters.len());
    for (name, value) in parameters {
        e.str(name).f64(*value);
    }
    estimates(&mut e, base_parameters);
    estimates(&mut e, friction);
    e.f64(*excitation_condition_number)
        .f64(*condition_number)
        .f64(*residual_rms)
        .f64(*fit_residual_rms)
        .f64(*noise_sigma)
        .f64(*cutoff);
    e.usize(violations.len());
    for v in violations {
        e.str(v);
    }
    e.f64(*base_shift).usize(*projections);
    prediction(&mut e, validation);
    prediction(&mut e, validation_nominal);
    e.usizes(drives)
        .f64s(times)
        .f64s2(measured)
        .f64s2(identified)
        .f64s2(nominal);
    e.f64(*truth_error_base)
        .f64(*truth_error_sigmas)
        .f64(*truth_error_friction)
        .usize(*rows)
        .usize(*samples)
        .usize(*saturated_samples)
        .f64(*identification_seconds)
        .f64(*design_seconds);
    e.finish()
}

/// The identification report of `bytes`.
pub fn decode_report(bytes: &[u8]) -> Result<Report, String> {
    let mut d = Decoder::new(bytes);
    let mechanism = d.string()?;
    let scenario = static_name(d.string()?);
    let parameters = (0..d.len()?)
        .map(|_| Ok((d.string()?, d.f64()?)))
        .collect::<Result<_, String>>()?;
    let report = Report {
        mechanism,
        scenario,
        parameters,
        base_parameters: get_estimates(&mut d)?,
        friction: get_estimates(&mut d)?,
        excitation_condition_number: d.f64()?,
        condition_number: d.f64()?,
        residual_rms: d.f64()?,
        fit_residual_rms: d.f64()?,
        noise_sigma: d.f64()?,
        cutoff: d.f64()?,
        consistency: Consistency {
            violations: (0..d.len()?)
                .map(|_| d.string())
                .collect::<Result<_, _>>()?,
            base_shift: d.f64()?,
            projections: d.usize()?,
        },
        validation: get_prediction(&mut d)?,
        validation_nominal: get_prediction(&mut d)?,
        validation_forces: ForceComparison {
            drives: d.usizes()?,
            times: d.f64s()?,
            measured: d.f64s2()?,
            identified: d.f64s2()?,
            nominal: d.f64s2()?,
        },
        truth_error_base: d.f64()?,
        truth_error_sigmas: d.f64()?,
        truth_error_friction: d.f64()?,
        rows: d.usize()?,
        samples: d.usize()?,
        saturated_samples: d.usize()?,
        identification_seconds: d.f64()?,
        design_seconds: d.f64()?,
    };
    d.end()?;
    Ok(report)
}
