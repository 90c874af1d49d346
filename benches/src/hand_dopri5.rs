//! The hand-written baseline of issue 13's speed goals: a minimal DOPRI5
//! loop over `[f64; 6]` with a hand-written closed-form right-hand side of
//! the brick-rod (its arrow-shaped M solved in closed form, the equations of
//! `brick-rod.md`), what a user who writes the integrator and the model by
//! hand would have. `benches/integrator.rs`, the `instructions` binary and
//! the `sweep_speed` binary all run this one.
//!
//! The loop integrates phase by phase (constant thrust within a phase), so
//! it lands on every switch time as the runtime does.

use lagrangian::nalgebra::{Matrix3, Vector2, Vector3};
use lagrangian::runtime::input::{BangCoastBang, Input};
use lagrangian::runtime::{MassMatrixError, System};
use lagrangian_models::brick_rod::{BrickRodParams, HandWritten};

/// The constants of the hand-written right-hand side, computed once.
#[derive(Clone, Copy, Debug)]
pub struct Rod {
    /// l mr / 2: the coupling M[0][j].
    h: f64,
    /// mb + 2 mr.
    total: f64,
    /// 1/J, J = mr (4 l² + 3 r²)/12.
    inv_j: f64,
    /// l / 2.
    half_l: f64,
    /// mr g.
    weight: f64,
}

impl Rod {
    /// The constants of the parameters `p`.
    pub fn new(p: &BrickRodParams) -> Self {
        Rod {
            h: 0.5 * p.l * p.mr,
            total: p.mb + 2.0 * p.mr,
            inv_j: 12.0 / (p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r)),
            half_l: 0.5 * p.l,
            weight: p.mr * p.g,
        }
    }

    /// y' for y = (x, θ1, θ2, ẋ, θ̇1, θ̇2), f1 = f2 = u. M is arrow-shaped:
    /// θ̈_j = (f_j − b_j ẍ)/J from rows 1, 2, and row 0 gives
    /// ẍ = (f_0 − Σ b_j f_j/J) / (mb + 2 mr − Σ b_j²/J), b_j = (l mr/2) cos θ_j.
    #[inline]
    pub fn rhs(&self, u: f64, y: &[f64; 6]) -> [f64; 6] {
        let (s1, c1) = y[1].sin_cos();
        let (s2, c2) = y[2].sin_cos();
        let (b1, b2) = (self.h * c1, self.h * c2);
        let f0 = self.h * (s1 * y[4] * y[4] + s2 * y[5] * y[5]) + u * (c1 + c2);
        let f1 = self.half_l * (u - self.weight * s1);
        let f2 = self.half_l * (u - self.weight * s2);
        let xdd = (f0 - (b1 * f1 + b2 * f2) * self.inv_j)
            / (self.total - (b1 * b1 + b2 * b2) * self.inv_j);
        [
            y[3],
            y[4],
            y[5],
            xdd,
            (f1 - b1 * xdd) * self.inv_j,
            (f2 - b2 * xdd) * self.inv_j,
        ]
    }
}

/// The hand-written closed form of [`Rod::rhs`] as a [`System`] for the
/// runtime's integrators: q̈ and Q from two thrusts in
/// `accelerations_and_forces` (what the integrators call), everything else
/// from [`HandWritten`]. The runtime on this system against the hand loop
/// on [`Rod::rhs`] is the cost of the runtime alone (its stepper, checks
/// and the work W); the runtime on it against the runtime on the generated
/// `BrickRods` is the cost of the generated right-hand side in the loop.
#[derive(Clone, Copy, Debug)]
pub struct ClosedFormRod {
    rod: Rod,
    hand: HandWritten,
}

impl ClosedFormRod {
    /// The closed form of the parameters `p`.
    pub fn new(p: &BrickRodParams) -> Self {
        ClosedFormRod {
            rod: Rod::new(p),
            hand: HandWritten(*p),
        }
    }
}

impl System<3, 2> for ClosedFormRod {
    const COORDINATES: [&'static str; 3] = <HandWritten as System<3, 2>>::COORDINATES;
    const INPUTS: [&'static str; 2] = <HandWritten as System<3, 2>>::INPUTS;

    fn mass_matrix(&self, t: f64, q: &Vector3<f64>) -> Matrix3<f64> {
        self.hand.mass_matrix(t, q)
    }

    fn forcing(
        &self,
        t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        self.hand.forcing(t, q, v, u)
    }

    fn kinetic_energy(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        self.hand.kinetic_energy(t, q, v)
    }

    fn potential_energy(&self, t: f64, q: &Vector3<f64>) -> f64 {
        self.hand.potential_energy(t, q)
    }

    fn generalized_forces(
        &self,
        t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        self.hand.generalized_forces(t, q, v, u)
    }

    fn momenta(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        self.hand.momenta(t, q, v)
    }

    /// [`Rod::rhs`] with the two thrusts, and Q = (u₁ cos θ₁ + u₂ cos θ₂,
    /// u₁ l/2, u₂ l/2); no checks (a non-finite q̈ is the integrator's to
    /// find).
    #[inline]
    fn accelerations_and_forces(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Result<(Vector3<f64>, Vector3<f64>), MassMatrixError> {
        let r = &self.rod;
        let (s1, c1) = q[1].sin_cos();
        let (s2, c2) = q[2].sin_cos();
        let (b1, b2) = (r.h * c1, r.h * c2);
        let thrust = u[0] * c1 + u[1] * c2;
        let f0 = r.h * (s1 * v[1] * v[1] + s2 * v[2] * v[2]) + thrust;
        let f1 = r.half_l * (u[0] - r.weight * s1);
        let f2 = r.half_l * (u[1] - r.weight * s2);
        let xdd = (f0 - (b1 * f1 + b2 * f2) * r.inv_j) / (r.total - (b1 * b1 + b2 * b2) * r.inv_j);
        Ok((
            Vector3::new(xdd, (f1 - b1 * xdd) * r.inv_j, (f2 - b2 * xdd) * r.inv_j),
            Vector3::new(thrust, r.half_l * u[0], r.half_l * u[1]),
        ))
    }
}

/// y + h Σ a_i k_i.
#[inline]
fn comb<const K: usize>(y: &[f64; 6], h: f64, a: [f64; K], k: [&[f64; 6]; K]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let mut s = 0.0;
        for j in 0..K {
            s += a[j] * k[j][i];
        }
        y[i] + h * s
    })
}

/// Relative tolerance of the runs.
pub const RTOL: f64 = 1e-10;
/// Absolute tolerance of the runs.
pub const ATOL: f64 = 1e-12;

/// An accepted step, for dense output: start time, step, start state, the
/// seven stages and the end state.
pub struct StepData<'a> {
    /// Start time.
    pub t: f64,
    /// Step size.
    pub h: f64,
    /// State at `t`.
    pub y: &'a [f64; 6],
    /// k₁ … k₇.
    pub k: [&'a [f64; 6]; 7],
    /// State at `t + h`.
    pub y_new: &'a [f64; 6],
}

impl StepData<'_> {
    /// The order-4 dense output at `t` in the step (`dopri5.f`'s `CONTD5`).
    pub fn interpolate(&self, t: f64) -> [f64; 6] {
        const D1: f64 = -12715105075.0 / 11282082432.0;
        const D3: f64 = 87487479700.0 / 32700410799.0;
        const D4: f64 = -10690763975.0 / 1880347072.0;
        const D5: f64 = 701980252875.0 / 199316789632.0;
        const D6: f64 = -1453857185.0 / 822651844.0;
        const D7: f64 = 69997945.0 / 29380423.0;
        let theta = (t - self.t) / self.h;
        let theta1 = 1.0 - theta;
        let k = &self.k;
        std::array::from_fn(|i| {
            let ydiff = self.y_new[i] - self.y[i];
            let bspl = self.h * k[0][i] - ydiff;
            let r4 = ydiff - self.h * k[6][i] - bspl;
            let r5 = self.h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
            self.y[i] + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)))
        })
    }
}

/// A minimal DOPRI5 after Hairer's `dopri5.f`: Dormand–Prince 5(4) tableau
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2), RMS error
/// norm, PI step control (β = 0.04, safety 0.9, ratio in [0.2, 10]), FSAL
/// within a phase, the last step stretched onto the phase end. Returns the
/// state at `t1` and the step proposal; counts evaluations in `n`; hands
/// each accepted step to `on_step`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn dopri5_phase(
    rod: &Rod,
    u: f64,
    t0: f64,
    t1: f64,
    mut y: [f64; 6],
    mut h: f64,
    n: &mut u64,
    mut on_step: impl FnMut(&StepData<'_>),
) -> ([f64; 6], f64) {
    const A2: [f64; 1] = [1.0 / 5.0];
    const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
    const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
    const A5: [f64; 4] = [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ];
    const A6: [f64; 5] = [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ];
    const A7: [f64; 6] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ];
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    const BETA: f64 = 0.04;
    const EXPO1: f64 = 0.2 - BETA * 0.75;
    // Autonomous within a phase (constant u), so the nodes c_i are not needed.
    let mut t = t0;
    let mut k1 = rod.rhs(u, &y);
    *n += 1;
    let mut err_old: f64 = 1e-4;
    let mut rejected = false;
    while t < t1 {
        let lands = t + 1.01 * h >= t1;
        let t_new = if lands { t1 } else { t + h };
        let hs = t_new - t;
        let k2 = rod.rhs(u, &comb(&y, hs, A2, [&k1]));
        let k3 = rod.rhs(u, &comb(&y, hs, A3, [&k1, &k2]));
        let k4 = rod.rhs(u, &comb(&y, hs, A4, [&k1, &k2, &k3]));
        let k5 = rod.rhs(u, &comb(&y, hs, A5, [&k1, &k2, &k3, &k4]));
        let k6 = rod.rhs(u, &comb(&y, hs, A6, [&k1, &k2, &k3, &k4, &k5]));
        let y_new = comb(&y, hs, A7, [&k1, &k2, &k3, &k4, &k5, &k6]);
        let k7 = rod.rhs(u, &y_new);
        *n += 6;
        let mut sum = 0.0;
        for i in 0..6 {
            let e = hs
                * (E[0] * k1[i]
                    + E[2] * k3[i]
                    + E[3] * k4[i]
                    + E[4] * k5[i]
                    + E[5] * k6[i]
                    + E[6] * k7[i]);
            let sc = ATOL + RTOL * y[i].abs().max(y_new[i].abs());
            sum += (e / sc) * (e / sc);
        }
        let err = (sum / 6.0).sqrt();
        let fac11 = err.powf(EXPO1);
        if err <= 1.0 {
            let fac = (fac11 / err_old.powf(BETA) / 0.9).clamp(0.1, 5.0);
            let mut h_new = hs / fac;
            err_old = err.max(1e-4);
            if rejected {
                h_new = h_new.min(hs);
            }
            if lands && hs < h && h_new >= hs {
                h_new = h_new.max(h);
            }
            on_step(&StepData {
                t,
                h: hs,
                y: &y,
                k: [&k1, &k2, &k3, &k4, &k5, &k6, &k7],
                y_new: &y_new,
            });
            rejected = false;
            t = t_new;
            y = y_new;
            k1 = k7;
            h = h_new;
        } else {
            h = hs / 5f64.min(fac11 / 0.9);
            rejected = true;
        }
    }
    (y, h)
}

/// The phases [t_a, t_b) of `profile` with their constant thrust, up to
/// `t_end`.
pub fn phases(profile: &BangCoastBang<2>, t_end: f64) -> Vec<(f64, f64, f64)> {
    let mut stops: Vec<f64> = Input::<3, 2>::switch_times(profile)
        .into_iter()
        .filter(|&s| s > 0.0 && s < t_end)
        .collect();
    stops.push(t_end);
    let mut t = 0.0;
    stops
        .into_iter()
        .map(|s| {
            let phase = (t, s, profile.level(t));
            t = s;
            phase
        })
        .collect()
}

/// The hand-written loop over the phases from rest: final state and
/// evaluations.
pub fn hand_loop(rod: &Rod, phases: &[(f64, f64, f64)]) -> ([f64; 6], u64) {
    let mut y = [0.0; 6];
    let mut n = 0;
    // `dopri5.f`'s HINIT gives 1e-6 s for a start at rest (y = 0, y' = 0),
    // as the runtime's does.
    let mut h = 1e-6;
    for &(t0, t1, u) in phases {
        (y, h) = dopri5_phase(rod, u, t0, t1, y, h, &mut n, |_| {});
    }
    (y, n)
}

/// The hand-written loop over the phases from rest with output every `dt`
/// from 0 (the last at `t_end`, the end of the last phase) from the dense
/// output: `sample(t, y)` at each; returns the evaluations.
pub fn hand_loop_sampled(
    rod: &Rod,
    phases: &[(f64, f64, f64)],
    dt: f64,
    mut sample: impl FnMut(f64, &[f64; 6]),
) -> u64 {
    let t_end = phases.last().map_or(0.0, |p| p.1);
    // As the runtime's `Output::Every`: a last interval shorter than dt by
    // a sliver is merged into t_end.
    let ratio = t_end / dt;
    let intervals = (ratio - (1e-9 + 64.0 * f64::EPSILON * ratio))
        .ceil()
        .max(1.0) as u64;
    let at = |k: u64| {
        if k < intervals { k as f64 * dt } else { t_end }
    };
    let mut y = [0.0; 6];
    let mut n = 0;
    let mut h = 1e-6;
    let mut next = 0u64;
    sample(0.0, &y);
    next += 1;
    for &(t0, t1, u) in phases {
        (y, h) = dopri5_phase(rod, u, t0, t1, y, h, &mut n, |s| {
            let end = s.t + s.h;
            while next <= intervals && at(next) <= end {
                let tk = at(next);
                let yk = if tk == end {
                    *s.y_new
                } else {
                    s.interpolate(tk)
                };
                sample(tk, &yk);
                next += 1;
            }
        });
    }
    n
}
