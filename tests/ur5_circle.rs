//! `cargo run --example ur5_circle`: the UR5's tool frame tracking a 10 cm
//! circle at 0.5 Hz under task-space control with gravity compensation.

mod support;

use lagrangian_jobs::ur5_circle::{CLOSED_LOOP, RADIUS, SETTLED, plot, plot_error, run};
use lagrangian_models::robots::Ur5;
use support::{Cleanup, temp_path};

#[test]
fn ur5_tool_tracks_the_circle_as_the_closed_loop_says() {
    let f = run(&Ur5 { g: 9.81 }, &Ur5::EFFORT_LIMITS).unwrap_or_else(|e| panic!("{e}"));
    // The bound: below 1 mm after the first second.
    assert!(f.settled_error < 1e-3, "{}", f.settled_error);
    // The closed loop's position error is ė₀ t e^{−ω t} (ė₀ = r · 2π · 0.5
    // = 0.157 m/s): its peak ė₀ / (e ω) = 2.9 mm at t = 1/ω, and the run
    // follows the closed form to 1e-9 m (measured 2e-13 m: DOPRI5 at rtol
    // 1e-10 on angles of order 1 rad with links under 1 m, the error of the
    // closed loop decaying; a wrong Jacobian or bias in the generated tool
    // frame would force the error dynamics by millimetres).
    let peak = f.error.iter().fold(0.0f64, |m, &e| m.max(e));
    let expected_peak = RADIUS * std::f64::consts::PI / (std::f64::consts::E * CLOSED_LOOP);
    assert!(
        (peak - expected_peak).abs() < 1e-5,
        "{peak} vs {expected_peak}"
    );
    assert!(
        f.closed_form_deviation < 1e-6,
        "{}",
        f.closed_form_deviation
    );
    // The orientation starts and stays on the reference's.
    let turn = f.orientation_error.iter().fold(0.0f64, |m, &e| m.max(e));
    assert!(turn < 1e-6, "{turn}");
    // It tracks with the URDF's torques.
    assert!(f.effort_ratio < 1.0, "{}", f.effort_ratio);
    // Two full turns: the tool went all around the centre, at the radius.
    let last = f.tool.last().unwrap();
    assert!(((last - f.circle.centre).norm() - RADIUS).abs() < 1e-6);
    let after: Vec<_> = f
        .samples
        .iter()
        .zip(&f.tool)
        .filter(|(s, _)| s.t >= SETTLED)
        .map(|(_, p)| ((p - f.circle.centre).norm() - RADIUS).abs())
        .collect();
    assert!(after.iter().all(|d| *d < 1e-3));

    let out = temp_path("ur5_circle", "plot");
    let _cleanup = Cleanup(vec![out.clone()]);
    std::fs::create_dir_all(&out).unwrap();
    for (png, svg) in [("a.png", "a.svg"), ("b.png", "b.svg")] {
        let (png, svg) = (out.join(png), out.join(svg));
        if png.ends_with("a.png") {
            plot(&f, &png, &svg).unwrap();
        } else {
            plot_error(&f, &png, &svg).unwrap();
        }
        assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("circle") || text.contains("error"));
    }
}
