//! Events on the generated brick-rod and a bouncing ball (the figures of
//! `examples/events.rs`, from `lagrangian_jobs::events`), against closed
//! forms and independent runs.

use lagrangian_jobs::brick_rod::DEFAULT_DISTANCE;
use lagrangian_jobs::events;

// Impact times against the geometric series t₁ = √(2h₀/g),
// t_{k+1} = t_k + 2eᵏt₁. Between impacts the motion is a parabola, which
// DOPRI5 and its dense output reproduce to round-off, so each time carries
// the location tolerance (1e-12 s) and the shift the earlier impacts pass
// on (at most about one tolerance per impact, times 1/e): under 1e-10 s
// for 8 impacts. The impact speeds are eᵏ g t₁.
#[test]
fn bouncing_ball_impacts_are_the_geometric_series() {
    let (h0, e): (f64, f64) = (1.0, 0.8);
    let impacts = events::bouncing_ball(h0, e, 8).unwrap();
    assert_eq!(impacts.len(), 8);
    let v1 = (2.0 * h0 * events::G).sqrt();
    for (k, i) in impacts.iter().enumerate() {
        assert!(
            (i.t - i.exact).abs() < 1e-10,
            "impact {k}: {} vs {}",
            i.t,
            i.exact
        );
        let speed = e.powi(k as i32) * v1;
        assert!(
            (i.speed - speed).abs() < 1e-9 * v1,
            "impact {k}: {} vs {speed}",
            i.speed
        );
    }
}

// The terminal event stops the run when the brick reaches the main job's
// target, at the time a bisection finds on runs that end exactly at the
// bisected times (no events, no interpolation). The two differ by the
// integration error between two different step sequences at rtol 1e-11
// (about 1e-10 m in x) over the brick's speed there: asserted at 1e-7 s.
// The event's x is the target to the event tolerance times the speed.
#[test]
fn brick_stops_when_it_reaches_its_target() {
    let stop = events::brick_stop(DEFAULT_DISTANCE).unwrap();
    println!("{stop:?}");
    assert!(
        (stop.t_event - stop.t_bisection).abs() < 1e-7,
        "event {} vs bisection {}",
        stop.t_event,
        stop.t_bisection
    );
    assert!((stop.x_event - stop.target).abs() < 1e-9, "{stop:?}");
    // The rigid body arrives when the profile ends; the swinging brick
    // within a second of it.
    assert!((stop.t_event - stop.planned).abs() < 1.0, "{stop:?}");
}

// Started in one mode's shape at 1e-3 rad, at rest, each rod swings at that
// mode's frequency: the period between its first and last rising zero
// crossing (19 periods) is 2π/ω of the modal analysis. Errors: the
// amplitude's lengthening of the period, about θ₀²/16 = 6e-8 of it, the
// event location (1e-12 s over 19 periods) and DOPRI5 at rtol 1e-11:
// asserted at 1e-6 relative.
#[test]
fn rod_periods_are_the_modal_periods() {
    let periods = events::rod_periods(1e-3, 20.0).unwrap();
    assert_eq!(periods.len(), 2, "the two swing modes (one is rigid)");
    for p in &periods {
        println!("{p:?}");
        for rod in 0..2 {
            assert!(p.crossings[rod] >= 19, "{p:?}");
            let rel = (p.measured[rod] / p.modal - 1.0).abs();
            assert!(
                rel < 1e-6,
                "rod {rod}: {} vs {} ({rel:e})",
                p.measured[rod],
                p.modal
            );
        }
    }
    assert!(
        (periods[0].modal / periods[1].modal - 1.0).abs() > 1e-3,
        "two distinct modes"
    );
}

// Each impact at the end stops keeps e² of the energy above rest: at the
// vertical the potential energy is the least, so that energy is kinetic,
// and the brick is still (the antisymmetric swing), so θ̇ⱼ → −e θ̇ⱼ scales
// T by e². Between impacts the energy is conserved (no input): the energy
// before each impact is the one after the previous. DOPRI5 at rtol 1e-11
// keeps it to about 1e-10 of itself and the impact is at the located time,
// where V − V_rest is of order (θ̇ · 1e-12 s)²: ratios to 1e-8.
#[test]
fn end_stops_keep_e_squared_of_the_energy() {
    let e = 0.7;
    let impacts = events::end_stop(0.3, e, 8.0).unwrap();
    assert!(impacts.len() >= 4, "{impacts:?}");
    for (k, i) in impacts.iter().enumerate() {
        assert!(
            (i.after / i.before - e * e).abs() < 1e-8,
            "impact {k}: {i:?}"
        );
        if k > 0 {
            let previous = impacts[k - 1].after;
            assert!(
                (i.before / previous - 1.0).abs() < 1e-8,
                "impact {k}: {i:?}"
            );
        }
    }
}
