//! The derived equations in readable form: plain text and LaTeX.
//!
//! Expressions print as a person would write them out: as trees, except
//! that a subexpression used more than once and long enough to be worth it
//! ([`Shared`] decides) gets a name, `c₁` in text and `c_{1}` in LaTeX,
//! defined on its own line before the first expression that uses it. So
//! small equations read inline exactly as derived, and a large system prints
//! in size proportional to its DAG instead of its (exponential) tree, with
//! no size limit. Coefficients that are simple fractions print as fractions
//! (`1/12`, not `0.08333333333333333`).

mod latex;
mod printer;
mod shared;

pub use latex::latex_name;
pub use shared::{LONG_ROOT_NODES, MAX_INLINE_DEPTH, SHARE_MIN_NODES, Shared};

use crate::expr::{Graph, Id};
use printer::Printer;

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

/// Expressions of one graph printed in one style with one choice of names.
pub struct Sheet<'a> {
    printer: Printer<'a>,
    /// No names, for the roots [`Shared::is_short`] prints in full.
    none: &'a Shared,
}

/// The choice of no names.
static NO_NAMES: std::sync::LazyLock<Shared> = std::sync::LazyLock::new(Shared::none);

impl<'a> Sheet<'a> {
    /// A sheet printing with the names of `shared`.
    pub fn new(g: &'a Graph, names: &'a Names<'a>, shared: &'a Shared, style: Style) -> Self {
        Sheet {
            printer: Printer {
                g,
                names,
                style,
                shared,
            },
            none: &NO_NAMES,
        }
    }

    /// `id` written out at its top: in full if it is a short root, else
    /// with its named subexpressions by name.
    fn top(&self, id: Id) -> String {
        let p = &self.printer;
        if p.shared.is_short(id) {
            Printer {
                shared: self.none,
                ..*p
            }
            .top(id)
        } else {
            p.top(id)
        }
    }

    /// The name numbered `k`: `c₁`, `c_{1}`.
    pub fn name(&self, k: usize) -> String {
        self.printer.name_of(k)
    }

    /// What the name numbered `k` stands for, its own named subexpressions
    /// by name.
    pub fn definition(&self, k: usize) -> String {
        self.printer.top(self.printer.shared.def(k))
    }

    /// The right-hand side of a line `lhs = …` for `id`: its name if it has
    /// one (defined on an earlier line), else written out, its named
    /// subexpressions by name.
    pub fn line(&self, id: Id) -> String {
        match self.printer.shared.number(id) {
            Some(k) => self.name(k),
            None => self.top(id),
        }
    }

    /// `id` on its own: written out with the definitions of the names it
    /// uses after it, `… , where c₁ = …; c₂ = …` (in LaTeX
    /// `…,\quad\text{where } c_{1} = …,\; c_{2} = …`), or just written out if
    /// it uses none.
    pub fn entry(&self, id: Id) -> String {
        let p = &self.printer;
        let mut s = self.top(id);
        if p.shared.is_short(id) {
            return s;
        }
        let used = p.shared.used_by(p.g, id);
        for (i, &k) in used.iter().enumerate() {
            let (lead, sep) = match p.style {
                Style::Text => (", where ", "; "),
                Style::Latex => (",\\quad\\text{where } ", ",\\; "),
            };
            s.push_str(if i == 0 { lead } else { sep });
            s.push_str(&self.name(k));
            s.push_str(" = ");
            s.push_str(&self.definition(k));
        }
        s
    }
}

/// Prints one expression on its own: written out, with names for its shared
/// subexpressions defined after it (see [`Sheet::entry`]).
pub fn print(g: &Graph, names: &Names, id: Id, style: Style) -> String {
    let shared = Shared::choose(g, names, &[id]);
    Sheet::new(g, names, &shared, style).entry(id)
}

#[cfg(test)]
mod tests {
    use super::printer::fraction;
    use super::*;
    use crate::expr::{Func, Sym};

    #[test]
    fn fractions() {
        assert_eq!(fraction(1.0 / 12.0), Some((1, 12)));
        assert_eq!(fraction(-0.5), Some((-1, 2)));
        assert_eq!(fraction(std::f64::consts::PI), None);
        // Round-off of a product of fractions, within a few ulps of 1/6 and
        // 1/15; a number written with a dozen digits stays a decimal.
        assert_eq!(fraction(0.16666666666666669), Some((1, 6)));
        assert_eq!(fraction((1.0 / 3.0) * (1.0 / 5.0)), Some((1, 15)));
        assert_eq!(fraction(0.333333333333), None);
        // Nested integrals (issue 29): 1/21 7.8 ulps off, a denominator
        // above 1000, and 31/30 whose double is 279/270's, in lowest terms.
        assert_eq!(fraction(0.04761904761904767), Some((1, 21)));
        assert_eq!(fraction(0.07363636363636364), Some((81, 1100)));
        assert_eq!(fraction(-0.07363636363636364), Some((-81, 1100)));
        assert_eq!(fraction(279.0 / 270.0), Some((31, 30)));
        // Still no fraction: π and e to their digits, and 1/21 far off.
        assert_eq!(fraction(std::f64::consts::E), None);
        assert_eq!(fraction(0.0476190476190), None);
        assert_eq!(fraction(0.047619047619050), None);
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
