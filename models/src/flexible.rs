//! The flexible brick-rod: the brick-rod system of `brick-rod.md` with each
//! rod an Euler–Bernoulli (Rayleigh) beam pinned to the brick, discretized
//! by N assumed modes per rod (N = 1 … 6, one struct per N:
//! [`FlexibleBrickRods1`] … [`FlexibleBrickRods6`]).
//!
//! # Kinematics
//!
//! Rod i hangs from the pin at (x, 0) (±w/2 along z, a constant that enters
//! no velocity and no energy, so the brick width is not a parameter here). Its
//! rigid frame is turned by θᵢ from the downward vertical: along the rod
//! e(θ) = (sin θ, −cos θ), across it n(θ) = de/dθ = (cos θ, sin θ). The
//! material point at arc length s ∈ [0, l] from the pin is
//!
//! ```text
//! r(s) = (x, 0) + s e(θ) + w(s, t) n(θ),   w(s, t) = Σₖ cₖ(t) φₖ(s),   φₖ(s) = (s/l)^(k+2)
//! ```
//!
//! with cₖ = aₖ for rod 1 and bₖ for rod 2, k = 0 … N−1: clamped-free
//! admissible shapes in the rod's frame (w(0) = w'(0) = 0), so θ is the
//! angle of the rod at the pin and w(l) = Σₖ cₖ the tip deflection
//! ([`tip_deflections`]). Its velocity is
//! ṙ = ẋ eₓ + (s θ̇ + ẇ) n − w θ̇ e.
//!
//! # Energies, integrals along the rods
//!
//! [`FlexibleBrickRods1`] … `6` (what the main job runs) declare each
//! energy as the `integral(0.0..l, |s| ..)` it is, with the mode shapes and
//! deflections as user functions; the macro integrates them exactly (every
//! integrand is a polynomial in s) and keeps the rational coefficients.
//! [`HandFlexibleBrickRods1`] … `6` are the same model with every integral
//! worked out by hand (with σ = s/l, ∫₀ˡ σᵖ ds = l/(p+1), written as `sum`s
//! over the modal indices with coefficients built from the loop variables,
//! each with the integral it comes from in a comment), the reference
//! `tests/flexible_declarations.rs` compares them with. The energies:
//!
//! - kinetic energy of the deformed centreline ½ ∫ ρA |ṙ(s)|² ds, with the
//!   rod's mass m = ρ π r² l;
//! - rotary inertia of the cross-section ½ ∫ ρI (θ̇ + ẇ'(s))² ds (Rayleigh
//!   beam), I = π r⁴ / 4, so ρ I l = m r² / 4; the field `rotary_inertia`
//!   scales it (1 for the Rayleigh beam, 0 for the plain Euler–Bernoulli
//!   beam). At c = 0 the rod's kinetic energy is exactly the rigid model's
//!   ½ m ẋ² + ½ m l ẋ θ̇ cos θ + ½ J θ̇² with
//!   J = m l²/3 + m r²/4 = m (4 l² + 3 r²)/12 (checked in `tests/flexible.rs`
//!   against [`HandWritten`](crate::brick_rod::HandWritten));
//! - bending energy ½ ∫ EI (w'')² ds, EI = E π r⁴ / 4;
//! - gravity on the deformed rod V = ∫ ρ A g r_y(s) ds,
//!   r_y = −s cos θ + w sin θ.
//!
//! # Thrust
//!
//! Thruster i pushes with fᵢ at the material point s = l/2 along n(θᵢ) =
//! (cos θᵢ, sin θᵢ), the normal of the rod's rigid (chord) frame, as in the
//! rigid model. On a bent rod the thrust stays perpendicular to the chord
//! frame, not to the local tangent (a follower force along the tangent's
//! normal would add the slope w'(l/2) to its direction, a non-conservative
//! coupling that the rigid model does not have; the two differ by that
//! angle, of order 10⁻⁵ rad in the shipped scenarios, whose tip deflections
//! stay below 2.5e-5 m). The power is
//! P = Σᵢ fᵢ n(θᵢ)·ṙᵢ(l/2) = Σᵢ fᵢ (ẋ cos θᵢ + θ̇ᵢ l/2 + ẇᵢ(l/2)), with
//! φₖ(l/2) = 2^−(k+2).
//!
//! # Parameters
//!
//! From the material ([`Material`]: Young's modulus and density) and the
//! rod's radius and length; [`FlexibleParams`] holds them and converts to
//! and from the rigid model's [`BrickRodParams`] (the rigid rod mass is
//! ρ π r² l).

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;

use crate::brick_rod::BrickRodParams;

/// A rod material: Young's modulus and density, typical handbook values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Material {
    /// Aluminium: E = 69 GPa, ρ = 2700 kg/m³ (typical handbook values for
    /// aluminium alloys, e.g. 6061).
    Aluminium,
    /// Steel: E = 200 GPa, ρ = 7850 kg/m³ (typical handbook values for
    /// carbon steel).
    Steel,
}

impl Material {
    /// The names a scenario file uses.
    pub const NAMES: [&'static str; 2] = ["aluminium", "steel"];

    /// Young's modulus (Pa).
    pub fn youngs_modulus(self) -> f64 {
        match self {
            Material::Aluminium => 69e9,
            Material::Steel => 200e9,
        }
    }

    /// Density (kg/m³).
    pub fn density(self) -> f64 {
        match self {
            Material::Aluminium => 2700.0,
            Material::Steel => 7850.0,
        }
    }

    /// The name a scenario file uses.
    pub fn name(self) -> &'static str {
        match self {
            Material::Aluminium => "aluminium",
            Material::Steel => "steel",
        }
    }

    /// The material of a scenario file's name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "aluminium" => Some(Material::Aluminium),
            "steel" => Some(Material::Steel),
            _ => None,
        }
    }
}

/// Physical parameters of the flexible brick-rod, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleParams {
    /// Brick mass (kg).
    pub mb: f64,
    /// Rod length (m).
    pub l: f64,
    /// Rod radius (m).
    pub r: f64,
    /// Young's modulus E of the rods (Pa).
    pub youngs_modulus: f64,
    /// Density ρ of the rods (kg/m³).
    pub density: f64,
    /// Gravity (m/s²), along −y.
    pub g: f64,
    /// Factor of the cross-section's rotary inertia: 1 for the Rayleigh beam
    /// (the rigid limit is then exactly the rigid model), 0 for the plain
    /// Euler–Bernoulli beam.
    pub rotary_inertia: f64,
}

impl FlexibleParams {
    /// The rigid model's brick, rod length and radius and gravity with rods
    /// of `material` (the rigid model's `mr` is not used: the rod mass is
    /// ρ π r² l).
    pub fn from_rigid(p: &BrickRodParams, material: Material) -> Self {
        Self::with_material(p, material.youngs_modulus(), material.density())
    }

    /// [`from_rigid`](Self::from_rigid) with an explicit modulus and density.
    pub fn with_material(p: &BrickRodParams, youngs_modulus: f64, density: f64) -> Self {
        FlexibleParams {
            mb: p.mb,
            l: p.l,
            r: p.r,
            youngs_modulus,
            density,
            g: p.g,
            rotary_inertia: 1.0,
        }
    }

    /// Mass of one rod, ρ π r² l (kg).
    pub fn rod_mass(&self) -> f64 {
        self.density * std::f64::consts::PI * self.r * self.r * self.l
    }

    /// Bending stiffness EI = E π r⁴ / 4 (N m²).
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * std::f64::consts::PI * self.r.powi(4) / 4.0
    }

    /// The rigid model with the same brick, rods of the same mass
    /// ([`rod_mass`](Self::rod_mass)) and the brick width `w` (which enters
    /// no equation of the planar motion).
    pub fn rigid(&self, w: f64) -> BrickRodParams {
        BrickRodParams {
            mb: self.mb,
            w,
            l: self.l,
            r: self.r,
            mr: self.rod_mass(),
            g: self.g,
        }
    }

    /// The clamped-free Euler–Bernoulli frequency of mode k (rad/s) from
    /// its βₖL: ωₖ = (βₖL)² √(EI / (ρA l⁴)).
    pub fn euler_bernoulli_frequency(&self, beta_l: f64) -> f64 {
        let rho_a = self.density * std::f64::consts::PI * self.r * self.r;
        beta_l * beta_l * (self.bending_stiffness() / (rho_a * self.l.powi(4))).sqrt()
    }
}

/// βₖL of the first clamped-free Euler–Bernoulli modes, the roots of
/// cos βL cosh βL = −1.
pub const CLAMPED_FREE_BETA_L: [f64; 3] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
];

/// The tip deflections w₁(l) = Σ aₖ and w₂(l) = Σ bₖ (m) of a flexible
/// model's coordinates `q = [x, θ1, θ2, a[0..N], b[0..N]]` (φₖ(l) = 1).
pub fn tip_deflections<const D: usize>(q: &SVector<f64, D>) -> [f64; 2] {
    let n = (D - 3) / 2;
    let a: f64 = q.iter().skip(3).take(n).sum();
    let b: f64 = q.iter().skip(3 + n).take(n).sum();
    [a, b]
}

/// The bending energy ½ EI/l³ Σⱼₖ cⱼ cₖ (j+1)(j+2)(k+1)(k+2)/(j+k+1) of
/// both rods (J), the elastic part of the potential energy.
pub fn bending_energy<const D: usize>(p: &FlexibleParams, q: &SVector<f64, D>) -> f64 {
    let n = (D - 3) / 2;
    let rod = |c: &[f64]| {
        let mut e = 0.0;
        for (j, cj) in c.iter().enumerate() {
            for (k, ck) in c.iter().enumerate() {
                let (j, k) = (j as f64, k as f64);
                e += cj * ck * (j + 1.0) * (j + 2.0) * (k + 1.0) * (k + 2.0) / (j + k + 1.0);
            }
        }
        e
    };
    let s = q.as_slice();
    0.5 * p.bending_stiffness() / p.l.powi(3) * (rod(&s[3..3 + n]) + rod(&s[3 + n..3 + 2 * n]))
}

/// The items every flexible brick-rod struct has: its number of modes and
/// the conversion from [`FlexibleParams`].
macro_rules! flexible_impls {
    ($name:ident, $n:literal) => {
        impl $name {
            /// Assumed modes per rod.
            pub const MODES: usize = $n;
        }

        impl From<FlexibleParams> for $name {
            fn from(p: FlexibleParams) -> Self {
                $name {
                    mb: p.mb,
                    l: p.l,
                    r: p.r,
                    youngs_modulus: p.youngs_modulus,
                    density: p.density,
                    g: p.g,
                    rotary_inertia: p.rotary_inertia,
                }
            }
        }
    };
}

/// Stamps out the flexible brick-rod with N assumed modes per rod, its
/// energies declared as the integrals along the rods they are (the macro
/// integrates them exactly: every integrand is a polynomial in s).
#[rustfmt::skip] // rustfmt re-indents an attribute inside a macro on every run.
macro_rules! flexible_brick_rods {
    ($name:ident, $n:literal) => {
        /// The flexible brick-rod (see the [module documentation](self)) with
        #[doc = stringify!($n)]
        /// assumed modes per rod: coordinates `x, theta1, theta2, a[N],
        /// b[N]`, inputs `f1, f2`; its energies are `integral(..)`s along
        /// the rods.
        #[lagrangian(
            const N = $n,
            coordinates(x, theta1, theta2, a[N], b[N]),
            inputs(f1, f2),
            // ρA with A = π r², ρI = ρA r²/4 with I = π r⁴/4 (scaled by
            // `rotary_inertia`), EI.
            let rho_a = density * PI * r * r,
            let rho_i = rotary_inertia * rho_a * r * r / 4.0,
            let ei = youngs_modulus * PI * r.powi(4) / 4.0,
            // The assumed modes, clamped-free in the rod's frame.
            let phi = |k, s| (s / l).powi(k + 2),
            // The deflections w₁(s), w₂(s).
            let w1 = |s| sum(0..N, |k| a[k] * phi(k, s)),
            let w2 = |s| sum(0..N, |k| b[k] * phi(k, s)),
            // The material point at s of a rod at angle th deflected by w:
            // pin + s e(θ) + w n(θ), e = (sin θ, −cos θ), n = (cos θ, sin θ).
            let point = |s, th, w| [x + s * th.sin() + w * th.cos(), -s * th.cos() + w * th.sin()],
            // The centrelines' kinetic energy and the cross-sections' rotary
            // inertia (Rayleigh beam).
            kinetic = 0.5 * mb * dt(x).powi(2)
                + integral(0.0..l, |s| {
                    0.5 * rho_a * dt(point(s, theta1, w1(s))).norm_squared()
                        + 0.5 * rho_a * dt(point(s, theta2, w2(s))).norm_squared()
                        + 0.5 * rho_i * (dt(theta1) + dt(diff(w1(s), s))).powi(2)
                        + 0.5 * rho_i * (dt(theta2) + dt(diff(w2(s), s))).powi(2)
                }),
            // Gravity on the deformed rods and their bending energy.
            potential = integral(0.0..l, |s| {
                rho_a * g * (point(s, theta1, w1(s))[1] + point(s, theta2, w2(s))[1])
                    + 0.5 * ei * (diff(w1(s), s, 2).powi(2) + diff(w2(s), s, 2).powi(2))
            }),
            // The thrust at each rod's middle, along the normal of its rigid
            // (chord) frame.
            power = f1 * [theta1.cos(), theta1.sin()].dot(dt(point(0.5 * l, theta1, w1(0.5 * l))))
                + f2 * [theta2.cos(), theta2.sin()].dot(dt(point(0.5 * l, theta2, w2(0.5 * l)))),
            // Symbolic ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for the linearization
            // and Radau5.
            jacobians,
        )]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            /// Brick mass (kg).
            pub mb: f64,
            /// Rod length (m).
            pub l: f64,
            /// Rod radius (m).
            pub r: f64,
            /// Young's modulus E (Pa).
            pub youngs_modulus: f64,
            /// Density ρ (kg/m³).
            pub density: f64,
            /// Gravity (m/s²).
            pub g: f64,
            /// Factor of the cross-section's rotary inertia (1: Rayleigh
            /// beam, 0: Euler–Bernoulli).
            pub rotary_inertia: f64,
        }

        flexible_impls!($name, $n);
    };
}

/// Stamps out the flexible brick-rod with N assumed modes per rod, every
/// integral along the rods worked out by hand: the reference that
/// `tests/flexible_declarations.rs` checks [`flexible_brick_rods`]'s
/// `integral(..)` declaration against.
#[rustfmt::skip] // rustfmt re-indents an attribute inside a macro on every run.
macro_rules! hand_flexible_brick_rods {
    ($name:ident, $n:literal) => {
        /// The flexible brick-rod (see the [module documentation](self)), its
        /// integrals worked out by hand, with
        #[doc = stringify!($n)]
        /// assumed modes per rod: coordinates `x, theta1, theta2, a[N],
        /// b[N]`, inputs `f1, f2`.
        #[lagrangian(
            const N = $n,
            coordinates(x, theta1, theta2, a[N], b[N]),
            inputs(f1, f2),
            // Rod mass m = ρ A l with A = π r².
            let mr = density * PI * r * r * l,
            // Bending stiffness EI with I = π r⁴ / 4.
            let ei = youngs_modulus * PI * r.powi(4) / 4.0,
            // ρ I l = m r² / 4, the cross-section's rotary inertia of the whole rod.
            let rho_i_l = rotary_inertia * mr * r * r / 4.0,
            // (1/l) ∫₀ˡ w ds = Σₖ cₖ ∫₀¹ σ^(k+2) dσ = Σₖ cₖ / (k + 3).
            let w1_mean = sum(0..N, |k| a[k] / (k + 3)),
            let w2_mean = sum(0..N, |k| b[k] / (k + 3)),
            // (1/l²) ∫₀ˡ s w ds = Σₖ cₖ ∫₀¹ σ^(k+3) dσ = Σₖ cₖ / (k + 4).
            let w1_moment = sum(0..N, |k| a[k] / (k + 4)),
            let w2_moment = sum(0..N, |k| b[k] / (k + 4)),
            // (1/l) ∫₀ˡ w² ds = Σⱼₖ cⱼ cₖ ∫₀¹ σ^(j+k+4) dσ = Σⱼₖ cⱼ cₖ / (j + k + 5).
            let w1_square = sum(0..N, |j| sum(0..N, |k| a[j] * a[k] / (j + k + 5))),
            let w2_square = sum(0..N, |j| sum(0..N, |k| b[j] * b[k] / (j + k + 5))),
            // (1/l) ∫₀ˡ ẇ² ds = Σⱼₖ ċⱼ ċₖ / (j + k + 5).
            let w1_rate_square = sum(0..N, |j| sum(0..N, |k| {
                dt(a[j]) * dt(a[k]) / (j + k + 5)
            })),
            let w2_rate_square = sum(0..N, |j| sum(0..N, |k| {
                dt(b[j]) * dt(b[k]) / (j + k + 5)
            })),
            // ∫₀ˡ w' ds = w(l) = Σₖ cₖ: the tip deflection (φₖ(l) = 1).
            let w1_tip = sum(0..N, |k| a[k]),
            let w2_tip = sum(0..N, |k| b[k]),
            // l ∫₀ˡ ẇ'² ds = Σⱼₖ ċⱼ ċₖ (j+2)(k+2) ∫₀¹ σ^(j+k+2) dσ
            //             = Σⱼₖ ċⱼ ċₖ (j+2)(k+2) / (j + k + 3).
            let w1_slope_rate_square = sum(0..N, |j| sum(0..N, |k| {
                dt(a[j]) * dt(a[k]) * ((j + 2) * (k + 2)) / (j + k + 3)
            })),
            let w2_slope_rate_square = sum(0..N, |j| sum(0..N, |k| {
                dt(b[j]) * dt(b[k]) * ((j + 2) * (k + 2)) / (j + k + 3)
            })),
            // l³ ∫₀ˡ w''² ds = Σⱼₖ cⱼ cₖ (j+1)(j+2)(k+1)(k+2) ∫₀¹ σ^(j+k) dσ
            //               = Σⱼₖ cⱼ cₖ (j+1)(j+2)(k+1)(k+2) / (j + k + 1).
            let w1_curvature_square = sum(0..N, |j| sum(0..N, |k| {
                a[j] * a[k] * ((j + 1) * (j + 2) * (k + 1) * (k + 2)) / (j + k + 1)
            })),
            let w2_curvature_square = sum(0..N, |j| sum(0..N, |k| {
                b[j] * b[k] * ((j + 1) * (j + 2) * (k + 1) * (k + 2)) / (j + k + 1)
            })),
            // w(l/2) = Σₖ cₖ φₖ(l/2) = Σₖ cₖ 2^−(k+2): the thruster's point.
            let w1_mid = sum(0..N, |k| a[k] * 0.5.powf(k + 2)),
            let w2_mid = sum(0..N, |k| b[k] * 0.5.powf(k + 2)),
            // T = ½ mb ẋ² + Σᵢ ½ ∫ ρA |ṙᵢ|² ds + Σᵢ ½ ∫ ρI (θ̇ᵢ + ẇᵢ')² ds, with
            // |ṙ|² = ẋ² + (s θ̇ + ẇ)² + w² θ̇² + 2 ẋ ((s θ̇ + ẇ) cos θ − w θ̇ sin θ):
            //   ½ ∫ ρA |ṙ|² ds = ½ m [ẋ² + θ̇² l²/3 + 2 θ̇ l (1/l²)∫ s ẇ + (1/l)∫ ẇ²
            //                  + θ̇² (1/l)∫ w² + 2 ẋ cos θ (θ̇ l/2 + (1/l)∫ ẇ)
            //                  − 2 ẋ θ̇ sin θ (1/l)∫ w],
            //   ½ ∫ ρI (θ̇ + ẇ')² ds = ½ ρIl [θ̇² + 2 θ̇ ẇ(l)/l + (l ∫ ẇ'²)/l²].
            kinetic = 0.5 * mb * dt(x).powi(2)
                + 0.5 * mr * (
                    dt(x).powi(2)
                    + dt(theta1).powi(2) * l * l / 3.0
                    + 2.0 * dt(theta1) * l * dt(w1_moment)
                    + w1_rate_square
                    + dt(theta1).powi(2) * w1_square
                    + 2.0 * dt(x) * theta1.cos() * (dt(theta1) * l / 2.0 + dt(w1_mean))
                    - 2.0 * dt(x) * dt(theta1) * theta1.sin() * w1_mean
                )
                + 0.5 * mr * (
                    dt(x).powi(2)
                    + dt(theta2).powi(2) * l * l / 3.0
                    + 2.0 * dt(theta2) * l * dt(w2_moment)
                    + w2_rate_square
                    + dt(theta2).powi(2) * w2_square
                    + 2.0 * dt(x) * theta2.cos() * (dt(theta2) * l / 2.0 + dt(w2_mean))
                    - 2.0 * dt(x) * dt(theta2) * theta2.sin() * w2_mean
                )
                + 0.5 * rho_i_l * (
                    dt(theta1).powi(2)
                    + 2.0 * dt(theta1) * dt(w1_tip) / l
                    + w1_slope_rate_square / (l * l)
                )
                + 0.5 * rho_i_l * (
                    dt(theta2).powi(2)
                    + 2.0 * dt(theta2) * dt(w2_tip) / l
                    + w2_slope_rate_square / (l * l)
                ),
            // V = Σᵢ ∫ ρA g r_y ds + Σᵢ ½ ∫ EI w''² ds with r_y = −s cos θ + w sin θ:
            //   ∫ ρA g r_y ds = m g (−(l/2) cos θ + sin θ (1/l)∫ w),
            //   ½ ∫ EI w''² ds = ½ (EI/l³) l³ ∫ w''².
            potential = mr * g * (-l / 2.0 * theta1.cos() + theta1.sin() * w1_mean)
                + mr * g * (-l / 2.0 * theta2.cos() + theta2.sin() * w2_mean)
                + 0.5 * ei / l.powi(3) * (w1_curvature_square + w2_curvature_square),
            // P = Σᵢ fᵢ n(θᵢ)·ṙᵢ(l/2) = Σᵢ fᵢ (ẋ cos θᵢ + θ̇ᵢ l/2 + ẇᵢ(l/2)): the thrust at
            // the rod's middle, perpendicular to its rigid (chord) frame.
            power = f1 * (dt(x) * theta1.cos() + dt(theta1) * l / 2.0 + dt(w1_mid))
                + f2 * (dt(x) * theta2.cos() + dt(theta2) * l / 2.0 + dt(w2_mid)),
            // Symbolic ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for the linearization
            // and Radau5.
            jacobians,
        )]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            /// Brick mass (kg).
            pub mb: f64,
            /// Rod length (m).
            pub l: f64,
            /// Rod radius (m).
            pub r: f64,
            /// Young's modulus E (Pa).
            pub youngs_modulus: f64,
            /// Density ρ (kg/m³).
            pub density: f64,
            /// Gravity (m/s²).
            pub g: f64,
            /// Factor of the cross-section's rotary inertia (1: Rayleigh
            /// beam, 0: Euler–Bernoulli).
            pub rotary_inertia: f64,
        }

        flexible_impls!($name, $n);
    };
}

flexible_brick_rods!(FlexibleBrickRods1, 1);
flexible_brick_rods!(FlexibleBrickRods2, 2);
flexible_brick_rods!(FlexibleBrickRods3, 3);
flexible_brick_rods!(FlexibleBrickRods4, 4);
flexible_brick_rods!(FlexibleBrickRods5, 5);
flexible_brick_rods!(FlexibleBrickRods6, 6);

hand_flexible_brick_rods!(HandFlexibleBrickRods1, 1);
hand_flexible_brick_rods!(HandFlexibleBrickRods2, 2);
hand_flexible_brick_rods!(HandFlexibleBrickRods3, 3);
hand_flexible_brick_rods!(HandFlexibleBrickRods4, 4);
hand_flexible_brick_rods!(HandFlexibleBrickRods5, 5);
hand_flexible_brick_rods!(HandFlexibleBrickRods6, 6);
