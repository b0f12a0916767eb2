//! The dense linear algebra of the generic code: the identification's least-squares solves,
//! QR factorisations and singular values, and two small N × N solves of the experiment.
//!
//! The generic code (plant, experiment, identification) builds a [`Matrix`] and calls the
//! functions here; they hand it to a [`Backend`]. With the `host` feature the backend is
//! faer and nalgebra ([`Host`]). Without it — the specialised build of one spec that
//! `parakin simulate` loads at run time — faer is not compiled at all: the loading
//! program [`install`]s a backend that forwards to its own faer and nalgebra, so
//! the same code computes the same figures on either side.

use std::sync::OnceLock;

/// A dense matrix of `f64`, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    rows: usize,
    columns: usize,
    values: Vec<f64>,
}

impl Matrix {
    /// `rows` × `columns` zeros.
    pub fn zeros(rows: usize, columns: usize) -> Self {
        Self {
            rows,
            columns,
            values: vec![0.0; rows * columns],
        }
    }

    /// The matrix of `values` (row-major), or `None` if there are not `rows`·`columns`.
    pub fn from_row_major(rows: usize, columns: usize, values: Vec<f64>) -> Option<Self> {
        (values.len() == rows * columns).then_some(Self {
            rows,
            columns,
            values,
        })
    }

    /// Rows.
    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Columns.
    pub fn ncols(&self) -> usize {
        self.columns
    }

    /// The entries, row-major.
    pub fn as_row_major(&self) -> &[f64] {
        &self.values
    }

    /// Entry (r, c), `None` outside the matrix.
    pub fn entry(&self, r: usize, c: usize) -> Option<f64> {
        if r < self.rows && c < self.columns {
            self.values.get(r * self.columns + c).copied()
        } else {
            None
        }
    }
}

// An index outside the matrix is a bug of the caller, as it is with faer's and nalgebra's
// matrices (they panic too).
#[allow(clippy::indexing_slicing)]
impl core::ops::Index<(usize, usize)> for Matrix {
    type Output = f64;
    fn index(&self, (r, c): (usize, usize)) -> &f64 {
        assert!(
            r < self.rows && c < self.columns,
            "({r}, {c}) outside the matrix"
        );
        &self.values[r * self.columns + c]
    }
}

#[allow(clippy::indexing_slicing)]
impl core::ops::IndexMut<(usize, usize)> for Matrix {
    fn index_mut(&mut self, (r, c): (usize, usize)) -> &mut f64 {
        assert!(
            r < self.rows && c < self.columns,
            "({r}, {c}) outside the matrix"
        );
        &mut self.values[r * self.columns + c]
    }
}

/// A QR factorisation with column pivoting, W·P = Q·R.
#[derive(Debug, Clone, PartialEq)]
pub struct PivotedQr {
    /// R, min(rows, columns) × columns, upper trapezoidal.
    pub r: Matrix,
    /// The forward permutation: column k of W·P is column `forward[k]` of W.
    pub forward: Vec<usize>,
}

/// The thin singular value decomposition's Σ and V of W = U·Σ·Vᵀ.
#[derive(Debug, Clone, PartialEq)]
pub struct ThinSvd {
    /// σ, non-increasing.
    pub singular_values: Vec<f64>,
    /// V, columns × min(rows, columns).
    pub v: Matrix,
}

/// The operations of the generic code that need a dense linear-algebra library.
pub trait Backend: Sync {
    /// W·P = Q·R with column pivoting.
    fn col_piv_qr(&self, w: &Matrix) -> Result<PivotedQr, String>;
    /// x minimising ‖W·x − b‖ by the QR factorisation with column pivoting.
    fn least_squares(&self, w: &Matrix, b: &[f64]) -> Result<Vec<f64>, String>;
    /// The thin SVD's σ and V.
    fn thin_svd(&self, w: &Matrix) -> Result<ThinSvd, String>;
    /// The singular values of W, non-increasing.
    fn singular_values(&self, w: &Matrix) -> Result<Vec<f64>, String>;
    /// x with A·x = b by LU with partial pivoting; `None` where A is singular.
    fn lu_solve(&self, a: &Matrix, b: &[f64]) -> Result<Option<Vec<f64>>, String>;
    /// rᵢ·M⁻¹·rᵢᵀ for every row rᵢ of `rows`; `None` where M is singular.
    fn inverse_quadratic_forms(
        &self,
        m: &Matrix,
        rows: &Matrix,
    ) -> Result<Option<Vec<f64>>, String>;
    /// Wᵀ·W.
    fn gram(&self, w: &Matrix) -> Result<Matrix, String>;
}

static INSTALLED: OnceLock<&'static dyn Backend> = OnceLock::new();

/// Makes `backend` the one the functions of this module use (the first call wins; a build
/// with the `host` feature uses [`Host`] until one is installed).
pub fn install(backend: &'static dyn Backend) {
    let _ = INSTALLED.set(backend);
}

/// The backend in use.
pub fn backend() -> Result<&'static dyn Backend, String> {
    if let Some(backend) = INSTALLED.get() {
        return Ok(*backend);
    }
    #[cfg(feature = "host")]
    {
        Ok(&Host)
    }
    #[cfg(not(feature = "host"))]
    {
        Err("no dense linear-algebra backend is installed (parakin_sim::dense::install)".into())
    }
}

/// faer (the QR factorisations, the SVD) and nalgebra (the small LU solves and inverses).
#[cfg(feature = "host")]
#[derive(Debug, Clone, Copy, Default)]
pub struct Host;

#[cfg(feature = "host")]
fn to_faer(w: &Matrix) -> faer::Mat<f64> {
    faer::Mat::from_fn(w.nrows(), w.ncols(), |r, c| {
        w.entry(r, c).unwrap_or(f64::NAN)
    })
}

#[cfg(feature = "host")]
fn from_faer(m: faer::MatRef<'_, f64>) -> Matrix {
    let values = (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)]))
        .collect();
    Matrix {
        rows: m.nrows(),
        columns: m.ncols(),
        values,
    }
}

#[cfg(feature = "host")]
fn to_nalgebra(m: &Matrix) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_row_slice(m.nrows(), m.ncols(), m.as_row_major())
}

#[cfg(feature = "host")]
impl Backend for Host {
    fn col_piv_qr(&self, w: &Matrix) -> Result<PivotedQr, String> {
        let w = to_faer(w);
        let qr = w.col_piv_qr();
        let (forward, _) = qr.P().arrays();
        Ok(PivotedQr {
            r: from_faer(qr.R()),
            forward: forward.to_vec(),
        })
    }

    fn least_squares(&self, w: &Matrix, b: &[f64]) -> Result<Vec<f64>, String> {
        use faer::linalg::solvers::SolveLstsq;
        if b.len() != w.nrows() || w.nrows() < w.ncols() {
            return Err(format!(
                "least squares of a {} × {} matrix with {} right-hand sides",
                w.nrows(),
                w.ncols(),
                b.len()
            ));
        }
        let rhs = faer::Mat::from_fn(b.len(), 1, |i, _| b.get(i).copied().unwrap_or(f64::NAN));
        let x = to_faer(w).col_piv_qr().solve_lstsq(&rhs);
        Ok((0..w.ncols()).map(|i| x[(i, 0)]).collect())
    }

    fn thin_svd(&self, w: &Matrix) -> Result<ThinSvd, String> {
        let svd = to_faer(w).thin_svd().map_err(|e| format!("{e:?}"))?;
        let sigma = svd.S().column_vector();
        Ok(ThinSvd {
            singular_values: (0..sigma.nrows()).map(|k| sigma[k]).collect(),
            v: from_faer(svd.V()),
        })
    }

    fn singular_values(&self, w: &Matrix) -> Result<Vec<f64>, String> {
        to_faer(w).singular_values().map_err(|e| format!("{e:?}"))
    }

    fn lu_solve(&self, a: &Matrix, b: &[f64]) -> Result<Option<Vec<f64>>, String> {
        if a.nrows() != a.ncols() || b.len() != a.nrows() {
            return Err(format!(
                "an LU solve of a {} × {} matrix with {} right-hand sides",
                a.nrows(),
                a.ncols(),
                b.len()
            ));
        }
        let x = to_nalgebra(a)
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(b));
        Ok(x.map(|x| x.iter().copied().collect()))
    }

    fn inverse_quadratic_forms(
        &self,
        m: &Matrix,
        rows: &Matrix,
    ) -> Result<Option<Vec<f64>>, String> {
        if m.nrows() != m.ncols() || rows.ncols() != m.nrows() {
            return Err(format!(
                "quadratic forms of a {} × {} inverse with rows of {}",
                m.nrows(),
                m.ncols(),
                rows.ncols()
            ));
        }
        let Some(inverse) = to_nalgebra(m).try_inverse() else {
            return Ok(None);
        };
        let forms = (0..rows.nrows())
            .map(|i| {
                let row = nalgebra::DVector::from_row_slice(
                    rows.as_row_major()
                        .get(i * rows.ncols()..(i + 1) * rows.ncols())
                        .unwrap_or_default(),
                );
                // A 1×1 product: its one entry (NaN, were it missing).
                (row.transpose() * &inverse * &row)
                    .get((0, 0))
                    .copied()
                    .unwrap_or(f64::NAN)
            })
            .collect();
        Ok(Some(forms))
    }

    fn gram(&self, w: &Matrix) -> Result<Matrix, String> {
        let w = to_faer(w);
        Ok(from_faer((w.transpose() * &w).as_ref()))
    }
}

/// [`Backend::col_piv_qr`] of the backend in use.
pub fn col_piv_qr(w: &Matrix) -> Result<PivotedQr, String> {
    backend()?.col_piv_qr(w)
}

/// [`Backend::least_squares`] of the backend in use.
pub fn least_squares(w: &Matrix, b: &[f64]) -> Result<Vec<f64>, String> {
    backend()?.least_squares(w, b)
}

/// [`Backend::thin_svd`] of the backend in use.
pub fn thin_svd(w: &Matrix) -> Result<ThinSvd, String> {
    backend()?.thin_svd(w)
}

/// [`Backend::singular_values`] of the backend in use.
pub fn singular_values(w: &Matrix) -> Result<Vec<f64>, String> {
    backend()?.singular_values(w)
}

/// [`Backend::lu_solve`] of the backend in use.
pub fn lu_solve(a: &Matrix, b: &[f64]) -> Result<Option<Vec<f64>>, String> {
    backend()?.lu_solve(a, b)
}

/// [`Backend::inverse_quadratic_forms`] of the backend in use.
pub fn inverse_quadratic_forms(m: &Matrix, rows: &Matrix) -> Result<Option<Vec<f64>>, String> {
    backend()?.inverse_quadratic_forms(m, rows)
}

/// [`Backend::gram`] of the backend in use.
pub fn gram(w: &Matrix) -> Result<Matrix, String> {
    backend()?.gram(w)
}
