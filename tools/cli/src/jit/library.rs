//! A loaded specialised library and the calls into it.

use super::abi::{self, DenseRequest, Description, Host, Request};
use super::cache::{Entry, Stale};
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, RunResult, Scenario};
use parakin_sim::identification::Options;
use parakin_sim::identification::report::Report;
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};
use std::ffi::c_void;
use std::path::{Path, PathBuf};

/// A trajectory of a run-time number of coordinates, sampled for the library.
pub trait Sampler: Sync {
    /// Its number of coordinates.
    fn dof(&self) -> usize;
    /// q, q̇ and q̈ at `t` into the three slices (each `dof` long).
    fn sample_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]);
}

fn copy(from: &[f64], to: &mut [f64]) {
    for (to, from) in to.iter_mut().zip(from) {
        *to = *from;
    }
}

impl Sampler for SwingTrajectory {
    fn dof(&self) -> usize {
        SwingTrajectory::DOF
    }
    fn sample_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let s = self.sample(t);
        copy(&s.q, q);
        copy(&s.qd, qd);
        copy(&s.qdd, qdd);
    }
}

impl Sampler for parakin_model::trajectory::TrajectoryDescription {
    fn dof(&self) -> usize {
        parakin_model::trajectory::TrajectoryDescription::dof(self)
    }
    fn sample_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let s = self.sample(t);
        copy(&s.q, q);
        copy(&s.qd, qd);
        copy(&s.qdd, qdd);
    }
}

/// The compiled kernels of one spec, loaded from the cache ([`super::specialise`]).
pub struct Specialised {
    path: PathBuf,
    description: Description,
    call: abi::CallFn,
    free: abi::FreeFn,
    // Last: the functions above point into it.
    _library: libloading::Library,
}

impl std::fmt::Debug for Specialised {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Specialised")
            .field("path", &self.path)
            .field("description", &self.description)
            .finish()
    }
}

/// The functions this program lends the library.
const HOST: Host = Host {
    abi: abi::ABI,
    dense: host_dense,
    free: host_free,
    sample: host_sample,
};

/// `Host::dense`: the operation on this program's faer and nalgebra.
unsafe extern "C" fn host_dense(
    request: *const u8,
    len: usize,
    out: *mut *mut u8,
    out_len: *mut usize,
) -> i32 {
    // SAFETY: the library passes its request buffer (abi.rs).
    let request = unsafe { abi::copy_raw(request, len) };
    let answer = std::panic::catch_unwind(|| {
        DenseRequest::decode(&request)?.answer(&parakin_sim::dense::Host)
    });
    let (code, bytes) = match answer {
        Ok(Ok(bytes)) => (abi::OK, bytes),
        Ok(Err(message)) => (abi::FAILED, message.into_bytes()),
        Err(_) => (abi::FAILED, b"the dense solve panicked".to_vec()),
    };
    let (ptr, n) = abi::into_raw(bytes);
    // SAFETY: the library passes writable places for the answer (abi.rs).
    unsafe {
        *out = ptr;
        *out_len = n;
    }
    code
}

/// `Host::free`.
unsafe extern "C" fn host_free(ptr: *mut u8, len: usize) {
    // SAFETY: an answer of `host_dense`, handed back once (abi.rs).
    unsafe { abi::free_raw(ptr, len) }
}

/// `Host::sample`: `trajectory` is a `*const &dyn Sampler` of [`Specialised::run`].
unsafe extern "C" fn host_sample(trajectory: *const c_void, t: f64, out: *mut f64, n: usize) {
    if trajectory.is_null() || out.is_null() {
        return;
    }
    // SAFETY: `run` passes a pointer to a `&dyn Sampler` that outlives the call, and the
    // library a buffer of 3·n values.
    let (sampler, out) = unsafe {
        (
            *trajectory.cast::<&dyn Sampler>(),
            core::slice::from_raw_parts_mut(out, 3 * n),
        )
    };
    let (q, rest) = out.split_at_mut(n);
    let (qd, qdd) = rest.split_at_mut(n);
    // A panic must not unwind into the library.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        sampler.sample_into(t, q, qd, qdd);
    }));
}

fn damaged(path: &Path, what: impl std::fmt::Display) -> Stale {
    Stale::Damaged(format!("{}: {what}", path.display()))
}

impl Specialised {
    /// The library of `entry`, if it is there, intact and this build's and spec's.
    pub fn load(entry: &Entry) -> Result<Self, Stale> {
        let path = entry.library()?;
        // SAFETY: the library is one this parakin built from its own sources (its content
        // hash checked above); its initialisers are Rust's.
        let library = unsafe { libloading::Library::new(&path) }.map_err(|e| damaged(&path, e))?;
        // SAFETY: the symbols have these types (abi.rs, jit/lib.rs).
        let (abi_fn, key_fn, call, free) = unsafe {
            let abi_fn = *library
                .get::<abi::AbiFn>(b"parakin_jit_abi\0")
                .map_err(|e| damaged(&path, e))?;
            let key_fn = *library
                .get::<abi::KeyFn>(b"parakin_jit_key\0")
                .map_err(|e| damaged(&path, e))?;
            let call = *library
                .get::<abi::CallFn>(b"parakin_jit_call\0")
                .map_err(|e| damaged(&path, e))?;
            let free = *library
                .get::<abi::FreeFn>(b"parakin_jit_free\0")
                .map_err(|e| damaged(&path, e))?;
            (abi_fn, key_fn, call, free)
        };
        // SAFETY: `parakin_jit_abi` takes nothing.
        let version = unsafe { abi_fn() };
        if version != abi::ABI {
            return Err(damaged(
                &path,
                format!("interface {version}, this parakin's {}", abi::ABI),
            ));
        }
        let (mut ptr, mut len) = (core::ptr::null(), 0usize);
        // SAFETY: writes a static string's pointer and length.
        unsafe { key_fn(&mut ptr, &mut len) };
        // SAFETY: a static string of the library, which stays loaded meanwhile.
        let key = String::from_utf8_lossy(&unsafe { abi::copy_raw(ptr, len) }).into_owned();
        if key != entry.key() {
            return Err(damaged(
                &path,
                format!("built for `{key}`, not `{}`", entry.key()),
            ));
        }
        let mut loaded = Self {
            path: path.clone(),
            description: Description {
                name: String::new(),
                spec_hash: 0,
                dof: 0,
                actuators: 0,
                parameters: 0,
                roles: Vec::new(),
            },
            call,
            free,
            _library: library,
        };
        let described = loaded
            .request(&Request::Describe, None)
            .and_then(|bytes| Description::decode(&bytes))
            .map_err(|e| damaged(&path, e))?;
        if described.spec_hash != entry.spec_hash() || described.roles.len() != described.actuators
        {
            return Err(damaged(
                &path,
                format!("its kernels are of spec {:016x}", described.spec_hash),
            ));
        }
        loaded.description = described;
        Ok(loaded)
    }

    /// The library file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its mechanism: name, sizes, roles.
    pub fn description(&self) -> &Description {
        &self.description
    }

    /// Sends `request` (with `trajectory` for a run); the answer's bytes.
    fn request(
        &self,
        request: &Request,
        trajectory: Option<&dyn Sampler>,
    ) -> Result<Vec<u8>, String> {
        let bytes = request.encode();
        let holder: Option<&dyn Sampler> = trajectory;
        let context = match &holder {
            Some(sampler) => core::ptr::from_ref::<&dyn Sampler>(sampler).cast::<c_void>(),
            None => core::ptr::null(),
        };
        let (mut out, mut out_len) = (core::ptr::null_mut(), 0usize);
        // SAFETY: the interface of abi.rs: HOST is valid for the call, `context` points to
        // a `&dyn Sampler` that outlives it (or is null without a trajectory), the
        // request's buffer is readable, and the answer's places writable.
        let code = unsafe {
            (self.call)(
                &HOST,
                context,
                bytes.as_ptr(),
                bytes.len(),
                &mut out,
                &mut out_len,
            )
        };
        // SAFETY: the library's answer of `out_len` bytes, freed by it once copied.
        let answer = unsafe { abi::copy_raw(out, out_len) };
        // SAFETY: as above.
        unsafe { (self.free)(out, out_len) };
        if code == abi::OK {
            Ok(answer)
        } else {
            Err(String::from_utf8_lossy(&answer).into_owned())
        }
    }

    /// `parakin_sim::experiment::run` of `strategy` in `scenario` along `trajectory`, on
    /// this spec's kernels.
    pub fn run(
        &self,
        strategy: Strategy,
        scenario: Scenario,
        trajectory: &dyn Sampler,
        control: ControlConfig,
        options: &RunOptions,
    ) -> Result<RunResult, String> {
        if trajectory.dof() != self.description.dof {
            return Err(format!(
                "the trajectory moves {} coordinates, the mechanism has {}",
                trajectory.dof(),
                self.description.dof
            ));
        }
        let request = Request::Run {
            strategy,
            scenario,
            control,
            options: *options,
        };
        abi::decode_run(&self.request(&request, Some(trajectory))?)
    }

    /// [`abi::Tuning::of`] this spec's kernels: the gains synthesised for control period
    /// `period` (s) with a computation delay of `delay` periods.
    pub fn tune(&self, period: f64, delay: f64) -> Result<abi::Tuning, String> {
        abi::Tuning::decode(&self.request(&Request::Tune { period, delay }, None)?)
    }

    /// `parakin_sim::identification::report::run` on this spec's kernels.
    pub fn identify(&self, scenario: &Scenario, options: &Options) -> Result<Report, String> {
        let request = Request::Identify {
            scenario: *scenario,
            options: *options,
        };
        abi::decode_report(&self.request(&request, None)?)
    }
}
