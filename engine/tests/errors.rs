//! Every kind of declaration error through `expand_checked`, without rustc:
//! each is an `Err` (never a panic), with the expected messages and no more.
//! The spans are checked by the trybuild cases in the root crate's `tests/ui`.

use lagrangian_engine::expand::Failure;
use lagrangian_engine::{expand, expand_checked};
use proc_macro2::TokenStream;
use quote::quote;

/// A struct with the parameters the cases use.
fn item() -> TokenStream {
    quote!(
        pub struct S {
            pub m: f64,
            pub k: f64,
            pub l: f64,
            pub g: f64,
        }
    )
}

fn failure(attr: TokenStream, item: TokenStream) -> Failure {
    match expand_checked(attr.clone(), item.clone()) {
        Ok(tokens) => panic!("expected an error, got {tokens}"),
        Err(f) => {
            // The proc-macro entry point turns the same error into tokens.
            let tokens = expand(attr, item).to_string();
            assert!(tokens.contains("compile_error"), "{tokens}");
            f
        }
    }
}

/// Asserts the messages, in order: each contains its expected fragment.
fn assert_errors(attr: TokenStream, item: TokenStream, expected: &[&str]) -> Failure {
    let f = failure(attr, item);
    let got: Vec<String> = f.error.clone().into_iter().map(|e| e.to_string()).collect();
    assert_eq!(got.len(), expected.len(), "messages: {got:#?}");
    for (g, e) in got.iter().zip(expected) {
        assert!(g.contains(e), "expected `{e}` in `{g}`");
    }
    f
}

fn assert_error(attr: TokenStream, expected: &str) -> Failure {
    assert_errors(attr, item(), &[expected])
}

#[test]
fn unknown_identifier_suggests_the_closest_name() {
    assert_error(
        quote!(
            coordinates(theta),
            kinetic = 0.5 * m * dt(theta).powi(2),
            potential = -m * g * l * thta.cos()
        ),
        "unknown identifier `thta`; expected a parameter (struct field), coordinate, input, `t` \
         or a `let` binding: did you mean `theta`?",
    );
}

#[test]
fn unknown_identifier_without_a_close_name_has_no_suggestion() {
    let f = assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = zzzzz
        ),
        "unknown identifier `zzzzz`",
    );
    assert!(!f.error.to_string().contains("did you mean"));
}

#[test]
fn unsupported_method_and_function() {
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = x.foo()
        ),
        "unsupported function `foo`; supported: sin, cos",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = bessel(x)
        ),
        "unsupported function `bessel`",
    );
}

#[test]
fn unsupported_operators() {
    for (attr, op) in [
        (
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * dt(x).powi(2),
                potential = x % 2.0
            ),
            "%",
        ),
        (
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * dt(x).powi(2),
                potential = x ^ 2
            ),
            "^",
        ),
        (
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * dt(x).powi(2),
                potential = !x
            ),
            "!",
        ),
    ] {
        assert_error(
            attr,
            &format!("unsupported operator `{op}`; expressions use + - * / and unary minus"),
        );
    }
}

#[test]
fn names_declared_twice() {
    assert_error(
        quote!(
            coordinates(x, y, x),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2))
        ),
        "`x` is declared twice: it is already a coordinate",
    );
    assert_error(
        quote!(coordinates(x), inputs(x), kinetic = 0.5 * m * dt(x).powi(2)),
        "`x` is declared twice: it is already a coordinate",
    );
    assert_error(
        quote!(coordinates(m), kinetic = 0.5 * m * dt(m).powi(2)),
        "`m` is declared twice: it is already a parameter (struct field)",
    );
    assert_error(
        quote!(coordinates(t), kinetic = 0.5 * m * dt(t).powi(2)),
        "`t` is time and cannot be used as a coordinate name",
    );
    assert_error(
        quote!(
            coordinates(x),
            coordinates(y),
            kinetic = 0.5 * m * dt(x).powi(2)
        ),
        "`coordinates` is declared twice",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            kinetic = 0.0
        ),
        "`kinetic` is declared twice",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            jacobians,
            jacobians
        ),
        "`jacobians` is declared twice",
    );
}

#[test]
fn let_cannot_shadow() {
    let msg = "is already declared; every name must be unique (no shadowing)";
    assert_error(
        quote!(coordinates(x), let m = 2.0 * k, kinetic = 0.5 * m * dt(x).powi(2)),
        &format!("`m` {msg}"),
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = {
                let x = dt(x);
                0.5 * m * x * x
            }
        ),
        &format!("`x` {msg}"),
    );
    assert_error(
        quote!(coordinates(x), let a = x, let a = 2.0 * x, kinetic = 0.5 * m * dt(a).powi(2)),
        &format!("`a` {msg}"),
    );
}

#[test]
fn missing_kinetic_energy() {
    let f = assert_error(
        quote!(coordinates(x), potential = 0.5 * k * x * x),
        "missing `kinetic = ...`: declare the kinetic energy T(q, dt(q))",
    );
    assert!(f.stub.is_some(), "the shape is known, so stubs are emitted");
}

#[test]
fn no_coordinates() {
    let f = assert_error(
        quote!(kinetic = 0.5 * m),
        "missing `coordinates(...)`: declare the generalized coordinates",
    );
    assert!(f.stub.is_none());
    assert_error(
        quote!(coordinates(), kinetic = 0.5 * m),
        "no coordinates declared",
    );
}

#[test]
fn fields_must_be_f64() {
    assert_errors(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2)),
        quote!(
            pub struct S {
                pub m: f32,
                pub n: Vec<f64>,
            }
        ),
        &[
            "parameter field `m` must be `f64`",
            "parameter field `n` must be `f64`",
        ],
    );
    // Spelled out, `f64` is still `f64`.
    let ok = expand_checked(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2)),
        quote!(
            pub struct S {
                pub m: ::core::primitive::f64,
            }
        ),
    );
    assert!(ok.is_ok());
}

#[test]
fn power_not_linear_in_the_velocities() {
    assert_error(
        quote!(
            coordinates(x),
            inputs(f),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = f * dt(x) * dt(x)
        ),
        "the power is not linear in the velocities: Q[0] = ∂P/∂x_dot still depends on the velocities",
    );
    assert_error(
        quote!(
            coordinates(x),
            inputs(f),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = f
        ),
        "the power does not vanish when every velocity is zero",
    );
}

#[test]
fn not_differentiable() {
    for f in ["abs", "signum", "floor", "round"] {
        let f = proc_macro2::Ident::new(f, proc_macro2::Span::call_site());
        assert_error(
            quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), potential = k * x.#f()),
            &format!("`{f}` is not differentiable everywhere, so the derivation cannot use it"),
        );
    }
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = k * x.min(1.0)
        ),
        "`min` is not differentiable everywhere",
    );
}

#[test]
fn dt_of_a_velocity_or_an_input() {
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(dt(x)).powi(2)),
        "cannot take `dt` of an expression that depends on a velocity",
    );
    assert_error(
        quote!(
            coordinates(x),
            inputs(u),
            kinetic = 0.5 * m * dt(x * u).powi(2)
        ),
        "cannot take `dt` of an expression that depends on an input",
    );
}

#[test]
fn division_by_zero() {
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = k * x / 0.0
        ),
        "division by zero",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = k * x / (1.0 - 1.0)
        ),
        "division by zero",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = 0.0.recip()
        ),
        "reciprocal of zero",
    );
}

#[test]
fn vector_and_scalar_mismatches() {
    assert_error(
        quote!(coordinates(x, y), let p = [x, y], kinetic = 0.5 * m * dt(p)),
        "expected a scalar, found a 2-vector (use `.dot(...)` or `.norm_squared()`)",
    );
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).norm_squared()),
        "expected a vector `[a, b, c]`, found a scalar",
    );
    assert_error(
        quote!(coordinates(x, y), let p = [x, y], kinetic = 0.5 * m * dt(p).norm_squared(), potential = (p + x).norm()),
        "cannot apply `+` to a 2-vector and a scalar",
    );
    assert_error(
        quote!(
            coordinates(x, y),
            kinetic = 0.5 * m * ([dt(x), dt(y)] + [dt(x)]).norm_squared()
        ),
        "cannot add a 2-vector and a 1-vector",
    );
    assert_error(
        quote!(
            coordinates(x, y),
            kinetic = 0.5 * m * [dt(x), dt(y)].dot([dt(x)])
        ),
        "cannot take the dot product of a 2-vector and a 1-vector",
    );
}

#[test]
fn kinetic_not_quadratic() {
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(4)),
        "the kinetic energy is not quadratic in the velocities: M[0][0]",
    );
    assert_error(
        quote!(
            coordinates(x),
            inputs(u),
            kinetic = 0.5 * m * u * dt(x).powi(2)
        ),
        "the kinetic energy depends on an input",
    );
}

#[test]
fn power_and_forces_both_given() {
    assert_errors(
        quote!(
            coordinates(x),
            inputs(f),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = f * dt(x),
            forces = [f]
        ),
        item(),
        &[
            "declare the generalized forces either as `power` or as `forces`, not both",
            "`power` is declared here",
        ],
    );
}

#[test]
fn forces_with_the_wrong_number_of_components() {
    assert_error(
        quote!(
            coordinates(x, y),
            inputs(f),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
            forces = [f, 0.0, 0.0]
        ),
        "`forces` has 3 components but there are 2 coordinates",
    );
    assert_error(
        quote!(
            coordinates(x, y),
            inputs(f),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
            forces = f
        ),
        "`forces` must be a vector `[Q1, Q2, ...]`, one per coordinate",
    );
}

#[test]
fn potential_depends_on_a_velocity() {
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = k * x * dt(x)
        ),
        "the potential energy depends on a velocity; it may depend on t, q and parameters only",
    );
}

#[test]
fn struct_shapes() {
    let attr = quote!(coordinates(x), kinetic = 0.5 * dt(x).powi(2));
    assert_errors(
        attr.clone(),
        quote!(
            pub struct S(pub f64);
        ),
        &["`#[lagrangian]` needs named `f64` fields (the parameters), not a tuple struct"],
    );
    let f = assert_errors(
        attr.clone(),
        quote!(
            pub struct S<const N: usize> {
                pub m: f64,
            }
        ),
        &["`#[lagrangian]` structs cannot be generic"],
    );
    assert!(
        f.stub.is_none(),
        "a stub for a generic struct would be an error itself"
    );
    assert_errors(
        attr,
        quote!(
            pub enum S {
                A,
            }
        ),
        &["`#[lagrangian]` applies to a struct with named `f64` fields"],
    );
}

#[test]
fn unknown_attribute_key() {
    assert_error(
        quote!(coordinates(x), kinetc = 0.5 * m * dt(x).powi(2)),
        "expected one of: `let`, `const`, `coordinates`, `inputs`, `kinetic`, `potential`, \
         `power`, `forces`, `dissipation`, `constraints`, `velocity_constraints`, `crate`, \
         `node_budget`",
    );
}

#[test]
fn all_errors_at_once() {
    let f = assert_errors(
        quote!(
            coordinates(theta),
            kinetic = 0.5 * ms * l * ll * dt(theta).powi(2),
            potential = -m * g * l * thta.cos(),
        ),
        item(),
        &[
            "unknown identifier `ms`",
            "unknown identifier `ll`",
            "unknown identifier `thta`",
        ],
    );
    assert!(f.stub.is_some());
    // Struct and attribute errors come together too.
    assert_errors(
        quote!(coordinates(x, x), inputs(m)),
        quote!(
            pub struct S {
                pub m: f32,
            }
        ),
        &[
            "parameter field `m` must be `f64`",
            "`x` is declared twice",
            "`m` is declared twice",
            "missing `kinetic = ...`",
        ],
    );
}

#[test]
fn errors_have_no_follow_on_errors() {
    // An unknown name stands in for an opaque value: dividing by it, taking its
    // logarithm or its `dt` sets off nothing more. Each use is reported, as
    // rustc does.
    assert_errors(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x * zz).powi(2) / zz,
            potential = zz.ln()
        ),
        item(),
        &["unknown identifier `zz`"; 3],
    );
    // Nor does a `let` with an error, wherever it is used.
    let f = failure(
        quote!(coordinates(x), let r = radius * 2.0, kinetic = 0.5 * m * dt(x).powi(2) / r, potential = k / r),
        item(),
    );
    let got: Vec<String> = f.error.into_iter().map(|e| e.to_string()).collect();
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(got[0].contains("unknown identifier `radius`"));
}

#[test]
fn a_failed_let_is_poisoned_whatever_its_uses_expect() {
    // `w` fails, so it is a stand-in of no shape: its uses as a vector
    // (`w[2]`, `.dot`, `skew(w)`), through another `let` (`spin`) and as a
    // rotation report nothing more.
    assert_errors(
        quote!(
            coordinates(x),
            let r = [[cos(x), -sin(x), 0.0], [sin(x), cos(x), 0.0], [0.0, 0.0, 2.0]],
            let w = body_angular_velocity(r),
            let spin = w[2] * 2.0,
            kinetic = 0.5 * m * w.dot(diag(1.0, 1.0, 1.0) * w) + spin.powi(2) + (skew(w) * w)[0],
            potential = k * body_angular_velocity(w).norm_squared() + rigid_body(m, w, w, w),
        ),
        item(),
        &["not a rotation: (RᵀR)[2][2]"],
    );
    // An unknown name likewise: reported at each use, and nothing else.
    assert_errors(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2) + zz.dot([x, x, x]),
            potential = zz[1][2] * k,
        ),
        item(),
        &["unknown identifier `zz`"; 2],
    );
    // An error that uses no stand-in is still reported beside one.
    assert_errors(
        quote!(
            coordinates(x),
            let w = zz * 2.0,
            kinetic = 0.5 * m * dt(x).powi(2) + w.dot([x, x]),
            potential = [x, x].dot([x, x, x]),
        ),
        item(),
        &["unknown identifier `zz`", "cannot"],
    );
}

#[test]
fn other_expression_errors() {
    let k = |potential: TokenStream| quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), potential = #potential);
    assert_error(k(quote!(x.powi(2.5))), "`powi` takes an integer exponent");
    assert_error(k(quote!(x.sin(1.0))), "`sin` takes 1 argument, found 2");
    assert_error(
        k(quote!([x, x][2])),
        "index 2 is out of bounds for a 2-vector",
    );
    assert_error(k(quote!(1.0f32 * x)), "unsupported literal suffix `f32`");
    assert_error(k(quote!("x")), "expected a number");
    assert_error(
        k(quote!(if x { 1.0 } else { 2.0 })),
        "unsupported expression",
    );
    assert_error(
        k(quote!({
            let a = x;
            a * a;
        })),
        "remove this `;`",
    );
    assert_error(
        k(quote!((-1.0).sqrt())),
        "this constant expression evaluates to NaN",
    );
    assert_error(
        k(quote!(std::f64::consts::PHI)),
        "unsupported path; expected a name",
    );
}

#[test]
fn stubs_are_items() {
    // The stubs must parse, carry every generated method and constant, and
    // exist whenever the shape of the system is known.
    let f = failure(
        quote!(
            coordinates(x, y),
            inputs(u),
            kinetic = 0.5 * m * dt(x).powi(4)
        ),
        item(),
    );
    let stub = f.stub.expect("a stub");
    let file: syn::File = syn::parse2(stub).expect("stub items");
    let text = quote!(#file).to_string();
    for name in [
        "COORDINATES",
        "INPUTS",
        "EQUATIONS",
        "EQUATIONS_LATEX",
        "GENERATED_RUST",
        "fn mass_matrix",
        "fn forcing",
        "fn mass_matrix_and_forcing",
        "fn kinetic_energy",
        "fn potential_energy",
        "fn generalized_forces",
        "fn momenta",
        "fn accelerations",
    ] {
        assert!(text.contains(name), "no `{name}` in the stub");
    }
}

#[test]
fn an_input_in_no_force_is_an_error_at_its_name() {
    let f = assert_error(
        quote!(
            coordinates(x),
            inputs(f, h),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = f * dt(x)
        ),
        "input `h` appears in no force: `power` or `forces` must use an input for it to act on \
         the system; write `allow(unused_inputs)` in the attribute to keep an input that does \
         nothing",
    );
    assert!(
        f.stub.is_some(),
        "the shape is known: stubs keep calls quiet"
    );
    // An input used only where no force comes from is unused too.
    assert_error(
        quote!(
            coordinates(x),
            inputs(f),
            let push = f,
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = k * x * x
        ),
        "input `f` appears in no force",
    );
    // One error per declared name, naming the elements of a family.
    assert_errors(
        quote!(
            coordinates(x, y),
            inputs(tau[3], a, b),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
            forces = [tau[0] + a, tau[2]]
        ),
        item(),
        &[
            "input `tau[1]` appears in no force",
            "input `b` appears in no force",
        ],
    );
    assert_error(
        quote!(
            coordinates(x),
            inputs(tau[2]),
            kinetic = 0.5 * m * dt(x).powi(2)
        ),
        "the inputs `tau` appear in no force",
    );
    assert_error(
        quote!(
            coordinates(x, y),
            inputs(tau[3]),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
            forces = [tau[0], 0.0]
        ),
        "inputs `tau[1]`, `tau[2]` appear in no force",
    );
}

#[test]
fn allow_unused_inputs_accepts_an_input_in_no_force() {
    let attr = quote!(
        coordinates(x),
        inputs(f, h),
        allow(unused_inputs),
        kinetic = 0.5 * m * dt(x).powi(2),
        power = f * dt(x)
    );
    assert!(expand_checked(attr, item()).is_ok());
    assert_error(
        quote!(
            coordinates(x),
            allow(unused_inputs),
            allow(unused_inputs),
            kinetic = 0.5 * m * dt(x).powi(2)
        ),
        "`allow(unused_inputs)` is declared twice",
    );
    assert_error(
        quote!(
            coordinates(x),
            allow(unused_variables),
            kinetic = 0.5 * m * dt(x).powi(2)
        ),
        "expected `unused_inputs`",
    );
}

/// The messages with the line and column (from 1) where each starts.
fn located(attr: &str) -> Vec<(String, usize, usize)> {
    let attr: TokenStream = attr.parse().expect("tokens");
    failure(attr, item())
        .error
        .into_iter()
        .map(|e| {
            let at = e.span().start();
            (e.to_string(), at.line, at.column + 1)
        })
        .collect()
}

/// The documented constraint errors that no other case reaches: a
/// constraint on no coordinate (or velocity), an empty list and a velocity
/// constraint on an input, each once at its constraint (or the list).
#[test]
fn constraints_on_nothing_an_empty_list_and_an_input() {
    let got = located(
        "coordinates(x, y),
         kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
         potential = m * g * y,
         constraints = [x - l * y, l - 2.0]",
    );
    assert_eq!(
        got,
        [(
            "this constraint does not depend on the coordinates, so it constrains nothing"
                .to_string(),
            4,
            36
        )]
    );
    let got = located(
        "coordinates(x, y),
         kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
         potential = m * g * y,
         velocity_constraints = [dt(x) - l * dt(y), m * g]",
    );
    assert_eq!(
        got,
        [(
            "this constraint does not depend on the velocities, so it constrains nothing"
                .to_string(),
            4,
            53
        )]
    );
    let got = located(
        "coordinates(x, y),
         kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
         potential = m * g * y,
         constraints = []",
    );
    // Refused at the `[]` while lowering it, before the constraint
    // derivation's own `NoConstraints` message ("the constraint list is
    // empty ...") could be reached (issue 29, noted for the lead).
    assert_eq!(got, [("empty vector".to_string(), 4, 24)]);
    let got = located(
        "coordinates(x, y),
         inputs(u),
         kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
         potential = m * g * y,
         forces = [u, 0.0],
         velocity_constraints = [dt(x) - u * dt(y)]",
    );
    assert_eq!(
        got,
        [(
            "a velocity constraint cannot depend on an input".to_string(),
            6,
            34
        )]
    );
}

#[test]
fn scalar_is_f32_or_f64_at_its_token() {
    // Parsed from text, so the span has a line and column.
    let text = "coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), scalar = i32";
    let attr: TokenStream = text.parse().unwrap();
    let f = assert_error(attr, "`scalar` is `f32` or `f64`, not `i32`");
    let span = f.error.into_iter().next().unwrap().span();
    let column = text.find("i32").unwrap();
    assert_eq!((span.start().line, span.start().column), (1, column));
    assert_eq!(span.end().column, column + 3, "the span covers `i32` alone");
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), scalar = Vec<f32>),
        "not `Vec < f32 >`",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            scalar = f32,
            scalar = f64
        ),
        "`scalar` is declared twice",
    );
}

#[test]
fn f32_fields_with_scalar_f32() {
    let attr = quote!(
        coordinates(x),
        kinetic = 0.5 * m * dt(x).powi(2),
        scalar = f32
    );
    assert_errors(
        attr.clone(),
        quote!(
            pub struct S {
                pub m: f64,
            }
        ),
        &["parameter field `m` must be `f32`"],
    );
    let ok = expand_checked(
        attr,
        quote!(
            pub struct S {
                pub m: f32,
            }
        ),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    let text = ok.to_string();
    // The inherent methods in f32, and no `impl System` (which is f64).
    assert!(text.contains("SVector < f32 , 1 >"), "{text}");
    assert!(!text.contains("f64 ,") && !text.contains(": f64"), "{text}");
    assert!(!text.contains("System <"), "{text}");
    // `jacobians` needs the runtime's f64 Jacobians.
    assert_errors(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            scalar = f32,
            jacobians
        ),
        quote!(
            pub struct S {
                pub m: f32,
            }
        ),
        &["`scalar = f32` emits the inherent methods alone, and `jacobians` needs"],
    );
}
