//! Parsing the `#[lagrangian(...)]` attribute into a model that keeps the
//! original tokens, so later stages can point errors at them.
//!
//! ```text
//! coordinates(x, theta1, theta2),
//! inputs(f1, f2),
//! let rod1 = [ ... ],            // shared by every declaration below it
//! kinetic = <expr>,              // required
//! potential = <expr>,            // default 0
//! power = <expr> | forces = [<expr>, ...],
//! dissipation = <expr>,          // Rayleigh function D(q, q̇)
//! crate = ::lagrangian,          // path of the facade crate, if renamed
//! ```

use proc_macro2::Span;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Expr, Ident, Token};

mod kw {
    syn::custom_keyword!(coordinates);
    syn::custom_keyword!(inputs);
    syn::custom_keyword!(kinetic);
    syn::custom_keyword!(potential);
    syn::custom_keyword!(power);
    syn::custom_keyword!(forces);
    syn::custom_keyword!(dissipation);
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

/// The parsed attribute.
#[derive(Debug, Clone, Default)]
pub struct Attr {
    /// `coordinates(...)`: keyword span and names.
    pub coordinates: Option<(Span, Vec<Ident>)>,
    /// `inputs(...)`.
    pub inputs: Vec<Ident>,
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
    /// `crate = path`.
    pub krate: Option<syn::Path>,
}

fn names(input: ParseStream) -> syn::Result<Vec<Ident>> {
    let content;
    syn::parenthesized!(content in input);
    let list = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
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
        while !input.is_empty() {
            let look = input.lookahead1();
            if look.peek(Token![let]) {
                input.parse::<Token![let]>()?;
                let name: Ident = input.parse()?;
                input.parse::<Token![=]>()?;
                let expr: Expr = input.parse()?;
                attr.lets.push(LetDecl { name, expr });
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
            } else if look.peek(Token![crate]) {
                let k: Token![crate] = input.parse()?;
                input.parse::<Token![=]>()?;
                let path = syn::Path::parse_mod_style(input)?;
                set_once(&mut attr.krate, path, k.span, "crate")?;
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
        Ok(attr)
    }
}
