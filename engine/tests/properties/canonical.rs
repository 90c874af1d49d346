//! Property 5: canonical-form identities and deterministic construction,
//! and minimal reproductions of the bugs found.

use super::*;

/// True if every number stored below `id` is finite (identities like
/// `x − x = 0` need not hold for infinite or NaN coefficients).
fn all_finite(g: &Graph, id: Id) -> bool {
    g.reachable(&[id]).iter().all(|&n| match g.node(n) {
        Node::Const(c) => c.get().is_finite(),
        Node::Add(c, terms) => {
            c.get().is_finite() && terms.iter().all(|(_, k)| k.get().is_finite())
        }
        _ => true,
    })
}

#[test]
fn canonical_identities() {
    let strategy = (expr(5), expr(3), num());
    run("identities", 2000, strategy, |(e, a, k), stats| {
        let mut g = Graph::new();
        let x = build(&mut g, &e);
        let len = g.len();
        // Hash-consing: building the same tree again creates nothing.
        prop_assert_eq!(build(&mut g, &e), x);
        prop_assert_eq!(g.len(), len);
        if !all_finite(&g, x) {
            return Ok(());
        }
        let zero = g.constant(0.0);
        let one = g.constant(1.0);

        let d = g.sub(x, x);
        prop_assert!(g.is_zero(d), "x - x = {:?}", g.node(d));
        prop_assert_eq!(g.add(x, zero), x);
        prop_assert_eq!(g.add(zero, x), x);
        prop_assert_eq!(g.mul(one, x), x);
        prop_assert_eq!(g.mul(x, one), x);
        let z = g.mul(zero, x);
        prop_assert!(g.is_zero(z), "0·x = {:?}", g.node(z));
        if g.as_const(x) != Some(0.0) {
            let q = g.div(x, x);
            let r = g.as_const(q);
            if r != Some(1.0) {
                stats.borrow_mut().inexact_quotients += 1;
            }
            // x·x⁻¹ cancels symbolically; a numeric coefficient k of x leaves
            // k·k⁻¹, which rounds to within an ulp of 1.
            prop_assert!(
                r.is_some_and(|r| (r - 1.0).abs() <= f64::EPSILON),
                "x/x = {:?}",
                g.node(q)
            );
        }

        // sin²u + cos²u = 1, and k·A·sin²u + k·A·cos²u = k·A.
        let s = g.func(Func::Sin, x);
        let c = g.func(Func::Cos, x);
        let s2 = g.powi(s, 2);
        let c2 = g.powi(c, 2);
        let sum = g.add(s2, c2);
        if g.as_const(x).is_some() {
            let v = g.as_const(sum).expect("constant");
            prop_assert!((v - 1.0).abs() <= 2.0 * f64::EPSILON, "{}", v);
            return Ok(());
        }
        prop_assert_eq!(
            g.as_const(sum),
            Some(1.0),
            "sin² + cos² = {:?}",
            g.node(sum)
        );

        let a = build(&mut g, &a);
        let Node::Func(Func::Cos, m) = *g.node(c) else {
            return Err(TestCaseError::fail(format!("cos u is {:?}", g.node(c))));
        };
        // The rewrite looks at the factors of each term, so A must not
        // contain sin m or cos m itself.
        let touches = g
            .reachable(&[a])
            .iter()
            .any(|&n| matches!(g.node(n), Node::Func(Func::Sin | Func::Cos, arg) if *arg == m));
        if all_finite(&g, a) && !touches && k != 0.0 {
            let as2 = g.mul(a, s2);
            let ac2 = g.mul(a, c2);
            let lhs = g.sum(&[(as2, k), (ac2, k)]);
            let rhs = g.scale(a, k);
            prop_assert_eq!(
                lhs,
                rhs,
                "k·A·sin²u + k·A·cos²u = {:?}, k·A = {:?}",
                g.node(lhs),
                g.node(rhs)
            );
        }
        Ok(())
    });
}

/// Builds trees, their partials and a time derivative: a fixed sequence of
/// operations.
fn build_sequence(trees: &[E]) -> (Graph, Vec<Id>) {
    let mut g = Graph::new();
    let mut d = Differentiator::new();
    let mut ids = Vec::new();
    for e in trees {
        let id = build(&mut g, e);
        ids.push(id);
        ids.push(d.partial(&mut g, id, Sym::Coord(0)));
        let one = g.constant(1.0);
        let v0 = g.sym(Sym::Vel(0));
        let v1 = g.sym(Sym::Vel(1));
        let t = d.tangent(vec![
            (Sym::Time, one),
            (Sym::Coord(0), v0),
            (Sym::Coord(1), v1),
        ]);
        ids.push(d.derive(&mut g, id, t));
    }
    (g, ids)
}

#[test]
fn construction_is_deterministic() {
    let strategy = prop::collection::vec(expr(5), 1..=4);
    run("determinism", 500, strategy, |trees, _| {
        let (g1, ids1) = build_sequence(&trees);
        let (g2, ids2) = build_sequence(&trees);
        prop_assert_eq!(&ids1, &ids2);
        prop_assert_eq!(g1.len(), g2.len());
        for i in 0..g1.len() as u32 {
            prop_assert_eq!(g1.node(Id(i)), g2.node(Id(i)));
        }
        Ok(())
    });
}

// Bugs found (minimal reproductions).

/// `(49·x)/(49·x)` used to fold the coefficients as `49 · 49⁻¹`, which rounds
/// to 0.9999999999999999. Products now keep numeric factors as powers of
/// each number, so they cancel exactly.
#[test]
fn scaled_quotient_is_one() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Coord(0));
    let a = g.scale(x, 49.0);
    let q = g.div(a, a);
    assert_eq!(g.as_const(q), Some(1.0), "{:?}", g.node(q));
}

/// `49·(x/49)` is `0.9999999999999999·x`: coefficients are `f64`, not
/// rationals, and 1/49 is not representable. A known limitation.
#[test]
#[ignore = "limitation: coefficients are f64, not exact rationals"]
fn scaled_reciprocal_coefficient_is_exact() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Coord(0));
    let b = g.scale(x, 1.0 / 49.0);
    let c = g.scale(b, 49.0);
    assert_eq!(c, x, "{:?}", g.node(c));
}

/// `powi` keeps exponents up to 64 in a product, and nesting multiplies them:
/// `(x^64)^64…` six times is x^(2³⁶), beyond i32. It used to overflow (a
/// panic in debug builds, the constant 1 in release); such exponents now
/// become a general power.
#[test]
fn nested_powi_does_not_overflow_the_exponent() {
    let mut g = Graph::new();
    let mut x = g.sym(Sym::Coord(0));
    for _ in 0..6 {
        x = g.powi(x, 64);
    }
    assert_eq!(g.eval(x, &|_| 0.5), 0.0);
}
