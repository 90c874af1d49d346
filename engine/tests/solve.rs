//! The written-out solve M a = f (`lagrangian_engine::solve`) against an
//! independent dense solve, on random symmetric positive definite matrices
//! with random zero patterns, and its failures.

// Index loops read as the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use lagrangian_engine::solve::{SolveFailure, SpdSolve, Value};
use lagrangian_engine_fixtures::pendulum;

/// SplitMix64, numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Gaussian elimination with partial pivoting: the independent reference.
fn reference_solve(m: &[Vec<f64>], f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let mut a: Vec<Vec<f64>> = m.to_vec();
    let mut b = f.to_vec();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let k = a[r][c] / a[c][c];
            for j in c..n {
                a[r][j] -= k * a[c][j];
            }
            b[r] -= k * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|j| a[r][j] * x[j]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// A random symmetric positive definite M = S A S and its pattern: A
/// strictly diagonally dominant with each off-diagonal entry nonzero with
/// probability `density`, S diagonal with entries 10^±3.
fn random_spd(rng: &mut Rng, n: usize, density: f64) -> (Vec<Vec<f64>>, Vec<Vec<bool>>) {
    let mut m = vec![vec![0.0; n]; n];
    let mut nz = vec![vec![false; n]; n];
    for i in 0..n {
        for j in 0..i {
            if (rng.next() + 1.0) / 2.0 < density {
                let x = rng.next();
                m[i][j] = x;
                m[j][i] = x;
                nz[i][j] = true;
            }
        }
    }
    for i in 0..n {
        let row: f64 = (0..n).filter(|&j| j != i).map(|j| m[i][j].abs()).sum();
        m[i][i] = row + 0.01 + (rng.next() + 1.0);
    }
    // Symmetric diagonal scaling S M S keeps the pattern and definiteness and
    // spreads the magnitudes, as coordinates in m and rad do.
    let s: Vec<f64> = (0..n).map(|_| 10f64.powf(3.0 * rng.next())).collect();
    for i in 0..n {
        for j in 0..n {
            m[i][j] *= s[i] * s[j];
        }
    }
    (m, nz)
}

fn plan_for(nz: &[Vec<bool>]) -> SpdSolve {
    SpdSolve::plan(nz.len(), &|i, j| nz[i][j])
}

/// Residual bound: a backward-stable solve leaves |M a − f| within a few n·u
/// of |M| |a| + |f| per row; 1e-13 allows n up to ~100 at u = 1.1e-16.
fn check_residual(m: &[Vec<f64>], f: &[f64], a: &[f64]) {
    let n = f.len();
    for i in 0..n {
        let r: f64 = (0..n).map(|j| m[i][j] * a[j]).sum::<f64>() - f[i];
        let scale: f64 = (0..n).map(|j| (m[i][j] * a[j]).abs()).sum::<f64>() + f[i].abs();
        assert!(
            r.abs() <= 1e-13 * scale,
            "row {i}: residual {r:e} against scale {scale:e}"
        );
    }
}

#[test]
fn agrees_with_a_dense_solve_on_random_sparse_matrices() {
    let mut rng = Rng(20261213);
    let mut cases = 0;
    for n in 1..=12 {
        for &density in &[0.0, 0.2, 0.5, 1.0] {
            for _ in 0..25 {
                let (m, nz) = random_spd(&mut rng, n, density);
                let f: Vec<f64> = (0..n).map(|_| 100.0 * rng.next()).collect();
                let plan = plan_for(&nz);
                // Reading an entry the pattern says is zero would give NaN and
                // fail the solve.
                let mass = |i: usize, j: usize| {
                    assert!(i >= j, "M({i}, {j}) read above the diagonal");
                    if i == j || nz[i][j] {
                        m[i][j]
                    } else {
                        f64::NAN
                    }
                };
                let a = plan.eval(&mass, &f).expect("positive definite");
                check_residual(&m, &f, &a);
                let x = reference_solve(&m, &f);
                // Each diagonal of A exceeds its row's other entries by at least
                // 0.01, so cond(A) ≤ ~200 n (Gershgorin), and LDLᵀ commutes
                // with the scaling S: each component of `a` is good to about
                // cond(A)·n·u ≈ 3e-12 at n = 12. 1e-9 leaves room for the
                // reference, whose partial pivoting is not scaling-invariant.
                for i in 0..n {
                    let tol = 1e-9 * (x[i].abs() + a[i].abs()).max(1e-300);
                    assert!(
                        (a[i] - x[i]).abs() <= tol,
                        "n = {n}, density {density}: a[{i}] = {} against {}",
                        a[i],
                        x[i]
                    );
                }
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 12 * 4 * 25);
}

#[test]
fn an_arrow_has_no_fill() {
    // The brick-rod's M: x couples to θ1 and θ2, which do not couple.
    let nz = vec![
        vec![false, false, false],
        vec![true, false, false],
        vec![true, false, false],
    ];
    let plan = plan_for(&nz);
    // A tip (degree 1) goes first, not the hub x (degree 2).
    assert_eq!(plan.order[0], 1);
    // No step starts from a structural zero (no fill-in).
    let fills = plan.steps.iter().filter(|s| {
        matches!(
            s,
            lagrangian_engine::solve::Step::Reduce {
                base: Value::Zero,
                ..
            }
        )
    });
    assert_eq!(fills.count(), 0);
    let dense = plan_for(&vec![vec![true; 3]; 3]);
    assert!(plan.op_count() < dense.op_count());
}

#[test]
fn a_diagonal_matrix_takes_one_division_per_coordinate() {
    let plan = plan_for(&vec![vec![false; 5]; 5]);
    // fᵢ / dᵢ: each reciprocal would be read once, so none is formed.
    assert_eq!(plan.op_count(), 5);
    let a = plan
        .eval(&|i, _| (i + 1) as f64, &[1.0, 2.0, 3.0, 4.0, 5.0])
        .unwrap();
    assert_eq!(a, vec![1.0; 5]);
}

#[test]
fn dense_operation_counts() {
    for n in [3, 10, 20, 40] {
        let plan = plan_for(&vec![vec![true; n]; n]);
        let ops = plan.op_count();
        // A multiply and a subtract per product: j for pivot j and j for each
        // of its n−1−j multipliers; a multiply per multiplier; n divisions
        // (the last pivot's is a quotient, read once: no product after it);

        let pairs: usize = (0..n).map(|j| j + (n - 1 - j) * j).sum();
        let formula = 2 * pairs + (n - 1) * n / 2 + n + 2 * n * (n - 1) + n - 1;
        assert_eq!(ops, formula, "n = {n}");
        println!("dense n = {n}: {ops} operations");
    }
}

#[test]
fn failures_are_reported_not_returned_as_numbers() {
    let nz = vec![vec![true; 3]; 3];
    let plan = plan_for(&nz);
    let f = [1.0, 2.0, 3.0];
    let from = |m: [[f64; 3]; 3]| move |i: usize, j: usize| m[i][j];
    // Singular: rank 1.
    let singular = from([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]);
    assert!(matches!(
        plan.eval(&singular, &f),
        Err(SolveFailure::Pivot(_))
    ));
    // Indefinite.
    let indefinite = from([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    assert!(matches!(
        plan.eval(&indefinite, &f),
        Err(SolveFailure::Pivot(_))
    ));
    // NaN or an infinity anywhere in the lower triangle reaches a pivot.
    for (i, j) in [(0, 0), (1, 0), (2, 1), (2, 2)] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = [[4.0, 1.0, 1.0], [1.0, 4.0, 1.0], [1.0, 1.0, 4.0]];
            m[i][j] = bad;
            m[j][i] = bad;
            let r = plan.eval(&from(m), &f);
            assert!(r.is_err(), "M({i}, {j}) = {bad} gave {r:?}");
        }
    }
    // A non-finite f passes the pivots and shows in the solution.
    let good = from([[4.0, 1.0, 1.0], [1.0, 4.0, 1.0], [1.0, 1.0, 4.0]]);
    let a = plan.eval(&good, &[1.0, f64::NAN, 3.0]).unwrap();
    assert!(a.iter().any(|x| !x.is_finite()));
}

#[test]
fn plans_are_deterministic() {
    let mut rng = Rng(7);
    for n in [4, 9, 16] {
        let (_, nz) = random_spd(&mut rng, n, 0.3);
        assert_eq!(plan_for(&nz), plan_for(&nz));
    }
}

/// Through the whole expansion: which systems get a written-out solve.
mod expansion {
    use lagrangian_engine::Derived;
    use proc_macro2::TokenStream;
    use quote::quote;

    fn derived(attr: TokenStream, item: TokenStream) -> Derived {
        match Derived::new(attr, item) {
            Ok(d) => d,
            Err(f) => panic!("unexpected error: {}", f.error),
        }
    }

    fn pendulum(n: usize) -> Derived {
        let (attr, item) = super::pendulum::indexed_pendulum(n);
        derived(attr, item)
    }

    #[test]
    fn the_dense_pendulum_is_written_out_to_n_20_and_not_at_40() {
        let plan = pendulum(20).solve_plan().expect("written out at N = 20");
        assert_eq!(plan.op_count(), 3649);
        assert!(pendulum(40).solve_plan().is_none());
        let text = pendulum(40).generate().to_string();
        assert!(
            text.contains("solve_spd"),
            "N = 40 calls the runtime's loop"
        );
    }

    #[test]
    fn a_long_chain_with_a_diagonal_mass_matrix_is_written_out() {
        // 150 masses on springs in a row: M is diagonal, so the solve is one
        // division per mass whatever N is.
        let d = derived(
            quote! {
                const N = 150,
                coordinates(x[N]),
                kinetic = sum(0..N, |i| 0.5 * m[i] * dt(x[i]).powi(2)),
                potential = sum(1..N, |i| 0.5 * k * (x[i] - x[i - 1]).powi(2)),
            },
            quote!(
                struct Chain {
                    m: [f64; 150],
                    k: f64,
                }
            ),
        );
        let plan = d.solve_plan().expect("a diagonal M is written out");
        assert_eq!(plan.op_count(), 150);
        assert!(!d.generate().to_string().contains("solve_spd"));
    }
}
