//! Values for Python: the command line's JSON as Python objects (arrays of numbers as
//! float64 ndarrays), flat buffers as shaped ndarrays, and parakin's errors as the
//! exceptions of `parakin._errors`.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use parakin::cli::CliError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

/// A row-major buffer as an ndarray of `shape`.
pub fn array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, values);
    Ok(flat.reshape(shape.to_vec())?.into_any())
}

/// Rows of equal length as a 2-D ndarray (R×C; 0 columns where there are no rows).
pub fn matrix<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let columns = rows.first().map_or(0, Vec::len);
    if rows.iter().any(|r| r.len() != columns) {
        return Err(PyValueError::new_err("rows of different lengths"));
    }
    array(py, rows.concat(), &[rows.len(), columns])
}

/// A list of numbers as a 1-D float64 ndarray.
pub fn vector<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyAny> {
    values.to_vec().into_pyarray(py).into_any()
}

/// The numbers of a JSON array, if it holds numbers only.
fn numbers(items: &[Value]) -> Option<Vec<f64>> {
    items.iter().map(Value::as_f64).collect()
}

/// A JSON value as a Python object: objects as dicts, arrays of numbers as 1-D ndarrays,
/// arrays of equally long arrays of numbers as 2-D ndarrays, other arrays as lists,
/// integers as int, other numbers as float.
pub fn json<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            if let Some(values) = numbers(items).filter(|v| !v.is_empty()) {
                return Ok(vector(py, &values));
            }
            let rows: Option<Vec<Vec<f64>>> = items
                .iter()
                .map(|item| item.as_array().and_then(|r| numbers(r)))
                .collect();
            match rows {
                Some(rows)
                    if !rows.is_empty()
                        && rows
                            .iter()
                            .all(|r| r.len() == rows.first().map_or(0, Vec::len)) =>
                {
                    matrix(py, &rows)?
                }
                _ => {
                    let list = PyList::empty(py);
                    for item in items {
                        list.append(json(py, item)?)?;
                    }
                    list.into_any()
                }
            }
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// A spec error as `parakin.SpecError` with every diagnostic.
pub fn spec_error(py: Python<'_>, e: &parakin_model::SpecError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let errors = py.import("parakin._errors")?;
        let diagnostic = errors.getattr("Diagnostic")?;
        let diagnostics = PyList::empty(py);
        for d in e.diagnostics() {
            diagnostics.append(diagnostic.call1((
                d.file.as_str(),
                d.line,
                d.column,
                d.message.as_str(),
                d.hint.as_deref(),
                d.to_line(),
            ))?)?;
        }
        let error = errors
            .getattr("SpecError")?
            .call1((e.to_string(), diagnostics))?;
        Ok(PyErr::from_value(error))
    };
    build().unwrap_or_else(|err| err)
}

/// A command's error: a spec's as `parakin.SpecError`, any other as ValueError.
pub fn cli_error(py: Python<'_>, e: CliError) -> PyErr {
    match e {
        CliError::Spec(s) => spec_error(py, &s),
        CliError::Message(m) => PyValueError::new_err(m),
        CliError::Diverged(m) => pyo3::exceptions::PyRuntimeError::new_err(m),
    }
}

/// An error of class `name` of `parakin._errors`, called with `args`.
pub fn parakin_error<'py, A>(py: Python<'py>, name: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    let build = || -> PyResult<PyErr> {
        let class = py.import("parakin._errors")?.getattr(name)?;
        Ok(PyErr::from_value(class.call1(args)?))
    };
    build().unwrap_or_else(|err| err)
}
