//! With `jacobians`, a sparse system costs its nonzero derivatives (issue
//! 14): ∂f/∂q, ∂f/∂q̇ and ∂M/∂q_k were derived and written out whole, 2N² +
//! N³ entries, and the emit budget counted them from the shape before
//! lowering, so a diagonal system past 99 coordinates was refused. Now only
//! the derivatives within each entry's coordinate span are taken and only
//! the nonzero ones written, on zeroed matrices (`expand/jacobian.rs`);
//! their values are checked in the facade's `tests/sparse_large.rs`.

use lagrangian_engine::{Derived, expand_checked};
use quote::quote;

use lagrangian_engine_fixtures::oscillators::{oscillators, token_trees as count};

#[test]
fn diagonal_jacobians_of_two_thousand_derive_their_nonzero_entries() {
    let n = 2000;
    let (attr, item) = oscillators(n, true);
    let d = Derived::new(attr, item).unwrap_or_else(|f| panic!("{}", f.error));
    let j = d.jacobians.as_ref().expect("derived");
    // ∂fᵢ/∂θᵢ = −kᵢ and nothing else: f = −k θ has no velocity, and M is
    // constant.
    assert_eq!(j.forcing_q.nonzero_count(), n);
    let at: Vec<(usize, usize)> = j.forcing_q.entries().map(|(a, b, _)| (a, b)).collect();
    assert_eq!(at, (0..n).map(|i| (i, i)).collect::<Vec<_>>());
    assert_eq!(j.forcing_v.nonzero_count(), 0);
    assert_eq!(j.forcing_u.nonzero_count(), 0);
    assert!(j.mass_q.is_empty());
    // The emit budget counts what is written: with the dense 2N² + N³
    // entries it was 8,008,020,000 (refused before lowering); now the
    // Jacobians add their N entries and the 2N nodes those read (kᵢ and
    // −kᵢ) to what the system costs without them.
    let size = d.emitted_estimate();
    let (attr, item) = oscillators(n, false);
    let without = Derived::new(attr, item)
        .unwrap_or_else(|f| panic!("{}", f.error))
        .emitted_estimate();
    println!("diagonal {n}: {size} of the emit budget with jacobians, {without} without");
    assert!(
        size > without && size - without <= 3 * n,
        "{size} against {without}"
    );
}

#[test]
fn diagonal_jacobians_grow_linearly() {
    let tokens = |n: usize| {
        let (attr, item) = oscillators(n, true);
        count(expand_checked(attr, item).unwrap_or_else(|f| panic!("{}", f.error)))
    };
    // Written whole, ∂M/∂q_k alone is N³ entries: a ratio of 8 from N = 100
    // to 200. As nonzero entries it is about 2.
    let (small, large) = (tokens(100), tokens(200));
    let ratio = large as f64 / small as f64;
    println!("tokens with jacobians: N = 100: {small}, N = 200: {large}, ratio {ratio:.3}");
    assert!(ratio < 2.5, "ratio {ratio}");
    // What `jacobians` adds: the N entries −kᵢ of ∂f/∂q, each
    // `dfdq[(i, i)] = …;` about a dozen tokens, and the methods around
    // them; written whole it would be 2N² + N³ = 8,080,000 entries.
    let (attr, item) = oscillators(200, false);
    let without = count(expand_checked(attr, item).unwrap_or_else(|f| panic!("{}", f.error)));
    println!("tokens without jacobians at N = 200: {without}");
    assert!(large - without < 40 * 200, "{large} against {without}");
}

#[test]
fn derivatives_past_the_emit_budget_are_refused_before_they_are_taken() {
    // θ̈ᵢ = −sin θᵢ: each fᵢ holds a function of θᵢ, which the coordinate
    // spans count as depending on every coordinate, so ∂f/∂q takes N²
    // derivatives: 4·10⁶ at N = 2000, refused before the first.
    let attr = quote!(
        const N = 2000,
        coordinates(th[N]),
        kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
        potential = sum(0..N, |i| -k * th[i].cos()),
        jacobians,
    );
    let item = quote!(
        pub struct P {
            pub m: [f64; 2000],
            pub k: f64,
        }
    );
    let msg = match Derived::new(attr, item) {
        Ok(_) => panic!("expanded"),
        Err(f) => f.error.to_string(),
    };
    assert!(
        msg.contains("more than the emit budget of 1000000")
            && msg.contains("`jacobians` adds the entries")
            && msg.contains("N = 2000 coordinates"),
        "{msg}"
    );
    // The count in the message is the 10N of the shape and the N² + N²
    // derivatives of ∂f/∂q and ∂f/∂q̇ (the velocities: f has none, but the
    // span of sin θᵢ is every index).
    assert!(msg.contains("about 8020000 operations"), "{msg}");
}
