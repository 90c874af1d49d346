//! Benchmarks of generated code against hand-written code, in one run.
//!
//! `cargo bench -p lagrangian-bench` runs them; see `BENCHMARKS.md`.

use lagrangian::nalgebra::{Vector2, Vector3};

/// A fixed set of brick-rod states and inputs, so the benchmark does not
/// measure one constant-folded point. Angles span a full turn.
pub fn brick_rod_states(n: usize) -> Vec<(Vector3<f64>, Vector3<f64>, Vector2<f64>)> {
    (0..n)
        .map(|i| {
            let s = i as f64 / n as f64;
            let a = std::f64::consts::TAU * s;
            (
                Vector3::new(s, a.sin() * 1.5, (2.0 * a).cos()),
                Vector3::new(0.3 - s, 2.0 * a.cos(), -a.sin()),
                Vector2::new(1.0 + s, 1.0 - s),
            )
        })
        .collect()
}

pub mod four_bar_closed;
pub mod hand_dopri5;
pub mod npendulum_closed;
pub mod npendulum_systems;
pub mod three_d;
