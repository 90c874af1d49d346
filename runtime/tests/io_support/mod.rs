//! Hand-written reference systems for the input, modal, trajectory and plot
//! tests (equations from shared/brick-rod.md), independent of the project's
//! generated models.
#![allow(dead_code)]

use lagrangian_runtime::{System, input::Input};
use nalgebra::{SMatrix, SVector};

/// The brick on a rail with two hanging rods and rod-mounted thrusters.
#[derive(Debug, Clone, Copy)]
pub struct BrickRod {
    /// Brick mass, kg.
    pub mb: f64,
    /// Rod length, m.
    pub l: f64,
    /// Rod radius, m.
    pub r: f64,
    /// Mass of one rod, kg.
    pub mr: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl Default for BrickRod {
    fn default() -> Self {
        Self {
            mb: 2.0,
            l: 1.0,
            r: 0.025,
            mr: 0.5,
            g: 9.81,
        }
    }
}

impl BrickRod {
    /// Moment of inertia of a rod about its pivot, J = mr (4 l² + 3 r²) / 12.
    pub fn j(&self) -> f64 {
        self.mr * (4.0 * self.l * self.l + 3.0 * self.r * self.r) / 12.0
    }

    /// Antisymmetric mode, ω_a² = (mr g l/2) / J.
    pub fn omega_antisymmetric(&self) -> f64 {
        (self.mr * self.g * self.l / 2.0 / self.j()).sqrt()
    }

    /// Symmetric mode, ω_s² = (mr g l/2) / (J − (l mr)² / (2 (mb + 2 mr))).
    pub fn omega_symmetric(&self) -> f64 {
        let lm = self.l * self.mr;
        let reduced = self.j() - lm * lm / (2.0 * (self.mb + 2.0 * self.mr));
        (self.mr * self.g * self.l / 2.0 / reduced).sqrt()
    }
}

impl System<3, 2> for BrickRod {
    const COORDINATES: [&'static str; 3] = ["x", "theta1", "theta2"];
    const INPUTS: [&'static str; 2] = ["f1", "f2"];

    fn mass_matrix(&self, _t: f64, q: &SVector<f64, 3>) -> SMatrix<f64, 3, 3> {
        let c = self.l * self.mr / 2.0;
        let (c1, c2) = (c * q[1].cos(), c * q[2].cos());
        let j = self.j();
        SMatrix::<f64, 3, 3>::new(self.mb + 2.0 * self.mr, c1, c2, c1, j, 0.0, c2, 0.0, j)
    }

    fn forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 3>,
        v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> SVector<f64, 3> {
        let (s1, s2) = (q[1].sin(), q[2].sin());
        SVector::<f64, 3>::new(
            self.l * self.mr / 2.0 * (s1 * v[1] * v[1] + s2 * v[2] * v[2])
                + u[0] * q[1].cos()
                + u[1] * q[2].cos(),
            self.l / 2.0 * (u[0] - self.mr * self.g * s1),
            self.l / 2.0 * (u[1] - self.mr * self.g * s2),
        )
    }

    fn kinetic_energy(&self, t: f64, q: &SVector<f64, 3>, v: &SVector<f64, 3>) -> f64 {
        0.5 * v.dot(&(self.mass_matrix(t, q) * v))
    }

    fn potential_energy(&self, _t: f64, q: &SVector<f64, 3>) -> f64 {
        -self.mr * self.g * self.l / 2.0 * (q[1].cos() + q[2].cos())
    }

    fn generalized_forces(
        &self,
        _t: f64,
        q: &SVector<f64, 3>,
        _v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> SVector<f64, 3> {
        SVector::<f64, 3>::new(
            u[0] * q[1].cos() + u[1] * q[2].cos(),
            u[0] * self.l / 2.0,
            u[1] * self.l / 2.0,
        )
    }

    fn momenta(&self, t: f64, q: &SVector<f64, 3>, v: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.mass_matrix(t, q) * v
    }
}

/// A state together with the work done so far: y = (q, q̇, W).
type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>, f64);

fn derivative<S, I, const N: usize, const M: usize>(
    system: &S,
    input: &I,
    t: f64,
    y: &State<N>,
) -> State<N>
where
    S: System<N, M>,
    I: Input<N, M>,
{
    let u = input.input(t, &y.0, &y.1);
    let a = system
        .accelerations(t, &y.0, &y.1, &u)
        .expect("regular mass matrix");
    let power = system.generalized_forces(t, &y.0, &y.1, &u).dot(&y.1);
    (y.1, a, power)
}

/// Classical RK4 with about `dt` steps, landing exactly on the input's switch
/// times and on `t_end`; calls `sink` at every step. A test helper only (the
/// project's integrators live elsewhere): the input must be constant between
/// switch times and is sampled at the step's start, so each stage sees the
/// value of the current interval.
pub fn rk4<S, I, const N: usize, const M: usize>(
    system: &S,
    input: &I,
    q0: SVector<f64, N>,
    t_end: f64,
    dt: f64,
    mut sink: impl FnMut(&lagrangian_runtime::Sample<N>),
) -> lagrangian_runtime::Sample<N>
where
    S: System<N, M>,
    I: Input<N, M>,
{
    let mut stops: Vec<f64> = input
        .switch_times()
        .into_iter()
        .filter(|&s| s > 0.0 && s < t_end)
        .collect();
    stops.push(t_end);
    let mut t = 0.0;
    let mut y: State<N> = (q0, SVector::zeros(), 0.0);
    let emit = |t: f64, y: &State<N>| lagrangian_runtime::Sample {
        t,
        q: y.0,
        v: y.1,
        work: y.2,
    };
    sink(&emit(t, &y));
    for stop in stops {
        let steps = ((stop - t) / dt).ceil().max(1.0) as usize;
        let h = (stop - t) / steps as f64;
        let t_begin = t;
        for i in 0..steps {
            let t0 = t_begin + i as f64 * h;
            // Piecewise-constant input and a time-independent system: every
            // stage is evaluated at t0, so the last stage of an interval does not
            // see the next interval's input.
            let add =
                |y: &State<N>, k: &State<N>, s: f64| (y.0 + k.0 * s, y.1 + k.1 * s, y.2 + k.2 * s);
            let k1 = derivative(system, input, t0, &y);
            let k2 = derivative(system, input, t0, &add(&y, &k1, h / 2.0));
            let k3 = derivative(system, input, t0, &add(&y, &k2, h / 2.0));
            let k4 = derivative(system, input, t0, &add(&y, &k3, h));
            y = (
                y.0 + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0),
                y.1 + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0),
                y.2 + (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2) * (h / 6.0),
            );
            t = if i + 1 == steps {
                stop
            } else {
                t_begin + (i + 1) as f64 * h
            };
            sink(&emit(t, &y));
        }
    }
    emit(t, &y)
}
