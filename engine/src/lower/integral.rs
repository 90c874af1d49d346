//! `integral(a..b, |s| body)` and `diff(body, s)`: integrals over a body and
//! derivatives along it, for continuous bodies (a rod's energies are
//! integrals along it).
//!
//! The integration variable is a symbol of its own ([`Sym::Var`]) while the
//! body is lowered, so `dt(..)` treats it as fixed in time and `diff(.., s)`
//! differentiates along it. The body is then integrated exactly if it is a
//! polynomial in `s` (its coefficients, whatever they are, times
//! `(bʲ⁺¹ − aʲ⁺¹)/(j + 1)`, see `expr/poly.rs`); otherwise the declaration
//! must say how many Gauss–Legendre points to use, `integral(a..b, points =
//! n, |s| body)`, and the body is evaluated at those points. Nothing of `s`
//! is left in the result.

use std::collections::HashMap;

use syn::Expr;

use super::{Lowerer, Value};
use crate::expr::{Id, Kinds, NotPolynomial, Sym};

/// The highest degree in `s` an integrand may have to be integrated exactly;
/// past it, the declaration gives a number of points.
pub const MAX_POLYNOMIAL_DEGREE: usize = 64;

/// The most Gauss–Legendre points `points = n` may ask for.
pub const MAX_POINTS: i64 = 64;

impl Lowerer<'_> {
    /// `integral(a..b, |s| body)` or `integral(a..b, points = n, |s| body)`.
    pub(super) fn integral(&mut self, args: &[&Expr], whole: &Expr) -> syn::Result<Value> {
        let usage = "write `integral(a..b, |s| expr)` or `integral(a..b, points = n, |s| expr)`";
        let (range, points, f) = match args {
            [range, f] => (*range, None, *f),
            [range, points, f] => (*range, Some(self.points(points)?), *f),
            _ => {
                return Err(syn::Error::new_spanned(
                    whole,
                    format!(
                        "`integral` takes 2 or 3 arguments, found {}; {usage}",
                        args.len()
                    ),
                ));
            }
        };
        let Expr::Range(r) = strip(range) else {
            return Err(syn::Error::new_spanned(
                range,
                format!("expected the bounds of the integral as a range `a..b`; {usage}"),
            ));
        };
        if matches!(r.limits, syn::RangeLimits::Closed(_)) {
            return Err(syn::Error::new_spanned(
                r,
                "write the bounds of an integral as `a..b`: its value is the same for a closed \
                 interval",
            ));
        }
        let (Some(lo), Some(hi)) = (&r.start, &r.end) else {
            return Err(syn::Error::new_spanned(
                r,
                "an integral needs both bounds, `a..b`",
            ));
        };
        let a = self.bound(lo)?;
        let b = self.bound(hi)?;
        let (vars, body) = super::loops::closure(f, 1)?;
        let s = vars[0];
        self.check_fresh(s)?;
        let var = Sym::Var(self.integrating.len() as u32);
        let sym = self.g.sym(var);
        self.integrating.push(s.to_string());
        self.scopes
            .push(HashMap::from([(s.to_string(), Value::Scalar(sym))]));
        let lowered = self.value(body);
        self.scopes.pop();
        self.integrating.pop();
        if !self.integrated.contains(&s.to_string()) {
            self.integrated.push(s.to_string());
        }
        let (ids, scalar) = match lowered? {
            Value::Scalar(x) => (vec![x], true),
            Value::Vector(v) => (v, false),
            other => {
                return Err(syn::Error::new_spanned(
                    body,
                    format!(
                        "an integrand is a scalar or a vector, found a {}",
                        other.kind()
                    ),
                ));
            }
        };
        let mut out = Vec::with_capacity(ids.len());
        for &x in &ids {
            let y = match points {
                Some(n) => self.gauss_legendre(x, var, a, b, n),
                None => match self.g.polynomial_in(x, var, MAX_POLYNOMIAL_DEGREE) {
                    Ok(p) => self.g.integrate_polynomial(&p, a, b),
                    Err(why) => return Err(not_polynomial(body, s, why)),
                },
            };
            out.push(self.finite(y, whole)?);
        }
        Ok(if scalar {
            Value::Scalar(out[0])
        } else {
            Value::Vector(out)
        })
    }

    /// `points = n`: the number of Gauss–Legendre points, 1 to [`MAX_POINTS`].
    fn points(&mut self, e: &Expr) -> syn::Result<i64> {
        let Expr::Assign(a) = strip(e) else {
            return Err(syn::Error::new_spanned(
                e,
                "expected `points = n`, the number of Gauss–Legendre points",
            ));
        };
        let is_points = matches!(&*a.left, Expr::Path(p) if p.path.is_ident("points"));
        if !is_points {
            return Err(syn::Error::new_spanned(
                &a.left,
                "expected `points = n`, the number of Gauss–Legendre points",
            ));
        }
        let n = self.int_expr(&a.right)?;
        if !(1..=MAX_POINTS).contains(&n) {
            return Err(syn::Error::new_spanned(
                &a.right,
                format!("the number of points must be 1 to {MAX_POINTS}, found {n}"),
            ));
        }
        Ok(n)
    }

    /// A bound of an integral: a scalar free of the coordinates, velocities
    /// and inputs (a parameter, time, an outer integral's variable).
    fn bound(&mut self, e: &Expr) -> syn::Result<Id> {
        let x = self.scalar_value(e)?;
        if self
            .g
            .kinds(x)
            .has(Kinds::COORD | Kinds::VEL | Kinds::INPUT)
        {
            return Err(syn::Error::new_spanned(
                e,
                "the bounds of an integral must not depend on the coordinates, velocities or \
                 inputs (integrate over the body's material coordinate, whose range is fixed)",
            ));
        }
        Ok(x)
    }

    /// `(b − a)/2 Σ wᵢ f(a + (b − a)(xᵢ + 1)/2)` over the `n` Gauss–Legendre
    /// points of `[−1, 1]`.
    fn gauss_legendre(&mut self, f: Id, var: Sym, a: Id, b: Id, n: i64) -> Id {
        let half = {
            let d = self.g.sub(b, a);
            self.g.scale(d, 0.5)
        };
        let mut items = Vec::with_capacity(n as usize);
        for (x, w) in gauss_legendre_rule(n as usize) {
            let xi = self.g.scale(half, x + 1.0);
            let at = self.g.add(a, xi);
            let fx = self.g.substitute(f, &|s| (s == var).then_some(at));
            items.push((fx, w));
        }
        let sum = self.g.sum(&items);
        self.g.mul(half, sum)
    }

    /// `diff(body, s)` or `diff(body, s, n)`: the (`n`th) derivative of a
    /// scalar or a vector along the variable `s` of an enclosing integral.
    pub(super) fn diff_along(&mut self, args: &[&Expr], whole: &Expr) -> syn::Result<Value> {
        let (body, var, order) = match args {
            [body, var] => (*body, *var, 1),
            [body, var, n] => (*body, *var, self.int_expr(n)?),
            _ => {
                return Err(syn::Error::new_spanned(
                    whole,
                    format!(
                        "`diff` takes 2 or 3 arguments, found {}: `diff(expr, s)` or \
                         `diff(expr, s, n)`",
                        args.len()
                    ),
                ));
            }
        };
        if !(0..=MAX_POLYNOMIAL_DEGREE as i64).contains(&order) {
            return Err(syn::Error::new_spanned(
                args[2],
                format!("the order of a derivative must be 0 to {MAX_POLYNOMIAL_DEGREE}"),
            ));
        }
        let v = self.scalar_value(var)?;
        let sym = match self.g.node(v) {
            crate::expr::Node::Sym(s @ Sym::Var(_)) => *s,
            _ => {
                return Err(syn::Error::new_spanned(
                    var,
                    "`diff(expr, s)` differentiates along the variable `s` of an enclosing \
                     `integral(a..b, |s| ...)`; use `dt(..)` for time derivatives",
                ));
            }
        };
        let value = self.value(body)?;
        let mut ids = match &value {
            Value::Scalar(x) => vec![*x],
            Value::Vector(v) => v.clone(),
            other => {
                return Err(syn::Error::new_spanned(
                    body,
                    format!(
                        "`diff` takes a scalar or a vector, found a {}",
                        other.kind()
                    ),
                ));
            }
        };
        for _ in 0..order {
            for x in &mut ids {
                *x = self.d.partial(self.g, *x, sym);
            }
        }
        Ok(match value {
            Value::Scalar(_) => Value::Scalar(ids[0]),
            _ => Value::Vector(ids),
        })
    }
}

/// The error for an integrand that cannot be integrated exactly.
fn not_polynomial(body: &Expr, s: &syn::Ident, why: NotPolynomial) -> syn::Error {
    let reason = match why {
        NotPolynomial::Function => format!("it takes a function (such as `sin`) of `{s}`"),
        NotPolynomial::Power => {
            format!(
                "it divides by `{s}`, or raises an expression in `{s}` to a power that is not a whole number"
            )
        }
        NotPolynomial::Exponent(k) => format!(
            "it raises an expression in `{s}` to the power {k}, above the largest exponent \
             integrated exactly, {MAX_POLYNOMIAL_DEGREE}"
        ),
        NotPolynomial::Degree(d) => {
            format!("its degree in `{s}` exceeds {MAX_POLYNOMIAL_DEGREE} (found {d} or more)")
        }
    };
    syn::Error::new_spanned(
        body,
        format!(
            "this integrand is not a polynomial in `{s}` that can be integrated exactly: \
             {reason}; give the number of Gauss–Legendre points, `integral(a..b, points = n, \
             |{s}| ...)` (n points integrate polynomials up to degree 2n − 1 exactly)"
        ),
    )
}

/// `e` without parentheses or invisible groups.
fn strip(mut e: &Expr) -> &Expr {
    while let Expr::Paren(syn::ExprParen { expr, .. }) | Expr::Group(syn::ExprGroup { expr, .. }) =
        e
    {
        e = expr;
    }
    e
}

/// The `n`-point Gauss–Legendre rule on `[−1, 1]`: nodes and weights, by
/// Newton's method on the Legendre polynomial Pₙ from the usual starting
/// guesses (nodes to about 1e-16).
pub fn gauss_legendre_rule(n: usize) -> Vec<(f64, f64)> {
    let mut rule = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        if d != 0.0 {
            dp = d;
        }
        rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    rule.reverse();
    rule
}

/// Pₙ(x) and Pₙ'(x), by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::gauss_legendre_rule;

    #[test]
    fn gauss_legendre_rules_integrate_their_degree_exactly() {
        for n in 1..=20 {
            let rule = gauss_legendre_rule(n);
            assert_eq!(rule.len(), n);
            assert!(rule.windows(2).all(|w| w[0].0 < w[1].0), "nodes ascending");
            for d in 0..2 * n {
                let exact = if d % 2 == 1 {
                    0.0
                } else {
                    2.0 / (d as f64 + 1.0)
                };
                let q: f64 = rule.iter().map(|&(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (q - exact).abs() < 1e-14,
                    "n = {n}, degree {d}: {q} vs {exact}"
                );
            }
        }
    }
}
