//! Matrices, rotations, angular velocities and rigid bodies in the
//! declaration language, through `Derived::new` (no rustc): the heavy
//! symmetric top's M in closed form, the twelve Euler-angle sequences'
//! body angular velocities, and the errors.

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Graph, Id, Sym};
use proc_macro2::TokenStream;
use quote::quote;

fn derived(attr: TokenStream, item: TokenStream) -> Derived {
    match Derived::new(attr, item) {
        Ok(d) => d,
        Err(f) => panic!("unexpected error: {}", f.error),
    }
}

fn top() -> Derived {
    derived(
        quote!(
            coordinates(psi, theta, phi),
            let rot = rot_z(psi) * rot_x(theta) * rot_z(phi),
            let w = body_angular_velocity(rot),
            let inertia = diag(i1, i1, i3),
            kinetic = 0.5 * w.dot(inertia * w),
            potential = m * g * l * (rot * [0.0, 0.0, 1.0])[2],
        ),
        quote!(
            pub struct Top {
                pub m: f64,
                pub g: f64,
                pub l: f64,
                pub i1: f64,
                pub i3: f64,
            }
        ),
    )
}

/// Whether `root` depends on the symbol `s` (a walk of the DAG).
fn depends_on(g: &Graph, root: Id, s: Sym) -> bool {
    g.reachable(&[root])
        .into_iter()
        .any(|id| matches!(g.node(id), lagrangian_engine::expr::Node::Sym(x) if *x == s))
}

fn show(d: &Derived, x: Id) -> String {
    let s = |v: &[lagrangian_engine::expand::Elem]| v.iter().map(|e| e.name()).collect::<Vec<_>>();
    let (p, c, u) = (s(&d.model.params), s(&d.model.coords), s(&d.model.inputs));
    let names = lagrangian_engine::print::Names {
        params: &p,
        coords: &c,
        inputs: &u,
    };
    lagrangian_engine::print::print(&d.graph, &names, x, lagrangian_engine::print::Style::Text)
}

/// A seeded generator of values in [-2, 2).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    }
}

/// The top's parameters in field order: m, g, l, i1, i3.
const TOP_PARAMS: [f64; 5] = [1.3, 9.81, 0.4, 0.7, 0.25];

#[test]
fn top_mass_matrix_is_the_closed_form() {
    let d = top();
    let m = &d.equations.mass.to_dense();
    for (i, row) in m.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            eprintln!("M[{i}][{j}] = {}", show(&d, x));
        }
    }
    for (i, &x) in d.equations.forcing.iter().enumerate() {
        eprintln!("f[{i}] = {}", show(&d, x));
    }
    // No ψ (q₀) or φ (q₂) anywhere in M or f: the cyclic coordinates.
    let roots: Vec<Id> = m
        .iter()
        .flatten()
        .chain(&d.equations.forcing)
        .copied()
        .collect();
    for &r in &roots {
        assert!(
            !depends_on(&d.graph, r, Sym::Coord(0)),
            "{} depends on psi",
            show(&d, r)
        );
        assert!(
            !depends_on(&d.graph, r, Sym::Coord(2)),
            "{} depends on phi",
            show(&d, r)
        );
    }
    // The structural zeros are constant zeros, not sums that happen to vanish.
    for (i, j) in [(0, 1), (1, 0), (1, 2), (2, 1)] {
        assert_eq!(d.graph.as_const(m[i][j]), Some(0.0), "M[{i}][{j}]");
    }
    let mut rng = Rng(11);
    for _ in 0..50 {
        let q = [rng.next(), rng.next(), rng.next()];
        let v = [rng.next(), rng.next(), rng.next()];
        let env = |s: Sym| match s {
            Sym::Param(i) => TOP_PARAMS.get(i as usize).copied().unwrap_or(0.0),
            Sym::Coord(i) => q[i as usize],
            Sym::Vel(i) => v[i as usize],
            _ => 0.0,
        };
        let [_, _, _, i1, i3] = TOP_PARAMS;
        let (s, c) = q[1].sin_cos();
        let want = [
            [i1 * s * s + i3 * c * c, 0.0, i3 * c],
            [0.0, i1, 0.0],
            [i3 * c, 0.0, i3],
        ];
        let all = d.graph.eval_all(&roots, &env);
        for i in 0..3 {
            for j in 0..3 {
                let got = all[m[i][j].0 as usize];
                assert!(
                    (got - want[i][j]).abs() <= 1e-14,
                    "M[{i}][{j}] = {got}, want {}",
                    want[i][j]
                );
            }
        }
    }
}

/// An elementary rotation about axis `k`, numerically.
fn rot(k: usize, a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let mut r = [[0.0; 3]; 3];
    r[k][k] = 1.0;
    r[i][i] = c;
    r[j][j] = c;
    r[j][i] = s;
    r[i][j] = -s;
    r
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// dR/da of `rot(k, a)`: R [e_k]ₓ.
fn rot_rate(k: usize, a: f64) -> [[f64; 3]; 3] {
    let mut e = [[0.0; 3]; 3];
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    e[j][i] = 1.0;
    e[i][j] = -1.0;
    mul(&rot(k, a), &e)
}

/// The oracle: ω_body from Rᵀ Ṙ with Ṙ by the product rule, numerically.
fn body_rate_oracle(axes: [usize; 3], q: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let r: Vec<_> = (0..3).map(|k| rot(axes[k], q[k])).collect();
    let dr: Vec<_> = (0..3).map(|k| rot_rate(axes[k], q[k])).collect();
    let whole = mul(&mul(&r[0], &r[1]), &r[2]);
    let mut rdot = [[0.0; 3]; 3];
    for k in 0..3 {
        let mut f = [r[0], r[1], r[2]];
        f[k] = dr[k];
        let term = mul(&mul(&f[0], &f[1]), &f[2]);
        for i in 0..3 {
            for j in 0..3 {
                rdot[i][j] += v[k] * term[i][j];
            }
        }
    }
    let mut w = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            w[i][j] = (0..3).map(|l| whole[l][i] * rdot[l][j]).sum();
        }
    }
    [w[2][1], w[0][2], w[1][0]]
}

/// The textbook closed form ω_body = α̇ R_cᵀ R_bᵀ e_a + β̇ R_cᵀ e_b + γ̇ e_c,
/// built directly in the graph (sparse: the zero entries are constants the
/// sums drop), for its operation count and as a second oracle.
fn closed_form(g: &mut Graph, axes: [usize; 3]) -> [Id; 3] {
    let q: Vec<Id> = (0..3).map(|i| g.sym(Sym::Coord(i))).collect();
    let v: Vec<Id> = (0..3).map(|i| g.sym(Sym::Vel(i))).collect();
    // Rᵀ of an elementary rotation, as graph entries.
    let rot_t = |g: &mut Graph, k: usize, a: Id| -> [[Id; 3]; 3] {
        let (c, s) = (
            g.func(lagrangian_engine::expr::Func::Cos, a),
            g.func(lagrangian_engine::expr::Func::Sin, a),
        );
        let ns = g.neg(s);
        let (zero, one) = (g.constant(0.0), g.constant(1.0));
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let mut r = [[zero; 3]; 3];
        r[k][k] = one;
        r[i][i] = c;
        r[j][j] = c;
        r[i][j] = s;
        r[j][i] = ns;
        r
    };
    let apply = |g: &mut Graph, m: &[[Id; 3]; 3], x: [Id; 3]| -> [Id; 3] {
        [0, 1, 2].map(|i| {
            let t: Vec<(Id, f64)> = (0..3).map(|k| (g.mul(m[i][k], x[k]), 1.0)).collect();
            g.sum(&t)
        })
    };
    let e = |g: &mut Graph, k: usize, rate: Id| -> [Id; 3] {
        let zero = g.constant(0.0);
        let mut x = [zero; 3];
        x[k] = rate;
        x
    };
    let rb = rot_t(g, axes[1], q[1]);
    let rc = rot_t(g, axes[2], q[2]);
    let a = e(g, axes[0], v[0]);
    let a = apply(g, &rb, a);
    let a = apply(g, &rc, a);
    let b = e(g, axes[1], v[1]);
    let b = apply(g, &rc, b);
    let c = e(g, axes[2], v[2]);
    [0, 1, 2].map(|i| g.sum(&[(a[i], 1.0), (b[i], 1.0), (c[i], 1.0)]))
}

/// `body_angular_velocity(rot_a(q0) * rot_b(q1) * rot_c(q2))`, lowered.
fn lowered_body_rate(g: &mut Graph, axes: [usize; 3]) -> Vec<Id> {
    use lagrangian_engine::lower::{Lowerer, Value};
    let mut d = lagrangian_engine::diff::Differentiator::new();
    let mut globals = std::collections::HashMap::new();
    for (i, n) in ["a", "b", "c"].iter().enumerate() {
        globals.insert(n.to_string(), Value::Scalar(g.sym(Sym::Coord(i as u32))));
    }
    let name = |k: usize| quote::format_ident!("rot_{}", ["x", "y", "z"][k]);
    let (ra, rb, rc) = (name(axes[0]), name(axes[1]), name(axes[2]));
    let e: syn::Expr =
        syn::parse2(quote!(body_angular_velocity(#ra(a) * #rb(b) * #rc(c)))).unwrap();
    let mut l = Lowerer::new(g, &mut d, globals, 3);
    match l.lower(&e) {
        Ok(Value::Vector(w)) => w,
        other => panic!("expected a 3-vector, got {other:?}"),
    }
}

const SEQUENCES: [(&str, [usize; 3]); 12] = [
    ("ZXZ", [2, 0, 2]),
    ("XYX", [0, 1, 0]),
    ("YZY", [1, 2, 1]),
    ("ZYZ", [2, 1, 2]),
    ("XZX", [0, 2, 0]),
    ("YXY", [1, 0, 1]),
    ("XYZ", [0, 1, 2]),
    ("YZX", [1, 2, 0]),
    ("ZXY", [2, 0, 1]),
    ("XZY", [0, 2, 1]),
    ("ZYX", [2, 1, 0]),
    ("YXZ", [1, 0, 2]),
];

#[test]
fn twelve_euler_sequences_body_angular_velocity() {
    use lagrangian_engine::emit::Program;
    eprintln!("sequence  ops(emitted ω)  ops(closed form)");
    for (label, axes) in SEQUENCES {
        let mut g = Graph::new();
        let w = lowered_body_rate(&mut g, axes);
        let cf = closed_form(&mut g, axes);
        assert_eq!(w.len(), 3);
        for &x in &w {
            assert!(
                !depends_on(&g, x, Sym::Coord(0)),
                "{label}: ω depends on the first angle"
            );
        }
        let mut rng = Rng(7 + axes.iter().sum::<usize>() as u64);
        for _ in 0..200 {
            let q = [rng.next() * 2.0, rng.next() * 2.0, rng.next() * 2.0];
            let v = [rng.next(), rng.next(), rng.next()];
            let env = |s: Sym| match s {
                Sym::Coord(i) => q[i as usize],
                Sym::Vel(i) => v[i as usize],
                _ => 0.0,
            };
            let oracle = body_rate_oracle(axes, q, v);
            let mut roots = w.clone();
            roots.extend(cf);
            let all = g.eval_all(&roots, &env);
            for k in 0..3 {
                let (got, closed) = (all[w[k].0 as usize], all[cf[k].0 as usize]);
                assert!(
                    (got - oracle[k]).abs() <= 1e-13,
                    "{label} ω[{k}] = {got}, Rᵀ Ṙ gives {}",
                    oracle[k]
                );
                assert!(
                    (got - closed).abs() <= 1e-13,
                    "{label} ω[{k}] = {got}, closed form {closed}"
                );
            }
        }
        let emitted = Program::optimized(&g, &w).op_count();
        let closed = Program::optimized(&g, &cf).op_count();
        eprintln!("{label}       {emitted:>3}             {closed:>3}");
        assert!(
            emitted <= closed,
            "{label}: {emitted} ops emitted, the closed form takes {closed}"
        );
    }
}

#[test]
fn zxz_body_rate_is_the_textbook_form() {
    // [ψ̇ sinθ sinφ + θ̇ cosφ, ψ̇ sinθ cosφ − θ̇ sinφ, ψ̇ cosθ + φ̇]: the same
    // canonical nodes as the closed form, not just the same values.
    let mut g = Graph::new();
    let w = lowered_body_rate(&mut g, [2, 0, 2]);
    let cf = closed_form(&mut g, [2, 0, 2]);
    assert_eq!(w, cf.to_vec());
}

/// Lowers `e` with coordinates `a`, `b`, `c` and parameters `k`, `m`.
fn lower(g: &mut Graph, e: TokenStream) -> syn::Result<lagrangian_engine::lower::Value> {
    use lagrangian_engine::lower::{Lowerer, Value};
    let mut d = lagrangian_engine::diff::Differentiator::new();
    let mut globals = std::collections::HashMap::new();
    for (i, n) in ["a", "b", "c"].iter().enumerate() {
        globals.insert(n.to_string(), Value::Scalar(g.sym(Sym::Coord(i as u32))));
    }
    for (i, n) in ["k", "m"].iter().enumerate() {
        globals.insert(n.to_string(), Value::Scalar(g.sym(Sym::Param(i as u32))));
    }
    let e: syn::Expr = syn::parse2(e).unwrap();
    Lowerer::new(g, &mut d, globals, 3).lower(&e)
}

/// The values of a lowered scalar, vector or matrix at a fixed point.
fn values(e: TokenStream) -> Vec<f64> {
    use lagrangian_engine::lower::Value;
    let mut g = Graph::new();
    let ids = match lower(&mut g, e).unwrap_or_else(|e| panic!("{e}")) {
        Value::Scalar(x) => vec![x],
        Value::Vector(v) => v,
        Value::Matrix(m) => m.entries,
        Value::Array(_) => panic!("a list"),
        Value::Function(_) => panic!("a user function"),
    };
    let env = |s: Sym| match s {
        Sym::Coord(i) => [0.3, -1.1, 0.7][i as usize],
        Sym::Vel(i) => [0.5, 0.25, -2.0][i as usize],
        Sym::Param(i) => [2.0, 3.0].get(i as usize).copied().unwrap_or(0.0),
        _ => 0.0,
    };
    let all = g.eval_all(&ids, &env);
    ids.iter().map(|x| all[x.0 as usize]).collect()
}

fn error(e: TokenStream) -> String {
    let mut g = Graph::new();
    match lower(&mut g, e) {
        Ok(v) => panic!("expected an error, got {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn close(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (x, y) in got.iter().zip(want) {
        assert!(
            (x - y).abs() <= 1e-14 * y.abs().max(1.0),
            "{got:?} vs {want:?}"
        );
    }
}

#[test]
fn matrix_arithmetic() {
    close(
        &values(quote!([[1.0, 2.0], [3.0, 4.0]] + [[k, 0.0], [0.0, m]])),
        &[3.0, 2.0, 3.0, 7.0],
    );
    close(
        &values(quote!([[1.0, 2.0], [3.0, 4.0]] - 2.0 * identity(2))),
        &[-1.0, 2.0, 3.0, 2.0],
    );
    close(
        &values(quote!([[1.0, 2.0], [3.0, 4.0]] * [[0.0, 1.0], [1.0, 0.0]])),
        &[2.0, 1.0, 4.0, 3.0],
    );
    close(
        &values(quote!([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]] * [1.0, k, m])),
        &[14.0, 32.0],
    );
    close(
        &values(quote!([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]].transpose())),
        &[1.0, 4.0, 2.0, 5.0, 3.0, 6.0],
    );
    close(&values(quote!(diag(k, m, 1.0).trace())), &[6.0]);
    close(&values(quote!(-diag(k, m) / 2.0)), &[-1.0, 0.0, 0.0, -1.5]);
    close(&values(quote!([[1.0, 2.0], [3.0, 4.0]][1])), &[3.0, 4.0]);
    close(&values(quote!([[1.0, 2.0], [3.0, 4.0]][1][0])), &[3.0]);
    close(
        &values(quote!(outer([1.0, 2.0], [k, m, 1.0]))),
        &[2.0, 3.0, 1.0, 4.0, 6.0, 2.0],
    );
    close(
        &values(quote!(identity())),
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    );
    // skew(u) v = u × v.
    close(
        &values(quote!(skew([1.0, k, m]) * [a, b, c])),
        &values(quote!([1.0, k, m].cross([a, b, c]))),
    );
    // dt of a matrix, entry by entry: d/dt [[a², sin b]] = [[2 a ȧ, cos b ḃ]].
    close(
        &values(quote!(dt([[a * a, sin(b)]]))),
        &[2.0 * 0.3 * 0.5, (-1.1_f64).cos() * 0.25],
    );
}

#[test]
fn shapes_are_checked_at_lowering() {
    let e = error(quote!([[1.0, 2.0], [3.0, 4.0]] * [1.0, 2.0, 3.0]));
    assert!(
        e.contains("cannot multiply a 2×2 matrix and a 3-vector"),
        "{e}"
    );
    let e = error(quote!([[1.0, 2.0]] + [[1.0], [2.0]]));
    assert!(
        e.contains("cannot add a 1×2 matrix and a 2×1 matrix"),
        "{e}"
    );
    let e = error(quote!(rot_x(a) * [[1.0, 2.0], [3.0, 4.0]]));
    assert!(
        e.contains("cannot multiply a 3×3 rotation matrix and a 2×2 matrix"),
        "{e}"
    );
    let e = error(quote!([[1.0, 2.0, 3.0]].trace()));
    assert!(
        e.contains("`trace` needs a square matrix, found a 1×3"),
        "{e}"
    );
    let e = error(quote!([[1.0, 2.0], [3.0]]));
    assert!(e.contains("the first row has 2 entries, this one 1"), "{e}");
    let e = error(quote!([1.0, 2.0] * identity(2)));
    assert!(
        e.contains("a matrix multiplies a vector from the left"),
        "{e}"
    );
    let e = error(quote!(identity(2) + 1.0));
    assert!(
        e.contains("cannot apply `+` to a 2×2 matrix and a scalar"),
        "{e}"
    );
    let e = error(quote!(identity(3)[3]));
    assert!(
        e.contains("index 3 is out of bounds for a 3×3 matrix"),
        "{e}"
    );
}

#[test]
fn rotations_are_orthogonal_and_compose() {
    // rot_axis about e_z is rot_z; rot_quat of (cos a/2, 0, 0, sin a/2) too.
    let rz = values(quote!(rot_z(a)));
    close(&values(quote!(rot_axis([0.0, 0.0, 1.0], a))), &rz);
    close(
        &values(quote!(rot_quat(cos(a / 2.0), 0.0, 0.0, sin(a / 2.0)))),
        &rz,
    );
    // A general axis: Rᵀ R = I, R k = k.
    let n = quote!([0.6, 0.0, 0.8]);
    close(
        &values(quote!(rot_axis(#n, a).transpose() * rot_axis(#n, a))),
        &values(quote!(identity())),
    );
    close(&values(quote!(rot_axis(#n, a) * #n)), &[0.6, 0.0, 0.8]);
}

/// ω_body and ω_space of `r` through its structure, and through Rᵀ Ṙ and
/// Ṙ Rᵀ of the same entries as a plain (literal) matrix.
fn both_ways(r: TokenStream) {
    let plain = quote!({
        let r = #r;
        [[r[0][0], r[0][1], r[0][2]], [r[1][0], r[1][1], r[1][2]], [r[2][0], r[2][1], r[2][2]]]
    });
    for f in [
        quote!(body_angular_velocity),
        quote!(space_angular_velocity),
    ] {
        close(&values(quote!(#f(#r))), &values(quote!(#f(#plain))));
    }
    // ω_space = R ω_body.
    close(
        &values(quote!(space_angular_velocity(#r))),
        &values(quote!(#r * body_angular_velocity(#r))),
    );
}

#[test]
fn structured_angular_velocities_match_the_symbolic_ones() {
    both_ways(quote!(rot_z(a) * rot_x(b) * rot_z(c)));
    both_ways(quote!(rot_y(a).transpose() * rot_x(b * b)));
    both_ways(quote!(rot_axis([0.0, 0.6, 0.8], a + b) * rot_y(c)));
    // A unit quaternion: (cos a, sin a · n) for a fixed unit n.
    both_ways(quote!(rot_quat(
        cos(a),
        0.48 * sin(a),
        0.6 * sin(a),
        0.64 * sin(a)
    )));
    // An axis that moves: checked to be a rotation, ω from Rᵀ Ṙ.
    both_ways(quote!(rot_axis([cos(b), sin(b), 0.0], a)));
    // ω of rot_z(a) is ȧ e_z in both axes.
    close(
        &values(quote!(body_angular_velocity(rot_z(a)))),
        &[0.0, 0.0, 0.5],
    );
}

#[test]
fn not_a_rotation() {
    let e = error(quote!(body_angular_velocity([
        [cos(a), 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0]
    ])));
    assert!(e.contains("not a rotation: (RᵀR)[0][0]"), "{e}");
    let e = error(quote!(space_angular_velocity(identity(2))));
    assert!(
        e.contains("not a rotation: a rotation is a 3×3 matrix, found a 2×2"),
        "{e}"
    );
    let e = error(quote!(rot_axis([1.0, a, 0.0], b)));
    assert!(e.contains("not a rotation"), "{e}");
}

#[test]
fn rigid_body_is_translation_plus_rotation() {
    // ½ k |ṗ|² + ½ ωᵀ I ω, written out.
    let body = values(quote!(rigid_body(
        k,
        diag(1.0, m, 2.0),
        rot_x(a) * rot_y(b),
        [a, b * c, 0.0]
    )));
    let by_hand = values(quote!({
        let w = body_angular_velocity(rot_x(a) * rot_y(b));
        let v = dt([a, b * c, 0.0]);
        0.5 * k * v.norm_squared() + 0.5 * w.dot(diag(1.0, m, 2.0) * w)
    }));
    close(&body, &by_hand);
    let e = error(quote!(rigid_body(k, identity(2), rot_x(a), [a, b, c])));
    assert!(e.contains("an inertia tensor is 3×3, found a 2×2"), "{e}");
}

#[test]
fn inertia_tensor_parameters() {
    // Products of inertia enter T: the rigid body's M is its inertia for a
    // free rotation about small angles at zero.
    let d = derived(
        quote!(
            coordinates(a, b, c),
            let rot = rot_x(a) * rot_y(b) * rot_z(c),
            kinetic = rigid_body(m, inertia, rot, [0.0, 0.0, 0.0]),
            potential = 0.0,
        ),
        quote!(
            pub struct Body {
                pub m: f64,
                pub inertia: [[f64; 3]; 3],
            }
        ),
    );
    let names: Vec<String> = d.model.params.iter().map(|e| e.name()).collect();
    assert_eq!(names[1], "inertia[0][0]");
    assert_eq!(names[2], "inertia[0][1]");
    assert_eq!(names[9], "inertia[2][2]");
    let i = [[3.0, 0.1, -0.2], [0.1, 2.0, 0.3], [-0.2, 0.3, 1.5]];
    let env = |s: Sym| match s {
        Sym::Param(0) => 1.0,
        Sym::Param(k) if (1..10).contains(&k) => i[(k as usize - 1) / 3][(k as usize - 1) % 3],
        _ => 0.0,
    };
    let roots: Vec<Id> = d.equations.mass.to_dense().concat();
    let all = d.graph.eval_all(&roots, &env);
    for r in 0..3 {
        for c in 0..3 {
            let got = all[d.equations.mass[(r, c)].0 as usize];
            assert!((got - i[r][c]).abs() < 1e-15, "M[{r}][{c}] = {got}");
        }
    }
    let f = Derived::new(
        quote!(coordinates(a), kinetic = 0.5 * dt(a).powi(2)),
        quote!(
            pub struct Body {
                pub inertia: [[f64; 3]; 2],
            }
        ),
    );
    let Err(f) = f else {
        panic!("expected an error")
    };
    let msg = f.error.to_string();
    assert!(
        msg.contains("matrix parameter `inertia` must be `[[f64; 3]; 3]`"),
        "{msg}"
    );
}

/// The lowered node of a scalar expression.
fn node(g: &mut Graph, e: TokenStream) -> Id {
    match lower(g, e).unwrap_or_else(|e| panic!("{e}")) {
        lagrangian_engine::lower::Value::Scalar(x) => x,
        other => panic!("expected a scalar, got {other:?}"),
    }
}

/// `r` with its entries copied into a literal: the same matrix without the
/// rotation's structure, so products with it are formed entry by entry.
fn plain(r: &TokenStream) -> TokenStream {
    quote!({
        let r = #r;
        [[r[0][0], r[0][1], r[0][2]], [r[1][0], r[1][1], r[1][2]], [r[2][0], r[2][1], r[2][2]]]
    })
}

#[test]
fn rotated_vectors_reduce_by_orthogonality() {
    let r1 = quote!((rot_y(a) * rot_x(b)));
    let r2 = quote!((rot_y(a) * rot_x(b) * rot_z(c) * rot_x(a * b)));
    let (p1, p2) = (plain(&r1), plain(&r2));
    let (u, w) = (quote!([k, 0.5, -m]), quote!([a, m * b, 1.0]));
    // (R u)·(R w) = u·w and |R u|² = |u|², as nodes (no rotation entry is
    // left), and as values against the products formed entry by entry.
    let mut g = Graph::new();
    let reduced = node(&mut g, quote!((#r2 * #u).dot(#r2 * #w)));
    assert_eq!(reduced, node(&mut g, quote!(#u.dot(#w))));
    let norm = node(&mut g, quote!((#r2 * #u).norm_squared()));
    assert_eq!(norm, node(&mut g, quote!(#u.norm_squared())));
    for (structured, entrywise) in [
        (
            quote!((#r2 * #u).dot(#r2 * #w)),
            quote!((#p2 * #u).dot(#p2 * #w)),
        ),
        // A common prefix R₁: (R₁ u)·(R₁ S w) = u·(S w).
        (
            quote!((#r1 * #u).dot(#r2 * #w)),
            quote!((#p1 * #u).dot(#p2 * #w)),
        ),
        // Sums of rotated and plain vectors, scaled, negated, divided.
        (
            quote!((k * (#r1 * #u) - #w + #r2 * #w / m).norm_squared()),
            quote!((k * (#p1 * #u) - #w + #p2 * #w / m).norm_squared()),
        ),
        (
            quote!((-(#r1 * #u)).dot(#r1.transpose() * (#r2 * #w))),
            quote!((-(#p1 * #u)).dot(#p1.transpose() * (#p2 * #w))),
        ),
        // A rotation of a rotated sum: R₁ (u + R₂ w).
        (
            quote!((#r1 * (#u + #r2 * #w)).dot(#r2 * #u)),
            quote!((#p1 * (#u + #p2 * #w)).dot(#p2 * #u)),
        ),
    ] {
        close(&values(structured), &values(entrywise));
    }
}

#[test]
fn rotated_vectors_differentiate_in_body_axes() {
    // ṗ of p = p₀ + R r is ṗ₀ + R (ω_b × r + ṙ): against dt of the entries.
    let r1 = quote!((rot_y(a) * rot_x(b)));
    let r2 = quote!((rot_y(a) * rot_x(b) * rot_axis([0.0, 0.6, 0.8], c)));
    let (p1, p2) = (plain(&r1), plain(&r2));
    let p = |r1: &TokenStream, r2: &TokenStream| quote!([a * b, 0.0, c] + k * (#r1 * [0.0, 0.0, -1.0]) + #r2 * [m, a, 0.5]);
    let (structured, entrywise) = (p(&r1, &r2), p(&p1, &p2));
    close(
        &values(quote!(dt(#structured))),
        &values(quote!(dt(#entrywise))),
    );
    close(
        &values(quote!(dt(#structured).norm_squared())),
        &values(quote!(dt(#entrywise).norm_squared())),
    );
    // The rigid body helper through the same route.
    close(
        &values(quote!(rigid_body(k, diag(1.0, m, 2.0), #r2, #structured))),
        &values(quote!({
            let w = body_angular_velocity(#r2);
            0.5 * k * dt(#entrywise).norm_squared() + 0.5 * w.dot(diag(1.0, m, 2.0) * w)
        })),
    );
    // A quaternion-turned vector.
    let q = quote!(rot_quat(cos(a), 0.48 * sin(a), 0.6 * sin(a), 0.64 * sin(a)));
    let pq = plain(&q);
    close(
        &values(quote!(dt(#q * [b, 1.0, c]).norm_squared())),
        &values(quote!(dt(#pq * [b, 1.0, c]).norm_squared())),
    );
}
