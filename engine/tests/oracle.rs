//! The whole expansion against automatic differentiation, over random systems.
//!
//! Each case is a random declaration, run through [`Derived::new`] as the
//! attribute macro would run it (tokens in, graph out, no rustc), whose M, f,
//! Q, T and V are evaluated at random states and compared with the same
//! quantities computed from T and V alone by forward-mode automatic
//! differentiation with `num-dual`, which knows nothing of the engine:
//!
//! - M = ∂²T/∂q̇²;
//! - f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t, with L = T − V.
//!
//! The q̈ of the solve `accelerations` writes out (`solve.rs`, run on the
//! engine's M and f) must solve the oracle's M q̈ = f to a residual bound
//! stated where it is checked; a 1e-8 relative error in one component of q̈
//! fails it.
//!
//! # What is generated
//!
//! 1 to 4 coordinates `q0..`, 0 to 2 inputs `u0..`, and scalar `f64` fields
//! (the parameters, `Sym::Param` in field order): a mass `m_b` per body, a
//! stiffness `k_i` per coordinate, an inertia `j_r` per rotor and 1 to 3 free
//! constants `c_k`. Scalar expressions are random trees ([`E`]) of constants,
//! parameters, coordinates and (in half of the systems) time, with `+ − ×`,
//! negation, `sin`, `cos`, `tanh`, `atan`, `powi(2 | 3)`, `sqrt(1 + x²)`,
//! `1/(1 + x²)` and `a/(1 + b²)`, nested up to five levels (see [`tame`] for
//! the one rewrite applied to them). A system has
//!
//! - 1 to 3 bodies, each `let p_b = [x, y, z]` of such trees, or
//!   `p_{b−1} + [x, y, z]` (a chain);
//! - `kinetic = Σ ½ m_b |dt(p_b)|² + Σ ½ k_i q̇ᵢ² + Σ ½ j_r (1 + w_r²) dt(s_r)²
//!   (+ a(q, t) q̇ᵢ)`: every quadratic part is positive semi-definite and the
//!   `k_i` (≥ 0.05) make M positive definite; the optional term linear in q̇
//!   is gyroscopic (it contributes to f, not to M);
//! - `potential =` a random tree;
//! - no forces, `forces = [..]` of trees that also read the velocities
//!   `dt(qᵢ)` and the inputs, or `power = Σ Qᵢ dt(qᵢ)` with Qᵢ of q, t and the
//!   inputs;
//! - optionally `dissipation = ½ (Σ aᵢ(q, t) dt(qᵢ))²`.
//!
//! # The oracle
//!
//! T and V are written once, generically over a `DualNum<f64>` scalar, from
//! the trees. The body velocities dt(p_b) = (∂p_b/∂q) q̇ + ∂p_b/∂t come from
//! one dual number per coordinate, qⱼ + ε q̇ⱼ and t + ε, nested inside
//! hyper-dual numbers (`Dual<HyperDual64, f64>`); a hyper-dual evaluation with
//! its two directions on the stacked variables z = (q, q̇, t) gives one second
//! partial ∂²/∂z_a∂z_b and the gradient along z_a. M needs the pairs
//! (q̇ᵢ, q̇ⱼ), j ≥ i; f the pairs (qⱼ, q̇ᵢ) and (t, q̇ᵢ). Q is the force trees
//! evaluated directly, minus ∂D/∂q̇ᵢ by a dual number.
//!
//! # Tolerance
//!
//! Both sides are double-precision evaluations of the same exact quantity at
//! the same inputs, so they differ only by rounding, which is relative to the
//! magnitude of the terms summed (not of the result, which may cancel). The
//! check is `|engine − oracle| ≤ 1e-10 · scale`, where `scale` is:
//!
//! - M[i][j]: √(M[i][i] M[j][j]) of the oracle. M is a sum of positive
//!   semi-definite contributions (m_b JᵀJ, k_i, j_r (1 + w²) ∇s∇sᵀ), and by
//!   Cauchy–Schwarz the sum of the magnitudes of all of their [i][j] terms is
//!   at most √(M[i][i] M[j][j]).
//! - f[i]: |Qᵢ| + |∂T/∂qᵢ| + |∂V/∂qᵢ| + Σⱼ |∂²L/∂q̇ᵢ∂qⱼ q̇ⱼ| + |∂²L/∂q̇ᵢ∂t|, the
//!   magnitudes of the terms of the formula above (with the scale of Q below).
//! - Q, T, V: a first-order magnitude of the tree, [`mag`] (sums add the
//!   magnitudes of their operands, products multiply them, a function adds
//!   |f'(x)|·mag(x) to |f(x)|), the usual running error bound divided by the
//!   unit roundoff; T sums the magnitudes of its terms.
//!
//! 1e-10 is about 4.5·10⁵ units of roundoff of that scale: far above the
//! rounding differences of these shallow trees, far below any wrong term. The
//! test prints the worst `|engine − oracle| / scale` it saw: below 1e-14 with
//! the fixed seed, at most 3e-12 over seven more seeds of 3,000 systems
//! each (`ORACLE_SEED`, `ORACLE_SYSTEMS`). The
//! largest ones are the oracle's own cancellations inside the trees, which
//! the scales above do not see: `((q0 + q2) − q0) − sin(q2)` at small q2 is
//! evaluated as written by the oracle, while the engine has simplified it to
//! `q2 − sin(q2)`. (Large arguments of `sin`, `cos` and `tanh`, the other
//! source, are kept out by [`tame`].)
//!
//! Every generated declaration is valid, so an engine error is a failure of
//! the case, not a skip; the test counts systems, states and rejections, and
//! proptest shrinks any failing system. The run uses a fixed RNG seed:
//! 1,000 systems of 8 states each, a few seconds.

use std::cell::RefCell;

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Id, Sym};
use num_dual::{Dual, Dual64, DualNum, HyperDual64};
use proc_macro2::{Literal, TokenStream};
use proptest::prelude::*;
use proptest::strategy::Union;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use quote::{format_ident, quote};

/// Relative tolerance on every compared quantity (see the module docs).
const TOL: f64 = 1e-10;
/// Random systems per run (`ORACLE_SYSTEMS` overrides it, for long runs).
const SYSTEMS: u32 = 1000;
/// The RNG seed (`ORACLE_SEED` overrides it).
const SEED: u64 = 0x5ac1e;
/// Random states (with fresh parameter values) per system.
const STATES: usize = 8;
/// Recursion depth of the random trees.
const DEPTH: u32 = 5;

// ---------------------------------------------------------------------------
// Random scalar expressions
// ---------------------------------------------------------------------------

/// A scalar expression tree. `Param(i)` is the ith struct field.
#[derive(Debug, Clone)]
enum E {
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

fn bx(e: E) -> Box<E> {
    Box::new(e)
}

/// The leaves a tree may use.
fn leaf(n: usize, params: usize, time: bool, vel: bool, inputs: usize) -> BoxedStrategy<E> {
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
fn expr(leaf: BoxedStrategy<E>) -> BoxedStrategy<E> {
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
const ARG_LIMIT: f64 = 4.0;

/// An upper bound of |e| over the sampled box: |q| ≤ 1.5, |q̇|, |u|, |t|,
/// parameters and constants ≤ 2.
fn bound(e: &E) -> f64 {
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
fn tame(e: E) -> E {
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
fn tokens(e: &E, names: &[String]) -> TokenStream {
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
struct Env<'a, D> {
    p: &'a [f64],
    q: &'a [D],
    qd: &'a [D],
    u: &'a [f64],
    t: D,
}

fn eval<D: DualNum<f64> + Copy>(e: &E, env: &Env<D>) -> D {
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
fn mag(e: &E, env: &Env<f64>) -> f64 {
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

// ---------------------------------------------------------------------------
// Random systems
// ---------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Body {
    /// Position relative to the previous body's (`p_{b-1} + [..]`).
    chained: bool,
    offset: [E; 3],
}

/// `½ j (1 + w²) dt(s)²`: a rotation by the angle `s(q, t)` with a
/// configuration-dependent inertia.
#[derive(Debug, Clone)]
struct Rotor {
    weight: E,
    angle: E,
}

#[derive(Debug, Clone)]
enum Forces {
    None,
    /// `forces = [..]`, trees of q, q̇, u and t.
    Direct(Vec<E>),
    /// `power = Σ Qᵢ dt(qᵢ)`, Qᵢ trees of q, u and t.
    Power(Vec<E>),
}

#[derive(Debug, Clone)]
struct System {
    n: usize,
    inputs: usize,
    bodies: Vec<Body>,
    rotors: Vec<Rotor>,
    /// `free` more parameters `c0..`.
    free: usize,
    /// `a(q, t) dt(q_i)` in T.
    gyro: Option<(E, usize)>,
    potential: E,
    forces: Forces,
    /// `½ (Σ aᵢ dt(qᵢ))²`.
    dissipation: Option<Vec<E>>,
}

impl System {
    /// Field names, in order: `m_b`, `k_i`, `j_r`, `c_k`.
    fn names(&self) -> Vec<String> {
        let m = (0..self.bodies.len()).map(|b| format!("m{b}"));
        let k = (0..self.n).map(|i| format!("k{i}"));
        let j = (0..self.rotors.len()).map(|r| format!("j{r}"));
        let c = (0..self.free).map(|i| format!("c{i}"));
        m.chain(k).chain(j).chain(c).collect()
    }
    fn mass(&self, b: usize) -> usize {
        b
    }
    fn stiffness(&self, i: usize) -> usize {
        self.bodies.len() + i
    }
    fn inertia(&self, r: usize) -> usize {
        self.bodies.len() + self.n + r
    }
    fn params(&self) -> usize {
        self.bodies.len() + self.n + self.rotors.len() + self.free
    }
}

#[derive(Debug, Clone)]
struct State {
    p: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    t: f64,
}

impl State {
    fn env(&self) -> Env<'_, f64> {
        Env {
            p: &self.p,
            q: &self.q,
            qd: &self.qd,
            u: &self.u,
            t: self.t,
        }
    }
}

fn state(
    n: usize,
    bodies: usize,
    rotors: usize,
    free: usize,
    inputs: usize,
) -> impl Strategy<Value = State> {
    let positive = |k: usize, lo: f64, hi: f64| prop::collection::vec(lo..hi, k);
    (
        positive(bodies, 0.5, 2.0),
        positive(n, 0.05, 1.0),
        positive(rotors, 0.1, 1.0),
        prop::collection::vec(-2.0f64..2.0, free),
        prop::collection::vec(-1.5f64..1.5, n),
        prop::collection::vec(-2.0f64..2.0, n),
        prop::collection::vec(-2.0f64..2.0, inputs),
        -2.0f64..2.0,
    )
        .prop_map(|(m, k, j, c, q, qd, u, t)| State {
            p: m.into_iter().chain(k).chain(j).chain(c).collect(),
            q,
            qd,
            u,
            t,
        })
}

fn system() -> impl Strategy<Value = (System, Vec<State>)> {
    (
        1..=4usize,
        1..=3usize,
        0..=2usize,
        0..=2usize,
        1..=3usize,
        any::<bool>(),
        0..3u8,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_flat_map(|(n, nb, inputs, nr, free, time, fmode, diss, gyro)| {
            let np = nb + n + nr + free;
            let geo = || expr(leaf(n, np, time, false, 0));
            let force = expr(leaf(n, np, time, true, inputs));
            let power = expr(leaf(n, np, time, false, inputs));
            let bodies = prop::collection::vec(
                (any::<bool>(), [geo(), geo(), geo()])
                    .prop_map(|(chained, offset)| Body { chained, offset }),
                nb,
            );
            let rotors = prop::collection::vec(
                (geo(), geo()).prop_map(|(weight, angle)| Rotor { weight, angle }),
                nr,
            );
            let gyro = if gyro {
                (geo(), 0..n).prop_map(Some).boxed()
            } else {
                Just(None).boxed()
            };
            let forces = match fmode {
                0 => Just(Forces::None).boxed(),
                1 => prop::collection::vec(force, n)
                    .prop_map(Forces::Direct)
                    .boxed(),
                _ => prop::collection::vec(power, n)
                    .prop_map(Forces::Power)
                    .boxed(),
            };
            let dissipation = if diss {
                prop::collection::vec(geo(), n).prop_map(Some).boxed()
            } else {
                Just(None).boxed()
            };
            let states = prop::collection::vec(state(n, nb, nr, free, inputs), STATES);
            (bodies, rotors, gyro, geo(), forces, dissipation, states).prop_map(
                move |(bodies, rotors, gyro, potential, forces, dissipation, states)| {
                    let sys = System {
                        n,
                        inputs,
                        bodies,
                        rotors,
                        free,
                        gyro,
                        potential,
                        forces,
                        dissipation,
                    };
                    (sys, states)
                },
            )
        })
}

/// The attribute and the struct of the system.
fn declaration(sys: &System) -> (TokenStream, TokenStream) {
    let names = sys.names();
    let t = |e: &E| tokens(e, &names);
    let ident = |i: usize| format_ident!("{}", names[i]);
    let q = |i: usize| format_ident!("q{i}");
    let qs = (0..sys.n).map(q);
    let mut attr = quote!(coordinates(#(#qs),*),);
    if sys.inputs > 0 {
        let us = (0..sys.inputs).map(|i| format_ident!("u{i}"));
        // Random forces need not use every input.
        attr.extend(quote!(inputs(#(#us),*), allow(unused_inputs),));
    }
    let mut kinetic = Vec::new();
    for (b, body) in sys.bodies.iter().enumerate() {
        let p = format_ident!("p{b}");
        let [x, y, z] = [t(&body.offset[0]), t(&body.offset[1]), t(&body.offset[2])];
        if body.chained && b > 0 {
            let prev = format_ident!("p{}", b - 1);
            attr.extend(quote!(let #p = #prev + [#x, #y, #z],));
        } else {
            attr.extend(quote!(let #p = [#x, #y, #z],));
        }
        let m = ident(sys.mass(b));
        kinetic.push(quote!(0.5 * #m * dt(#p).norm_squared()));
    }
    for i in 0..sys.n {
        let (k, q) = (ident(sys.stiffness(i)), q(i));
        kinetic.push(quote!(0.5 * #k * dt(#q).powi(2)));
    }
    for (r, rotor) in sys.rotors.iter().enumerate() {
        let (j, w, s) = (ident(sys.inertia(r)), t(&rotor.weight), t(&rotor.angle));
        kinetic.push(quote!(0.5 * #j * (1.0 + (#w).powi(2)) * dt(#s).powi(2)));
    }
    if let Some((a, i)) = &sys.gyro {
        let (a, q) = (t(a), q(*i));
        kinetic.push(quote!(#a * dt(#q)));
    }
    let v = t(&sys.potential);
    attr.extend(quote!(kinetic = #(#kinetic)+*, potential = #v,));
    match &sys.forces {
        Forces::None => {}
        Forces::Direct(f) => {
            let f = f.iter().map(t);
            attr.extend(quote!(forces = [#(#f),*],));
        }
        Forces::Power(f) => {
            let terms = f.iter().enumerate().map(|(i, f)| {
                let (f, q) = (t(f), q(i));
                quote!(#f * dt(#q))
            });
            attr.extend(quote!(power = #(#terms)+*,));
        }
    }
    if let Some(a) = &sys.dissipation {
        let terms = a.iter().enumerate().map(|(i, a)| {
            let (a, q) = (t(a), q(i));
            quote!(#a * dt(#q))
        });
        attr.extend(quote!(dissipation = 0.5 * (#(#terms)+*).powi(2),));
    }
    let fields = names.iter().map(|n| format_ident!("{n}"));
    let item = quote!(pub struct RandomSystem { #(pub #fields: f64),* });
    (attr, item)
}

// ---------------------------------------------------------------------------
// The oracle
// ---------------------------------------------------------------------------

/// The terms of T, and V, at z = (q, q̇, t) over any scalar type.
fn energies<D: DualNum<f64> + Copy>(sys: &System, st: &State, z: &[D]) -> (Vec<D>, D) {
    let n = sys.n;
    let (q, qd, t) = (&z[..n], &z[n..2 * n], z[2 * n]);
    let env = Env {
        p: &st.p,
        q,
        qd,
        u: &st.u,
        t,
    };
    // dt(·) by one more dual number: q + ε q̇, t + ε.
    let moving: Vec<Dual<D, f64>> = (0..n).map(|j| Dual::new(q[j], qd[j])).collect();
    let env_dt = Env {
        p: &st.p,
        q: &moving,
        qd: &[],
        u: &st.u,
        t: Dual::new(t, D::one()),
    };
    let mut terms = Vec::new();
    let mut prev: Option<[Dual<D, f64>; 3]> = None;
    for (b, body) in sys.bodies.iter().enumerate() {
        let mut p = [0, 1, 2].map(|k| eval(&body.offset[k], &env_dt));
        if let (true, Some(pp)) = (body.chained, prev) {
            p = [0, 1, 2].map(|k| pp[k] + p[k]);
        }
        prev = Some(p);
        let v2 = p[0].eps * p[0].eps + p[1].eps * p[1].eps + p[2].eps * p[2].eps;
        terms.push(v2 * (0.5 * st.p[sys.mass(b)]));
    }
    for (i, &v) in qd.iter().enumerate() {
        terms.push(v * v * (0.5 * st.p[sys.stiffness(i)]));
    }
    for (r, rotor) in sys.rotors.iter().enumerate() {
        let w = eval(&rotor.weight, &env);
        let s = eval(&rotor.angle, &env_dt).eps;
        terms.push((w * w + 1.0) * s * s * (0.5 * st.p[sys.inertia(r)]));
    }
    if let Some((a, i)) = &sys.gyro {
        terms.push(eval(a, &env) * qd[*i]);
    }
    (terms, eval(&sys.potential, &env))
}

/// The Rayleigh function at z, over any scalar type.
fn dissipation<D: DualNum<f64> + Copy>(a: &[E], st: &State, z: &[D]) -> D {
    let n = a.len();
    let env = Env {
        p: &st.p,
        q: &z[..n],
        qd: &z[n..2 * n],
        u: &st.u,
        t: z[2 * n],
    };
    let s = a
        .iter()
        .enumerate()
        .fold(D::zero(), |s, (i, a)| s + eval(a, &env) * z[n + i]);
    s * s * 0.5
}

/// What the engine must reproduce at one state, with the scale of each.
struct Expected {
    kinetic: (f64, f64),
    potential: (f64, f64),
    forces: Vec<(f64, f64)>,
    mass: Vec<Vec<(f64, f64)>>,
    forcing: Vec<(f64, f64)>,
}

fn stacked(st: &State) -> Vec<f64> {
    st.q.iter().chain(&st.qd).copied().chain([st.t]).collect()
}

/// T and V as hyper-dual numbers with their two directions on z_a and z_b.
fn second(sys: &System, st: &State, a: usize, b: usize) -> (HyperDual64, HyperDual64) {
    let z: Vec<HyperDual64> = stacked(st)
        .iter()
        .enumerate()
        .map(|(k, &x)| HyperDual64::new(x, f64::from(k == a), f64::from(k == b), 0.0))
        .collect();
    let (terms, v) = energies(sys, st, &z);
    (terms.into_iter().sum(), v)
}

fn oracle(sys: &System, st: &State) -> Expected {
    let n = sys.n;
    let env = st.env();
    let z = stacked(st);

    let (terms, v) = energies(sys, st, &z);
    let kinetic = (
        terms.iter().sum(),
        terms
            .iter()
            .zip(0..)
            .map(|(t, k)| {
                // The gyroscopic term is last; the others are ≥ 0 products.
                match (&sys.gyro, k + 1 == terms.len()) {
                    (Some((a, i)), true) => mag(a, &env) * st.qd[*i].abs(),
                    _ => t.abs(),
                }
            })
            .sum(),
    );
    let potential = (v, mag(&sys.potential, &env));

    // Q, and its scale.
    let mut forces: Vec<(f64, f64)> = match &sys.forces {
        Forces::None => vec![(0.0, 0.0); n],
        Forces::Direct(f) | Forces::Power(f) => {
            f.iter().map(|f| (eval(f, &env), mag(f, &env))).collect()
        }
    };
    if let Some(a) = &sys.dissipation {
        let sum_mag: f64 = a
            .iter()
            .enumerate()
            .map(|(i, a)| mag(a, &env) * st.qd[i].abs())
            .sum();
        for (i, (q, s)) in forces.iter_mut().enumerate() {
            let zd: Vec<Dual64> = z
                .iter()
                .enumerate()
                .map(|(k, &x)| Dual64::new(x, f64::from(k == n + i)))
                .collect();
            *q -= dissipation(a, st, &zd).eps;
            *s += mag(&a[i], &env) * sum_mag;
        }
    }

    // M[i][j] = ∂²T/∂q̇ᵢ∂q̇ⱼ.
    let upper: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (i..n)
                .map(|j| second(sys, st, n + i, n + j).0.eps1eps2)
                .collect()
        })
        .collect();
    let m = |i: usize, j: usize| upper[i.min(j)][i.abs_diff(j)];
    let mass = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (m(i, j), (m(i, i) * m(j, j)).sqrt()))
                .collect()
        })
        .collect();

    // f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t.
    let mut forcing = Vec::with_capacity(n);
    for (i, &(mut value, mut scale)) in forces.iter().enumerate() {
        for j in 0..n {
            let (t, v) = second(sys, st, j, n + i);
            if j == i {
                // The gradient along z_a = qᵢ.
                value += t.eps1 - v.eps1;
                scale += t.eps1.abs() + v.eps1.abs();
            }
            let mixed = (t.eps1eps2 - v.eps1eps2) * st.qd[j];
            value -= mixed;
            scale += mixed.abs();
        }
        let (t, v) = second(sys, st, 2 * n, n + i);
        let mixed = t.eps1eps2 - v.eps1eps2;
        value -= mixed;
        scale += mixed.abs();
        forcing.push((value, scale));
    }

    Expected {
        kinetic,
        potential,
        forces,
        mass,
        forcing,
    }
}

// ---------------------------------------------------------------------------
// The property
// ---------------------------------------------------------------------------

#[derive(Default, Debug)]
struct Stats {
    systems: usize,
    states: usize,
    rejected: usize,
    /// Systems by coordinate count 1..=4.
    by_n: [usize; 4],
    /// Graph nodes of the largest system.
    max_nodes: usize,
    /// Worst `|engine − oracle| / scale` of each quantity.
    worst_mass: f64,
    worst_forcing: f64,
    worst_other: f64,
    /// Worst q̈ residual as a fraction of its bound.
    worst_accel: f64,
}

fn check(
    what: &str,
    got: f64,
    (want, scale): (f64, f64),
    worst: &mut f64,
) -> Result<(), TestCaseError> {
    let err = (got - want).abs();
    // Written so that a NaN anywhere fails.
    let within = err <= TOL * scale;
    if !within {
        return Err(TestCaseError::fail(format!(
            "{what}: engine {got:e}, oracle {want:e}, difference {err:e} > {TOL:e} * scale {scale:e}"
        )));
    }
    if scale > 0.0 {
        *worst = worst.max(err / scale);
    }
    Ok(())
}

fn run_system(sys: &System, states: &[State], stats: &RefCell<Stats>) -> Result<(), TestCaseError> {
    let n = sys.n;
    let (attr, item) = declaration(sys);
    let d = match Derived::new(attr.clone(), item) {
        Ok(d) => d,
        Err(f) => {
            stats.borrow_mut().rejected += 1;
            return Err(TestCaseError::fail(format!(
                "engine rejected a valid declaration: {}\n{attr}",
                f.error
            )));
        }
    };
    let (g, eq) = (&d.graph, &d.equations);
    prop_assert_eq!(eq.mass.len(), n);
    prop_assert_eq!(eq.forcing.len(), n);
    prop_assert_eq!(eq.forces.len(), n);
    for i in 0..n {
        prop_assert_eq!(eq.mass[i].len(), n);
        for j in 0..n {
            prop_assert_eq!(eq.mass[i][j], eq.mass[j][i], "M is not symmetric");
        }
    }
    {
        let mut s = stats.borrow_mut();
        s.systems += 1;
        s.by_n[n - 1] += 1;
        s.max_nodes = s.max_nodes.max(g.len());
    }
    let mut roots: Vec<Id> = eq.mass.iter().flatten().copied().collect();
    roots.extend(&eq.forcing);
    roots.extend(&eq.forces);
    roots.extend([eq.kinetic, eq.potential]);
    for st in states {
        prop_assert_eq!(st.p.len(), sys.params());
        let env = |s: Sym| match s {
            Sym::Param(i) => st.p[i as usize],
            Sym::Coord(i) => st.q[i as usize],
            Sym::Vel(i) => st.qd[i as usize],
            Sym::Input(i) => st.u[i as usize],
            Sym::Time => st.t,
        };
        let all = g.eval_all(&roots, &env);
        let at = |id: Id| all[id.0 as usize];
        let want = oracle(sys, st);
        let mut s = stats.borrow_mut();
        let s = &mut *s;
        s.states += 1;
        let ctx = |q: &str| format!("{q} at {st:?}\n{attr}");
        check(&ctx("T"), at(eq.kinetic), want.kinetic, &mut s.worst_other)?;
        check(
            &ctx("V"),
            at(eq.potential),
            want.potential,
            &mut s.worst_other,
        )?;
        for i in 0..n {
            check(
                &ctx(&format!("Q[{i}]")),
                at(eq.forces[i]),
                want.forces[i],
                &mut s.worst_other,
            )?;
            for j in 0..n {
                check(
                    &ctx(&format!("M[{i}][{j}]")),
                    at(eq.mass[i][j]),
                    want.mass[i][j],
                    &mut s.worst_mass,
                )?;
            }
            check(
                &ctx(&format!("f[{i}]")),
                at(eq.forcing[i]),
                want.forcing[i],
                &mut s.worst_forcing,
            )?;
        }
        // q̈ by the solve `accelerations` writes out, from the engine's M and
        // f (a structurally zero entry read would be NaN and fail), solves
        // the oracle's M q̈ = f: row i's residual is within TOL of the
        // oracle's scales (M and f agree to that) plus 1e-13 of |M||q̈| + |f|
        // (a backward-stable solve, n ≤ 4), whatever the conditioning.
        let plan = d.solve_plan().expect("n ≤ 4 is always written out");
        let mass = |i: usize, j: usize| {
            let id = eq.mass[i][j];
            if g.is_zero(id) { f64::NAN } else { at(id) }
        };
        let f: Vec<f64> = eq.forcing.iter().map(|&id| at(id)).collect();
        let Ok(a) = plan.eval(&mass, &f) else {
            return Err(TestCaseError::fail(ctx("the written-out solve failed")));
        };
        for i in 0..n {
            let residual =
                (0..n).map(|j| want.mass[i][j].0 * a[j]).sum::<f64>() - want.forcing[i].0;
            let scale =
                (0..n).map(|j| want.mass[i][j].1 * a[j].abs()).sum::<f64>() + want.forcing[i].1;
            let size = (0..n)
                .map(|j| (want.mass[i][j].0 * a[j]).abs())
                .sum::<f64>()
                + want.forcing[i].0.abs();
            let bound = TOL * scale + 1e-13 * size;
            // Written so that a NaN fails.
            let within = residual.abs() <= bound;
            if !within {
                return Err(TestCaseError::fail(ctx(&format!(
                    "q̈ residual of row {i}: {residual:e} > {bound:e} (q̈ = {a:?})"
                ))));
            }
            if bound > 0.0 {
                s.worst_accel = s.worst_accel.max(residual.abs() / bound);
            }
        }
    }
    Ok(())
}

#[test]
fn random_systems_match_automatic_differentiation() {
    let start = std::time::Instant::now();
    let stats = RefCell::new(Stats::default());
    let var = |name: &str| std::env::var(name).ok().and_then(|v| v.parse().ok());
    let seed = var("ORACLE_SEED").unwrap_or(SEED);
    let cases = var("ORACLE_SYSTEMS").map_or(SYSTEMS, |n: u64| n as u32);
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        source_file: Some(file!()),
        ..Config::default()
    });
    let result = runner.run(&system(), |(sys, states)| run_system(&sys, &states, &stats));
    let s = stats.borrow();
    eprintln!(
        "oracle (seed {seed}): {} systems ({:?} with 1..=4 coordinates), {} states, {} rejected, \
         largest graph {} nodes; worst |engine - oracle|/scale: M {:.1e}, f {:.1e}, \
         Q/T/V {:.1e}; worst q̈ residual {:.1e} of its bound; {:.1?}",
        s.systems,
        s.by_n,
        s.states,
        s.rejected,
        s.max_nodes,
        s.worst_mass,
        s.worst_forcing,
        s.worst_other,
        s.worst_accel,
        start.elapsed()
    );
    if let Err(e) = result {
        eprintln!("(the counts above include proptest's shrinking steps)");
        panic!("{e}");
    }
    assert_eq!(s.rejected, 0);
}
