//! Prints, as JSON, the test state of each 3D system of
//! `lagrangian_bench::three_d` (q, qd, the parameters with the inputs last)
//! and our generated M (row major) and f there, for `benches/anchors_3d.py`
//! to check SymPy's C against.
//!
//! `cargo run --release -p lagrangian-bench --bin three_d_values > ours.json`

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;
use lagrangian_bench::three_d::*;

fn entry<const N: usize>(
    name: &str,
    s: &TestState<N>,
    m: SMatrix<f64, N, N>,
    f: SVector<f64, N>,
) -> String {
    let list = |xs: &mut dyn Iterator<Item = f64>| {
        xs.map(|x| format!("{x:.17e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // Row major: M's transpose in nalgebra's column-major storage.
    format!(
        "\"{name}\": {{\"q\": [{}], \"qd\": [{}], \"p\": [{}], \"M\": [{}], \"f\": [{}]}}",
        list(&mut s.q.iter().copied()),
        list(&mut s.v.iter().copied()),
        list(&mut s.p.iter().copied()),
        list(&mut m.transpose().iter().copied()),
        list(&mut f.iter().copied()),
    )
}

fn main() {
    let (top, ts) = top_state();
    let (m, f) = top.mass_matrix_and_forcing(0.0, &ts.q, &ts.v);
    let (quad, qs) = quadrotor_state();
    let (mq, fq) = quad.mass_matrix_and_forcing(0.0, &qs.q, &qs.v, &quadrotor_input());
    let (dp, ds) = double_pendulum_3d_state();
    let (md, fd) = System::mass_matrix_and_forcing(&dp, 0.0, &ds.q, &ds.v, &SVector::zeros());
    println!(
        "{{{}, {}, {}}}",
        entry("top", &ts, m, f),
        entry("quadrotor", &qs, mq, fq),
        entry("dp3d", &ds, md, fd)
    );
}
