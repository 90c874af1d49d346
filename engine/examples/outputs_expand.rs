//! The kinematics outputs' cost: operations per generated output method,
//! and the expansion time the outputs add, measured as the median of 5
//! expansions (parse, lowering, derivation, code generation) of the same
//! declaration with and without them:
//!
//! - the brick-rod with and without `outputs(tip1, tip2)`;
//! - each URDF robot (the UR5, the Panda arm, the Solo12; every link's
//!   frame and the centre of mass are always there) with and without one
//!   tool frame, the cost of one more frame output.
//!
//! `cargo run --release -p lagrangian-engine --example outputs_expand`
use std::time::Instant;

use lagrangian_engine::Derived;
use proc_macro2::TokenStream;
use quote::quote;

/// The median expansion time of 5 runs, and the last expansion.
fn expand(attr: &TokenStream, item: &TokenStream) -> (f64, Derived) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..5 {
        let t = Instant::now();
        let d = Derived::new(attr.clone(), item.clone()).unwrap_or_else(|f| panic!("{}", f.error));
        let tokens = d.generate();
        times.push(t.elapsed().as_secs_f64());
        drop(tokens);
        last = Some(d);
    }
    times.sort_by(f64::total_cmp);
    (times[2], last.expect("five runs"))
}

fn report(name: &str, d: &Derived, only: Option<&str>) {
    let programs = d.output_programs();
    let mut total = 0;
    for (method, p) in &programs {
        total += p.op_count();
        if only.is_none_or(|o| method.starts_with(o)) {
            println!("  {name}: {method}: {} ops", p.op_count());
        }
    }
    println!(
        "  {name}: {} outputs, {} methods, {total} ops in all",
        d.outputs.len(),
        programs.len()
    );
}

fn main() {
    let brick_rod = |outputs: TokenStream| {
        quote!(
            coordinates(x, theta1, theta2),
            inputs(f1, f2),
            let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 4.0 * l],
            let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 4.0 * l],
            let j = mr * (3.0 * r * r + l * l) / 12.0,
            kinetic = 0.5 * mb * dt(x).powi(2)
                + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
                + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
            potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
            power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
                + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
            jacobians,
            #outputs
        )
    };
    let item = quote!(
        pub struct S {
            pub mb: f64,
            pub w: f64,
            pub l: f64,
            pub r: f64,
            pub mr: f64,
            pub g: f64,
        }
    );
    let (without, _) = expand(&brick_rod(quote!()), &item);
    let (with, d) = expand(
        &brick_rod(quote!(outputs(
            tip1 = [x + l * theta1.sin(), -l * theta1.cos(), w / 4.0 * l],
            tip2 = [x + l * theta2.sin(), -l * theta2.cos(), -w / 4.0 * l],
        ))),
        &item,
    );
    println!(
        "brick-rod: expansion median {without:.4} s without outputs, {with:.4} s with the two \
         tips ({:+.4} s per output)",
        (with - without) / 2.0
    );
    report("brick-rod", &d, None);

    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/robots/");
    let robots = [
        (
            "UR5",
            format!("{dir}ur5_robot.urdf"),
            quote!(),
            quote!(, frame(tool, wrist_3_link, [0.01, -0.02, 0.15], [0.1, -0.2, 0.3])),
        ),
        (
            "Panda arm",
            format!("{dir}panda.urdf"),
            quote!(, lock(panda_finger_joint1)),
            quote!(, frame(tool, panda_hand, [0.0, 0.0, 0.1034], [0.0, 0.0, -0.785398163397448])),
        ),
        (
            "Solo12",
            format!("{dir}solo12.urdf"),
            quote!(),
            quote!(, frame(tool, "FL_FOOT", [0.0, 0.0, -0.016], [0.0, 0.0, 0.0])),
        ),
    ];
    let item = quote!(
        pub struct R {
            pub g: f64,
        }
    );
    for (name, path, extra, tool) in robots {
        let (without, plain) = expand(&quote!(urdf = #path #extra), &item);
        let (with, d) = expand(&quote!(urdf = #path #extra #tool), &item);
        println!(
            "{name}: expansion median {without:.3} s with its {} link frames and com, {with:.3} \
             s with the tool frame too ({:+.3} s for one frame output)",
            plain.outputs.len() - 1,
            with - without
        );
        report(name, &d, Some("tool"));
    }
}
