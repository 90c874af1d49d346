//! Bad URDF input: each mistake is one compile error at the `urdf = ".."`
//! literal (or at the `lock` name), naming the file, the element and its
//! line. The files are written to a temporary folder, so the test does not
//! depend on the working directory.

use std::path::PathBuf;

use lagrangian_engine::expand_checked;
use proc_macro2::TokenStream;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("lagrangian-urdf-errors-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The one error of `#[lagrangian(urdf = "<file>" <extra>)]` over a file
/// holding `text`, with the (line, column) it points at in the attribute.
fn error(name: &str, text: Option<&str>, extra: &str) -> (String, usize, usize) {
    let path = dir().join(name);
    if let Some(text) = text {
        std::fs::write(&path, text).expect("write");
    }
    let attr: TokenStream = format!("urdf = {:?}{extra}", path.to_str().unwrap())
        .parse()
        .expect("tokens");
    let item: TokenStream = "pub struct R { pub g: f64 }".parse().expect("tokens");
    let Err(f) = expand_checked(attr, item) else {
        panic!("expected an error for {name}");
    };
    let all: Vec<syn::Error> = f.error.into_iter().collect();
    assert_eq!(
        all.len(),
        1,
        "{name}: {:?}",
        all.iter().map(|e| e.to_string()).collect::<Vec<_>>()
    );
    let at = all[0].span().start();
    (
        all[0].to_string().replace(path.to_str().unwrap(), "FILE"),
        at.line,
        at.column + 1,
    )
}

/// The expansion of a declaration over a file holding `text`, as text; an
/// error fails the test with its message.
fn expanded(name: &str, text: &str) -> String {
    let path = dir().join(name);
    std::fs::write(&path, text).expect("write");
    let attr: TokenStream = format!("urdf = {:?}", path.to_str().unwrap())
        .parse()
        .unwrap();
    let item: TokenStream = "pub struct R { pub g: f64 }".parse().unwrap();
    let out = expand_checked(attr, item)
        .map_err(|f| f.error.to_string())
        .unwrap();
    out.to_string()
}

const LINK: &str = "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" \
                    iyz=\"0\" izz=\"1\"/></inertial>";

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>\n")
}

fn arm(joint_type: &str, child_inertial: &str) -> String {
    robot(&format!(
        "<link name=\"base\"/>\n<link name=\"arm\">{child_inertial}</link>\n\
         <joint name=\"shoulder\" type=\"{joint_type}\">\n  <parent link=\"base\"/><child link=\"arm\"/>\n</joint>"
    ))
}

#[test]
fn a_missing_file() {
    let (msg, line, col) = error("missing.urdf", None, "");
    assert!(
        msg.starts_with("cannot read the URDF file `FILE`: "),
        "{msg}"
    );
    assert_eq!((line, col), (1, 8));
}

#[test]
fn malformed_xml_names_the_line() {
    let (msg, ..) = error(
        "malformed.urdf",
        Some("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n<link name=\"a\">\n</robot>\n"),
        "",
    );
    assert!(msg.starts_with("FILE:4: not well-formed XML"), "{msg}");
}

#[test]
fn an_unsupported_joint_type() {
    let (msg, ..) = error("floating.urdf", Some(&arm("floating", LINK)), "");
    assert!(
        msg.starts_with("FILE:5: joint `shoulder`: type `floating` is not supported"),
        "{msg}"
    );
}

#[test]
fn a_moving_link_without_an_inertial() {
    let (msg, ..) = error("no_inertial.urdf", Some(&arm("continuous", "")), "");
    assert!(
        msg.starts_with("FILE:4: link `arm` moves with joint `shoulder` but neither it nor"),
        "{msg}"
    );
}

#[test]
fn a_kinematic_loop() {
    let text = robot(&format!(
        "<link name=\"a\"/>\n<link name=\"b\">{LINK}</link>\n<link name=\"c\">{LINK}</link>\n\
         <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
         <joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/></joint>\n\
         <joint name=\"j3\" type=\"revolute\"><parent link=\"c\"/><child link=\"b\"/></joint>"
    ));
    let (msg, ..) = error("loop.urdf", Some(&text), "");
    assert!(
        msg.starts_with("FILE:8: link `b` is the child of joints `j1` and `j3`: a kinematic loop"),
        "{msg}"
    );
}

#[test]
fn a_lock_of_a_joint_the_file_lacks_points_at_the_name() {
    let (msg, line, col) = error("lock.urdf", Some(&arm("revolute", LINK)), ", lock(elbow)");
    assert!(msg.ends_with("has no joint `elbow` to lock"), "{msg}");
    // `urdf = "<path>", lock(elbow)`: the name after `lock(`.
    assert_eq!(line, 1);
    assert!(col > 20, "{col}");
}

#[test]
fn a_urdf_and_coordinates_at_once() {
    let (msg, ..) = error(
        "both.urdf",
        Some(&arm("revolute", LINK)),
        ", coordinates(x)",
    );
    assert_eq!(
        msg,
        "a `urdf` declaration declares `coordinates` itself: remove one of the two"
    );
}

#[test]
fn a_good_file_expands_with_a_dependency_on_it() {
    let text = expanded("good.urdf", &arm("revolute", LINK));
    assert!(text.contains("include_bytes"), "the file is tracked");
    assert!(
        text.contains("\"shoulder\""),
        "the coordinate is named after the joint"
    );
}

/// A robot with every kind of joint: revolute about a skew axis, a
/// prismatic slide, a mimic of it with a multiplier and an offset, and a
/// fixed link merged in, with turned origins and full inertia tensors. Its
/// expansion derives the forcing twice, by recursive Newton–Euler (emitted)
/// and from the Lagrangian, and refuses to expand if they differ at any of
/// four random states (1e-9 relative): expanding is the check.
#[test]
fn every_joint_kind_agrees_with_the_lagrangian() {
    let inertial = |m: f64, x: f64| {
        format!(
            "<inertial><origin xyz=\"{x} 0.02 -0.03\" rpy=\"0.1 -0.2 0.3\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"0.03\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.04\" iyz=\"0.003\" izz=\"0.05\"/></inertial>"
        )
    };
    let text = robot(&format!(
        "<link name=\"base\"/>\n<link name=\"a\">{}</link>\n<link name=\"b\">{}</link>\n\
         <link name=\"c\">{}</link>\n<link name=\"d\">{}</link>\n<link name=\"tool\">{}</link>\n\
         <joint name=\"ja\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>\
           <origin xyz=\"0 0 0.3\" rpy=\"0.2 0.4 -0.1\"/><axis xyz=\"0.3 -0.5 0.8\"/></joint>\n\
         <joint name=\"jb\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/>\
           <origin xyz=\"0.1 0.2 0\" rpy=\"1.5707963267948966 0 0\"/><axis xyz=\"0 1 0\"/>\
           <dynamics damping=\"0.7\"/></joint>\n\
         <joint name=\"jc\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/>\
           <origin xyz=\"0 0 0.25\"/><axis xyz=\"1 0 0\"/></joint>\n\
         <joint name=\"jd\" type=\"revolute\"><parent link=\"b\"/><child link=\"d\"/>\
           <origin xyz=\"0 0.1 0.25\" rpy=\"0 -1.5707963267948966 0\"/><axis xyz=\"0 0 -1\"/>\
           <mimic joint=\"jc\" multiplier=\"-2\" offset=\"0.3\"/></joint>\n\
         <joint name=\"jt\" type=\"fixed\"><parent link=\"c\"/><child link=\"tool\"/>\
           <origin xyz=\"0.05 0 0.1\" rpy=\"0 0 0.5\"/></joint>",
        inertial(1.2, 0.1),
        inertial(0.8, -0.05),
        inertial(0.5, 0.07),
        inertial(0.3, 0.02),
        inertial(0.2, 0.01),
    ));
    let text = expanded("kinds.urdf", &text);
    assert!(
        text.contains("[\"ja\" , \"jb\" , \"jc\"]"),
        "three coordinates: the mimic has none"
    );
}

/// The check that the Newton–Euler forcing agrees with the Lagrangian one
/// (to 1e-9 of the largest value, at four fixed states) is an internal
/// error when it fails, never emitted code: fed a forcing off by 1e-6 in
/// joint 0 through the test hook, the expansion is refused and says where;
/// off by 1e-13, well inside the check's tolerance, it expands.
#[test]
fn a_newton_euler_forcing_that_disagrees_is_an_internal_error() {
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            lagrangian_engine::urdf::rnea::offset_forcing_for_tests(0.0);
        }
    }
    let _reset = Reset;
    let text = arm("revolute", LINK);
    lagrangian_engine::urdf::rnea::offset_forcing_for_tests(1e-6);
    let (msg, _, _) = error("disagrees.urdf", Some(&text), "");
    assert!(
        msg.starts_with("internal error: the Newton–Euler forcing of joint 0 (")
            && msg.contains(") differs from the Lagrangian one ("),
        "{msg}"
    );
    lagrangian_engine::urdf::rnea::offset_forcing_for_tests(1e-13);
    expanded("agrees.urdf", &text);
    lagrangian_engine::urdf::rnea::offset_forcing_for_tests(0.0);
    expanded("exact.urdf", &text);
}
