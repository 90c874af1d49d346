//! The whole path for a large diagonal system (issue 14): four hundred
//! independent oscillators expand, compile, and integrate with DOPRI5
//! through the written-out solve (one division per coordinate; before,
//! past 200 coordinates `accelerations` called the runtime's dense
//! Cholesky on the 400 × 400 M it built on the stack), against the closed
//! form. And the symbolic Jacobians of a sparse system, written as their
//! nonzero entries on zeroed matrices (`engine/src/expand/jacobian.rs`),
//! against the derivatives by hand and central differences.
//!
//! Why 400 and not more: this file takes rustc 69 s (load 3.6). At 1000
//! coordinates rustc 1.95 crashed (SIGSEGV, a stack overflow in LLVM's
//! DWARF writer) unless given `RUST_MIN_STACK=536870912`, then took 6 min
//! 50 s. The runtime's `Solver::solve` for N = 1000 then needed a stack
//! frame of about 67 MB: Radau5's N × N Jacobians and LU factors, which
//! every run carried in the stepper's state; they are boxed and built out
//! of line now, so the DOPRI5 run below fits the 2 MB of a test thread
//! (before: a 64 MB thread).

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{Method, Solver};
use lagrangian::runtime::linearize::finite_difference_jacobians;
use lagrangian::runtime::modal::DEFAULT_RELATIVE_STEP;

const N: usize = 400;

/// N independent oscillators: θ̈ᵢ = −(kᵢ/mᵢ) θᵢ.
#[lagrangian(
    const N = 400,
    coordinates(th[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
    potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2)),
)]
pub struct Oscillators {
    pub m: [f64; 400],
    pub k: [f64; 400],
}

/// A chain of 32 with a mass that grows with the coordinate, an inertial
/// coupling c θᵢ θ̇ᵢ θ̇ᵢ₊₁ between neighbours and an input on the first:
/// M is tridiagonal and depends on q, so ∂f/∂q, ∂f/∂q̇ and ∂M/∂q_k have
/// about 3N, 3N and 3N nonzero entries of 2N², N² and N³.
#[lagrangian(
    const N = 32,
    coordinates(th[N]),
    inputs(u),
    kinetic = sum(0..N, |i| 0.5 * m[i] * (1.0 + th[i].powi(2)) * dt(th[i]).powi(2))
        + sum(0..N - 1, |i| c * th[i] * dt(th[i]) * dt(th[i + 1])),
    potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2)),
    power = u * dt(th[0]),
    jacobians,
)]
pub struct Chain {
    pub m: [f64; 32],
    pub k: [f64; 32],
    pub c: f64,
}

/// Deterministic values in [lo, hi).
fn values<const L: usize>(seed: u64, lo: f64, hi: f64) -> [f64; L] {
    let mut x = seed;
    std::array::from_fn(|_| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    })
}

/// Runs `f` on a thread with a stack of `mb` MB: the states and Jacobians
/// of these systems are arrays on the stack (a `[SMatrix<32, 32>; 32]` is
/// 256 kB), more than the 2 MB of a test thread may hold.
fn with_stack(mb: usize, f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(mb << 20)
        .spawn(f)
        .expect("a thread")
        .join()
        .expect("the test thread");
}

#[test]
fn four_hundred_oscillators_follow_the_closed_form() {
    // Written out, not the runtime's dense loop.
    assert!(!Oscillators::GENERATED_RUST.contains("solve_spd"));
    // A test thread's stack: an explicit run carries only O(N) state.
    with_stack(2, || {
        let s = Oscillators {
            m: values(1, 0.5, 2.0),
            k: values(2, 1.0, 100.0),
        };
        let q0 = SVector::<f64, N>::from(values::<N>(3, -1.0, 1.0));
        let v0 = SVector::<f64, N>::from(values::<N>(4, -1.0, 1.0));
        let omega: Vec<f64> = (0..N).map(|i| (s.k[i] / s.m[i]).sqrt()).collect();
        let exact = |i: usize, t: f64| {
            let w = omega[i];
            q0[i] * (w * t).cos() + v0[i] / w * (w * t).sin()
        };
        let (rtol, atol) = (1e-10, 1e-12);
        let solver = Solver::builder()
            .method(Method::dopri5(rtol, atol))
            .t_span(0.0, 0.5)
            .output_dt(0.25)
            .build()
            .unwrap();
        let mut worst = 0.0_f64;
        let mut samples = 0;
        let stats = solver
            .solve(&s, &NoInput, q0, v0, |x: &Sample<N>| {
                for i in 0..N {
                    worst = worst.max((x.q[i] - exact(i, x.t)).abs());
                }
                samples += 1;
                Ok::<(), std::io::Error>(())
            })
            .unwrap();
        // An accepted step's error estimate has an RMS over the 2N + 1
        // components (q, q̇, the work) of at most 1 in units of atol +
        // rtol·|y|, so each component's is at most √(2N + 1) of those, with
        // |y| at most ymax (the largest amplitude of θ or θ̇). An undamped
        // oscillator adds the steps' errors without growth: after `steps`
        // steps, at most steps·√(2N + 1)·(atol + rtol·ymax). Loose (the
        // fifth-order solution carried on is better than the estimate), but
        // a wrong frequency or a coordinate mixed up with another is off by
        // O(1).
        let ymax = (0..N)
            .map(|i| (q0[i].powi(2) + (v0[i] / omega[i]).powi(2)).sqrt() * omega[i].max(1.0))
            .fold(0.0, f64::max);
        let bound = stats.steps as f64 * ((2 * N + 1) as f64).sqrt() * (atol + rtol * ymax);
        println!(
            "N = {N}: {} steps, {} evaluations, worst |θ − θ_exact| = {worst:e} (bound {bound:e})",
            stats.steps, stats.rhs_evaluations
        );
        assert_eq!(samples, 3);
        assert!(stats.steps >= 3, "{stats:?}");
        assert!(worst <= bound, "{worst:e} > {bound:e}");
    });
}

#[test]
fn sparse_jacobians_are_the_derivatives() {
    // Both methods write their nonzero entries on zeroed matrices.
    let src = Chain::GENERATED_RUST;
    let body = |name: &str| {
        let at = src.find(&format!("pub fn {name}(")).expect(name);
        &src[at..at + src[at..].find("\n    }\n").expect("the method's end")]
    };
    for name in ["forcing_jacobians", "mass_matrix_derivatives"] {
        let b = body(name);
        assert!(
            b.contains("::zeros()") && !b.contains("from_array_storage"),
            "{name}: {b}"
        );
    }
    with_stack(64, || {
        const C: usize = 32;
        let s = Chain {
            m: values(5, 0.5, 2.0),
            k: values(6, 1.0, 5.0),
            c: 0.1,
        };
        for seed in 0..5 {
            let q = SVector::<f64, C>::from(values::<C>(10 + seed, -1.0, 1.0));
            let v = SVector::<f64, C>::from(values::<C>(20 + seed, -1.0, 1.0));
            let u = SVector::<f64, 1>::new(0.3);
            let j = s.jacobians(0.0, &q, &v, &u);
            // ∂M/∂q by hand: ∂Mᵢᵢ/∂θᵢ = 2 mᵢ θᵢ, ∂Mᵢ,ᵢ₊₁/∂θᵢ = c, all else 0
            // (exact but for the one rounding of 2 mᵢ θᵢ).
            for k in 0..C {
                for a in 0..C {
                    for b in 0..C {
                        let want = if a == k && b == k {
                            2.0 * s.m[k] * q[k]
                        } else if (a == k && b == k + 1) || (b == k && a == k + 1) {
                            s.c
                        } else {
                            0.0
                        };
                        let got = j.mass_q[k][(a, b)];
                        assert!(
                            (got - want).abs() <= 2.0 * f64::EPSILON * want.abs(),
                            "∂M[{a}][{b}]/∂θ{k} = {got}, not {want}"
                        );
                    }
                }
            }
            // f is at most quadratic in each variable, so the central
            // difference has no truncation error: what is left is rounding,
            // ε |f| / h ≈ 4e-11 of the scale 1 + max |entry| + |f|; 1e-8.
            // An entry the pattern leaves out is exactly 0 in both (f does
            // not depend on that variable, so both evaluations are the same).
            let fd = finite_difference_jacobians(&s, 0.0, &q, &v, &u, DEFAULT_RELATIVE_STEP);
            let f = s.forcing(0.0, &q, &v, &u).amax();
            let pairs = [
                ("∂f/∂q", j.forcing_q.as_slice(), fd.forcing_q.as_slice()),
                ("∂f/∂q̇", j.forcing_v.as_slice(), fd.forcing_v.as_slice()),
                ("∂f/∂u", j.forcing_u.as_slice(), fd.forcing_u.as_slice()),
            ];
            for (what, a, b) in pairs {
                let scale = 1.0 + f + a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                for (x, y) in a.iter().zip(b) {
                    assert!((x - y).abs() <= 1e-8 * scale, "{what}: {x} against {y}");
                    assert_eq!(*x == 0.0, *y == 0.0, "{what}: {x} against {y}");
                }
            }
            // ∂f₀/∂u = 1 (the power u θ̇₀).
            assert_eq!(j.forcing_u[(0, 0)], 1.0);
        }
    });
}
