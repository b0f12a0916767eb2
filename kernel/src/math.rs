//! The elementary functions the generated kernels and the controllers call: the standard
//! library's where it is available (the `std` feature), `libm`'s on bare-metal targets.

/// sin x
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sin()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sin(x)
    }
}

/// cos x
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::cos(x)
    }
}

/// (sin x, cos x) in one call.
///
/// For |x| ≤ π/4 — every angle of a mechanism near its home pose — the polynomials of
/// fdlibm's `__kernel_sin` and `__kernel_cos` (as in `libm`), inlined into the kernel: the
/// same results as `libm::sincos` there, bit for bit (its tiny-argument branch included),
/// without the call, its argument checks and the registers a call clobbers. Larger and
/// non-finite arguments go to the full function with its argument reduction.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let a = x.abs();
    if a < TINY {
        // sin x = x to rounding (and keeps the sign of zero), cos x = 1.
        (x, 1.0)
    } else if a <= QUARTER_PI {
        (kernel_sin(x), kernel_cos(x))
    } else {
        #[cfg(feature = "std")]
        {
            x.sin_cos()
        }
        #[cfg(not(feature = "std"))]
        {
            libm::sincos(x)
        }
    }
}

/// fdlibm's threshold 2⁻²⁷·√2 (high word 0x3e46a09e) below which sin x rounds to x and
/// cos x to 1.
const TINY: f64 = f64::from_bits(0x3e46_a09e_0000_0000);

/// The largest argument of the polynomials of [`sin_cos`]: fdlibm's bound 0x3fe921fb_ffffffff,
/// just above π/4.
const QUARTER_PI: f64 = f64::from_bits(0x3fe9_21fb_ffff_ffff);

// The two polynomials below are fdlibm's (FreeBSD msun k_sin.c and k_cos.c):
//
// ====================================================
// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//
// Developed at SunSoft, a Sun Microsystems, Inc. business.
// Permission to use, copy, modify, and distribute this
// software is freely granted, provided that this notice
// is preserved.
// ====================================================

/// sin x for |x| ≤ π/4: x + x³·(S1 + x²·R(x²)), a degree-13 minimax polynomial (error
/// of the approximation ≤ 2⁻⁵⁸).
#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = f64::from_bits(0xbfc5_5555_5555_5549); // -1.66666666666666324348e-01
    const S2: f64 = f64::from_bits(0x3f81_1111_1110_f8a6); // 8.33333333332248946124e-03
    const S3: f64 = f64::from_bits(0xbf2a_01a0_19c1_61d5); // -1.98412698298579493134e-04
    const S4: f64 = f64::from_bits(0x3ec7_1de3_57b1_fe7d); // 2.75573137070700676789e-06
    const S5: f64 = f64::from_bits(0xbe5a_e5e6_8a2b_9ceb); // -2.50507602534068634195e-08
    const S6: f64 = f64::from_bits(0x3de5_d93a_5acf_d57c); // 1.58969099521155010221e-10
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// cos x for |x| ≤ π/4: 1 − x²/2 + x⁴·R(x²), a degree-14 minimax polynomial (error ≤ 2⁻⁵⁸),
/// with 1 − x²/2 split into w + tmp for the rounding.
#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3fa5_5555_5555_554c); // 4.16666666666666019037e-02
    const C2: f64 = f64::from_bits(0xbf56_c16c_16c1_5177); // -1.38888888888741095749e-03
    const C3: f64 = f64::from_bits(0x3efa_01a0_19cb_1590); // 2.48015872894767294178e-05
    const C4: f64 = f64::from_bits(0xbe92_7e4f_809c_52ad); // -2.75573143513906633035e-07
    const C5: f64 = f64::from_bits(0x3e21_ee9e_bdb4_b1c4); // 2.08757232129817482790e-09
    const C6: f64 = f64::from_bits(0xbda8_fae9_be88_38d4); // -1.13596475577881948265e-11
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// √x
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// ⌊x⌋
#[inline(always)]
pub fn floor(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.floor()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::floor(x)
    }
}

/// atan2(y, x)
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// tanh x
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.tanh()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::tanh(x)
    }
}

/// eˣ
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.exp()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::exp(x)
    }
}

/// ln x
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.ln()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::log(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn sin_cos_is_libm_bit_for_bit_up_to_a_quarter_turn() {
        let n = 400_000;
        for i in 0..=n {
            let x = -QUARTER_PI + 2.0 * QUARTER_PI * f64::from(i) / f64::from(n);
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            assert_eq!(s.to_bits(), ls.to_bits(), "sin {x}");
            assert_eq!(c.to_bits(), lc.to_bits(), "cos {x}");
        }
        for x in [0.0, -0.0, 1e-300, -5e-324, 1e-9, QUARTER_PI, -QUARTER_PI] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ls.to_bits(), lc.to_bits()),
                "{x}"
            );
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
    }

    #[test]
    fn sin_cos_beyond_a_quarter_turn_is_the_full_function() {
        let just_beyond = f64::from_bits(QUARTER_PI.to_bits() + 1);
        for i in 0..=10_000 {
            let x = just_beyond + 1e3 * f64::from(i) / 10_000.0;
            for x in [x, -x] {
                #[cfg(feature = "std")]
                let full = x.sin_cos();
                #[cfg(not(feature = "std"))]
                let full = libm::sincos(x);
                let (s, c) = sin_cos(x);
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (full.0.to_bits(), full.1.to_bits())
                );
            }
        }
    }

    #[cfg(feature = "std")]
    #[test]
    fn sin_cos_is_within_one_ulp_of_std() {
        let n = 400_000;
        let mut worst = 0;
        for i in 0..=n {
            let x = -QUARTER_PI + 2.0 * QUARTER_PI * f64::from(i) / f64::from(n);
            let (s, c) = sin_cos(x);
            if x != 0.0 {
                worst = worst.max(ulps(s, x.sin()));
            }
            worst = worst.max(ulps(c, x.cos()));
        }
        assert!(worst <= 1, "{worst} ulp");
    }
}
