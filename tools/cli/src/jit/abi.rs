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
//! side fails to compile here instead of being dropped. The encodings are in the
//! submodules: the shared values in `codec`, a run's options and result in `run`, the
//! identification's options and report in `identification`, the dense operations in
//! `dense`, the gains' synthesis in [`tuning`].

mod codec;
mod dense;
mod identification;
mod run;
pub mod tuning;

pub use codec::{Decoder, Encoder};
pub use dense::{DenseRequest, answer};
pub use identification::{decode_report, encode_report};
pub use run::{decode_run, encode_run};
pub use tuning::Tuning;

use codec::{control, get_control, get_role, get_scenario, get_strategy, role, scenario, strategy};
use core::ffi::c_void;
use identification::{get_identification_options, identification_options};
use parakin_kernel::Role;
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, Scenario};
use parakin_sim::identification::Options;
use run::{get_run_options, run_options};

/// Version of this interface; a library of another is rebuilt.
pub const ABI: u32 = 4;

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
