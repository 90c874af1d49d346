//! The brick-rod system declared through `#[lagrangian]`: positions, energies
//! and the thrusters' power, as in the report; the macro derives the rest.

use super::BrickRodParams;
use lagrangian::lagrangian;

/// The brick-rod system whose equations of motion `#[lagrangian]` derives at
/// compile time. Fields are the parameters of [`BrickRodParams`].
///
/// ```
/// use lagrangian_models::brick_rod::BrickRods;
/// println!("{}", BrickRods::EQUATIONS);
/// assert_eq!(BrickRods::COORDINATES, ["x", "theta1", "theta2"]);
/// // The rods' free ends, through the generic `Outputs` table too.
/// use lagrangian::runtime::kinematics::Outputs;
/// let tip = BrickRods::default().tip1(0.0, &[0.1, 0.0, 0.0].into());
/// assert_eq!(tip[0], 0.1);
/// assert_eq!(BrickRods::output_index("tip2"), Ok(1));
/// ```
#[lagrangian(
    coordinates(x, theta1, theta2),
    inputs(f1, f2),
    // Centres of mass of the rods, hanging at ±w/2 along z (`brick-rod.md`).
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 4.0 * l],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 4.0 * l],
    // Moment of inertia of a solid rod about a transverse axis through its centre.
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    // Each thrust pushes perpendicular to its rod, at the rod's centre of mass.
    power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
        + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
    // Symbolic ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for linearization.
    jacobians,
    // The rods' free ends, a length l from the pivot on the brick, as
    // kinematics outputs (`tip1(t, q)`, `tip1_velocity`, `tip1_jacobian`, …).
    outputs(
        tip1 = [x + l * theta1.sin(), -l * theta1.cos(), w / 4.0 * l],
        tip2 = [x + l * theta2.sin(), -l * theta2.cos(), -w / 4.0 * l],
    ),
)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrickRods {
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

impl From<BrickRodParams> for BrickRods {
    fn from(p: BrickRodParams) -> Self {
        BrickRods {
            mb: p.mb,
            w: p.w,
            l: p.l,
            r: p.r,
            mr: p.mr,
            g: p.g,
        }
    }
}

impl Default for BrickRods {
    fn default() -> Self {
        BrickRodParams::default().into()
    }
}
