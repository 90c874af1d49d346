//! Integer expressions, ranges, and the loops `sum` and `scan`, unrolled
//! with their loop variable bound as an integer constant.

use std::collections::HashMap;

use syn::{BinOp, Expr, Lit, Pat, UnOp};

use super::names::suggest;
use super::{Lowerer, MAX_ITERATIONS, Value, first_span};
use crate::expr::Id;
use crate::parse::{MAX_DEPTH, too_deep};

impl Lowerer<'_> {
    /// An integer expression: literals, `const`s and loop variables with
    /// `+ - *` and unary minus, for indices and range bounds.
    pub(super) fn int_expr(&mut self, e: &Expr) -> syn::Result<i64> {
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
            return Err(too_many_iterations(range));
        }
        Ok(())
    }

    /// Refuses, before its first iteration, a loop over `[a, b)` that would
    /// take the declaration past [`MAX_ITERATIONS`] (the iterations of the
    /// loops nested in it are counted as they run, by [`Self::step`]).
    fn check_length(&self, range: &Expr, a: i64, b: i64) -> syn::Result<()> {
        let len = u64::try_from(i128::from(b) - i128::from(a)).unwrap_or(0);
        let left = (MAX_ITERATIONS - self.iterations.min(MAX_ITERATIONS)) as u64;
        if len > left {
            return Err(too_many_iterations(range));
        }
        Ok(())
    }

    /// `sum(a..b, |i| body)`: the sum of `body` over the range, scalars or
    /// vectors of one length; 0 over an empty range.
    pub(super) fn sum(&mut self, range: &Expr, f: &Expr) -> syn::Result<Value> {
        let (a, b) = self.range(range)?;
        let (vars, body) = closure(f, 1)?;
        self.check_fresh(vars[0])?;
        let name = vars[0].to_string();
        self.check_length(range, a, b)?;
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
    pub(super) fn scan(&mut self, range: &Expr, init: &Expr, f: &Expr) -> syn::Result<Value> {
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
        self.check_length(range, a, b)?;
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
}

/// The error for a declaration whose loops take more than [`MAX_ITERATIONS`].
fn too_many_iterations(range: &Expr) -> syn::Error {
    syn::Error::new_spanned(
        range,
        format!(
            "the `sum`s and `scan`s of this declaration take more than {MAX_ITERATIONS} \
             iterations; use a smaller range"
        ),
    )
}

/// A closure `|a, b| body` with `n` plain names, for `sum` and `scan`.
pub(super) fn closure(e: &Expr, n: usize) -> syn::Result<(Vec<&syn::Ident>, &Expr)> {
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
pub(super) fn integer_literal(e: &Expr) -> Option<i64> {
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
