//! Lowering declaration expressions (Rust syntax) into the expression DAG,
//! with every error at the offending token.

use std::collections::HashMap;

use proc_macro2::Span;
use syn::{BinOp, Expr, Lit, Pat, Stmt, UnOp};

use crate::diff::{Differentiator, Tangent};
use crate::expr::{Func, Graph, Id, Kinds, Sym};
use crate::parse::{MAX_DEPTH, too_deep};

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
}

impl Value {
    /// What the value is, for error messages: `scalar`, `3-vector`, ...
    pub fn kind(&self) -> String {
        match self {
            Value::Scalar(_) => "scalar".into(),
            Value::Vector(v) => format!("{}-vector", v.len()),
            Value::Array(a) => format!("list of {} vectors", a.len()),
        }
    }
}

/// The most iterations all `sum`s and `scan`s of one declaration may take
/// together, so a huge range is an error, not a hung build.
pub const MAX_ITERATIONS: usize = 1_000_000;

/// Functions that are rejected because they are not differentiable everywhere.
const NOT_SMOOTH: &[&str] = &[
    "abs",
    "signum",
    "floor",
    "ceil",
    "round",
    "trunc",
    "fract",
    "min",
    "max",
    "clamp",
    "rem_euclid",
    "copysign",
];

/// Scalar functions of one argument, by name.
const FUNCS: &[(&str, Func)] = &[
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    ("atan", Func::Atan),
    ("sinh", Func::Sinh),
    ("cosh", Func::Cosh),
    ("tanh", Func::Tanh),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("sqrt", Func::Sqrt),
];

/// The supported functions, for error messages.
const SUPPORTED: &str = "sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, ln, log10, log2, \
    sqrt, cbrt, recip, powi, powf, atan2, hypot, dt, dot, cross, norm, norm_squared, sum, scan";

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
    /// Nesting of the expression being lowered; see [`MAX_DEPTH`].
    depth: usize,
    /// The graph's node budget, for the error once it is exceeded.
    node_budget: usize,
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
            depth: 0,
            node_budget: Graph::DEFAULT_NODE_BUDGET,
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
        self.checked(|l| l.scalar_value(e))
    }

    /// Lowers an expression, with every error in it.
    pub fn lower(&mut self, e: &Expr) -> syn::Result<Value> {
        self.checked(|l| l.value(e))
    }

    /// A stand-in for a value that had an error: an opaque scalar that is not
    /// a constant, so it sets off no follow-on error (division by zero, a
    /// non-finite constant, `dt` of a velocity).
    pub fn placeholder(&mut self) -> Value {
        Value::Scalar(self.g.sym(Sym::Param(u32::MAX)))
    }

    /// Runs `f`, then adds the errors it recorded and went on after.
    fn checked<T>(&mut self, f: impl FnOnce(&mut Self) -> syn::Result<T>) -> syn::Result<T> {
        let r = f(self);
        let mut errors = std::mem::take(&mut self.recovered).into_iter();
        let Some(mut all) = errors.next() else {
            return r;
        };
        errors.for_each(|e| all.combine(e));
        if let Err(e) = r {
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
                        format!("unsupported function; supported: {SUPPORTED}"),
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
        let segments: Vec<String> = p
            .path
            .segments
            .iter()
            .map(|s| s.ident.to_string())
            .collect();
        if p.qself.is_none() && segments.len() >= 2 {
            let consts = [
                ("PI", std::f64::consts::PI),
                ("TAU", std::f64::consts::TAU),
                ("E", std::f64::consts::E),
            ];
            let last = segments.last().expect("nonempty");
            let prefix_ok = segments[segments.len() - 2] == "consts";
            if let (true, Some((_, v))) = (prefix_ok, consts.iter().find(|(n, _)| n == last)) {
                return Ok(Value::Scalar(self.g.constant(*v)));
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
            return Ok(v.clone());
        }
        match name.as_str() {
            "PI" => return Ok(Value::Scalar(self.g.constant(std::f64::consts::PI))),
            "TAU" => return Ok(Value::Scalar(self.g.constant(std::f64::consts::TAU))),
            _ => {}
        }
        let mut msg = format!(
            "unknown identifier `{name}`; expected a parameter (struct field), coordinate, input, \
             `t` or a `let` binding"
        );
        if let Some(s) = suggest(&name, &self.all_names()) {
            msg.push_str(&format!(": did you mean `{s}`?"));
        }
        // Go on with a stand-in, so the other unknown names are reported too.
        self.recovered.push(syn::Error::new(ident.span(), msg));
        Ok(self.placeholder())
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
    fn call(&mut self, name: &syn::Ident, args: &[&Expr], whole: &Expr) -> syn::Result<Value> {
        let n = name.to_string();
        if let Some(&(_, f)) = FUNCS.iter().find(|(s, _)| *s == n) {
            Self::arity(name, args, 1, whole)?;
            let a = self.scalar_value(args[0])?;
            let r = self.g.func(f, a);
            return Ok(Value::Scalar(self.finite(r, whole)?));
        }
        let r = match n.as_str() {
            "dt" => {
                Self::arity(name, args, 1, whole)?;
                let v = self.value(args[0])?;
                let ids = match &v {
                    Value::Scalar(x) => vec![*x],
                    Value::Vector(v) => v.clone(),
                    a @ Value::Array(_) => {
                        return Err(syn::Error::new_spanned(
                            args[0],
                            format!("`dt` takes a scalar or a vector, found a {}", a.kind()),
                        ));
                    }
                };
                for &x in &ids {
                    let k = self.g.kinds(x);
                    if k.has(Kinds::VEL) {
                        return Err(syn::Error::new_spanned(
                            whole,
                            "cannot take `dt` of an expression that depends on a velocity: \
                             that would need accelerations, and energies depend on q and q̇ only",
                        ));
                    }
                    if k.has(Kinds::INPUT) {
                        return Err(syn::Error::new_spanned(
                            whole,
                            "cannot take `dt` of an expression that depends on an input: \
                             inputs have no time derivative",
                        ));
                    }
                }
                let t = self.time_derivative;
                let mut out = Vec::with_capacity(ids.len());
                for &x in &ids {
                    out.push(self.d.derive(self.g, x, t));
                    if self.g.over_budget() {
                        return Err(over_budget(name.span(), self.node_budget));
                    }
                }
                return Ok(match v {
                    Value::Scalar(_) => Value::Scalar(out[0]),
                    _ => Value::Vector(out),
                });
            }
            "sum" => {
                Self::arity(name, args, 2, whole)?;
                return self.sum(args[0], args[1]);
            }
            "scan" => {
                Self::arity(name, args, 3, whole)?;
                return self.scan(args[0], args[1], args[2]);
            }
            "log10" | "log2" => {
                Self::arity(name, args, 1, whole)?;
                let a = self.scalar_value(args[0])?;
                let ln = self.g.func(Func::Ln, a);
                let base: f64 = if n == "log10" { 10.0 } else { 2.0 };
                self.g.scale(ln, 1.0 / base.ln())
            }
            "cbrt" => {
                Self::arity(name, args, 1, whole)?;
                let a = self.scalar_value(args[0])?;
                let third = self.g.constant(1.0 / 3.0);
                self.g.pow(a, third)
            }
            "recip" => {
                Self::arity(name, args, 1, whole)?;
                let a = self.scalar_value(args[0])?;
                if self.g.is_zero(a) {
                    return Err(syn::Error::new_spanned(args[0], "reciprocal of zero"));
                }
                self.g.powi(a, -1)
            }
            "powi" => {
                Self::arity(name, args, 2, whole)?;
                let a = self.scalar_value(args[0])?;
                let k = integer_literal(args[1]).ok_or_else(|| {
                    syn::Error::new_spanned(
                        args[1],
                        "`powi` takes an integer literal exponent; use `powf` for any other",
                    )
                })?;
                if k < 0 && self.g.is_zero(a) {
                    return Err(syn::Error::new_spanned(whole, "negative power of zero"));
                }
                self.g.powi(a, k)
            }
            "powf" => {
                Self::arity(name, args, 2, whole)?;
                let a = self.scalar_value(args[0])?;
                let b = self.scalar_value(args[1])?;
                self.g.pow(a, b)
            }
            "atan2" => {
                Self::arity(name, args, 2, whole)?;
                let y = self.scalar_value(args[0])?;
                let x = self.scalar_value(args[1])?;
                self.g.atan2(y, x)
            }
            "hypot" => {
                Self::arity(name, args, 2, whole)?;
                let a = self.scalar_value(args[0])?;
                let b = self.scalar_value(args[1])?;
                let a2 = self.g.powi(a, 2);
                let b2 = self.g.powi(b, 2);
                let s = self.g.add(a2, b2);
                self.g.func(Func::Sqrt, s)
            }
            "dot" => {
                Self::arity(name, args, 2, whole)?;
                let a = self.vector(args[0])?;
                let b = self.vector(args[1])?;
                self.dot(&a, &b, whole)?
            }
            "norm_squared" | "norm" => {
                Self::arity(name, args, 1, whole)?;
                let a = self.vector(args[0])?;
                let s = self.dot(&a, &a, whole)?;
                if n == "norm" {
                    self.g.func(Func::Sqrt, s)
                } else {
                    s
                }
            }
            "cross" => {
                Self::arity(name, args, 2, whole)?;
                let a = self.vector(args[0])?;
                let b = self.vector(args[1])?;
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
                return Ok(Value::Vector(c));
            }
            _ if NOT_SMOOTH.contains(&n.as_str()) => {
                return Err(syn::Error::new(
                    name.span(),
                    format!(
                        "`{n}` is not differentiable everywhere, so the derivation cannot use it; \
                         write a smooth model instead (for example `(x * x + eps).sqrt()` for \
                         `abs`, or `tanh(x / eps)` for `signum`)"
                    ),
                ));
            }
            _ => {
                return Err(syn::Error::new(
                    name.span(),
                    format!("unsupported function `{n}`; supported: {SUPPORTED}"),
                ));
            }
        };
        Ok(Value::Scalar(self.finite(r, whole)?))
    }

    /// `v[i]`: an element of a vector (a scalar) or of a list (a vector),
    /// at an integer index.
    fn index(&mut self, ix: &syn::ExprIndex) -> syn::Result<Value> {
        let base = self.value(&ix.expr)?;
        if base == self.placeholder() {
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
            Value::Scalar(_) => unreachable!("rejected above"),
        })
    }

    /// An integer expression: literals, `const`s and loop variables with
    /// `+ - *` and unary minus, for indices and range bounds.
    fn int_expr(&mut self, e: &Expr) -> syn::Result<i64> {
        let mut e = e;
        while let Expr::Paren(syn::ExprParen { expr, .. })
        | Expr::Group(syn::ExprGroup { expr, .. }) = e
        {
            e = expr;
        }
        if self.depth >= MAX_DEPTH {
            return Err(too_deep(first_span(e)));
        }
        self.depth += 1;
        let r = self.int_inner(e);
        self.depth -= 1;
        r
    }

    fn int_inner(&mut self, e: &Expr) -> syn::Result<i64> {
        match e {
            Expr::Lit(syn::ExprLit {
                lit: Lit::Int(i), ..
            }) => {
                if !matches!(i.suffix(), "" | "usize" | "i64" | "i32" | "u32" | "isize") {
                    return Err(syn::Error::new_spanned(
                        i,
                        format!("unsupported suffix `{}` on an index", i.suffix()),
                    ));
                }
                i.base10_parse::<i64>()
                    .map_err(|_| syn::Error::new_spanned(i, "index is too large"))
            }
            Expr::Path(p) if p.qself.is_none() && p.path.get_ident().is_some() => {
                let ident = p.path.get_ident().expect("checked");
                let name = ident.to_string();
                if let Some(k) = self.int(&name) {
                    return Ok(k);
                }
                let msg = if self.is_bound(&name) {
                    format!(
                        "`{name}` is not an integer; an index is built from integer literals, \
                         `const`s and loop variables"
                    )
                } else {
                    let mut msg = format!(
                        "unknown integer `{name}`; expected a `const` or a loop variable \
                         (`sum(0..N, |{name}| ...)`)"
                    );
                    if let Some(s) = suggest(&name, &self.all_names()) {
                        msg.push_str(&format!(": did you mean `{s}`?"));
                    }
                    msg
                };
                Err(syn::Error::new(ident.span(), msg))
            }
            Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => {
                let k = self.int_expr(&u.expr)?;
                k.checked_neg()
                    .ok_or_else(|| syn::Error::new_spanned(e, "integer overflow"))
            }
            Expr::Binary(b) => {
                // Along the left spine without recursion, as in `binary`.
                let mut spine = vec![b];
                while let Expr::Binary(l) = &*spine.last().expect("nonempty").left {
                    spine.push(l);
                }
                let first = spine.last().expect("nonempty");
                let mut acc = self.int_expr(&first.left)?;
                for b in spine.into_iter().rev() {
                    let r = self.int_expr(&b.right)?;
                    let v = match b.op {
                        BinOp::Add(_) => acc.checked_add(r),
                        BinOp::Sub(_) => acc.checked_sub(r),
                        BinOp::Mul(_) => acc.checked_mul(r),
                        _ => {
                            return Err(syn::Error::new_spanned(
                                b.op,
                                "integer expressions use `+ - *` only",
                            ));
                        }
                    };
                    acc = v.ok_or_else(|| syn::Error::new_spanned(b, "integer overflow"))?;
                }
                Ok(acc)
            }
            other => Err(syn::Error::new_spanned(
                other,
                "an index or a range bound must be an integer: a literal, a `const`, a loop \
                 variable, or `+ - *` of them",
            )),
        }
    }

    /// `a..b` or `a..=b` of integers, as the half-open `[a, b)`.
    fn range(&mut self, e: &Expr) -> syn::Result<(i64, i64)> {
        let mut e = e;
        while let Expr::Paren(syn::ExprParen { expr, .. })
        | Expr::Group(syn::ExprGroup { expr, .. }) = e
        {
            e = expr;
        }
        let Expr::Range(r) = e else {
            return Err(syn::Error::new_spanned(
                e,
                "expected a range of integers: `0..N`, `i..N` or `0..=i`",
            ));
        };
        let (Some(a), Some(b)) = (&r.start, &r.end) else {
            return Err(syn::Error::new_spanned(
                e,
                "a range needs both bounds: `0..N`",
            ));
        };
        let a = self.int_expr(a)?;
        let b = self.int_expr(b)?;
        let b = match r.limits {
            syn::RangeLimits::HalfOpen(_) => b,
            syn::RangeLimits::Closed(_) => b
                .checked_add(1)
                .ok_or_else(|| syn::Error::new_spanned(e, "integer overflow"))?,
        };
        Ok((a, b))
    }

    /// Counts one iteration of a `sum` or `scan`, against [`MAX_ITERATIONS`].
    fn step(&mut self, range: &Expr) -> syn::Result<()> {
        self.iterations += 1;
        if self.iterations > MAX_ITERATIONS {
            return Err(syn::Error::new_spanned(
                range,
                format!(
                    "the `sum`s and `scan`s of this declaration take more than {MAX_ITERATIONS} \
                     iterations; use a smaller range"
                ),
            ));
        }
        Ok(())
    }

    /// `sum(a..b, |i| body)`: the sum of `body` over the range, scalars or
    /// vectors of one length; 0 over an empty range.
    fn sum(&mut self, range: &Expr, f: &Expr) -> syn::Result<Value> {
        let (a, b) = self.range(range)?;
        let (vars, body) = closure(f, 1)?;
        self.check_fresh(vars[0])?;
        let name = vars[0].to_string();
        let recovered = self.recovered.len();
        let mut terms: Vec<Vec<Id>> = Vec::new();
        let mut first: Option<Value> = None;
        for k in a..b {
            self.step(range)?;
            self.ints.push((name.clone(), k));
            let v = self.value(body);
            self.ints.pop();
            let v = v?;
            if self.recovered.len() > recovered {
                // An unknown name: reported once, not once per iteration.
                return Ok(self.placeholder());
            }
            let ids = match (&first, &v) {
                (None | Some(Value::Scalar(_)), Value::Scalar(x)) => vec![*x],
                (None, Value::Vector(w)) => w.clone(),
                (Some(Value::Vector(f)), Value::Vector(w)) if f.len() == w.len() => w.clone(),
                (_, v) => {
                    let expected = first
                        .as_ref()
                        .map_or("scalar or vector".into(), Value::kind);
                    return Err(syn::Error::new_spanned(
                        body,
                        format!(
                            "the terms of a sum must all be scalars or all vectors of one length: \
                             the term for {name} = {k} is a {}, the first a {expected}",
                            v.kind()
                        ),
                    ));
                }
            };
            first.get_or_insert(v);
            terms.push(ids);
        }
        let Some(first) = first else {
            return Ok(Value::Scalar(self.g.constant(0.0)));
        };
        let width = terms[0].len();
        let total: Vec<Id> = (0..width)
            .map(|c| {
                let column: Vec<(Id, f64)> = terms.iter().map(|t| (t[c], 1.0)).collect();
                self.g.sum(&column)
            })
            .collect();
        Ok(match first {
            Value::Scalar(_) => Value::Scalar(total[0]),
            _ => Value::Vector(total),
        })
    }

    /// `scan(a..b, init, |prev, i| body)`: the list of `body` for each `i`,
    /// with `prev` the previous element (`init` before the first): a
    /// vector of scalars, or a list of vectors.
    fn scan(&mut self, range: &Expr, init: &Expr, f: &Expr) -> syn::Result<Value> {
        let (a, b) = self.range(range)?;
        let (vars, body) = closure(f, 2)?;
        let (prev, var) = (vars[0], vars[1]);
        self.check_fresh(prev)?;
        self.check_fresh(var)?;
        if prev == var {
            return Err(syn::Error::new(
                var.span(),
                format!("`{var}` is already declared; every name must be unique (no shadowing)"),
            ));
        }
        if a >= b {
            return Err(syn::Error::new_spanned(
                range,
                "`scan` over an empty range has no elements",
            ));
        }
        let mut acc = self.value(init)?;
        if let Value::Array(_) = acc {
            return Err(syn::Error::new_spanned(
                init,
                format!(
                    "`scan` starts from a scalar or a vector, found a {}",
                    acc.kind()
                ),
            ));
        }
        let recovered = self.recovered.len();
        let mut out = Vec::new();
        for k in a..b {
            self.step(range)?;
            self.scopes
                .push(HashMap::from([(prev.to_string(), acc.clone())]));
            self.ints.push((var.to_string(), k));
            let v = self.value(body);
            self.ints.pop();
            self.scopes.pop();
            let v = v?;
            if self.recovered.len() > recovered {
                return Ok(self.placeholder());
            }
            let same = match (&acc, &v) {
                (Value::Scalar(_), Value::Scalar(_)) => true,
                (Value::Vector(x), Value::Vector(y)) => x.len() == y.len(),
                _ => false,
            };
            if !same {
                return Err(syn::Error::new_spanned(
                    body,
                    format!(
                        "each element of a `scan` has the shape of the start value, a {}; \
                         for {var} = {k} this is a {}",
                        acc.kind(),
                        v.kind()
                    ),
                ));
            }
            out.push(v.clone());
            acc = v;
        }
        Ok(match acc {
            Value::Scalar(_) => Value::Vector(
                out.into_iter()
                    .map(|v| match v {
                        Value::Scalar(x) => x,
                        _ => unreachable!("checked to be scalars"),
                    })
                    .collect(),
            ),
            _ => Value::Array(out),
        })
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
        let terms: Vec<(Id, f64)> = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| (self.g.mul(x, y), 1.0))
            .collect();
        Ok(self.g.sum(&terms))
    }
}

/// A closure `|a, b| body` with `n` plain names, for `sum` and `scan`.
fn closure(e: &Expr, n: usize) -> syn::Result<(Vec<&syn::Ident>, &Expr)> {
    let shape = if n == 1 { "|i| ..." } else { "|prev, i| ..." };
    let Expr::Closure(c) = e else {
        return Err(syn::Error::new_spanned(
            e,
            format!("expected a closure `{shape}`"),
        ));
    };
    if c.inputs.len() != n {
        return Err(syn::Error::new_spanned(
            &c.inputs,
            format!(
                "expected {n} closure parameter{}: `{shape}`",
                if n == 1 { "" } else { "s" }
            ),
        ));
    }
    let mut names = Vec::with_capacity(n);
    for p in &c.inputs {
        match p {
            Pat::Ident(pi)
                if pi.by_ref.is_none() && pi.mutability.is_none() && pi.subpat.is_none() =>
            {
                names.push(&pi.ident)
            }
            other => {
                return Err(syn::Error::new_spanned(
                    other,
                    "expected a plain name as closure parameter",
                ));
            }
        }
    }
    Ok((names, &c.body))
}

/// An integer literal, possibly negated.
fn integer_literal(e: &Expr) -> Option<i64> {
    match e {
        Expr::Lit(syn::ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse::<i64>().ok(),
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => integer_literal(&u.expr).map(|k| -k),
        Expr::Paren(p) => integer_literal(&p.expr),
        Expr::Group(gr) => integer_literal(&gr.expr),
        _ => None,
    }
}

/// The closest known name, if it is close enough to be a likely typo.
fn suggest(name: &str, known: &[String]) -> Option<String> {
    known
        .iter()
        .map(|k| (levenshtein(name, k), k))
        .filter(|(d, k)| *d <= 2 && *d < k.len().max(1))
        .min()
        .map(|(_, k)| k.clone())
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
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
