//! The report's next steps as brick-rod variants, declared once here and
//! shared by the examples and tests: viscous damping, and rods that lose mass
//! as their thrusters burn fuel.

use lagrangian::lagrangian;

/// The brick-rod of `brick-rod.md` with viscous friction on the rail
/// (`cx`), at the pivots (`ctheta`) and a linear air drag on the rods'
/// centres of mass (`cd`), as a Rayleigh dissipation function.
#[lagrangian(
    coordinates(x, theta1, theta2),
    inputs(f1, f2),
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 2.0],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 2.0],
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
        + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
    dissipation = 0.5 * cx * dt(x).powi(2)
        + 0.5 * ctheta * (dt(theta1).powi(2) + dt(theta2).powi(2))
        + 0.5 * cd * (dt(rod1).norm_squared() + dt(rod2).norm_squared()),
    // Symbolic ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for linearization.
    jacobians,
)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedBrickRods {
    /// Brick mass (kg).
    pub mb: f64,
    /// Brick width (m); only in the rods' constant z offset, which drops out.
    pub w: f64,
    /// Rod length (m).
    pub l: f64,
    /// Rod radius (m).
    pub r: f64,
    /// Mass of one rod (kg).
    pub mr: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Viscous friction of the rail (N s/m).
    pub cx: f64,
    /// Viscous friction of each pivot (N m s/rad).
    pub ctheta: f64,
    /// Linear air drag of each rod's centre of mass (N s/m).
    pub cd: f64,
}

/// The brick-rod whose rods lose mass as their thrusters burn fuel:
/// `mr(t) = mr0 − rate·t`, an explicit time dependence of the Lagrangian.
#[lagrangian(
    coordinates(x, theta1, theta2),
    inputs(f1, f2),
    let mr = mr0 - rate * t,
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 2.0],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 2.0],
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
        + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
    // Symbolic ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for linearization.
    jacobians,
)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BurningBrickRods {
    /// Brick mass (kg).
    pub mb: f64,
    /// Brick width (m); only in the rods' constant z offset, which drops out.
    pub w: f64,
    /// Rod length (m).
    pub l: f64,
    /// Rod radius (m).
    pub r: f64,
    /// Initial mass of one rod (kg).
    pub mr0: f64,
    /// Mass burnt per second by each rod (kg/s).
    pub rate: f64,
    /// Gravity (m/s²).
    pub g: f64,
}
