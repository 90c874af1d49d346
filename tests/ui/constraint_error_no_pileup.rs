use lagrangian::lagrangian;
use lagrangian::nalgebra::Vector2;
use lagrangian::runtime::constraint::Constrained;

// One mistake (an unknown name in `kinetic`): the constraint methods and
// `impl Constrained` are stubbed, so the calls below add no error.
#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * mass * (dt(x).powi(2) + dt(y).powi(2)),
    potential = m * g * y,
    constraints = [x * x + y * y - l * l],
)]
pub struct Pendulum {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {
    let p = Pendulum { m: 1.0, l: 1.0, g: 9.81 };
    let q = Vector2::new(0.0, -1.0);
    let _j = p.constraint_jacobian(0.0, &q);
    let _h = Pendulum::HOLONOMIC + Pendulum::CONSTRAINTS.len();
    let _m = p.constrained_motion(0.0, &q, &q, &Vector2::<f64>::zeros().fixed_rows::<0>(0).into_owned());
}
