//! `outputs(...)` and `frame(name, link, xyz, rpy)` through the engine,
//! without rustc: every mistake is an `Err` with its message (the spans are
//! checked by `tests/ui/output_*.rs` in the root crate), and what a
//! correct declaration derives (shapes, which outputs have rates).

use lagrangian_engine::expand::{Derived, OutputShape};
use lagrangian_engine::expand_checked;
use proc_macro2::TokenStream;
use quote::quote;

fn item() -> TokenStream {
    quote!(
        pub struct S {
            pub m: f64,
            pub l: f64,
            pub g: f64,
        }
    )
}

fn base(outputs: TokenStream) -> TokenStream {
    quote!(
        coordinates(x, theta),
        inputs(f),
        let tip = [x + l * theta.sin(), -l * theta.cos(), 0.0],
        kinetic = 0.5 * m * (dt(x).powi(2) + dt(tip).norm_squared()),
        potential = m * g * tip[1],
        forces = [f, 0.0],
        #outputs
    )
}

fn errors(outputs: TokenStream) -> Vec<String> {
    match expand_checked(base(outputs), item()) {
        Ok(_) => panic!("expected an error"),
        Err(f) => f.error.into_iter().map(|e| e.to_string()).collect(),
    }
}

fn one_error(outputs: TokenStream, expected: &str) {
    let got = errors(outputs);
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains(expected),
        "expected `{expected}` in `{}`",
        got[0]
    );
}

#[test]
fn shapes_and_rates() {
    let d = Derived::new(
        base(quote!(outputs(
            tip,
            height = tip[1],
            spin = [[theta.cos(), 0.0], [x, 1.0]],
            speed = dt(x) * x,
            body = frame(rot_z(theta), tip),
        ))),
        item(),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    let got: Vec<(String, OutputShape, bool)> = d
        .outputs
        .iter()
        .map(|o| (o.name.to_string(), o.shape, o.rates.is_some()))
        .collect();
    assert_eq!(
        got,
        [
            ("tip".into(), OutputShape::Vector(3), true),
            ("height".into(), OutputShape::Scalar, true),
            ("spin".into(), OutputShape::Matrix(2, 2), true),
            ("speed".into(), OutputShape::Scalar, false),
            ("body".into(), OutputShape::Frame, true),
        ]
    );
    let body = &d.outputs[4];
    let rates = body.rates.as_ref().unwrap();
    assert_eq!(
        (body.value.len(), rates.jacobian.len(), rates.bias.len()),
        (12, 12, 6)
    );
    // One program per generated method: 4 per output of (t, q), 1 for speed.
    assert_eq!(d.output_programs().len(), 4 * 4 + 1);
    assert!(
        expand_checked(
            base(quote!(outputs(tip, body = frame(rot_z(theta), tip)))),
            item()
        )
        .is_ok()
    );
}

#[test]
fn a_name_that_clashes_is_refused() {
    one_error(
        quote!(outputs(mass_matrix = tip)),
        "the output `mass_matrix` would generate the method `mass_matrix`",
    );
    one_error(
        quote!(outputs(constraint = x)),
        "the output `constraint` would generate the method `constraint_jacobian`",
    );
    one_error(
        quote!(outputs(tip, tip)),
        "the output `tip` is declared twice",
    );
    one_error(
        quote!(outputs(a = tip, a_velocity = x)),
        "the output `a_velocity` would generate the method `a_velocity`, which the output `a` \
         generates too",
    );
    one_error(
        quote!(outputs(frame_jacobian = x)),
        "`frame_jacobian`, which `#[lagrangian]` already generates",
    );
}

#[test]
fn a_frame_needs_a_rotation_and_a_position() {
    one_error(
        quote!(outputs(
            body = frame([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]], tip)
        )),
        "not a rotation",
    );
    one_error(
        quote!(outputs(body = frame(tip, tip))),
        "not a rotation: the first argument of `frame` is a 3×3 rotation matrix, found a 3-vector",
    );
    one_error(
        quote!(outputs(body = frame(rot_z(theta), [x, 0.0]))),
        "the second argument of `frame` is the origin's position, a 3-vector; found a 2-vector",
    );
    one_error(
        quote!(outputs(body = frame(rot_z(theta)))),
        "`frame` takes a rotation and a position, `frame(R, p)`; found 1 argument",
    );
    one_error(
        quote!(outputs(body = frame(rot_z(dt(theta)), tip))),
        "the frame `body` depends on a velocity",
    );
}

#[test]
fn a_shape_that_is_not_an_output_is_refused() {
    one_error(
        quote!(outputs(sq = |s| s * s)),
        "an output is a scalar, a vector, a matrix or `frame(rotation, position)`; `sq` is a \
         user function of 1 argument",
    );
    one_error(
        quote!(outputs(points = scan(0..2, tip, |p, k| p + [l, 0.0, 0.0]))),
        "`points` is a list of",
    );
}

#[test]
fn an_output_of_an_input_is_refused() {
    one_error(
        quote!(outputs(push = f * x)),
        "the output `push` depends on an input",
    );
}

#[test]
fn an_unknown_name_in_an_output_is_one_error() {
    one_error(quote!(outputs(tipp)), "unknown identifier `tipp`");
}

#[test]
fn a_tool_frame_without_urdf_is_refused() {
    let attr = quote!(
        coordinates(x),
        kinetic = 0.5 * m * dt(x).powi(2),
        frame(tool, link, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    );
    let e = expand_checked(attr, item()).expect_err("an error").error;
    assert!(
        e.to_string().contains("this declaration has no `urdf`"),
        "{e}"
    );
}

#[test]
fn a_tool_frame_on_a_missing_link_is_refused() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/robots/ur5_robot.urdf"
    );
    let attr = quote!(urdf = #path, frame(tool, wrist_4_link, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]));
    let e = expand_checked(
        attr,
        quote!(
            pub struct R {
                pub g: f64,
            }
        ),
    )
    .expect_err("an error")
    .error;
    assert!(
        e.to_string()
            .contains("has no link `wrist_4_link` to fix the tool frame `tool` to"),
        "{e}"
    );
    let attr = quote!(urdf = #path, frame(tool, wrist_3_link, [0.0, 0.1], [0.0, 0.0, 0.0]));
    let e = expand_checked(
        attr,
        quote!(
            pub struct R {
                pub g: f64,
            }
        ),
    )
    .expect_err("an error")
    .error;
    assert!(
        e.to_string().contains("the origin `xyz` is three numbers"),
        "{e}"
    );
}

/// The links in the file's order, then `com`, then the tool frames.
#[test]
fn a_urdf_robot_has_every_link_the_com_and_its_tool() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/robots/ur5_robot.urdf"
    );
    let attr = quote!(urdf = #path, frame(tool, wrist_3_link, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]));
    let d = Derived::new(
        attr,
        quote!(
            pub struct R {
                pub g: f64,
            }
        ),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    let names: Vec<String> = d.outputs.iter().map(|o| o.name.to_string()).collect();
    assert_eq!(
        names,
        [
            "link_base_link",
            "link_shoulder_link",
            "link_upper_arm_link",
            "link_forearm_link",
            "link_wrist_1_link",
            "link_wrist_2_link",
            "link_wrist_3_link",
            "link_ee_link",
            "link_base",
            "link_tool0",
            "link_world",
            "com",
            "tool",
        ]
    );
    assert!(d.outputs.iter().all(|o| o.rates.is_some()));
}
