//! What an unknown name is reported as: a velocity spelled `x_dot` (said
//! once, with the `dt(x)` to write instead), or an unknown identifier with
//! the closest known name when it looks like a typo.

use syn::Expr;

use super::{Lowerer, Value};
use crate::expr::{Id, Kinds};

impl Lowerer<'_> {
    /// Reports the unknown name `ident` and returns a stand-in, so lowering
    /// goes on and the other unknown names are reported too. A velocity
    /// spelled `x_dot` is reported at its first use only: every use has the
    /// same fix.
    pub(super) fn unknown(&mut self, ident: &syn::Ident) -> Value {
        let name = ident.to_string();
        if let Some((dt, like)) = self.velocity_spelling(&name, None) {
            return self.unknown_velocity(ident, &dt, &like);
        } else if self.integrating.contains(&name) {
            let msg = format!(
                "`{name}` is the variable of the enclosing `integral`, which a user function \
                 does not see (it sees the names declared before it): pass it as an argument, \
                 `|.., {name}| ...`"
            );
            self.recovered.push(syn::Error::new(ident.span(), msg));
        } else if self.integrated.contains(&name) {
            let msg = format!(
                "`{name}` is the variable of an `integral(a..b, |{name}| ...)` and exists only \
                 inside that closure; the integral's value no longer depends on it"
            );
            self.recovered.push(syn::Error::new(ident.span(), msg));
        } else {
            let mut msg = format!(
                "unknown identifier `{name}`; expected a parameter (struct field), coordinate, \
                 input, `t` or a `let` binding"
            );
            if let Some(s) = suggest(&name, &self.all_names()) {
                msg.push_str(&format!(": did you mean `{s}`?"));
            }
            self.recovered.push(syn::Error::new(ident.span(), msg));
        }
        self.placeholder()
    }

    /// `theta_dot[i]` for `dt(theta[i])`: if `base` is an unbound name that
    /// spells a velocity, reports it (once) and returns a stand-in.
    pub(super) fn indexed_velocity(&mut self, base: &Expr, index: &Expr) -> Option<Value> {
        let Expr::Path(p) = base else {
            return None;
        };
        let ident = p.path.get_ident().filter(|_| p.qself.is_none())?;
        let name = ident.to_string();
        if self.is_bound(&name) {
            return None;
        }
        let (dt, like) = self.velocity_spelling(&name, Some(index))?;
        Some(self.unknown_velocity(ident, &dt, &like))
    }

    /// The error for a velocity spelled `ident` that means `dt`, at its
    /// first use only, and a stand-in of the shape of `like` (what `dt`
    /// would give), so that no use of it sets off a follow-on error.
    fn unknown_velocity(&mut self, ident: &syn::Ident, dt: &str, like: &Value) -> Value {
        let name = ident.to_string();
        if !self.velocities_said.contains(&name) {
            let of = &dt["dt(".len()..dt.len() - 1];
            let msg = format!(
                "unknown identifier `{name}`; write the velocity as `{dt}`, the time derivative \
                 of `{of}` (said once, at the first use of `{name}`)"
            );
            self.recovered.push(syn::Error::new(ident.span(), msg));
            self.velocities_said.push(name);
        }
        let stand_in = self.placeholder_id();
        shaped_like(like, stand_in)
    }

    /// The `dt(...)` that an unbound `name` (indexed by `index`, if given)
    /// means, if it is a bound name with `_dot` (or `dot`) appended and that
    /// name moves (depends on a coordinate or on time, and on no velocity or
    /// input): `x_dot` → `dt(x)`, `theta_dot[i]` → `dt(theta[i])`,
    /// `theta_0_dot` → `dt(theta[0])`; with the value whose shape `dt` of it
    /// has.
    fn velocity_spelling(&self, name: &str, index: Option<&Expr>) -> Option<(String, Value)> {
        let base = name
            .strip_suffix("_dot")
            .or_else(|| name.strip_suffix("dot"))
            .filter(|b| !b.is_empty())?;
        let index = index.map(|ix| quote::quote!(#ix).to_string());
        if let Some(v) = self.lookup(base) {
            if !self.moves(v) {
                return None;
            }
            return Some(match (v, index) {
                (Value::Scalar(_), _) => (format!("dt({base})"), v.clone()),
                (Value::Vector(x), Some(ix)) => {
                    (format!("dt({base}[{ix}])"), Value::Scalar(*x.first()?))
                }
                (Value::Array(a), Some(ix)) => (format!("dt({base}[{ix}])"), a.first()?.clone()),
                (Value::Vector(_), None) => (format!("dt({base})"), v.clone()),
                (Value::Array(a), None) => (format!("dt({base}[i])"), a.first()?.clone()),
                (Value::Matrix(m), Some(ix)) => {
                    (format!("dt({base}[{ix}])"), Value::Vector(m.row(0)))
                }
                (Value::Matrix(_), None) => (format!("dt({base})"), v.clone()),
                (Value::Function(_), _) => return None,
            });
        }
        // `theta_0_dot`, the local name of `theta[0]`.
        let (stem, k) = base.rsplit_once('_')?;
        if k.is_empty() || !k.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let k: usize = k.parse().ok()?;
        let v = self.lookup(stem)?;
        let element = match v {
            Value::Vector(x) => Value::Scalar(*x.get(k)?),
            Value::Array(a) => a.get(k)?.clone(),
            Value::Matrix(m) if k < m.rows => Value::Vector(m.row(k)),
            Value::Scalar(_) | Value::Matrix(_) | Value::Function(_) => return None,
        };
        self.moves(&element)
            .then(|| (format!("dt({stem}[{k}])"), element))
    }

    /// True if `dt` of `v` is defined and can be nonzero.
    fn moves(&self, v: &Value) -> bool {
        let mut kinds = 0;
        let mut each = |v: &Value| match v {
            Value::Scalar(x) => kinds |= self.g.kinds(*x).0,
            Value::Vector(xs) => xs.iter().for_each(|x| kinds |= self.g.kinds(*x).0),
            Value::Matrix(m) => m.entries.iter().for_each(|x| kinds |= self.g.kinds(*x).0),
            Value::Array(_) | Value::Function(_) => {}
        };
        match v {
            Value::Array(a) => a.iter().for_each(&mut each),
            v => each(v),
        }
        let k = Kinds(kinds);
        k.has(Kinds::COORD | Kinds::TIME) && !k.has(Kinds::VEL | Kinds::INPUT)
    }
}

/// `like` with every scalar replaced by `x`.
fn shaped_like(like: &Value, x: Id) -> Value {
    match like {
        Value::Scalar(_) | Value::Function(_) => Value::Scalar(x),
        Value::Vector(v) => Value::Vector(vec![x; v.len()]),
        Value::Array(a) => Value::Array(a.iter().map(|v| shaped_like(v, x)).collect()),
        Value::Matrix(m) => Value::Matrix(super::Matrix {
            entries: vec![x; m.entries.len()],
            frame: None,
            ..m.clone()
        }),
    }
}

/// The closest known name, if it is close enough to be a likely typo.
pub(super) fn suggest(name: &str, known: &[String]) -> Option<String> {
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
