//! The cart-pole balanced upright by LQR from a 0.3 rad tilt: a
//! `#[lagrangian]` system declared with `jacobians`, linearized about the
//! upright equilibrium with its symbolic Jacobians, the Riccati gain as the
//! runtime's `Input`, integrated with DOPRI5.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{DMatrix, SVector, Vector1, Vector2};
use lagrangian::runtime::integrate::Solver;
use lagrangian::runtime::lqr::Lqr;

/// A cart of mass `mc` on a rail, a point mass `mp` on a massless pole of
/// length `l`, θ from the downward vertical (θ = π is upright), a force `f`
/// on the cart.
#[lagrangian(
    coordinates(x, theta),
    inputs(f),
    let bob = [x + l * theta.sin(), -l * theta.cos(), 0.0],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1],
    power = f * dt(x),
    jacobians,
)]
pub struct CartPole {
    pub mc: f64,
    pub mp: f64,
    pub l: f64,
    pub g: f64,
}

const CART_POLE: CartPole = CartPole {
    mc: 1.0,
    mp: 0.1,
    l: 0.5,
    g: 9.81,
};

fn design() -> Lqr<2, 1> {
    let up = Vector2::new(0.0, std::f64::consts::PI);
    let q = DMatrix::from_diagonal(&lagrangian::nalgebra::DVector::from_vec(vec![
        1.0, 10.0, 1.0, 1.0,
    ]));
    Lqr::design(
        &CART_POLE,
        0.0,
        up,
        Vector2::zeros(),
        Vector1::zeros(),
        &q,
        &DMatrix::identity(1, 1),
    )
    .unwrap()
}

// The linearization about upright, in closed form: with φ = θ − π small,
// (mc + mp) ẍ − mp l θ̈ = f and l θ̈ = ẍ + g φ, so mc ẍ = f + mp g φ and
// l θ̈ = (f + (mc + mp) g φ)/mc. The Riccati solution of the design has a
// small residual and a stable closed loop.
#[test]
fn upright_design_is_stable_and_checked() {
    let lqr = design();
    let care = lqr.care();
    println!(
        "K = {}, residual {:e}, closed-loop eigenvalues {:?}",
        lqr.gain(),
        care.residual,
        care.closed_loop_eigenvalues
    );
    assert!(care.residual < 1e-12);
    assert!(care.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
    let ss = lagrangian::runtime::linearize::linearize(
        &CART_POLE,
        0.0,
        &Vector2::new(0.0, std::f64::consts::PI),
        &Vector2::zeros(),
        &Vector1::zeros(),
    )
    .unwrap();
    let s = CART_POLE;
    let expect = [
        ((3, 1), s.g * (s.mc + s.mp) / (s.mc * s.l)),
        ((2, 1), s.mp * s.g / s.mc),
    ];
    for ((i, j), value) in expect {
        assert!(
            (ss.a[(i, j)] - value).abs() < 1e-12,
            "A[{i},{j}] = {}",
            ss.a[(i, j)]
        );
    }
    assert!((ss.b[(2, 0)] - 1.0 / s.mc).abs() < 1e-12);
    assert!((ss.b[(3, 0)] - 1.0 / (s.mc * s.l)).abs() < 1e-12);
}

// From θ = π − 0.3 at rest: the pole comes back upright and the cart back to
// x = 0; by t = 25 s both are within 1e-6 (the slowest closed-loop poles,
// −0.79 ± 0.49i, leave e^(−0.79·25) ≈ 3e-9 of the start; at 15 s x was still
// 2.6e-5), and the pole never leans past the start.
#[test]
fn cart_pole_is_balanced_upright_from_a_tilt() {
    let lqr = design();
    let pi = std::f64::consts::PI;
    let (samples, stats) = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 25.0)
        .output_dt(0.01)
        .build()
        .unwrap()
        .solve_collect(
            &CART_POLE,
            &lqr,
            Vector2::new(0.0, pi - 0.3),
            SVector::zeros(),
        )
        .unwrap();
    let end = samples.last().unwrap();
    let lean = samples
        .iter()
        .map(|s| (s.q[1] - pi).abs())
        .fold(0.0, f64::max);
    let travel = samples.iter().map(|s| s.q[0].abs()).fold(0.0, f64::max);
    println!(
        "at 25 s: x = {:e}, θ − π = {:e}, ẋ = {:e}, θ̇ = {:e}; max lean {lean}, max |x| {travel}; {stats:?}",
        end.q[0],
        end.q[1] - pi,
        end.v[0],
        end.v[1]
    );
    assert!(end.q[0].abs() < 1e-6 && (end.q[1] - pi).abs() < 1e-6);
    assert!(end.v.amax() < 1e-6);
    assert!(lean <= 0.3 + 1e-12, "leaned {lean}");
}
