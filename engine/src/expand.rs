//! From the attribute and the struct to generated code.
//!
//! Stages: [`crate::parse`] reads the attribute; `Model::new` checks the
//! struct and every name; lowering turns each declaration into the DAG
//! (errors collected, each at its token); [`crate::lagrange`] derives the
//! equations; this module emits the functions, the constants and the
//! `System` impl. On an error the struct is kept and, where the shape of the
//! system is known, stub impls are emitted too, so the user sees the error
//! that matters and not a pile of "no method" errors after it.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::diff::Differentiator;
use crate::emit::{Program, Renderer};
use crate::expr::{Graph, Id, Sym};
use crate::lagrange::{self, Declaration, DeriveError, Equations, Forces, Jacobians};
use crate::lower::{Lowerer, Value};
use crate::parse::{Attr, ConstDecl, Decl, NameDecl, Size};
use crate::print::{self, Names, Style};
use crate::solve::SpdSolve;

/// Expands `#[lagrangian(attr)] item`: the entry point of the proc-macro.
/// Never panics on any input; errors become `compile_error!`s.
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match expand_checked(attr, item.clone()) {
        Ok(tokens) => tokens,
        Err(Failure { error, stub }) => {
            let error = error.to_compile_error();
            let stub = stub.unwrap_or_default();
            quote!(#item #error #stub)
        }
    }
}

/// An expansion error, with stubs for the items a user may already call.
pub struct Failure {
    /// The error(s), each at its token.
    pub error: syn::Error,
    /// Stub impls, when the system's shape is known.
    pub stub: Option<TokenStream>,
}

impl From<syn::Error> for Failure {
    fn from(error: syn::Error) -> Self {
        Failure { error, stub: None }
    }
}

/// Expands, returning the error instead of turning it into tokens.
pub fn expand_checked(attr: TokenStream, item: TokenStream) -> Result<TokenStream, Failure> {
    let derived = Derived::new(attr, item.clone())?;
    let generated = derived.generate();
    Ok(quote!(#item #generated))
}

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
}

/// One scalar of the system: a parameter, coordinate or input, or one
/// element `theta[k]` of an indexed one.
#[derive(Debug, Clone)]
pub struct Elem {
    /// The declared name: the field, or the family `theta`.
    pub base: Ident,
    /// The element's index in its family, if indexed.
    pub index: Option<usize>,
    /// The local the generated code binds it to: `theta`, or `theta_0`
    /// for `theta[0]`.
    pub local: Ident,
}

impl Elem {
    fn plain(base: &Ident) -> Elem {
        Elem {
            base: base.clone(),
            index: None,
            local: base.clone(),
        }
    }

    fn indexed(base: &Ident, k: usize) -> Elem {
        Elem {
            base: base.clone(),
            index: Some(k),
            local: format_ident!("{}_{}", base, k),
        }
    }

    /// The name users see, in `COORDINATES` and `EQUATIONS`: `theta` or
    /// `theta[0]`.
    pub fn name(&self) -> String {
        match self.index {
            None => self.base.to_string(),
            Some(k) => format!("{}[{k}]", self.base),
        }
    }

    /// How generated code reads a parameter: `self.m` or `self.m[0]`.
    fn field(&self) -> TokenStream {
        let base = &self.base;
        match self.index {
            None => quote!(self.#base),
            Some(k) => {
                let k = lit(k);
                quote!(self.#base[#k])
            }
        }
    }
}

/// The most elements an indexed name may have.
pub const MAX_INDEXED: usize = 10_000;

/// Largest written-out solve M q̈ = f, in floating-point operations, that
/// `accelerations` emits; bigger systems call the runtime's Cholesky loop.
/// A dense M takes 3,650 operations at N = 20 and 25,300 at N = 40
/// (`engine/tests/solve.rs`).
pub const MAX_WRITTEN_SOLVE_OPS: usize = 6_000;

/// Most coordinates for which a written-out solve is planned at all (a
/// sparse M can stay under [`MAX_WRITTEN_SOLVE_OPS`] far past a dense one).
pub const MAX_PLANNED_COORDINATES: usize = 200;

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
    fn new(attr: &Attr, item: &syn::ItemStruct, errors: &mut Errors) -> Option<Model> {
        let krate = match &attr.krate {
            Some(p) => quote!(#p),
            None => quote!(::lagrangian),
        };
        if !item.generics.params.is_empty() {
            errors.push(syn::Error::new_spanned(
                &item.generics,
                "`#[lagrangian]` structs cannot be generic: parameters are `f64` fields",
            ));
        }
        let mut params = Vec::new();
        let mut const_checks = Vec::new();
        let mut fields = Vec::new();
        match &item.fields {
            syn::Fields::Named(named) => {
                for f in &named.named {
                    let ident = f.ident.clone().expect("named field");
                    fields.push(ident.clone());
                    if is_f64(&f.ty) {
                        params.push(Elem::plain(&ident));
                    } else if let Some(len) = f64_array(&f.ty) {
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
                                "parameter field `{ident}` must be `f64`: the struct's fields are the \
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
                "`#[lagrangian]` needs named `f64` fields (the parameters), not a tuple struct",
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
        if attr.kinetic.is_none() {
            errors.push(syn::Error::new(
                Span::call_site(),
                "missing `kinetic = ...`: declare the kinetic energy T(q, dt(q))",
            ));
        }
        Some(Model {
            name: item.ident.clone(),
            params,
            coords,
            inputs,
            const_checks,
            krate,
        })
    }

    fn strings(v: &[Elem]) -> Vec<String> {
        v.iter().map(Elem::name).collect()
    }

    /// The lowering's global names: `x` a scalar, `theta` the vector of
    /// its elements.
    fn globals(v: &[Elem], mut sym: impl FnMut(usize) -> Id) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> = Vec::new();
        for (i, e) in v.iter().enumerate() {
            let id = sym(i);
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

/// The length of an `[f64; LEN]` field: a literal, or a constant's name.
fn f64_array(ty: &syn::Type) -> Option<Result<syn::LitInt, Ident>> {
    match ty {
        syn::Type::Array(a) if is_f64(&a.elem) => {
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
        syn::Type::Group(g) => f64_array(&g.elem),
        syn::Type::Paren(p) => f64_array(&p.elem),
        _ => None,
    }
}

fn is_f64(ty: &syn::Type) -> bool {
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
                ["f64"] | ["core", "primitive", "f64"] | ["std", "primitive", "f64"]
            ) && p.path.segments.iter().all(|s| s.arguments.is_none())
        }
        syn::Type::Group(g) => is_f64(&g.elem),
        syn::Type::Paren(p) => is_f64(&p.elem),
        _ => false,
    }
}

/// Errors collected across stages.
#[derive(Default)]
struct Errors(Option<syn::Error>);

impl Errors {
    fn push(&mut self, e: syn::Error) {
        match &mut self.0 {
            Some(all) => all.combine(e),
            None => self.0 = Some(e),
        }
    }
}

/// A derived system: the model, its expressions and its equations.
pub struct Derived {
    /// Names.
    pub model: Model,
    /// The DAG.
    pub graph: Graph,
    /// M, f and the rest.
    pub equations: Equations,
    /// ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for linearization, when the
    /// attribute asks for them (`jacobians`).
    pub jacobians: Option<Jacobians>,
}

impl Derived {
    /// Parses, checks, lowers and derives.
    pub fn new(attr: TokenStream, item: TokenStream) -> Result<Derived, Failure> {
        // Before syn, whose parser recurses once or more per level.
        crate::parse::check_depth(&item)?;
        crate::parse::check_depth(&attr)?;
        let item: syn::ItemStruct = syn::parse2(item).map_err(|e| {
            syn::Error::new(
                e.span(),
                format!("`#[lagrangian]` applies to a struct with named `f64` fields: {e}"),
            )
        })?;
        let attr: Attr = syn::parse2(attr)?;
        let mut errors = Errors::default();
        let model = Model::new(&attr, &item, &mut errors);
        let model = match (model, errors.0.take()) {
            (Some(m), None) => m,
            (Some(m), Some(e)) => {
                // A stub for a generic struct would itself be an error
                // (missing generics), the very pile-up stubs are there to avoid.
                let stub =
                    (!m.coords.is_empty() && item.generics.params.is_empty()).then(|| stub(&m));
                return Err(Failure { error: e, stub });
            }
            (None, e) => return Err(e.expect("an error explains the missing model").into()),
        };
        let stub_of = |m: &Model| Some(stub(m));

        let mut graph = Graph::new();
        let node_budget = attr.node_budget.unwrap_or(Graph::DEFAULT_NODE_BUDGET);
        graph.set_node_budget(node_budget);
        let mut d = Differentiator::new();
        let mut globals = HashMap::new();
        let syms = [
            (&model.params, Sym::Param as fn(u32) -> Sym),
            (&model.coords, Sym::Coord),
            (&model.inputs, Sym::Input),
        ];
        for (list, sym) in syms {
            for (name, v) in Model::globals(list, |i| graph.sym(sym(i as u32))) {
                globals.insert(name, v);
            }
        }
        globals.insert("t".into(), Value::Scalar(graph.sym(Sym::Time)));
        let mut low = Lowerer::new(&mut graph, &mut d, globals, model.coords.len())
            .with_node_budget(node_budget);
        for c in &attr.consts {
            if let Err(e) = low.bind_const(&c.name, c.value) {
                errors.push(e);
            }
        }
        for l in &attr.lets {
            let v = match low.lower(&l.expr) {
                Ok(v) => v,
                Err(e) => {
                    errors.push(e);
                    // A stand-in keeps later uses from piling up errors.
                    low.placeholder()
                }
            };
            if let Err(e) = low.bind_global(&l.name, v) {
                errors.push(e);
            }
        }
        let mut scalar = |decl: &Option<Decl>| -> Option<Id> {
            let decl = decl.as_ref()?;
            match low.scalar(&decl.expr) {
                Ok(id) => Some(id),
                Err(e) => {
                    errors.push(e);
                    None
                }
            }
        };
        let kinetic = scalar(&attr.kinetic);
        let potential = scalar(&attr.potential);
        let power = scalar(&attr.power);
        let dissipation = scalar(&attr.dissipation);
        let forces = match &attr.forces {
            None => None,
            Some(decl) => match low.lower(&decl.expr) {
                Ok(Value::Vector(v)) if v.len() == model.coords.len() => Some(v),
                Ok(Value::Vector(v)) => {
                    errors.push(syn::Error::new_spanned(
                        &decl.expr,
                        format!(
                            "`forces` has {} components but there are {} coordinates",
                            v.len(),
                            model.coords.len()
                        ),
                    ));
                    None
                }
                Ok(Value::Scalar(s)) if model.coords.len() == 1 => Some(vec![s]),
                Ok(Value::Scalar(_) | Value::Array(_)) => {
                    errors.push(syn::Error::new_spanned(
                        &decl.expr,
                        "`forces` must be a vector `[Q1, Q2, ...]`, one per coordinate",
                    ));
                    None
                }
                Err(e) => {
                    errors.push(e);
                    None
                }
            },
        };
        if let Some(e) = errors.0.take() {
            return Err(Failure {
                error: e,
                stub: stub_of(&model),
            });
        }
        let zero = graph.constant(0.0);
        let declaration = Declaration {
            coordinates: model.coords.len(),
            kinetic: kinetic.expect("checked in Model::new"),
            potential: potential.unwrap_or(zero),
            forces: match (power, forces) {
                (Some(p), _) => Forces::Power(p),
                (None, Some(f)) => Forces::Direct(f),
                (None, None) => Forces::None,
            },
            dissipation,
        };
        let equations = lagrange::derive(&mut graph, &mut d, &declaration).map_err(|e| {
            // The whole declaration, first to last token: on stable a joined
            // span (`Spanned::span`) is only the first token.
            let at = |d: &Option<Decl>, msg: String| match d {
                Some(d) => syn::Error::new_spanned(&d.expr, msg),
                None => syn::Error::new(Span::call_site(), msg),
            };
            let (which, msg) = derive_error_message(&e, &model, node_budget);
            let error = match which {
                Which::Kinetic => at(&attr.kinetic, msg),
                Which::Potential => at(&attr.potential, msg),
                Which::Power => at(&attr.power, msg),
                Which::Forces => at(&attr.forces, msg),
                Which::Dissipation => at(&attr.dissipation, msg),
                Which::Whole => syn::Error::new(Span::call_site(), msg),
            };
            Failure {
                error,
                stub: stub_of(&model),
            }
        })?;
        let jacobians = attr.jacobians.map(|_| {
            let j = lagrange::jacobians(&mut graph, &mut d, &equations, model.inputs.len());
            factored_jacobians(&mut graph, j)
        });
        let equations = factored(&mut graph, equations);
        if graph.over_budget() {
            return Err(Failure {
                error: syn::Error::new(
                    Span::call_site(),
                    crate::lower::over_budget_message(node_budget),
                ),
                stub: stub_of(&model),
            });
        }
        Ok(Derived {
            model,
            graph,
            equations,
            jacobians,
        })
    }

    fn names_owned(&self) -> (Vec<String>, Vec<String>, Vec<String>) {
        (
            Model::strings(&self.model.params),
            Model::strings(&self.model.coords),
            Model::strings(&self.model.inputs),
        )
    }

    /// The equations as text (`style = Text`) or LaTeX.
    pub fn equations_text(&self, style: Style) -> String {
        let (params, coords, inputs) = self.names_owned();
        let names = Names {
            params: &params,
            coords: &coords,
            inputs: &inputs,
        };
        let g = &self.graph;
        let eq = &self.equations;
        let pr = |id: Id| print::print(g, &names, id, style);
        let n = coords.len();
        let mut lines = Vec::new();
        match style {
            Style::Text => {
                lines.push(format!("T = {}", pr(eq.kinetic)));
                lines.push(format!("V = {}", pr(eq.potential)));
                for i in 0..n {
                    lines.push(format!("Q[{i}] = {}", pr(eq.forces[i])));
                }
                for i in 0..n {
                    for j in i..n {
                        lines.push(format!("M[{i}][{j}] = {}", pr(eq.mass[i][j])));
                    }
                }
                for i in 0..n {
                    lines.push(format!("f[{i}] = {}", pr(eq.forcing[i])));
                }
                lines.join("\n")
            }
            Style::Latex => {
                lines.push(format!("T &= {}", pr(eq.kinetic)));
                lines.push(format!("V &= {}", pr(eq.potential)));
                for i in 0..n {
                    lines.push(format!("Q_{{{}}} &= {}", i + 1, pr(eq.forces[i])));
                }
                for i in 0..n {
                    for j in i..n {
                        lines.push(format!("M_{{{}{}}} &= {}", i + 1, j + 1, pr(eq.mass[i][j])));
                    }
                }
                for i in 0..n {
                    lines.push(format!("f_{{{}}} &= {}", i + 1, pr(eq.forcing[i])));
                }
                format!(
                    "\\begin{{aligned}}\n{}\n\\end{{aligned}}",
                    lines.join(" \\\\\n")
                )
            }
        }
    }

    /// Ids of the mass matrix in column-major order (symmetric).
    fn mass_roots(&self) -> Vec<Id> {
        let n = self.model.coords.len();
        (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| self.equations.mass[i][j])
            .collect()
    }

    /// The program of `mass_matrix_and_forcing` (M column by column, then
    /// f), and from it, by [`Program::restrict`], those of `mass_matrix`,
    /// `forcing` and `accelerations` (M(i, j), i ≥ j, column by column, then
    /// f: what the written-out solve reads). One optimization serves all
    /// four, and each gives the same values to the bit.
    fn mass_and_forcing_programs(&self) -> MassForcingPrograms {
        let n = self.model.coords.len();
        let mut roots = self.mass_roots();
        roots.extend(&self.equations.forcing);
        let both = Program::optimized(&self.graph, &roots);
        let mass: Vec<usize> = (0..n * n).collect();
        let forcing: Vec<usize> = (n * n..n * n + n).collect();
        let mut solve: Vec<usize> = (0..n)
            .flat_map(|j| (j..n).map(move |i| j * n + i))
            .collect();
        solve.extend(&forcing);
        MassForcingPrograms {
            mass: both.restrict(&mass),
            forcing: both.restrict(&forcing),
            accelerations: both.restrict(&solve),
            both,
        }
    }

    /// The written-out solve M q̈ = f for this M's sparsity pattern, or `None`
    /// (and `accelerations` calls the runtime's factorization loop) past
    /// [`MAX_PLANNED_COORDINATES`] coordinates or [`MAX_WRITTEN_SOLVE_OPS`]
    /// operations.
    pub fn solve_plan(&self) -> Option<SpdSolve> {
        let n = self.model.coords.len();
        // Planning costs O(n³) steps of bookkeeping, whatever the pattern.
        if n > MAX_PLANNED_COORDINATES {
            return None;
        }
        let mass = &self.equations.mass;
        let plan = SpdSolve::plan(n, &|i, j| !self.graph.is_zero(mass[i][j]));
        (plan.op_count() <= MAX_WRITTEN_SOLVE_OPS).then_some(plan)
    }

    /// Straight-line programs of the generated functions, for inspection
    /// (op counts, benchmarks): `(name, program)`.
    pub fn programs(&self) -> Vec<(&'static str, Program)> {
        let eq = &self.equations;
        let mf = self.mass_and_forcing_programs();
        vec![
            ("mass_matrix", mf.mass),
            ("forcing", mf.forcing),
            ("mass_matrix_and_forcing", mf.both),
            (
                "kinetic_energy",
                Program::optimized(&self.graph, &[eq.kinetic]),
            ),
            (
                "potential_energy",
                Program::optimized(&self.graph, &[eq.potential]),
            ),
            (
                "generalized_forces",
                Program::optimized(&self.graph, &eq.forces),
            ),
            ("momenta", Program::optimized(&self.graph, &eq.momenta)),
            ("accelerations (M and f)", mf.accelerations),
        ]
    }

    /// The generated items (everything but the struct itself).
    pub fn generate(&self) -> TokenStream {
        let body = self.items();
        let source = format_source(&body);
        let name = &self.model.name;
        let text = self.equations_text(Style::Text);
        let latex = self.equations_text(Style::Latex);
        // An array field's length names a Rust constant: it must agree with
        // the attribute's `const`, or the model would silently differ.
        let mut checked = HashSet::new();
        let checks = self.model.const_checks.iter().filter(|(id, _)| checked.insert(id.to_string())).map(|(id, n)| {
            let msg = format!(
                "the Rust constant `{id}` differs from `const {id} = {n}` in `#[lagrangian(...)]`"
            );
            let n = Literal::i64_unsuffixed(*n);
            quote::quote_spanned!(id.span()=> const _: () = ::core::assert!(#id == #n, #msg);)
        });
        quote! {
            #body
            #(#checks)*
            impl #name {
                /// The derived equations as text: T, V, Q, the upper triangle of M, and f.
                pub const EQUATIONS: &'static str = #text;
                /// The derived equations as LaTeX (an `aligned` environment).
                pub const EQUATIONS_LATEX: &'static str = #latex;
                /// The Rust that `#[lagrangian]` generated for this struct, formatted
                /// (this constant and the two above excluded).
                pub const GENERATED_RUST: &'static str = #source;
            }
        }
    }

    fn items(&self) -> TokenStream {
        let m = &self.model;
        let name = &m.name;
        let krate = &m.krate;
        let n = m.coords.len();
        let k = m.inputs.len();
        let (nl, kl) = (lit(n), lit(k));
        let na = quote!(#krate::__private::nalgebra);
        let coords = Model::strings(&m.coords);
        let inputs = Model::strings(&m.inputs);
        let eq = &self.equations;
        let text = self.equations_text(Style::Text);
        let mut mass_doc = String::from(
            "The mass matrix M(t, q) = ∂²L/∂q̇∂q̇, derived by `#[lagrangian]`.\n\n```text\n",
        );
        let mut force_doc = String::from(
            "The right-hand side f(t, q, q̇, u) with M q̈ = f: Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t.\n\n```text\n",
        );
        for line in text.lines() {
            if line.starts_with("M[") {
                mass_doc.push_str(line);
                mass_doc.push('\n');
            } else if line.starts_with("f[") || line.starts_with("Q[") {
                force_doc.push_str(line);
                force_doc.push('\n');
            }
        }
        mass_doc.push_str("```");
        force_doc.push_str("```");

        let gen_fn = |fname: &str, doc: &str, roots: &[Id], ret: Ret, args: Args| {
            self.function(
                fname,
                doc,
                &Program::optimized(&self.graph, roots),
                ret,
                args,
            )
        };
        let mf = self.mass_and_forcing_programs();
        let mass = self.function(
            "mass_matrix",
            &mass_doc,
            &mf.mass,
            Ret::Matrix,
            Args::Positions,
        );
        let forcing = self.function(
            "forcing",
            &force_doc,
            &mf.forcing,
            Ret::Vector,
            Args::Inputs,
        );
        let both = self.function(
            "mass_matrix_and_forcing",
            "M and f together, sharing their common subexpressions.",
            &mf.both,
            Ret::MatrixVector,
            Args::Inputs,
        );
        let kinetic = gen_fn(
            "kinetic_energy",
            "Kinetic energy T.",
            &[eq.kinetic],
            Ret::Scalar,
            Args::Velocities,
        );
        let potential = gen_fn(
            "potential_energy",
            "Potential energy V.",
            &[eq.potential],
            Ret::Scalar,
            Args::Positions,
        );
        let forces = gen_fn(
            "generalized_forces",
            "Generalized (non-conservative) forces Q; the input power is Q·q̇.",
            &eq.forces,
            Ret::Vector,
            Args::Inputs,
        );
        let momenta = gen_fn(
            "momenta",
            "Generalized momenta p = ∂L/∂q̇.",
            &eq.momenta,
            Ret::Vector,
            Args::Velocities,
        );
        let sigs = Signatures::new(&na, n, k);
        let Signatures { t, q, v, u, .. } = &sigs;
        // Jacobians, each matrix in column-major order.
        let jacobians = match &self.jacobians {
            Some(jac) => {
                let col_major = |m: &[Vec<Id>], cols: usize| -> Vec<Id> {
                    (0..cols)
                        .flat_map(|c| m.iter().map(move |row| row[c]))
                        .collect()
                };
                let mut jac_roots = col_major(&jac.forcing_q, n);
                jac_roots.extend(col_major(&jac.forcing_v, n));
                jac_roots.extend(col_major(&jac.forcing_u, k));
                let forcing_jacobians = gen_fn(
                    "forcing_jacobians",
                    "The Jacobians (∂f/∂q, ∂f/∂q̇, ∂f/∂u) of the right-hand side, derived symbolically.",
                    &jac_roots,
                    Ret::Jacobians,
                    Args::Inputs,
                );
                let dm_roots: Vec<Id> = jac.mass_q.iter().flat_map(|m| col_major(m, n)).collect();
                let mass_derivatives = gen_fn(
                    "mass_matrix_derivatives",
                    "The derivatives ∂M/∂q_k of the mass matrix, one matrix per coordinate, derived symbolically.",
                    &dm_roots,
                    Ret::MatrixArray,
                    Args::Positions,
                );
                quote! {
                    #forcing_jacobians
                    #mass_derivatives
                    /// ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k together, derived symbolically.
                    #[inline]
                    pub fn jacobians(
                        &self,
                        #t: f64,
                        #q: &#na::SVector<f64, #nl>,
                        #v: &#na::SVector<f64, #nl>,
                        #u: &#na::SVector<f64, #kl>,
                    ) -> #krate::__private::Jacobians<#nl, #kl> {
                        let (forcing_q, forcing_v, forcing_u) = self.forcing_jacobians(#t, #q, #v, #u);
                        #krate::__private::Jacobians {
                            forcing_q,
                            forcing_v,
                            forcing_u,
                            mass_q: self.mass_matrix_derivatives(#t, #q),
                        }
                    }
                }
            }
            None => quote! {
                /// ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k together, by central finite
                /// differences (`jacobians` in `#[lagrangian(...)]` derives them
                /// symbolically instead).
                #[inline]
                pub fn jacobians(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> #krate::__private::Jacobians<#nl, #kl> {
                    <Self as #krate::__private::System<#nl, #kl>>::jacobians(self, #t, #q, #v, #u)
                }
            },
        };
        let accelerations = match self.solve_plan() {
            Some(plan) => self.function(
                "accelerations",
                "The accelerations q̈ = M⁻¹ f, by an LDLᵀ factorization written out for\n\
                 this M's dimension and zero entries; an error, never NaN, when M is not\n\
                 positive definite or M, f are not finite.",
                &mf.accelerations,
                Ret::Accelerations(&plan),
                Args::Inputs,
            ),
            None => quote! {
                /// The accelerations q̈ = M⁻¹ f by Cholesky factorization; an error,
                /// never NaN, when M is not positive definite or not finite.
                #[inline]
                pub fn accelerations(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> ::core::result::Result<#na::SVector<f64, #nl>, #krate::__private::MassMatrixError> {
                    let (m, f) = self.mass_matrix_and_forcing(#t, #q, #v, #u);
                    #krate::__private::solve_spd(m, f)
                }
            },
        };
        let trait_impl = sigs.trait_impl(
            name,
            krate,
            self.jacobians.is_some(),
            |method, call| quote!(Self::#method(#call)),
        );
        quote! {
            impl #name {
                /// Names of the generalized coordinates, in declaration order.
                pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
                /// Names of the inputs, in declaration order.
                pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
                #mass
                #forcing
                #both
                #kinetic
                #potential
                #forces
                #momenta
                #jacobians
                #accelerations
            }
            #trait_impl
        }
    }

    fn function(
        &self,
        fname: &str,
        doc: &str,
        program: &Program,
        ret: Ret,
        args: Args,
    ) -> TokenStream {
        let m = &self.model;
        let n = m.coords.len();
        let k = m.inputs.len();
        let (nl, kl) = (lit(n), lit(k));
        let krate = &m.krate;
        let na = quote!(#krate::__private::nalgebra);
        let used: HashSet<Sym> = program.symbols.iter().copied().collect();
        let sigs = Signatures::new(&na, n, k);
        let vel_names = velocity_names(m);
        let Signatures { t, q, v, u, .. } = &sigs;
        let bind = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => TokenStream::new(),
                Sym::Param(i) => {
                    let p = &m.params[i as usize];
                    let (local, field) = (&p.local, p.field());
                    quote!(let #local: f64 = #field;)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #q[#il];)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #v[#il];)
                }
                Sym::Input(i) => {
                    let c = &m.inputs[i as usize].local;
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #u[#il];)
                }
            }
        };
        let symbol = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => quote!(#t),
                Sym::Param(i) => {
                    let p = &m.params[i as usize].local;
                    quote!(#p)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    quote!(#c)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    quote!(#c)
                }
                Sym::Input(i) => {
                    let c = &m.inputs[i as usize].local;
                    quote!(#c)
                }
            }
        };
        let renderer = Renderer {
            symbol: &symbol,
            prefix: "tmp",
        };
        let (stmts, outs) = renderer.render_with_bindings(program, Some(&bind));
        // A failed written-out solve recomputes M and f to say which failure
        // it was, so it reads every argument.
        let all_args = matches!(ret, Ret::Accelerations(_));
        let uses_arg = |pred: fn(&Sym) -> bool| all_args || used.iter().any(pred);
        let arg = |id: &Ident, used: bool| {
            if used {
                id.clone()
            } else {
                let mut x = format_ident!("_{}", id);
                x.set_span(Span::mixed_site());
                x
            }
        };
        let t_arg = arg(t, uses_arg(|s| matches!(s, Sym::Time)));
        let q_arg = arg(q, uses_arg(|s| matches!(s, Sym::Coord(_))));
        let v_arg = arg(v, uses_arg(|s| matches!(s, Sym::Vel(_))));
        let u_arg = arg(u, uses_arg(|s| matches!(s, Sym::Input(_))));
        let mut params = quote!(#t_arg: f64, #q_arg: &#na::SVector<f64, #nl>);
        if matches!(args, Args::Velocities | Args::Inputs) {
            params.extend(quote!(, #v_arg: &#na::SVector<f64, #nl>));
        }
        if matches!(args, Args::Inputs) {
            params.extend(quote!(, #u_arg: &#na::SVector<f64, #kl>));
        }
        // Matrices are built straight from their column-major array storage:
        // no iterator, no length check.
        let columns = |outs: &[TokenStream], rows: usize| -> TokenStream {
            let cols = outs.chunks(rows).map(|c| quote!([#(#c),*]));
            quote!(#na::ArrayStorage([#(#cols),*]))
        };
        let (ret_ty, value) = match ret {
            Ret::Scalar => (quote!(f64), outs[0].clone()),
            Ret::Vector => {
                let s = columns(&outs, n);
                (
                    quote!(#na::SVector<f64, #nl>),
                    quote!(#na::SVector::<f64, #nl>::from_array_storage(#s)),
                )
            }
            Ret::Matrix => {
                let s = columns(&outs, n);
                (
                    quote!(#na::SMatrix<f64, #nl, #nl>),
                    quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s)),
                )
            }
            Ret::Jacobians => {
                let (qo, rest) = outs.split_at(n * n);
                let (vo, uo) = rest.split_at(n * n);
                let (qs, vs, us) = (columns(qo, n), columns(vo, n), columns(uo, n));
                (
                    quote!((#na::SMatrix<f64, #nl, #nl>, #na::SMatrix<f64, #nl, #nl>, #na::SMatrix<f64, #nl, #kl>)),
                    quote!((
                        #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#qs),
                        #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#vs),
                        #na::SMatrix::<f64, #nl, #kl>::from_array_storage(#us),
                    )),
                )
            }
            Ret::MatrixArray => {
                let ms = outs.chunks(n * n).map(|c| {
                    let s = columns(c, n);
                    quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s))
                });
                (
                    quote!([#na::SMatrix<f64, #nl, #nl>; #nl]),
                    quote!([#(#ms),*]),
                )
            }
            Ret::Accelerations(plan) => {
                let tri = |i: usize, j: usize| j * n - j * (j + 1) / 2 + i;
                let ntri = n * (n + 1) / 2;
                // Every failed check leaves the block for one failure path.
                let label = syn::Lifetime::new("'ldl_failed", Span::mixed_site());
                let fail = quote!(break #label;);
                // Each entry is read once by the plan, so inlined expressions
                // are not duplicated.
                let (solve, sol) = plan.render(
                    &|i, j| outs[tri(i, j)].clone(),
                    &|i| outs[ntri + i].clone(),
                    &fail,
                    "ldl",
                );
                let s = columns(&sol, n);
                let finite = sol.iter().enumerate().map(|(i, a)| {
                    if i == 0 {
                        quote!(#a.is_finite())
                    } else {
                        quote!(&& #a.is_finite())
                    }
                });
                let finite: TokenStream = finite.collect();
                (
                    quote!(::core::result::Result<#na::SVector<f64, #nl>, #krate::__private::MassMatrixError>),
                    quote!({
                        #label: {
                            #solve
                            if !(#finite) {
                                break #label;
                            }
                            return ::core::result::Result::Ok(#na::SVector::<f64, #nl>::from_array_storage(#s));
                        }
                        ::core::result::Result::Err(#krate::__private::solve_failure(
                            self.mass_matrix_and_forcing(#t, #q, #v, #u),
                        ))
                    }),
                )
            }
            Ret::MatrixVector => {
                let (mo, fo) = outs.split_at(n * n);
                let ms = columns(mo, n);
                let fs = columns(fo, n);
                (
                    quote!((#na::SMatrix<f64, #nl, #nl>, #na::SVector<f64, #nl>)),
                    quote!((
                        #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#ms),
                        #na::SVector::<f64, #nl>::from_array_storage(#fs),
                    )),
                )
            }
        };
        let fname = format_ident!("{}", fname);
        quote! {
            #[doc = #doc]
            #[inline]
            #[allow(clippy::all)]
            pub fn #fname(&self, #params) -> #ret_ty {
                #stmts
                #value
            }
        }
    }
}

/// The programs of the four functions that compute M and f.
struct MassForcingPrograms {
    both: Program,
    mass: Program,
    forcing: Program,
    accelerations: Program,
}

#[derive(Clone, Copy)]
enum Ret<'a> {
    /// `Result<q̈, MassMatrixError>` by the written-out solve; the program's
    /// outputs are M(i, j), i ≥ j, column by column, then f.
    Accelerations(&'a SpdSolve),
    Scalar,
    Vector,
    Matrix,
    MatrixVector,
    /// `(∂f/∂q, ∂f/∂q̇, ∂f/∂u)`
    Jacobians,
    /// `[∂M/∂q_k; N]`
    MatrixArray,
}

#[derive(Clone, Copy)]
enum Args {
    /// `(t, q)`
    Positions,
    /// `(t, q, v)`
    Velocities,
    /// `(t, q, v, u)`
    Inputs,
}

/// The equations with common factors pulled out of every sum, which is what
/// is emitted and printed.
fn factored(g: &mut Graph, eq: Equations) -> Equations {
    let n = eq.forcing.len();
    let mut roots: Vec<Id> = eq.mass.iter().flatten().copied().collect();
    roots.extend(&eq.forcing);
    roots.extend(&eq.momenta);
    roots.extend(&eq.forces);
    roots.push(eq.kinetic);
    roots.push(eq.potential);
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut take = |k: usize| -> Vec<Id> { it.by_ref().take(k).collect() };
    let mass: Vec<Vec<Id>> = (0..n).map(|_| take(n)).collect();
    let forcing = take(n);
    let momenta = take(n);
    let forces = take(n);
    let rest = take(2);
    Equations {
        mass,
        forcing,
        momenta,
        forces,
        kinetic: rest[0],
        potential: rest[1],
    }
}

/// The Jacobians with common factors pulled out of every sum, as emitted.
fn factored_jacobians(g: &mut Graph, j: Jacobians) -> Jacobians {
    let mut roots: Vec<Id> = Vec::new();
    for m in [&j.forcing_q, &j.forcing_v, &j.forcing_u] {
        roots.extend(m.iter().flatten());
    }
    for m in &j.mass_q {
        roots.extend(m.iter().flatten());
    }
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut like = |m: &Vec<Vec<Id>>| -> Vec<Vec<Id>> {
        m.iter()
            .map(|row| it.by_ref().take(row.len()).collect())
            .collect()
    };
    let forcing_q = like(&j.forcing_q);
    let forcing_v = like(&j.forcing_v);
    let forcing_u = like(&j.forcing_u);
    let mass_q = j.mass_q.iter().map(&mut like).collect();
    Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    }
}

/// An unsuffixed integer literal, so the generated code reads `3`, not `3usize`.
fn lit(x: usize) -> Literal {
    Literal::usize_unsuffixed(x)
}

/// Locals for the velocities: `{coordinate}_dot`, made unique.
fn velocity_names(m: &Model) -> Vec<Ident> {
    let mut taken: HashSet<String> = m
        .params
        .iter()
        .chain(&m.coords)
        .chain(&m.inputs)
        .map(|e| e.local.to_string())
        .collect();
    m.coords
        .iter()
        .map(|c| &c.local)
        .map(|c| {
            let mut name = format!("{c}_dot");
            while taken.contains(&name) {
                name.push('_');
            }
            taken.insert(name.clone());
            Ident::new(&name, c.span())
        })
        .collect()
}

/// The argument names (mixed-site, so no user name can capture them) and
/// the `System` impl shared by real and stub expansions.
struct Signatures {
    t: Ident,
    q: Ident,
    v: Ident,
    u: Ident,
    na: TokenStream,
    nl: Literal,
    kl: Literal,
}

impl Signatures {
    fn new(na: &TokenStream, n: usize, k: usize) -> Self {
        let id = |s: &str| Ident::new(s, Span::mixed_site());
        Signatures {
            t: id("t"),
            q: id("q"),
            v: id("v"),
            u: id("u"),
            na: na.clone(),
            nl: lit(n),
            kl: lit(k),
        }
    }

    /// `impl System<N, K> for Name`, each method's body from `body(method, args)`.
    fn trait_impl(
        &self,
        name: &Ident,
        krate: &TokenStream,
        with_jacobians: bool,
        body: impl Fn(Ident, TokenStream) -> TokenStream,
    ) -> TokenStream {
        let Signatures {
            t,
            q,
            v,
            u,
            na,
            nl,
            kl,
        } = self;
        let m = |s: &str| format_ident!("{}", s);
        let b_mass = body(m("mass_matrix"), quote!(self, #t, #q));
        let b_forcing = body(m("forcing"), quote!(self, #t, #q, #v, #u));
        let b_both = body(m("mass_matrix_and_forcing"), quote!(self, #t, #q, #v, #u));
        let b_t = body(m("kinetic_energy"), quote!(self, #t, #q, #v));
        let b_v = body(m("potential_energy"), quote!(self, #t, #q));
        let b_q = body(m("generalized_forces"), quote!(self, #t, #q, #v, #u));
        let b_p = body(m("momenta"), quote!(self, #t, #q, #v));
        let b_a = body(m("accelerations"), quote!(self, #t, #q, #v, #u));
        let jacobians = with_jacobians.then(|| {
            let b_j = body(m("jacobians"), quote!(self, #t, #q, #v, #u));
            quote! {
                #[inline]
                fn jacobians(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> #krate::__private::Jacobians<#nl, #kl> {
                    #b_j
                }
            }
        });
        quote! {
            #[automatically_derived]
            impl #krate::__private::System<#nl, #kl> for #name {
                const COORDINATES: [&'static str; #nl] = #name::COORDINATES;
                const INPUTS: [&'static str; #kl] = #name::INPUTS;
                #[inline]
                fn mass_matrix(&self, #t: f64, #q: &#na::SVector<f64, #nl>) -> #na::SMatrix<f64, #nl, #nl> {
                    #b_mass
                }
                #[inline]
                fn forcing(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> #na::SVector<f64, #nl> {
                    #b_forcing
                }
                #[inline]
                fn mass_matrix_and_forcing(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> (#na::SMatrix<f64, #nl, #nl>, #na::SVector<f64, #nl>) {
                    #b_both
                }
                #[inline]
                fn kinetic_energy(&self, #t: f64, #q: &#na::SVector<f64, #nl>, #v: &#na::SVector<f64, #nl>) -> f64 {
                    #b_t
                }
                #[inline]
                fn potential_energy(&self, #t: f64, #q: &#na::SVector<f64, #nl>) -> f64 {
                    #b_v
                }
                #[inline]
                fn generalized_forces(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> #na::SVector<f64, #nl> {
                    #b_q
                }
                #[inline]
                fn momenta(&self, #t: f64, #q: &#na::SVector<f64, #nl>, #v: &#na::SVector<f64, #nl>) -> #na::SVector<f64, #nl> {
                    #b_p
                }
                #[inline]
                fn accelerations(
                    &self,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #u: &#na::SVector<f64, #kl>,
                ) -> ::core::result::Result<#na::SVector<f64, #nl>, #krate::__private::MassMatrixError> {
                    #b_a
                }
                #jacobians
            }
        }
    }
}

/// Stub items for a declaration with errors: the names, and a `System` impl
/// whose methods are never reached (the crate does not compile).
fn stub(m: &Model) -> TokenStream {
    let name = &m.name;
    let krate = &m.krate;
    let n = m.coords.len();
    let k = m.inputs.len();
    let (nl, kl) = (lit(n), lit(k));
    let coords = Model::strings(&m.coords);
    let inputs = Model::strings(&m.inputs);
    let sigs = Signatures::new(&quote!(#krate::__private::nalgebra), n, k);
    let trait_impl = sigs.trait_impl(name, krate, true, |_, args| {
        quote!({
            let _ = (#args);
            ::core::unreachable!("the #[lagrangian] declaration has errors")
        })
    });
    // The inherent methods too, so calls without the trait in scope resolve.
    let Signatures { t, q, v, u, na, .. } = &sigs;
    let vn = quote!(&#na::SVector<f64, #nl>);
    let vk = quote!(&#na::SVector<f64, #kl>);
    let vector = quote!(#na::SVector<f64, #nl>);
    let matrix = quote!(#na::SMatrix<f64, #nl, #nl>);
    let tq = (quote!(#t: f64, #q: #vn), quote!(#t, #q));
    let tqv = (quote!(#t: f64, #q: #vn, #v: #vn), quote!(#t, #q, #v));
    let tqvu = (
        quote!(#t: f64, #q: #vn, #v: #vn, #u: #vk),
        quote!(#t, #q, #v, #u),
    );
    let error = quote!(#krate::__private::MassMatrixError);
    let methods = [
        ("mass_matrix", &tq, matrix.clone()),
        ("forcing", &tqvu, vector.clone()),
        ("mass_matrix_and_forcing", &tqvu, quote!((#matrix, #vector))),
        ("kinetic_energy", &tqv, quote!(f64)),
        ("potential_energy", &tq, quote!(f64)),
        ("generalized_forces", &tqvu, vector.clone()),
        ("momenta", &tqv, vector.clone()),
        (
            "accelerations",
            &tqvu,
            quote!(::core::result::Result<#vector, #error>),
        ),
        (
            "jacobians",
            &tqvu,
            quote!(#krate::__private::Jacobians<#nl, #kl>),
        ),
    ];
    let inherent = methods.iter().map(|(method, (params, args), ret)| {
        let method = format_ident!("{}", method);
        quote! {
            #[allow(missing_docs)]
            pub fn #method(&self, #params) -> #ret {
                <Self as #krate::__private::System<#nl, #kl>>::#method(self, #args)
            }
        }
    });
    quote! {
        impl #name {
            #[allow(missing_docs)]
            pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
            #[allow(missing_docs)]
            pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
            #[allow(missing_docs)]
            pub const EQUATIONS: &'static str = "";
            #[allow(missing_docs)]
            pub const EQUATIONS_LATEX: &'static str = "";
            #[allow(missing_docs)]
            pub const GENERATED_RUST: &'static str = "";
            #(#inherent)*
        }
        #trait_impl
    }
}

/// The generated tokens as formatted Rust source.
fn format_source(tokens: &TokenStream) -> String {
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(_) => tokens.to_string(),
    }
}

enum Which {
    Kinetic,
    Potential,
    Power,
    Forces,
    Dissipation,
    Whole,
}

fn derive_error_message(e: &DeriveError, m: &Model, node_budget: usize) -> (Which, String) {
    let c = |i: usize| m.coords[i].name();
    match e {
        DeriveError::KineticDependsOnInput => (
            Which::Kinetic,
            "the kinetic energy depends on an input; inputs enter through `power` or `forces`"
                .into(),
        ),
        DeriveError::PotentialDependsOn(what) => (
            Which::Potential,
            format!(
                "the potential energy depends on {what}; it may depend on t, q and parameters only"
            ),
        ),
        DeriveError::KineticNotQuadratic { i, j } => (
            Which::Kinetic,
            format!(
                "the kinetic energy is not quadratic in the velocities: M[{i}][{j}] = \
                 ∂²T/∂{}_dot∂{}_dot still depends on the velocities or inputs",
                c(*i),
                c(*j)
            ),
        ),
        DeriveError::PowerNotLinear { i } => (
            Which::Power,
            format!(
                "the power is not linear in the velocities: Q[{i}] = ∂P/∂{}_dot still depends \
                 on the velocities",
                c(*i)
            ),
        ),
        DeriveError::PowerAtRest => (
            Which::Power,
            "the power does not vanish when every velocity is zero: P must be Q·q̇, linear in the \
             velocities"
                .into(),
        ),
        DeriveError::ForceCount { given, expected } => (
            Which::Forces,
            format!("`forces` has {given} components but there are {expected} coordinates"),
        ),
        DeriveError::DissipationDependsOnInput => (
            Which::Dissipation,
            "the dissipation function depends on an input".into(),
        ),
        DeriveError::OverBudget => (Which::Whole, crate::lower::over_budget_message(node_budget)),
    }
}
