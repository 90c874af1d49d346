//! Hardening, second pass (issue 29, items 4–7, the engine's parts): bad
//! and extreme input to URDF import, rotations, user functions and
//! integrals. Each test failed before its fix (see the commit messages).

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use lagrangian_engine::expand_checked;
use proc_macro2::TokenStream;
use quote::quote;

// ---------------------------------------------------------------- helpers

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("lagrangian-hardening2-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The error messages of an expansion (empty if it succeeded).
fn messages(attr: TokenStream, item: TokenStream) -> Vec<String> {
    match expand_checked(attr, item) {
        Ok(_) => Vec::new(),
        Err(f) => f.error.into_iter().map(|e| e.to_string()).collect(),
    }
}

/// The one error of an expansion, with its (line, column) in the tokens.
fn one_error(attr: TokenStream, item: TokenStream) -> (String, usize, usize) {
    let Err(f) = expand_checked(attr, item) else {
        panic!("expected an error");
    };
    let all: Vec<syn::Error> = f.error.into_iter().collect();
    assert_eq!(
        all.len(),
        1,
        "{:?}",
        all.iter().map(|e| e.to_string()).collect::<Vec<_>>()
    );
    let at = all[0].span().start();
    (all[0].to_string(), at.line, at.column)
}

fn urdf_attr(path: &std::path::Path) -> TokenStream {
    format!("urdf = {:?}", path.to_str().expect("utf-8 path"))
        .parse()
        .expect("tokens")
}

fn urdf_item() -> TokenStream {
    "pub struct R { pub g: f64 }".parse().expect("tokens")
}

/// The expansion of `urdf = <file holding text>`: Ok(code) or the messages.
fn urdf_expand(name: &str, text: &str) -> Result<String, Vec<String>> {
    let path = dir().join(name);
    std::fs::write(&path, text).expect("write");
    let out = expand_checked(urdf_attr(&path), urdf_item())
        .map(|t| t.to_string())
        .map_err(|f| {
            f.error
                .into_iter()
                .map(|e| e.to_string().replace(path.to_str().unwrap(), "FILE"))
                .collect()
        });
    let _ = std::fs::remove_file(&path);
    out
}

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>\n")
}

fn inertial(ixx: &str, ixy: &str, iyy: &str, izz: &str) -> String {
    format!(
        "<inertial><mass value=\"1\"/>\n<inertia ixx=\"{ixx}\" ixy=\"{ixy}\" ixz=\"0\" \
         iyy=\"{iyy}\" iyz=\"0\" izz=\"{izz}\"/></inertial>"
    )
}

/// A one-joint arm: link `arm` (its `<inertia>` on line 5) on joint
/// `shoulder` about `axis`.
fn arm(inertial: &str, axis: &str) -> String {
    robot(&format!(
        "<link name=\"base\"/>\n<link name=\"arm\">{inertial}</link>\n\
         <joint name=\"shoulder\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>\
         <axis xyz=\"{axis}\"/></joint>"
    ))
}

// ------------------------------------------------------------ 5. URDF reads

/// `urdf = "/dev/zero"` read until memory ran out; now the read stops past
/// `MAX_URDF_BYTES` with a message saying so, at the literal.
#[test]
#[cfg(unix)]
fn an_endless_urdf_file_is_refused_at_the_size_limit() {
    let (msg, ..) = one_error(urdf_attr(std::path::Path::new("/dev/zero")), urdf_item());
    assert_eq!(
        msg,
        "cannot read the URDF file `/dev/zero`: the file is longer than the 64 MiB a URDF \
         file may have"
    );
    assert_eq!(lagrangian_engine::urdf::MAX_URDF_BYTES, 64 << 20);
}

/// A 20 MB file of mostly irrelevant elements (one `<material>` per line,
/// each element's line looked up) with a joint error on its last line.
/// The lines used to be found by rescanning the text from its start for
/// every element: quadratic, 103 s killed at 20 MB. Now one index of line
/// starts: the expansion must report the right line (so the lookups are
/// right far into the file) and finish well within a hang guard of 120 s
/// (measured: see the commit; the guard is time only as a bound on a hang,
/// the quadratic reading took minutes).
#[test]
fn a_large_urdf_file_is_read_in_linear_time() {
    let filler = "<material name=\"m\"><color rgba=\"0.1 0.2 0.3 1\"/></material>\n";
    let count = 20_000_000 / filler.len();
    let mut body = String::with_capacity(20_100_000);
    body.push_str(&format!(
        "<link name=\"base\"/>\n<link name=\"arm\">{}</link>\n",
        inertial("1", "0", "1", "1").replace('\n', " ")
    ));
    for _ in 0..count {
        body.push_str(filler);
    }
    body.push_str(
        "<joint name=\"shoulder\" type=\"planar\"><parent link=\"base\"/>\
         <child link=\"arm\"/></joint>",
    );
    let text = robot(&body);
    assert!(text.len() > 20_000_000, "{}", text.len());
    // The joint is on line 2 (`<robot>`) + 2 (the links) + count + 1.
    let joint_line = 3 + 2 + count;
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = send.send(urdf_expand("large.urdf", &text));
    });
    let out = receive
        .recv_timeout(Duration::from_secs(120))
        .expect("the 20 MB file expanded within the hang guard");
    let msgs = out.expect_err("a planar joint is an error");
    assert_eq!(
        msgs,
        vec![format!(
            "FILE:{joint_line}: joint `shoulder`: type `planar` is not supported (the base is \
             fixed; declare a free body by hand with `rigid_body`)"
        )]
    );
}

// ---------------------------------------------- 6. physically impossible data

#[test]
fn a_negative_moment_of_inertia_is_refused_at_its_line() {
    let msgs = urdf_expand("neg.urdf", &arm(&inertial("-1", "0", "1", "1"), "0 0 1")).unwrap_err();
    assert_eq!(
        msgs,
        vec!["FILE:5: link `arm`: negative moment of inertia ixx = -1"]
    );
}

#[test]
fn an_indefinite_inertia_is_refused_at_its_line() {
    // Diagonal 1, 1, 1 with ixy = 2: principal moments −1, 1, 3.
    let msgs = urdf_expand("indef.urdf", &arm(&inertial("1", "2", "1", "1"), "0 0 1")).unwrap_err();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with(
            "FILE:5: link `arm`: the inertia tensor is not positive semi-definite \
             (principal moments -1, 1, 3; tolerance 1e-6 of the trace)"
        ),
        "{msgs:?}"
    );
}

#[test]
fn an_inertia_against_the_triangle_inequality_is_refused() {
    // 1 + 1 < 3: no distribution of mass has these moments.
    let msgs = urdf_expand("tri.urdf", &arm(&inertial("1", "0", "1", "3"), "0 0 1")).unwrap_err();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with("FILE:5: link `arm`: the principal moments 1, 1, 3 violate"),
        "{msgs:?}"
    );
}

#[test]
fn inertias_at_the_edge_of_possible_are_accepted() {
    // A thin rod (0, 1, 1), written to six digits (1 + 0.000000 vs
    // 1.000001: within the tolerance of 1e-6 of the trace), a flat plate
    // (1, 2, 3), and a point mass (zero tensor).
    for (n, i) in [
        ("rod", inertial("0", "0", "1", "1.000001")),
        ("plate", inertial("1", "0", "2", "3")),
        ("point", inertial("0", "0", "0", "0")),
    ] {
        let name = format!("{n}.urdf");
        // A point mass on its own joint axis would have no inertia about
        // it: the arm gets an offset centre of mass.
        let text = arm(&i, "0 0 1").replace(
            "<mass value=\"1\"/>",
            "<origin xyz=\"0.5 0 0\"/><mass value=\"1\"/>",
        );
        if let Err(m) = urdf_expand(&name, &text) {
            panic!("{n}: {m:?}");
        }
    }
}

/// `<axis xyz="1e200 0 0"/>`: the squares overflowed, the axis became 0/∞
/// and the expansion ended in an internal error with no file or line. Now
/// scaled first: the same expansion as `1 0 0`.
#[test]
fn a_huge_or_tiny_urdf_axis_is_normalized_without_overflow() {
    let i = inertial("1", "0", "1", "1");
    let unit = urdf_expand("x.urdf", &arm(&i, "1 0 0")).expect("unit axis");
    for axis in ["1e200 0 0", "1e-200 0 0", "1e300 0 0"] {
        let got = urdf_expand("x.urdf", &arm(&i, axis)).unwrap_or_else(|m| panic!("{m:?}"));
        assert_eq!(got, unit, "{axis}");
    }
}

// ------------------------------------------------------ 7. the smaller ones

fn item() -> TokenStream {
    quote!(
        pub struct S {
            pub m: f64,
            pub l: f64,
        }
    )
}

/// `f` calls `g`, which calls `f`: reported as "`g` calls itself" before.
#[test]
fn mutual_recursion_names_the_cycle() {
    let msgs = messages(
        quote!(
            coordinates(x),
            let f = |v| g(v) * 2.0,
            let g = |v| f(v) + 1.0,
            kinetic = 0.5 * m * g(dt(x)),
        ),
        item(),
    );
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with(
            "user functions call each other in a cycle, `g` → `f` → `g`: a user function \
             cannot be recursive, directly or through others"
        ),
        "{msgs:?}"
    );
    // A function calling itself keeps its own message.
    let msgs = messages(
        quote!(
            coordinates(x),
            let f = |v| f(v) + 1.0,
            kinetic = 0.5 * m * f(dt(x)),
        ),
        item(),
    );
    assert!(msgs[0].starts_with("`f` calls itself"), "{msgs:?}");
}

/// `let sin = |s| s` replaced the built-in silently; now the error of
/// every other shadowing, at the name, at the top level and in a block.
#[test]
fn a_user_function_named_like_a_builtin_is_refused() {
    let msgs = messages(
        quote!(
            coordinates(x),
            let sin = |s| s,
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = m * sin(x),
        ),
        item(),
    );
    assert_eq!(
        msgs,
        vec![
            "`sin` is already declared: it is a built-in function; every name must be unique \
             (no shadowing)"
        ]
    );
    let msgs = messages(
        quote!(
            coordinates(x),
            kinetic = {
                let norm = |v| v * 2.0;
                0.5 * m * norm(dt(x)) * dt(x)
            },
        ),
        item(),
    );
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with("`norm` is already declared: it is a built-in function"),
        "{msgs:?}"
    );
    // A value (not a function) of such a name replaces nothing: a call of
    // `norm` still reaches the built-in, so it stays allowed.
    assert_eq!(
        messages(
            quote!(
                coordinates(x),
                let norm = 2.0,
                kinetic = 0.5 * m * norm * dt(x).powi(2),
            ),
            item(),
        ),
        Vec::<String>::new()
    );
}

/// `s.powi(100000)` in an exact integral was refused as "not a whole
/// number"; now the exponent and the limit.
#[test]
fn a_huge_whole_exponent_in_an_integral_gives_the_limit() {
    let msgs = messages(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * integral(0.0..l, |s| (s / l).powi(100000)) * dt(x).powi(2),
        ),
        item(),
    );
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with(
            "this integrand is not a polynomial in `s` that can be integrated exactly: it \
             raises an expression in `s` to the power 100000, above the largest exponent \
             integrated exactly, 64;"
        ),
        "{msgs:?}"
    );
    // 64 itself is exact.
    assert_eq!(
        messages(
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * integral(0.0..l, |s| (s / l).powi(64)) * dt(x).powi(2),
            ),
            item(),
        ),
        Vec::<String>::new()
    );
}

// ---------------------------------------------- 4. rotations that are not

/// Lowers `e` with coordinates `a`, `b` and parameters `k`, `n` (values
/// 2 and 3), and its values at a = 0.7, b = −0.4.
fn rotation_values(e: TokenStream) -> Result<Vec<f64>, String> {
    use lagrangian_engine::expr::{Graph, Sym};
    use lagrangian_engine::lower::{Lowerer, Value};
    let mut g = Graph::new();
    let mut d = lagrangian_engine::diff::Differentiator::new();
    let mut globals = std::collections::HashMap::new();
    for (i, n) in ["a", "b"].iter().enumerate() {
        globals.insert(n.to_string(), Value::Scalar(g.sym(Sym::Coord(i as u32))));
    }
    for (i, n) in ["k", "n"].iter().enumerate() {
        globals.insert(n.to_string(), Value::Scalar(g.sym(Sym::Param(i as u32))));
    }
    let e: syn::Expr = syn::parse2(e).expect("expression");
    let ids = match Lowerer::new(&mut g, &mut d, globals, 2).lower(&e) {
        Ok(Value::Matrix(m)) => m.entries,
        Ok(Value::Vector(v)) => v,
        Ok(Value::Scalar(x)) => vec![x],
        Ok(_) => panic!("not a value"),
        Err(e) => return Err(e.to_string()),
    };
    let env = |s: Sym| match s {
        Sym::Coord(i) => [0.7, -0.4][i as usize],
        Sym::Param(i) => [2.0, 3.0][i as usize],
        _ => 0.0,
    };
    let all = g.eval_all(&ids, &env);
    Ok(ids.iter().map(|x| all[x.0 as usize]).collect())
}

fn close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol, "{a:?} vs {b:?}");
    }
}

/// `rot_axis([2, 0, 0], a)` was not a rotation (entries up to 4, the
/// inertia 4×); a literal axis is now divided by its norm at expansion:
/// the same values to the bit as the unit axis, which are rot_x's.
#[test]
fn a_literal_axis_of_any_length_is_normalized() {
    let unit = rotation_values(quote!(rot_axis([1.0, 0.0, 0.0], a))).unwrap();
    assert_eq!(
        rotation_values(quote!(rot_axis([2.0, 0.0, 0.0], a))).unwrap(),
        unit
    );
    assert_eq!(
        rotation_values(quote!(rot_axis([1e300, 0.0, 0.0], a))).unwrap(),
        unit
    );
    // 1 ulp of cos: the two forms of the same rotation.
    close(&unit, &rotation_values(quote!(rot_x(a))).unwrap(), 1e-16);
    // A skew literal: RᵀR = I to rounding (3 ulps of the entries, which
    // are at most 1), and R fixes the axis.
    let rtr = rotation_values(quote!(
        rot_axis([3.0, 0.0, 4.0], a).transpose() * rot_axis([3.0, 0.0, 4.0], a)
    ))
    .unwrap();
    close(&rtr, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], 4e-16);
    close(
        &rotation_values(quote!(rot_axis([3.0, 0.0, 4.0], a) * [0.6, 0.0, 0.8])).unwrap(),
        &[0.6, 0.0, 0.8],
        2e-16,
    );
}

/// `rot_axis([0, 0, 0], a)` was silently the identity; `rot_quat(0, 0, 0,
/// 0)` the identity too: both are errors at the call.
#[test]
fn a_zero_axis_or_quaternion_is_refused() {
    let e = rotation_values(quote!(rot_axis([0.0, 0.0, 0.0], a))).unwrap_err();
    assert_eq!(e, "the axis of `rot_axis` is zero: it has no direction");
    let e = rotation_values(quote!(rot_quat(0.0, 0.0, 0.0, 0.0))).unwrap_err();
    assert_eq!(
        e,
        "the quaternion of `rot_quat` is zero: it has no direction"
    );
}

/// An axis of parameters is divided by its norm in the generated code:
/// `rot_axis([k, n, 0], a)` with k = 2, n = 3 is the rotation about
/// (2, 3, 0)/√13 (before: the entries of a matrix 13× too large).
#[test]
fn an_axis_of_parameters_is_normalized_in_the_equations() {
    let r = 13f64.sqrt();
    let (x, y) = (2.0 / r, 3.0 / r);
    let got = rotation_values(quote!(rot_axis([k, n, 0.0], a))).unwrap();
    let want = rotation_values(quote!(rot_axis([#x, #y, 0.0], a))).unwrap();
    // Different roundings of the same unit axis: 2 ulps.
    close(&got, &want, 4.5e-16);
    let rtr = rotation_values(quote!(
        rot_axis([k, n, 0.0], a).transpose() * rot_axis([k, n, 0.0], a)
    ))
    .unwrap();
    close(
        &rtr,
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        4.5e-16,
    );
}

/// `rot_quat` of a quaternion of norm 2 gave a matrix with entries up to
/// −7 (the inertia 16×); now the rotation of q / |q|, literal or of
/// parameters: (0, 0, 0, 2) is a half turn about z, (k, 0, 0, n) the
/// turn by 2 atan2(n, k) about z.
#[test]
fn a_quaternion_of_any_norm_is_normalized() {
    let half = rotation_values(quote!(rot_quat(0.0, 0.0, 0.0, 2.0))).unwrap();
    assert_eq!(half, [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]);
    let got = rotation_values(quote!(rot_quat(k, 0.0, 0.0, n))).unwrap();
    let angle = 2.0 * 3f64.atan2(2.0);
    let want = rotation_values(quote!(rot_z(#angle))).unwrap();
    // 1 − 2z² against cos of the angle: a few ulps of 1.
    close(&got, &want, 1e-15);
    // A moving quaternion (coordinates) is used as given: a free body's
    // quaternion coordinates are kept unit by the model, not here.
    // (a, a, 0, 0) at a = 0.7: R[1][1] = 1 − 2 x² = 0.02, where q / |q|
    // would give 0.
    let moving = rotation_values(quote!(rot_quat(a, a, 0.0, 0.0))).unwrap();
    assert!((moving[4] - 0.02).abs() < 1e-15, "{moving:?}");
}

// ------------------------------------------ 7. fractions of nested integrals

/// The numbers of `text` that print with 12 or more digits after the
/// point: floats where a fraction belongs.
fn long_floats(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            let num = &text[start..i];
            if num.split('.').nth(1).is_some_and(|f| f.len() >= 12) {
                out.push(num.to_string());
            }
        } else {
            i += 1;
        }
    }
    out
}

/// A beam w(s) = a (s/l)² + b (s/l)³ on a slider whose foreshortening
/// u(s) = −½ ∫₀ˢ w′(r)² dr enters the kinetic energy inside the integral
/// over the beam: every coefficient is a rational number (a polynomial
/// integrated twice), and used to print as `279/270`, `0.04761904761904767`
/// (1/21) and `0.07363636363636364` (81/1100).
#[test]
fn nested_integrals_print_exact_reduced_fractions() {
    let d = lagrangian_engine::Derived::new(
        quote!(
            coordinates(x, a, b),
            let w = |r| a * (r / l).powi(2) + b * (r / l).powi(3),
            let u = |s| -0.5 * integral(0.0..s, |r| diff(w(r), r).powi(2)),
            kinetic = 0.5 * mu * integral(0.0..l, |s| (dt(x) + dt(u(s))).powi(2) + dt(w(s)).powi(2)),
            potential = 0.5 * ei * integral(0.0..l, |s| diff(w(s), s, 2).powi(2)),
        ),
        quote!(
            pub struct Beam {
                pub mu: f64,
                pub l: f64,
                pub ei: f64,
            }
        ),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    let text = d.equations_text(lagrangian_engine::print::Style::Text);
    assert_eq!(long_floats(&text), Vec::<String>::new(), "{text}");
    // Every fraction in lowest terms.
    let gcd = |mut a: u64, mut b: u64| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    let b = text.as_bytes();
    for (i, _) in text.match_indices('/') {
        let digits = |range: &mut dyn Iterator<Item = usize>| -> String {
            let mut v: Vec<u8> = range
                .map_while(|j| b[j].is_ascii_digit().then_some(b[j]))
                .collect();
            if v.is_empty() {
                return String::new();
            }
            v.shrink_to_fit();
            String::from_utf8(v).unwrap()
        };
        let den = digits(&mut (i + 1..b.len()));
        let mut num = digits(&mut (0..i).rev());
        num = num.chars().rev().collect();
        if let (Ok(p), Ok(q)) = (num.parse::<u64>(), den.parse::<u64>()) {
            assert_eq!(gcd(p, q), 1, "{p}/{q} in {text}");
        }
    }
    assert!(text.contains("31/30*b_dot/l"), "{text}");
}

// ------------------------------------------- 5. memory at the node budget

/// A URDF chain of `n` revolute links, alternating z and y axes (as in
/// `engine/examples/urdf_chain.rs`).
fn chain(n: usize) -> String {
    let mut s = String::from("<link name=\"l0\"/>\n");
    for k in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{k}\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"/>\
             </inertial></link>\n<joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{k}\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 {} {}\"/></joint>\n",
            k - 1,
            k % 2,
            1 - k % 2
        ));
    }
    robot(&s)
}

/// A 2,000-link chain reached 6.5 GB (5.7 GB for this chain) before the
/// node budget stopped it: the side table of rotated vectors grew as N³.
/// The expansion runs in a child process (this test binary again, this
/// test alone) whose peak resident memory (`VmHWM`) it prints; it must end
/// at the node budget below 2 GB (measured 0.77 GB, README).
#[test]
#[cfg(target_os = "linux")]
fn a_long_urdf_chain_stops_at_the_node_budget_in_bounded_memory() {
    const CHILD: &str = "LAGRANGIAN_HARDENING2_CHAIN_CHILD";
    if std::env::var_os(CHILD).is_some() {
        let msgs = urdf_expand("chain.urdf", &chain(2000)).expect_err("over the node budget");
        let status = std::fs::read_to_string("/proc/self/status").expect("status");
        let hwm = status
            .lines()
            .find(|l| l.starts_with("VmHWM:"))
            .expect("VmHWM");
        println!(
            "CHAIN {hwm} | {} errors, the first: {}",
            msgs.len(),
            msgs[0]
        );
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().expect("test binary"))
        .args([
            "--exact",
            "a_long_urdf_chain_stops_at_the_node_budget_in_bounded_memory",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, "1")
        .output()
        .expect("run the child");
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.contains("CHAIN "))
        .unwrap_or_else(|| panic!("no report: {text} {}", String::from_utf8_lossy(&out.stderr)));
    assert!(
        line.contains("the derivation exceeded the node budget of 2000000 expression nodes"),
        "{line}"
    );
    let kb: u64 = line
        .split("VmHWM:")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|k| k.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    eprintln!("peak resident memory of the 2,000-link chain: {kb} kB");
    assert!(kb < 2_000_000, "{kb} kB at the node budget: {line}");
}
