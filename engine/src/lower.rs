//! Lowering declaration expressions (Rust syntax) into the expression DAG,
//! with every error at the offending token.
//!
//! This file resolves names and lowers arithmetic, vectors, blocks and
//! indexing; beside it:
//!
//! - `builtins.rs`: the one table of functions and constants ([`BUILTINS`],
//!   [`CONSTANTS`]), from which calls are lowered and the "supported
//!   functions" message is written;
//! - `loops.rs`: integer expressions, ranges, and `sum`/`scan` unrolled with
//!   their loop variables as integer constants;
//! - `names.rs`: what an unknown name is reported as (a likely typo, or a
//!   velocity written `x_dot` for `dt(x)`).

mod builtins;
mod loops;
mod matrix;
mod names;

use std::collections::HashMap;

use proc_macro2::Span;
use syn::{BinOp, Expr, Lit, Pat, Stmt, UnOp};

use crate::diff::{Differentiator, Tangent};
use crate::expr::{Graph, Id, Sym};
use crate::parse::{MAX_DEPTH, too_deep};

pub use builtins::{BUILTINS, Builtin, CONSTANTS, Constant, Kind, Lowering, VARIADIC};
use builtins::{constant, supported};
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
        let one = g.constant(1.0);
        let mut seeds = vec![(Sym::Time, one)];
        for i in 0..coordinates {
            let v = g.sym(Sym::Vel(i as u32));
            seeds.push((Sym::Coord(i as u32), v));
        }
        let time_derivative = d.tangent(seeds);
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
                        Ok(Value::Vector(v.iter().map(|&x| self.g.neg(x)).collect()))
                    }
                    a @ Value::Array(_) => Err(syn::Error::new_spanned(
                        &u.expr,
                        format!("cannot negate a {}; index it first: `p[i]`", a.kind()),
                    )),
                    Value::Matrix(m) => Ok(self.matrix_neg(&m)),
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
            other => Err(syn::Error::new_spanned(
                other,
                "unsupported expression; declarations are arithmetic on numbers, names, \
                 vectors `[a, b, c]`, function calls, `sum(0..N, |i| ...)`, \
                 `scan(0..N, init, |prev, i| ...)` and `{ let ...; ... }` blocks",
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

    fn block(&mut self, b: &syn::Block) -> syn::Result<Value> {
        self.scopes.push(HashMap::new());
        let r = self.block_inner(b);
        self.scopes.pop();
        r
    }

    fn block_inner(&mut self, b: &syn::Block) -> syn::Result<Value> {
        let Some((last, init)) = b.stmts.split_last() else {
            return Err(syn::Error::new(
                b.brace_token.span.join(),
                "empty block has no value",
            ));
        };
        for s in init {
            match s {
                Stmt::Local(local) => {
                    let ident = match &local.pat {
                        Pat::Ident(pi)
                            if pi.by_ref.is_none()
                                && pi.mutability.is_none()
                                && pi.subpat.is_none() =>
                        {
                            &pi.ident
                        }
                        Pat::Type(pt) => match &*pt.pat {
                            Pat::Ident(pi) => &pi.ident,
                            other => {
                                return Err(syn::Error::new_spanned(
                                    other,
                                    "expected `let name = ...`",
                                ));
                            }
                        },
                        other => {
                            return Err(syn::Error::new_spanned(
                                other,
                                "expected `let name = ...`",
                            ));
                        }
                    };
                    let Some(init) = &local.init else {
                        return Err(syn::Error::new_spanned(local, "a `let` needs a value"));
                    };
                    if let Some((_, diverge)) = &init.diverge {
                        return Err(syn::Error::new_spanned(
                            diverge,
                            "`let ... else` is not supported",
                        ));
                    }
                    let v = self.value(&init.expr)?;
                    self.check_fresh(ident)?;
                    self.scopes
                        .last_mut()
                        .expect("block scope")
                        .insert(ident.to_string(), v);
                }
                Stmt::Expr(e, _) => {
                    return Err(syn::Error::new_spanned(
                        e,
                        "only `let` statements may come before a block's final expression",
                    ));
                }
                other => {
                    return Err(syn::Error::new_spanned(
                        other,
                        "unsupported statement in a declaration",
                    ));
                }
            }
        }
        match last {
            Stmt::Expr(e, None) => self.value(e),
            Stmt::Expr(e, Some(semi)) => Err(syn::Error::new_spanned(
                semi,
                format!(
                    "remove this `;`: the block's value is its last expression `{}`",
                    quote::quote!(#e)
                ),
            )),
            other => Err(syn::Error::new_spanned(
                other,
                "a block must end with an expression",
            )),
        }
    }

    /// A chain `a + b - c * d ...` along its left spine, without recursion
    /// on the spine, so a long sum is not "deep".
    fn binary(&mut self, b: &syn::ExprBinary) -> syn::Result<Value> {
        let mut spine = vec![b];
        while let Expr::Binary(l) = &*spine.last().expect("nonempty").left {
            spine.push(l);
        }
        let first = spine.last().expect("nonempty");
        let mut acc = self.value(&first.left)?;
        for b in spine.into_iter().rev() {
            acc = self.binary_step(b, acc)?;
        }
        Ok(acc)
    }

    /// `l op b.right`, with `l` already lowered.
    fn binary_step(&mut self, b: &syn::ExprBinary, l: Value) -> syn::Result<Value> {
        let op_name = match b.op {
            BinOp::Add(_) => "+",
            BinOp::Sub(_) => "-",
            BinOp::Mul(_) => "*",
            BinOp::Div(_) => "/",
            _ => {
                let op = &b.op;
                return Err(syn::Error::new_spanned(
                    op,
                    format!(
                        "unsupported operator `{}`; expressions use + - * / and unary minus",
                        quote::quote!(#op)
                    ),
                ));
            }
        };
        let r = self.value(&b.right)?;
        if matches!(l, Value::Matrix(_)) || matches!(r, Value::Matrix(_)) {
            return self.matrix_binary(b, op_name, l, r);
        }
        let g = &mut *self.g;
        let v = match (op_name, l, r) {
            ("+", Value::Scalar(a), Value::Scalar(c)) => Value::Scalar(g.add(a, c)),
            ("-", Value::Scalar(a), Value::Scalar(c)) => Value::Scalar(g.sub(a, c)),
            ("*", Value::Scalar(a), Value::Scalar(c)) => Value::Scalar(g.mul(a, c)),
            ("/", Value::Scalar(a), Value::Scalar(c)) => {
                if g.is_zero(c) {
                    return Err(syn::Error::new_spanned(&b.right, "division by zero"));
                }
                Value::Scalar(g.div(a, c))
            }
            (op @ ("+" | "-"), Value::Vector(a), Value::Vector(c)) => {
                if a.len() != c.len() {
                    return Err(syn::Error::new_spanned(
                        b,
                        format!(
                            "cannot {} a {}-vector and a {}-vector",
                            if op == "+" { "add" } else { "subtract" },
                            a.len(),
                            c.len()
                        ),
                    ));
                }
                let k = if op == "+" { 1.0 } else { -1.0 };
                Value::Vector(
                    a.iter()
                        .zip(&c)
                        .map(|(&x, &y)| g.sum(&[(x, 1.0), (y, k)]))
                        .collect(),
                )
            }
            ("*", Value::Scalar(k), Value::Vector(v))
            | ("*", Value::Vector(v), Value::Scalar(k)) => {
                Value::Vector(v.iter().map(|&x| g.mul(k, x)).collect())
            }
            ("/", Value::Vector(v), Value::Scalar(k)) => {
                if g.is_zero(k) {
                    return Err(syn::Error::new_spanned(&b.right, "division by zero"));
                }
                Value::Vector(v.iter().map(|&x| g.div(x, k)).collect())
            }
            (op, l, r) => {
                return Err(syn::Error::new_spanned(
                    b,
                    format!(
                        "cannot apply `{op}` to a {} and a {} (use `.dot(...)` for a dot product)",
                        l.kind(),
                        r.kind()
                    ),
                ));
            }
        };
        if let Value::Scalar(id) = v {
            self.finite(id, b)?;
        }
        Ok(v)
    }

    /// `v[i]`: an element of a vector (a scalar) or of a list (a vector),
    /// at an integer index.
    fn index(&mut self, ix: &syn::ExprIndex) -> syn::Result<Value> {
        if let Some(v) = self.indexed_velocity(&ix.expr, &ix.index) {
            return Ok(v);
        }
        let base = self.value(&ix.expr)?;
        if self.poison.is_some_and(|p| base == Value::Scalar(p)) {
            // An unknown name, already reported.
            return Ok(base);
        }
        let len = match &base {
            Value::Scalar(_) => {
                return Err(syn::Error::new_spanned(
                    &ix.expr,
                    "expected a vector `[a, b, c]`, found a scalar",
                ));
            }
            Value::Vector(v) => v.len(),
            Value::Array(a) => a.len(),
            Value::Matrix(m) => m.rows,
        };
        let i = self.int_expr(&ix.index)?;
        let Some(k) = usize::try_from(i).ok().filter(|&k| k < len) else {
            let mut msg = format!("index {i} is out of bounds for a {}", base.kind());
            if let Expr::Path(p) = &*ix.expr
                && let Some(name) = p.path.get_ident()
            {
                msg.push_str(&format!(": `{name}` has indices 0 to {}", len - 1));
            }
            return Err(syn::Error::new_spanned(&ix.index, msg));
        };
        Ok(match base {
            Value::Vector(v) => Value::Scalar(v[k]),
            Value::Array(mut a) => a.swap_remove(k),
            Value::Matrix(m) => Value::Vector(m.row(k)),
            Value::Scalar(_) => unreachable!("rejected above"),
        })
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
