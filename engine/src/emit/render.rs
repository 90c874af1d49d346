//! Rendering a [`Program`] as Rust tokens.
//!
//! Locals read exactly once are inlined where they are read (which changes
//! the text, not the operations); function calls stay `let`s and come first,
//! with only the symbols they need bound before them; long `+` and `*`
//! chains are split into chunks and deep inlining into `let`s, so no emitted
//! expression is deep enough to trouble syn, prettyplease or rustc.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use rustc_hash::FxHashSet;

use super::cse::common_magnitude;
use super::{Op, Operand, Program};
use crate::expr::Sym;

/// Renders a number as a Rust `f64` expression.
pub fn number(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(::core::f64::NAN)
    } else if x == f64::INFINITY {
        quote!(::core::f64::INFINITY)
    } else if x == f64::NEG_INFINITY {
        quote!(::core::f64::NEG_INFINITY)
    } else if x < 0.0 {
        let lit = Literal::f64_unsuffixed(-x);
        quote!((-#lit))
    } else {
        let lit = Literal::f64_unsuffixed(x);
        quote!(#lit)
    }
}

/// Longest chain of `+`/`-` or `*` rendered flat; longer ones are split into
/// parenthesized chunks (in a balanced tree), because syn, prettyplease and
/// rustc recurse once per operator of a chain.
const MAX_CHAIN: usize = 16;

/// `a * b * c`.
fn join_product(factors: Vec<TokenStream>) -> TokenStream {
    join_sum(factors.into_iter().map(|f| (false, f)).collect(), quote!(*))
}

/// `a + b - c ...` from signed terms (`op` is `+`, or `*` with no negative
/// terms), chunked after [`MAX_CHAIN`] operands.
fn join_sum(mut terms: Vec<(bool, TokenStream)>, op: TokenStream) -> TokenStream {
    while terms.len() > MAX_CHAIN {
        terms = terms
            .chunks(MAX_CHAIN)
            .map(|c| {
                let inner = join_sum(c.to_vec(), op.clone());
                (false, quote!((#inner)))
            })
            .collect();
    }
    let mut out = TokenStream::new();
    for (i, (negative, t)) in terms.into_iter().enumerate() {
        out.extend(match (i, negative) {
            (0, false) => t,
            (0, true) => quote!(-#t),
            (_, false) => quote!(#op #t),
            (_, true) => quote!(- #t),
        });
    }
    out
}

/// Rendering of programs to Rust tokens.
pub struct Renderer<'a> {
    /// The identifier each symbol is bound to.
    pub symbol: &'a dyn Fn(Sym) -> TokenStream,
    /// Prefix of temporaries; temporaries get mixed-site hygiene.
    pub prefix: &'a str,
}

/// Precedence of a rendered expression, to decide on parentheses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Atom,
}

/// Deepest nesting of inlined locals in one rendered expression.
const MAX_INLINE_DEPTH: usize = 32;

/// Whether `op` is a function call: calls (`sin_cos` included) stay
/// `let`s, so they happen up front, not inside an expression.
fn is_call(op: &Op) -> bool {
    matches!(
        op,
        Op::Func(..) | Op::SinCos(_) | Op::Pow(..) | Op::Atan2(..)
    )
}

impl Renderer<'_> {
    fn local_ident(&self, l: usize) -> Ident {
        let mut id = format_ident!("{}{}", self.prefix, l);
        id.set_span(Span::mixed_site());
        id
    }

    /// Renders the program: the `let` statements and the output expressions.
    /// Locals read exactly once are inlined where they are read.
    pub fn render(&self, p: &Program) -> (TokenStream, Vec<TokenStream>) {
        self.render_with_bindings(p, None)
    }

    /// Like [`Renderer::render`], with the statements that bind each symbol
    /// (`bind(s)`) placed where they cost least: the function calls
    /// (`sin_cos`, `cos`, `powf`, ...) and what they need come first, and
    /// every other value, parameters included, is computed after them. Each
    /// f64 live across a call is a spill to the stack (all vector registers
    /// are caller-saved), so this is what a careful hand-written version does.
    pub fn render_with_bindings(
        &self,
        p: &Program,
        bind: Option<&dyn Fn(Sym) -> TokenStream>,
    ) -> (TokenStream, Vec<TokenStream>) {
        self.render_inlining(p, bind, &Self::inline_decisions(p))
    }

    /// Which locals [`Renderer::render_with_bindings`] inlines where they
    /// are read: those read once that are not calls, unless the expression
    /// would nest deeper than `MAX_INLINE_DEPTH` inlined locals.
    pub fn inline_decisions(p: &Program) -> Vec<bool> {
        let mut inline: Vec<bool> = (0..p.locals).map(|l| p.uses[l] == 1).collect();
        for l in &p.lets {
            if is_call(&l.op) {
                for &t in &l.targets {
                    inline[t] = false;
                }
            }
        }
        // How deep each inlined expression nests; past `MAX_INLINE_DEPTH` a
        // local gets its own `let`, so no generated expression nests deeper
        // than the parsers (syn, prettyplease, rustc) comfortably recurse.
        // (A let reads only earlier lets, so one pass in order suffices.)
        let mut depth = vec![0usize; p.locals];
        for l in &p.lets {
            if matches!(l.op, Op::SinCos(_)) {
                continue;
            }
            let mut d = 0;
            l.op.for_each_operand(&mut |o| {
                if let Operand::Local(x) = o
                    && inline[*x]
                {
                    d = d.max(depth[*x]);
                }
            });
            let t = l.targets[0];
            if d + 1 > MAX_INLINE_DEPTH {
                inline[t] = false;
            }
            depth[t] = d + 1;
        }
        inline
    }

    /// [`Renderer::render_with_bindings`] with the inline decisions given
    /// (indexed by local; a program that reads some of another's locals
    /// renders them as that one did, see `hoist.rs`).
    pub fn render_inlining(
        &self,
        p: &Program,
        bind: Option<&dyn Fn(Sym) -> TokenStream>,
        inline: &[bool],
    ) -> (TokenStream, Vec<TokenStream>) {
        let mut defined_by = vec![0usize; p.locals];
        for (i, l) in p.lets.iter().enumerate() {
            for &t in &l.targets {
                defined_by[t] = i;
            }
        }
        // Early: the calls and everything they depend on.
        let mut early = vec![false; p.lets.len()];
        for i in (0..p.lets.len()).rev() {
            if is_call(&p.lets[i].op) {
                early[i] = true;
            }
            if early[i] {
                p.lets[i].op.for_each_operand(&mut |o| {
                    if let Operand::Local(x) = o {
                        early[defined_by[*x]] = true;
                    }
                });
            }
        }
        // Sets for membership only (the order is `p.symbols`'): a system
        // of N coordinates binds O(N) symbols, so no scan per symbol.
        let mut early_syms: FxHashSet<Sym> = FxHashSet::default();
        for (i, l) in p.lets.iter().enumerate() {
            if early[i] {
                l.op.for_each_operand(&mut |o| {
                    if let Operand::Sym(s) = o {
                        early_syms.insert(*s);
                    }
                });
            }
        }
        let mut stmts = TokenStream::new();
        let mut bound: FxHashSet<Sym> = FxHashSet::default();
        let mut bind_syms = |stmts: &mut TokenStream, pick: &dyn Fn(Sym) -> bool| {
            if let Some(bind) = bind {
                for &s in &p.symbols {
                    if pick(s) && bound.insert(s) {
                        stmts.extend(bind(s));
                    }
                }
            }
        };
        // Only what the calls need comes before them; every other symbol
        // (velocities, inputs, parameters) is read after the last call.
        bind_syms(&mut stmts, &|s| early_syms.contains(&s));
        let order: Vec<usize> = (0..p.lets.len())
            .filter(|&i| early[i])
            .chain((0..p.lets.len()).filter(|&i| !early[i]))
            .collect();
        let mut params_bound = false;
        let mut exprs: Vec<Option<(TokenStream, Prec)>> = vec![None; p.locals];
        for i in order {
            let l = &p.lets[i];
            if !early[i] && !params_bound {
                params_bound = true;
                bind_syms(&mut stmts, &|_| true);
            }
            if let Op::SinCos(a) = &l.op {
                let a = self.atom(inline, &mut exprs, a);
                let s = self.local_ident(l.targets[0]);
                let c = self.local_ident(l.targets[1]);
                stmts.extend(quote!(let (#s, #c) = #a.sin_cos();));
                continue;
            }
            let t = l.targets[0];
            let (e, prec) = self.op(inline, &mut exprs, &l.op);
            if inline[t] {
                exprs[t] = Some((e, prec));
            } else {
                let name = self.local_ident(t);
                stmts.extend(quote!(let #name: f64 = #e;));
            }
        }
        if !params_bound {
            bind_syms(&mut stmts, &|_| true);
        }
        let outputs = p
            .outputs
            .iter()
            .map(|o| self.expr(inline, &mut exprs, o, Prec::Sum))
            .collect();
        (stmts, outputs)
    }

    /// An operand rendered so it can take a method call or a factor position.
    fn atom(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        o: &Operand,
    ) -> TokenStream {
        self.expr(inline, exprs, o, Prec::Atom)
    }

    /// Renders an operand, parenthesized if its precedence is below `min`.
    fn expr(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        o: &Operand,
        min: Prec,
    ) -> TokenStream {
        let (e, prec) = match *o {
            Operand::Num(x) => {
                let prec = if x < 0.0 { Prec::Sum } else { Prec::Atom };
                (number(x), prec)
            }
            Operand::Sym(s) => ((self.symbol)(s), Prec::Atom),
            Operand::Local(l) if inline[l] => exprs[l].take().expect("inlined local used once"),
            Operand::Local(l) => {
                let id = self.local_ident(l);
                (quote!(#id), Prec::Atom)
            }
        };
        if prec < min { quote!((#e)) } else { e }
    }

    fn op(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        op: &Op,
    ) -> (TokenStream, Prec) {
        match op {
            Op::Sum(c, terms) => {
                // `k·a − k·b` renders as `k * (a - b)`: one multiplication.
                let common = common_magnitude(*c, terms);
                let mut parts = Vec::with_capacity(terms.len() + 1);
                for (t, k) in terms {
                    let negative = *k < 0.0;
                    let mag = k.abs() / common;
                    // `k * a * b`, left to right, so `k * a` is the same
                    // expression wherever it occurs and the compiler shares it.
                    let body = if mag == 1.0 {
                        self.expr(inline, exprs, t, Prec::Product)
                    } else {
                        let lit = number(mag);
                        let x = self.expr(inline, exprs, t, Prec::Product);
                        quote!(#lit * #x)
                    };
                    parts.push((negative, body));
                }
                if *c != 0.0 {
                    parts.push((*c < 0.0, number(c.abs())));
                }
                let out = join_sum(parts, quote!(+));
                if common != 1.0 {
                    let lit = number(common);
                    return (quote!(#lit * (#out)), Prec::Product);
                }
                (out, Prec::Sum)
            }
            Op::Product(fs) => {
                let mut num: Vec<TokenStream> = Vec::new();
                let mut den: Vec<TokenStream> = Vec::new();
                for (f, e) in fs {
                    let x = self.expr(inline, exprs, f, Prec::Atom);
                    let n = e.unsigned_abs();
                    let side = if *e > 0 { &mut num } else { &mut den };
                    match n {
                        1 => side.push(x),
                        2 | 3 => side.extend(std::iter::repeat_n(x, n as usize)),
                        _ => {
                            let lit = Literal::i32_unsuffixed(n as i32);
                            side.push(quote!(#x.powi(#lit)));
                        }
                    }
                }
                let num = if num.is_empty() {
                    quote!(1.0)
                } else {
                    join_product(num)
                };
                let e = match den.len() {
                    0 => num,
                    1 => {
                        let d = &den[0];
                        quote!(#num / #d)
                    }
                    _ => {
                        let d = join_product(den);
                        quote!(#num / (#d))
                    }
                };
                (e, Prec::Product)
            }
            Op::Pow(a, b) => {
                let a = self.atom(inline, exprs, a);
                let b = self.expr(inline, exprs, b, Prec::Sum);
                (quote!(#a.powf(#b)), Prec::Atom)
            }
            Op::Func(f, a) => {
                let a = self.atom(inline, exprs, a);
                let m = format_ident!("{}", f.name());
                (quote!(#a.#m()), Prec::Atom)
            }
            Op::Atan2(y, x) => {
                let y = self.atom(inline, exprs, y);
                let x = self.expr(inline, exprs, x, Prec::Sum);
                (quote!(#y.atan2(#x)), Prec::Atom)
            }
            Op::SinCos(_) => unreachable!("rendered by the caller"),
        }
    }
}
