//! The UR5, declared from its URDF file, tracks a 10 cm circle at 0.5 Hz
//! with its tool frame under task-space control with gravity compensation;
//! the tool's path plotted against the circle from above.
//!
//! The code lives in `lagrangian_jobs::ur5_circle`; this binary prints its
//! figures.
//!
//! Run with `cargo run --release --example ur5_circle -- --out DIR`.

use lagrangian_jobs::ur5_circle::{
    CLOSED_LOOP, Error, FREQUENCY, RADIUS, SETTLED, START, T_END, plot, plot_error, run,
};
use lagrangian_models::robots::Ur5;

fn main() -> Result<(), Error> {
    let out = lagrangian_jobs::out_dir("ur5_circle")?;
    let f = run(&Ur5 { g: 9.81 }, &Ur5::EFFORT_LIMITS)?;
    println!(
        "UR5 from models/robots/ur5_robot.urdf: tool frame on a circle of {} cm diameter at \
         {FREQUENCY} Hz for {T_END} s, from {START:.3?} rad at rest",
        2.0 * RADIUS * 100.0
    );
    println!(
        "  task-space PD + gravity compensation, Kp = {} /s², Kd = {} /s, DOPRI5 rtol 1e-10",
        CLOSED_LOOP * CLOSED_LOOP,
        2.0 * CLOSED_LOOP
    );
    let peak = f.error.iter().fold(0.0f64, |m, &e| m.max(e));
    let turn = f.orientation_error.iter().fold(0.0f64, |m, &e| m.max(e));
    println!(
        "  tracking error: peak {:.3} mm (the start at rest), after {SETTLED} s {:.2e} mm; \
         orientation error at most {turn:.1e} rad",
        peak * 1e3,
        f.settled_error * 1e3
    );
    println!(
        "  against the closed form e(t) = ė₀ t e^(−ω t) of the closed loop: within {:.1e} m",
        f.closed_form_deviation
    );
    println!(
        "  largest torque {:.1} % of the URDF's effort limit",
        100.0 * f.effort_ratio
    );
    let (png, svg) = (out.join("ur5-circle.png"), out.join("ur5-circle.svg"));
    plot(&f, &png, &svg)?;
    let (epng, esvg) = (
        out.join("ur5-circle-error.png"),
        out.join("ur5-circle-error.svg"),
    );
    plot_error(&f, &epng, &esvg)?;
    println!(
        "  plotted to {}, {} (top view) and {}, {} (errors)",
        png.display(),
        svg.display(),
        epng.display(),
        esvg.display()
    );
    Ok(())
}
