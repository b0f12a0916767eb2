//! `_parakin.Core`: one mechanism from its spec text, with compiled kernels where the
//! generated crate has them (matched by the FNV-1a hash of the text) and interpreted ones
//! otherwise. The pure-Python `parakin.Mechanism` wraps it, checks and shapes the arrays.
//!
//! Everything that takes time runs with the GIL released (`Python::detach`).

use crate::backend::{CompiledVisitor, EVALUATE_KEYS, Kernels, Single, StateError, Tapes};
use crate::batch;
use crate::convert::{array, cli_error, json, matrix, parakin_error, spec_error, vector};
use numpy::{PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use parakin::cli::{Builtin, identify, simulate, workspace};
use parakin::workspace::PointReport;
use parakin_runtime::forward_kinematics::FkOptions;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// One per-point value of a workspace map (workspace.csv's column), where it exists.
type Column = fn(&PointReport) -> Option<f64>;

/// A mechanism and its kernels.
#[pyclass(frozen, module = "parakin._parakin")]
pub struct Core {
    text: String,
    path: String,
    mechanism: parakin_model::Mechanism,
    kernels: Box<dyn Kernels>,
}

impl Core {
    /// The mechanism of spec `text` read under `path`: compiled kernels where the
    /// registry has the text's hash (the build checked it), else the interpreter's after
    /// the checks at home.
    fn load(py: Python<'_>, text: String, path: String) -> PyResult<Self> {
        let hash = parakin_codegen::emit::spec_hash(&text);
        let loaded = py.detach(|| -> Result<_, parakin_model::SpecError> {
            match parakin_generated::visit_spec(hash, CompiledVisitor) {
                Some(kernels) => Ok((parakin_model::parse(&text, &path)?, kernels)),
                None => {
                    let mechanism = parakin::cli::load(&text, &path)?;
                    let kernels: Box<dyn Kernels> = Box::new(Tapes::new(mechanism.clone()));
                    Ok((mechanism, kernels))
                }
            }
        });
        let (mechanism, kernels) = loaded.map_err(|e| spec_error(py, &e))?;
        Ok(Self {
            text,
            path,
            mechanism,
            kernels,
        })
    }

    /// A batch's rows as one slice, checked: K×N, C-contiguous.
    fn states<'a>(&self, what: &str, x: &'a PyReadonlyArray2<'_, f64>) -> PyResult<&'a [f64]> {
        let n = self.mechanism.dof();
        let shape = x.shape();
        if shape.get(1) != Some(&n) {
            return Err(PyValueError::new_err(format!(
                "{what} must have {n} values per state (the coordinates of `{}`), got shape {shape:?}",
                self.mechanism.name
            )));
        }
        x.as_slice()
            .map_err(|e| PyValueError::new_err(format!("{what}: {e} (pass a C-contiguous array)")))
    }

    /// A kernel failure at a state of a batch as `parakin.PoseError` (not finite: out of
    /// reach) or `parakin.SingularPoseError`, naming the state and its q.
    fn state_error(&self, py: Python<'_>, e: StateError, q: &[f64], k: usize) -> PyErr {
        let n = self.mechanism.dof();
        let at = |i: usize| {
            let values = q.get(i * n..(i + 1) * n).unwrap_or(&[]);
            let state = if k > 1 {
                format!(" (state {i} of the batch of {k})")
            } else {
                String::new()
            };
            (values.to_vec(), format!("at q = {values:?}{state}"))
        };
        match e {
            StateError::Singular(i, why) => {
                let (values, place) = at(i);
                parakin_error(
                    py,
                    "SingularPoseError",
                    (format!("singular pose {place}: {why}"), i, values),
                )
            }
            StateError::NonFinite(i, key) => {
                let (values, place) = at(i);
                parakin_error(
                    py,
                    "PoseError",
                    (
                        format!(
                            "{key} is not finite {place}: the pose is out of the mechanism's \
                             reach (a limb or dyad cannot close there)"
                        ),
                        i,
                        values,
                    ),
                )
            }
            StateError::Other(i, why) => {
                let (_, place) = at(i);
                PyValueError::new_err(format!("{why} {place}"))
            }
        }
    }

    /// The kernels of a spec that is not built in, specialised at run time as the command
    /// line's `simulate`, `identify` and `tune` do ([`parakin::jit`]): loaded from the cache, or
    /// built first (once per spec text; a line on stderr says so). A missing toolchain, a
    /// failed build or an unusable library is `parakin.NotCompiledError` saying what is
    /// missing.
    fn specialised(&self, py: Python<'_>) -> PyResult<parakin::jit::Specialised> {
        let (text, path) = (&self.text, &self.path);
        let library =
            py.detach(|| parakin::jit::specialise(text, path, parakin::jit::Progress::Stderr));
        library.map_err(|e| {
            let log = match &e {
                parakin::jit::JitError::BuildFailed { log, .. } => Some(log.display().to_string()),
                _ => None,
            };
            parakin_error(
                py,
                "NotCompiledError",
                (e.to_string(), parakin_generated::MECHANISMS.to_vec(), log),
            )
        })
    }
}

#[pymethods]
impl Core {
    /// The mechanism of spec `text`, reported under `path`.
    #[staticmethod]
    fn from_text(py: Python<'_>, text: String, path: String) -> PyResult<Self> {
        Self::load(py, text, path)
    }

    /// The mechanism of the spec file `path` (UTF-8 TOML).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let bytes = std::fs::read(&path)?;
        let name = path.display().to_string();
        let text = parakin_model::spec_text(&bytes, &name)
            .map_err(|e| spec_error(py, &e))?
            .to_string();
        Self::load(py, text, name)
    }

    /// The paper's robot, from the spec embedded in parakin.
    #[staticmethod]
    fn reference(py: Python<'_>) -> PyResult<Self> {
        Self::load(
            py,
            parakin_model::REFERENCE_SPEC.to_string(),
            parakin_model::REFERENCE_SPEC_NAME.to_string(),
        )
    }

    #[getter]
    fn text(&self) -> &str {
        &self.text
    }

    #[getter]
    fn path(&self) -> &str {
        &self.path
    }

    #[getter]
    fn name(&self) -> &str {
        &self.mechanism.name
    }

    #[getter]
    fn dof(&self) -> usize {
        self.mechanism.dof()
    }

    #[getter]
    fn n_actuators(&self) -> usize {
        self.mechanism.actuators.len()
    }

    #[getter]
    fn n_redundant(&self) -> usize {
        self.kernels.dims().redundant
    }

    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.mechanism
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    #[getter]
    fn actuator_names(&self) -> Vec<String> {
        self.mechanism
            .actuators
            .iter()
            .map(|a| a.name.clone())
            .collect()
    }

    /// `parakin eval`'s `names`: the coordinates and the actuators by number and name,
    /// which are position (`f_nr`) and which redundant (the columns of `Kc`), with units.
    #[getter]
    fn names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names = parakin::names::Names::of(&self.mechanism);
        json(py, &parakin::cli::eval::names_json(&names))
    }

    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector(py, &self.mechanism.home())
    }

    #[getter]
    fn compiled(&self) -> bool {
        self.kernels.compiled()
    }

    #[getter]
    fn spec_hash(&self) -> u64 {
        parakin_codegen::emit::spec_hash(&self.text)
    }

    /// `parakin eval`'s values beside the state, at every state of the batch: a dict of
    /// ndarrays with a leading K axis.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
        qd: PyReadonlyArray2<'py, f64>,
        qdd: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (qs, qds, qdds) = (
            self.states("q", &q)?,
            self.states("qd", &qd)?,
            self.states("qdd", &qdd)?,
        );
        let k = q.shape().first().copied().unwrap_or(0);
        if qds.len() != qs.len() || qdds.len() != qs.len() {
            return Err(PyValueError::new_err(format!(
                "q, qd and qdd must hold as many states: {:?}, {:?}, {:?}",
                q.shape(),
                qd.shape(),
                qdd.shape()
            )));
        }
        let kernels = self.kernels.as_ref();
        let buffers = py
            .detach(|| batch::evaluate(kernels, qs, qds, qdds, k))
            .map_err(|e| self.state_error(py, e, qs, k))?;
        let out = PyDict::new(py);
        let shapes = kernels.dims().evaluate_shapes();
        for ((key, buffer), shape) in EVALUATE_KEYS.iter().zip(buffers).zip(shapes) {
            let full: Vec<usize> = std::iter::once(k).chain(shape).collect();
            out.set_item(key, array(py, buffer, &full)?)?;
        }
        Ok(out)
    }

    /// One kernel (`actuators`, `J_r` or `M`) at every state of the batch, with a leading
    /// K axis.
    fn kernel<'py>(
        &self,
        py: Python<'py>,
        which: &str,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let which = match which {
            "actuators" => Single::Actuators,
            "J_r" => Single::Jacobian,
            "M" => Single::MassMatrix,
            other => {
                return Err(PyValueError::new_err(format!(
                    "no kernel `{other}`: actuators, J_r or M"
                )));
            }
        };
        let qs = self.states("q", &q)?;
        let k = q.shape().first().copied().unwrap_or(0);
        let kernels = self.kernels.as_ref();
        let buffer = py
            .detach(|| batch::single(kernels, which, qs, k))
            .map_err(|e| self.state_error(py, e, qs, k))?;
        let full: Vec<usize> = std::iter::once(k)
            .chain(which.shape(kernels.dims()))
            .collect();
        array(py, buffer, &full)
    }

    /// `parakin fk`: q from every actuator's coordinate, from `guess`.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        actuators: Vec<f64>,
        guess: Vec<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let defaults = FkOptions::default();
        let options = FkOptions {
            max_iterations: max_iterations.unwrap_or(defaults.max_iterations),
            ..defaults
        };
        let kernels = self.kernels.as_ref();
        let value = py
            .detach(|| kernels.forward_kinematics(&actuators, guess, &options))
            .map_err(PyValueError::new_err)?;
        json(py, &value)
    }

    /// `parakin simulate`'s simulate.json, with every run's time series under `series`;
    /// on kernels specialised at run time where the spec is not built in.
    #[pyo3(signature = (scenario, strategies, trajectory, payload, integrator, substeps, noise, gains))]
    // The arguments of `parakin simulate`, one by one as Python passes them.
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        scenario: String,
        strategies: Vec<String>,
        trajectory: Option<PathBuf>,
        payload: Option<f64>,
        integrator: String,
        substeps: Option<usize>,
        noise: bool,
        gains: String,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !self.kernels.compiled() {
            self.specialised(py)?;
        }
        let request = simulate::Request {
            trajectory,
            strategies,
            scenario,
            payload,
            gains,
            integrator,
            substeps,
            noise,
            progress: false,
        };
        let simulated = py
            .detach(|| simulate::simulate::<Builtin>(&self.text, &self.path, &request))
            .map_err(|e| cli_error(py, e))?;
        let out = json(py, &simulated.to_json())?;
        let series = PyDict::new(py);
        for r in &simulated.results {
            let run = PyDict::new(py);
            run.set_item("t", vector(py, &r.series.time))?;
            run.set_item("desired", matrix(py, &r.series.desired)?)?;
            run.set_item("error", matrix(py, &r.series.error)?)?;
            series.set_item(r.strategy.key(), run)?;
        }
        out.set_item("series", series)?;
        out.set_item("trajectory", simulated.trajectory.as_str())?;
        out.set_item("duration", simulated.duration)?;
        out.set_item("force_drives", simulated.names.redundant())?;
        out.set_item("specialised", simulated.specialised)?;
        out.set_item("diverged", simulated.diverged())?;
        out.set_item("over_at_start", simulated.over_at_start.as_deref())?;
        Ok(out)
    }

    /// `parakin identify`'s identification.json, with the validation trajectory's forces
    /// under `validation_forces`; on kernels specialised at run time where the spec is not
    /// built in.
    #[pyo3(signature = (scenario, payload, noise))]
    fn identify<'py>(
        &self,
        py: Python<'py>,
        scenario: String,
        payload: Option<f64>,
        noise: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !self.kernels.compiled() {
            self.specialised(py)?;
        }
        let request = identify::Request {
            scenario,
            payload,
            noise,
            progress: parakin::jit::Progress::Silent,
        };
        let report = py
            .detach(|| identify::identification::<Builtin>(&self.text, &self.path, &request))
            .map_err(|e| cli_error(py, e))?;
        let out = json(py, &identify::to_json(&report))?;
        let forces = &report.validation_forces;
        let validation = PyDict::new(py);
        validation.set_item("drives", forces.drives.clone())?;
        validation.set_item("t", vector(py, &forces.times))?;
        validation.set_item("measured", matrix(py, &forces.measured)?)?;
        validation.set_item("identified", matrix(py, &forces.identified)?)?;
        validation.set_item("nominal", matrix(py, &forces.nominal)?)?;
        out.set_item("validation_forces", validation)?;
        out.set_item("specialised", !self.kernels.compiled())?;
        Ok(out)
    }

    /// Specialises the spec's kernels now (loads them from the cache, or builds them):
    /// what `simulate` and `identify` do first on a spec that is not built in. The
    /// library's path; None for a built-in spec.
    fn specialise(&self, py: Python<'_>) -> PyResult<Option<String>> {
        if self.kernels.compiled() {
            return Ok(None);
        }
        let library = self.specialised(py)?;
        Ok(Some(library.path().display().to_string()))
    }

    /// `parakin workspace`'s maps: per slice the grid and, per point, what workspace.csv
    /// holds, as (len(y), len(x)) arrays (NaN where a value cannot be computed).
    #[pyo3(signature = (grid, payload, body, pair, threads))]
    fn workspace<'py>(
        &self,
        py: Python<'py>,
        grid: i64,
        payload: f64,
        body: Option<String>,
        pair: Option<String>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let request = workspace::Request {
            grid,
            payload,
            body,
            pair,
            threads,
            progress: false,
        };
        let maps = py
            .detach(|| workspace::maps(&self.text, &self.path, &request))
            .map_err(|e| cli_error(py, e))?;
        let out = PyDict::new(py);
        out.set_item("mechanism", maps.mechanism.name.as_str())?;
        out.set_item("coordinates", maps.names.clone())?;
        out.set_item("payload", payload)?;
        let body_name = maps.mechanism.bodies.get(maps.body).map(|b| b.name.clone());
        out.set_item("body", body_name)?;
        out.set_item("grid", maps.grid)?;
        let slices = pyo3::types::PyList::empty(py);
        for map in &maps.maps {
            let (a, b) = map.pair.names(&maps.names).map_err(PyValueError::new_err)?;
            let shape = [map.ys.len(), map.xs.len()];
            let column = |f: Column| {
                map.points
                    .iter()
                    .map(|p| f(p).unwrap_or(f64::NAN))
                    .collect::<Vec<f64>>()
            };
            let slice = PyDict::new(py);
            slice.set_item("first", a)?;
            slice.set_item("second", b)?;
            slice.set_item("x", vector(py, &map.xs))?;
            slice.set_item("y", vector(py, &map.ys))?;
            let reachable: Vec<bool> = map.points.iter().map(|p| p.reachable()).collect();
            let reachable = numpy::PyArray1::from_vec(py, reachable).reshape(shape.to_vec())?;
            slice.set_item("reachable", reachable)?;
            let why: Vec<Vec<String>> = map
                .points
                .iter()
                .map(|p| p.blockers.iter().map(|b| b.token()).collect())
                .collect();
            slice.set_item("why_not", why)?;
            let columns: [(&str, Column); 7] = [
                ("sigma_min_J_nr", |p| p.non_redundant.map(|c| c.sigma_min)),
                ("condition_J_nr", |p| p.non_redundant.map(|c| c.condition)),
                ("sigma_min_J_r", |p| p.redundant.map(|c| c.sigma_min)),
                ("condition_J_r", |p| p.redundant.map(|c| c.condition)),
                ("max_force", |p| p.holding.map(|h| h.max_force)),
                ("max_force_actuator", |p| {
                    p.holding.map(|h| (h.actuator + 1) as f64)
                }),
                ("force_utilisation", |p| p.holding.map(|h| h.utilisation)),
            ];
            for (key, f) in columns {
                slice.set_item(key, array(py, column(f), &shape)?)?;
            }
            let s = map.summary();
            let summary = PyDict::new(py);
            summary.set_item("reachable_fraction", s.reachable_fraction)?;
            summary.set_item("min_sigma_min_J_nr", s.min_sigma_non_redundant)?;
            summary.set_item("max_condition_J_nr", s.max_condition_non_redundant)?;
            summary.set_item("max_force", s.max_force)?;
            slice.set_item("summary", summary)?;
            slices.append(slice)?;
        }
        out.set_item("slices", slices)?;
        out.set_item("warnings", maps.warnings.clone())?;
        out.set_item("unreachable", maps.empty.as_deref())?;
        Ok(out)
    }

    /// `parakin tune`'s report: the gains synthesised from the spec and their margins; on
    /// kernels specialised at run time where the spec is not built in.
    fn tune<'py>(&self, py: Python<'py>, period: f64, delay: f64) -> PyResult<Bound<'py, PyAny>> {
        if !self.kernels.compiled() {
            self.specialised(py)?;
        }
        let report = py
            .detach(|| {
                parakin::cli::tune::tuning::<Builtin>(
                    &self.text,
                    &self.path,
                    period,
                    delay,
                    parakin::jit::Progress::Silent,
                )
            })
            .map_err(|e| cli_error(py, e))?;
        json(py, &report)
    }

    /// `parakin export mjcf`'s MuJoCo model.
    fn export_mjcf(&self, py: Python<'_>, timestep: f64) -> PyResult<String> {
        parakin::cli::export::mjcf_model(&self.mechanism, timestep).map_err(|e| cli_error(py, e))
    }
}

/// The default `parakin export mjcf --timestep`.
pub fn default_timestep() -> f64 {
    parakin::export::mjcf::MjcfOptions::default().timestep
}
