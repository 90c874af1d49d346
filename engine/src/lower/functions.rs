//! User functions: `let shape = |k, s| (s / l).powi(k + 2)`, called as
//! `shape(k, s)` in later expressions and inside `sum`, `scan` and
//! `integral`.
//!
//! A user function is a closure kept as syntax and expanded at each call,
//! like a macro, in the scope it was defined in (lexical scoping: it sees the
//! names declared before it, never the caller's loop variables or integration
//! variables). An argument that is an integer expression (a literal, a
//! `const`, a loop variable) is bound as an integer, so it can be an index or
//! an exponent in the body; any other argument is bound as its value. A
//! function cannot call itself, since its own name is declared only after
//! its body.

use std::collections::HashMap;
use std::rc::Rc;

use syn::{Expr, Pat};

use super::{Lowerer, MAX_ITERATIONS, Value};

/// A closure `|a, b| body` bound by a `let`, with the names it sees.
#[derive(Debug, Clone, PartialEq)]
pub struct UserFn {
    /// The name of the `let` that bound it (empty until bound).
    pub name: String,
    /// The parameters, in order.
    pub params: Vec<syn::Ident>,
    /// The body, expanded at each call.
    pub body: Expr,
    /// The values in scope where it was defined.
    env: HashMap<String, Value>,
    /// The integer names in scope where it was defined.
    ints: Vec<(String, i64)>,
}

impl UserFn {
    /// The same function, known by `name`.
    pub fn named(&self, name: &str) -> UserFn {
        UserFn {
            name: name.to_string(),
            ..self.clone()
        }
    }
}

impl Lowerer<'_> {
    /// `|a, b| body` as a value: a user function over the names in scope.
    pub(super) fn closure_value(&mut self, c: &syn::ExprClosure) -> syn::Result<Value> {
        if let Some(m) = &c.capture {
            return Err(syn::Error::new_spanned(
                m,
                "a user function is a plain closure `|x| ...`",
            ));
        }
        if let Some(a) = &c.asyncness {
            return Err(syn::Error::new_spanned(
                a,
                "a user function is a plain closure `|x| ...`",
            ));
        }
        if let Some(k) = &c.constness {
            return Err(syn::Error::new_spanned(
                k,
                "a user function is a plain closure `|x| ...`",
            ));
        }
        if let syn::ReturnType::Type(arrow, _) = &c.output {
            return Err(syn::Error::new_spanned(
                arrow,
                "a user function has no return type: its value is real (or a vector)",
            ));
        }
        let mut params: Vec<syn::Ident> = Vec::with_capacity(c.inputs.len());
        for p in &c.inputs {
            let ident = match p {
                Pat::Ident(pi)
                    if pi.by_ref.is_none() && pi.mutability.is_none() && pi.subpat.is_none() =>
                {
                    &pi.ident
                }
                Pat::Type(pt) => {
                    return Err(syn::Error::new_spanned(
                        &pt.ty,
                        "the parameters of a user function have no types: write `|k, s| ...`",
                    ));
                }
                other => {
                    return Err(syn::Error::new_spanned(
                        other,
                        "expected a plain name as a parameter of a user function",
                    ));
                }
            };
            if params.iter().any(|q| q == ident) {
                return Err(syn::Error::new(
                    ident.span(),
                    format!("the parameter `{ident}` is named twice"),
                ));
            }
            self.check_fresh(ident)?;
            params.push(ident.clone());
        }
        let mut env = self.globals.clone();
        for scope in &self.scopes {
            env.extend(scope.iter().map(|(k, v)| (k.clone(), v.clone())));
        }
        Ok(Value::Function(Rc::new(UserFn {
            name: String::new(),
            params,
            body: (*c.body).clone(),
            env,
            ints: self.ints.clone(),
        })))
    }

    /// `f(args)` of a user function: the body with the parameters bound to
    /// the arguments, in the function's own scope.
    pub(super) fn call_user(
        &mut self,
        f: &UserFn,
        name: &syn::Ident,
        args: &[&Expr],
        whole: &Expr,
    ) -> syn::Result<Value> {
        if args.len() != f.params.len() {
            let names: Vec<String> = f.params.iter().map(|p| p.to_string()).collect();
            return Err(syn::Error::new_spanned(
                whole,
                format!(
                    "`{name}` takes {} argument{} (`|{}|`), found {}",
                    f.params.len(),
                    if f.params.len() == 1 { "" } else { "s" },
                    names.join(", "),
                    args.len()
                ),
            ));
        }
        // Each expansion counts as an iteration, so functions that call
        // earlier ones twice each cannot expand exponentially for ever.
        self.iterations += 1;
        if self.iterations > MAX_ITERATIONS {
            return Err(syn::Error::new_spanned(
                whole,
                format!(
                    "the user functions, `sum`s and `scan`s of this declaration expand more \
                     than {MAX_ITERATIONS} times; bind a repeated value to a `let` instead of \
                     calling a function for it again"
                ),
            ));
        }
        // The arguments, in the caller's scope.
        let mut ints = f.ints.clone();
        let mut scope = HashMap::new();
        for (p, a) in f.params.iter().zip(args) {
            let depth = self.depth;
            match self.int_expr(a) {
                Ok(k) => ints.push((p.to_string(), k)),
                Err(_) => {
                    self.depth = depth;
                    let v = self.lower_argument(a)?;
                    scope.insert(p.to_string(), v);
                }
            }
        }
        // The body, in the function's scope.
        let globals = std::mem::replace(&mut self.globals, f.env.clone());
        let scopes = std::mem::replace(&mut self.scopes, vec![scope]);
        let outer_ints = std::mem::replace(&mut self.ints, ints);
        self.calling.push(f.name.clone());
        let r = self.value(&f.body);
        self.calling.pop();
        self.globals = globals;
        self.scopes = scopes;
        self.ints = outer_ints;
        r
    }

    /// An argument of a user function: any value but a function.
    fn lower_argument(&mut self, a: &Expr) -> syn::Result<Value> {
        match self.value(a)? {
            Value::Function(_) => Err(syn::Error::new_spanned(
                a,
                "a user function cannot be passed as an argument; call it in the body instead",
            )),
            v => Ok(v),
        }
    }

    /// The error for a call of `name` inside the body of `name` itself, or
    /// of a function that `name` is calling (a cycle `g` → `f` → `g`,
    /// named in full).
    pub(super) fn recursive_call(&self, name: &syn::Ident) -> Option<syn::Error> {
        let n = name.to_string();
        let first = self.calling.iter().position(|c| *c == n)?;
        let through = &self.calling[first + 1..];
        let message = if through.is_empty() {
            format!(
                "`{n}` calls itself: a user function cannot be recursive (its name is \
                 declared only after its body); write the repetition with `sum` or `scan`"
            )
        } else {
            let cycle: Vec<String> = std::iter::once(&n)
                .chain(through)
                .chain(std::iter::once(&n))
                .map(|c| format!("`{c}`"))
                .collect();
            format!(
                "user functions call each other in a cycle, {}: a user function cannot be \
                 recursive, directly or through others (a name is declared only after its \
                 body); write the repetition with `sum` or `scan`",
                cycle.join(" → ")
            )
        };
        Some(syn::Error::new(name.span(), message))
    }
}
