//! `parakin._parakin`, the extension module of the Python package `parakin`: the kernels
//! (compiled or interpreted), forward kinematics, the closed-loop simulation, the
//! identification, the workspace maps, the gain synthesis and the MJCF export of any spec,
//! through the public API of parakin's crates (`parakin-sim`, `parakin-runtime`, the
//! `parakin` command line's library). The package's `parakin.Mechanism` wraps
//! `_parakin.Core` (`core.rs`).

mod backend;
mod batch;
mod convert;
mod core;

use pyo3::prelude::*;

/// Sets the threads a batch may use (None: the machine's cores).
#[pyfunction]
#[pyo3(signature = (n))]
fn set_threads(n: Option<usize>) -> PyResult<()> {
    if n == Some(0) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "threads must be at least 1, or None for every core",
        ));
    }
    batch::set_threads(n);
    Ok(())
}

/// The threads a batch runs on.
#[pyfunction]
fn get_threads() -> usize {
    batch::threads()
}

#[pymodule]
fn _parakin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<core::Core>()?;
    m.add_function(wrap_pyfunction!(set_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_threads, m)?)?;
    // The specs whose compiled kernels this build holds (module names of
    // `parakin_generated`).
    m.add("COMPILED", parakin_generated::MECHANISMS.to_vec())?;
    m.add("REFERENCE_SPEC_NAME", parakin_model::REFERENCE_SPEC_NAME)?;
    m.add("MJCF_TIMESTEP", core::default_timestep())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
