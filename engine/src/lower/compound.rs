//! The compound expressions: `{ let ..; .. }` blocks, the binary operators
//! `+ - * /` on scalars, vectors and matrices (long chains lowered along
//! their spine without recursion), and indexing `v[i]`.

use std::collections::HashMap;

use syn::{BinOp, Expr, Pat, Stmt};

use super::{Lowerer, Value, named, not_called};

impl Lowerer<'_> {
    pub(super) fn block(&mut self, b: &syn::Block) -> syn::Result<Value> {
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
                    let v = named(self.value(&init.expr)?, ident);
                    self.check_fresh(ident)?;
                    self.check_not_builtin(ident, &v)?;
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
    pub(super) fn binary(&mut self, b: &syn::ExprBinary) -> syn::Result<Value> {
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
        for (v, operand) in [(&l, &*b.left), (&r, &*b.right)] {
            if matches!(v, Value::Function(_)) {
                return Err(not_called(operand, v));
            }
        }
        if matches!(l, Value::Matrix(_)) || matches!(r, Value::Matrix(_)) {
            return self.matrix_binary(b, op_name, l, r);
        }
        let rotated = self.rotated_binary(op_name, &l, &r);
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
        self.note_rotated(rotated, &v);
        Ok(v)
    }

    /// `v[i]`: an element of a vector (a scalar) or of a list (a vector),
    /// at an integer index.
    pub(super) fn index(&mut self, ix: &syn::ExprIndex) -> syn::Result<Value> {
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
            Value::Function(_) => {
                return Err(syn::Error::new_spanned(
                    &ix.expr,
                    "a user function is called, not indexed: write `f(..)`",
                ));
            }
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
            Value::Scalar(_) | Value::Function(_) => unreachable!("rejected above"),
        })
    }
}
