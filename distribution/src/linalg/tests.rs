//! The factorisations against the dense products they stand for (L·Lᵀ, L·D·Lᵀ, L·U and
//! A·x recomputed entry by entry), on both storages, with their failures.

use super::shared::triangular_singular_value_lower_bound;
use super::*;
extern crate std;
use std::string::ToString;

const EPS: f64 = f64::EPSILON;

/// A deterministic pseudo-random value in [−1, 1) (a 64-bit LCG, the high bits).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// A general N×N matrix with entries in [−1, 1) plus `shift` on the diagonal.
fn general<const N: usize>(seed: u64, shift: f64) -> [[f64; N]; N] {
    let mut state = seed;
    let mut a = [[0.0; N]; N];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = noise(&mut state) + if i == j { shift } else { 0.0 };
        }
    }
    a
}

/// A symmetric positive definite N×N matrix, Bᵀ·B + I with B from [`general`]: its
/// eigenvalues lie in [1, 1 + N²], so its condition number is at most 1 + N².
fn spd<const N: usize>(seed: u64) -> [[f64; N]; N] {
    let b = general::<N>(seed, 0.0);
    let mut a = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            a[i][j] = (0..N).map(|k| b[k][i] * b[k][j]).sum::<f64>() + f64::from(i == j);
        }
    }
    a
}

fn max_abs<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    largest(a.as_flattened())
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

fn product<const N: usize>(a: &[[f64; N]; N], x: &[f64; N]) -> [f64; N] {
    core::array::from_fn(|i| (0..N).map(|j| a[i][j] * x[j]).sum())
}

fn transpose<const N: usize>(a: &[[f64; N]; N]) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| a[j][i]))
}

/// ‖A·x − b‖∞ ≤ `tolerance`·(‖A‖_max·‖x‖₁ + ‖b‖∞): the relative backward error of x.
fn assert_solves<const N: usize>(a: &[[f64; N]; N], x: &[f64; N], b: &[f64; N], tolerance: f64) {
    let r = product(a, x);
    let scale = max_abs(a) * x.iter().map(|v| v.abs()).sum::<f64>() + largest(b);
    for i in 0..N {
        assert!(
            (r[i] - b[i]).abs() <= tolerance * scale,
            "row {i}: {} vs {} (tolerance {tolerance:e} × {scale:e})",
            r[i],
            b[i]
        );
    }
}

fn right_hand_side<const N: usize>(seed: u64) -> [f64; N] {
    let mut state = seed;
    core::array::from_fn(|_| noise(&mut state))
}

/// The checks of one size: every factorisation reproduces its matrix and solves with it,
/// and the array and the slice storage give the same bits.
fn check_size<const N: usize>(seed: u64) {
    // Backward errors of these factorisations are a few n·ε (Higham, Accuracy and
    // Stability of Numerical Algorithms, Thms 9.3, 10.3); 4·N·ε leaves room for the
    // products that recompute A.
    let tolerance = 4.0 * N as f64 * EPS;
    let a = spd::<N>(seed);
    let b = right_hand_side::<N>(seed + 1);

    // A = L·Lᵀ.
    let cholesky = Cholesky::factor(a).unwrap();
    let l: [[f64; N]; N] = core::array::from_fn(|i| {
        core::array::from_fn(|j| if j <= i { cholesky.l[i][j] } else { 0.0 })
    });
    for i in 0..N {
        for j in 0..=i {
            let llt: f64 = (0..N).map(|k| l[i][k] * l[j][k]).sum();
            assert!(
                (llt - a[i][j]).abs() <= tolerance * max_abs(&a),
                "L·Lᵀ ({i}, {j})"
            );
        }
    }
    let mut x = b;
    cholesky.solve_in_place(&mut x);
    assert_solves(&a, &x, &b, tolerance);

    // A = L·D·Lᵀ, and the same solution as the Cholesky solve to rounding.
    let ldlt = Ldlt::factor(a).unwrap();
    let f = &ldlt.factors;
    for i in 0..N {
        for j in 0..=i {
            // L_ik·D_k·L_jk with L_kk = 1 and D_k = 1/f(k, k).
            let lower = |r: usize, k: usize| if r == k { 1.0 } else { f[r][k] };
            let ldl: f64 = (0..=j).map(|k| lower(i, k) * lower(j, k) / f[k][k]).sum();
            assert!(
                (ldl - a[i][j]).abs() <= tolerance * max_abs(&a),
                "L·D·Lᵀ ({i}, {j})"
            );
        }
    }
    let mut y = b;
    ldlt.solve_in_place(&mut y);
    assert_solves(&a, &y, &b, tolerance);
    let condition = 1.0 + (N * N) as f64;
    for i in 0..N {
        assert!((x[i] - y[i]).abs() <= 4.0 * condition * tolerance * largest(&x));
    }

    // P·A = L·U on a general matrix (diagonally shifted so that it is regular), and both
    // solves.
    let g = general::<N>(seed + 2, 2.0);
    let lu = Lu::factor(g).unwrap();
    let mut permuted = g;
    for k in 0..N {
        permuted.swap(k, lu.pivots[k]);
    }
    for i in 0..N {
        for j in 0..N {
            let lower = |r: usize, k: usize| match r.cmp(&k) {
                core::cmp::Ordering::Equal => 1.0,
                core::cmp::Ordering::Greater => lu.lu[r][k],
                core::cmp::Ordering::Less => 0.0,
            };
            let upper = |k: usize, c: usize| if k <= c { lu.lu[k][c] } else { 0.0 };
            let product: f64 = (0..N).map(|k| lower(i, k) * upper(k, j)).sum();
            assert!(
                (product - permuted[i][j]).abs() <= tolerance * max_abs(&g),
                "L·U ({i}, {j})"
            );
        }
    }
    let mut x = b;
    lu.solve_in_place(&mut x);
    assert_solves(&g, &x, &b, tolerance);
    let mut x = b;
    lu.solve_transpose_in_place(&mut x);
    assert_solves(&transpose(&g), &x, &b, tolerance);

    // The slice storage: the same operations, so the same bits.
    let mut flat = [0.0; MAX_DIM * MAX_DIM];
    let n = N;
    flat[..n * n].copy_from_slice(a.as_flattened());
    let sliced = Cholesky::factor(RowMajor::new(&mut flat[..], n).unwrap()).unwrap();
    let mut z = b;
    sliced.solve_in_place(&mut z);
    let mut x = b;
    cholesky.solve_in_place(&mut x);
    assert_eq!(bits(&x), bits(&z));
    assert_eq!(
        sliced.smallest_eigenvalue(6).to_bits(),
        cholesky.smallest_eigenvalue(6).to_bits()
    );
    assert_eq!(
        sliced.singular_value_lower_bound().to_bits(),
        cholesky.singular_value_lower_bound().to_bits()
    );
    flat[..n * n].copy_from_slice(a.as_flattened());
    let sliced = Ldlt::factor(RowMajor::new(&mut flat[..], n).unwrap()).unwrap();
    let mut z = b;
    sliced.solve_in_place(&mut z);
    assert_eq!(bits(&y), bits(&z));
    flat[..n * n].copy_from_slice(g.as_flattened());
    let sliced = Lu::factor(RowMajor::new(&mut flat[..], n).unwrap()).unwrap();
    assert_eq!(sliced.pivots, lu.pivots);
    for transposed in [false, true] {
        let (mut x, mut z) = (b, b);
        if transposed {
            lu.solve_transpose_in_place(&mut x);
            sliced.solve_transpose_in_place(&mut z);
        } else {
            lu.solve_in_place(&mut x);
            sliced.solve_in_place(&mut z);
        }
        assert_eq!(bits(&x), bits(&z));
    }
    assert_eq!(
        sliced.smallest_singular_value(6).to_bits(),
        lu.smallest_singular_value(6).to_bits()
    );
    assert_eq!(
        sliced.singular_value_lower_bound().to_bits(),
        lu.singular_value_lower_bound().to_bits()
    );
}

fn x_of<const N: usize>(c: &Cholesky<[[f64; N]; N]>, b: [f64; N]) -> [f64; N] {
    let mut x = b;
    c.solve_in_place(&mut x);
    x
}

fn bits<const N: usize>(x: &[f64; N]) -> [u64; N] {
    x.map(f64::to_bits)
}

#[test]
fn every_factorisation_reproduces_its_matrix_and_solves_with_it() {
    check_size::<1>(1);
    check_size::<2>(2);
    check_size::<3>(3);
    check_size::<5>(5);
    check_size::<7>(7);
    for seed in 0..20 {
        check_size::<6>(100 + seed);
    }
    check_size::<MAX_DIM>(16);
}

#[test]
fn a_small_spd_system_solves_to_rounding() {
    let a = [[4.0, 2.0, 0.4], [2.0, 3.0, 0.5], [0.4, 0.5, 2.0]];
    let b = [1.0, 2.0, 3.0];
    for x in [
        x_of(&Cholesky::factor(a).unwrap(), b),
        {
            let mut x = b;
            Ldlt::factor(a).unwrap().solve_in_place(&mut x);
            x
        },
        {
            let mut x = b;
            Lu::factor(a).unwrap().solve_in_place(&mut x);
            x
        },
    ] {
        let r = product(&a, &x);
        for i in 0..3 {
            assert!((r[i] - b[i]).abs() < 1e-14, "{x:?}");
        }
    }
}

#[test]
fn an_indefinite_matrix_is_refused_at_its_pivot() {
    // Pivot 1: 1 − 2² = −3.
    let a = [[1.0, 2.0], [2.0, 1.0]];
    let refused = NotPositiveDefinite {
        index: 1,
        pivot: -3.0,
    };
    assert_eq!(Cholesky::factor(a).unwrap_err(), refused);
    assert_eq!(Ldlt::factor(a).unwrap_err(), refused);
    // Semi-definite: a zero pivot.
    let a = [[1.0, 1.0], [1.0, 1.0]];
    let zero = NotPositiveDefinite {
        index: 1,
        pivot: 0.0,
    };
    assert_eq!(Cholesky::factor(a).unwrap_err(), zero);
    assert_eq!(Ldlt::factor(a).unwrap_err(), zero);
    assert_eq!(
        Cholesky::factor([[-1.0]]).unwrap_err(),
        NotPositiveDefinite {
            index: 0,
            pivot: -1.0
        }
    );
}

#[test]
fn non_finite_pivots_are_refused() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut a = spd::<4>(9);
        a[2][2] = bad;
        for e in [
            Cholesky::factor(a).unwrap_err(),
            Ldlt::factor(a).unwrap_err(),
        ] {
            assert_eq!(e.index, 2, "{bad}");
            assert!(!e.pivot.is_finite(), "{bad}: {}", e.pivot);
        }
        // A NaN below the diagonal reaches the next pivot.
        let mut a = spd::<4>(9);
        a[3][1] = f64::NAN;
        assert_eq!(Cholesky::factor(a).unwrap_err().index, 3);
        assert_eq!(Ldlt::factor(a).unwrap_err().index, 3);
        let mut g = general::<4>(3, 2.0);
        g[1][1] = bad;
        g[1][0] = bad;
        assert!(Lu::factor(g).is_err(), "{bad}");
    }
}

#[test]
fn a_singular_matrix_is_refused_at_its_column() {
    assert_eq!(
        Lu::factor([[1.0, 2.0], [2.0, 4.0]]).unwrap_err(),
        Singular { index: 1 }
    );
    assert_eq!(
        Lu::factor([[0.0, 0.0], [0.0, 0.0]]).unwrap_err(),
        Singular { index: 0 }
    );
    // Rank 2 of 3: the third row the sum of the first two.
    let a = [[1.0, 2.0, 3.0], [0.5, -1.0, 4.0], [1.5, 1.0, 7.0]];
    assert_eq!(Lu::factor(a).unwrap_err(), Singular { index: 2 });
    // Regular, if only just: the last pivot, about −5e-14, is above 2·ε·max|A| ≈ 1.8e-15.
    let mut nearly = [[1.0, 2.0], [2.0, 4.0 + 1e-13]];
    let lu = Lu::factor(nearly).unwrap();
    assert!(lu.singular_value_lower_bound() < 1e-12);
    // Within it, singular.
    nearly[1][1] = 4.0 + 1e-15;
    assert_eq!(Lu::factor(nearly).unwrap_err(), Singular { index: 1 });
    // A NaN anywhere makes the whole matrix unusable.
    let mut g = general::<3>(4, 2.0);
    g[0][0] = f64::NAN;
    assert!(Lu::factor(g).is_err());
}

#[test]
fn the_errors_convert_and_display() {
    let e: LinalgError = NotPositiveDefinite {
        index: 1,
        pivot: -3.0,
    }
    .into();
    assert_eq!(
        e.to_string(),
        "matrix not positive definite (pivot 1 = -3e0)"
    );
    let e: LinalgError = Singular { index: 2 }.into();
    assert_eq!(e.to_string(), "matrix singular at column 2");
}

#[test]
fn slice_storage_checks_its_size() {
    let mut entries = [1.0; 3];
    assert_eq!(
        RowMajor::new(&mut entries[..], 2).unwrap_err(),
        LinalgError::Length {
            what: "matrix",
            needed: 4,
            len: 3
        }
    );
    let mut big = [0.0; (MAX_DIM + 1) * (MAX_DIM + 1)];
    assert_eq!(
        RowMajor::new(&mut big[..], MAX_DIM + 1).unwrap_err(),
        LinalgError::TooLarge { dim: MAX_DIM + 1 }
    );
    // A longer slice is fine: only its first n·n values are the matrix.
    let mut entries = [4.0, 0.0, 0.0, 16.0, 99.0];
    let c = Cholesky::factor(RowMajor::new(&mut entries[..], 2).unwrap()).unwrap();
    let mut x = [4.0, 16.0, 5.0];
    c.solve_in_place(&mut x);
    assert_eq!(x, [1.0, 1.0, 5.0]);
    assert_eq!(entries[4], 99.0);
    // And an empty matrix factors and solves nothing.
    let c = Cholesky::factor(RowMajor::new(&mut entries[..0], 0).unwrap()).unwrap();
    let mut x = [3.0];
    c.solve_in_place(&mut x);
    assert_eq!(x, [3.0]);
    assert_eq!(c.singular_value_lower_bound(), f64::INFINITY);
}

#[test]
fn a_short_right_hand_side_becomes_nan() {
    let a = spd::<3>(5);
    let mut b = [1.0; 2];
    Cholesky::factor(a).unwrap().solve_in_place(&mut b);
    assert!(b.iter().all(|v| v.is_nan()));
    let mut b = [1.0; 2];
    Ldlt::factor(a).unwrap().solve_in_place(&mut b);
    assert!(b.iter().all(|v| v.is_nan()));
    let lu = Lu::factor(a).unwrap();
    let mut b = [1.0; 2];
    lu.solve_in_place(&mut b);
    assert!(b.iter().all(|v| v.is_nan()));
    let mut b = [1.0; 2];
    lu.solve_transpose_in_place(&mut b);
    assert!(b.iter().all(|v| v.is_nan()));
    // A b too short for the factor: NaN.
    let mut flat = [4.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 4.0];
    let cholesky = Cholesky::factor(RowMajor::new(&mut flat[..], 3).unwrap()).unwrap();
    let mut b = [1.0; 2];
    cholesky.solve_in_place(&mut b);
    assert!(b.iter().all(|v| v.is_nan()));
    // A slice too short for n, and a matrix that is not positive definite.
    assert_eq!(
        RowMajor::new(&mut [1.0; 3][..], 2).err(),
        Some(LinalgError::Length {
            what: "matrix",
            needed: 4,
            len: 3
        })
    );
    assert_eq!(
        Cholesky::factor(RowMajor::new(&mut [1.0, 2.0, 2.0, 1.0][..], 2).unwrap()).err(),
        Some(NotPositiveDefinite {
            index: 1,
            pivot: -3.0
        })
    );
}

#[test]
fn smallest_singular_values_match_a_diagonal_case() {
    let a = [[3.0, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 2.0]];
    let s = Lu::factor(a).unwrap().smallest_singular_value(8);
    assert!((s - 1e-4).abs() < 1e-12, "{s}");
    let g = [[9.0, 0.0, 0.0], [0.0, 1e-8, 0.0], [0.0, 0.0, 4.0]];
    let e = Cholesky::factor(g).unwrap().smallest_eigenvalue(8);
    assert!((e - 1e-8).abs() < 1e-16, "{e}");
}

#[test]
fn lower_bounds_are_below_the_singular_values() {
    // σ_min of T = [[2, 0, 0], [1, 3, 0], [0.5, −1, 1e-3]]: T·Tᵀ has the Cholesky factor T,
    // so √λ_min(T·Tᵀ) by inverse iteration is σ_min(T).
    let t = [[2.0, 0.0, 0.0], [1.0, 3.0, 0.0], [0.5, -1.0, 1e-3]];
    let ttt: [[f64; 3]; 3] =
        core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|k| t[i][k] * t[j][k]).sum()));
    let c = Cholesky::factor(ttt).unwrap();
    let sigma = libm::sqrt(c.smallest_eigenvalue(50));
    let bound = triangular_singular_value_lower_bound(&t, true, false);
    assert!(bound <= sigma && bound > 0.5 * sigma, "{bound} vs {sigma}");
    assert!((c.singular_value_lower_bound() - bound).abs() <= 1e-9 * bound);
    // The same matrix as an upper triangle (its transpose).
    assert_eq!(
        triangular_singular_value_lower_bound(&transpose(&t), false, false),
        bound
    );
    let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.5, 4.0]];
    let lu = Lu::factor(a).unwrap();
    let sigma = lu.smallest_singular_value(50);
    let bound = lu.singular_value_lower_bound();
    assert!(bound <= sigma && bound > 0.05 * sigma, "{bound} vs {sigma}");
    // A zero pivot gives 0 or NaN, neither of which clears a threshold.
    let zero = [[0.0, 0.0], [1.0, 1.0]];
    assert_eq!(
        triangular_singular_value_lower_bound(&zero, true, false),
        0.0
    );
    let zero = [[1.0, 0.0], [0.0, 0.0]];
    assert!(triangular_singular_value_lower_bound(&zero, true, false).is_nan());
}

/// ‖A·X − I‖_max for X claimed to be A⁻¹.
fn inverse_residual<const N: usize>(a: &[[f64; N]; N], x: &[[f64; N]; N]) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..N {
        for j in 0..N {
            let e = (0..N).map(|k| a[i][k] * x[k][j]).sum::<f64>() - f64::from(i == j);
            worst = worst.max(e.abs());
        }
    }
    worst
}

#[test]
fn explicit_inverses_invert_their_matrices() {
    for seed in 0..50 {
        // Diagonal shift 0: pivoting is exercised; the condition numbers stay moderate.
        let a = general::<5>(seed, 0.0);
        let x = inverse::lu_inverse(a).unwrap();
        let condition = max_abs(&a) * max_abs(&x) * 25.0;
        assert!(
            inverse_residual(&a, &x) <= 50.0 * EPS * condition,
            "seed {seed}"
        );
        // C⁻¹ of A = C·Cᵀ: (C⁻¹)ᵀ·C⁻¹ = A⁻¹, and C⁻¹ is lower triangular.
        let s = spd::<5>(seed);
        let c_inverse = inverse::cholesky_factor_inverse(s).unwrap();
        for i in 0..5 {
            for j in (i + 1)..5 {
                assert_eq!(c_inverse[i][j], 0.0);
            }
        }
        let s_inverse: [[f64; 5]; 5] = core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..5).map(|k| c_inverse[k][i] * c_inverse[k][j]).sum())
        });
        assert!(inverse_residual(&s, &s_inverse) <= 1e3 * EPS, "seed {seed}");
        // A⁻¹ by L·D·Lᵀ from the lower triangle alone: symmetric, and it inverts A.
        let mut lower_only = s;
        for i in 0..5 {
            for j in (i + 1)..5 {
                lower_only[i][j] = f64::NAN;
            }
        }
        let symmetric = inverse::symmetric_inverse(lower_only).unwrap();
        assert_eq!(symmetric, transpose(&symmetric), "seed {seed}");
        assert!(inverse_residual(&s, &symmetric) <= 1e3 * EPS, "seed {seed}");
        // ‖A⁻¹‖_F² from the helper against the sum written out.
        let f: f64 = x.as_flattened().iter().map(|v| v * v).sum();
        assert_eq!(inverse::frobenius_squared(&x), f);
    }
}

#[test]
fn explicit_inverses_fail_where_the_factorisations_do() {
    let mut singular = general::<4>(3, 0.0);
    singular[2] = singular[1];
    assert_eq!(
        inverse::lu_inverse(singular).unwrap_err(),
        Lu::factor(singular).unwrap_err()
    );
    let mut indefinite = spd::<4>(5);
    indefinite[2][2] = -1.0;
    assert_eq!(
        inverse::cholesky_factor_inverse(indefinite).unwrap_err(),
        Cholesky::factor(indefinite).unwrap_err()
    );
    assert_eq!(
        inverse::symmetric_inverse(indefinite).unwrap_err().index,
        Cholesky::factor(indefinite).unwrap_err().index
    );
    let mut nan = spd::<4>(7);
    nan[0][0] = f64::NAN;
    assert!(inverse::cholesky_factor_inverse(nan).is_err());
    assert!(inverse::symmetric_inverse(nan).is_err());
}

#[test]
fn the_inverse_iteration_finds_a_diagonal_eigenvalue() {
    // a·b = diag(1/d²): its inverse diag(d²) has λ_min = d_min² = 0.25.
    let d = [2.0, 0.5, 3.0];
    let a: [[f64; 3]; 3] =
        core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 / d[i] } else { 0.0 }));
    let lambda = inverse::smallest_eigenvalue_from_inverse(&a, &a, 40);
    assert!((lambda - 0.25).abs() < 1e-9, "{lambda}");
}
