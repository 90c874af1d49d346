//! A crank-rocker four-bar linkage (Grashof) driven by a speed-regulated
//! crank motor, declared with `constraints = [...]`
//! (`lagrangian_models::linkages::FourBar`), integrated 100 s with DOPRI5
//! and a projection onto the constraints after every step: prints max |φ|,
//! max |J q̇ + c|, the largest drift a step left, the energy balance
//! E − E₀ − W, the range of the ground pin force at D (−λ), and writes every
//! row with the multipliers and reaction forces to `DIR/four-bar.csv`.
//!
//! `cargo run --release --example four_bar -- --out DIR` (default `out/`).
//! `tests/constraints.rs` checks the run and the reactions against a
//! Newton–Euler solve with pin forces.

use lagrangian::runtime::constraint::{Projection, RunSettings, solve_projected, write_csv};
use lagrangian::runtime::integrate::Method;
use lagrangian_models::linkages::{FourBar, four_bar_motor, four_bar_start};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => args.get(i + 1).ok_or("--out needs a directory")?.clone(),
        None => "out".to_string(),
    };
    let p = FourBar::default();
    println!("{}", FourBar::CONSTRAINTS.join("\n"));
    let (q0, v0) = four_bar_start(&p)?;
    let settings = RunSettings {
        method: Method::dopri5(1e-10, 1e-12),
        t0: 0.0,
        t_end: 100.0,
        segment: 0.05,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &four_bar_motor, q0, v0, &settings)?;
    let last = run.rows.last().ok_or("no rows")?;
    println!(
        "four-bar, 100 s: max |phi| = {:.1e} m, max |J v + c| = {:.1e} m/s, drift of a step \
         up to {:.1e} m, max |E - E0 - W| = {:.1e} J",
        run.max_of(|r| r.position_residual),
        run.max_of(|r| r.velocity_residual),
        run.max_of(|r| r.drift),
        run.max_of(|r| r.energy_balance.abs()),
    );
    println!(
        "  crank turned {:.1} rad ({:.1} turns); ground pin force at D up to {:.2} N; {} steps, {} \
         right-hand sides",
        last.q[0],
        last.q[0] / std::f64::consts::TAU,
        run.max_of(|r| r.multipliers.norm()),
        run.stats.steps,
        run.stats.rhs_evaluations,
    );
    std::fs::create_dir_all(&out)?;
    let path = std::path::Path::new(&out).join("four-bar.csv");
    write_csv::<FourBar, 3, 1, 2>(&path, &run.rows)?;
    println!("  {} rows in {}", run.rows.len(), path.display());
    Ok(())
}
