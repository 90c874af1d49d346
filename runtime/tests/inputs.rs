//! Thrust profiles: bang-coast-bang values and switch times, and swing-free
//! burns, coasts and errors on the brick-rod (shared/brick-rod.md).

mod io_support;

use lagrangian_runtime::test_systems::HarmonicOscillator;

use io_support::{BrickRod, rk4};
use lagrangian_runtime::System;
use lagrangian_runtime::input::{BangCoastBang, Input, ProfileError, SwingFree};
use nalgebra::SVector;

/// Tolerance for quantities computed from the finite-difference modes: ω is
/// accurate to ~1e-11 relative (see tests/modal.rs), so burn, coast and
/// displacement are tested to 1e-9 relative.
const MODAL_TOL: f64 = 1e-9;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn z3() -> SVector<f64, 3> {
    SVector::zeros()
}

#[test]
fn bang_coast_bang_values_on_each_phase() {
    let p = BangCoastBang::<2>::new(2.5, 1.0, 3.0)
        .unwrap()
        .starting_at(0.5)
        .unwrap();
    assert_eq!(p.phase_times(), [0.5, 1.5, 4.5, 5.5]);
    assert_eq!(p.end(), 5.5);
    // Half-open phases: at a switch time the new value already holds.
    for (t, level) in [
        (0.0, 0.0),
        (0.4999, 0.0),
        (0.5, 2.5),
        (1.0, 2.5),
        (1.4999, 2.5),
        (1.5, 0.0),
        (3.0, 0.0),
        (4.5, -2.5),
        (5.4999, -2.5),
        (5.5, 0.0),
        (100.0, 0.0),
    ] {
        assert_eq!(p.level(t), level, "t = {t}");
        assert_eq!(
            Input::<3, 2>::input(&p, t, &z3(), &z3()),
            SVector::from([level, level]),
            "t = {t}"
        );
    }
    assert_eq!(Input::<3, 2>::switch_times(&p), vec![0.5, 1.5, 4.5, 5.5]);
}

#[test]
fn bang_coast_bang_along_a_direction() {
    let p = BangCoastBang::new(2.0, 1.0, 1.0)
        .unwrap()
        .along(SVector::from([1.0, -0.5]))
        .unwrap();
    assert_eq!(
        Input::<3, 2>::input(&p, 0.5, &z3(), &z3()),
        SVector::from([2.0, -1.0])
    );
    assert_eq!(
        Input::<3, 2>::input(&p, 2.5, &z3(), &z3()),
        SVector::from([-2.0, 1.0])
    );
    assert_eq!(
        Input::<3, 2>::input(&p, 1.5, &z3(), &z3()),
        SVector::from([0.0, 0.0])
    );
}

#[test]
fn bang_coast_bang_zero_and_negative_thrust_are_valid() {
    let zero = BangCoastBang::<2>::new(0.0, 1.0, 1.0).unwrap();
    assert!((0..40).all(|i| zero.level(f64::from(i) * 0.1) == 0.0));
    let neg = BangCoastBang::<2>::new(-3.0, 1.0, 1.0).unwrap();
    assert_eq!(neg.level(0.5), -3.0);
    assert_eq!(neg.level(2.5), 3.0);
    // No coast: the middle switch times coincide and are merged.
    let no_coast = BangCoastBang::<2>::new(1.0, 1.0, 0.0).unwrap();
    assert_eq!(Input::<3, 2>::switch_times(&no_coast), vec![0.0, 1.0, 2.0]);
    assert_eq!(no_coast.level(1.0), -1.0);
}

#[test]
fn bang_coast_bang_rejects_bad_times() {
    assert_eq!(
        BangCoastBang::<2>::new(1.0, -1.0, 1.0),
        Err(ProfileError::InvalidTime {
            name: "burn",
            value: -1.0
        })
    );
    assert_eq!(
        BangCoastBang::<2>::new(1.0, 1.0, -0.5),
        Err(ProfileError::InvalidTime {
            name: "coast",
            value: -0.5
        })
    );
    let err = BangCoastBang::<2>::new(1.0, 1.0, 1.0)
        .unwrap()
        .starting_at(f64::NAN)
        .unwrap_err();
    assert!(matches!(
        err,
        ProfileError::InvalidTime { name: "start", .. }
    ));
    let err = BangCoastBang::<2>::new(f64::INFINITY, 1.0, 1.0).unwrap_err();
    assert_eq!(err.to_string(), "thrust must be finite, got inf");
}

#[test]
fn swing_free_burn_is_the_symmetric_period() {
    let s = BrickRod::default();
    let p = SwingFree::builder(1.0).build(&s).unwrap();
    let period = std::f64::consts::TAU / s.omega_symmetric();
    println!(
        "burn = {} s, closed-form symmetric period {period} s",
        p.burn()
    );
    assert!(rel(p.burn(), period) < MODAL_TOL);
    assert!((p.burn() - 1.419).abs() < 5e-4);
    assert_eq!(p.mode_index(), 2);
    assert_eq!(p.coast(), 0.0);
    assert_eq!(p.distance_coordinate(), Some(0));
    // a = 2 · thrust / (mb + 2 mr) for the brick.
    assert!(rel(p.acceleration().unwrap(), 2.0 / (s.mb + 2.0 * s.mr)) < MODAL_TOL);

    let two = SwingFree::builder(1.0)
        .periods(2)
        .coast(0.25)
        .start(1.0)
        .build(&s)
        .unwrap();
    assert!(rel(two.burn(), 2.0 * period) < MODAL_TOL);
    assert_eq!(two.coast(), 0.25);
    let b = two.burn();
    assert_eq!(
        Input::<3, 2>::switch_times(&two),
        vec![1.0, 1.0 + b, 1.25 + b, 1.25 + 2.0 * b]
    );
}

#[test]
fn swing_free_coast_follows_the_brick_rod_formula() {
    let s = BrickRod::default();
    for (thrust, distance) in [(1.0, 5.0), (0.2, 2.0), (-0.5, -3.0), (3.0, 10.0)] {
        let p = SwingFree::builder(thrust)
            .distance(distance)
            .build(&s)
            .unwrap();
        let burn = p.burn();
        let formula = distance * (s.mb + 2.0 * s.mr) / (2.0 * thrust * burn) - burn;
        println!(
            "thrust {thrust}, distance {distance}: coast {} s, formula {formula} s",
            p.coast()
        );
        assert!(
            rel(p.coast(), formula) < MODAL_TOL,
            "thrust {thrust}, distance {distance}"
        );
        assert!(rel(p.displacement().unwrap(), distance) < MODAL_TOL);
    }
}

#[test]
fn swing_free_errors_name_the_numbers() {
    let s = BrickRod::default();
    // The two burns alone cover a·burn² = (2/3)·1.419² ≈ 1.34 m.
    let err = SwingFree::builder(1.0).distance(1.0).build(&s).unwrap_err();
    let ProfileError::DistanceTooShort {
        distance,
        thrust,
        burn,
        minimum,
        coast,
    } = err
    else {
        panic!("{err:?}");
    };
    assert_eq!((distance, thrust), (1.0, 1.0));
    assert!(rel(minimum, 2.0 / 3.0 * burn * burn) < MODAL_TOL && coast < 0.0);
    println!("{err}");
    assert!(
        err.to_string()
            .starts_with("distance 1 is too short for thrust 1")
    );

    let err = SwingFree::builder(0.0).distance(1.0).build(&s).unwrap_err();
    println!("{err}");
    assert!(matches!(
        err,
        ProfileError::NoAcceleration {
            distance: 1.0,
            thrust: 0.0,
            ..
        }
    ));
    // Zero thrust and zero distance is feasible: nothing moves.
    assert_eq!(
        SwingFree::builder(0.0)
            .distance(0.0)
            .build(&s)
            .unwrap()
            .coast(),
        0.0
    );

    let err = SwingFree::builder(1.0)
        .distance(-5.0)
        .build(&s)
        .unwrap_err();
    println!("{err}");
    let ProfileError::WrongDirection {
        distance,
        thrust,
        acceleration,
    } = err
    else {
        panic!("{err:?}");
    };
    assert_eq!((distance, thrust), (-5.0, 1.0));
    assert!(acceleration > 0.0);

    // Opposite thrusts: the antisymmetric mode is excited but the brick is not pushed.
    let anti = SwingFree::builder(1.0).along(SVector::from([1.0, -1.0]));
    let p = anti.clone().coast(1.0).build(&s).unwrap();
    assert!(rel(p.burn(), std::f64::consts::TAU / s.omega_antisymmetric()) < MODAL_TOL);
    let err = anti.distance(1.0).build(&s).unwrap_err();
    println!("{err}");
    assert!(matches!(err, ProfileError::NoAcceleration { .. }));

    // Without gravity there is no oscillatory mode to excite.
    let err = SwingFree::builder(1.0)
        .build(&BrickRod { g: 0.0, ..s })
        .unwrap_err();
    println!("{err}");
    assert_eq!(
        err,
        ProfileError::NoExcitedMode {
            participation: 0.0,
            oscillatory: 0
        }
    );

    // A spring has an oscillatory mode but no rigid one: a coast is fine, a distance is not.
    let spring = HarmonicOscillator {
        mass: 1.0,
        stiffness: 4.0,
    };
    let p = SwingFree::builder(1.0).coast(2.0).build(&spring).unwrap();
    assert!(rel(p.burn(), std::f64::consts::PI) < MODAL_TOL);
    assert_eq!(p.displacement(), None);
    let err = SwingFree::builder(1.0)
        .distance(1.0)
        .build(&spring)
        .unwrap_err();
    println!("{err}");
    assert_eq!(err, ProfileError::NoRigidMode);

    assert_eq!(
        SwingFree::builder(1.0).periods(0).build(&s),
        Err(ProfileError::ZeroPeriods)
    );
}

/// Integrates the brick-rod through a small swing-free manoeuvre and checks it
/// ends where asked with (almost) no swing, against a bang-coast-bang of the
/// same distance whose burn is not a whole period.
#[test]
fn swing_free_leaves_the_rods_at_rest() {
    let s = BrickRod::default();
    let thrust = 0.05;
    let distance = 1.0;
    let free = SwingFree::builder(thrust)
        .distance(distance)
        .build(&s)
        .unwrap();
    let t_end = free.profile().end() + 1.0;
    let end = rk4(&s, &free, SVector::zeros(), t_end, 1e-3, |_| {});

    // Swing energy left: the pendulum part of T + V once the brick coasts.
    let swing = |q: &SVector<f64, 3>, v: &SVector<f64, 3>| {
        s.kinetic_energy(0.0, q, v) + s.potential_energy(0.0, q) - s.potential_energy(0.0, &z3())
    };
    let e_free = swing(&end.q, &end.v);

    // Same distance, burn 0.7 of a period.
    let burn = 0.7 * free.burn();
    let a = 2.0 * thrust / (s.mb + 2.0 * s.mr);
    let naive = BangCoastBang::<2>::new(thrust, burn, distance / (a * burn) - burn).unwrap();
    let end_naive = rk4(
        &s,
        &naive,
        SVector::zeros(),
        naive.end() + 1.0,
        1e-3,
        |_| {},
    );
    let e_naive = swing(&end_naive.q, &end_naive.v);

    println!(
        "swing-free: x = {} (target {distance}), θ = ({:e}, {:e}), swing energy {e_free:e} J; \
         0.7-period burn: x = {}, swing energy {e_naive:e} J",
        end.q[0], end.q[1], end.q[2], end_naive.q[0]
    );
    // Linear theory gives zero residual swing; what is left comes from the
    // O(θ³) nonlinearity (θ ≈ 0.01 rad here) and is orders below the naive burn.
    assert!(e_free < 1e-3 * e_naive, "{e_free:e} vs {e_naive:e}");
    // The brick ends `distance` away: the thrust's x-component is f cos θ, so
    // the linear prediction is off by about θ²/2 ≈ 5e-5 relative (measured
    // 3.5e-5 m); allow 1e-4.
    assert!((end.q[0] - distance).abs() < 1e-4, "x = {}", end.q[0]);
    assert!(end.v.norm() < 1e-4, "v = {}", end.v);
}

/// A swing-free burn on a system whose mass matrix at rest is not positive
/// definite: the modal analysis's error, wrapped and said as such.
#[test]
fn swing_free_on_an_indefinite_mass_is_the_modal_error() {
    let s = HarmonicOscillator {
        mass: -1.0,
        stiffness: 1.0,
    };
    let err = SwingFree::builder(1.0).build(&s).unwrap_err();
    let ProfileError::Modal(lagrangian_runtime::linearize::ModalError::MassNotPositiveDefinite {
        mass,
    }) = &err
    else {
        panic!("not the modal error: {err:?}")
    };
    assert!(mass.contains("-1"), "{mass}");
    assert!(
        err.to_string().starts_with(
            "modal analysis at rest failed: mass matrix at the linearization point is not \
             positive definite"
        ),
        "{err}"
    );
}
