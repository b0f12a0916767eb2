//! The dense linear algebra the library asks of the loading program: [`DenseRequest`], its
//! encoding and answer, and the decoders of the answers ([`answer`]).

use super::codec::{Decoder, Encoder};
use parakin_sim::dense::{Matrix, PivotedQr, ThinSvd};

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
