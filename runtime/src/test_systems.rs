//! Shared test problems with known answers, for tests, benches and examples.
//!
//! The systems have one coordinate and one input (a force or a torque), so a
//! test can drive them with [`ZeroInput`], [`PiecewiseConstant`] or a closure.

use nalgebra::{SMatrix, SVector};

use crate::{System, input::Input};

/// A one-coordinate system given by functions of (t, q): mass m(t, q) and
/// force F(t, q), with m q̈ = F + u and T = ½ m q̇², V = 0. For failure cases:
/// a mass that turns singular, a force that blows up.
#[derive(Debug, Clone, Copy)]
pub struct FnSystem {
    /// m(t, q).
    pub mass: fn(f64, f64) -> f64,
    /// F(t, q).
    pub force: fn(f64, f64) -> f64,
}

impl System<1, 1> for FnSystem {
    const COORDINATES: [&'static str; 1] = ["x"];
    const INPUTS: [&'static str; 1] = ["u"];
    fn mass_matrix(&self, t: f64, q: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new((self.mass)(t, q[0]))
    }
    fn forcing(
        &self,
        t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        SVector::<f64, 1>::new((self.force)(t, q[0]) + u[0])
    }
    fn kinetic_energy(&self, t: f64, q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 {
        0.5 * (self.mass)(t, q[0]) * v[0] * v[0]
    }
    fn potential_energy(&self, _t: f64, _q: &SVector<f64, 1>) -> f64 {
        0.0
    }
    fn generalized_forces(
        &self,
        _t: f64,
        _q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        *u
    }
    fn momenta(&self, t: f64, q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
        v * (self.mass)(t, q[0])
    }
}

/// Mass on a spring, m q̈ + k q = F, with F the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicOscillator {
    /// Mass m, kg.
    pub mass: f64,
    /// Spring stiffness k, N/m.
    pub stiffness: f64,
}

impl HarmonicOscillator {
    /// Angular frequency ω = √(k/m).
    pub fn omega(&self) -> f64 {
        (self.stiffness / self.mass).sqrt()
    }

    /// The exact (q, q̇) at time `t` after starting from (q0, v0) at time 0
    /// under a constant force `force`.
    pub fn exact(&self, t: f64, q0: f64, v0: f64, force: f64) -> (f64, f64) {
        let w = self.omega();
        let q_eq = force / self.stiffness;
        let (s, c) = (w * t).sin_cos();
        (
            q_eq + (q0 - q_eq) * c + v0 / w * s,
            -(q0 - q_eq) * w * s + v0 * c,
        )
    }

    /// Total energy T + V.
    pub fn energy(&self, q: f64, v: f64) -> f64 {
        0.5 * self.mass * v * v + 0.5 * self.stiffness * q * q
    }
}

impl System<1, 1> for HarmonicOscillator {
    const COORDINATES: [&'static str; 1] = ["x"];
    const INPUTS: [&'static str; 1] = ["force"];

    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.mass)
    }

    fn forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(-self.stiffness * q[0] + u[0])
    }

    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 {
        0.5 * self.mass * v[0] * v[0]
    }

    fn potential_energy(&self, _t: f64, q: &SVector<f64, 1>) -> f64 {
        0.5 * self.stiffness * q[0] * q[0]
    }

    fn generalized_forces(
        &self,
        _t: f64,
        _q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        *u
    }

    fn momenta(&self, _t: f64, _q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
        v * self.mass
    }
}

/// Rounds of the arithmetic-geometric mean in [`Pendulum::period`].
const AGM_ROUNDS: usize = 8;

/// Simple pendulum, m l² θ̈ + m g l sin θ = τ, with τ the input torque and θ
/// measured from the downward vertical.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pendulum {
    /// Bob mass m, kg.
    pub mass: f64,
    /// Length l, m.
    pub length: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
}

impl Pendulum {
    /// Small-amplitude angular frequency √(g/l).
    pub fn omega(&self) -> f64 {
        (self.gravity / self.length).sqrt()
    }

    /// Exact period of a swing of the given amplitude (rad, < π):
    /// T = 2π/ω / AGM(1, cos(amplitude/2)) (the complete elliptic integral
    /// by the arithmetic-geometric mean).
    pub fn period(&self, amplitude: f64) -> f64 {
        let (mut a, mut b) = (1.0f64, (0.5 * amplitude).cos());
        // Converges quadratically; 8 rounds reach round-off for any
        // amplitude below π − 1e-6, and a fixed count cannot loop forever.
        for _ in 0..AGM_ROUNDS {
            (a, b) = (0.5 * (a + b), (a * b).sqrt());
        }
        2.0 * std::f64::consts::PI / self.omega() / a
    }

    /// Total energy T + V.
    pub fn energy(&self, q: f64, v: f64) -> f64 {
        let ml = self.mass * self.length;
        0.5 * ml * self.length * v * v - ml * self.gravity * q.cos()
    }
}

impl System<1, 1> for Pendulum {
    const COORDINATES: [&'static str; 1] = ["theta"];
    const INPUTS: [&'static str; 1] = ["torque"];

    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.mass * self.length * self.length)
    }

    fn forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(-self.mass * self.gravity * self.length * q[0].sin() + u[0])
    }

    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 {
        0.5 * self.mass * self.length * self.length * v[0] * v[0]
    }

    fn potential_energy(&self, _t: f64, q: &SVector<f64, 1>) -> f64 {
        -self.mass * self.gravity * self.length * q[0].cos()
    }

    fn generalized_forces(
        &self,
        _t: f64,
        _q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        *u
    }

    fn momenta(&self, _t: f64, _q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
        v * (self.mass * self.length * self.length)
    }
}

/// The input u = 0, for any number of coordinates and inputs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ZeroInput;

impl<const N: usize, const M: usize> Input<N, M> for ZeroInput {
    fn input(&self, _t: f64, _q: &SVector<f64, N>, _v: &SVector<f64, N>) -> SVector<f64, M> {
        SVector::zeros()
    }

    fn constant_between_switches(&self) -> bool {
        true
    }
}

/// A piecewise-constant input: `values[0]` before `times[0]`, `values[i]` on
/// `[times[i-1], times[i])` (right-continuous), the last value after the last
/// time. `values.len()` must be `times.len() + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseConstant<const M: usize> {
    /// Switch times, ascending.
    pub times: Vec<f64>,
    /// Values, one more than times.
    pub values: Vec<SVector<f64, M>>,
}

impl<const M: usize> PiecewiseConstant<M> {
    /// The value at time `t`.
    pub fn at(&self, t: f64) -> SVector<f64, M> {
        let i = self.times.partition_point(|&s| s <= t);
        self.values
            .get(i)
            .or(self.values.last())
            .copied()
            .unwrap_or_else(SVector::zeros)
    }
}

impl<const N: usize, const M: usize> Input<N, M> for PiecewiseConstant<M> {
    fn input(&self, t: f64, _q: &SVector<f64, N>, _v: &SVector<f64, N>) -> SVector<f64, M> {
        self.at(t)
    }

    fn switch_times(&self) -> Vec<f64> {
        self.times.clone()
    }

    /// `true`: with `times` ascending, one value on each [tᵢ₋₁, tᵢ).
    fn constant_between_switches(&self) -> bool {
        true
    }
}
