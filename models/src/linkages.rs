//! Closed chains and rolling contacts, declared with `constraints = [...]`
//! and `velocity_constraints = [...]`, each beside an independent model it
//! is checked against (`tests/constraints.rs`):
//!
//! - [`CartesianPendulum`] (x, y with x² + y² = l²) against
//!   [`AnglePendulum`];
//! - [`SliderCrank`] (crank, rod and slider, three coordinates, two loop
//!   constraints) driven by a piston force, against [`ReducedSliderCrank`],
//!   the one-coordinate model written out by hand;
//! - [`FourBar`] (crank-rocker, Grashof) driven by a crank torque, against
//!   [`four_bar_newton_euler`], the pin forces solved body by body;
//! - [`RollingDisk`], a coin rolling on a plane (two nonholonomic velocity
//!   constraints), against the steady turn worked out by hand
//!   ([`RollingDisk::steady_turn`]);
//! - [`ParallelBrickRods`], the brick-rod with its rods' lower ends joined
//!   by a bar, against the rigid-body period of its one surviving mode.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SMatrix, SVector, Vector1, Vector3};
use lagrangian::runtime::System;

/// A point mass on a massless rod of length `l`, in Cartesian coordinates
/// (x, y), y up, with the rod as the constraint x² + y² − l² = 0.
#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    potential = m * g * y,
    constraints = [x * x + y * y - l * l],
)]
#[derive(Debug, Clone, Copy)]
pub struct CartesianPendulum {
    /// Mass (kg).
    pub m: f64,
    /// Rod length (m).
    pub l: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

/// The same pendulum in its angle θ from the downward vertical:
/// x = l sin θ, y = −l cos θ.
#[lagrangian(
    coordinates(theta),
    let p = [l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * m * dt(p).norm_squared(),
    potential = m * g * p[1],
)]
#[derive(Debug, Clone, Copy)]
pub struct AnglePendulum {
    /// Mass (kg).
    pub m: f64,
    /// Rod length (m).
    pub l: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

/// A slider-crank: a crank (angle `th`, length `r`, mass `m1` as a uniform
/// bar about the ground pivot at the origin), a connecting rod (angle
/// `phi`, length `l`, uniform, mass `m2`) from the crank pin to the
/// slider, and the slider (position `s` on the x axis, mass `m3`) pushed
/// by the piston force `force`; gravity along −y. The rod's far end is the
/// slider: two constraints.
#[lagrangian(
    coordinates(th, phi, s),
    inputs(force),
    let pin = [r * th.cos(), r * th.sin()],
    let g1 = 0.5 * pin,
    let g2 = pin + 0.5 * l * [phi.cos(), phi.sin()],
    kinetic = 0.5 * m1 * dt(g1).norm_squared() + 0.5 * (m1 * r * r / 12.0) * dt(th).powi(2)
        + 0.5 * m2 * dt(g2).norm_squared() + 0.5 * (m2 * l * l / 12.0) * dt(phi).powi(2)
        + 0.5 * m3 * dt(s).powi(2),
    potential = g * (m1 * g1[1] + m2 * g2[1]),
    forces = [0.0, 0.0, force],
    constraints = [pin[0] + l * phi.cos() - s, pin[1] + l * phi.sin()],
)]
#[derive(Debug, Clone, Copy)]
pub struct SliderCrank {
    /// Crank length (m).
    pub r: f64,
    /// Rod length (m), > r.
    pub l: f64,
    /// Crank mass (kg).
    pub m1: f64,
    /// Rod mass (kg).
    pub m2: f64,
    /// Slider mass (kg).
    pub m3: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for SliderCrank {
    fn default() -> Self {
        SliderCrank {
            r: 0.1,
            l: 0.35,
            m1: 0.5,
            m2: 0.8,
            m3: 1.2,
            g: 9.81,
        }
    }
}

impl SliderCrank {
    /// The rod angle and slider position the loop gives for crank angle θ
    /// (the branch with the slider at x > 0): sin φ = −(r/l) sin θ.
    pub fn closed(&self, th: f64) -> (f64, f64) {
        let phi = (-self.r / self.l * th.sin()).asin();
        (phi, self.r * th.cos() + self.l * phi.cos())
    }
}

/// The slider-crank reduced to its one degree of freedom, the crank angle
/// θ, written out by hand: every position x(θ) of the mechanism (the
/// crank's and rod's centres, the rod angle φ, the slider s) with its
/// first and second derivatives x′, x″ by θ, from sin φ = −(r/l) sin θ:
///
/// ```text
/// φ′ = −r cos θ / (l cos φ),   φ″ = (r sin θ + l sin φ φ′²) / (l cos φ)
/// ```
///
/// Then T = ½ m(θ) θ̇² with m(θ) = Σ mᵢ xᵢ′², and Lagrange's equation is
/// m(θ) θ̈ = Q − V′(θ) − (Σ mᵢ xᵢ′ xᵢ″) θ̇², with Q = F s′.
#[derive(Debug, Clone, Copy)]
pub struct ReducedSliderCrank(pub SliderCrank);

impl ReducedSliderCrank {
    /// For each inertia of the mechanism (the crank centre's x and y, the
    /// crank's rotation, the rod centre's x and y, the rod's rotation, the
    /// slider): (inertia, x′, x″); and V′(θ).
    fn terms(&self, th: f64) -> ([(f64, f64, f64); 7], f64) {
        let SliderCrank {
            r,
            l,
            m1,
            m2,
            m3,
            g,
        } = self.0;
        let (sn, cs) = th.sin_cos();
        let sphi = -r / l * sn;
        let cphi = (1.0 - sphi * sphi).sqrt();
        let p1 = -r * cs / (l * cphi);
        let p2 = (r * sn + l * sphi * p1 * p1) / (l * cphi);
        // Crank centre (r/2)(cos θ, sin θ).
        let (g1x1, g1x2) = (-0.5 * r * sn, -0.5 * r * cs);
        let (g1y1, g1y2) = (0.5 * r * cs, -0.5 * r * sn);
        // Rod centre: pin + (l/2)(cos φ, sin φ).
        let g2x1 = -r * sn - 0.5 * l * sphi * p1;
        let g2x2 = -r * cs - 0.5 * l * (cphi * p1 * p1 + sphi * p2);
        let g2y1 = r * cs + 0.5 * l * cphi * p1;
        let g2y2 = -r * sn + 0.5 * l * (-sphi * p1 * p1 + cphi * p2);
        // Slider: pin x + l cos φ.
        let s1 = -r * sn - l * sphi * p1;
        let s2 = -r * cs - l * (cphi * p1 * p1 + sphi * p2);
        let terms = [
            (m1, g1x1, g1x2),
            (m1, g1y1, g1y2),
            (m1 * r * r / 12.0, 1.0, 0.0),
            (m2, g2x1, g2x2),
            (m2, g2y1, g2y2),
            (m2 * l * l / 12.0, p1, p2),
            (m3, s1, s2),
        ];
        (terms, g * (m1 * g1y1 + m2 * g2y1))
    }

    /// m(θ), Σ mᵢ xᵢ′ xᵢ″, s′(θ) and V′(θ).
    fn inertia(&self, th: f64) -> (f64, f64, f64, f64) {
        let (terms, dv) = self.terms(th);
        let mass = terms.iter().map(|t| t.0 * t.1 * t.1).sum::<f64>();
        let coriolis = terms.iter().map(|t| t.0 * t.1 * t.2).sum::<f64>();
        (mass, coriolis, terms[6].1, dv)
    }
}

impl System<1, 1> for ReducedSliderCrank {
    const COORDINATES: [&'static str; 1] = ["th"];
    const INPUTS: [&'static str; 1] = ["force"];

    fn mass_matrix(&self, _t: f64, q: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.inertia(q[0]).0)
    }

    fn forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        let (_, coriolis, s1, dv) = self.inertia(q[0]);
        Vector1::new(u[0] * s1 - dv - coriolis * v[0] * v[0])
    }

    fn kinetic_energy(&self, _t: f64, q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 {
        0.5 * self.inertia(q[0]).0 * v[0] * v[0]
    }

    fn potential_energy(&self, _t: f64, q: &SVector<f64, 1>) -> f64 {
        let SliderCrank {
            r, l, m1, m2, g, ..
        } = self.0;
        let (phi, _) = self.0.closed(q[0]);
        g * (m1 * 0.5 * r * q[0].sin() + m2 * (r * q[0].sin() + 0.5 * l * phi.sin()))
    }

    fn generalized_forces(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, 1> {
        Vector1::new(u[0] * self.inertia(q[0]).2)
    }

    fn momenta(&self, _t: f64, q: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
        Vector1::new(self.inertia(q[0]).0 * v[0])
    }
}

/// A four-bar linkage: ground pivots O = (0, 0) and D = (d, 0); the crank
/// OA (length a, angle `th1`), the coupler AB (b, `th2`) and the rocker BD
/// (c, `th3`, the direction from B to D), each a uniform bar of its own
/// mass; a torque on the crank; gravity along −y. The chain is open at D,
/// closed by two constraints.
#[lagrangian(
    coordinates(th1, th2, th3),
    inputs(torque),
    let e1 = [th1.cos(), th1.sin()],
    let e2 = [th2.cos(), th2.sin()],
    let e3 = [th3.cos(), th3.sin()],
    let a_tip = a * e1,
    let b_tip = a_tip + b * e2,
    let g1 = 0.5 * a_tip,
    let g2 = a_tip + 0.5 * b * e2,
    let g3 = b_tip + 0.5 * c * e3,
    kinetic = 0.5 * m1 * dt(g1).norm_squared() + 0.5 * m2 * dt(g2).norm_squared()
        + 0.5 * m3 * dt(g3).norm_squared()
        + (m1 * a * a * dt(th1).powi(2) + m2 * b * b * dt(th2).powi(2)
            + m3 * c * c * dt(th3).powi(2)) / 24.0,
    potential = g * (m1 * g1[1] + m2 * g2[1] + m3 * g3[1]),
    forces = [torque, 0.0, 0.0],
    // The loop closes at the rocker's ground pivot (d, 0).
    constraints = [b_tip[0] + c * th3.cos() - d, b_tip[1] + c * th3.sin()],
)]
#[derive(Debug, Clone, Copy)]
pub struct FourBar {
    /// Crank length (m).
    pub a: f64,
    /// Coupler length (m).
    pub b: f64,
    /// Rocker length (m).
    pub c: f64,
    /// Ground length (m).
    pub d: f64,
    /// Crank mass (kg).
    pub m1: f64,
    /// Coupler mass (kg).
    pub m2: f64,
    /// Rocker mass (kg).
    pub m3: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for FourBar {
    /// A Grashof crank-rocker: the crank is the shortest link and
    /// a + d = 5.5 ≤ b + c = 7, so it turns fully while the rocker rocks.
    fn default() -> Self {
        FourBar {
            a: 1.0,
            b: 4.0,
            c: 3.0,
            d: 4.5,
            m1: 1.0,
            m2: 2.0,
            m3: 1.5,
            g: 9.81,
        }
    }
}

/// The four-bar by Newton–Euler, body by body, written by hand: the
/// unknowns are the three angular accelerations and the four pin forces
/// F_O (ground on crank at O), F_A (crank on coupler at A), F_B (coupler on
/// rocker at B) and F_D (ground on rocker at D), eleven in all, from the
/// nine equations m a_G = ΣF, I θ̈ = Σ (r − G) × F of the three bars and the
/// two of the loop closure a e₁ + b e₂ + c e₃ = (d, 0) differentiated twice,
/// Σ Lᵢ (θ̈ᵢ e₁⊥ − θ̇ᵢ² eᵢ) = 0. Returns (θ̈, F_D), or `None` when the
/// 11 × 11 system is singular.
pub fn four_bar_newton_euler(
    p: &FourBar,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    torque: f64,
) -> Option<(Vector3<f64>, [f64; 2])> {
    let len = [p.a, p.b, p.c];
    let mass = [p.m1, p.m2, p.m3];
    let e = |i: usize| [q[i].cos(), q[i].sin()];
    let ep = |i: usize| [-q[i].sin(), q[i].cos()];
    let cross = |r: [f64; 2], f: [f64; 2]| r[0] * f[1] - r[1] * f[0];
    // Unknown order: θ̈1 θ̈2 θ̈3, F_O, F_A, F_B, F_D (x, y each).
    let mut a = SMatrix::<f64, 11, 11>::zeros();
    let mut rhs = SVector::<f64, 11>::zeros();
    // The acceleration of the start of bar i (O, A, B) is Σ_{k<i} Lₖ(θ̈ₖ eₖ⊥ − θ̇ₖ² eₖ);
    // its centre's adds (Lᵢ/2)(θ̈ᵢ eᵢ⊥ − θ̇ᵢ² eᵢ). Row 3i + comp, comp = 0, 1:
    // m a_G − ΣF = m g⃗.
    let fo = 3;
    let fa = 5;
    let fb = 7;
    let fd = 9;
    // Points.
    let o = [0.0, 0.0];
    let pa = [p.a * e(0)[0], p.a * e(0)[1]];
    let pb = [pa[0] + p.b * e(1)[0], pa[1] + p.b * e(1)[1]];
    let pd = [p.d, 0.0];
    let starts = [o, pa, pb];
    for i in 0..3 {
        let centre = [
            starts[i][0] + 0.5 * len[i] * e(i)[0],
            starts[i][1] + 0.5 * len[i] * e(i)[1],
        ];
        for comp in 0..2 {
            let row = 3 * i + comp;
            for k in 0..=i {
                let w = if k < i { len[k] } else { 0.5 * len[i] };
                a[(row, k)] += mass[i] * w * ep(k)[comp];
                rhs[row] += mass[i] * w * v[k] * v[k] * e(k)[comp];
            }
            rhs[row] += if comp == 1 { -mass[i] * p.g } else { 0.0 };
        }
        // Forces on bar i: (column of the force, sign, point of application).
        let forces: [(usize, f64, [f64; 2]); 2] = match i {
            0 => [(fo, 1.0, o), (fa, -1.0, pa)],
            1 => [(fa, 1.0, pa), (fb, -1.0, pb)],
            _ => [(fb, 1.0, pb), (fd, 1.0, pd)],
        };
        for &(col, sign, at) in &forces {
            for comp in 0..2 {
                a[(3 * i + comp, col + comp)] -= sign;
            }
            // I θ̈ − Σ (r − G) × F = τ (on the crank).
            let r = [at[0] - centre[0], at[1] - centre[1]];
            a[(3 * i + 2, col)] -= sign * cross(r, [1.0, 0.0]);
            a[(3 * i + 2, col + 1)] -= sign * cross(r, [0.0, 1.0]);
        }
        a[(3 * i + 2, i)] += mass[i] * len[i] * len[i] / 12.0;
        if i == 0 {
            rhs[2] += torque;
        }
    }
    for comp in 0..2 {
        for k in 0..3 {
            a[(9 + comp, k)] = len[k] * ep(k)[comp];
            rhs[9 + comp] += len[k] * v[k] * v[k] * e(k)[comp];
        }
    }
    let x = a.lu().solve(&rhs)?;
    Some((Vector3::new(x[0], x[1], x[2]), [x[fd], x[fd + 1]]))
}

/// A thin uniform disk (a coin) of radius `r` rolling without slipping on
/// the plane z = 0: the contact point (x, y), the heading ψ (the rolling
/// direction t̂ = (cos ψ, sin ψ, 0)), the lean θ (a rotation about t̂; the
/// centre is at P + r û with û = cos θ ẑ − sin θ n̂, n̂ = (−sin ψ, cos ψ, 0))
/// and the spin about the axle â = cos θ n̂ + sin θ ẑ. The angular velocity
/// is ω = ψ̇ ẑ + θ̇ t̂ + spiṅ â, the inertia I_a = m r²/2 about the axle and
/// I_d = m r²/4 about a diameter. Rolling: the contact point of the disk is
/// at rest, v_C + ω × (P − C) = 0, which reduces to Ṗ = r spiṅ t̂, two
/// nonholonomic velocity constraints.
#[lagrangian(
    coordinates(x, y, psi, theta, spin),
    let up = [0.0, 0.0, 1.0],
    let tangent = [psi.cos(), psi.sin(), 0.0],
    let normal = [-psi.sin(), psi.cos(), 0.0],
    let u = theta.cos() * up - theta.sin() * normal,
    let axle = theta.cos() * normal + theta.sin() * up,
    let centre = [x, y, 0.0] + r * u,
    let w = dt(psi) * up + dt(theta) * tangent + dt(spin) * axle,
    kinetic = 0.5 * m * dt(centre).norm_squared()
        + 0.5 * (0.25 * m * r * r * w.norm_squared() + 0.25 * m * r * r * w.dot(axle).powi(2)),
    potential = m * g * centre[2],
    velocity_constraints = [dt(x) - r * dt(spin) * psi.cos(), dt(y) - r * dt(spin) * psi.sin()],
)]
#[derive(Debug, Clone, Copy)]
pub struct RollingDisk {
    /// Mass (kg).
    pub m: f64,
    /// Radius (m).
    pub r: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl RollingDisk {
    /// Steady rolling with the contact point on a circle of radius ρ about
    /// the origin at lean θ (negative: leaning towards the circle's centre,
    /// which is on the n̂ side): the turn rate Ω = ψ̇ from the Newton–Euler
    /// balance of the disk, worked by hand. With the contact force
    /// F = m Ω² ρ_c n̂ + m g ẑ (ρ_c = ρ + r sin θ, the centre's circle) and
    /// the angular momentum H = I_d Ω ẑ + h_a â, h_a = I_a (spiṅ + Ω sin θ)
    /// − I_d Ω sin θ, steady precession dH/dt = Ω ẑ × H equals the
    /// torque −r û × F about the centre; with spiṅ = ρ Ω / r (rolling),
    ///
    /// ```text
    /// Ω² = −m r g sin θ / (cos θ [I_a (ρ/r + sin θ) − I_d sin θ + m r (ρ + r sin θ)])
    /// ```
    ///
    /// Returns (Ω, spiṅ), or `None` when no steady rolling exists (Ω² ≤ 0).
    pub fn steady_turn(&self, rho: f64, theta: f64) -> Option<(f64, f64)> {
        let RollingDisk { m, r, g } = *self;
        let (ia, id) = (0.5 * m * r * r, 0.25 * m * r * r);
        let (s, c) = theta.sin_cos();
        let den = c * (ia * (rho / r + s) - id * s + m * r * (rho + r * s));
        let omega2 = -m * r * g * s / den;
        (omega2 > 0.0).then(|| {
            let omega = omega2.sqrt();
            (omega, rho * omega / r)
        })
    }
}

/// The brick-rod of [`crate::brick_rod::BrickRods`] (a brick on a rail, two
/// rods hanging from it side by side, pivots at the same x) with the rods'
/// lower ends joined by a rigid bar: a parallelogram, in which the ends
/// move together along x, l sin θ₁ = l sin θ₂, one holonomic constraint.
/// Only the symmetric mode θ₁ = θ₂ survives, a compound pendulum of both
/// rods on a free cart ([`ParallelBrickRods::symmetric_period`]).
#[lagrangian(
    coordinates(x, theta1, theta2),
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 4.0 * l],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 4.0 * l],
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    constraints = [l * (theta1.sin() - theta2.sin())],
)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelBrickRods {
    /// Brick mass (kg).
    pub mb: f64,
    /// Brick width (m).
    pub w: f64,
    /// Rod length (m).
    pub l: f64,
    /// Rod radius (m).
    pub r: f64,
    /// Mass of one rod (kg).
    pub mr: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl From<crate::brick_rod::BrickRodParams> for ParallelBrickRods {
    fn from(p: crate::brick_rod::BrickRodParams) -> Self {
        ParallelBrickRods {
            mb: p.mb,
            w: p.w,
            l: p.l,
            r: p.r,
            mr: p.mr,
            g: p.g,
        }
    }
}

impl ParallelBrickRods {
    /// The small-oscillation period of the symmetric mode, from the rigid
    /// body: both rods (mass 2 mᵣ, centre at l/2, inertia 2 j about their
    /// centres, j = mᵣ (3 r² + l²)/12) swing as one on the free brick, whose
    /// momentum (m_b + 2 mᵣ) ẋ + mᵣ l θ̇ = 0 is conserved, so
    ///
    /// ```text
    /// ω² = mᵣ g l / (mᵣ l²/2 + 2 j − (mᵣ l)² / (m_b + 2 mᵣ))
    /// ```
    pub fn symmetric_period(&self) -> f64 {
        let ParallelBrickRods {
            mb, l, r, mr, g, ..
        } = *self;
        let j = mr * (3.0 * r * r + l * l) / 12.0;
        let inertia = mr * l * l / 2.0 + 2.0 * j - (mr * l).powi(2) / (mb + 2.0 * mr);
        2.0 * std::f64::consts::PI / (mr * g * l / inertia).sqrt()
    }

    /// The period of the antisymmetric mode θ₁ = −θ₂ of the brick-rod
    /// without the bar (the brick does not move): each rod a compound
    /// pendulum, ω² = (mᵣ g l/2) / (mᵣ l²/4 + j). The bar suppresses it.
    pub fn antisymmetric_period(&self) -> f64 {
        let ParallelBrickRods { l, r, mr, g, .. } = *self;
        let j = mr * (3.0 * r * r + l * l) / 12.0;
        2.0 * std::f64::consts::PI / (mr * g * l / 2.0 / (mr * l * l / 4.0 + j)).sqrt()
    }
}

/// The four-bar as today's macro alone can declare it: the open chain of
/// [`FourBar`] with the loop closed by a stiff spring of stiffness `k` at D
/// (V += ½ k |φ|²), the penalty workaround that `constraints = [...]`
/// replaces. Its error is the spring's stretch, about |λ|/k.
#[lagrangian(
    coordinates(th1, th2, th3),
    inputs(torque),
    let e1 = [th1.cos(), th1.sin()],
    let e2 = [th2.cos(), th2.sin()],
    let e3 = [th3.cos(), th3.sin()],
    let a_tip = a * e1,
    let b_tip = a_tip + b * e2,
    let g1 = 0.5 * a_tip,
    let g2 = a_tip + 0.5 * b * e2,
    let g3 = b_tip + 0.5 * c * e3,
    let gap = b_tip + c * e3 - [d, 0.0],
    kinetic = 0.5 * m1 * dt(g1).norm_squared() + 0.5 * m2 * dt(g2).norm_squared()
        + 0.5 * m3 * dt(g3).norm_squared()
        + (m1 * a * a * dt(th1).powi(2) + m2 * b * b * dt(th2).powi(2)
            + m3 * c * c * dt(th3).powi(2)) / 24.0,
    potential = g * (m1 * g1[1] + m2 * g2[1] + m3 * g3[1]) + 0.5 * k * gap.norm_squared(),
    forces = [torque, 0.0, 0.0],
)]
#[derive(Debug, Clone, Copy)]
pub struct FourBarPenalty {
    /// Crank length (m).
    pub a: f64,
    /// Coupler length (m).
    pub b: f64,
    /// Rocker length (m).
    pub c: f64,
    /// Ground length (m).
    pub d: f64,
    /// Crank mass (kg).
    pub m1: f64,
    /// Coupler mass (kg).
    pub m2: f64,
    /// Rocker mass (kg).
    pub m3: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Penalty stiffness (N/m).
    pub k: f64,
}

impl FourBarPenalty {
    /// The four-bar `p` closed by a spring of stiffness `k`.
    pub fn new(p: &FourBar, k: f64) -> Self {
        FourBarPenalty {
            a: p.a,
            b: p.b,
            c: p.c,
            d: p.d,
            m1: p.m1,
            m2: p.m2,
            m3: p.m3,
            g: p.g,
            k,
        }
    }
}

/// The crank motor of the four-bar runs: τ = 50 N·m·s (3 rad/s − θ̇₁), a
/// speed-regulated drive.
pub fn four_bar_motor<const N: usize>(
    _t: f64,
    _q: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> Vector1<f64> {
    Vector1::new(50.0 * (3.0 - v[0]))
}

/// The four-bar's start: assembled at crank angle 0 with the crank turning
/// at 1 rad/s (the coupler and rocker from the guess (0.5, −1.8) rad).
pub fn four_bar_start(
    p: &FourBar,
) -> Result<(Vector3<f64>, Vector3<f64>), lagrangian::runtime::constraint::AssemblyError> {
    lagrangian::runtime::constraint::assemble(
        p,
        0.0,
        &Vector3::new(0.0, 0.5, -1.8),
        &Vector3::new(1.0, 0.0, 0.0),
        &[0],
        1e-13,
    )
}

/// A pendulum in Cartesian coordinates whose pivot is driven along x,
/// x_p = `amp` sin(ω t): a rheonomic constraint (x − x_p)² + y² − l² = 0,
/// whose φ_t and time terms of γ the derivation must carry.
#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    potential = m * g * y,
    constraints = [(x - amp * (omega * t).sin()).powi(2) + y * y - l * l],
)]
#[derive(Debug, Clone, Copy)]
pub struct DrivenPendulum {
    /// Mass (kg).
    pub m: f64,
    /// Rod length (m).
    pub l: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Pivot amplitude (m).
    pub amp: f64,
    /// Pivot angular frequency (rad/s).
    pub omega: f64,
}
