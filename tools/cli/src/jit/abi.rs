//! The interface between `parakin` and the library it builds for one spec ([`super`]):
//! compiled into both, from this one file (the library's copy is written into the cache with
//! its sources), so both sides always agree on it. It knows only `std`, `parakin-runtime`,
//! `parakin-kernel` and the generic part of `parakin-sim`.
//!
//! **Functions of the library** (C ABI, every buffer a pointer and a length):
//!
//! * `parakin_jit_abi() -> u32`: [`ABI`];
//! * `parakin_jit_key(out: *mut *const u8, len: *mut usize)`: the key it was built for,
//!   `PARAKIN-VERSION BUILD-ID SPEC-HASH` (see `super::cache`), a static string;
//! * `parakin_jit_call(host, trajectory, request, len, out, out_len) -> i32`: one
//!   [`Request`]; on [`OK`] `out` holds its encoded answer, else a UTF-8 message;
//! * `parakin_jit_free(ptr, len)`: frees an answer.
//!
//! **Functions of the loading program**, in the [`Host`] table it passes with every call:
//! the dense linear algebra (`parakin_sim::dense`, which the library does not compile) and
//! the trajectory's samples.
//!
//! Values are encoded in a flat little-endian form: every `f64` by its bits, so figures
//! cross unchanged. Every struct is destructured field by field, so a field added on either
//! side fails to compile here instead of being dropped.

mod codec;
pub mod tuning;

pub use codec::{Decoder, Encoder};
pub use tuning::Tuning;

use codec::{control, get_control, get_role, role};
use core::ffi::c_void;
use parakin_kernel::Role;
use parakin_runtime::{ControlConfig, GuardCounts, Strategy};
use parakin_sim::dense::{Matrix, PivotedQr, ThinSvd};
use parakin_sim::experiment::{
    Divergence, ForceSeries, GainRule, Metrics, RunOptions, RunResult, Scenario, Tracking,
};
use parakin_sim::faults::Injected;
use parakin_sim::identification::consistency::Consistency;
use parakin_sim::identification::report::{Estimate, ForceComparison, Report};
use parakin_sim::identification::{ExcitationOptions, Options, PredictionError};
use parakin_sim::plant::Integrator;

/// Version of this interface; a library of another is rebuilt.
pub const ABI: u32 = 3;

/// `parakin_jit_call` succeeded.
pub const OK: i32 = 0;
/// `parakin_jit_call` failed; the answer is the message.
pub const FAILED: i32 = 1;

/// `parakin_jit_abi`.
pub type AbiFn = unsafe extern "C" fn() -> u32;
/// `parakin_jit_key`.
pub type KeyFn = unsafe extern "C" fn(out: *mut *const u8, len: *mut usize);
/// `parakin_jit_call`.
pub type CallFn = unsafe extern "C" fn(
    host: *const Host,
    trajectory: *const c_void,
    request: *const u8,
    len: usize,
    out: *mut *mut u8,
    out_len: *mut usize,
) -> i32;
/// `parakin_jit_free`.
pub type FreeFn = unsafe extern "C" fn(ptr: *mut u8, len: usize);

/// What the loading program lends the library for a call.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Host {
    /// [`ABI`] of the loading program.
    pub abi: u32,
    /// One dense operation: an encoded [`DenseRequest`] in, its encoded answer (or a
    /// message, on a non-[`OK`] return) out, to be freed with `free`.
    pub dense: unsafe extern "C" fn(
        request: *const u8,
        len: usize,
        out: *mut *mut u8,
        out_len: *mut usize,
    ) -> i32,
    /// Frees an answer of `dense`.
    pub free: unsafe extern "C" fn(ptr: *mut u8, len: usize),
    /// The trajectory of the call at `t`: q, q̇, q̈ into `out` (3·`n` values).
    pub sample: unsafe extern "C" fn(trajectory: *const c_void, t: f64, out: *mut f64, n: usize),
}

/// A buffer handed across the interface: a boxed slice, freed by the side that made it.
pub fn into_raw(bytes: Vec<u8>) -> (*mut u8, usize) {
    let boxed = bytes.into_boxed_slice();
    let len = boxed.len();
    (Box::into_raw(boxed).cast::<u8>(), len)
}

/// Frees a buffer of [`into_raw`].
///
/// # Safety
/// `ptr` and `len` come from one call of [`into_raw`] of this side, not freed before.
pub unsafe fn free_raw(ptr: *mut u8, len: usize) {
    if !ptr.is_null() {
        // SAFETY: the caller's contract: a boxed slice of `len` bytes from `into_raw`.
        drop(unsafe { Box::from_raw(core::ptr::slice_from_raw_parts_mut(ptr, len)) });
    }
}

/// A copy of the `len` bytes at `ptr`.
///
/// # Safety
/// `ptr` points to `len` readable bytes (or is null with `len` 0).
pub unsafe fn copy_raw(ptr: *const u8, len: usize) -> Vec<u8> {
    if ptr.is_null() || len == 0 {
        return Vec::new();
    }
    // SAFETY: the caller's contract.
    unsafe { core::slice::from_raw_parts(ptr, len) }.to_vec()
}

/// What the library is asked.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// Its mechanism's name, sizes and roles ([`Description`]).
    Describe,
    /// One run of `parakin_sim::experiment::run` along the call's trajectory.
    Run {
        /// The strategy.
        strategy: Strategy,
        /// The scenario.
        scenario: Scenario,
        /// The controllers' configuration.
        control: ControlConfig,
        /// The run's options.
        options: RunOptions,
    },
    /// `parakin_sim::identification::report::run`.
    Identify {
        /// The plant's scenario.
        scenario: Scenario,
        /// The identification's options.
        options: Options,
    },
    /// [`Tuning::of`] the library's mechanism.
    Tune {
        /// The control period, s.
        period: f64,
        /// The computation delay, in periods.
        delay: f64,
    },
}

/// The compiled mechanism of a library.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    /// `Mechanism::NAME`.
    pub name: String,
    /// FNV-1a 64 hash of the spec text it was generated from.
    pub spec_hash: u64,
    /// N.
    pub dof: usize,
    /// A.
    pub actuators: usize,
    /// P.
    pub parameters: usize,
    /// The actuators' roles.
    pub roles: Vec<Role>,
}

/// One dense operation of `parakin_sim::dense::Backend`.
#[derive(Debug, Clone, PartialEq)]
pub enum DenseRequest {
    /// `col_piv_qr(w)`.
    ColPivQr(Matrix),
    /// `least_squares(w, b)`.
    LeastSquares(Matrix, Vec<f64>),
    /// `thin_svd(w)`.
    ThinSvd(Matrix),
    /// `singular_values(w)`.
    SingularValues(Matrix),
    /// `lu_solve(a, b)`.
    LuSolve(Matrix, Vec<f64>),
    /// `inverse_quadratic_forms(m, rows)`.
    InverseQuadraticForms(Matrix, Matrix),
    /// `gram(w)`.
    Gram(Matrix),
}

/// A `&'static str` of `name`: the known one where there is one (a scenario's), else
/// leaked once per distinct name.
fn static_name(name: String) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    for known in [Scenario::NOMINAL, Scenario::MISMATCH, Scenario::FAULTS] {
        if known.name == name {
            return known.name;
        }
    }
    let Ok(mut names) = NAMES.lock() else {
        return Box::leak(name.into_boxed_str());
    };
    if let Some(found) = names.iter().find(|n| **n == name) {
        return found;
    }
    let leaked: &'static str = Box::leak(name.into_boxed_str());
    names.push(leaked);
    leaked
}

fn strategy(e: &mut Encoder, s: Strategy) {
    e.str(s.key());
}

fn get_strategy(d: &mut Decoder<'_>) -> Result<Strategy, String> {
    let key = d.string()?;
    Strategy::ALL
        .into_iter()
        .find(|s| s.key() == key)
        .ok_or_else(|| format!("unknown strategy `{key}`"))
}

fn scenario(e: &mut Encoder, s: &Scenario) {
    let Scenario {
        name,
        mass_scale,
        payload,
        known_friction,
        faults,
    } = *s;
    e.str(name)
        .f64(mass_scale)
        .f64(payload)
        .bool(known_friction)
        .bool(faults);
}

fn get_scenario(d: &mut Decoder<'_>) -> Result<Scenario, String> {
    Ok(Scenario {
        name: static_name(d.string()?),
        mass_scale: d.f64()?,
        payload: d.f64()?,
        known_friction: d.bool()?,
        faults: d.bool()?,
    })
}

fn run_options(e: &mut Encoder, o: &RunOptions) {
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

fn get_run_options(d: &mut Decoder<'_>) -> Result<RunOptions, String> {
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

fn identification_options(e: &mut Encoder, o: &Options) {
    let Options {
        excitation,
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
        .f64(band_fraction);
}

fn get_identification_options(d: &mut Decoder<'_>) -> Result<Options, String> {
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
    })
}

impl Request {
    /// The encoded request.
    pub fn encode(&self) -> Vec<u8> {
        let mut e = Encoder::default();
        match self {
            Request::Describe => {
                e.u64(0);
            }
            Request::Run {
                strategy: s,
                scenario: sc,
                control: c,
                options: o,
            } => {
                e.u64(1);
                strategy(&mut e, *s);
                scenario(&mut e, sc);
                control(&mut e, c);
                run_options(&mut e, o);
            }
            Request::Identify {
                scenario: sc,
                options: o,
            } => {
                e.u64(2);
                scenario(&mut e, sc);
                identification_options(&mut e, o);
            }
            Request::Tune { period, delay } => {
                e.u64(3).f64(*period).f64(*delay);
            }
        }
        e.finish()
    }

    /// The request of `bytes`.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut d = Decoder::new(bytes);
        let request = match d.u64()? {
            0 => Request::Describe,
            1 => Request::Run {
                strategy: get_strategy(&mut d)?,
                scenario: get_scenario(&mut d)?,
                control: get_control(&mut d)?,
                options: get_run_options(&mut d)?,
            },
            2 => Request::Identify {
                scenario: get_scenario(&mut d)?,
                options: get_identification_options(&mut d)?,
            },
            3 => Request::Tune {
                period: d.f64()?,
                delay: d.f64()?,
            },
            v => return Err(format!("unknown request {v}")),
        };
        d.end()?;
        Ok(request)
    }
}

impl Description {
    /// The encoded description.
    pub fn encode(&self) -> Vec<u8> {
        let Description {
            name,
            spec_hash,
            dof,
            actuators,
            parameters,
            roles,
        } = self;
        let mut e = Encoder::default();
        e.str(name)
            .u64(*spec_hash)
            .usize(*dof)
            .usize(*actuators)
            .usize(*parameters)
            .usize(roles.len());
        for r in roles {
            role(&mut e, *r);
        }
        e.finish()
    }

    /// The description of `bytes`.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut d = Decoder::new(bytes);
        let name = d.string()?;
        let spec_hash = d.u64()?;
        let (dof, actuators, parameters) = (d.usize()?, d.usize()?, d.usize()?);
        let roles = (0..d.len()?)
            .map(|_| get_role(&mut d))
            .collect::<Result<_, _>>()?;
        d.end()?;
        Ok(Description {
            name,
            spec_hash,
            dof,
            actuators,
            parameters,
            roles,
        })
    }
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

impl DenseRequest {
    /// The encoded request.
    pub fn encode(&self) -> Vec<u8> {
        let mut e = Encoder::default();
        match self {
            DenseRequest::ColPivQr(w) => e.u64(0).matrix(w),
            DenseRequest::LeastSquares(w, b) => e.u64(1).matrix(w).f64s(b),
            DenseRequest::ThinSvd(w) => e.u64(2).matrix(w),
            DenseRequest::SingularValues(w) => e.u64(3).matrix(w),
            DenseRequest::LuSolve(a, b) => e.u64(4).matrix(a).f64s(b),
            DenseRequest::InverseQuadraticForms(m, rows) => e.u64(5).matrix(m).matrix(rows),
            DenseRequest::Gram(w) => e.u64(6).matrix(w),
        };
        e.finish()
    }

    /// The request of `bytes`.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut d = Decoder::new(bytes);
        let request = match d.u64()? {
            0 => DenseRequest::ColPivQr(d.matrix()?),
            1 => DenseRequest::LeastSquares(d.matrix()?, d.f64s()?),
            2 => DenseRequest::ThinSvd(d.matrix()?),
            3 => DenseRequest::SingularValues(d.matrix()?),
            4 => DenseRequest::LuSolve(d.matrix()?, d.f64s()?),
            5 => DenseRequest::InverseQuadraticForms(d.matrix()?, d.matrix()?),
            6 => DenseRequest::Gram(d.matrix()?),
            v => return Err(format!("unknown dense operation {v}")),
        };
        d.end()?;
        Ok(request)
    }

    /// Runs the request on `backend`; the encoded answer.
    pub fn answer(&self, backend: &dyn parakin_sim::dense::Backend) -> Result<Vec<u8>, String> {
        let mut e = Encoder::default();
        match self {
            DenseRequest::ColPivQr(w) => {
                let PivotedQr { r, forward } = backend.col_piv_qr(w)?;
                e.matrix(&r).usizes(&forward);
            }
            DenseRequest::LeastSquares(w, b) => {
                e.f64s(&backend.least_squares(w, b)?);
            }
            DenseRequest::ThinSvd(w) => {
                let ThinSvd { singular_values, v } = backend.thin_svd(w)?;
                e.f64s(&singular_values).matrix(&v);
            }
            DenseRequest::SingularValues(w) => {
                e.f64s(&backend.singular_values(w)?);
            }
            DenseRequest::LuSolve(a, b) => optional(&mut e, backend.lu_solve(a, b)?),
            DenseRequest::InverseQuadraticForms(m, rows) => {
                optional(&mut e, backend.inverse_quadratic_forms(m, rows)?)
            }
            DenseRequest::Gram(w) => {
                e.matrix(&backend.gram(w)?);
            }
        }
        Ok(e.finish())
    }
}

fn optional(e: &mut Encoder, v: Option<Vec<f64>>) {
    match v {
        None => {
            e.bool(false);
        }
        Some(v) => {
            e.bool(true).f64s(&v);
        }
    }
}

fn get_optional(d: &mut Decoder<'_>) -> Result<Option<Vec<f64>>, String> {
    Ok(if d.bool()? { Some(d.f64s()?) } else { None })
}

/// Decoders of the answers to [`DenseRequest`]s, one per operation.
pub mod answer {
    use super::*;

    fn read<T>(
        bytes: &[u8],
        f: impl FnOnce(&mut Decoder<'_>) -> Result<T, String>,
    ) -> Result<T, String> {
        let mut d = Decoder::new(bytes);
        let v = f(&mut d)?;
        d.end()?;
        Ok(v)
    }

    /// Of [`DenseRequest::ColPivQr`].
    pub fn col_piv_qr(bytes: &[u8]) -> Result<PivotedQr, String> {
        read(bytes, |d| {
            Ok(PivotedQr {
                r: d.matrix()?,
                forward: d.usizes()?,
            })
        })
    }

    /// Of [`DenseRequest::LeastSquares`] and [`DenseRequest::SingularValues`].
    pub fn values(bytes: &[u8]) -> Result<Vec<f64>, String> {
        read(bytes, |d| d.f64s())
    }

    /// Of [`DenseRequest::ThinSvd`].
    pub fn thin_svd(bytes: &[u8]) -> Result<ThinSvd, String> {
        read(bytes, |d| {
            Ok(ThinSvd {
                singular_values: d.f64s()?,
                v: d.matrix()?,
            })
        })
    }

    /// Of [`DenseRequest::Gram`].
    pub fn matrix(bytes: &[u8]) -> Result<Matrix, String> {
        read(bytes, |d| d.matrix())
    }

    /// Of [`DenseRequest::LuSolve`] and [`DenseRequest::InverseQuadraticForms`].
    pub fn optional_values(bytes: &[u8]) -> Result<Option<Vec<f64>>, String> {
        read(bytes, get_optional)
    }
}
