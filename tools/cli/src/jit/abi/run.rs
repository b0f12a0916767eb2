//! [`Request::Run`](super::Request::Run)'s options and its answer: the encodings of
//! `RunOptions` and of the `RunResult` (with its guard counts and injected faults).

use super::codec::{Decoder, Encoder, get_scenario, get_strategy, scenario, strategy};
use parakin_runtime::GuardCounts;
use parakin_sim::experiment::{
    Divergence, ForceSeries, GainRule, Metrics, RunOptions, RunResult, Tracking,
};
use parakin_sim::faults::Injected;
use parakin_sim::plant::Integrator;

pub(super) fn run_options(e: &mut Encoder, o: &RunOptions) {
    let RunOptions {
        gains,
        dt,
        substeps,
        integrator,
        start,
        end,
        noise,
        seed,
        record_every,
    } = *o;
    e.u64(match gains {
        GainRule::Synthesised => 0,
        GainRule::Paper => 1,
    });
    e.f64(dt)
        .usize(substeps)
        .u64(match integrator {
            Integrator::Rk4 => 0,
            Integrator::Multirate => 1,
        })
        .f64(start)
        .f64(end)
        .bool(noise)
        .u64(seed)
        .usize(record_every);
}

pub(super) fn get_run_options(d: &mut Decoder<'_>) -> Result<RunOptions, String> {
    Ok(RunOptions {
        gains: match d.u64()? {
            0 => GainRule::Synthesised,
            1 => GainRule::Paper,
            v => return Err(format!("unknown gain rule {v}")),
        },
        dt: d.f64()?,
        substeps: d.usize()?,
        integrator: match d.u64()? {
            0 => Integrator::Rk4,
            1 => Integrator::Multirate,
            v => return Err(format!("unknown integrator {v}")),
        },
        start: d.f64()?,
        end: d.f64()?,
        noise: d.bool()?,
        seed: d.u64()?,
        record_every: d.usize()?,
    })
}

fn injected(e: &mut Encoder, i: &Injected) {
    let Injected {
        nan,
        spike,
        dropout,
        over_limit,
    } = *i;
    e.u32(nan).u32(spike).u32(dropout).u32(over_limit);
}

fn get_injected(d: &mut Decoder<'_>) -> Result<Injected, String> {
    Ok(Injected {
        nan: d.u32()?,
        spike: d.u32()?,
        dropout: d.u32()?,
        over_limit: d.u32()?,
    })
}

fn guards(e: &mut Encoder, g: &GuardCounts) {
    let GuardCounts {
        non_finite_measurement,
        spike,
        stale_measurement,
        singular_plan,
        singular_pose,
        fk_rejected,
        command_saturated,
        non_finite_command,
        integrator_clamped,
        network_fallback,
        watchdog,
    } = *g;
    for v in [
        non_finite_measurement,
        spike,
        stale_measurement,
        singular_plan,
        singular_pose,
        fk_rejected,
        command_saturated,
        non_finite_command,
        integrator_clamped,
        network_fallback,
        watchdog,
    ] {
        e.u32(v);
    }
}

fn get_guards(d: &mut Decoder<'_>) -> Result<GuardCounts, String> {
    Ok(GuardCounts {
        non_finite_measurement: d.u32()?,
        spike: d.u32()?,
        stale_measurement: d.u32()?,
        singular_plan: d.u32()?,
        singular_pose: d.u32()?,
        fk_rejected: d.u32()?,
        command_saturated: d.u32()?,
        non_finite_command: d.u32()?,
        integrator_clamped: d.u32()?,
        network_fallback: d.u32()?,
        watchdog: d.u32()?,
    })
}

/// The encoded run result.
pub fn encode_run(r: &RunResult) -> Vec<u8> {
    let RunResult {
        diverged,
        tracking,
        strategy: s,
        scenario: sc,
        metrics,
        series,
        guards: g,
        peak_innovation,
        injected: i,
        handled,
    } = r;
    let Metrics {
        internal_force_error_peak,
        internal_force_error_rms,
        drive_error_peak,
        drive_error_rms,
        drive_error_floor_peak,
        drive_error_floor_rms,
        start_transient_drive_error_peak,
        max_abs_weight,
    } = *metrics;
    let ForceSeries {
        time,
        desired,
        error,
    } = series;
    let mut e = Encoder::default();
    strategy(&mut e, *s);
    scenario(&mut e, sc);
    e.f64(internal_force_error_peak)
        .f64(internal_force_error_rms)
        .f64(drive_error_peak)
        .f64(drive_error_rms)
        .f64(drive_error_floor_peak)
        .f64(drive_error_floor_rms)
        .f64(start_transient_drive_error_peak)
        .f64(max_abs_weight);
    e.f64s(time).f64s2(desired).f64s2(error);
    guards(&mut e, g);
    e.f64(*peak_innovation);
    injected(&mut e, i);
    injected(&mut e, handled);
    match diverged {
        None => {
            e.bool(false);
        }
        Some(Divergence { t, reason }) => {
            e.bool(true).f64(*t).str(reason);
        }
    }
    let Tracking { peak, rms } = tracking;
    e.f64s(peak).f64s(rms);
    e.finish()
}

/// The run result of `bytes`.
pub fn decode_run(bytes: &[u8]) -> Result<RunResult, String> {
    let mut d = Decoder::new(bytes);
    let result = RunResult {
        strategy: get_strategy(&mut d)?,
        scenario: get_scenario(&mut d)?,
        metrics: Metrics {
            internal_force_error_peak: d.f64()?,
            internal_force_error_rms: d.f64()?,
            drive_error_peak: d.f64()?,
            drive_error_rms: d.f64()?,
            drive_error_floor_peak: d.f64()?,
            drive_error_floor_rms: d.f64()?,
            start_transient_drive_error_peak: d.f64()?,
            max_abs_weight: d.f64()?,
        },
        series: ForceSeries {
            time: d.f64s()?,
            desired: d.f64s2()?,
            error: d.f64s2()?,
        },
        guards: get_guards(&mut d)?,
        peak_innovation: d.f64()?,
        injected: get_injected(&mut d)?,
        handled: get_injected(&mut d)?,
        diverged: if d.bool()? {
            Some(Divergence {
                t: d.f64()?,
                reason: d.string()?,
            })
        } else {
            None
        },
        tracking: Tracking {
            peak: d.f64s()?,
            rms: d.f64s()?,
        },
    };
    d.end()?;
    Ok(result)
}
