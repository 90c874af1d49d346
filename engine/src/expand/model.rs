//! The model checks: the struct's fields become parameters, the declared
//! names become elements (`theta[N]` expanded to `theta[0]` ..), every name
//! is checked unique, and every error is collected at its token.

use std::collections::HashMap;

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

use super::signature::lit;
use crate::expr::Id;
use crate::lower::Value;
use crate::parse::{Attr, ConstDecl, NameDecl, Scalar, Size};

/// The checked shape of a system: names and where they came from.
pub struct Model {
    /// The struct.
    pub name: Ident,
    /// Parameters, in field order; an array field `m: [f64; N]` gives
    /// `m[0]` .. `m[N - 1]`.
    pub params: Vec<Elem>,
    /// Coordinates, in order; `theta[N]` gives `theta[0]` .. `theta[N - 1]`.
    pub coords: Vec<Elem>,
    /// Inputs, in order.
    pub inputs: Vec<Elem>,
    /// Rust constants that array fields name as their length, with the
    /// value the attribute gives them, checked at compile time.
    pub const_checks: Vec<(Ident, i64)>,
    /// Path of the facade crate.
    pub krate: TokenStream,
    /// The floating-point type of the parameters and the generated code.
    pub scalar: Scalar,
}

/// One scalar of the system: a parameter, coordinate or input, or one
/// element `theta[k]` of an indexed one.
#[derive(Debug, Clone)]
pub struct Elem {
    /// The declared name: the field, or the family `theta`.
    pub base: Ident,
    /// The element's index in its family, if indexed.
    pub index: Option<usize>,
    /// The column of an entry of a matrix parameter `[[f64; 3]; 3]`, whose
    /// row is `index`.
    pub column: Option<usize>,
    /// The local the generated code binds it to: `theta`, or `theta_0`
    /// for `theta[0]`.
    pub local: Ident,
}

impl Elem {
    fn plain(base: &Ident) -> Elem {
        Elem {
            base: base.clone(),
            index: None,
            column: None,
            local: base.clone(),
        }
    }

    fn indexed(base: &Ident, k: usize) -> Elem {
        Elem {
            base: base.clone(),
            index: Some(k),
            column: None,
            local: format_ident!("{}_{}", base, k),
        }
    }

    fn entry(base: &Ident, i: usize, j: usize) -> Elem {
        Elem {
            base: base.clone(),
            index: Some(i),
            column: Some(j),
            local: format_ident!("{}_{}_{}", base, i, j),
        }
    }

    /// The name users see, in `COORDINATES` and `EQUATIONS`: `theta` or
    /// `theta[0]`.
    pub fn name(&self) -> String {
        match (self.index, self.column) {
            (None, _) => self.base.to_string(),
            (Some(k), None) => format!("{}[{k}]", self.base),
            (Some(i), Some(j)) => format!("{}[{i}][{j}]", self.base),
        }
    }

    /// How generated code reads a parameter: `self.m` or `self.m[0]`.
    pub(super) fn field(&self) -> TokenStream {
        let base = &self.base;
        match (self.index, self.column) {
            (None, _) => quote!(self.#base),
            (Some(k), None) => {
                let k = lit(k);
                quote!(self.#base[#k])
            }
            (Some(i), Some(j)) => {
                let (i, j) = (lit(i), lit(j));
                quote!(self.#base[#i][#j])
            }
        }
    }
}

/// The most elements an indexed name may have.
pub const MAX_INDEXED: usize = 10_000;

/// Expands declared names into elements, resolving lengths; false if a
/// length was in error.
fn elements(list: &[NameDecl], consts: &[ConstDecl], errors: &mut Errors) -> (Vec<Elem>, bool) {
    let mut out = Vec::new();
    let mut ok = true;
    for d in list {
        match &d.size {
            None => out.push(Elem::plain(&d.ident)),
            Some(size) => match resolve_size(size, consts, errors) {
                Some(n) => out.extend((0..n).map(|k| Elem::indexed(&d.ident, k))),
                None => ok = false,
            },
        }
    }
    (out, ok)
}

fn resolve_size(size: &Size, consts: &[ConstDecl], errors: &mut Errors) -> Option<usize> {
    let (n, span) = match size {
        Size::Literal(l) => match l.base10_parse::<usize>() {
            Ok(n) if matches!(l.suffix(), "" | "usize") => (n, l.span()),
            _ => {
                errors.push(syn::Error::new(
                    l.span(),
                    "a length is a non-negative integer (`usize`)",
                ));
                return None;
            }
        },
        Size::Const(id) => match consts.iter().rev().find(|c| c.name == *id) {
            Some(c) => (usize::try_from(c.value).unwrap_or(usize::MAX), id.span()),
            None => {
                errors.push(syn::Error::new(
                    id.span(),
                    format!(
                        "unknown constant `{id}`; declare it in the attribute: `const {id} = 5`"
                    ),
                ));
                return None;
            }
        },
    };
    if n > MAX_INDEXED {
        errors.push(syn::Error::new(
            span,
            format!("an indexed name has at most {MAX_INDEXED} elements"),
        ));
        return None;
    }
    Some(n)
}

impl Model {
    pub(super) fn new(attr: &Attr, item: &syn::ItemStruct, errors: &mut Errors) -> Option<Model> {
        let krate = match &attr.krate {
            Some(p) => quote!(#p),
            None => quote!(::lagrangian),
        };
        let scalar = attr.scalar.map_or(Scalar::F64, |(_, s)| s);
        let sc = scalar.name();
        if !item.generics.params.is_empty() {
            errors.push(syn::Error::new_spanned(
                &item.generics,
                format!("`#[lagrangian]` structs cannot be generic: parameters are `{sc}` fields"),
            ));
        }
        let mut params = Vec::new();
        let mut const_checks = Vec::new();
        let mut fields = Vec::new();
        match &item.fields {
            syn::Fields::Named(named) => {
                for f in &named.named {
                    let ident = f.ident.clone().expect("named field");
                    if ident == "t" {
                        // Declarations read `t` as time, so this field
                        // could never be used: refuse it rather than ignore it.
                        errors.push(syn::Error::new(
                            ident.span(),
                            "a parameter field cannot be named `t`: `t` is time in \
                             `#[lagrangian(...)]`; rename the field `t`",
                        ));
                        continue;
                    }
                    fields.push(ident.clone());
                    if is_float(&f.ty, sc) {
                        params.push(Elem::plain(&ident));
                    } else if let Some(ok) = float_matrix(&f.ty, sc) {
                        if !ok {
                            errors.push(syn::Error::new_spanned(
                                &f.ty,
                                format!(
                                    "matrix parameter `{ident}` must be `[[{sc}; 3]; 3]` (an \
                                     inertia tensor, products of inertia off the diagonal)"
                                ),
                            ));
                        }
                        for i in 0..3 {
                            params.extend((0..3).map(|j| Elem::entry(&ident, i, j)));
                        }
                    } else if let Some(len) = float_array(&f.ty, sc) {
                        let size = match len {
                            Ok(l) => Size::Literal(l),
                            Err(id) => Size::Const(id),
                        };
                        if let Some(n) = resolve_size(&size, &attr.consts, errors) {
                            if let Size::Const(id) = &size {
                                const_checks.push((id.clone(), n as i64));
                            }
                            params.extend((0..n).map(|k| Elem::indexed(&ident, k)));
                        }
                    } else {
                        errors.push(syn::Error::new_spanned(
                            &f.ty,
                            format!(
                                "parameter field `{ident}` must be `{sc}`: the struct's fields are the \
                                 system's physical parameters"
                            ),
                        ));
                        params.push(Elem::plain(&ident));
                    }
                }
            }
            syn::Fields::Unit => {}
            syn::Fields::Unnamed(u) => errors.push(syn::Error::new_spanned(
                u,
                format!(
                    "`#[lagrangian]` needs named `{sc}` fields (the parameters), not a tuple struct"
                ),
            )),
        }
        let coords = match &attr.coordinates {
            None => {
                errors.push(syn::Error::new(
                    Span::call_site(),
                    "missing `coordinates(...)`: declare the generalized coordinates, e.g. \
                     `coordinates(x, theta)`",
                ));
                Vec::new()
            }
            Some((span, c)) => {
                let (c, ok) = elements(c, &attr.consts, errors);
                if c.is_empty() && ok {
                    errors.push(syn::Error::new(*span, "no coordinates declared"));
                }
                c
            }
        };
        let (inputs, _) = elements(&attr.inputs, &attr.consts, errors);
        // A raw identifier's text (`r#type`) is not a valid stem of the
        // generated names (`type_dot`, `type_0`) nor the name users see.
        let coord_decls = attr.coordinates.iter().flat_map(|(_, c)| c);
        for id in attr
            .consts
            .iter()
            .map(|c| &c.name)
            .chain(coord_decls.map(|d| &d.ident))
            .chain(attr.inputs.iter().map(|d| &d.ident))
        {
            if let Some(plain) = id.to_string().strip_prefix("r#") {
                errors.push(syn::Error::new(
                    id.span(),
                    format!(
                        "raw identifier `{id}` cannot name a coordinate, input or `const` of \
                         `#[lagrangian]`: its velocity and element names are built from it; \
                         rename it (e.g. `{plain}_`)"
                    ),
                ));
            }
        }
        // Every name once: parameters, consts, coordinates, inputs, `t`.
        let mut seen: HashMap<String, &'static str> = HashMap::new();
        seen.insert("t".into(), "time");
        for p in &fields {
            seen.insert(p.to_string(), "a parameter (struct field)");
        }
        let declared = |list: &[NameDecl]| list.iter().map(|d| d.ident.clone()).collect::<Vec<_>>();
        let consts: Vec<Ident> = attr.consts.iter().map(|c| c.name.clone()).collect();
        let coord_names = attr
            .coordinates
            .as_ref()
            .map(|(_, c)| declared(c))
            .unwrap_or_default();
        for (list, what) in [
            (&consts, "a `const`"),
            (&coord_names, "a coordinate"),
            (&declared(&attr.inputs), "an input"),
        ] {
            for id in list {
                let s = id.to_string();
                match seen.get(s.as_str()) {
                    Some(&"time") => errors.push(syn::Error::new(
                        id.span(),
                        format!("`t` is time and cannot be used as {what} name"),
                    )),
                    Some(prev) => errors.push(syn::Error::new(
                        id.span(),
                        format!("`{s}` is declared twice: it is already {prev}"),
                    )),
                    None => {
                        seen.insert(s, what);
                    }
                }
            }
        }
        // The generated locals too: `theta[0]` is bound as `theta_0`.
        let mut locals: HashMap<String, String> = HashMap::new();
        for e in params.iter().chain(&coords).chain(&inputs) {
            if let Some(prev) = locals.insert(e.local.to_string(), e.name()) {
                // Equal names are reported above, as declared twice.
                if prev != e.name() {
                    errors.push(syn::Error::new(
                        e.base.span(),
                        format!(
                            "`{prev}` and `{}` are both bound as `{}` in the generated code; \
                             rename one of them",
                            e.name(),
                            e.local
                        ),
                    ));
                }
            }
        }
        velocity_clashes(&params, &coords, &inputs, &attr.consts, errors);
        if attr.kinetic.is_none() {
            errors.push(syn::Error::new(
                Span::call_site(),
                "missing `kinetic = ...`: declare the kinetic energy T(q, dt(q))",
            ));
        }
        if let Some((span, Scalar::F32)) = attr.scalar {
            // The runtime's `Jacobians` and KKT solve are f64.
            for (what, given) in [
                ("jacobians", attr.jacobians.is_some()),
                ("constraints", attr.constraints.is_some()),
                ("velocity_constraints", attr.velocity_constraints.is_some()),
                // A URDF robot's link frames are dropped in f32 (not
                // declared by the user); an `outputs(..)` written is refused.
                ("outputs", attr.outputs_span.is_some()),
            ] {
                if given {
                    errors.push(syn::Error::new(
                        span,
                        format!(
                            "`scalar = f32` emits the inherent methods alone, and `{what}` needs \
                             the runtime's f64 types: declare this system with `scalar = f64` \
                             (the default)"
                        ),
                    ));
                }
            }
        }
        Some(Model {
            name: item.ident.clone(),
            params,
            coords,
            inputs,
            const_checks,
            krate,
            scalar,
        })
    }

    pub(super) fn strings(v: &[Elem]) -> Vec<String> {
        v.iter().map(Elem::name).collect()
    }

    /// The lowering's global names: `x` a scalar, `theta` the vector of
    /// its elements.
    pub(super) fn globals(v: &[Elem], mut sym: impl FnMut(usize) -> Id) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> = Vec::new();
        for (i, e) in v.iter().enumerate() {
            let id = sym(i);
            if e.column.is_some() {
                match out.last_mut() {
                    Some((name, Value::Matrix(m)))
                        if e.base == name.as_str() && m.entries.len() < 9 =>
                    {
                        m.entries.push(id)
                    }
                    _ => out.push((
                        e.base.to_string(),
                        Value::Matrix(crate::lower::Matrix {
                            rows: 3,
                            cols: 3,
                            entries: vec![id],
                            frame: None,
                        }),
                    )),
                }
                continue;
            }
            match (e.index, out.last_mut()) {
                (Some(k), Some((name, Value::Vector(ids)))) if k > 0 && e.base == name.as_str() => {
                    ids.push(id)
                }
                (Some(_), _) => out.push((e.base.to_string(), Value::Vector(vec![id]))),
                (None, _) => out.push((e.base.to_string(), Value::Scalar(id))),
            }
        }
        out
    }
}

/// For a field typed as an array of arrays: whether it is `[[f64; 3]; 3]`
/// (`sc` the scalar's name, `f64` or `f32`).
fn float_matrix(ty: &syn::Type, sc: &str) -> Option<bool> {
    match ty {
        syn::Type::Array(outer) => match &*outer.elem {
            syn::Type::Array(inner) => {
                let three = |e: &syn::Expr| {
                    matches!(e, syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Int(i), .. })
                        if i.base10_digits() == "3" && matches!(i.suffix(), "" | "usize"))
                };
                Some(is_float(&inner.elem, sc) && three(&inner.len) && three(&outer.len))
            }
            syn::Type::Group(g) => float_matrix(
                &syn::Type::Array(syn::TypeArray {
                    elem: g.elem.clone(),
                    ..outer.clone()
                }),
                sc,
            ),
            _ => None,
        },
        syn::Type::Group(g) => float_matrix(&g.elem, sc),
        syn::Type::Paren(p) => float_matrix(&p.elem, sc),
        _ => None,
    }
}

/// Errors at every declared name that is also the name of a coordinate's
/// velocity: `x_dot` (in `EQUATIONS`, and the CSV column of `x`'s
/// velocity), `theta_dot[1]` or the generated local `theta_1_dot`.
fn velocity_clashes(
    params: &[Elem],
    coords: &[Elem],
    inputs: &[Elem],
    consts: &[ConstDecl],
    errors: &mut Errors,
) {
    let mut velocity: HashMap<String, String> = HashMap::new();
    for c in coords {
        let name = match c.index {
            None => format!("{}_dot", c.base),
            Some(k) => format!("{}_dot[{k}]", c.base),
        };
        velocity.insert(name, c.name());
        velocity.insert(format!("{}_dot", c.local), c.name());
    }
    // One error per declared name (a family reports its first clash).
    let mut said: Vec<&Ident> = Vec::new();
    let elems = params.iter().chain(coords).chain(inputs);
    let named = elems
        .flat_map(|e| [(e.name(), &e.base), (e.local.to_string(), &e.base)])
        .chain(consts.iter().map(|c| (c.name.to_string(), &c.name)));
    for (name, id) in named {
        if let Some(of) = velocity.get(&name)
            && !said.contains(&id)
        {
            said.push(id);
            errors.push(syn::Error::new(
                id.span(),
                format!(
                    "`{name}` is the velocity of the coordinate `{of}` (in `EQUATIONS`, the \
                     generated code and CSV columns), so it cannot name another quantity; \
                     rename `{id}`"
                ),
            ));
        }
    }
}

/// The length of an `[f64; LEN]` field: a literal, or a constant's name.
fn float_array(ty: &syn::Type, sc: &str) -> Option<Result<syn::LitInt, Ident>> {
    match ty {
        syn::Type::Array(a) if is_float(&a.elem, sc) => {
            let mut len = &a.len;
            while let syn::Expr::Paren(syn::ExprParen { expr, .. })
            | syn::Expr::Group(syn::ExprGroup { expr, .. }) = len
            {
                len = expr;
            }
            match len {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Int(l),
                    ..
                }) => Some(Ok(l.clone())),
                syn::Expr::Path(p) if p.qself.is_none() => p.path.get_ident().cloned().map(Err),
                _ => None,
            }
        }
        syn::Type::Group(g) => float_array(&g.elem, sc),
        syn::Type::Paren(p) => float_array(&p.elem, sc),
        _ => None,
    }
}

/// Whether `ty` is the scalar `sc` (`f64` or `f32`, also as
/// `core::primitive::f64`).
fn is_float(ty: &syn::Type, sc: &str) -> bool {
    match ty {
        syn::Type::Path(p) if p.qself.is_none() => {
            let segs: Vec<String> = p
                .path
                .segments
                .iter()
                .map(|s| s.ident.to_string())
                .collect();
            let segs: Vec<&str> = segs.iter().map(String::as_str).collect();
            matches!(
                segs.as_slice(),
                [t] | ["core", "primitive", t] | ["std", "primitive", t] if *t == sc
            ) && p.path.segments.iter().all(|s| s.arguments.is_none())
        }
        syn::Type::Group(g) => is_float(&g.elem, sc),
        syn::Type::Paren(p) => is_float(&p.elem, sc),
        _ => false,
    }
}

/// Errors collected across stages.
#[derive(Default)]
pub(super) struct Errors(pub(super) Option<syn::Error>);

impl Errors {
    pub(super) fn push(&mut self, e: syn::Error) {
        match &mut self.0 {
            Some(all) => all.combine(e),
            None => self.0 = Some(e),
        }
    }
}
