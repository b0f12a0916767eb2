//! The few complex-number operations the frequency responses need (`no_std`, no
//! dependency): values of transfer functions at s = jω and z = e^{jωT}.

use core::ops::{Add, Div, Mul, Neg, Sub};
use parakin_kernel::math;

/// A complex number re + j·im.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Complex {
    /// 1.
    pub const ONE: Complex = Complex { re: 1.0, im: 0.0 };

    /// re + j·im.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }

    /// The real number `x`.
    pub const fn real(x: f64) -> Self {
        Self { re: x, im: 0.0 }
    }

    /// e^{jφ}.
    pub fn unit(phase: f64) -> Self {
        let (s, c) = math::sin_cos(phase);
        Self { re: c, im: s }
    }

    /// |z|.
    pub fn abs(self) -> f64 {
        math::sqrt(self.re * self.re + self.im * self.im)
    }

    /// arg z in (−π, π].
    pub fn arg(self) -> f64 {
        math::atan2(self.im, self.re)
    }

    /// z scaled by the real `k`.
    pub fn scale(self, k: f64) -> Self {
        Self {
            re: self.re * k,
            im: self.im * k,
        }
    }

    /// The polynomial Σ c_k·zᵏ (coefficients from the constant term up) at `self`, by
    /// Horner's rule.
    pub fn polynomial(self, coefficients: &[f64]) -> Self {
        coefficients
            .iter()
            .rev()
            .fold(Complex::real(0.0), |acc, &c| acc * self + Complex::real(c))
    }
}

impl Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl Neg for Complex {
    type Output = Complex;
    fn neg(self) -> Complex {
        Complex::new(-self.re, -self.im)
    }
}

impl Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for Complex {
    type Output = Complex;
    /// A quotient by 0 is non-finite (never a panic).
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_quotients_and_polynomials_follow_the_algebra() {
        let a = Complex::new(1.0, 2.0);
        let b = Complex::new(-3.0, 0.5);
        let p = a * b;
        assert_eq!(p, Complex::new(-4.0, -5.5));
        let q = p / b;
        assert!((q.re - a.re).abs() < 1e-15 && (q.im - a.im).abs() < 1e-15);
        // 1 + 2z + 3z² at z = j: 1 + 2j − 3.
        assert_eq!(
            Complex::new(0.0, 1.0).polynomial(&[1.0, 2.0, 3.0]),
            Complex::new(-2.0, 2.0)
        );
        assert!((Complex::unit(1.0).arg() - 1.0).abs() < 1e-15);
        assert!((Complex::new(3.0, 4.0).abs() - 5.0).abs() < 1e-15);
    }
}
