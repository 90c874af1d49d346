//! Random expression trees: a plain recursive enum, built into a [`Graph`]
//! and evaluated directly (without the graph's simplifications).

use super::*;

/// An expression tree, evaluated without any simplification.
#[derive(Debug, Clone)]
pub(crate) enum E {
    Num(f64),
    Sym(Sym),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    Div(Box<E>, Box<E>),
    Neg(Box<E>),
    Powi(Box<E>, i32),
    /// `base.powf(exponent)` for a constant exponent.
    Powf(Box<E>, f64),
    F(Func, Box<E>),
    /// `atan2(y, x)`.
    Atan2(Box<E>, Box<E>),
}

pub(crate) fn bx(e: E) -> Box<E> {
    Box::new(e)
}

/// `1 + a²`, a positive argument for `ln`, `sqrt` and `powf`.
pub(crate) fn one_plus_square(a: E) -> E {
    E::Add(bx(E::Num(1.0)), bx(E::Powi(bx(a), 2)))
}

/// `f(a)` with the argument moved into the domain of `f` where needed.
pub(crate) fn wrap_func(f: Func, a: E) -> E {
    match f {
        Func::Ln | Func::Sqrt => E::F(f, bx(one_plus_square(a))),
        Func::Asin | Func::Acos => {
            E::F(f, bx(E::Mul(bx(E::Num(0.9)), bx(E::F(Func::Tanh, bx(a))))))
        }
        _ => E::F(f, bx(a)),
    }
}

/// The symbols trees use, in the order of a point's coordinates.
pub(crate) const SYMS: [Sym; 9] = [
    Sym::Coord(0),
    Sym::Coord(1),
    Sym::Coord(2),
    Sym::Vel(0),
    Sym::Vel(1),
    Sym::Vel(2),
    Sym::Param(0),
    Sym::Param(1),
    Sym::Time,
];

pub(crate) fn idx(s: Sym) -> usize {
    SYMS.iter()
        .position(|&x| x == s)
        .unwrap_or_else(|| panic!("symbol {s:?} not used by the trees"))
}

pub(crate) type Point = [f64; 9];

pub(crate) fn point() -> impl Strategy<Value = Point> {
    prop::array::uniform9(-2.0f64..2.0)
}

pub(crate) fn sym() -> impl Strategy<Value = Sym> {
    prop::sample::select(SYMS.to_vec())
}

pub(crate) fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        // 0 and ±1 exercise the identities of the constructors.
        2 => (-2i32..=3).prop_map(f64::from),
        3 => -3.0f64..3.0,
    ]
}

pub(crate) fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![0.5, -0.5, 1.5, 2.0, -1.0, 3.0]),
        -2.5f64..2.5,
    ]
}

/// Random trees of the given recursion depth over all of [`SYMS`].
pub(crate) fn expr(depth: u32) -> BoxedStrategy<E> {
    let leaf = prop_oneof![
        1 => num().prop_map(E::Num),
        2 => sym().prop_map(E::Sym),
    ];
    leaf.prop_recursive(depth, 64, 1, |inner| {
        let b = || inner.clone();
        prop_oneof![
            3 => (b(), b()).prop_map(|(x, y)| E::Add(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Sub(bx(x), bx(y))),
            3 => (b(), b()).prop_map(|(x, y)| E::Mul(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Div(bx(x), bx(y))),
            1 => b().prop_map(|x| E::Neg(bx(x))),
            2 => (b(), -3i32..=3).prop_map(|(x, n)| E::Powi(bx(x), n)),
            1 => (b(), exponent()).prop_map(|(x, p)| E::Powf(bx(one_plus_square(x)), p)),
            4 => (b(), prop::sample::select(Func::ALL.to_vec()))
                .prop_map(|(x, f)| wrap_func(f, x)),
            1 => (b(), b()).prop_map(|(x, y)| E::Atan2(bx(x), bx(y))),
        ]
    })
    .boxed()
}

/// Builds the tree into the graph with the canonicalizing constructors.
pub(crate) fn build(g: &mut Graph, e: &E) -> Id {
    match e {
        E::Num(x) => g.constant(*x),
        E::Sym(s) => g.sym(*s),
        E::Add(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.add(a, b)
        }
        E::Sub(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.sub(a, b)
        }
        E::Mul(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.mul(a, b)
        }
        E::Div(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.div(a, b)
        }
        E::Neg(a) => {
            let a = build(g, a);
            g.neg(a)
        }
        E::Powi(a, n) => {
            let a = build(g, a);
            g.powi(a, i64::from(*n))
        }
        E::Powf(a, p) => {
            let a = build(g, a);
            let p = g.constant(*p);
            g.pow(a, p)
        }
        E::F(f, a) => {
            let a = build(g, a);
            g.func(*f, a)
        }
        E::Atan2(y, x) => {
            let (y, x) = (build(g, y), build(g, x));
            g.atan2(y, x)
        }
    }
}

/// Evaluates the tree as written, in any scalar type.
pub(crate) fn eval<S: Scalar>(e: &E, env: &dyn Fn(Sym) -> S) -> S {
    match e {
        E::Num(x) => S::cst(*x),
        E::Sym(s) => env(*s),
        E::Add(a, b) => eval(a, env).add(eval(b, env)),
        E::Sub(a, b) => eval(a, env).sub(eval(b, env)),
        E::Mul(a, b) => eval(a, env).mul(eval(b, env)),
        E::Div(a, b) => eval(a, env).div(eval(b, env)),
        E::Neg(a) => eval(a, env).neg(),
        E::Powi(a, n) => eval(a, env).powi(*n),
        E::Powf(a, p) => eval(a, env).pow(S::cst(*p)),
        E::F(f, a) => eval(a, env).func(*f),
        E::Atan2(y, x) => eval(y, env).atan2(eval(x, env)),
    }
}

/// Evaluates a graph node with the same operations, in the same order, as
/// `Graph::eval_all`, in any scalar type (for the error bound of the graph).
pub(crate) fn eval_graph<S: Scalar>(g: &Graph, root: Id, env: &dyn Fn(Sym) -> S) -> S {
    let mut val: Vec<Option<S>> = vec![None; root.0 as usize + 1];
    let get = |val: &[Option<S>], id: &Id| val[id.0 as usize].expect("child before parent");
    for id in g.reachable(&[root]) {
        let x = match g.node(id) {
            Node::Const(c) => S::cst(c.get()),
            Node::Sym(s) => env(*s),
            Node::Add(c, terms) => terms.iter().fold(S::cst(c.get()), |acc, (t, k)| {
                acc.add(S::cst(k.get()).mul(get(&val, t)))
            }),
            Node::Mul(factors) => factors
                .iter()
                .fold(S::cst(1.0), |acc, (f, e)| acc.mul(get(&val, f).powi(*e))),
            Node::Pow(a, b) => get(&val, a).pow(get(&val, b)),
            Node::Func(f, a) => get(&val, a).func(*f),
            Node::Atan2(y, x) => get(&val, y).atan2(get(&val, x)),
        };
        val[id.0 as usize] = Some(x);
    }
    get(&val, &root)
}
