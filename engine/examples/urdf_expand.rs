//! Times the expansion of the URDF robots in `models/robots/` (the UR5, the
//! Panda arm with its fingers locked and the Solo12 quadruped, base fixed) and prints the emitted operation
//! counts: M+f, the written-out q̈, and the size of the generated tokens.
//!
//! `cargo run --release -p lagrangian-engine --example urdf_expand`
use std::time::Instant;

use quote::quote;

fn main() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/robots/");
    let robots = [
        ("UR5", format!("{dir}ur5_robot.urdf"), quote!()),
        (
            "Panda arm",
            format!("{dir}panda.urdf"),
            quote!(, lock(panda_finger_joint1)),
        ),
        ("Solo12", format!("{dir}solo12.urdf"), quote!()),
    ];
    for (name, path, extra) in robots {
        let attr = quote!(urdf = #path #extra);
        let item = quote!(
            pub struct R {
                pub g: f64,
            }
        );
        let mut times = Vec::new();
        let mut report = String::new();
        for _ in 0..5 {
            let t = Instant::now();
            let d = match lagrangian_engine::Derived::new(attr.clone(), item.clone()) {
                Ok(d) => d,
                Err(f) => panic!("{name}: {}", f.error),
            };
            let tokens = d.generate();
            if let Some(dir) = std::env::var_os("URDF_EXPAND_DUMP") {
                let file = std::path::Path::new(&dir).join(format!("{name}.rs"));
                std::fs::write(file, tokens.to_string()).expect("dump");
            }
            times.push(t.elapsed().as_secs_f64());
            let programs = d.programs();
            let ops = |which: &str| {
                programs
                    .iter()
                    .find(|(n, _)| *n == which)
                    .map(|(_, p)| p.op_count())
                    .unwrap_or(0)
            };
            let solve = d.solve_plan().map(|p| p.op_count());
            report = format!(
                "{} coordinates, M ops {}, f ops {}, M+f ops {}, q̈ ops {}, emitted {} bytes",
                d.model.coords.len(),
                ops("mass_matrix"),
                ops("forcing"),
                ops("mass_matrix_and_forcing"),
                match solve {
                    Some(s) => (ops("accelerations (M and f)") + s).to_string(),
                    None => "(runtime Cholesky)".into(),
                },
                tokens.to_string().len()
            );
        }
        times.sort_by(f64::total_cmp);
        println!("{name}: expansion median {:.3} s, {report}", times[2]);
    }
}
