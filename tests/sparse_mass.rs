//! Systems whose mass matrix is structurally sparse, as the macro emits
//! them: M zeroed with only its nonzero entries written, its texts listing
//! only those (`expand/mass.rs`). Checked against M, f and q̈ assembled
//! by hand from the energies (the diagonal system's q̈ in closed form, the
//! chain's by nalgebra's Cholesky of the hand-assembled M).

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;

/// Twelve independent oscillators: M = diag(m), f = −k θ.
#[lagrangian(
    const N = 12,
    coordinates(th[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
    potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2)),
)]
pub struct Oscillators {
    pub m: [f64; 12],
    pub k: [f64; 12],
}

/// Thirty masses with an inertial coupling c between neighbours (an inerter,
/// T = Σ ½ mᵢ θ̇ᵢ² + Σ ½ c (θ̇ᵢ₊₁ − θ̇ᵢ)²) and springs to ground and between
/// neighbours: M = diag(m) + c L and K = diag(k) + s L with L the path
/// Laplacian, tridiagonal (88 of 900 entries nonzero).
#[lagrangian(
    const N = 30,
    coordinates(th[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2))
        + sum(0..N - 1, |i| 0.5 * c * (dt(th[i + 1]) - dt(th[i])).powi(2)),
    potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2))
        + sum(0..N - 1, |i| 0.5 * s * (th[i + 1] - th[i]).powi(2)),
)]
pub struct Chain {
    pub m: [f64; 30],
    pub k: [f64; 30],
    pub c: f64,
    pub s: f64,
}

/// Deterministic values in [lo, hi).
fn values<const N: usize>(seed: u64, lo: f64, hi: f64) -> [f64; N] {
    let mut x = seed;
    std::array::from_fn(|_| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    })
}

#[test]
fn diagonal_mass_matrix_is_written_as_its_diagonal() {
    let s = Oscillators {
        m: values(1, 0.5, 2.0),
        k: values(2, 1.0, 5.0),
    };
    let q = SVector::<f64, 12>::from(values::<12>(3, -1.0, 1.0));
    let v = SVector::<f64, 12>::from(values::<12>(4, -1.0, 1.0));
    let u = SVector::<f64, 0>::zeros();
    let m = System::mass_matrix(&s, 0.0, &q);
    let (mb, f) = System::mass_matrix_and_forcing(&s, 0.0, &q, &v, &u);
    assert_eq!(m, mb);
    assert_eq!(f, System::forcing(&s, 0.0, &q, &v, &u));
    let a = System::accelerations(&s, 0.0, &q, &v, &u).unwrap();
    for i in 0..12 {
        for j in 0..12 {
            let want = if i == j { s.m[i] } else { 0.0 };
            assert_eq!(m[(i, j)].to_bits(), want.to_bits(), "M[{i}][{j}]");
            let text = Oscillators::MASS_MATRIX_TEXT[i][j];
            let want = if i == j {
                format!("m[{i}]")
            } else {
                "0".into()
            };
            assert_eq!(text, want, "MASS_MATRIX_TEXT[{i}][{j}]");
        }
        // f = −k θ, q̈ = −k θ / m (the written-out LDLᵀ multiplies by 1/m:
        // at most an ulp or two from the quotient).
        assert_eq!(f[i], -s.k[i] * q[i], "f[{i}]");
        let want = -s.k[i] * q[i] / s.m[i];
        assert!(
            (a[i] - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
            "q̈[{i}]"
        );
    }
    assert_eq!(s.mass_matrix_entry_text(3, 3), Some("m[3]"));
    assert_eq!(s.mass_matrix_entry_text(3, 4), Some("0"));
    let text = Oscillators::EQUATIONS;
    assert_eq!(
        text.lines().filter(|l| l.starts_with("M[")).count(),
        12,
        "{text}"
    );
    assert!(text.contains("\nall other entries of M are 0\n"), "{text}");
    // No N×N literal: the generated source writes the 12 entries on zeros.
    let src = Oscillators::GENERATED_RUST;
    assert!(src.contains("::zeros()"), "{src}");
}

#[test]
fn tridiagonal_chain_matches_the_hand_assembled_equations() {
    let s = Chain {
        m: values(5, 0.5, 2.0),
        k: values(6, 1.0, 5.0),
        c: 0.3,
        s: 2.5,
    };
    const N: usize = 30;
    let laplacian = |a: f64| {
        let mut l = SMatrix::<f64, N, N>::zeros();
        for i in 0..N - 1 {
            l[(i, i)] += a;
            l[(i + 1, i + 1)] += a;
            l[(i, i + 1)] -= a;
            l[(i + 1, i)] -= a;
        }
        l
    };
    let mh = SMatrix::<f64, N, N>::from_diagonal(&SVector::from(s.m)) + laplacian(s.c);
    let kh = SMatrix::<f64, N, N>::from_diagonal(&SVector::from(s.k)) + laplacian(s.s);
    let q = SVector::<f64, N>::from(values::<N>(7, -1.0, 1.0));
    let v = SVector::<f64, N>::from(values::<N>(8, -1.0, 1.0));
    let u = SVector::<f64, 0>::zeros();
    let (m, f) = System::mass_matrix_and_forcing(&s, 0.0, &q, &v, &u);
    assert_eq!(m, System::mass_matrix(&s, 0.0, &q));
    // The same sums in another order: a few ulps of entries of order 1.
    let fh = -(kh * q);
    for i in 0..N {
        for j in 0..N {
            assert!((m[(i, j)] - mh[(i, j)]).abs() <= 1e-15 * 4.0, "M[{i}][{j}]");
            if mh[(i, j)] == 0.0 {
                assert_eq!(m[(i, j)], 0.0, "structural zero M[{i}][{j}]");
            }
        }
        assert!(
            (f[i] - fh[i]).abs() <= 1e-14,
            "f[{i}] = {} ≠ {}",
            f[i],
            fh[i]
        );
    }
    // q̈ by the written-out sparse LDLᵀ against nalgebra's dense Cholesky
    // of the hand-assembled M and f; M's condition number here is below
    // 10, so 1e-13 of |q̈| covers both roundings.
    let a = System::accelerations(&s, 0.0, &q, &v, &u).unwrap();
    let ah = mh.cholesky().expect("M is positive definite").solve(&fh);
    let scale = ah.amax();
    assert!((a - ah).amax() <= 1e-13 * scale, "{}", (a - ah).amax());
    // Only the 30 + 29 entries of the upper triangle are listed.
    let text = Chain::EQUATIONS;
    assert_eq!(
        text.lines().filter(|l| l.starts_with("M[")).count(),
        59,
        "{text}"
    );
    assert!(text.contains("all other entries of M are 0"));
    assert_eq!(Chain::MASS_MATRIX_TEXT[4][5], Chain::MASS_MATRIX_TEXT[5][4]);
    assert_eq!(Chain::MASS_MATRIX_TEXT[4][6], "0");
}
