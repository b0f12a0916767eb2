//! The library that `parakin` builds for one spec that is not built into it (see the `jit`
//! module of the `parakin` crate): the spec's generated kernels (`spec.rs`), and the
//! generic code monomorphised for them — the plant, the planner, the controllers, the
//! experiment's loop, the identification's data collection and regressors, and the gains'
//! synthesis (which reads the inertia reflected along each actuator off the kernels) — behind the
//! narrow C interface of `abi.rs`. Everything else (the command line, the reports, the
//! plots, the dense solves) stays in the program that loads it.
//!
//! `parakin` writes this file, `abi.rs`, `spec.rs` and `key.txt` into its cache and builds
//! them as a `cdylib`.

// Each side uses its half of the interface.
#[allow(dead_code)]
mod abi;
// Generated: a binary uses only some of the module's items.
#[allow(dead_code, clippy::all)]
mod spec;

use abi::{DenseRequest, Description, Host, Request};
use core::ffi::c_void;
use parakin_kernel::Mechanism;
use parakin_sim::dense::{Backend, Matrix, PivotedQr, ThinSvd};
use parakin_sim::trajectory::{State, Trajectory};
use std::sync::OnceLock;

type Spec = spec::Spec;
const N: usize = spec::DOF;
const A: usize = spec::ACTUATORS;
const P: usize = spec::PARAMETERS;
const R: usize = spec::REDUNDANT;

/// `PARAKIN-VERSION BUILD-ID SPEC-HASH`: what the cache entry is for.
const KEY: &str = include_str!("key.txt");

/// The interface's version.
#[unsafe(no_mangle)]
pub extern "C" fn parakin_jit_abi() -> u32 {
    abi::ABI
}

/// The key this library was built for.
///
/// # Safety
/// `out` and `len` are valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn parakin_jit_key(out: *mut *const u8, len: *mut usize) {
    // SAFETY: the caller's contract.
    unsafe {
        *out = KEY.as_ptr();
        *len = KEY.len();
    }
}

/// Frees an answer of [`parakin_jit_call`].
///
/// # Safety
/// `ptr` and `len` are an answer of `parakin_jit_call`, not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn parakin_jit_free(ptr: *mut u8, len: usize) {
    // SAFETY: the caller's contract.
    unsafe { abi::free_raw(ptr, len) }
}

/// Answers one encoded [`Request`] (see `abi.rs`).
///
/// # Safety
/// `host` points to a valid [`Host`]; `request` to `len` readable bytes; `trajectory` is
/// what `host.sample` expects for the whole call; `out` and `out_len` are valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn parakin_jit_call(
    host: *const Host,
    trajectory: *const c_void,
    request: *const u8,
    len: usize,
    out: *mut *mut u8,
    out_len: *mut usize,
) -> i32 {
    // SAFETY: the caller's contract.
    let (host, request) = unsafe { (*host, abi::copy_raw(request, len)) };
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        answer(host, trajectory, &request)
    }));
    let (code, bytes) = match outcome {
        Ok(Ok(bytes)) => (abi::OK, bytes),
        Ok(Err(message)) => (abi::FAILED, message.into_bytes()),
        Err(_) => (
            abi::FAILED,
            b"the specialised library panicked (a bug of parakin)".to_vec(),
        ),
    };
    let (ptr, n) = abi::into_raw(bytes);
    // SAFETY: the caller's contract.
    unsafe {
        *out = ptr;
        *out_len = n;
    }
    code
}

fn answer(host: Host, trajectory: *const c_void, request: &[u8]) -> Result<Vec<u8>, String> {
    if host.abi != abi::ABI {
        return Err(format!(
            "the loading program speaks interface {}, this library {}",
            host.abi,
            abi::ABI
        ));
    }
    static BACKEND: OnceLock<Forward> = OnceLock::new();
    parakin_sim::dense::install(BACKEND.get_or_init(|| Forward {
        dense: host.dense,
        free: host.free,
    }));
    match Request::decode(request)? {
        Request::Describe => Ok(Description {
            name: Spec::NAME.to_string(),
            spec_hash: spec::SPEC_HASH,
            dof: N,
            actuators: A,
            parameters: P,
            roles: Spec::ROLES.to_vec(),
        }
        .encode()),
        Request::Run {
            strategy,
            scenario,
            control,
            options,
        } => {
            let trajectory = Lent {
                sample: host.sample,
                trajectory,
            };
            parakin_sim::experiment::run::<Spec, N, A, P, R>(
                strategy,
                scenario,
                &trajectory,
                control,
                &options,
            )
            .map(|r| abi::encode_run(&r))
            .map_err(|e| e.to_string())
        }
        Request::Identify { scenario, options } => {
            parakin_sim::identification::report::run::<Spec, N, A, P, R>(&scenario, &options)
                .map(|r| abi::encode_report(&r))
                .map_err(|e| e.to_string())
        }
        Request::Tune { period, delay } => {
            abi::Tuning::of::<Spec, N, A, P>(period, delay).map(|t| t.encode())
        }
    }
}

/// The loading program's trajectory.
struct Lent {
    sample: unsafe extern "C" fn(*const c_void, f64, *mut f64, usize),
    trajectory: *const c_void,
}

impl Trajectory<N> for Lent {
    fn sample(&self, t: f64) -> State<N> {
        let mut out = [[0.0; N]; 3];
        // SAFETY: `out` holds 3·N values; `trajectory` is the call's (parakin_jit_call).
        unsafe { (self.sample)(self.trajectory, t, out.as_mut_ptr().cast::<f64>(), N) };
        let [q, qd, qdd] = out;
        State { q, qd, qdd }
    }
}

/// The dense backend of the loading program.
struct Forward {
    dense: unsafe extern "C" fn(*const u8, usize, *mut *mut u8, *mut usize) -> i32,
    free: unsafe extern "C" fn(*mut u8, usize),
}

impl Forward {
    fn call(&self, request: DenseRequest) -> Result<Vec<u8>, String> {
        let bytes = request.encode();
        let (mut out, mut out_len) = (core::ptr::null_mut(), 0);
        // SAFETY: `bytes` is readable for its length; `out` and `out_len` are written by
        // the host with its own buffer, copied and handed back to its `free` below.
        let code = unsafe { (self.dense)(bytes.as_ptr(), bytes.len(), &mut out, &mut out_len) };
        // SAFETY: as above.
        let answer = unsafe { abi::copy_raw(out, out_len) };
        // SAFETY: as above.
        unsafe { (self.free)(out, out_len) };
        if code == abi::OK {
            Ok(answer)
        } else {
            Err(String::from_utf8_lossy(&answer).into_owned())
        }
    }
}

impl Backend for Forward {
    fn col_piv_qr(&self, w: &Matrix) -> Result<PivotedQr, String> {
        abi::answer::col_piv_qr(&self.call(DenseRequest::ColPivQr(w.clone()))?)
    }
    fn least_squares(&self, w: &Matrix, b: &[f64]) -> Result<Vec<f64>, String> {
        abi::answer::values(&self.call(DenseRequest::LeastSquares(w.clone(), b.to_vec()))?)
    }
    fn thin_svd(&self, w: &Matrix) -> Result<ThinSvd, String> {
        abi::answer::thin_svd(&self.call(DenseRequest::ThinSvd(w.clone()))?)
    }
    fn singular_values(&self, w: &Matrix) -> Result<Vec<f64>, String> {
        abi::answer::values(&self.call(DenseRequest::SingularValues(w.clone()))?)
    }
    fn lu_solve(&self, a: &Matrix, b: &[f64]) -> Result<Option<Vec<f64>>, String> {
        abi::answer::optional_values(&self.call(DenseRequest::LuSolve(a.clone(), b.to_vec()))?)
    }
    fn inverse_quadratic_forms(
        &self,
        m: &Matrix,
        rows: &Matrix,
    ) -> Result<Option<Vec<f64>>, String> {
        abi::answer::optional_values(
            &self.call(DenseRequest::InverseQuadraticForms(m.clone(), rows.clone()))?,
        )
    }
    fn gram(&self, w: &Matrix) -> Result<Matrix, String> {
        abi::answer::matrix(&self.call(DenseRequest::Gram(w.clone()))?)
    }
}
