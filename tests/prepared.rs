//! The prepared values (`System::prepared_values`,
//! `accelerations_and_forces_prepared`): the parameter-only part of the
//! right-hand side computed once. Everything here is exact: the prepared
//! path must give the plain path's results to the bit (the same operations
//! in the same order, only fewer of them per evaluation), and its errors.

use lagrangian::nalgebra::SVector;
use lagrangian::runtime::input::BangCoastBang;
use lagrangian::runtime::integrate::Solver;
use lagrangian::runtime::{MassMatrixError, Prepared, System};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};
use lagrangian_models::cart_pole::CartPole;
use lagrangian_models::double_pendulum::DoublePendulum;
use lagrangian_models::double_pendulum_3d::DoublePendulum3d;
use lagrangian_models::flexible::{
    FlexibleBrickRods3, FlexibleBrickRods6, FlexibleParams, Material,
};
use lagrangian_models::free_body::FreeBody;
use lagrangian_models::n_pendulum::{Pendulum5, Pendulum10, Pendulum20};
use lagrangian_models::quadrotor::Quadrotor;
use lagrangian_models::robots::{PandaArm, Ur5};
use lagrangian_models::top::Top;

/// A deterministic stream of numbers in [−2, 2) (xorshift64*).
fn numbers(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.max(1);
    move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        let x = s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        4.0 * (x as f64 / (1u64 << 53) as f64) - 2.0
    }
}

type Out<const N: usize> = Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError>;

fn bits<const N: usize>(r: &Out<N>) -> Result<Vec<u64>, MassMatrixError> {
    (*r).map(|(a, f)| a.iter().chain(f.iter()).map(|x| x.to_bits()).collect())
}

/// At 300 pseudo-random states, the prepared right-hand side against the
/// plain one, bit for bit; `expect_prepared`: the system must prepare
/// something. Returns at how many states both succeeded (where they fail,
/// only their errors are compared).
fn same_bits<S: System<N, M>, const N: usize, const M: usize>(
    name: &str,
    s: &S,
    expect_prepared: bool,
) -> usize {
    let p = s.prepared_values();
    assert_eq!(
        p != Prepared::default(),
        expect_prepared,
        "{name}: prepared_values"
    );
    let mut x = numbers(0x9e37_79b9 ^ N as u64);
    let mut succeeded = 0;
    for k in 0..300 {
        let q = SVector::<f64, N>::from_fn(|_, _| x());
        let v = SVector::<f64, N>::from_fn(|_, _| x());
        let u = SVector::<f64, M>::from_fn(|_, _| x());
        let t = x();
        let plain = s.accelerations_and_forces(t, &q, &v, &u);
        let prepared = s.accelerations_and_forces_prepared(&p, t, &q, &v, &u);
        assert_eq!(bits(&plain), bits(&prepared), "{name}, state {k}");
        deferred_agrees(&format!("{name}, state {k}"), s, &p, t, &q, &v, &u);
        succeeded += usize::from(plain.is_ok());
    }
    println!("{name}: {succeeded} of 300 states succeeded");
    succeeded
}

/// `accelerations_and_forces_deferred` against the tested prepared call:
/// the same bits where that succeeds; where it fails, its error or a q̈
/// that is not all finite (which DOPRI5's error norm sees). Returns whether
/// the tested call failed.
fn deferred_agrees<S: System<N, M>, const N: usize, const M: usize>(
    what: &str,
    s: &S,
    p: &Prepared,
    t: f64,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    u: &SVector<f64, M>,
) -> bool {
    let prepared = s.accelerations_and_forces_prepared(p, t, q, v, u);
    let deferred = s.accelerations_and_forces_deferred(p, t, q, v, u);
    match (&prepared, &deferred) {
        (Ok(_), _) => assert_eq!(bits(&prepared), bits(&deferred), "{what}: deferred"),
        (Err(e), Err(d)) => assert_eq!(e, d, "{what}: deferred"),
        (Err(_), Ok((a, _))) => assert!(
            !a.iter().all(|x| x.is_finite()),
            "{what}: the deferred q̈ {a:?} is finite where the tested call fails"
        ),
    }
    prepared.is_err()
}

#[test]
fn the_prepared_right_hand_side_is_the_plain_one_to_the_bit() {
    let compared = [
        same_bits("brick-rod", &BrickRods::default(), true),
        same_bits("cart-pole", &CartPole::default(), true),
        same_bits("double pendulum", &DoublePendulum::default(), true),
        same_bits("heavy top", &Top::default(), true),
        same_bits("free body", &FreeBody::default(), true),
        same_bits("quadrotor", &Quadrotor::default(), true),
        same_bits("3D double pendulum", &DoublePendulum3d::default(), true),
        same_bits(
            "5-link pendulum",
            &Pendulum5 {
                m: [1.0, 0.7, 1.3, 0.4, 2.0],
                l: [0.5, 1.1, 0.8, 0.3, 0.9],
                g: 9.81,
            },
            true,
        ),
        same_bits(
            "10-link pendulum",
            &Pendulum10 {
                m: [1.0, 0.7, 1.3, 0.4, 2.0, 0.9, 1.1, 0.6, 1.5, 0.8],
                l: [0.5, 1.1, 0.8, 0.3, 0.9, 0.4, 0.7, 1.2, 0.6, 1.0],
                g: 9.81,
            },
            true,
        ),
        same_bits(
            "flexible brick-rod, 6 modes",
            &FlexibleBrickRods6::from(FlexibleParams::from_rigid(
                &BrickRodParams::default(),
                Material::Steel,
            )),
            true,
        ),
        same_bits(
            "flexible brick-rod, 3 modes",
            &FlexibleBrickRods3::from(FlexibleParams::from_rigid(
                &BrickRodParams::default(),
                Material::Aluminium,
            )),
            true,
        ),
    ];
    // The bits are compared where both calls succeed: at most states of
    // every system.
    assert!(compared.iter().all(|&c| c >= 290), "{compared:?}");
}

/// A system with nothing worth preparing keeps the plain call (its
/// prepared call is the default, the plain one): the Panda arm's only
/// parameter, g, is read as it is (its inertias are the file's numbers,
/// folded into the expressions) and none of its pivots is constant; the
/// UR5 would prepare one product of about a thousand operations (less than
/// the 1/50 that earns a second right-hand side); the 20-link pendulum's
/// right-hand side is past the 5,000 operations below which the macro
/// writes one.
#[test]
fn a_system_with_nothing_worth_preparing_writes_no_prepared_values() {
    assert!(BrickRods::GENERATED_RUST.contains("fn prepared_values"));
    assert!(PandaArm::GENERATED_RUST.contains("'ldl_failed"));
    assert!(!PandaArm::GENERATED_RUST.contains("fn prepared_values"));
    assert!(!Ur5::GENERATED_RUST.contains("fn prepared_values"));
    assert!(Pendulum20::GENERATED_RUST.contains("'ldl_failed"));
    assert!(!Pendulum20::GENERATED_RUST.contains("fn prepared_values"));
    let panda = PandaArm { g: 9.81 };
    same_bits("Panda arm (the default)", &panda, false);
    same_bits("UR5 (the default)", &Ur5 { g: 9.81 }, false);
    let p20 = Pendulum20 {
        m: [0.9; 20],
        l: [0.3; 20],
        g: 9.81,
    };
    same_bits("20-link pendulum (the default)", &p20, false);
}

/// The brick-rod's prepared values hold its parameter products and the
/// rods' pivots J + mr l²/4 and their reciprocals. A massless rod (a zero
/// pivot), a negative, infinite or NaN mass: the reciprocals are prepared
/// as NaN, and the prepared call returns the plain call's error value,
/// whatever the state; a pivot that depends on q fails in both alike.
#[test]
fn a_failed_prepared_pivot_gives_the_plain_error() {
    let q = SVector::from([0.1, 0.2, -0.3]);
    let v = SVector::from([0.0, 0.5, 0.1]);
    let u = SVector::from([1.0, 1.0]);
    // The rods' constant pivots (a massless rod, a negative, NaN or
    // infinite rod mass), then the pivot that depends on q (the brick's,
    // after the rods'): negative with a negative brick mass, infinite with
    // an infinite one, NaN with a NaN one. The deferred call's q̈₀ is NaN in
    // each case (the brick-rod's one tested pivot is tested by a select
    // that makes q̈₀ NaN; with several, a branch gives an all-NaN q̈).
    let rods = [0.0, -1.0, f64::NAN, f64::INFINITY].map(|mr| BrickRods {
        mr,
        ..BrickRods::default()
    });
    let bricks = [-10.0, f64::INFINITY, f64::NAN].map(|mb| BrickRods {
        mb,
        ..BrickRods::default()
    });
    for s in rods.iter().chain(&bricks) {
        let what = format!("mr = {}, mb = {}", s.mr, s.mb);
        let p = s.prepared_values();
        let plain = s.accelerations_and_forces(0.0, &q, &v, &u);
        assert!(plain.is_err(), "{what}");
        assert_eq!(
            plain,
            s.accelerations_and_forces_prepared(&p, 0.0, &q, &v, &u),
            "{what}"
        );
        assert!(deferred_agrees(&what, s, &p, 0.0, &q, &v, &u));
        // The inherent call: no `Result`, it does not test.
        let (a, _) = s.accelerations_and_forces_deferred(&p, 0.0, &q, &v, &u);
        assert!(a[0].is_nan(), "{what}: q̈ = {a:?}");
    }
    let s = BrickRods::default();
    let p = s.prepared_values();
    let q = SVector::from([0.0, f64::NAN, 0.0]);
    let (v, u) = (SVector::zeros(), SVector::from([1.0, 1.0]));
    let plain = s.accelerations_and_forces(0.0, &q, &v, &u);
    assert!(plain.is_err());
    assert_eq!(
        plain,
        s.accelerations_and_forces_prepared(&p, 0.0, &q, &v, &u)
    );
}

/// `BrickRods` without its prepared values: every method the integrators
/// call forwarded (the symbolic Jacobians too, for Radau5) but those two,
/// so the runtime takes the plain call.
struct Plain(BrickRods);

impl System<3, 2> for Plain {
    const COORDINATES: [&'static str; 3] = BrickRods::COORDINATES;
    const INPUTS: [&'static str; 2] = BrickRods::INPUTS;
    fn mass_matrix(&self, t: f64, q: &SVector<f64, 3>) -> lagrangian::nalgebra::Matrix3<f64> {
        self.0.mass_matrix(t, q)
    }
    fn forcing(
        &self,
        t: f64,
        q: &SVector<f64, 3>,
        v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> SVector<f64, 3> {
        self.0.forcing(t, q, v, u)
    }
    fn kinetic_energy(&self, t: f64, q: &SVector<f64, 3>, v: &SVector<f64, 3>) -> f64 {
        self.0.kinetic_energy(t, q, v)
    }
    fn potential_energy(&self, t: f64, q: &SVector<f64, 3>) -> f64 {
        self.0.potential_energy(t, q)
    }
    fn generalized_forces(
        &self,
        t: f64,
        q: &SVector<f64, 3>,
        v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> SVector<f64, 3> {
        self.0.generalized_forces(t, q, v, u)
    }
    fn momenta(&self, t: f64, q: &SVector<f64, 3>, v: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.0.momenta(t, q, v)
    }
    fn accelerations_and_forces(
        &self,
        t: f64,
        q: &SVector<f64, 3>,
        v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> Out<3> {
        self.0.accelerations_and_forces(t, q, v, u)
    }
    fn jacobians(
        &self,
        t: f64,
        q: &SVector<f64, 3>,
        v: &SVector<f64, 3>,
        u: &SVector<f64, 2>,
    ) -> lagrangian::runtime::Jacobians<3, 2> {
        self.0.jacobians(t, q, v, u)
    }
}

/// The brick-rod's 20 s bang-coast-bang run through DOPRI5 and Radau5 with
/// the prepared values (what the runtime does for a generated system) and
/// without: every sample, the work and the statistics equal.
#[test]
fn a_run_with_prepared_values_is_the_plain_run_to_the_bit() {
    let s = BrickRods::default();
    assert_ne!(s.prepared_values(), Prepared::default());
    let input = BangCoastBang::new(5.0, 1.2, 3.0).expect("profile");
    let q0 = SVector::from([0.0, 0.05, -0.02]);
    for solver in [
        Solver::builder().dopri5(1e-10, 1e-12),
        Solver::builder().radau5(1e-8, 1e-10),
    ] {
        let solver = solver
            .t_span(0.0, 20.0)
            .output_dt(0.01)
            .build()
            .expect("valid solver");
        let (a, sa) = solver
            .solve_collect(&s, &input, q0, SVector::zeros())
            .expect("prepared run");
        let (b, sb) = solver
            .solve_collect(&Plain(s), &input, q0, SVector::zeros())
            .expect("plain run");
        assert_eq!(a.len(), b.len());
        assert!(a.len() > 1000);
        for (x, y) in a.iter().zip(&b) {
            let xb: Vec<u64> =
                x.q.iter()
                    .chain(&x.v)
                    .chain([&x.work, &x.t])
                    .map(|z| z.to_bits())
                    .collect();
            let yb: Vec<u64> =
                y.q.iter()
                    .chain(&y.v)
                    .chain([&y.work, &y.t])
                    .map(|z| z.to_bits())
                    .collect();
            assert_eq!(xb, yb, "t = {}", x.t);
        }
        assert_eq!(sa, sb);
    }
}

/// A run that meets an indefinite M(q) inside a step: a brick of negative
/// mass −mr, whose pivot mb + 2mr − Σ (mr l/2 cos θᵢ)²/(J + mr l²/4) is
/// positive with the rods near horizontal and negative near vertical; the
/// rods start at 1.2 rad swinging down at 3 rad/s, and a first step of
/// 0.3 s puts its last stages past the vertical. (Left to find its own
/// steps, the run slows down onto the singular configuration and ends with
/// a step below its floor instead.) DOPRI5's stages go through the deferred
/// call (no test per evaluation), so the failure shows first as a norm that
/// is not finite and the stages are evaluated again through the tested
/// call: the run must end in the error the plain system's run gives, at the
/// same stage time and state.
#[test]
fn an_indefinite_mass_matrix_mid_run_is_the_plain_runs_error() {
    let s = BrickRods {
        mb: -0.5,
        mr: 0.5,
        ..BrickRods::default()
    };
    let input = BangCoastBang::new(0.1, 1.0, 1.0).expect("profile");
    let (q0, v0) = (
        SVector::from([0.0, 1.2, 1.2]),
        SVector::from([0.0, -3.0, -3.0]),
    );
    let solver = Solver::builder()
        .method(lagrangian::runtime::integrate::Method::Dopri5 {
            rtol: 1e-10,
            atol: 1e-12,
            initial_step: Some(0.3),
            max_step: None,
        })
        .t_span(0.0, 20.0)
        .output_dt(0.01)
        .build()
        .expect("valid solver");
    const { assert!(BrickRods::DEFERS_TEST && !Plain::DEFERS_TEST) };
    // The run and the plain system's run end in the same indefinite-M error.
    let same_error = |input: &dyn lagrangian::runtime::input::Input<3, 2>| {
        let a = solver
            .solve_collect(&s, input, q0, v0)
            .expect_err("the run meets an indefinite M");
        let b = solver
            .solve_collect(&Plain(s), input, q0, v0)
            .expect_err("the plain run meets an indefinite M");
        assert!(
            matches!(
                a,
                lagrangian::runtime::integrate::SimError::MassMatrix {
                    source: MassMatrixError::NotPositiveDefinite,
                    ..
                }
            ),
            "{a}"
        );
        assert_eq!(a.to_string(), b.to_string());
    };
    same_error(&input);
    // With a feedback input, evaluated at every stage on that stage's state:
    // the stages after the failed pivot read a NaN state, the input reports
    // it, and the step's stages are evaluated again through the tested call
    // all the same, for the same error.
    let feedback = |_t: f64, q: &SVector<f64, 3>, v: &SVector<f64, 3>| {
        SVector::from([-0.1 * q[0] - 0.2 * v[0], 0.0])
    };
    same_error(&feedback);
}
