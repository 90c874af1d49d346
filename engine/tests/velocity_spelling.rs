//! A velocity written `x_dot` instead of `dt(x)`: one error, at the first
//! use, with the `dt(...)` to write instead (for an indexed coordinate, the
//! element's), and no follow-on errors from the other uses.

use lagrangian_engine::expand_checked;
use proc_macro2::TokenStream;

/// The messages of a declaration's errors, each with the line and column
/// (1-based) of where it points, in `attr` as written.
fn errors(attr: &str) -> Vec<(String, usize, usize)> {
    let attr: TokenStream = attr.parse().expect("tokens");
    let item: TokenStream = "pub struct S { pub m: f64, pub k: f64, pub l: [f64; 2] }"
        .parse()
        .expect("tokens");
    let Err(f) = expand_checked(attr, item) else {
        panic!("expected an error");
    };
    f.error
        .into_iter()
        .map(|e| {
            let at = e.span().start();
            (e.to_string(), at.line, at.column + 1)
        })
        .collect()
}

#[test]
fn said_once_at_the_first_use() {
    let got = errors(
        "coordinates(x),
         kinetic = 0.5 * m * x_dot * x_dot + 0.1 * x_dot.powi(2),
         potential = 0.5 * k * x * x + x_dot * x_dot,",
    );
    assert_eq!(
        got,
        [(
            "unknown identifier `x_dot`; write the velocity as `dt(x)`, the time derivative of \
             `x` (said once, at the first use of `x_dot`)"
                .to_string(),
            2,
            30
        )]
    );
}

#[test]
fn each_spelling_once_in_declaration_order() {
    let got = errors(
        "coordinates(x, y),
         let v = xdot + y_dot,
         kinetic = 0.5 * m * (v * v + y_dot * y_dot + xdot * xdot),
         potential = k * y,",
    );
    let got: Vec<_> = got
        .iter()
        .map(|(m, l, c)| (m.split(';').next().unwrap(), *l, *c))
        .collect();
    assert_eq!(
        got,
        [
            ("unknown identifier `xdot`", 2, 18),
            ("unknown identifier `y_dot`", 2, 25),
        ]
    );
}

#[test]
fn indexed_coordinates_get_the_element() {
    let decl = |kinetic: &str| {
        format!(
            "const N = 2, coordinates(theta[N]), kinetic = {kinetic}, potential = k * theta[0],"
        )
    };
    let hint = |kinetic: &str| -> Vec<String> {
        errors(&decl(kinetic))
            .into_iter()
            .map(|(m, ..)| {
                let start = m.find("write the velocity as `").expect("a velocity hint") + 23;
                m[start..start + m[start..].find('`').unwrap()].to_string()
            })
            .collect()
    };
    assert_eq!(
        hint("sum(0..N, |i| 0.5 * l[i] * theta_dot[i].powi(2))"),
        ["dt(theta[i])"]
    );
    assert_eq!(
        hint("0.5 * m * (theta_0_dot.powi(2) + theta_1_dot.powi(2) + theta_dot[1 - 1])"),
        ["dt(theta[0])", "dt(theta[1])", "dt(theta[1 - 1])"]
    );
    // The whole vector: `dt(theta)` is a 2-vector, as `theta_dot` is used.
    assert_eq!(hint("0.5 * m * theta_dot.norm_squared()"), ["dt(theta)"]);
}

#[test]
fn the_stand_in_has_the_shape_of_the_derivative() {
    // `p_dot[1]` stands for a 2-vector: `.norm_squared()` of it is no error.
    let got = errors(
        "const N = 2,
         coordinates(theta[N]),
         let p = scan(0..N, [0.0, 0.0], |prev, i| prev + l[i] * [theta[i].sin(), -theta[i].cos()]),
         kinetic = 0.5 * m * p_dot[1].norm_squared() + 0.5 * m * p_dot[0].norm_squared(),
         potential = k * p[1][1],",
    );
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].0.contains("write the velocity as `dt(p[1])`"),
        "{got:#?}"
    );
    assert_eq!((got[0].1, got[0].2), (4, 30));
}

#[test]
fn other_unknown_names_are_not_velocities() {
    // A parameter does not move, `theta_5` does not exist, `z` is not bound:
    // each is a plain unknown identifier, at every use, as any typo.
    let got = errors(
        "const N = 2, coordinates(theta[N]),
         kinetic = 0.5 * m * dt(theta[0]).powi(2) + m_dot + theta_5_dot + z_dot + z_dot,
         potential = k * theta[0],",
    );
    let names: Vec<&str> = got
        .iter()
        .map(|(m, ..)| {
            assert!(m.contains("expected a parameter (struct field)"), "{m}");
            m.split('`').nth(1).unwrap()
        })
        .collect();
    assert_eq!(names, ["m_dot", "theta_5_dot", "z_dot", "z_dot"]);
}
