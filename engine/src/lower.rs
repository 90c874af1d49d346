//! Lowering declaration expressions (Rust syntax) into the expression DAG,
//! with every error at the offending token.
//!
//! This file holds the lowering state, resolves names and lowers literals,
//! paths and vectors; beside it:
//!
//! - `compound.rs`: `{ let ..; .. }` blocks, the binary operators and
//!   indexing;
//! - `matrix.rs` and `rotated.rs`: matrices, rotations and rotated vectors;
//! - `integral.rs` and `functions.rs`: `integral(..)`, `diff(..)` and user
//!   functions;
//! - `builtins.rs`: the one table of functions and constants ([`BUILTINS`],
//!   [`CONSTANTS`]), from which calls are lowered and the "supported
//!   functions" message is written;
//! - `loops.rs`: integer expressions, ranges, and `sum`/`scan` unrolled with
//!   their loop variables as integer constants;
//! - `names.rs`: what an unknown name is reported as (a likely typo, or a
//!   velocity written `x_dot` for `dt(x)`).

mod builtins;
mod compound;
mod functions;
mod integral;
mod kane;
mod loops;
mod matrix;
mod names;
mod rotated;

use std::rc::Rc;

use std::collections::HashMap;

use proc_macro2::Span;
use syn::{Expr, Lit, UnOp};

use crate::diff::{Differentiator, Tangent};
use crate::expr::{Graph, Id, Sym};
use crate::parse::{MAX_DEPTH, too_deep};

pub use builtins::{BUILTINS, Builtin, CONSTANTS, Constant, Kind, Lowering, VARIADIC};
use builtins::{constant, supported};
pub use functions::UserFn;
pub use integral::{MAX_POINTS, MAX_POLYNOMIAL_DEGREE, gauss_legendre_rule};
pub use kane::Body;
pub use matrix::{Frame, Matrix};

/// A lowered value: a scalar or a vector of scalars.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A scalar expression.
    Scalar(Id),
    /// A vector, element by element.
    Vector(Vec<Id>),
    /// An indexed list of vectors, such as the positions from `scan`;
    /// `p[i]` is one of them.
    Array(Vec<Value>),
    /// A matrix of a fixed shape; a rotation also carries its angular
    /// velocities.
    Matrix(Matrix),
    /// A user function `|k, s| body`, expanded at each call.
    Function(Rc<UserFn>),
}

impl Value {
    /// What the value is, for error messages: `scalar`, `3-vector`, ...
    pub fn kind(&self) -> String {
        match self {
            Value::Scalar(_) => "scalar".into(),
            Value::Vector(v) => format!("{}-vector", v.len()),
            Value::Array(a) => format!("list of {} vectors", a.len()),
            Value::Matrix(m) if m.frame.is_some() => format!("{} rotation matrix", m.shape()),
            Value::Matrix(m) => format!("{} matrix", m.shape()),
            Value::Function(f) => format!(
                "user function of {} argument{}",
                f.params.len(),
                if f.params.len() == 1 { "" } else { "s" }
            ),
        }
    }
}

/// The most iterations all `sum`s and `scan`s of one declaration may take
/// together, so a huge range is an error, not a hung build.
pub const MAX_ITERATIONS: usize = 1_000_000;

/// Name resolution and lowering state.
pub struct Lowerer<'a> {
    /// The graph nodes go into.
    pub g: &'a mut Graph,
    /// The differentiator, for `dt(...)`.
    pub d: &'a mut Differentiator,
    globals: HashMap<String, Value>,
    scopes: Vec<HashMap<String, Value>>,
    /// Integer names, innermost last: the attribute's `const`s, then the
    /// loop variables of the `sum`s and `scan`s being lowered.
    ints: Vec<(String, i64)>,
    /// Iterations taken by `sum` and `scan`; see [`MAX_ITERATIONS`].
    iterations: usize,
    time_derivative: Tangent,
    /// Errors that lowering went on after (unknown names), so one
    /// declaration reports all of them.
    recovered: Vec<syn::Error>,
    /// The velocities spelled `x_dot` reported so far: each is said once.
    velocities_said: Vec<String>,
    /// Nesting of the expression being lowered; see [`MAX_DEPTH`].
    depth: usize,
    /// The graph's node budget, for the error once it is exceeded.
    node_budget: usize,
    /// The stand-in's node, once one was made (see [`Lowerer::placeholder`]).
    poison: Option<Id>,
    /// Whether the expression being lowered used a stand-in: its errors
    /// are then follow-ons of one already reported, and are dropped.
    poisoned: bool,
    /// The variables of the `integral`s being lowered, innermost last.
    integrating: Vec<String>,
    /// Every name used as an integration variable so far, for the error
    /// when one is used outside its integral.
    integrated: Vec<String>,
    /// The user functions being expanded, innermost last.
    calling: Vec<String>,
    /// Rotated vectors' structure (`rotated.rs`).
    rotated: rotated::RotatedVectors,
    /// The number of coordinates.
    coordinates: usize,
    /// The rigid bodies lowered so far, with their bias forces (`kane.rs`).
    bodies: Vec<kane::Body>,
    /// Whether bodies are recorded.
    record_bodies: bool,
}

impl<'a> Lowerer<'a> {
    /// A lowerer over `g` knowing the global names (parameters, coordinates,
    /// inputs, `t`) and the number of coordinates, for `dt`.
    pub fn new(
        g: &'a mut Graph,
        d: &'a mut Differentiator,
        globals: HashMap<String, Value>,
        coordinates: usize,
    ) -> Self {
        let time_derivative = d.along_motion(g, coordinates);
        Lowerer {
            g,
            d,
            globals,
            scopes: Vec::new(),
            ints: Vec::new(),
            iterations: 0,
            time_derivative,
            recovered: Vec::new(),
            velocities_said: Vec::new(),
            depth: 0,
            node_budget: Graph::DEFAULT_NODE_BUDGET,
            poison: None,
            poisoned: false,
            integrating: Vec::new(),
            integrated: Vec::new(),
            calling: Vec::new(),
            rotated: rotated::RotatedVectors::default(),
            coordinates,
            bodies: Vec::new(),
            record_bodies: true,
        }
    }

    /// Sets the node budget the graph was given, for the error message.
    pub fn with_node_budget(mut self, budget: usize) -> Self {
        self.node_budget = budget;
        self
    }

    /// True if `name` is bound anywhere in scope.
    pub fn is_bound(&self, name: &str) -> bool {
        self.globals.contains_key(name)
            || self.scopes.iter().any(|s| s.contains_key(name))
            || self.ints.iter().any(|(n, _)| n == name)
    }

    /// Binds an attribute-level `const N = 5`: an integer for indices and
    /// ranges, and the number 5.0 in expressions.
    pub fn bind_const(&mut self, name: &syn::Ident, value: i64) -> syn::Result<()> {
        self.check_fresh(name)?;
        self.ints.push((name.to_string(), value));
        Ok(())
    }

    fn int(&self, name: &str) -> Option<i64> {
        self.ints
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|&(_, v)| v)
    }

    /// Binds a top-level `let`, shared by the declarations after it.
    pub fn bind_global(&mut self, name: &syn::Ident, value: Value) -> syn::Result<()> {
        self.check_fresh(name)?;
        self.check_not_builtin(name, &value)?;
        let value = named(value, name);
        self.globals.insert(name.to_string(), value);
        Ok(())
    }

    fn check_fresh(&self, name: &syn::Ident) -> syn::Result<()> {
        let s = name.to_string();
        if self.is_bound(&s) {
            return Err(syn::Error::new(
                name.span(),
                format!("`{s}` is already declared; every name must be unique (no shadowing)"),
            ));
        }
        Ok(())
    }

    /// A user function may not take the name of a built-in one: calls
    /// would silently go to it instead (`let sin = |s| s`), where every
    /// other shadowing is an error. Other values may (`let norm = ..`
    /// replaces nothing: a call `norm(v)` still reaches the built-in).
    fn check_not_builtin(&self, name: &syn::Ident, value: &Value) -> syn::Result<()> {
        let s = name.to_string();
        if matches!(value, Value::Function(_)) && builtins::builtin(&s).is_some() {
            return Err(syn::Error::new(
                name.span(),
                format!(
                    "`{s}` is already declared: it is a built-in function; every name must be \
                     unique (no shadowing)"
                ),
            ));
        }
        Ok(())
    }

    fn lookup(&self, name: &str) -> Option<&Value> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.get(name))
            .or_else(|| self.globals.get(name))
    }

    fn all_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.globals.keys().cloned().collect();
        for s in &self.scopes {
            v.extend(s.keys().cloned());
        }
        v.extend(self.ints.iter().map(|(n, _)| n.clone()));
        v.sort();
        v
    }

    /// Lowers an expression that must be a scalar, with every error in it.
    pub fn scalar(&mut self, e: &Expr) -> syn::Result<Id> {
        self.checked(|l| l.scalar_value(e), |l| l.placeholder_id())
            .map(|(id, _)| id)
    }

    /// Lowers an expression, with every error in it. One that used a
    /// stand-in gives the stand-in, so a `let` of it is poisoned too.
    pub fn lower(&mut self, e: &Expr) -> syn::Result<Value> {
        match self.checked(|l| l.value(e), |l| l.placeholder())? {
            (_, true) => Ok(self.placeholder()),
            (v, false) => Ok(v),
        }
    }

    /// A stand-in for a value that had an error (a failed `let`, an unknown
    /// name): poisoned, of no shape. An opaque scalar that is not a constant,
    /// so it sets off no error as a divisor, a non-finite constant or `dt` of
    /// a velocity; and an expression that uses it reports no error of its own
    /// (a shape it lacks, a matrix it is not): those are follow-ons of the
    /// one already reported ([`Lowerer::lower`], [`Lowerer::scalar`]).
    pub fn placeholder(&mut self) -> Value {
        Value::Scalar(self.placeholder_id())
    }

    fn placeholder_id(&mut self) -> Id {
        let id = self.g.sym(Sym::Param(u32::MAX));
        self.poison = Some(id);
        self.poisoned = true;
        id
    }

    /// Runs `f`, then adds the errors it recorded and went on after. If it
    /// used a stand-in, its own error is a follow-on and is dropped, and
    /// with no other error it gives `stand_in` instead; the flag says
    /// whether it used one.
    fn checked<T>(
        &mut self,
        f: impl FnOnce(&mut Self) -> syn::Result<T>,
        stand_in: impl FnOnce(&mut Self) -> T,
    ) -> syn::Result<(T, bool)> {
        self.poisoned = false;
        let r = f(self);
        let poisoned = std::mem::take(&mut self.poisoned);
        let mut errors = std::mem::take(&mut self.recovered).into_iter();
        let Some(mut all) = errors.next() else {
            return match r {
                Ok(v) => Ok((v, poisoned)),
                Err(_) if poisoned => Ok((stand_in(self), true)),
                Err(e) => Err(e),
            };
        };
        errors.for_each(|e| all.combine(e));
        if let Err(e) = r
            && !poisoned
        {
            all.combine(e);
        }
        Err(all)
    }

    fn scalar_value(&mut self, e: &Expr) -> syn::Result<Id> {
        match self.value(e)? {
            Value::Scalar(id) => Ok(id),
            Value::Vector(v) => Err(syn::Error::new_spanned(
                e,
                format!(
                    "expected a scalar, found a {}-vector (use `.dot(...)` or `.norm_squared()`)",
                    v.len()
                ),
            )),
            a @ Value::Array(_) => Err(syn::Error::new_spanned(
                e,
                format!("expected a scalar, found a {} (index it: `p[i]`)", a.kind()),
            )),
            m @ Value::Matrix(_) => Err(syn::Error::new_spanned(
                e,
                format!(
                    "expected a scalar, found a {} (take an entry `m[i][j]` or `.trace()`)",
                    m.kind()
                ),
            )),
            f @ Value::Function(_) => Err(not_called(e, &f)),
        }
    }

    fn vector(&mut self, e: &Expr) -> syn::Result<Vec<Id>> {
        match self.value(e)? {
            Value::Vector(v) => Ok(v),
            Value::Scalar(_) => Err(syn::Error::new_spanned(
                e,
                "expected a vector `[a, b, c]`, found a scalar",
            )),
            a @ Value::Array(_) => Err(syn::Error::new_spanned(
                e,
                format!("expected a vector, found a {} (index it: `p[i]`)", a.kind()),
            )),
            m @ Value::Matrix(_) => Err(syn::Error::new_spanned(
                e,
                format!(
                    "expected a vector, found a {} (multiply it by a vector, or take a row \
                     `m[i]`)",
                    m.kind()
                ),
            )),
            f @ Value::Function(_) => Err(not_called(e, &f)),
        }
    }

    /// Checks that a constant result is finite, pointing at `e` if not.
    fn finite(&self, id: Id, e: &dyn quote::ToTokens) -> syn::Result<Id> {
        match self.g.as_const(id) {
            Some(x) if !x.is_finite() => Err(syn::Error::new_spanned(
                e,
                format!("this constant expression evaluates to {x}"),
            )),
            _ => Ok(id),
        }
    }

    fn value(&mut self, e: &Expr) -> syn::Result<Value> {
        // Parentheses and invisible groups are transparent, and not a level.
        let mut e = e;
        while let Expr::Paren(syn::ExprParen { expr, .. })
        | Expr::Group(syn::ExprGroup { expr, .. }) = e
        {
            e = expr;
        }
        if self.depth >= MAX_DEPTH {
            return Err(too_deep(first_span(e)));
        }
        if self.g.over_budget() {
            return Err(over_budget(first_span(e), self.node_budget));
        }
        self.depth += 1;
        let r = self.value_inner(e);
        self.depth -= 1;
        r
    }

    fn value_inner(&mut self, e: &Expr) -> syn::Result<Value> {
        match e {
            Expr::Lit(l) => Ok(Value::Scalar(self.literal(&l.lit)?)),
            Expr::Path(p) => self.path(p),
            Expr::Array(a) => {
                if a.elems.first().is_some_and(is_array) {
                    // `[[a, b], [c, d]]`: a matrix, row by row.
                    let mut rows = Vec::with_capacity(a.elems.len());
                    for x in &a.elems {
                        rows.push((self.vector(x)?, x));
                    }
                    return self.matrix_literal(rows);
                }
                let mut v = Vec::with_capacity(a.elems.len());
                for x in &a.elems {
                    v.push(self.scalar_value(x)?);
                }
                if v.is_empty() {
                    return Err(syn::Error::new_spanned(e, "empty vector"));
                }
                Ok(Value::Vector(v))
            }
            Expr::Unary(u) => match u.op {
                UnOp::Neg(_) => match self.value(&u.expr)? {
                    Value::Scalar(x) => Ok(Value::Scalar(self.g.neg(x))),
                    Value::Vector(v) => {
                        let n: Vec<Id> = v.iter().map(|&x| self.g.neg(x)).collect();
                        self.note_rotated_neg(&v, &n);
                        Ok(Value::Vector(n))
                    }
                    a @ Value::Array(_) => Err(syn::Error::new_spanned(
                        &u.expr,
                        format!("cannot negate a {}; index it first: `p[i]`", a.kind()),
                    )),
                    Value::Matrix(m) => Ok(self.matrix_neg(&m)),
                    f @ Value::Function(_) => Err(not_called(&u.expr, &f)),
                },
                _ => {
                    let op = &u.op;
                    Err(syn::Error::new_spanned(
                        op,
                        format!(
                            "unsupported operator `{}`; expressions use + - * / and unary minus",
                            quote::quote!(#op)
                        ),
                    ))
                }
            },
            Expr::Binary(b) => self.binary(b),
            Expr::Block(b) => self.block(&b.block),
            Expr::MethodCall(m) => {
                let mut args: Vec<&Expr> = vec![&m.receiver];
                args.extend(m.args.iter());
                self.call(&m.method, &args, e)
            }
            Expr::Call(c) => {
                let Expr::Path(p) = &*c.func else {
                    return Err(syn::Error::new_spanned(&c.func, "expected a function name"));
                };
                let Some(name) = p.path.get_ident() else {
                    return Err(syn::Error::new_spanned(
                        &c.func,
                        format!("unsupported function; supported: {}", supported()),
                    ));
                };
                let args: Vec<&Expr> = c.args.iter().collect();
                self.call(name, &args, e)
            }
            Expr::Index(ix) => self.index(ix),
            Expr::Closure(c) => self.closure_value(c),
            other => Err(syn::Error::new_spanned(
                other,
                "unsupported expression; declarations are arithmetic on numbers, names, \
                 vectors `[a, b, c]`, function calls, `sum(0..N, |i| ...)`, \
                 `scan(0..N, init, |prev, i| ...)`, `integral(a..b, |s| ...)`, user \
                 functions `|k, s| ...` and `{ let ...; ... }` blocks",
            )),
        }
    }

    fn literal(&mut self, lit: &Lit) -> syn::Result<Id> {
        let (x, suffix) = match lit {
            Lit::Float(f) => (f.base10_parse::<f64>()?, f.suffix()),
            Lit::Int(i) => (
                i.base10_digits().parse::<f64>().map_err(|_| {
                    syn::Error::new(i.span(), "integer literal cannot be read as f64")
                })?,
                i.suffix(),
            ),
            other => {
                return Err(syn::Error::new(
                    other.span(),
                    "expected a number; declarations are real-valued",
                ));
            }
        };
        if !suffix.is_empty() && suffix != "f64" {
            return Err(syn::Error::new(
                lit.span(),
                format!("unsupported literal suffix `{suffix}`: numbers are f64"),
            ));
        }
        if !x.is_finite() {
            return Err(syn::Error::new(
                lit.span(),
                "number literal is too large for f64",
            ));
        }
        Ok(self.g.constant(x))
    }

    fn path(&mut self, p: &syn::ExprPath) -> syn::Result<Value> {
        if p.qself.is_none() && p.path.segments.len() >= 2 {
            let segments = &p.path.segments;
            let last = segments.last().expect("nonempty").ident.to_string();
            let prefix_ok = segments[segments.len() - 2].ident == "consts";
            if let (true, Some(c)) = (prefix_ok, constant(&last)) {
                return Ok(Value::Scalar(self.g.constant(c.value)));
            }
        }
        let Some(ident) = p.path.get_ident() else {
            return Err(syn::Error::new_spanned(
                p,
                "unsupported path; expected a name",
            ));
        };
        let name = ident.to_string();
        if let Some(k) = self.int(&name) {
            return Ok(Value::Scalar(self.g.constant(k as f64)));
        }
        if let Some(v) = self.lookup(&name) {
            let v = v.clone();
            if self.poison.is_some_and(|p| v == Value::Scalar(p)) {
                self.poisoned = true;
            }
            return Ok(v);
        }
        if let Some(c) = constant(&name).filter(|c| c.bare) {
            return Ok(Value::Scalar(self.g.constant(c.value)));
        }
        // Go on with a stand-in, so the other unknown names are reported too.
        Ok(self.unknown(ident))
    }
}

/// The error for a user function used as a value.
fn not_called(e: &Expr, f: &Value) -> syn::Error {
    syn::Error::new_spanned(
        e,
        format!(
            "this is a {}; call it with its arguments, `f(..)`",
            f.kind()
        ),
    )
}

/// A user function bound by a `let` learns its name, for the error when it
/// calls itself; any other value is as it was.
fn named(v: Value, name: &syn::Ident) -> Value {
    match v {
        Value::Function(f) => Value::Function(Rc::new(f.named(&name.to_string()))),
        v => v,
    }
}

/// The error once the graph has more nodes than its budget, at `span`.
pub fn over_budget(span: Span, budget: usize) -> syn::Error {
    syn::Error::new(span, over_budget_message(budget))
}

/// What to do when the derivation outgrows its node budget.
pub fn over_budget_message(budget: usize) -> String {
    format!(
        "the derivation exceeded the node budget of {budget} expression nodes; simplify the \
         declaration (share subexpressions with `let`, avoid `dt` of `dt` and high powers of \
         sums), split the system, or raise the limit with `node_budget = <integer>` in \
         `#[lagrangian(...)]`"
    )
}

/// True if `e` is an array literal `[..]` (through parentheses).
fn is_array(e: &Expr) -> bool {
    match e {
        Expr::Array(_) => true,
        Expr::Paren(p) => is_array(&p.expr),
        Expr::Group(g) => is_array(&g.expr),
        _ => false,
    }
}

/// The span of an expression's first token, cheaply (no token copy).
fn first_span(e: &Expr) -> Span {
    match e {
        Expr::MethodCall(m) => m.method.span(),
        Expr::Call(c) => c.paren_token.span.open(),
        Expr::Index(ix) => ix.bracket_token.span.open(),
        Expr::Field(f) => f.dot_token.span,
        Expr::Array(a) => a.bracket_token.span.open(),
        Expr::Block(b) => b.block.brace_token.span.open(),
        Expr::Binary(b) => syn::spanned::Spanned::span(&b.op),
        Expr::Unary(u) => syn::spanned::Spanned::span(&u.op),
        Expr::Lit(l) => l.lit.span(),
        Expr::Path(p) => syn::spanned::Spanned::span(p),
        _ => syn::spanned::Spanned::span(e),
    }
}

/// A span for errors about a whole declaration when no token fits better.
pub fn call_site() -> Span {
    Span::call_site()
}
