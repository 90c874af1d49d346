//! The URDF robots' generated code timed as `benches/pinocchio/bench.cpp`
//! times Pinocchio: median over 31 rounds of 1,000 random states, ns per
//! call, for M (`mass_matrix`), f (`forcing`), both
//! (`mass_matrix_and_forcing`) and q̈ (`accelerations`, M q̈ = τ + f(0));
//! and the kinematics outputs of issue 24 beside Pinocchio's
//! forwardKinematics + updateFramePlacements and forwardKinematics +
//! computeFrameJacobian(LOCAL_WORLD_ALIGNED): every `link_*` frame's pose
//! (one `write_output` each, through `Outputs`), and the `tool` frame's
//! pose and 6 × N world-aligned Jacobian (`tool` then `tool_jacobian`).
//! `benches/pinocchio/run.sh` runs both in the same run, alternating.
//!
//! `cargo run --release -p lagrangian-bench --bin urdf_speed`

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use lagrangian::nalgebra::SVector;
use lagrangian::runtime::System;
use lagrangian::runtime::kinematics::{Outputs, Quantity, ReferenceFrame, Shape};
use lagrangian_models::robots::{PandaArm, Solo12, Ur5};

const STATES: usize = 1000;
const ROUNDS: usize = 31;

/// A small xorshift generator: the states need only be fixed and spread.
fn uniform(seed: &mut u64, lo: f64, hi: f64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    lo + (hi - lo) * ((*seed >> 11) as f64 / (1u64 << 53) as f64)
}

fn median_ns(mut f: impl FnMut(usize)) -> f64 {
    let mut t: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let a = Instant::now();
            for i in 0..STATES {
                f(i);
            }
            a.elapsed().as_secs_f64() * 1e9 / STATES as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[ROUNDS / 2]
}

type States<const N: usize> = Vec<(SVector<f64, N>, SVector<f64, N>, SVector<f64, N>)>;

fn states<const N: usize>() -> States<N> {
    let mut seed = 0x9e37_79b9_7f4a_7c15;
    (0..STATES)
        .map(|_| {
            let mut r = |lo, hi| SVector::<f64, N>::from_fn(|_, _| uniform(&mut seed, lo, hi));
            (r(-PI, PI), r(-2.0, 2.0), r(-10.0, 10.0))
        })
        .collect()
}

fn run<S: System<N, N>, const N: usize>(name: &str, robot: &S) {
    let s = states::<N>();
    let m = median_ns(|i| {
        black_box(black_box(robot).mass_matrix(0.0, &s[i].0));
    });
    let f = median_ns(|i| {
        black_box(black_box(robot).forcing(0.0, &s[i].0, &s[i].1, &s[i].2));
    });
    let both = median_ns(|i| {
        black_box(black_box(robot).mass_matrix_and_forcing(0.0, &s[i].0, &s[i].1, &s[i].2));
    });
    let qdd = median_ns(|i| {
        black_box(
            black_box(robot)
                .accelerations(0.0, &s[i].0, &s[i].1, &s[i].2)
                .ok(),
        );
    });
    println!(
        "generated {name}: {N} joints, M {m:.0} ns, f {f:.0} ns, M+f {both:.0} ns, \
         accelerations {qdd:.0} ns"
    );
}

/// Every `link_*` frame's pose, one `write_output` each.
fn link_poses<S: Outputs<N>, const N: usize>(name: &str, robot: &S) -> f64 {
    let s = states::<N>();
    let links: Vec<usize> = S::OUTPUTS
        .iter()
        .enumerate()
        .filter(|(_, o)| o.shape == Shape::Frame && o.name.starts_with("link_"))
        .map(|(i, _)| i)
        .collect();
    let mut out = [0.0; 12];
    let t = median_ns(|i| {
        for &k in &links {
            black_box(robot).write_output(k, Quantity::Value, 0.0, &s[i].0, &s[i].1, &mut out);
            black_box(&out);
        }
    });
    println!(
        "generated {name}: {} link frames, all poses {t:.0} ns",
        links.len()
    );
    t
}

/// Every frame's pose from the one program of `frame_poses` (the chain
/// shared, as forward kinematics shares it).
macro_rules! all_poses {
    ($name:expr, $robot:expr, $n:literal) => {{
        let s = states::<$n>();
        let r = $robot;
        let t = median_ns(|i| {
            black_box(black_box(&r).frame_poses(0.0, &s[i].0));
        });
        println!(
            "generated {}: {} frames, all poses by frame_poses {t:.0} ns",
            $name,
            r.frame_poses(0.0, &s[0].0).len()
        );
    }};
}

macro_rules! tool {
    ($name:expr, $robot:expr, $n:literal) => {{
        let s = states::<$n>();
        let r = $robot;
        let t = median_ns(|i| {
            black_box(black_box(&r).tool(0.0, &s[i].0));
            black_box(black_box(&r).tool_jacobian(0.0, &s[i].0, ReferenceFrame::LocalWorldAligned));
        });
        println!(
            "generated {}: tool pose + 6x{} Jacobian (LOCAL_WORLD_ALIGNED) {t:.0} ns",
            $name, $n
        );
    }};
}

fn main() {
    run("ur5", &Ur5 { g: 9.81 });
    run("panda", &PandaArm { g: 9.81 });
    run("solo12", &Solo12 { g: 9.81 });
    link_poses("ur5", &Ur5 { g: 9.81 });
    link_poses("panda", &PandaArm { g: 9.81 });
    link_poses("solo12", &Solo12 { g: 9.81 });
    all_poses!("ur5", Ur5 { g: 9.81 }, 6);
    all_poses!("panda", PandaArm { g: 9.81 }, 7);
    all_poses!("solo12", Solo12 { g: 9.81 }, 12);
    tool!("ur5", Ur5 { g: 9.81 }, 6);
    tool!("panda", PandaArm { g: 9.81 }, 7);
    tool!("solo12", Solo12 { g: 9.81 }, 12);
}
