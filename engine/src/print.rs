//! The derived equations in readable form: plain text and LaTeX.
//!
//! Expressions are printed as trees (shared subterms written out where they
//! occur), so they read like a hand derivation. Coefficients that are simple
//! fractions print as fractions (`1/12`, not `0.08333333333333333`). An
//! expression whose text would exceed [`MAX_CHARS`] prints as a note with its
//! node count instead, so printing never dominates a large derivation.

use crate::expr::{Func, Graph, Id, Node, Sym};

/// Longest expression text printed in full.
pub const MAX_CHARS: usize = 4000;

/// Names of symbols for printing.
pub struct Names<'a> {
    /// Parameter names.
    pub params: &'a [String],
    /// Coordinate names.
    pub coords: &'a [String],
    /// Input names.
    pub inputs: &'a [String],
}

/// Output flavour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// `0.5*l*mr*cos(theta1)`.
    Text,
    /// `\frac{1}{2} l m_{r} \cos\theta_{1}`.
    Latex,
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

struct Printer<'a> {
    g: &'a Graph,
    names: &'a Names<'a>,
    style: Style,
    budget: usize,
}

/// Prints one expression.
pub fn print(g: &Graph, names: &Names, id: Id, style: Style) -> String {
    let mut p = Printer {
        g,
        names,
        style,
        budget: MAX_CHARS,
    };
    match p.expr(id, Prec::Sum) {
        Some(s) => s,
        None => {
            let n = g.reachable(&[id]).len();
            match style {
                Style::Text => format!("(too large to print: {n} nodes)"),
                Style::Latex => format!("\\text{{(too large to print: {n} nodes)}}"),
            }
        }
    }
}

/// A coefficient as a fraction `p/q` with small `q`, if it is one exactly.
fn fraction(k: f64) -> Option<(i64, i64)> {
    for q in 1..=1000i64 {
        let p = k * q as f64;
        if p.abs() < 1e9 && p == p.round() && (p.round() / q as f64) == k {
            return Some((p as i64, q));
        }
    }
    None
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Phi", "Psi", "Omega",
];

/// `theta1` → `\theta_{1}`, `mb` → `m_{b}`, `x` → `x`, `f_left` → `f_{left}`,
/// `theta[3]` → `\theta_{3}`.
pub fn latex_name(name: &str) -> String {
    // An element of an indexed name: `theta[3]` → `\theta_{3}`.
    if let Some(base) = name.strip_suffix(']').and_then(|n| n.split_once('[')) {
        let (base, index) = base;
        let l = latex_name(base);
        return match l.find('_') {
            Some(_) => format!("{{{l}}}_{{{index}}}"),
            None => format!("{l}_{{{index}}}"),
        };
    }
    let (base, sub) = match name.find(|c: char| c == '_' || c.is_ascii_digit()) {
        Some(i) if i > 0 => {
            let rest = &name[i..];
            (&name[..i], rest.trim_start_matches('_'))
        }
        _ => (name, ""),
    };
    let (base, sub) = match base.char_indices().nth(1) {
        // Two-letter names like `mb` read as m with subscript b.
        Some((i, _))
            if sub.is_empty()
                && !GREEK.contains(&base)
                && base.chars().count() == 2
                && !base.starts_with('_') =>
        {
            (&base[..i], &base[i..])
        }
        _ => (base, sub),
    };
    let base = if GREEK.contains(&base) {
        format!("\\{base}")
    } else if base.chars().count() == 1 && base != "_" {
        base.to_string()
    } else {
        // Only a name that starts with `_` has one in its base.
        format!("\\mathrm{{{}}}", base.replace('_', "\\_"))
    };
    if sub.is_empty() {
        base
    } else {
        format!("{base}_{{{}}}", sub.replace('_', "\\_"))
    }
}

/// The LaTeX operator name of a function written before its argument
/// (`\sin x`), or `None` for `\sqrt{x}` and `e^{x}`.
fn operator_name(f: Func) -> Option<&'static str> {
    Some(match f {
        Func::Sin => "\\sin",
        Func::Cos => "\\cos",
        Func::Tan => "\\tan",
        Func::Asin => "\\arcsin",
        Func::Acos => "\\arccos",
        Func::Atan => "\\arctan",
        Func::Sinh => "\\sinh",
        Func::Cosh => "\\cosh",
        Func::Tanh => "\\tanh",
        Func::Ln => "\\ln",
        Func::Sqrt | Func::Exp => return None,
    })
}

/// Where the subscript of a name in LaTeX starts: its first `_` that is not
/// an escaped `\_`.
fn subscript_start(latex: &str) -> Option<usize> {
    latex
        .char_indices()
        .find(|&(i, c)| c == '_' && !latex[..i].ends_with('\\'))
        .map(|(i, _)| i)
}

/// A command followed by its argument: `\cos x`, `\cos\theta`. A letter
/// right after a command name would extend the name (`\cosx`), so a space
/// goes between them.
fn after_command(command: &str, arg: &str) -> String {
    if arg.starts_with(char::is_alphabetic) {
        format!("{command} {arg}")
    } else {
        format!("{command}{arg}")
    }
}

impl Printer<'_> {
    fn charge(&mut self, s: String) -> Option<String> {
        self.budget = self.budget.checked_sub(s.len())?;
        Some(s)
    }

    fn sym(&self, s: Sym) -> String {
        let latex = self.style == Style::Latex;
        match s {
            Sym::Time => "t".into(),
            Sym::Param(i) => self.name(&self.names.params[i as usize]),
            Sym::Coord(i) => self.name(&self.names.coords[i as usize]),
            Sym::Input(i) => self.name(&self.names.inputs[i as usize]),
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

    fn expr(&mut self, id: Id, min: Prec) -> Option<String> {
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
                    let body = self.term(t, k.abs())?;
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
            Node::Mul(factors) => (self.product(&factors, 1.0)?, Prec::Product),
            Node::Pow(a, b) => {
                let a = if latex {
                    self.latex_power_base(a)?
                } else {
                    self.expr(a, Prec::Atom)?
                };
                let b = self.expr(b, if latex { Prec::Sum } else { Prec::Atom })?;
                let s = if latex {
                    format!("{a}^{{{b}}}")
                } else {
                    format!("{a}^{b}")
                };
                (s, Prec::Power)
            }
            Node::Func(f, a) => {
                let arg = self.expr(a, Prec::Sum)?;
                let s = if latex {
                    match f {
                        Func::Sqrt => format!("\\sqrt{{{arg}}}"),
                        Func::Exp => format!("e^{{{arg}}}"),
                        _ => {
                            let name = operator_name(f).expect("every other function is one");
                            let atomic = matches!(self.g.node(a), Node::Sym(_));
                            if atomic {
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
                let y = self.expr(y, Prec::Sum)?;
                let x = self.expr(x, Prec::Sum)?;
                let s = if latex {
                    format!("\\operatorname{{atan2}}\\left({y}, {x}\\right)")
                } else {
                    format!("atan2({y}, {x})")
                };
                (s, Prec::Atom)
            }
        };
        let s = self.wrap(s, prec, min);
        self.charge(s)
    }

    /// `k·t` inside a sum, with `k > 0`.
    fn term(&mut self, t: Id, k: f64) -> Option<String> {
        if let Node::Mul(factors) = self.g.node(t).clone() {
            return self.product(&factors, k);
        }
        let body = self.expr(t, Prec::Product)?;
        Some(if k == 1.0 {
            body
        } else {
            let n = self.number(k);
            match self.style {
                Style::Text => format!("{n}*{body}"),
                Style::Latex => format!("{n} {body}"),
            }
        })
    }

    fn power(&mut self, f: Id, e: i32) -> Option<String> {
        match (e, self.style) {
            (1, _) => self.expr(f, Prec::Atom),
            (_, Style::Text) => {
                let base = self.expr(f, Prec::Atom)?;
                Some(format!("{base}^{e}"))
            }
            (_, Style::Latex) => {
                // sin²θ reads better than (sin θ)², and `\sinh\theta^{2}`
                // would read as sinh(θ²).
                if let Node::Func(func, a) = *self.g.node(f)
                    && let Some(name) = operator_name(func)
                    && matches!(self.g.node(a), Node::Sym(_))
                {
                    let arg = self.expr(a, Prec::Atom)?;
                    Some(format!("{name}^{{{e}}}{arg}"))
                } else {
                    let base = self.latex_power_base(f)?;
                    Some(format!("{base}^{{{e}}}"))
                }
            }
        }
    }

    /// The base of a power in LaTeX: parenthesized if it is itself a power
    /// (`e^{x}`: a second superscript is an error) or a function of a bare
    /// argument (`\sin x^{2}` reads as sin x²).
    fn latex_power_base(&mut self, f: Id) -> Option<String> {
        let base = self.expr(f, Prec::Atom)?;
        let wrap = match *self.g.node(f) {
            Node::Func(Func::Exp, _) => true,
            Node::Func(func, a) => {
                operator_name(func).is_some() && matches!(self.g.node(a), Node::Sym(_))
            }
            _ => false,
        };
        Some(if wrap {
            format!("\\left({base}\\right)")
        } else {
            base
        })
    }

    /// `k · Π f^e` with `k > 0`.
    fn product(&mut self, factors: &[(Id, i32)], k: f64) -> Option<String> {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for &(f, e) in factors {
            let s = self.power(f, e.abs())?;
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
                Some(match den.len() {
                    0 => n,
                    1 => format!("{n}/{}", den[0]),
                    _ => format!("{n}/({})", den.join("*")),
                })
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
                Some(if bottom.is_empty() {
                    t
                } else {
                    format!("\\frac{{{t}}}{{{}}}", bottom.join(" "))
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_in_latex() {
        assert_eq!(latex_name("theta1"), "\\theta_{1}");
        assert_eq!(latex_name("mb"), "m_{b}");
        assert_eq!(latex_name("x"), "x");
        assert_eq!(latex_name("f_left"), "f_{left}");
        assert_eq!(latex_name("mass"), "\\mathrm{mass}");
    }

    #[test]
    fn fractions() {
        assert_eq!(fraction(1.0 / 12.0), Some((1, 12)));
        assert_eq!(fraction(-0.5), Some((-1, 2)));
        assert_eq!(fraction(std::f64::consts::PI), None);
    }

    #[test]
    fn prints_a_sum_of_products() {
        let mut g = Graph::new();
        let params = vec!["l".to_string(), "mr".to_string()];
        let coords = vec!["theta1".to_string()];
        let names = Names {
            params: &params,
            coords: &coords,
            inputs: &[],
        };
        let l = g.sym(Sym::Param(0));
        let m = g.sym(Sym::Param(1));
        let th = g.sym(Sym::Coord(0));
        let c = g.func(Func::Cos, th);
        let lm = g.mul(l, m);
        let p = g.mul(lm, c);
        let e = g.scale(p, 0.5);
        assert_eq!(print(&g, &names, e, Style::Text), "1/2*l*mr*cos(theta1)");
        assert_eq!(
            print(&g, &names, e, Style::Latex),
            "\\frac{l m_{r} \\cos\\theta_{1}}{2}"
        );
    }
}
