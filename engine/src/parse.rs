//! Parsing the `#[lagrangian(...)]` attribute into a model that keeps the
//! original tokens, so later stages can point errors at them.
//!
//! ```text
//! const N = 5,                  // an integer constant (also `const N: usize = 5`)
//! coordinates(x, theta1, theta2) | coordinates(x, theta[N]),
//! inputs(f1, f2) | inputs(tau[N]),
//! let rod1 = [ ... ],            // shared by every declaration below it
//! kinetic = <expr>,              // required
//! potential = <expr>,            // default 0
//! power = <expr> | forces = [<expr>, ...],
//! dissipation = <expr>,          // Rayleigh function D(q, q̇)
//! constraints = [<expr>, ...],   // holonomic constraints φ(t, q) = 0
//! velocity_constraints = [<expr>, ...], // A(t, q) q̇ + b(t, q) = 0
//! crate = ::lagrangian,          // path of the facade crate, if renamed
//! scalar = f32,                  // the inherent methods in f32 (default f64)
//! node_budget = 5000000,         // most expression nodes the derivation may create
//! emit_budget = 8000000,         // most operations and entries the generated code may hold
//! jacobians,                     // also derive ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q symbolically
//! allow(unused_inputs),          // accept an input that appears in no force
//! urdf = "robots/ur5.urdf",      // the whole declaration from a robot file (see `crate::urdf`)
//! lock(finger_joint),            // with `urdf`: movable joints held at zero
//! floating_base,                 // with `urdf`: the root link moves freely
//! outputs(tip, tool = frame(R, p)), // kinematics outputs (see `crate::expand` outputs)
//! frame(tool, wrist_3_link, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]), // with `urdf`: a tool frame
//! ```
//!
//! At the edges: a literal too large for `f64` is an error; `powi` takes an
//! integer literal, and exponents beyond ±64 become `powf`; a division by a
//! constant zero, and a constant that evaluates to NaN or infinity (such as
//! `(-1.0).sqrt()` or `ln(0.0)`), are errors at their tokens; nesting deeper
//! than [`MAX_DEPTH`] is an error; a derivation that creates more nodes than
//! the budget stops with an error that names `node_budget`.

use proc_macro2::{Span, TokenStream, TokenTree};
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Expr, Ident, Token};

/// Deepest nesting accepted in a declaration: groups `( [ {`, prefix
/// operators and, in lowering, calls and method calls. syn's parser and the
/// lowering recurse once or more per level, so a limit is what keeps a
/// pathological declaration from overflowing the compiler's stack. syn
/// survives about 110 nested blocks in a 2 MiB thread in a debug build.
pub const MAX_DEPTH: usize = 64;

/// The error for nesting past [`MAX_DEPTH`], at `span`.
pub fn too_deep(span: Span) -> syn::Error {
    syn::Error::new(
        span,
        format!(
            "expression nested more than {MAX_DEPTH} levels deep; bind inner parts with `let` \
             to flatten it"
        ),
    )
}

/// Checks, without recursion and before syn parses anything, that no group
/// or run of prefix operators nests more than [`MAX_DEPTH`] levels.
pub fn check_depth(tokens: &TokenStream) -> syn::Result<()> {
    // Per open group: its tokens and the depth inside it.
    let mut stack = vec![(tokens.clone().into_iter(), 0usize)];
    // Per open group: prefix operators just before the current token, and
    // whether the last token was punctuation (so the next one is a prefix).
    let mut runs = vec![(0usize, true)];
    while let Some((iter, base)) = stack.last_mut() {
        let base = *base;
        let Some(tt) = iter.next() else {
            stack.pop();
            runs.pop();
            continue;
        };
        let (run, after_punct) = runs.last_mut().expect("one run per group");
        match tt {
            TokenTree::Punct(p) => {
                // `a - -b`: the first `-` is binary, the second a prefix.
                *run = if *after_punct { *run + 1 } else { 0 };
                *after_punct = true;
                if base + *run > MAX_DEPTH {
                    return Err(too_deep(p.span()));
                }
            }
            TokenTree::Group(g) => {
                let depth = base + *run + 1;
                (*run, *after_punct) = (0, false);
                if depth > MAX_DEPTH {
                    return Err(too_deep(g.span_open()));
                }
                stack.push((g.stream().into_iter(), depth));
                runs.push((0, true));
            }
            _ => (*run, *after_punct) = (0, false),
        }
    }
    Ok(())
}

mod kw {
    syn::custom_keyword!(coordinates);
    syn::custom_keyword!(inputs);
    syn::custom_keyword!(kinetic);
    syn::custom_keyword!(potential);
    syn::custom_keyword!(power);
    syn::custom_keyword!(forces);
    syn::custom_keyword!(dissipation);
    syn::custom_keyword!(constraints);
    syn::custom_keyword!(velocity_constraints);
    syn::custom_keyword!(node_budget);
    syn::custom_keyword!(emit_budget);
    syn::custom_keyword!(jacobians);
    syn::custom_keyword!(usize);
    syn::custom_keyword!(allow);
    syn::custom_keyword!(unused_inputs);
    syn::custom_keyword!(urdf);
    syn::custom_keyword!(lock);
    syn::custom_keyword!(floating_base);
    syn::custom_keyword!(outputs);
    syn::custom_keyword!(frame);
    syn::custom_keyword!(scalar);
}

/// The floating-point type of the generated code: `scalar = f32 | f64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scalar {
    /// `f64`, the default: the inherent methods and `impl System`.
    #[default]
    F64,
    /// `f32`: the inherent methods alone (the runtime's `System` is `f64`).
    F32,
}

impl Scalar {
    /// The type's name, `"f64"` or `"f32"`.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::F32 => "f32",
        }
    }
}

/// The length of an indexed name: `theta[5]` or `theta[N]`.
#[derive(Debug, Clone)]
pub enum Size {
    /// An integer literal.
    Literal(syn::LitInt),
    /// A `const` declared in the attribute.
    Const(Ident),
}

/// A name in `coordinates(...)` or `inputs(...)`: `x`, or `theta[N]` for
/// the indexed family `theta[0]` .. `theta[N - 1]`.
#[derive(Debug, Clone)]
pub struct NameDecl {
    /// The name.
    pub ident: Ident,
    /// The length, for an indexed family.
    pub size: Option<Size>,
}

impl Parse for NameDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let ident: Ident = input.parse()?;
        if !input.peek(syn::token::Bracket) {
            return Ok(NameDecl { ident, size: None });
        }
        let content;
        syn::bracketed!(content in input);
        let look = content.lookahead1();
        let size = if look.peek(syn::LitInt) {
            Size::Literal(content.parse()?)
        } else if look.peek(Ident) {
            Size::Const(content.parse()?)
        } else {
            return Err(look.error());
        };
        if !content.is_empty() {
            return Err(content.error("expected `]`: a length is an integer or a `const` name"));
        }
        Ok(NameDecl {
            ident,
            size: Some(size),
        })
    }
}

/// A `const N = 5` (or `const N: usize = 5`) in the attribute.
#[derive(Debug, Clone)]
pub struct ConstDecl {
    /// The name.
    pub name: Ident,
    /// The value.
    pub value: i64,
}

/// A `let name = expr` at the top level of the attribute.
#[derive(Debug, Clone)]
pub struct LetDecl {
    /// The bound name.
    pub name: Ident,
    /// Its value.
    pub expr: Expr,
}

/// A `key = expr` declaration, with the key's span.
#[derive(Debug, Clone)]
pub struct Decl {
    /// Span of the keyword.
    pub key: Span,
    /// The expression.
    pub expr: Expr,
}

/// One entry of `outputs(...)`: `name` (a `let` or any name in scope) or
/// `name = expr`.
#[derive(Debug, Clone)]
pub struct OutputDecl {
    /// The output's name, and of its generated methods.
    pub name: Ident,
    /// Its expression; `None` for `name` alone, which is the expression `name`.
    pub expr: Option<Expr>,
}

impl OutputDecl {
    /// The expression: the one given, or the name itself.
    pub fn expression(&self) -> Expr {
        match &self.expr {
            Some(e) => e.clone(),
            None => {
                let name = &self.name;
                syn::parse_quote!(#name)
            }
        }
    }
}

impl Parse for OutputDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        let expr = if input.peek(Token![=]) {
            input.parse::<Token![=]>()?;
            Some(input.parse()?)
        } else {
            None
        };
        Ok(OutputDecl { name, expr })
    }
}

/// `frame(name, link, [x, y, z], [roll, pitch, yaw])` with `urdf`: a tool
/// frame fixed to a link, placed as a URDF `<origin xyz rpy>` in the link's
/// frame.
#[derive(Debug, Clone)]
pub struct ToolFrameDecl {
    /// The output's name.
    pub name: Ident,
    /// The link's name as the URDF spells it, with the span of its token
    /// (an identifier or a string literal).
    pub link: (String, Span),
    /// The origin in the link's frame.
    pub xyz: [f64; 3],
    /// The rotation (URDF's fixed-axis roll, pitch, yaw).
    pub rpy: [f64; 3],
}

/// `[a, b, c]` of number literals, each maybe negated.
fn three_numbers(input: ParseStream, what: &str) -> syn::Result<[f64; 3]> {
    let content;
    let bracket = syn::bracketed!(content in input);
    let mut out = Vec::new();
    while !content.is_empty() {
        let negative = content.peek(Token![-]);
        if negative {
            content.parse::<Token![-]>()?;
        }
        let look = content.lookahead1();
        let (value, span) = if look.peek(syn::LitFloat) {
            let l: syn::LitFloat = content.parse()?;
            (l.base10_parse::<f64>()?, l.span())
        } else if look.peek(syn::LitInt) {
            let l: syn::LitInt = content.parse()?;
            (l.base10_parse::<f64>()?, l.span())
        } else {
            return Err(look.error());
        };
        if !value.is_finite() {
            return Err(syn::Error::new(span, "a number too large for `f64`"));
        }
        out.push(if negative { -value } else { value });
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    <[f64; 3]>::try_from(out.as_slice()).map_err(|_| {
        syn::Error::new(
            bracket.span.join(),
            format!("{what} is three numbers `[a, b, c]`, found {}", out.len()),
        )
    })
}

impl Parse for ToolFrameDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let content;
        syn::parenthesized!(content in input);
        let name: Ident = content.parse()?;
        content.parse::<Token![,]>()?;
        let look = content.lookahead1();
        let link = if look.peek(syn::LitStr) {
            let l: syn::LitStr = content.parse()?;
            (l.value(), l.span())
        } else if look.peek(Ident) {
            let l: Ident = content.parse()?;
            (l.to_string(), l.span())
        } else {
            return Err(look.error());
        };
        content.parse::<Token![,]>()?;
        let xyz = three_numbers(&content, "the origin `xyz`")?;
        content.parse::<Token![,]>()?;
        let rpy = three_numbers(&content, "the rotation `rpy`")?;
        if content.peek(Token![,]) {
            content.parse::<Token![,]>()?;
        }
        if !content.is_empty() {
            return Err(content.error(
                "expected `)`: a tool frame is `frame(name, link, [x, y, z], [roll, pitch, yaw])`",
            ));
        }
        Ok(ToolFrameDecl {
            name,
            link,
            xyz,
            rpy,
        })
    }
}

/// The parsed attribute.
#[derive(Debug, Clone, Default)]
pub struct Attr {
    /// `const N = 5` items, in order.
    pub consts: Vec<ConstDecl>,
    /// `coordinates(...)`: keyword span and names.
    pub coordinates: Option<(Span, Vec<NameDecl>)>,
    /// `inputs(...)`.
    pub inputs: Vec<NameDecl>,
    /// Top-level `let`s in order.
    pub lets: Vec<LetDecl>,
    /// `kinetic = ...`.
    pub kinetic: Option<Decl>,
    /// `potential = ...`.
    pub potential: Option<Decl>,
    /// `power = ...`.
    pub power: Option<Decl>,
    /// `forces = [...]`.
    pub forces: Option<Decl>,
    /// `dissipation = ...`.
    pub dissipation: Option<Decl>,
    /// `constraints = [...]`: holonomic constraints φ(t, q) = 0.
    pub constraints: Option<Decl>,
    /// `velocity_constraints = [...]`: constraints linear in the velocities,
    /// A(t, q) q̇ + b(t, q) = 0 (nonholonomic ones included).
    pub velocity_constraints: Option<Decl>,
    /// `crate = path`.
    pub krate: Option<syn::Path>,
    /// `scalar = f32 | f64`, with the span of the type.
    pub scalar: Option<(Span, Scalar)>,
    /// `node_budget = <integer>`: the most expression nodes the derivation
    /// may create, instead of [`crate::expr::Graph::DEFAULT_NODE_BUDGET`].
    pub node_budget: Option<usize>,
    /// `emit_budget = <integer>`: the most operations and entries the
    /// generated code may hold, instead of
    /// [`crate::expand::DEFAULT_EMIT_BUDGET`].
    pub emit_budget: Option<usize>,
    /// `jacobians`: derive and emit the symbolic Jacobians too (they grow as
    /// N³; without them `System::jacobians` takes finite differences).
    pub jacobians: Option<Span>,
    /// `allow(unused_inputs)`: accept an input that appears in no force.
    pub allow_unused_inputs: Option<Span>,
    /// `urdf = "path"` with its `lock(..)`: the declaration comes from a
    /// robot file ([`crate::urdf::apply`] fills the fields above from it).
    pub urdf: Option<crate::urdf::UrdfDecl>,
    /// `outputs(...)`: the kinematics outputs, in order (with `urdf`, the
    /// links' frames and the centre of mass come first).
    pub outputs: Vec<OutputDecl>,
    /// The span of the `outputs` keyword.
    pub outputs_span: Option<Span>,
}

fn names(input: ParseStream) -> syn::Result<Vec<NameDecl>> {
    let content;
    syn::parenthesized!(content in input);
    let list = Punctuated::<NameDecl, Token![,]>::parse_terminated(&content)?;
    Ok(list.into_iter().collect())
}

fn set_once<T>(slot: &mut Option<T>, value: T, span: Span, key: &str) -> syn::Result<()> {
    if slot.is_some() {
        return Err(syn::Error::new(span, format!("`{key}` is declared twice")));
    }
    *slot = Some(value);
    Ok(())
}

fn decl(input: ParseStream, key: Span) -> syn::Result<Decl> {
    input.parse::<Token![=]>()?;
    Ok(Decl {
        key,
        expr: input.parse()?,
    })
}

impl Parse for Attr {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut attr = Attr::default();
        let mut inputs_seen: Option<Span> = None;
        let mut locked: Option<(Span, Vec<Ident>)> = None;
        let mut floating: Option<Span> = None;
        let mut tool_frames: Vec<ToolFrameDecl> = Vec::new();
        let mut first_frame: Option<Span> = None;
        while !input.is_empty() {
            let look = input.lookahead1();
            if look.peek(Token![let]) {
                input.parse::<Token![let]>()?;
                let name: Ident = input.parse()?;
                input.parse::<Token![=]>()?;
                let expr: Expr = input.parse()?;
                attr.lets.push(LetDecl { name, expr });
            } else if look.peek(Token![const]) {
                input.parse::<Token![const]>()?;
                let name: Ident = input.parse()?;
                if input.peek(Token![:]) {
                    input.parse::<Token![:]>()?;
                    input.parse::<kw::usize>()?;
                }
                input.parse::<Token![=]>()?;
                let n: syn::LitInt = input.parse()?;
                let value = n
                    .base10_parse::<i64>()
                    .ok()
                    .filter(|v| *v >= 0 && matches!(n.suffix(), "" | "usize"))
                    .ok_or_else(|| {
                        syn::Error::new(n.span(), "a `const` is a non-negative integer (`usize`)")
                    })?;
                attr.consts.push(ConstDecl { name, value });
            } else if look.peek(kw::coordinates) {
                let k: kw::coordinates = input.parse()?;
                let list = names(input)?;
                set_once(&mut attr.coordinates, (k.span, list), k.span, "coordinates")?;
            } else if look.peek(kw::inputs) {
                let k: kw::inputs = input.parse()?;
                if inputs_seen.is_some() {
                    return Err(syn::Error::new(k.span, "`inputs` is declared twice"));
                }
                inputs_seen = Some(k.span);
                attr.inputs = names(input)?;
            } else if look.peek(kw::kinetic) {
                let k: kw::kinetic = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.kinetic, d, k.span, "kinetic")?;
            } else if look.peek(kw::potential) {
                let k: kw::potential = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.potential, d, k.span, "potential")?;
            } else if look.peek(kw::power) {
                let k: kw::power = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.power, d, k.span, "power")?;
            } else if look.peek(kw::forces) {
                let k: kw::forces = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.forces, d, k.span, "forces")?;
            } else if look.peek(kw::dissipation) {
                let k: kw::dissipation = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.dissipation, d, k.span, "dissipation")?;
            } else if look.peek(kw::constraints) {
                let k: kw::constraints = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(&mut attr.constraints, d, k.span, "constraints")?;
            } else if look.peek(kw::velocity_constraints) {
                let k: kw::velocity_constraints = input.parse()?;
                let d = decl(input, k.span)?;
                set_once(
                    &mut attr.velocity_constraints,
                    d,
                    k.span,
                    "velocity_constraints",
                )?;
            } else if look.peek(Token![crate]) {
                let k: Token![crate] = input.parse()?;
                input.parse::<Token![=]>()?;
                let path = syn::Path::parse_mod_style(input)?;
                set_once(&mut attr.krate, path, k.span, "crate")?;
            } else if look.peek(kw::node_budget) {
                let k: kw::node_budget = input.parse()?;
                input.parse::<Token![=]>()?;
                let n: syn::LitInt = input.parse()?;
                let budget = n.base10_parse::<usize>().map_err(|_| {
                    syn::Error::new(n.span(), "`node_budget` must be a non-negative integer")
                })?;
                set_once(&mut attr.node_budget, budget, k.span, "node_budget")?;
            } else if look.peek(kw::emit_budget) {
                let k: kw::emit_budget = input.parse()?;
                input.parse::<Token![=]>()?;
                let n: syn::LitInt = input.parse()?;
                let budget = n.base10_parse::<usize>().map_err(|_| {
                    syn::Error::new(n.span(), "`emit_budget` must be a non-negative integer")
                })?;
                set_once(&mut attr.emit_budget, budget, k.span, "emit_budget")?;
            } else if look.peek(kw::jacobians) {
                let k: kw::jacobians = input.parse()?;
                set_once(&mut attr.jacobians, k.span, k.span, "jacobians")?;
            } else if look.peek(kw::allow) {
                input.parse::<kw::allow>()?;
                let content;
                syn::parenthesized!(content in input);
                let k: kw::unused_inputs = content.parse()?;
                if !content.is_empty() {
                    return Err(content.error("expected `)`: `allow` takes `unused_inputs`"));
                }
                set_once(
                    &mut attr.allow_unused_inputs,
                    k.span,
                    k.span,
                    "allow(unused_inputs)",
                )?;
            } else if look.peek(kw::urdf) {
                let k: kw::urdf = input.parse()?;
                input.parse::<Token![=]>()?;
                let path: syn::LitStr = input.parse()?;
                let decl = crate::urdf::UrdfDecl {
                    path,
                    locked: Vec::new(),
                    floating: false,
                    tool_frames: Vec::new(),
                };
                set_once(&mut attr.urdf, decl, k.span, "urdf")?;
            } else if look.peek(kw::floating_base) {
                let k: kw::floating_base = input.parse()?;
                set_once(&mut floating, k.span, k.span, "floating_base")?;
            } else if look.peek(kw::outputs) {
                let k: kw::outputs = input.parse()?;
                let content;
                syn::parenthesized!(content in input);
                let list = Punctuated::<OutputDecl, Token![,]>::parse_terminated(&content)?;
                set_once(&mut attr.outputs_span, k.span, k.span, "outputs")?;
                attr.outputs = list.into_iter().collect();
            } else if look.peek(kw::frame) {
                let k: kw::frame = input.parse()?;
                first_frame.get_or_insert(k.span);
                tool_frames.push(input.parse()?);
            } else if look.peek(kw::lock) {
                let k: kw::lock = input.parse()?;
                let content;
                syn::parenthesized!(content in input);
                let list = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
                set_once(
                    &mut locked,
                    (k.span, list.into_iter().collect()),
                    k.span,
                    "lock",
                )?;
            } else if look.peek(kw::scalar) {
                let k: kw::scalar = input.parse()?;
                input.parse::<Token![=]>()?;
                let ty: syn::Type = input.parse()?;
                let name = match &ty {
                    syn::Type::Path(p) if p.qself.is_none() => {
                        p.path.get_ident().map(Ident::to_string)
                    }
                    _ => None,
                };
                let scalar = match name.as_deref() {
                    Some("f64") => Scalar::F64,
                    Some("f32") => Scalar::F32,
                    _ => {
                        let text = quote::ToTokens::to_token_stream(&ty).to_string();
                        return Err(syn::Error::new_spanned(
                            &ty,
                            format!(
                                "`scalar` is `f32` or `f64`, not `{text}`: the generated code is \
                                 plain floating-point arithmetic"
                            ),
                        ));
                    }
                };
                let span = syn::spanned::Spanned::span(&ty);
                set_once(&mut attr.scalar, (span, scalar), k.span, "scalar")?;
            } else {
                return Err(look.error());
            }
            if input.is_empty() {
                break;
            }
            input.parse::<Token![,]>()?;
        }
        if let (Some(p), Some(f)) = (&attr.power, &attr.forces) {
            let mut e = syn::Error::new(
                f.key,
                "declare the generalized forces either as `power` or as `forces`, not both",
            );
            e.combine(syn::Error::new(p.key, "`power` is declared here"));
            return Err(e);
        }
        if let Some((span, joints)) = locked {
            let Some(urdf) = attr.urdf.as_mut() else {
                return Err(syn::Error::new(
                    span,
                    "`lock(..)` holds joints of a `urdf = \"..\"` robot at zero; this declaration \
                     has no `urdf`",
                ));
            };
            urdf.locked = joints;
        }
        if let Some(span) = floating {
            let Some(urdf) = attr.urdf.as_mut() else {
                return Err(syn::Error::new(
                    span,
                    "`floating_base` frees the root link of a `urdf = \"..\"` robot; this \
                     declaration has no `urdf`",
                ));
            };
            urdf.floating = true;
        }
        if let Some(span) = first_frame {
            let Some(urdf) = attr.urdf.as_mut() else {
                return Err(syn::Error::new(
                    span,
                    "`frame(name, link, xyz, rpy)` adds a tool frame to a link of a `urdf = \"..\"` \
                     robot; this declaration has no `urdf` (write `outputs(name = frame(R, p))`)",
                ));
            };
            urdf.tool_frames = tool_frames;
        }
        Ok(attr)
    }
}
