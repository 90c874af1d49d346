//! The functions and constants a declaration may use, as one table each, and
//! the lowering of a call.
//!
//! Every lookup reads [`BUILTINS`]: whether a name is a function, how many
//! arguments it takes, whether it is smooth, how it lowers, and the list of
//! supported functions in the error for an unknown one. Adding a function is
//! one row here (and, for a new elementary function, a [`Func`] with its
//! derivative rule in `diff.rs`).

use syn::Expr;

use super::loops::integer_literal;
use super::{Lowerer, Value};
use crate::expr::{Func, Id};

/// A function a declaration may call, as `f(x, y)` or as the method
/// `x.f(y)` (the receiver is the first argument).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Builtin {
    /// The name, as written.
    pub name: &'static str,
    /// Number of arguments, a method call's receiver counted; [`VARIADIC`]
    /// for `diag(..)` and `identity(..)`, which check their own.
    pub arity: usize,
    /// Whether the derivation can use it, and how.
    pub kind: Kind,
}

/// Whether the derivation can use a builtin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Differentiable wherever it is defined: lowered to graph nodes as the
    /// [`Lowering`] says, and differentiated through them (the rules of
    /// `diff.rs`), so no derivative is written here.
    Smooth(Lowering),
    /// Not differentiable everywhere (a kink or a jump): rejected, with a
    /// hint at a smooth model.
    NotDifferentiable,
}

/// How a smooth builtin lowers into the graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lowering {
    /// `f(a)`: an elementary function node.
    Func(Func),
    /// `ln(a) / ln(base)`.
    Log {
        /// The logarithm's base.
        base: f64,
    },
    /// `a^(1/3)`.
    Cbrt,
    /// `a^(-1)`; an error for a constant zero.
    Recip,
    /// `a^k` for an integer literal `k`; an error for a negative power of a
    /// constant zero.
    Powi,
    /// `a^b`.
    Powf,
    /// `atan2(y, x)`.
    Atan2,
    /// `sqrt(a² + b²)`.
    Hypot,
    /// `Σ aᵢ·bᵢ` of two vectors of one length.
    Dot,
    /// `Σ aᵢ²`.
    NormSquared,
    /// `sqrt(Σ aᵢ²)`.
    Norm,
    /// The cross product of two 3-vectors.
    Cross,
    /// The time derivative along the motion, `∂/∂t + Σ q̇ᵢ·∂/∂qᵢ`, of a
    /// scalar or a vector that depends on no velocity and no input.
    Dt,
    /// `sum(a..b, |i| body)`: unrolled, see `loops.rs`.
    Sum,
    /// `scan(a..b, init, |prev, i| body)`: unrolled, see `loops.rs`.
    Scan,
    /// `integral(a..b, |s| body)`, `integral(a..b, points = n, |s| body)`:
    /// exact for a polynomial in `s`, else Gauss–Legendre; see
    /// `integral.rs`.
    Integral,
    /// `diff(body, s)`, `diff(body, s, n)`: the derivative along the
    /// variable of an enclosing `integral`.
    Diff,
    /// `diag(a, b, ..)`: the square matrix with that diagonal.
    Diag,
    /// `identity()` (3×3) or `identity(n)`.
    Identity,
    /// `skew(v)`: the matrix `[v]ₓ` with `[v]ₓ u = v × u`.
    Skew,
    /// `outer(u, v)`: u vᵀ.
    Outer,
    /// `m.transpose()`.
    Transpose,
    /// `m.trace()` of a square matrix.
    Trace,
    /// `rot_x(a)`, `rot_y(a)`, `rot_z(a)`: the rotation by `a` about the
    /// axis with that index, carrying its angular velocity ȧ eᵢ.
    Rot(usize),
    /// `rot_axis(k, a)`: Rodrigues' rotation by `a` about the unit vector k.
    RotAxis,
    /// `rot_quat(w, x, y, z)`: the rotation of a unit quaternion.
    RotQuat,
    /// `body_angular_velocity(r)`: ω with `Rᵀ Ṙ = [ω]ₓ`.
    BodyAngularVelocity,
    /// `space_angular_velocity(r)`: ω with `Ṙ Rᵀ = [ω]ₓ`.
    SpaceAngularVelocity,
    /// `rigid_body(m, inertia, rot, p)`: ½ m |ṗ|² + ½ ωᵀ I ω, ω in body axes.
    RigidBody,
}

/// The arity of a builtin that checks its own number of arguments.
pub const VARIADIC: usize = usize::MAX;

/// Shorthand for a smooth row of [`BUILTINS`].
const fn smooth(name: &'static str, arity: usize, lowering: Lowering) -> Builtin {
    Builtin {
        name,
        arity,
        kind: Kind::Smooth(lowering),
    }
}

/// Shorthand for a rejected row of [`BUILTINS`].
const fn not_differentiable(name: &'static str, arity: usize) -> Builtin {
    Builtin {
        name,
        arity,
        kind: Kind::NotDifferentiable,
    }
}

/// Every function a declaration may name, in the order the error for an
/// unknown one lists the supported ones.
pub const BUILTINS: &[Builtin] = &[
    smooth("sin", 1, Lowering::Func(Func::Sin)),
    smooth("cos", 1, Lowering::Func(Func::Cos)),
    smooth("tan", 1, Lowering::Func(Func::Tan)),
    smooth("asin", 1, Lowering::Func(Func::Asin)),
    smooth("acos", 1, Lowering::Func(Func::Acos)),
    smooth("atan", 1, Lowering::Func(Func::Atan)),
    smooth("sinh", 1, Lowering::Func(Func::Sinh)),
    smooth("cosh", 1, Lowering::Func(Func::Cosh)),
    smooth("tanh", 1, Lowering::Func(Func::Tanh)),
    smooth("exp", 1, Lowering::Func(Func::Exp)),
    smooth("ln", 1, Lowering::Func(Func::Ln)),
    smooth("log10", 1, Lowering::Log { base: 10.0 }),
    smooth("log2", 1, Lowering::Log { base: 2.0 }),
    smooth("sqrt", 1, Lowering::Func(Func::Sqrt)),
    smooth("cbrt", 1, Lowering::Cbrt),
    smooth("recip", 1, Lowering::Recip),
    smooth("powi", 2, Lowering::Powi),
    smooth("powf", 2, Lowering::Powf),
    smooth("atan2", 2, Lowering::Atan2),
    smooth("hypot", 2, Lowering::Hypot),
    smooth("dt", 1, Lowering::Dt),
    smooth("dot", 2, Lowering::Dot),
    smooth("cross", 2, Lowering::Cross),
    smooth("norm", 1, Lowering::Norm),
    smooth("norm_squared", 1, Lowering::NormSquared),
    smooth("sum", 2, Lowering::Sum),
    smooth("scan", 3, Lowering::Scan),
    smooth("integral", VARIADIC, Lowering::Integral),
    smooth("diff", VARIADIC, Lowering::Diff),
    smooth("diag", VARIADIC, Lowering::Diag),
    smooth("identity", VARIADIC, Lowering::Identity),
    smooth("skew", 1, Lowering::Skew),
    smooth("outer", 2, Lowering::Outer),
    smooth("transpose", 1, Lowering::Transpose),
    smooth("trace", 1, Lowering::Trace),
    smooth("rot_x", 1, Lowering::Rot(0)),
    smooth("rot_y", 1, Lowering::Rot(1)),
    smooth("rot_z", 1, Lowering::Rot(2)),
    smooth("rot_axis", 2, Lowering::RotAxis),
    smooth("rot_quat", 4, Lowering::RotQuat),
    smooth("body_angular_velocity", 1, Lowering::BodyAngularVelocity),
    smooth("space_angular_velocity", 1, Lowering::SpaceAngularVelocity),
    smooth("rigid_body", 4, Lowering::RigidBody),
    not_differentiable("abs", 1),
    not_differentiable("signum", 1),
    not_differentiable("floor", 1),
    not_differentiable("ceil", 1),
    not_differentiable("round", 1),
    not_differentiable("trunc", 1),
    not_differentiable("fract", 1),
    not_differentiable("min", 2),
    not_differentiable("max", 2),
    not_differentiable("clamp", 3),
    not_differentiable("rem_euclid", 2),
    not_differentiable("copysign", 2),
];

/// A named mathematical constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant {
    /// The name, as in `std::f64::consts`.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// True if it may be written alone (`PI`), not only as a path
    /// (`std::f64::consts::E`, `consts::E`).
    pub bare: bool,
}

/// The constants of `std::f64::consts` a declaration may name.
pub const CONSTANTS: &[Constant] = &[
    Constant {
        name: "PI",
        value: std::f64::consts::PI,
        bare: true,
    },
    Constant {
        name: "TAU",
        value: std::f64::consts::TAU,
        bare: true,
    },
    Constant {
        name: "E",
        value: std::f64::consts::E,
        bare: false,
    },
];

/// The builtin named `name`.
pub(super) fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// The constant named `name`.
pub(super) fn constant(name: &str) -> Option<&'static Constant> {
    CONSTANTS.iter().find(|c| c.name == name)
}

/// The smooth builtins, for error messages: `sin, cos, ...`.
pub(super) fn supported() -> String {
    let names: Vec<&str> = BUILTINS
        .iter()
        .filter(|b| matches!(b.kind, Kind::Smooth(_)))
        .map(|b| b.name)
        .collect();
    names.join(", ")
}

impl Lowerer<'_> {
    fn arity(name: &syn::Ident, args: &[&Expr], n: usize, whole: &Expr) -> syn::Result<()> {
        if args.len() != n {
            return Err(syn::Error::new_spanned(
                whole,
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    n,
                    if n == 1 { "" } else { "s" },
                    args.len()
                ),
            ));
        }
        Ok(())
    }

    /// A function call `name(args)` or method call `args[0].name(args[1..])`.
    pub(super) fn call(
        &mut self,
        name: &syn::Ident,
        args: &[&Expr],
        whole: &Expr,
    ) -> syn::Result<Value> {
        let n = name.to_string();
        if let Some(Value::Function(f)) = self.lookup(&n) {
            let f = f.clone();
            return self.call_user(&f, name, args, whole);
        }
        if let Some(e) = self.recursive_call(name) {
            return Err(e);
        }
        let Some(b) = builtin(&n) else {
            return Err(syn::Error::new(
                name.span(),
                format!("unsupported function `{n}`; supported: {}", supported()),
            ));
        };
        let Kind::Smooth(lowering) = b.kind else {
            return Err(syn::Error::new(
                name.span(),
                format!(
                    "`{n}` is not differentiable everywhere, so the derivation cannot use it; \
                     write a smooth model instead (for example `(x * x + eps).sqrt()` for \
                     `abs`, or `tanh(x / eps)` for `signum`)"
                ),
            ));
        };
        match lowering {
            Lowering::Integral => return self.integral(args, whole),
            Lowering::Diff => return self.diff_along(args, whole),
            _ => {}
        }
        if b.arity == VARIADIC
            && let Some(v) = self.matrix_call(lowering, args, whole)?
        {
            return Ok(v);
        }
        Self::arity(name, args, b.arity, whole)?;
        if let Some(v) = self.matrix_call_fixed(lowering, name, args, whole)? {
            return Ok(v);
        }
        let r = match lowering {
            Lowering::Func(f) => {
                let a = self.scalar_value(args[0])?;
                self.g.func(f, a)
            }
            Lowering::Log { base } => {
                let a = self.scalar_value(args[0])?;
                let ln = self.g.func(Func::Ln, a);
                self.g.scale(ln, 1.0 / base.ln())
            }
            Lowering::Cbrt => {
                let a = self.scalar_value(args[0])?;
                let third = self.g.constant(1.0 / 3.0);
                self.g.pow(a, third)
            }
            Lowering::Recip => {
                let a = self.scalar_value(args[0])?;
                if self.g.is_zero(a) {
                    return Err(syn::Error::new_spanned(args[0], "reciprocal of zero"));
                }
                self.g.powi(a, -1)
            }
            Lowering::Powi => {
                let a = self.scalar_value(args[0])?;
                let k = match integer_literal(args[1]) {
                    Some(k) => k,
                    None => self.int_expr(args[1]).map_err(|_| {
                        syn::Error::new_spanned(
                            args[1],
                            "`powi` takes an integer exponent (a literal, a `const`, a loop \
                             variable or an integer expression of them); use `powf` for any \
                             other",
                        )
                    })?,
                };
                if k < 0 && self.g.is_zero(a) {
                    return Err(syn::Error::new_spanned(whole, "negative power of zero"));
                }
                self.g.powi(a, k)
            }
            Lowering::Powf => {
                let a = self.scalar_value(args[0])?;
                let b = self.scalar_value(args[1])?;
                self.g.pow(a, b)
            }
            Lowering::Atan2 => {
                let y = self.scalar_value(args[0])?;
                let x = self.scalar_value(args[1])?;
                self.g.atan2(y, x)
            }
            Lowering::Hypot => {
                let a = self.scalar_value(args[0])?;
                let b = self.scalar_value(args[1])?;
                let a2 = self.g.powi(a, 2);
                let b2 = self.g.powi(b, 2);
                let s = self.g.add(a2, b2);
                self.g.func(Func::Sqrt, s)
            }
            Lowering::Dot => {
                let a = self.vector(args[0])?;
                let b = self.vector(args[1])?;
                self.dot(&a, &b, whole)?
            }
            Lowering::NormSquared | Lowering::Norm => {
                let a = self.vector(args[0])?;
                let s = self.dot(&a, &a, whole)?;
                if lowering == Lowering::Norm {
                    self.g.func(Func::Sqrt, s)
                } else {
                    s
                }
            }
            Lowering::Cross => return self.cross(args[0], args[1], whole),
            Lowering::Dt => return self.dt(name, args[0], whole),
            Lowering::Sum => return self.sum(args[0], args[1]),
            Lowering::Scan => return self.scan(args[0], args[1], args[2]),
            Lowering::Integral | Lowering::Diff => unreachable!("lowered above"),
            Lowering::Diag
            | Lowering::Identity
            | Lowering::Skew
            | Lowering::Outer
            | Lowering::Transpose
            | Lowering::Trace
            | Lowering::Rot(_)
            | Lowering::RotAxis
            | Lowering::RotQuat
            | Lowering::BodyAngularVelocity
            | Lowering::SpaceAngularVelocity
            | Lowering::RigidBody => unreachable!("lowered by `matrix.rs` above"),
        };
        Ok(Value::Scalar(self.finite(r, whole)?))
    }

    /// `dt(x)`: the time derivative of a scalar, a vector or a matrix.
    fn dt(&mut self, name: &syn::Ident, arg: &Expr, whole: &Expr) -> syn::Result<Value> {
        let v = self.value(arg)?;
        Ok(match v {
            Value::Scalar(x) => Value::Scalar(self.dt_ids(name, &[x], whole)?[0]),
            Value::Vector(v) => match self.dt_rotated(&v, |l, x| l.dt_ids(name, x, whole)) {
                Some(d) => Value::Vector(d?),
                None => Value::Vector(self.dt_ids(name, &v, whole)?),
            },
            Value::Matrix(m) => Value::Matrix(self.dt_matrix(name, &m, whole)?),
            a @ (Value::Array(_) | Value::Function(_)) => {
                return Err(syn::Error::new_spanned(
                    arg,
                    format!(
                        "`dt` takes a scalar, a vector or a matrix, found a {}",
                        a.kind()
                    ),
                ));
            }
        })
    }

    /// `a × b` of two 3-vectors.
    fn cross(&mut self, a: &Expr, b: &Expr, whole: &Expr) -> syn::Result<Value> {
        let a = self.vector(a)?;
        let b = self.vector(b)?;
        if a.len() != 3 || b.len() != 3 {
            return Err(syn::Error::new_spanned(
                whole,
                "`cross` takes two 3-vectors",
            ));
        }
        let g = &mut *self.g;
        let mut c = Vec::with_capacity(3);
        for (i, j) in [(1, 2), (2, 0), (0, 1)] {
            let x = g.mul(a[i], b[j]);
            let y = g.mul(a[j], b[i]);
            c.push(g.sub(x, y));
        }
        Ok(Value::Vector(c))
    }

    fn dot(&mut self, a: &[Id], b: &[Id], whole: &Expr) -> syn::Result<Id> {
        if a.len() != b.len() {
            return Err(syn::Error::new_spanned(
                whole,
                format!(
                    "cannot take the dot product of a {}-vector and a {}-vector",
                    a.len(),
                    b.len()
                ),
            ));
        }
        if let Some(d) = self.dot_rotated(a, b) {
            return Ok(d);
        }
        let terms: Vec<(Id, f64)> = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| (self.g.mul(x, y), 1.0))
            .collect();
        Ok(self.g.sum(&terms))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_once() {
        for (i, b) in BUILTINS.iter().enumerate() {
            assert!(
                BUILTINS[..i].iter().all(|a| a.name != b.name),
                "`{}` twice",
                b.name
            );
        }
    }

    #[test]
    fn every_elementary_function_by_its_rust_name() {
        for f in Func::ALL {
            let b = builtin(f.name()).expect("a row for every Func");
            assert_eq!(b.kind, Kind::Smooth(Lowering::Func(f)));
            assert_eq!(b.arity, 1);
        }
    }
}
