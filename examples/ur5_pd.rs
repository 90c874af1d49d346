//! The UR5, declared from its URDF file, moved to a target pose by a
//! joint-space PD controller under gravity, with and without gravity
//! compensation; the joint angles plotted.
//!
//! The code lives in `lagrangian_jobs::ur5_pd`; this binary prints its
//! figures.
//!
//! Run with `cargo run --release --example ur5_pd -- --out DIR`.

use lagrangian_jobs::ur5_pd::{Error, KD, KP, T_END, TARGET, plot, run};
use lagrangian_models::robots::Ur5;

fn main() -> Result<(), Error> {
    let out = lagrangian_jobs::out_dir("ur5_pd")?;
    let f = run(&Ur5 { g: 9.81 })?;
    println!("UR5 from models/robots/ur5_robot.urdf, zero pose to {TARGET:?} rad in {T_END} s");
    println!("  Kp {KP:?} N m/rad, Kd {KD:?} N m s/rad, DOPRI5 rtol 1e-10");
    println!(
        "  PD + gravity compensation: final error {:.2e} rad; V = ½q̇ᵀMq̇ + ½eᵀKpe from \
         {:.3} J, largest rise between samples {:.1e} J",
        f.compensated_error, f.lyapunov_start, f.lyapunov_rise
    );
    println!(
        "  plain PD: final error {:.4} rad (gravity's offset), |Kp e − g(q)| at the end {:.1e} N m",
        f.plain_error, f.plain_balance
    );
    let (png, svg) = (out.join("ur5-pd.png"), out.join("ur5-pd.svg"));
    plot(&f, &png, &svg)?;
    println!("  plotted to {} and {}", png.display(), svg.display());
    Ok(())
}
