//! Random scalar expressions: trees of constants, parameters, coordinates,
//! time, velocities and inputs, as Rust tokens and evaluated over any dual
//! number type.

use super::*;

/// A scalar expression tree. `Param(i)` is the ith struct field.
#[derive(Debug, Clone)]
pub(crate) enum E {
    Const(f64),
    Param(usize),
    Coord(usize),
    /// `dt(q_i)`, only in `forces`.
    Vel(usize),
    Input(usize),
    Time,
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    Neg(Box<E>),
    /// Printed as the method `x.sin()`.
    Sin(Box<E>),
    /// Printed as the call `cos(x)`.
    Cos(Box<E>),
    Atan(Box<E>),
    Powi(Box<E>, i32),
    /// `(1 + x²).sqrt()`.
    Hypot1(Box<E>),
    /// `(1 + x·x).recip()`.
    Lorentz(Box<E>),
    Tanh(Box<E>),
    /// `a / (1 + b²)`.
    Quot(Box<E>, Box<E>),
}

pub(crate) fn bx(e: E) -> Box<E> {
    Box::new(e)
}

/// The leaves a tree may use.
pub(crate) fn leaf(
    n: usize,
    params: usize,
    time: bool,
    vel: bool,
    inputs: usize,
) -> BoxedStrategy<E> {
    let mut arms: Vec<(u32, BoxedStrategy<E>)> = vec![
        (
            2,
            (-16i32..=16)
                .prop_map(|k| E::Const(f64::from(k) / 8.0))
                .boxed(),
        ),
        (2, (0..params).prop_map(E::Param).boxed()),
        (4, (0..n).prop_map(E::Coord).boxed()),
    ];
    if time {
        arms.push((1, Just(E::Time).boxed()));
    }
    if vel {
        arms.push((2, (0..n).prop_map(E::Vel).boxed()));
    }
    if inputs > 0 {
        arms.push((2, (0..inputs).prop_map(E::Input).boxed()));
    }
    Union::new_weighted(arms).boxed()
}

/// Random trees over `leaf`, nested up to [`DEPTH`] levels.
pub(crate) fn expr(leaf: BoxedStrategy<E>) -> BoxedStrategy<E> {
    leaf.prop_recursive(DEPTH, 24, 2, |inner| {
        let b = || inner.clone();
        prop_oneof![
            3 => (b(), b()).prop_map(|(x, y)| E::Add(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Sub(bx(x), bx(y))),
            3 => (b(), b()).prop_map(|(x, y)| E::Mul(bx(x), bx(y))),
            1 => b().prop_map(|x| E::Neg(bx(x))),
            3 => b().prop_map(|x| E::Sin(bx(x))),
            3 => b().prop_map(|x| E::Cos(bx(x))),
            1 => b().prop_map(|x| E::Atan(bx(x))),
            2 => (b(), 2i32..=3).prop_map(|(x, k)| E::Powi(bx(x), k)),
            1 => b().prop_map(|x| E::Hypot1(bx(x))),
            1 => b().prop_map(|x| E::Lorentz(bx(x))),
            1 => b().prop_map(|x| E::Tanh(bx(x))),
            1 => (b(), b()).prop_map(|(x, y)| E::Quot(bx(x), bx(y))),
        ]
    })
    .prop_map(tame)
    .boxed()
}

/// Largest |argument| of `sin`, `cos` and `tanh` before [`tame`] puts an
/// `atan` in between.
pub(crate) const ARG_LIMIT: f64 = 4.0;

/// An upper bound of |e| over the sampled box: |q| ≤ 1.5, |q̇|, |u|, |t|,
/// parameters and constants ≤ 2.
pub(crate) fn bound(e: &E) -> f64 {
    match e {
        E::Coord(_) => 1.5,
        E::Const(_) | E::Param(_) | E::Vel(_) | E::Input(_) | E::Time => 2.0,
        E::Add(a, b) | E::Sub(a, b) => bound(a) + bound(b),
        E::Mul(a, b) => bound(a) * bound(b),
        E::Neg(a) | E::Quot(a, _) => bound(a),
        E::Sin(_) | E::Cos(_) | E::Tanh(_) | E::Lorentz(_) => 1.0,
        E::Atan(_) => std::f64::consts::FRAC_PI_2,
        E::Powi(a, k) => bound(a).powi(*k),
        E::Hypot1(a) => (1.0 + bound(a).powi(2)).sqrt(),
    }
}

/// Replaces `f(x)` by `f(atan(x))` for f = sin, cos, tanh where |x| may
/// exceed [`ARG_LIMIT`]. `cos` of a large polynomial is ill-conditioned: its
/// rounding error is relative to |x|, not to the terms the scales of the
/// comparison sum (so it would only blur them), and such arguments say
/// nothing more about the engine. Nested powers and products stay as large
/// as they come.
pub(crate) fn tame(e: E) -> E {
    let t = |a: Box<E>| bx(tame(*a));
    let arg = |a: Box<E>| {
        let a = tame(*a);
        if bound(&a) > ARG_LIMIT {
            bx(E::Atan(bx(a)))
        } else {
            bx(a)
        }
    };
    match e {
        E::Const(_) | E::Param(_) | E::Coord(_) | E::Vel(_) | E::Input(_) | E::Time => e,
        E::Add(a, b) => E::Add(t(a), t(b)),
        E::Sub(a, b) => E::Sub(t(a), t(b)),
        E::Mul(a, b) => E::Mul(t(a), t(b)),
        E::Quot(a, b) => E::Quot(t(a), t(b)),
        E::Neg(a) => E::Neg(t(a)),
        E::Atan(a) => E::Atan(t(a)),
        E::Powi(a, k) => E::Powi(t(a), k),
        E::Hypot1(a) => E::Hypot1(t(a)),
        E::Lorentz(a) => E::Lorentz(t(a)),
        E::Sin(a) => E::Sin(arg(a)),
        E::Cos(a) => E::Cos(arg(a)),
        E::Tanh(a) => E::Tanh(arg(a)),
    }
}

/// The tree in the declaration language.
pub(crate) fn tokens(e: &E, names: &[String]) -> TokenStream {
    let t = |a: &E| tokens(a, names);
    match e {
        E::Const(c) => {
            let lit = Literal::f64_unsuffixed(c.abs());
            if *c < 0.0 {
                quote!((-#lit))
            } else {
                quote!(#lit)
            }
        }
        E::Param(i) => {
            let p = format_ident!("{}", names[*i]);
            quote!(#p)
        }
        E::Coord(i) => {
            let q = format_ident!("q{i}");
            quote!(#q)
        }
        E::Vel(i) => {
            let q = format_ident!("q{i}");
            quote!(dt(#q))
        }
        E::Input(i) => {
            let u = format_ident!("u{i}");
            quote!(#u)
        }
        E::Time => quote!(t),
        E::Add(a, b) => {
            let (a, b) = (t(a), t(b));
            quote!((#a + #b))
        }
        E::Sub(a, b) => {
            let (a, b) = (t(a), t(b));
            quote!((#a - #b))
        }
        E::Mul(a, b) => {
            let (a, b) = (t(a), t(b));
            quote!((#a * #b))
        }
        E::Neg(a) => {
            let a = t(a);
            quote!((-#a))
        }
        E::Sin(a) => {
            let a = t(a);
            quote!((#a).sin())
        }
        E::Cos(a) => {
            let a = t(a);
            quote!(cos(#a))
        }
        E::Atan(a) => {
            let a = t(a);
            quote!((#a).atan())
        }
        E::Powi(a, k) => {
            let a = t(a);
            let k = Literal::i32_unsuffixed(*k);
            quote!((#a).powi(#k))
        }
        E::Hypot1(a) => {
            let a = t(a);
            quote!((1.0 + (#a).powi(2)).sqrt())
        }
        E::Lorentz(a) => {
            let a = t(a);
            quote!((1.0 + #a * #a).recip())
        }
        E::Tanh(a) => {
            let a = t(a);
            quote!(tanh(#a))
        }
        E::Quot(a, b) => {
            let (a, b) = (t(a), t(b));
            quote!((#a / (1.0 + (#b).powi(2))))
        }
    }
}

/// Values of the symbols, over any scalar type.
pub(crate) struct Env<'a, D> {
    pub(crate) p: &'a [f64],
    pub(crate) q: &'a [D],
    pub(crate) qd: &'a [D],
    pub(crate) u: &'a [f64],
    pub(crate) t: D,
}

pub(crate) fn eval<D: DualNum<f64> + Copy>(e: &E, env: &Env<D>) -> D {
    let v = |a: &E| eval(a, env);
    match e {
        E::Const(c) => D::from(*c),
        E::Param(i) => D::from(env.p[*i]),
        E::Coord(i) => env.q[*i],
        E::Vel(i) => env.qd[*i],
        E::Input(i) => D::from(env.u[*i]),
        E::Time => env.t,
        E::Add(a, b) => v(a) + v(b),
        E::Sub(a, b) => v(a) - v(b),
        E::Mul(a, b) => v(a) * v(b),
        E::Neg(a) => -v(a),
        E::Sin(a) => v(a).sin(),
        E::Cos(a) => v(a).cos(),
        E::Atan(a) => v(a).atan(),
        E::Powi(a, k) => v(a).powi(*k),
        E::Hypot1(a) => {
            let x = v(a);
            (x * x + 1.0).sqrt()
        }
        E::Lorentz(a) => {
            let x = v(a);
            (x * x + 1.0).recip()
        }
        E::Tanh(a) => v(a).tanh(),
        E::Quot(a, b) => {
            let y = v(b);
            v(a) / (y * y + 1.0)
        }
    }
}

/// A first-order rounding magnitude of the tree at a point: the computed
/// value is within about `u · mag` of the exact one (`u` the unit roundoff,
/// up to a small factor per operation).
pub(crate) fn mag(e: &E, env: &Env<f64>) -> f64 {
    let m = |a: &E| mag(a, env);
    let v = |a: &E| eval(a, env);
    match e {
        E::Const(_) | E::Param(_) | E::Coord(_) | E::Vel(_) | E::Input(_) | E::Time => {
            eval(e, env).abs()
        }
        E::Add(a, b) | E::Sub(a, b) => m(a) + m(b),
        E::Mul(a, b) => m(a) * m(b),
        E::Neg(a) => m(a),
        E::Sin(a) => {
            let x = v(a);
            x.sin().abs() + x.cos().abs() * m(a)
        }
        E::Cos(a) => {
            let x = v(a);
            x.cos().abs() + x.sin().abs() * m(a)
        }
        E::Atan(a) => {
            let x = v(a);
            x.atan().abs() + m(a) / (1.0 + x * x)
        }
        E::Powi(a, k) => {
            let x = v(a);
            x.powi(*k).abs() + f64::from(*k) * x.abs().powi(k - 1) * m(a)
        }
        E::Hypot1(a) => {
            let x = v(a);
            (1.0 + x * x).sqrt() + x.abs() / (1.0 + x * x).sqrt() * m(a)
        }
        E::Lorentz(a) => {
            let x = v(a);
            1.0 / (1.0 + x * x) + 2.0 * x.abs() / (1.0 + x * x).powi(2) * m(a)
        }
        E::Tanh(a) => {
            let x = v(a);
            x.tanh().abs() + (1.0 - x.tanh().powi(2)) * m(a)
        }
        E::Quot(a, b) => {
            let (x, y) = (v(a), v(b));
            let d = 1.0 + y * y;
            m(a) / d + x.abs() * 2.0 * y.abs() / (d * d) * m(b)
        }
    }
}
