//! The plots of one profile, and the comparison of the two default ones.

use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian::runtime::trajectory::Row;
use lagrangian_models::brick_rod::BrickRods;

use super::{Job, Runs};

/// The figures of each profile, as file-name suffixes: `{name}-{figure}.png`
/// and `.svg`.
pub(super) const FIGURES: [&str; 4] = ["states", "model-error", "energy", "tip-paths"];

/// `columns` scaled by one power of ten that keeps tick labels short, and
/// the factor to put in the axis label (`"×1e-13 "`, or `""` if unscaled).
fn scaled<const K: usize>(columns: [&[f64]; K]) -> ([Vec<f64>; K], String) {
    let max = columns
        .iter()
        .flat_map(|c| c.iter())
        .filter(|x| x.is_finite())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let (scale, unit) = if max == 0.0 || (1e-2..1e4).contains(&max) {
        (1.0, String::new())
    } else {
        let k = max.log10().floor() as i32;
        (10f64.powi(-k), format!("×1e{k} "))
    };
    (columns.map(|c| c.iter().map(|x| x * scale).collect()), unit)
}

/// Whether two columns are equal to within `tol` everywhere.
fn coincide(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

/// A panel with two curves that are drawn as one when they coincide (the rods
/// of a symmetric maneuver), so that neither hides the other unannounced.
fn pair_panel(panel: Panel, t: &[f64], names: [&str; 2], a: Vec<f64>, b: Vec<f64>) -> Panel {
    if coincide(&a, &b, 1e-9) {
        panel.series(Series::new(
            format!("{} = {}", names[0], names[1]),
            t.to_vec(),
            a,
        ))
    } else {
        panel
            .series(Series::new(names[0], t.to_vec(), a))
            .series(Series::new(names[1], t.to_vec(), b))
    }
}

/// The three figures of one profile: file stem and figure.
pub(super) fn profile(job: &Job, runs: &Runs) -> Vec<(String, Figure)> {
    let tr = &runs.generated;
    let t = tr.times();
    let col = |f: &dyn Fn(&Row<3, 2>) -> f64| tr.column(f);
    let series = |name: &str, y: Vec<f64>| Series::new(name, t.clone(), y);
    let name = &job.name;

    let states = Figure::new(format!("Brick-rod, {name}: states (generated model)"))
        .size(1200, 300)
        .panel(
            Panel::new("Brick position")
                .y_label("x [m]")
                .series(series("x", col(&|r| r.q[0]))),
        )
        .panel(pair_panel(
            Panel::new("Rod angles from the downward vertical").y_label("angle [rad]"),
            &t,
            ["theta1", "theta2"],
            col(&|r| r.q[1]),
            col(&|r| r.q[2]),
        ))
        .panel(
            Panel::new("Brick velocity")
                .y_label("x_dot [m/s]")
                .series(series("x_dot", col(&|r| r.v[0]))),
        )
        .panel(pair_panel(
            Panel::new("Rod angular velocities").y_label("angular velocity [rad/s]"),
            &t,
            ["theta1_dot", "theta2_dot"],
            col(&|r| r.v[1]),
            col(&|r| r.v[2]),
        ))
        .panel(
            Panel::new("Thrust of each thruster")
                .y_label("thrust [N]")
                .series(series("f1 = f2", col(&|r| r.u[0]))),
        );

    let ([hw_theta], hw_theta_unit) = scaled([&runs.hand_written.theta]);
    let ([ne_theta], ne_theta_unit) = scaled([&runs.newton_euler.theta]);
    let ([hw_x, ne_x], x_unit) = scaled([&runs.hand_written.x, &runs.newton_euler.x]);
    let errors = Figure::new(format!(
        "Brick-rod, {name}: generated model against the reference models"
    ))
    .panel(
        Panel::new("Angle difference max(|dtheta1|, |dtheta2|), generated - hand-written")
            .y_label(format!("|dtheta| [{hw_theta_unit}rad]"))
            .series(series("vs hand-written", hw_theta)),
    )
    .panel(
        Panel::new("Angle difference max(|dtheta1|, |dtheta2|), generated - Newton-Euler")
            .y_label(format!("|dtheta| [{ne_theta_unit}rad]"))
            .series(series("vs Newton-Euler", ne_theta)),
    )
    .panel(
        Panel::new("Brick position difference |dx|")
            .y_label(format!("|dx| [{x_unit}m]"))
            .series(series("vs hand-written", hw_x))
            .series(series("vs Newton-Euler", ne_x)),
    );

    let e0 = tr.first().map_or(0.0, |r| r.energy);
    let ([balance], balance_unit) = scaled([&col(&|r| r.energy_balance)]);
    let energy = Figure::new(format!(
        "Brick-rod, {name}: energy balance (generated model)"
    ))
    .panel(
        Panel::new("Input power of the thrusters Q . q_dot")
            .y_label("power [W]")
            .series(series("input power", col(&|r| r.input_power))),
    )
    .panel(
        Panel::new("Energy change and work done by the thrusters")
            .y_label("energy [J]")
            .series(series("E - E(0)", col(&|r| r.energy - e0)))
            .series(series(
                "W = integral of Q . q_dot (covers E - E(0))",
                col(&|r| r.work),
            )),
    )
    .panel(
        Panel::new("Energy balance residual E - E(0) - W")
            .y_label(format!("residual [{balance_unit}J]"))
            .series(series("E - E(0) - W", balance)),
    );

    let [s, m, e, p] = FIGURES;
    vec![
        (format!("{name}-{s}"), states),
        (format!("{name}-{m}"), errors),
        (format!("{name}-{e}"), energy),
        (format!("{name}-{p}"), tip_paths(job, runs)),
    ]
}

/// The paths of the rods' free ends in the plane of the swing (x along the
/// rail, y up), from the generated model's `tip1` and `tip2` outputs at the
/// kept rows.
fn tip_paths(job: &Job, runs: &Runs) -> Figure {
    let system = BrickRods::from(job.scenario.parameters);
    let tr = &runs.generated;
    let (mut x1, mut y1, mut x2, mut y2) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in &tr.rows {
        let (a, b) = (system.tip1(r.t, &r.q), system.tip2(r.t, &r.q));
        x1.push(a[0]);
        y1.push(a[1]);
        x2.push(b[0]);
        y2.push(b[1]);
    }
    // The tips only (not the pivots at y = 0), so that the axis zooms onto
    // their rise 1 − cos θ of a few millimetres.
    let mut panel = Panel::new("Rod tips in the plane of the swing").y_label("y [m]");
    if coincide(&x1, &x2, 1e-9) && coincide(&y1, &y2, 1e-9) {
        panel = panel.series(Series::new("tip1 = tip2", x1, y1));
    } else {
        panel = panel
            .series(Series::new("tip1", x1, y1))
            .series(Series::new("tip2", x2, y2));
    }
    Figure::new(format!("Brick-rod, {}: paths of the rod tips", job.name))
        .x_label("x [m]")
        .size(1200, 500)
        .panel(panel)
}

/// The default profiles side by side: brick position and rod angle.
pub(super) fn comparison(jobs: &[Job], runs: &[Runs]) -> Figure {
    let mut x = Panel::new("Brick position").y_label("x [m]");
    let mut theta = Panel::new("Rod angle theta1 (theta2 is equal)").y_label("theta1 [rad]");
    for (job, r) in jobs.iter().zip(runs) {
        let t = r.generated.times();
        x = x.series(Series::new(
            &job.name,
            t.clone(),
            r.generated.column(|r| r.q[0]),
        ));
        theta = theta.series(Series::new(&job.name, t, r.generated.column(|r| r.q[1])));
    }
    Figure::new("Brick-rod: bang-coast-bang against swing-free, same thrust and distance")
        .panel(x)
        .panel(theta)
}
