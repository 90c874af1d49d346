//! Times the expansion of the 3D rigid-body declarations of
//! `lagrangian-models` (the heavy top, the free body, the quadrotor with its
//! tethered load, the double pendulum of rods on universal joints), read from
//! the models' sources, and prints the emitted operation counts of
//! `mass_matrix_and_forcing` and `accelerations`, beside the SymPy anchors
//! of `benches/anchors_3d.sh`.
//!
//! `cargo run --release -p lagrangian-engine --example three_d_expand`
use std::time::Instant;

use lagrangian_engine_fixtures::brick_rod::declaration_in;

const MODELS: [(&str, &str); 4] = [
    ("top", "models/src/top.rs"),
    ("free body", "models/src/free_body.rs"),
    ("quadrotor with load", "models/src/quadrotor.rs"),
    ("3D double pendulum", "models/src/double_pendulum_3d.rs"),
];

fn ops(d: &lagrangian_engine::Derived, name: &str) -> usize {
    d.programs()
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, p)| p.op_count())
        .unwrap()
}

fn main() {
    for (name, path) in MODELS {
        let (attr, item) = declaration_in(path);
        let mut times = Vec::new();
        let (mut mf, mut qdd, mut bytes, mut split) = (0, None, 0, (0, 0));
        for _ in 0..5 {
            let t = Instant::now();
            let d = lagrangian_engine::Derived::new(attr.clone(), item.clone())
                .ok()
                .unwrap();
            let toks = d.generate();
            times.push(t.elapsed().as_secs_f64());
            mf = ops(&d, "mass_matrix_and_forcing");
            split = (ops(&d, "mass_matrix"), ops(&d, "forcing"));
            qdd = d
                .solve_plan()
                .map(|plan| ops(&d, "accelerations (M and f)") + plan.op_count());
            bytes = toks.to_string().len();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{name}: expansion median {:.4} s (min {:.4} s), M+f ops {mf} (M alone {}, f alone {}), \
             accelerations ops {}, emitted {bytes} bytes",
            times[2],
            times[0],
            split.0,
            split.1,
            qdd.map_or("(runtime solve)".to_string(), |n| n.to_string())
        );
    }
}
