//! Inputs u(t, q, q̇): the trait, closures, [`NoInput`], and the thrust
//! profiles.
//!
//! Calling an input needs no turbofish: N and M follow from the state and
//! from the input itself (a closure's return type, a profile's `M`), and the
//! profiles' switch times are inherent methods too.
//!
//! ```
//! use lagrangian_runtime::input::{BangCoastBang, Input, NoInput};
//! use nalgebra::{SVector, Vector1, Vector3};
//!
//! let (q, v) = (Vector3::new(0.1, 0.2, 0.3), Vector3::zeros());
//! // A closure: a proportional force on the first coordinate.
//! let law = |_t: f64, q: &Vector3<f64>, _v: &Vector3<f64>| Vector1::new(-2.0 * q[0]);
//! assert_eq!(law.input(0.0, &q, &v), Vector1::new(-0.2));
//! // A profile on two inputs, 3 N for a second from t = 0.5, no coast.
//! let thrust = BangCoastBang::<2>::new(3.0, 1.0, 0.0)?.starting_at(0.5)?;
//! assert_eq!(thrust.input(1.0, &q, &v), SVector::from([3.0, 3.0]));
//! assert_eq!(thrust.switch_times(), [0.5, 1.5, 2.5]);
//! // No input, for a system without inputs (M = 0).
//! assert_eq!(NoInput.input(0.0, &q, &v), SVector::<f64, 0>::zeros());
//! # Ok::<(), lagrangian_runtime::input::ProfileError>(())
//! ```

use nalgebra::SVector;

/// An input law: time and state in, u out.
///
/// Piecewise inputs list their switch times so that integrators land on them
/// exactly instead of stepping over a discontinuity.
pub trait Input<const N: usize, const M: usize> {
    /// The input u at time `t` and state (q, q̇).
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M>;

    /// Times where the input may jump, ascending. Integrators stop exactly there.
    fn switch_times(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Whether u is constant between consecutive switch times: one value on
    /// each open interval between two of [`Input::switch_times`] (and before
    /// the first, after the last), whatever t, q and q̇ in it. DOPRI5 then
    /// evaluates the input once per step, not at each of its stages (a step
    /// never crosses a switch time, and its stages read the input strictly
    /// inside one interval), with the same values. The default, `false`, is
    /// always right; `true` for an input that varies within an interval
    /// integrates a different input than the one written.
    fn constant_between_switches(&self) -> bool {
        false
    }
}

impl<F, const N: usize, const M: usize> Input<N, M> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, M>,
{
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M> {
        self(t, q, v)
    }
}

/// No input: u is the empty vector of a system declared without inputs
/// (M = 0), for any number of coordinates.
///
/// Integrating such a system, `&NoInput` is the input argument; called
/// directly, `NoInput.input(t, &q, &v)` needs no type annotation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoInput;

impl<const N: usize> Input<N, 0> for NoInput {
    fn input(&self, _t: f64, _q: &SVector<f64, N>, _v: &SVector<f64, N>) -> SVector<f64, 0> {
        SVector::zeros()
    }

    fn constant_between_switches(&self) -> bool {
        true
    }
}

/// Why a thrust profile could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// A duration or time is negative, NaN or infinite.
    #[error("{name} must be finite and non-negative, got {value}")]
    InvalidTime {
        /// Which quantity (`start`, `burn`, `coast`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The thrust or a direction component is NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NonFinite {
        /// Which quantity (`thrust`, `direction`, `distance`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A swing-free profile needs at least one period per burn.
    #[error("periods must be at least 1, got 0")]
    ZeroPeriods,
    /// The distance is shorter than what the two burns alone cover.
    #[error(
        "distance {distance} is too short for thrust {thrust}: with burn {burn} s the two \
         burns alone cover {minimum}, so coast would be {coast} s < 0"
    )]
    DistanceTooShort {
        /// The requested distance.
        distance: f64,
        /// The thrust.
        thrust: f64,
        /// The burn duration.
        burn: f64,
        /// The distance covered with zero coast, a · burn².
        minimum: f64,
        /// The (negative) coast the distance would need.
        coast: f64,
    },
    /// The thrust pushes the rigid mode the other way from the requested distance.
    #[error(
        "distance {distance} has the opposite sign to the rigid-body acceleration \
         {acceleration} that thrust {thrust} gives"
    )]
    WrongDirection {
        /// The requested distance.
        distance: f64,
        /// The thrust.
        thrust: f64,
        /// The rigid-body acceleration a of the distance coordinate.
        acceleration: f64,
    },
    /// The thrust gives no rigid-body acceleration (zero thrust, or a direction
    /// that does not push the rigid mode), so no coast can reach the distance.
    #[error(
        "thrust {thrust} gives no rigid-body acceleration (a = {acceleration}), \
         so distance {distance} cannot be reached"
    )]
    NoAcceleration {
        /// The requested distance.
        distance: f64,
        /// The thrust.
        thrust: f64,
        /// The rigid-body acceleration, zero or negligible.
        acceleration: f64,
    },
    /// The thrust direction excites no oscillatory mode (or there is none).
    #[error(
        "thrust direction excites no oscillatory mode (largest participation |φᵀ B d| = \
         {participation} among {oscillatory} oscillatory modes)"
    )]
    NoExcitedMode {
        /// Largest |φᵀ B d| found (0 when there are no oscillatory modes).
        participation: f64,
        /// How many oscillatory modes the linearization has.
        oscillatory: usize,
    },
    /// A distance target needs a rigid (zero-frequency) mode, and there is none.
    #[error(
        "a distance target needs a rigid-body (zero-frequency) mode; the linearization has none"
    )]
    NoRigidMode,
    /// The modal analysis itself failed.
    #[error("modal analysis at rest failed: {0}")]
    Modal(#[from] crate::linearize::ModalError),
}

fn check_time(name: &'static str, value: f64) -> Result<f64, ProfileError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ProfileError::InvalidTime { name, value })
    }
}

fn check_finite(name: &'static str, value: f64) -> Result<f64, ProfileError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ProfileError::NonFinite { name, value })
    }
}

/// Bang-coast-bang thrust: `+thrust` for `burn` seconds from `start`, zero for
/// `coast` seconds, `-thrust` for `burn` seconds, then zero.
///
/// The input is `level(t) · direction`; the direction defaults to all ones, so
/// every one of the `M` inputs gets the same value. Each phase is half-open,
/// `[begin, end)`, so at a switch time the input already has its new value.
///
/// ```
/// use lagrangian_runtime::input::{BangCoastBang, Input};
/// use nalgebra::SVector;
///
/// let p = BangCoastBang::<2>::new(3.0, 1.0, 2.0).unwrap().starting_at(0.5).unwrap();
/// let z = SVector::<f64, 3>::zeros();
/// assert_eq!(p.input(1.0, &z, &z), SVector::from([3.0, 3.0]));
/// assert_eq!(p.level(2.0), 0.0);
/// assert_eq!(p.level(3.6), -3.0);
/// assert_eq!(p.switch_times(), vec![0.5, 1.5, 3.5, 4.5]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangCoastBang<const M: usize> {
    thrust: f64,
    burn: f64,
    coast: f64,
    start: f64,
    direction: SVector<f64, M>,
}

impl<const M: usize> BangCoastBang<M> {
    /// A profile starting at t = 0 on all inputs equally. Zero and negative
    /// thrust are allowed; `burn` and `coast` must be finite and non-negative.
    pub fn new(thrust: f64, burn: f64, coast: f64) -> Result<Self, ProfileError> {
        Ok(Self {
            thrust: check_finite("thrust", thrust)?,
            burn: check_time("burn", burn)?,
            coast: check_time("coast", coast)?,
            start: 0.0,
            direction: SVector::repeat(1.0),
        })
    }

    /// The same profile starting at `start` (finite, non-negative).
    pub fn starting_at(mut self, start: f64) -> Result<Self, ProfileError> {
        self.start = check_time("start", start)?;
        Ok(self)
    }

    /// The same profile along `direction` in input space: u = level(t) · direction.
    pub fn along(mut self, direction: SVector<f64, M>) -> Result<Self, ProfileError> {
        for &d in direction.iter() {
            check_finite("direction", d)?;
        }
        self.direction = direction;
        Ok(self)
    }

    /// Thrust during the first burn (the second burn is its negative).
    pub fn thrust(&self) -> f64 {
        self.thrust
    }

    /// Duration of each burn, s.
    pub fn burn(&self) -> f64 {
        self.burn
    }

    /// Duration of the coast between the burns, s.
    pub fn coast(&self) -> f64 {
        self.coast
    }

    /// Start of the first burn, s.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// End of the second burn, s.
    pub fn end(&self) -> f64 {
        self.start + 2.0 * self.burn + self.coast
    }

    /// Direction in input space.
    pub fn direction(&self) -> &SVector<f64, M> {
        &self.direction
    }

    /// The scalar level at `t`: `thrust`, 0 or `-thrust`.
    pub fn level(&self, t: f64) -> f64 {
        let [on, coast, brake, off] = self.phase_times();
        if t >= on && t < coast {
            self.thrust
        } else if t >= brake && t < off {
            -self.thrust
        } else {
            0.0
        }
    }

    /// The input vector at `t`: `level(t) · direction`.
    pub fn value(&self, t: f64) -> SVector<f64, M> {
        self.direction * self.level(t)
    }

    /// Start of the first burn, start of the coast, start of the second burn, end.
    pub fn phase_times(&self) -> [f64; 4] {
        let coast = self.start + self.burn;
        let brake = coast + self.coast;
        [self.start, coast, brake, brake + self.burn]
    }

    /// The times where the input jumps: the four [`phase_times`](Self::phase_times),
    /// with coinciding ones merged (when `coast` or `burn` is zero). The same
    /// as [`Input::switch_times`], without naming the number of coordinates.
    pub fn switch_times(&self) -> Vec<f64> {
        let mut times = self.phase_times().to_vec();
        times.dedup();
        times
    }
}

impl<const N: usize, const M: usize> Input<N, M> for BangCoastBang<M> {
    fn input(&self, t: f64, _q: &SVector<f64, N>, _v: &SVector<f64, N>) -> SVector<f64, M> {
        self.value(t)
    }

    /// [`BangCoastBang::switch_times`].
    fn switch_times(&self) -> Vec<f64> {
        BangCoastBang::switch_times(self)
    }

    /// `true`: [`BangCoastBang::level`] is `thrust`, 0 or `-thrust` on each
    /// interval [a, b) between consecutive phase times.
    fn constant_between_switches(&self) -> bool {
        true
    }
}

/// How a [`SwingFree`] profile sets its coast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoastTarget {
    /// Coast for this many seconds.
    Duration(f64),
    /// Coast so that the rigid-body motion covers this displacement.
    Distance(f64),
}

/// A bang-coast-bang profile whose burns last a whole number of periods of
/// the mode that the thrust excites, so each burn leaves that mode (nearly) at
/// rest.
///
/// Built for any [`System`](crate::System) from the modal analysis at rest
/// ([`crate::linearize::linearize`], on [`System::jacobians`](crate::System::jacobians):
/// symbolic for `#[lagrangian]` systems, finite differences otherwise): with B = ∂f/∂u at rest and d the thrust direction, the
/// excited mode is the oscillatory mode with the largest |φᵀ B d| (φ
/// mass-normalized). With a distance target the coast follows from the rigid
/// (zero-frequency) modes: their response to the profile is
/// Δq = r · thrust · burn · (burn + coast) with r = Σ φ₀ φ₀ᵀ B d over the
/// mass-normalized rigid modes. The distance is measured on the coordinate
/// where |r| is largest ([`SwingFree::distance_coordinate`]); its acceleration
/// during a burn is a = thrust · r_i, so coast = distance / (a · burn) − burn.
///
/// For the brick-rod this is the symmetric swing mode, r = (2/(mb + 2 mr), 0, 0),
/// and coast = distance · (mb + 2 mr) / (2 · thrust · burn) − burn.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingFree<const M: usize> {
    profile: BangCoastBang<M>,
    periods: u32,
    omega: f64,
    mode_index: usize,
    participation: f64,
    acceleration: Option<f64>,
    distance_coordinate: Option<usize>,
}

/// Builder for [`SwingFree`]; see [`SwingFree::builder`].
#[derive(Debug, Clone, PartialEq)]
pub struct SwingFreeBuilder<const N: usize, const M: usize> {
    thrust: f64,
    target: CoastTarget,
    periods: u32,
    start: f64,
    direction: SVector<f64, M>,
    rest: SVector<f64, N>,
    rest_input: SVector<f64, M>,
}

impl<const M: usize> SwingFree<M> {
    /// Starts a swing-free profile of the given thrust, with defaults: coast 0,
    /// 1 period per burn, start 0, all inputs equal, rest at q = 0 with u = 0.
    pub fn builder<const N: usize>(thrust: f64) -> SwingFreeBuilder<N, M> {
        SwingFreeBuilder {
            thrust,
            target: CoastTarget::Duration(0.0),
            periods: 1,
            start: 0.0,
            direction: SVector::repeat(1.0),
            rest: SVector::zeros(),
            rest_input: SVector::zeros(),
        }
    }

    /// The underlying bang-coast-bang profile.
    pub fn profile(&self) -> &BangCoastBang<M> {
        &self.profile
    }

    /// The profile's [`BangCoastBang::switch_times`].
    pub fn switch_times(&self) -> Vec<f64> {
        self.profile.switch_times()
    }

    /// Duration of each burn, `periods · period()`.
    pub fn burn(&self) -> f64 {
        self.profile.burn
    }

    /// Duration of the coast.
    pub fn coast(&self) -> f64 {
        self.profile.coast
    }

    /// Number of periods per burn.
    pub fn periods(&self) -> u32 {
        self.periods
    }

    /// Angular frequency of the excited mode, rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Period of the excited mode, s.
    pub fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }

    /// Index of the excited mode in [`Modes::modes`](crate::modal::Modes).
    pub fn mode_index(&self) -> usize {
        self.mode_index
    }

    /// Modal participation φᵀ B d of the excited mode.
    pub fn participation(&self) -> f64 {
        self.participation
    }

    /// Rigid-body acceleration a of the distance coordinate during the first
    /// burn, when the system has a rigid mode.
    pub fn acceleration(&self) -> Option<f64> {
        self.acceleration
    }

    /// The coordinate the distance is measured on, when the system has a rigid mode.
    pub fn distance_coordinate(&self) -> Option<usize> {
        self.distance_coordinate
    }

    /// Rigid-body displacement of the distance coordinate over the whole
    /// profile, a · burn · (burn + coast).
    pub fn displacement(&self) -> Option<f64> {
        self.acceleration
            .map(|a| a * self.burn() * (self.burn() + self.coast()))
    }
}

impl<const N: usize, const M: usize> SwingFreeBuilder<N, M> {
    /// Coast for `coast` seconds.
    pub fn coast(mut self, coast: f64) -> Self {
        self.target = CoastTarget::Duration(coast);
        self
    }

    /// Choose the coast so that the rigid-body motion covers `distance`.
    pub fn distance(mut self, distance: f64) -> Self {
        self.target = CoastTarget::Distance(distance);
        self
    }

    /// Each burn lasts `periods` periods of the excited mode (default 1).
    pub fn periods(mut self, periods: u32) -> Self {
        self.periods = periods;
        self
    }

    /// Start of the first burn (default 0).
    pub fn start(mut self, start: f64) -> Self {
        self.start = start;
        self
    }

    /// Thrust direction in input space (default all ones).
    pub fn along(mut self, direction: SVector<f64, M>) -> Self {
        self.direction = direction;
        self
    }

    /// Linearize about q = `rest`, q̇ = 0, u = `input` instead of q = 0, u = 0.
    pub fn rest(mut self, rest: SVector<f64, N>, input: SVector<f64, M>) -> Self {
        self.rest = rest;
        self.rest_input = input;
        self
    }

    /// Linearizes `system` at rest (t = 0) and builds the profile.
    pub fn build<S>(self, system: &S) -> Result<SwingFree<M>, ProfileError>
    where
        S: crate::System<N, M> + ?Sized,
    {
        /// |φᵀ B d| below this fraction of ‖B d‖ in the M0⁻¹ norm counts as
        /// not excited: B is exact to rounding from symbolic Jacobians, and
        /// carries about 1e-10 relative noise from the finite-difference
        /// fallback, so 1e-8 is above the noise of either.
        const EXCITATION_TOLERANCE: f64 = 1e-8;
        /// |a| below this fraction of |thrust| · ‖r‖ counts as no acceleration.
        const ACCELERATION_TOLERANCE: f64 = 1e-12;

        let thrust = check_finite("thrust", self.thrust)?;
        check_time("start", self.start)?;
        for &d in self.direction.iter() {
            check_finite("direction", d)?;
        }
        if self.periods == 0 {
            return Err(ProfileError::ZeroPeriods);
        }
        if let CoastTarget::Distance(distance) = self.target {
            check_finite("distance", distance)?;
        }
        if let CoastTarget::Duration(coast) = self.target {
            check_time("coast", coast)?;
        }

        let lin = crate::linearize::linearize(
            system,
            0.0,
            &self.rest,
            &SVector::zeros(),
            &self.rest_input,
        )?;
        let modes = lin.modes()?;
        let force = lin.input * self.direction;
        // Σ_k (φ_kᵀ b)² = bᵀ M0⁻¹ b over all mass-normalized modes.
        let total: f64 = modes
            .modes
            .iter()
            .map(|m| m.participation(&force).powi(2))
            .sum::<f64>()
            .sqrt();

        let excited = modes
            .modes
            .iter()
            .enumerate()
            .filter(|(_, m)| m.kind == crate::modal::ModeKind::Oscillatory)
            .map(|(i, m)| (i, m, m.participation(&force)))
            .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
        let (mode_index, mode, participation) = match excited {
            Some(e) if e.2.abs() > EXCITATION_TOLERANCE * total => e,
            other => {
                return Err(ProfileError::NoExcitedMode {
                    participation: other.map_or(0.0, |e| e.2.abs()),
                    oscillatory: modes.oscillatory().count(),
                });
            }
        };
        let burn = f64::from(self.periods) * std::f64::consts::TAU / mode.omega;

        // Rigid response per unit thrust: r = Σ φ₀ φ₀ᵀ B d.
        let rigid: SVector<f64, N> = modes
            .rigid()
            .map(|m| m.shape * m.participation(&force))
            .sum();
        let has_rigid = modes.rigid().next().is_some();
        let (distance_coordinate, acceleration) = if has_rigid {
            let (i, _) = rigid.iamax_full();
            (Some(i), Some(thrust * rigid[i]))
        } else {
            (None, None)
        };

        let coast = match self.target {
            CoastTarget::Duration(coast) => coast,
            CoastTarget::Distance(distance) => {
                let a = acceleration.ok_or(ProfileError::NoRigidMode)?;
                let scale = thrust.abs() * rigid.norm();
                if thrust == 0.0 || a.abs() <= ACCELERATION_TOLERANCE * scale {
                    if distance == 0.0 {
                        0.0
                    } else {
                        return Err(ProfileError::NoAcceleration {
                            distance,
                            thrust,
                            acceleration: a,
                        });
                    }
                } else if distance != 0.0 && distance.signum() != a.signum() {
                    return Err(ProfileError::WrongDirection {
                        distance,
                        thrust,
                        acceleration: a,
                    });
                } else {
                    let coast = distance / (a * burn) - burn;
                    if coast < 0.0 {
                        return Err(ProfileError::DistanceTooShort {
                            distance,
                            thrust,
                            burn,
                            minimum: a * burn * burn,
                            coast,
                        });
                    }
                    coast
                }
            }
        };

        let profile = BangCoastBang::new(thrust, burn, coast)?
            .starting_at(self.start)?
            .along(self.direction)?;
        Ok(SwingFree {
            profile,
            periods: self.periods,
            omega: mode.omega,
            mode_index,
            participation,
            acceleration,
            distance_coordinate,
        })
    }
}

impl<const N: usize, const M: usize> Input<N, M> for SwingFree<M> {
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M> {
        self.profile.input(t, q, v)
    }

    fn switch_times(&self) -> Vec<f64> {
        self.profile.switch_times()
    }

    /// `true`, as its [`BangCoastBang`].
    fn constant_between_switches(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::System;
    use crate::integrate::Solver;
    use nalgebra::SMatrix;

    /// A unit mass on a spring of stiffness 1, without inputs: x = cos t.
    struct Unforced;

    impl System<1, 0> for Unforced {
        const COORDINATES: [&'static str; 1] = ["x"];
        const INPUTS: [&'static str; 0] = [];
        fn mass_matrix(&self, _: f64, _: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
            SMatrix::identity()
        }
        fn forcing(
            &self,
            _: f64,
            q: &SVector<f64, 1>,
            _: &SVector<f64, 1>,
            _: &SVector<f64, 0>,
        ) -> SVector<f64, 1> {
            -q
        }
        fn kinetic_energy(&self, _: f64, _: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 {
            0.5 * v[0] * v[0]
        }
        fn potential_energy(&self, _: f64, q: &SVector<f64, 1>) -> f64 {
            0.5 * q[0] * q[0]
        }
        fn generalized_forces(
            &self,
            _: f64,
            _: &SVector<f64, 1>,
            _: &SVector<f64, 1>,
            _: &SVector<f64, 0>,
        ) -> SVector<f64, 1> {
            SVector::zeros()
        }
        fn momenta(&self, _: f64, _: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
            *v
        }
    }

    #[test]
    fn no_input_drives_a_system_without_inputs() {
        let (samples, _) = Solver::builder()
            .dopri5(1e-11, 1e-13)
            .t_span(0.0, 2.0)
            .output_dt(0.5)
            .build()
            .unwrap()
            .solve_collect(&Unforced, &NoInput, SVector::from([1.0]), SVector::zeros())
            .unwrap();
        assert_eq!(samples.len(), 5);
        for s in &samples {
            assert!((s.q[0] - s.t.cos()).abs() < 1e-9, "x({}) = {}", s.t, s.q[0]);
        }
        assert_eq!(Input::<1, 0>::switch_times(&NoInput), Vec::<f64>::new());
    }

    #[test]
    fn profiles_switch_times_need_no_coordinate_count() {
        let p = BangCoastBang::<1>::new(1.0, 2.0, 0.5).unwrap();
        assert_eq!(p.switch_times(), [0.0, 2.0, 2.5, 4.5]);
        assert_eq!(Input::<4, 1>::switch_times(&p), p.switch_times());
    }
}
