//! [`SpdSolve`] written as Rust: the straight-line statements of a plan,
//! its pivot and solution tests (or none, [`Test::Deferred`]), and the
//! bindings it names, with the limits past which a plan writes one array.

use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote};

use super::{SpdSolve, Step, Value};

impl SpdSolve {
    /// True when [`SpdSolve::render`] writes the slots into one array
    /// rather than a `let` each: a plan of more than 1,024 slots and 200
    /// coordinates.
    pub fn writes_array(&self) -> bool {
        self.n > LET_COORDINATES && self.slots > ARRAY_SLOTS
    }

    /// The plan as Rust statements, given the expression of each entry of M
    /// (i ≥ j) and of f, and `fail`, the statement that leaves on a failed
    /// pivot (a `break` out of a labeled block, so there is one failure path).
    /// The statements end with `let` bindings for the solution; the returned
    /// expressions name them, in declaration order. The bindings are
    /// hygienic, with prefix `prefix`.
    pub fn render(
        &self,
        mass: &dyn Fn(usize, usize) -> TokenStream,
        forcing: &dyn Fn(usize) -> TokenStream,
        fail: &TokenStream,
        prefix: &str,
    ) -> (TokenStream, Vec<TokenStream>) {
        self.render_steps(
            mass,
            forcing,
            fail,
            prefix,
            &|_| true,
            &|_| None,
            Test::Pivots,
        )
    }

    /// [`SpdSolve::render`] of the steps `keep` selects (by index), the
    /// others' slots read as `given(slot)`: the part of a run's prepared
    /// values (with `keep` the steps of [`SpdSolve::parameter_steps`]) or
    /// the rest, reading them. Only the pivots of kept steps are tested,
    /// as `test` says.
    #[allow(clippy::too_many_arguments)]
    pub fn render_steps(
        &self,
        mass: &dyn Fn(usize, usize) -> TokenStream,
        forcing: &dyn Fn(usize) -> TokenStream,
        fail: &TokenStream,
        prefix: &str,
        keep: &dyn Fn(usize) -> bool,
        given: &dyn Fn(usize) -> Option<TokenStream>,
        test: Test,
    ) -> (TokenStream, Vec<TokenStream>) {
        // A large plan: one array `prefix[k]` instead of a `let` per slot
        // (see ARRAY_SLOTS).
        let array = self.writes_array().then(|| {
            let mut id = format_ident!("{}", prefix);
            id.set_span(Span::mixed_site());
            id
        });
        let slot = |k: usize| -> TokenStream {
            if let Some(v) = given(k) {
                return v;
            }
            match &array {
                Some(a) => {
                    let k = proc_macro2::Literal::usize_unsuffixed(k);
                    quote!(#a[#k])
                }
                None => {
                    let mut id = format_ident!("{}{}", prefix, k);
                    id.set_span(Span::mixed_site());
                    quote!(#id)
                }
            }
        };
        let define = |dst: usize, expr: TokenStream| -> TokenStream {
            let dst = slot(dst);
            match &array {
                Some(_) => quote!(#dst = #expr;),
                None => quote!(let #dst: f64 = #expr;),
            }
        };
        let mut out = TokenStream::new();
        if let Some(a) = &array {
            let n = proc_macro2::Literal::usize_unsuffixed(self.slots);
            out.extend(quote!(let mut #a = [0.0f64; #n];));
        }
        // The pivots, tested together after the last step (see below).
        let mut pivots = Vec::new();
        for (index, step) in self.steps.iter().enumerate() {
            if !keep(index) {
                continue;
            }
            match *step {
                Step::Reduce {
                    dst,
                    base,
                    ref terms,
                } => {
                    let products = terms.iter().map(|&(a, b)| {
                        let (a, b) = (slot(a), slot(b));
                        quote!(#a * #b)
                    });
                    let base = match base {
                        Value::Mass(i, j) => Some(mass(i, j)),
                        Value::Forcing(i) => Some(forcing(i)),
                        Value::Zero => None,
                        Value::Slot(k) => Some(slot(k)),
                    };
                    let expr = match base {
                        Some(b) => quote!(#b #(- #products)*),
                        None => {
                            let mut ps = products;
                            match ps.next() {
                                Some(first) => quote!(-(#first) #(- #ps)*),
                                None => quote!(0.0),
                            }
                        }
                    };
                    out.extend(define(dst, expr));
                }
                Step::Mul { dst, a, b } => {
                    let (a, b) = (slot(a), slot(b));
                    out.extend(define(dst, quote!(#a * #b)));
                }
                Step::Pivot { dst, pivot } => {
                    let d = slot(pivot);
                    out.extend(define(dst, quote!(1.0 / #d)));
                    pivots.push(d);
                }
                Step::Check { pivot } => pivots.push(slot(pivot)),
                Step::Div { dst, a, pivot } => {
                    let (a, d) = (slot(a), slot(pivot));
                    out.extend(define(dst, quote!(#a / #d)));
                }
            }
        }
        // Every pivot positive and finite, as one test after the straight
        // line (a failed pivot only makes the later values wrong, never a
        // trap): `d > 0` each, and Σ (d − d) = 0, which holds exactly when
        // no d is infinite or NaN. Written so, and not as `d > 0 && d < ∞`
        // per pivot, it stays two comparisons and one branch: LLVM turns
        // that pair into a bit test of the pivot's class, about fifteen
        // integer instructions each on x86-64.
        // With the solution's values in the same sum when asked: still one
        // branch (a failure of either leaves by the same path).
        let mut sol: Vec<TokenStream> = self.solution.iter().map(|&k| slot(k)).collect();
        if pivots.is_empty() {
            // Nothing to test but the solution.
        } else if test == Test::Deferred {
            // No branch: p = Σ (d − d) = +0 when every d > 0 (and finite),
            // NaN otherwise (a NaN d fails `d > 0`, an infinite one makes
            // d − d NaN), and x₀ − p is x₀ to the bit (−0 − +0 = −0) or
            // NaN. A select, not a jump: LLVM writes it as a compare and
            // a mask. x₀'s own slot keeps its value for the later steps that
            // read it, so only the returned x₀ waits for p.
            let mut poison = format_ident!("{}_poison", prefix);
            poison.set_span(Span::mixed_site());
            let (positive, zero) = match pivots.as_slice() {
                [d] => (quote!(#d > 0.0), quote!(#d - #d)),
                _ => (
                    chain(
                        pivots.iter().map(|d| quote!((#d > 0.0))).collect(),
                        &quote!(&),
                    ),
                    finite_sum(&pivots),
                ),
            };
            out.extend(quote! {
                let #poison: f64 = if #positive { #zero } else { ::core::f64::NAN };
            });
            let first = sol[0].clone();
            sol[0] = quote!((#first - #poison));
        }
        let mut finite_values = if test == Test::Deferred {
            Vec::new()
        } else {
            pivots.clone()
        };
        if test == Test::PivotsAndSolution {
            finite_values.extend(sol.iter().cloned());
        }
        if !finite_values.is_empty() {
            let finite = finite_sum(&finite_values);
            let mut tests: Vec<TokenStream> = pivots.iter().map(|d| quote!((#d > 0.0))).collect();
            tests.push(quote!((#finite == 0.0)));
            let all = chain(tests, &quote!(&));
            out.extend(quote! {
                if !(#all) {
                    #fail
                }
            });
        }
        (out, sol)
    }
}

/// What [`SpdSolve::render_steps`] tests after the straight line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Every pivot positive and finite; a failure runs `fail`.
    Pivots,
    /// The pivots, and every value of the solution finite, in one branch
    /// (a caller that would test the solution next pays one for both).
    PivotsAndSolution,
    /// No test and no branch: a failed pivot makes the solution's first
    /// value NaN instead, so the solution is all finite exactly when
    /// [`Test::PivotsAndSolution`] would pass, and is then the same to the
    /// bit. For a caller that tests what it computes from the solution
    /// anyway (an integrator's error norm) and asks the tested call which
    /// failure it was only when that test fails. `fail` is not used. For a
    /// plan of one pivot: with several, every pivot is live until the
    /// select and the 7-coordinate flexible brick-rod's right-hand side
    /// spilled its registers (586 instructions against 428 with
    /// [`Test::Pivots`]'s branch).
    Deferred,
}

/// Most slots a rendered plan binds as `let`s past [`LET_COORDINATES`]
/// coordinates; a larger plan writes its slots into one array. A function
/// of more than about 5,000 live `let`s crashes rustc 1.95 with full debug
/// info (LLVM's DWARF writer recurses once per nested scope, and each `let`
/// opens one: 5,000 compile, 6,000 overflow its stack), and the program of
/// M and f already binds the parameters, coordinates and velocities it
/// reads, 3N for a diagonal system; such a plan's `accelerations` also
/// calls its failure path outside the bindings' block, so the inlined
/// `mass_matrix_and_forcing`'s `let`s do not nest in its own.
const ARRAY_SLOTS: usize = 1024;

/// Up to this many coordinates a plan is rendered with a `let` per slot
/// whatever its size: the planner stopped there before it was sparse, so
/// every plan it made then reads as before, byte for byte.
const LET_COORDINATES: usize = 200;

/// The longest `&` or `+` chain of the pivot and solution tests written
/// flat; longer ones are parenthesized in groups of this many (nested as
/// deep as needed), since syn, prettyplease and rustc recurse once per
/// operator of a chain. A chain of 256 is as long as the planner wrote
/// when it stopped at 200 coordinates, so those tests read as before.
const FLAT_CHAIN: usize = 256;

/// `a op b op c …`, flat up to [`FLAT_CHAIN`] operands, else in
/// parenthesized groups.
fn chain(mut items: Vec<TokenStream>, op: &TokenStream) -> TokenStream {
    while items.len() > FLAT_CHAIN {
        items = items
            .chunks(FLAT_CHAIN)
            .map(|c| {
                let inner = chain(c.to_vec(), op);
                quote!((#inner))
            })
            .collect();
    }
    let mut it = items.into_iter();
    let mut out = it.next().unwrap_or_default();
    for x in it {
        out.extend(quote!(#op #x));
    }
    out
}

/// `(a₀ − a₀) + (a₁ − a₁) + …`, which is 0 exactly when every aᵢ is finite
/// (one comparison where `is_finite` on each would be a bit test apiece),
/// flat up to 256 terms, else in parenthesized groups of 256.
pub fn finite_sum<T: quote::ToTokens>(values: &[T]) -> TokenStream {
    chain(
        values.iter().map(|a| quote!((#a - #a))).collect(),
        &quote!(+),
    )
}
