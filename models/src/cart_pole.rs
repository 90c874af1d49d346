//! A cart-pole (a point mass on a massless pole, hinged on a cart on a
//! frictionless rail) given an open-loop push: `PUSH` N on the cart for
//! `PUSH_TIME` s from rest with the pole hanging, then free motion. Prints the
//! trajectory summary: peak pole angle, cart travel, the horizontal momentum
//! (which must equal the impulse once the push ends, x being cyclic) and the
//! energy balance E − E0 − ∫ Q·q̇ dt.
//!
//! `examples/cart_pole.rs` prints it: `cargo run --release --example cart_pole`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector1, Vector2};
use lagrangian::runtime::{input::BangCoastBang, integrate::Solver};

/// Cart mass mc at x, pole of length l with a point mass mp at its tip,
/// angle θ from the downward vertical; the input pushes the cart.
#[lagrangian(
    coordinates(x, theta),
    inputs(force),
    let bob = [x + l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1],
    power = force * dt(x),
    // Symbolic Jacobians for the linearization about the hanging pole.
    jacobians,
)]
#[derive(Debug, Clone, Copy)]
pub struct CartPole {
    /// Cart mass (kg).
    pub mc: f64,
    /// Tip mass (kg).
    pub mp: f64,
    /// Pole length (m).
    pub l: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for CartPole {
    fn default() -> Self {
        Self {
            mc: 1.0,
            mp: 0.3,
            l: 0.8,
            g: 9.81,
        }
    }
}

/// Force on the cart during the push (N).
pub const PUSH: f64 = 20.0;
/// Duration of the push (s).
pub const PUSH_TIME: f64 = 0.3;
/// End of the run (s).
pub const T_END: f64 = 10.0;

/// The push as a profile: +PUSH for PUSH_TIME, no coast, no braking burn.
pub fn push() -> impl lagrangian::runtime::input::Input<2, 1> {
    let profile = BangCoastBang::<1>::new(PUSH, PUSH_TIME, 0.0).expect("valid push");
    let end = profile.phase_times()[1];
    PushOnly { profile, end }
}

/// The first burn of a bang-coast-bang only.
struct PushOnly {
    profile: BangCoastBang<1>,
    end: f64,
}

impl lagrangian::runtime::input::Input<2, 1> for PushOnly {
    fn input(&self, t: f64, _: &Vector2<f64>, _: &Vector2<f64>) -> Vector1<f64> {
        if t < self.end {
            self.profile.value(t)
        } else {
            Vector1::zeros()
        }
    }
    fn switch_times(&self) -> Vec<f64> {
        vec![0.0, self.end]
    }
}

/// The summary of a push.
#[derive(Debug, Clone, Copy)]
pub struct Summary {
    /// Largest |θ| (rad) and its time (s).
    pub peak_angle: (f64, f64),
    /// Cart position at T_END (m).
    pub final_x: f64,
    /// Horizontal momentum ∂L/∂ẋ after the push: largest |p_x − impulse| (N s).
    pub momentum_error: f64,
    /// Largest |E − E0 − W| (J).
    pub energy_balance: f64,
    /// Largest |E − E0| (J), the scale of the balance.
    pub energy_change: f64,
}

/// Runs the push with DOPRI5 (rtol 1e-11) and summarizes it.
pub fn run(s: &CartPole) -> Result<Summary, lagrangian::runtime::integrate::SimError> {
    let input = push();
    let solver = Solver::builder()
        .dopri5(1e-11, 1e-13)
        .t_span(0.0, T_END)
        .output_dt(0.01)
        .build()?;
    let energy = |q: &Vector2<f64>, v: &Vector2<f64>| {
        s.kinetic_energy(0.0, q, v) + s.potential_energy(0.0, q)
    };
    let e0 = energy(&Vector2::zeros(), &Vector2::zeros());
    let impulse = PUSH * PUSH_TIME;
    let mut out = Summary {
        peak_angle: (0.0, 0.0),
        final_x: 0.0,
        momentum_error: 0.0,
        energy_balance: 0.0,
        energy_change: 0.0,
    };
    solver.solve(
        s,
        &input,
        Vector2::zeros(),
        Vector2::zeros(),
        |x: &lagrangian::runtime::Sample<2>| {
            if x.q[1].abs() > out.peak_angle.0 {
                out.peak_angle = (x.q[1].abs(), x.t);
            }
            if x.t >= PUSH_TIME {
                let p: SVector<f64, 2> = s.momenta(x.t, &x.q, &x.v);
                out.momentum_error = out.momentum_error.max((p[0] - impulse).abs());
            }
            let de = energy(&x.q, &x.v) - e0;
            out.energy_change = out.energy_change.max(de.abs());
            out.energy_balance = out.energy_balance.max((de - x.work).abs());
            out.final_x = x.q[0];
            Ok::<(), std::convert::Infallible>(())
        },
    )?;
    Ok(out)
}
