//! One expression as text or LaTeX, written out as a tree except for the
//! subexpressions that have a name, which print as their name.

use super::latex::{after_command, latex_name, operator_name, subscript_start};
use super::{Names, Shared, Style};
use crate::expr::{Func, Graph, Id, Node, Sym};

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

/// Prints expressions of one graph in one style with one choice of names.
pub(super) struct Printer<'a> {
    pub g: &'a Graph,
    pub names: &'a Names<'a>,
    pub style: Style,
    pub shared: &'a Shared,
}

/// The largest denominator printed: 10⁴ (the nested integrals of a beam
/// give 81/1100).
const MAX_DENOMINATOR: i64 = 10_000;

/// How far off the nearest double of `p/q` round-off may have moved a
/// coefficient for it still to print as `p/q`: 32 ε |k|. A coefficient
/// of nested integrals is the result of a dozen roundings (1/21 came out
/// as `0.04761904761904767`, 7.8 ulps off); a number of 15 or more digits
/// that is no fraction lies this close to one with q ≤ 10⁴ with
/// probability about 4·10⁻⁷.
const NEAR_ULPS: f64 = 32.0;

fn gcd(mut a: i64, mut b: i64) -> i64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.abs()
}

/// A coefficient as a fraction `p/q` in lowest terms with small `q`: if it
/// is one exactly (q ≤ 1000), or if it is a fraction that round-off moved
/// off the nearest double (`0.16666666666666669` for 1/6, from `1/2 ·
/// 1/3`): a number whose shortest decimal form has 15 or more digits and
/// lies within [`NEAR_ULPS`] of `p/q`, q ≤ [`MAX_DENOMINATOR`], found
/// among the convergents of its continued fraction (the best
/// approximations: the first within the tolerance has the smallest
/// denominator). A number written with fewer digits (`9.81`, `0.3`) is
/// printed as written.
pub(super) fn fraction(k: f64) -> Option<(i64, i64)> {
    for q in 1..=1000i64 {
        let p = k * q as f64;
        if p.abs() < 1e9 && p == p.round() && (p.round() / q as f64) == k {
            let (p, d) = (p as i64, gcd(p as i64, q));
            return Some((p / d, q / d));
        }
    }
    let digits = format!("{:e}", k.abs())
        .split('e')
        .next()
        .map_or(0, |m| m.bytes().filter(u8::is_ascii_digit).count());
    if !k.is_finite() || digits < 15 || k.abs() >= 1e9 {
        return None;
    }
    // Convergents h/q of k's continued fraction.
    let (mut h0, mut h1) = (0.0_f64, 1.0_f64);
    let (mut q0, mut q1) = (1.0_f64, 0.0_f64);
    let mut x = k.abs();
    for _ in 0..40 {
        let a = x.floor();
        let (h, q) = (a * h1 + h0, a * q1 + q0);
        if q > MAX_DENOMINATOR as f64 {
            return None;
        }
        if (h / q - k.abs()).abs() <= NEAR_ULPS * f64::EPSILON * k.abs() {
            let p = if k < 0.0 { -(h as i64) } else { h as i64 };
            return Some((p, q as i64));
        }
        (h0, h1, q0, q1) = (h1, h, q1, q);
        let r = x - a;
        if r == 0.0 {
            return None;
        }
        x = 1.0 / r;
    }
    None
}

impl Printer<'_> {
    /// `id` written out at its top, its named subexpressions by name.
    pub fn top(&self, id: Id) -> String {
        self.node(id, Prec::Sum)
    }

    /// The name numbered `k`.
    pub fn name_of(&self, k: usize) -> String {
        match self.style {
            Style::Text => self.shared.text_name(k),
            Style::Latex => self.shared.latex_name(k),
        }
    }

    /// True if `id` prints as one symbol: a symbol or a name.
    fn is_atomic(&self, id: Id) -> bool {
        matches!(self.g.node(id), Node::Sym(_)) || self.shared.number(id).is_some()
    }

    fn sym(&self, s: Sym) -> String {
        let latex = self.style == Style::Latex;
        match s {
            Sym::Time => "t".into(),
            Sym::Param(i) => self.name(&self.names.params[i as usize]),
            Sym::Coord(i) => self.name(&self.names.coords[i as usize]),
            Sym::Input(i) => self.name(&self.names.inputs[i as usize]),
            // Integrated away before anything is printed (checked when the
            // declaration is derived); named for debugging output only.
            Sym::Var(i) => format!("s{i}"),
            Sym::Vel(i) => {
                let n = &self.names.coords[i as usize];
                if latex {
                    let l = latex_name(n);
                    // \dot on the base, keep the subscript outside.
                    match subscript_start(&l) {
                        Some(k) => format!("\\dot{{{}}}{}", &l[..k], &l[k..]),
                        None => format!("\\dot{{{l}}}"),
                    }
                } else if let Some((base, index)) = n.split_once('[') {
                    // `theta[0]` → `theta_dot[0]`.
                    format!("{base}_dot[{index}")
                } else {
                    format!("{n}_dot")
                }
            }
        }
    }

    fn name(&self, n: &str) -> String {
        match self.style {
            Style::Text => n.to_string(),
            Style::Latex => latex_name(n),
        }
    }

    fn number(&self, k: f64) -> String {
        match (self.style, fraction(k)) {
            (_, Some((p, 1))) => p.to_string(),
            (Style::Text, Some((p, q))) => format!("{p}/{q}"),
            (Style::Latex, Some((p, q))) => {
                let sign = if p < 0 { "-" } else { "" };
                format!("{sign}\\frac{{{}}}{{{q}}}", p.abs())
            }
            (Style::Text, None) => format!("{k:?}"),
            (Style::Latex, None) => {
                let s = format!("{k:e}");
                match s.split_once('e') {
                    Some((m, "0")) => m.to_string(),
                    Some((m, e)) => format!("{m} \\times 10^{{{e}}}"),
                    None => s,
                }
            }
        }
    }

    fn wrap(&self, s: String, prec: Prec, min: Prec) -> String {
        if prec >= min {
            s
        } else if self.style == Style::Latex {
            format!("\\left({s}\\right)")
        } else {
            format!("({s})")
        }
    }

    /// `id` by its name if it has one, else written out.
    fn expr(&self, id: Id, min: Prec) -> String {
        match self.shared.number(id) {
            Some(k) => self.name_of(k),
            None => self.node(id, min),
        }
    }

    /// `id` written out at its top.
    fn node(&self, id: Id, min: Prec) -> String {
        let latex = self.style == Style::Latex;
        let (s, prec) = match self.g.node(id).clone() {
            Node::Const(c) => {
                let k = c.get();
                let s = self.number(k);
                let prec = if k < 0.0 || s.contains('/') || s.contains("frac") {
                    Prec::Sum
                } else {
                    Prec::Atom
                };
                (s, prec)
            }
            Node::Sym(s) => (self.sym(s), Prec::Atom),
            Node::Add(c, terms) => {
                let mut out = String::new();
                for (i, &(t, k)) in terms.iter().enumerate() {
                    let k = k.get();
                    let body = self.term(t, k.abs());
                    let sep = match (i, k < 0.0) {
                        (0, false) => "",
                        (0, true) => "-",
                        (_, false) => " + ",
                        (_, true) => " - ",
                    };
                    out.push_str(sep);
                    out.push_str(&body);
                }
                if c.get() != 0.0 {
                    out.push_str(if c.get() < 0.0 { " - " } else { " + " });
                    out.push_str(&self.number(c.get().abs()));
                }
                (out, Prec::Sum)
            }
            Node::Mul(factors) => (self.product(&factors, 1.0), Prec::Product),
            Node::Pow(a, b) => {
                let a = if latex {
                    self.latex_power_base(a)
                } else {
                    self.expr(a, Prec::Atom)
                };
                let b = self.expr(b, if latex { Prec::Sum } else { Prec::Atom });
                let s = if latex {
                    format!("{a}^{{{b}}}")
                } else {
                    format!("{a}^{b}")
                };
                (s, Prec::Power)
            }
            Node::Func(f, a) => {
                let arg = self.expr(a, Prec::Sum);
                let s = if latex {
                    match f {
                        Func::Sqrt => format!("\\sqrt{{{arg}}}"),
                        Func::Exp => format!("e^{{{arg}}}"),
                        _ => {
                            let name = operator_name(f).expect("every other function is one");
                            if self.is_atomic(a) {
                                after_command(name, &arg)
                            } else {
                                format!("{name}\\left({arg}\\right)")
                            }
                        }
                    }
                } else {
                    format!("{}({arg})", f.name())
                };
                (s, Prec::Atom)
            }
            Node::Atan2(y, x) => {
                let y = self.expr(y, Prec::Sum);
                let x = self.expr(x, Prec::Sum);
                let s = if latex {
                    format!("\\operatorname{{atan2}}\\left({y}, {x}\\right)")
                } else {
                    format!("atan2({y}, {x})")
                };
                (s, Prec::Atom)
            }
        };
        self.wrap(s, prec, min)
    }

    /// `k·t` inside a sum, with `k > 0`.
    fn term(&self, t: Id, k: f64) -> String {
        if let Node::Mul(factors) = self.g.node(t)
            && self.shared.number(t).is_none()
        {
            return self.product(factors, k);
        }
        let body = self.expr(t, Prec::Product);
        if k == 1.0 {
            body
        } else {
            let n = self.number(k);
            match self.style {
                Style::Text => format!("{n}*{body}"),
                Style::Latex => format!("{n} {body}"),
            }
        }
    }

    fn power(&self, f: Id, e: i32) -> String {
        match (e, self.style) {
            (1, _) => self.expr(f, Prec::Atom),
            (_, Style::Text) => {
                let base = self.expr(f, Prec::Atom);
                format!("{base}^{e}")
            }
            (_, Style::Latex) => {
                // sin²θ reads better than (sin θ)², and `\sinh\theta^{2}`
                // would read as sinh(θ²).
                if self.shared.number(f).is_none()
                    && let Node::Func(func, a) = *self.g.node(f)
                    && let Some(name) = operator_name(func)
                    && self.is_atomic(a)
                {
                    let arg = self.expr(a, Prec::Atom);
                    format!("{name}^{{{e}}}{arg}")
                } else {
                    let base = self.latex_power_base(f);
                    format!("{base}^{{{e}}}")
                }
            }
        }
    }

    /// The base of a power in LaTeX: parenthesized if it is itself a power
    /// (`e^{x}`: a second superscript is an error) or a function of a bare
    /// argument (`\sin x^{2}` reads as sin x²).
    fn latex_power_base(&self, f: Id) -> String {
        let base = self.expr(f, Prec::Atom);
        if self.shared.number(f).is_some() {
            return base;
        }
        let wrap = match *self.g.node(f) {
            Node::Func(Func::Exp, _) => true,
            Node::Func(func, a) => operator_name(func).is_some() && self.is_atomic(a),
            _ => false,
        };
        if wrap {
            format!("\\left({base}\\right)")
        } else {
            base
        }
    }

    /// `k · Π f^e` with `k > 0`.
    fn product(&self, factors: &[(Id, i32)], k: f64) -> String {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for &(f, e) in factors {
            let s = self.power(f, e.abs());
            if e > 0 { num.push(s) } else { den.push(s) }
        }
        let (kn, kd) = match fraction(k) {
            Some((p, q)) => (p as f64, q as f64),
            None => (k, 1.0),
        };
        match self.style {
            Style::Text => {
                let mut parts = Vec::new();
                if k != 1.0 {
                    parts.push(self.number(k));
                }
                parts.extend(num);
                let n = if parts.is_empty() {
                    "1".to_string()
                } else {
                    parts.join("*")
                };
                match den.len() {
                    0 => n,
                    1 => format!("{n}/{}", den[0]),
                    _ => format!("{n}/({})", den.join("*")),
                }
            }
            Style::Latex => {
                let mut top = Vec::new();
                if kn != 1.0 {
                    top.push(self.number(kn));
                }
                top.extend(num);
                let mut bottom = Vec::new();
                if kd != 1.0 {
                    bottom.push(self.number(kd));
                }
                bottom.extend(den);
                let t = if top.is_empty() {
                    "1".to_string()
                } else {
                    top.join(" ")
                };
                if bottom.is_empty() {
                    t
                } else {
                    format!("\\frac{{{t}}}{{{}}}", bottom.join(" "))
                }
            }
        }
    }
}
