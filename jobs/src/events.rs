//! The figures of `examples/events.rs`: the runtime's events
//! ([`lagrangian::runtime::integrate::event`]) on problems with closed-form
//! or independent answers, which `tests/events.rs` checks.
//!
//! - [`bouncing_ball`]: a ball under gravity with restitution e, its impact
//!   times beside the geometric series.
//! - [`brick_stop`]: the generated brick-rod under the main job's default
//!   bang-coast-bang, stopped by a terminal event when the brick reaches its
//!   target, beside the time found by bisection on runs that end exactly at
//!   the bisected times.
//! - [`rod_periods`]: each rod's period from its rising zero crossings, in
//!   each oscillating mode of the modal analysis, beside 2π/ω.
//! - [`end_stop`]: the rods of the brick-rod swinging against each other
//!   (the antisymmetric mode, in which the brick stays put) and striking end
//!   stops at the vertical with restitution e: the energy above rest after
//!   each impact against e² times the energy before.

use lagrangian::nalgebra::{SVector, Vector2, Vector3};
use lagrangian::runtime::input::BangCoastBang;
use lagrangian::runtime::integrate::event::Event;
use lagrangian::runtime::integrate::stepper::StopReason;
use lagrangian::runtime::integrate::{Method, SimError, Solver};
use lagrangian::runtime::linearize::linearize;
use lagrangian::runtime::modal::ModeKind;
use lagrangian::runtime::test_systems::{FnSystem, ZeroInput};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};

use crate::brick_rod::{
    DEFAULT_BANG_BURN, DEFAULT_DISTANCE, DEFAULT_START, DEFAULT_THRUST, coast_for_distance,
};

/// Errors of these runs.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// Gravity of the bouncing ball, m/s².
pub const G: f64 = 9.81;

/// The integrator of every run here: DOPRI5 at rtol 1e-11, atol 1e-13.
pub fn method() -> Method {
    Method::dopri5(1e-11, 1e-13)
}

/// One impact of the ball: located and closed-form times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// The event's time, s.
    pub t: f64,
    /// The closed form: t₁ = √(2 h₀/g), t_{k+1} = t_k + 2 eᵏ g t₁ / g.
    pub exact: f64,
    /// The speed just before the impact, m/s.
    pub speed: f64,
}

/// A ball dropped from `h0` at rest onto a floor with restitution `e`:
/// its first `impacts` impacts (a falling zero of the height, reset
/// ẋ → −e ẋ).
pub fn bouncing_ball(h0: f64, e: f64, impacts: usize) -> Result<Vec<Impact>, Error> {
    let ball = FnSystem {
        mass: |_, _| 1.0,
        force: |_, _| -G,
    };
    let t1 = (2.0 * h0 / G).sqrt();
    let mut exact = vec![t1];
    for k in 1..impacts {
        exact.push(exact[k - 1] + 2.0 * e.powi(k as i32) * t1);
    }
    // Ends just after the last impact asked for.
    let t_end = exact[impacts - 1] + e.powi(impacts as i32) * t1;
    let solver = Solver::builder()
        .method(method())
        .t_span(0.0, t_end)
        .build()?;
    let v = SVector::<f64, 1>::new;
    let mut stepper = solver
        .stepper(&ball, &ZeroInput, v(h0), v(0.0))?
        .with_event(
            Event::new(|_, q, _| q[0])
                .falling()
                .reset(move |_, q, v| (*q, -e * v)),
        )?;
    let mut found = Vec::new();
    loop {
        let reason = stepper.step()?;
        for hit in stepper.events() {
            found.push(Impact {
                t: hit.sample.t,
                exact: exact.get(found.len()).copied().unwrap_or(f64::NAN),
                speed: -hit.sample.v[0],
            });
        }
        if reason == StopReason::End {
            return Ok(found);
        }
    }
}

/// The brick reaching its target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrickStop {
    /// The target: the main job's rigid-body distance, m.
    pub target: f64,
    /// When the terminal event stopped the run, s.
    pub t_event: f64,
    /// The brick's position there, m.
    pub x_event: f64,
    /// The crossing found by bisection on runs ending at the bisected times, s.
    pub t_bisection: f64,
    /// The profile's end (the planned arrival of the rigid body), s.
    pub planned: f64,
}

/// The main job's default bang-coast-bang on the default brick-rod.
pub fn default_profile(p: &BrickRodParams) -> Result<BangCoastBang<2>, Error> {
    let coast = coast_for_distance(p, DEFAULT_THRUST, DEFAULT_BANG_BURN, DEFAULT_DISTANCE);
    Ok(BangCoastBang::new(DEFAULT_THRUST, DEFAULT_BANG_BURN, coast)?.starting_at(DEFAULT_START)?)
}

/// The generated brick-rod from rest under [`default_profile`], stopped by a
/// terminal event when x first reaches `target`; the bisection brackets the
/// crossing between samples 0.01 s apart of a dense run and halves it 40
/// times (to 1e-14 s), each midpoint a run of its own that ends there.
pub fn brick_stop(target: f64) -> Result<BrickStop, Error> {
    let p = BrickRodParams::default();
    let system = BrickRods::from(p);
    let input = default_profile(&p)?;
    let t_end = input.end() + 10.0;
    let solver = |t_end: f64| {
        Solver::builder()
            .method(method())
            .t_span(0.0, t_end)
            .output_dt(0.01)
            .build()
    };
    let full = solver(t_end)?;
    let zero = Vector3::zeros();
    let mut stepper = full
        .stepper(&system, &input, zero, zero)?
        .with_event(Event::new(move |_, q, _| q[0] - target).rising().terminal())?;
    while !matches!(stepper.step()?, StopReason::Terminal | StopReason::End) {}
    let stop = stepper.state();
    let (samples, _) = full.solve_collect(&system, &input, zero, zero)?;
    let after = samples
        .iter()
        .position(|s| s.q[0] >= target)
        .ok_or("the brick never reaches the target")?;
    let (mut lo, mut hi) = (samples[after - 1].t, samples[after].t);
    let x_at = |t: f64| -> Result<f64, SimError> {
        let (s, _) = Solver::builder()
            .method(method())
            .t_span(0.0, t)
            .output_times([t])
            .build()?
            .solve_collect(&system, &input, zero, zero)?;
        Ok(s[0].q[0])
    };
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if x_at(mid)? >= target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(BrickStop {
        target,
        t_event: stop.t,
        x_event: stop.q[0],
        t_bisection: 0.5 * (lo + hi),
        planned: input.end(),
    })
}

/// One mode's period as each rod shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct RodPeriod {
    /// 2π/ω of the mode (linearization about rest, `runtime::modal`), s.
    pub modal: f64,
    /// Each rod's mean period between its first and last rising zero
    /// crossing, s.
    pub measured: [f64; 2],
    /// Rising zero crossings of each rod.
    pub crossings: [usize; 2],
}

/// Each oscillating mode of the brick-rod about rest, started from its shape
/// scaled to a largest rod angle of `amplitude` (at rest, so the rigid mode
/// stays still), run for `periods` of it: each rod's period from its rising
/// zero crossings (two recorded events).
pub fn rod_periods(amplitude: f64, periods: f64) -> Result<Vec<RodPeriod>, Error> {
    let system = BrickRods::from(BrickRodParams::default());
    let zero = Vector3::zeros();
    let modes = linearize(&system, 0.0, &zero, &zero, &Vector2::zeros())?.modes()?;
    let mut out = Vec::new();
    for mode in modes
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Oscillatory)
    {
        let scale = mode.shape[1].abs().max(mode.shape[2].abs());
        let q0 = mode.shape * (amplitude / scale);
        let modal = std::f64::consts::TAU / mode.omega;
        let solver = Solver::builder()
            .method(method())
            .t_span(0.0, periods * modal)
            .build()?;
        let mut stepper = solver
            .stepper(&system, &ZeroInput, q0, zero)?
            .with_event(Event::new(|_, q, _| q[1]).rising())?
            .with_event(Event::new(|_, q, _| q[2]).rising())?;
        let mut times: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        while stepper.step()? != StopReason::End {
            for hit in stepper.events() {
                times[hit.event].push(hit.sample.t);
            }
        }
        let period = |t: &Vec<f64>| match (t.first(), t.last()) {
            (Some(a), Some(b)) if t.len() > 1 => (b - a) / (t.len() - 1) as f64,
            _ => f64::NAN,
        };
        out.push(RodPeriod {
            modal,
            measured: [period(&times[0]), period(&times[1])],
            crossings: [times[0].len(), times[1].len()],
        });
    }
    Ok(out)
}

/// One impact at the end stops: the energy above rest just before and
/// after, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopImpact {
    /// The event's time, s.
    pub t: f64,
    /// E − E_rest before the impact.
    pub before: f64,
    /// E − E_rest after it.
    pub after: f64,
}

/// The rods released at rest from θ₁ = −θ₂ = `theta0` (the antisymmetric
/// mode: the brick stays put by symmetry) swing down to end stops at the
/// vertical; both reach theirs at once, found as rod 1's falling zero, and
/// bounce back with θ̇ⱼ → −e θ̇ⱼ. Energy E = T + V, above rest, at each of
/// the impacts within `t_end`.
pub fn end_stop(theta0: f64, e: f64, t_end: f64) -> Result<Vec<StopImpact>, Error> {
    let system = BrickRods::from(BrickRodParams::default());
    let zero = Vector3::zeros();
    let energy = |q: &Vector3<f64>, v: &Vector3<f64>| {
        system.kinetic_energy(0.0, q, v) + system.potential_energy(0.0, q)
            - system.potential_energy(0.0, &zero)
    };
    let solver = Solver::builder()
        .method(method())
        .t_span(0.0, t_end)
        .build()?;
    let mut stepper = solver
        .stepper(
            &system,
            &ZeroInput,
            Vector3::new(0.0, theta0, -theta0),
            zero,
        )?
        .with_event(
            Event::new(|_, q, _| q[1])
                .falling()
                .reset(move |_, q, v| (*q, Vector3::new(v[0], -e * v[1], -e * v[2]))),
        )?;
    let mut impacts = Vec::new();
    while stepper.step()? != StopReason::End {
        if let Some(hit) = stepper.events().first() {
            let after = stepper.state();
            impacts.push(StopImpact {
                t: hit.sample.t,
                before: energy(&hit.sample.q, &hit.sample.v),
                after: energy(&after.q, &after.v),
            });
        }
    }
    Ok(impacts)
}
