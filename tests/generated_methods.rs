//! What `#[lagrangian]` generates around the equations: the derived text of
//! each entry of M and f (`MASS_MATRIX_TEXT`, `FORCING_TEXT` and the
//! `System` methods that read them), and, for a system without inputs,
//! inherent methods that take no `u`.

use lagrangian::nalgebra::{SMatrix, SVector, Vector1, Vector2};
use lagrangian::{lagrangian, runtime::System};

/// The cart-pole of README's first example.
#[lagrangian(
    coordinates(x, theta),
    inputs(f),
    let bob = [x + l * theta.sin(), -l * theta.cos(), 0.0],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1],
    power = f * dt(x),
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

/// `(i, j, text)` of an `M[i][j] = text` line of `EQUATIONS`.
type MassEntry<'a> = (usize, usize, &'a str);

/// `(i, text)` of an `f[i] = text` line of `EQUATIONS`.
type ForcingEntry<'a> = (usize, &'a str);

/// The M and f entries of `EQUATIONS`.
fn equation_entries(equations: &str) -> (Vec<MassEntry<'_>>, Vec<ForcingEntry<'_>>) {
    let mut mass = Vec::new();
    let mut forcing = Vec::new();
    for line in equations.lines() {
        let (lhs, text) = line.split_once(" = ").expect("`lhs = text` lines");
        let indices: Vec<usize> = lhs[1..]
            .split(['[', ']'])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().expect("an index"))
            .collect();
        match (&lhs[..1], indices.as_slice()) {
            ("M", [i, j]) => mass.push((*i, *j, text)),
            ("f", [i]) => forcing.push((*i, text)),
            _ => {}
        }
    }
    (mass, forcing)
}

#[test]
fn entry_texts_are_the_entries_equations_prints() {
    let (mass, forcing) = equation_entries(CartPole::EQUATIONS);
    // The upper triangle of M, and f.
    assert_eq!(mass.len(), 3);
    assert_eq!(forcing.len(), 2);
    for (i, j, text) in mass {
        assert_eq!(CartPole::MASS_MATRIX_TEXT[i][j], text);
        assert_eq!(CartPole::MASS_MATRIX_TEXT[j][i], text, "M is symmetric");
        assert_eq!(CART_POLE.mass_matrix_entry_text(i, j), Some(text));
        assert_eq!(CART_POLE.mass_matrix_entry_text(j, i), Some(text));
    }
    for (i, text) in forcing {
        assert_eq!(CartPole::FORCING_TEXT[i], text);
        assert_eq!(CART_POLE.forcing_entry_text(i), Some(text));
    }
    assert_eq!(CartPole::MASS_MATRIX_TEXT[0][0], "mc + mp");
    assert_eq!(CartPole::MASS_MATRIX_TEXT[0][1], "mp*l*cos(theta)");
    assert_eq!(CartPole::FORCING_TEXT[1], "-mp*l*g*sin(theta)");
    // Out of range.
    assert_eq!(CART_POLE.mass_matrix_entry_text(2, 0), None);
    assert_eq!(CART_POLE.mass_matrix_entry_text(0, 2), None);
    assert_eq!(CART_POLE.forcing_entry_text(2), None);
}

/// A hand-written system: no derived text.
struct HandWritten;

impl System<1, 0> for HandWritten {
    const COORDINATES: [&'static str; 1] = ["x"];
    const INPUTS: [&'static str; 0] = [];
    fn mass_matrix(&self, _: f64, _: &Vector1<f64>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(1.0)
    }
    fn forcing(
        &self,
        _: f64,
        q: &Vector1<f64>,
        _: &Vector1<f64>,
        _: &SVector<f64, 0>,
    ) -> Vector1<f64> {
        -q
    }
    fn kinetic_energy(&self, _: f64, _: &Vector1<f64>, v: &Vector1<f64>) -> f64 {
        0.5 * v[0] * v[0]
    }
    fn potential_energy(&self, _: f64, q: &Vector1<f64>) -> f64 {
        0.5 * q[0] * q[0]
    }
    fn generalized_forces(
        &self,
        _: f64,
        _: &Vector1<f64>,
        _: &Vector1<f64>,
        _: &SVector<f64, 0>,
    ) -> Vector1<f64> {
        Vector1::zeros()
    }
    fn momenta(&self, _: f64, _: &Vector1<f64>, v: &Vector1<f64>) -> Vector1<f64> {
        *v
    }
}

#[test]
fn hand_written_systems_have_no_entry_text() {
    assert_eq!(HandWritten.mass_matrix_entry_text(0, 0), None);
    assert_eq!(HandWritten.forcing_entry_text(0), None);
}

/// A double pendulum without inputs, with and without symbolic Jacobians.
macro_rules! double_pendulum {
    ($name:ident $(, $jacobians:ident)?) => {
        #[lagrangian(
            coordinates(a, b),
            let p1 = [l * a.sin(), -l * a.cos(), 0.0],
            let p2 = p1 + [l * b.sin(), -l * b.cos(), 0.0],
            kinetic = 0.5 * m * (dt(p1).norm_squared() + dt(p2).norm_squared()),
            potential = m * g * (p1[1] + p2[1]),
            $($jacobians,)?
        )]
        pub struct $name {
            pub m: f64,
            pub l: f64,
            pub g: f64,
        }
    };
}

double_pendulum!(Plain);
double_pendulum!(Symbolic, jacobians);

#[test]
fn without_inputs_the_inherent_methods_take_no_u() {
    let (q, v) = (Vector2::new(0.3, -0.7), Vector2::new(1.1, 0.4));
    let u = SVector::<f64, 0>::zeros();
    let (t, plain, symbolic) = (
        0.5,
        Plain {
            m: 1.5,
            l: 0.75,
            g: 9.81,
        },
        Symbolic {
            m: 1.5,
            l: 0.75,
            g: 9.81,
        },
    );
    // The inherent methods without `u` give what the trait gives with the
    // zero-length input, to the bit.
    assert_eq!(
        plain.forcing(t, &q, &v),
        System::forcing(&plain, t, &q, &v, &u)
    );
    assert_eq!(
        plain.mass_matrix_and_forcing(t, &q, &v),
        System::mass_matrix_and_forcing(&plain, t, &q, &v, &u)
    );
    assert_eq!(
        plain.generalized_forces(t, &q, &v),
        System::generalized_forces(&plain, t, &q, &v, &u)
    );
    assert_eq!(
        plain.accelerations(t, &q, &v),
        System::accelerations(&plain, t, &q, &v, &u)
    );
    assert_eq!(
        plain.jacobians(t, &q, &v),
        System::jacobians(&plain, t, &q, &v, &u)
    );
    // With `jacobians`: the symbolic ones, the same through the trait.
    let (fq, fv, fu) = symbolic.forcing_jacobians(t, &q, &v);
    let j = symbolic.jacobians(t, &q, &v);
    assert_eq!((j.forcing_q, j.forcing_v, j.forcing_u), (fq, fv, fu));
    assert_eq!(j, System::jacobians(&symbolic, t, &q, &v, &u));
    assert_eq!(symbolic.forcing(t, &q, &v), plain.forcing(t, &q, &v));
    // Against the finite differences of the plain system.
    let fd = plain.jacobians(t, &q, &v);
    let scale = j.forcing_q.abs().max().max(j.forcing_v.abs().max());
    assert!((j.forcing_q - fd.forcing_q).abs().max() < 1e-6 * scale);
    assert!((j.forcing_v - fd.forcing_v).abs().max() < 1e-6 * scale);
}
