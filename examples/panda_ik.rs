//! Inverse kinematics of the Panda arm, declared from its URDF file: 100
//! random reachable tool poses solved by damped least squares within the
//! joint limits, and a target out of reach reported as such.
//!
//! The code lives in `lagrangian_jobs::panda_ik`; this binary prints its
//! figures.
//!
//! Run with `cargo run --release --example panda_ik`.

use lagrangian_jobs::panda_ik::{Error, MAX_ITERATIONS, POSES, STARTS, TOLERANCE, run};
use lagrangian_models::robots::PandaArm;

fn main() -> Result<(), Error> {
    let f = run(&PandaArm { g: 9.81 }, &PandaArm::JOINT_LIMITS)?;
    let solved = f.poses.iter().filter(|p| p.result.is_ok()).count();
    println!(
        "Panda arm from models/robots/panda.urdf: {POSES} tool poses by forward kinematics of \
         random configurations within the joint limits"
    );
    println!(
        "  solved {solved} of {POSES} to ‖e‖ ≤ {TOLERANCE:e} within {MAX_ITERATIONS} iterations \
         (most iterations {}): position error at most {:.1e} m, orientation error at most {:.1e} rad",
        f.worst_iterations, f.worst_position, f.worst_orientation
    );
    println!(
        "  {} of {POSES} from the middle of the limits, the others from one of up to {} random \
         starts",
        f.first_start,
        STARTS - 1
    );
    for (k, p) in f.poses.iter().enumerate() {
        if let Err(e) = &p.result {
            println!(
                "  pose {k} (from q = {:.4?}) not solved: {e}",
                p.truth.as_slice()
            );
        }
    }
    match &f.unreachable {
        Err(e) => println!("  a target 2 m from the base: {e}"),
        Ok(q) => println!("  a target 2 m from the base was reported reached at {q}: a bug"),
    }
    match &f.non_finite {
        Err(e) => println!("  a target with a NaN coordinate: {e}"),
        Ok(()) => println!("  a target with a NaN coordinate was accepted: a bug"),
    }
    Ok(())
}
