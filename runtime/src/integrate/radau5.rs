//! Radau IIA of order 5 for stiff systems, after E. Hairer and G. Wanner's
//! Fortran code `RADAU5` (version of 1996, `radau5.f`), as described in
//! Hairer & Wanner, *Solving Ordinary Differential Equations II: Stiff and
//! Differential-Algebraic Problems*, 2nd ed., Springer 1996, Sect. IV.8.
//!
//! One file of about 1,200 lines because it is one algorithm, read against
//! `radau5.f` routine by routine: the constants, the transformed simplified
//! Newton iteration with its N × N real and complex LU, Gustafsson's step
//! control, the error estimate and the collocation dense output share the
//! same stage state and are only correct together.
//!
//! Why Radau IIA and not a Rosenbrock or SDIRK method: it is L-stable and of
//! order 5 with 3 stages (stage order 3), so on the stiff, lightly damped
//! mechanical systems of this crate it takes large steps at tight tolerances
//! (rtol 1e-10) where the order-3/4 Rosenbrock and SDIRK methods need many
//! more; its simplified Newton iteration needs one real and one complex LU
//! of the N × N second-order matrix per step size, and the Jacobian is
//! re-used across steps while the iteration contracts fast. Rosenbrock methods
//! need an exact Jacobian at every step, which finite differences (the default
//! of [`System::jacobians`]) do not give.
//!
//! # The method
//!
//! - Tableau (Radau IIA, s = 3): c = ((4 − √6)/10, (4 + √6)/10, 1), Hairer &
//!   Wanner, Table IV.5.6. The Newton system is transformed with T, T⁻¹ (the
//!   constants `T11` … `TI33` of `radau5.f`) to T⁻¹ A⁻¹ T = diag(γ, [α −β; β α]),
//!   γ = 3.637…, α ± iβ = 2.681… ± 3.050…i, so one real system
//!   (γ/h − J) and one complex one ((α + iβ)/h − J) are solved per iteration
//!   (Sect. IV.8, eq. (8.15)–(8.18)).
//! - Simplified Newton iteration with at most [`MAX_NEWTON`] iterations, the
//!   convergence rate θ estimated from successive increments, the stopping
//!   criterion η‖ΔW‖ ≤ κ·tol (`FNEWT`), and the step reduced when the
//!   predicted error after the remaining iterations exceeds it (Sect. IV.8,
//!   "Stopping criterion"; `radau5.f`, label 40).
//! - Starting values from the collocation polynomial of the previous step;
//!   zero on the first step and after a switch time.
//! - Error estimate err = (γ/h − J)⁻¹ (f(t, y) + (e₁z₁ + e₂z₂ + e₃z₃)/h) with
//!   e = (−(13 + 7√6)/3, (−13 + 7√6)/3, −1/3) (`DD1`…`DD3`, Sect. IV.8,
//!   eq. (8.20)), refined once by a second solve on the first step and after a
//!   rejection (eq. (8.21)).
//! - Step control: h_new = h / clamp(err^¼ / fac, 1/8, 5) with the safety
//!   factor fac = min(0.9, 0.9 (1 + 2 k_max) / (k + 2 k_max)) (k Newton
//!   iterations used), and Gustafsson's predictive controller after the first
//!   accepted step (Sect. IV.8, eq. (8.25); `PRED = true`).
//! - Jacobian re-used when the last Newton iteration contracted with
//!   θ ≤ 0.001, and the LU too when the new step is within [1, 1.2] of the
//!   old (`THET`, `QUOT1`, `QUOT2` of `radau5.f`).
//! - Tolerances transformed as in `radau5.f`: rtol' = 0.1 rtol^(2/3),
//!   atol' = rtol'·atol/rtol, because the estimate is of lower order than the
//!   method.
//! - Dense output by the collocation polynomial through (c_i, Y_i) (`CONTR5`).
//!
//! # The first-order system and its Jacobian
//!
//! The state is the runtime's y = (q, q̇, W). Its Jacobian is
//!
//! ```text
//! J = | 0    I    0 |     Jq = M⁻¹ (∂f/∂q − Σ_k (∂M/∂q_k) q̈ e_kᵀ),
//!     | Jq   Jv   0 |     Jv = M⁻¹ ∂f/∂q̇,
//!     | 0    0    0 |
//! ```
//!
//! from [`System::jacobians`] (symbolic for `#[lagrangian]` systems declared
//! with `jacobians`, central differences otherwise), plus the feedback of the
//! input u(t, q, q̇): ∂f/∂u ∂u/∂q and ∂f/∂u ∂u/∂q̇ are added to ∂f/∂q and
//! ∂f/∂q̇, with ∂u/∂(q, q̇) by central differences of [`Input::input`] (step
//! [`INPUT_RELATIVE_STEP`]`·max(1, |x_i|)`; zero for open-loop inputs, left
//! out where the input is not finite at a perturbed state), so a
//! high-gain controller such as [`crate::lqr::Lqr`] makes the closed loop
//! stiff without slowing the iteration. The power row of W is left out (no
//! other component depends on W): it only slows the simplified Newton
//! iteration of W, never changes the solution it converges to.
//! With this structure the 2N + 1 dimensional systems (s − J) x = r reduce to
//! N × N ones, (s² − s Jv − Jq) x_q = r_v + (s − Jv) r_q, x_q̇ = s x_q − r_q,
//! x_W = r_W / s (Hairer & Wanner, Sect. IV.8, "Problems of the form
//! y″ = f(y, y′)"; `radau5.f` with `M1 = N`).
//!
//! # Departures from `radau5.f`
//!
//! Steps land exactly on the input's switch times and on `t_end` (a step
//! that would cross one is shortened to end on it); after a switch time the
//! Jacobian is recomputed and the Newton iteration starts from zero. A stage
//! that is not finite, or a singular iteration matrix, counts as a failed
//! Newton iteration (step halved), and the run ends in
//! [`SimError::ImplicitNotConverged`] (or [`SimError::StepSizeTooSmall`]
//! after error-test rejections) once the step falls below
//! [`MIN_STEP_FACTOR`]`·max(|t|, |t_end|)`. The error norm includes the work
//! W. The default initial step is `radau5.f`'s 1e-6 s.
//!
//! # Counting
//!
//! [`Stats::rhs_evaluations`] counts every evaluation of the first-order
//! right-hand side (3 per Newton iteration, 1 per accepted step for the next
//! f(t, y), 1 per refined error estimate); [`Stats::implicit_iterations`] the
//! Newton iterations; [`Stats::rejected_steps`] every attempt not accepted
//! (error test or Newton failure); [`Stats::jacobians`] the Jacobian
//! evaluations and [`Stats::lu_decompositions`] the LU decompositions (one
//! real and one complex factorization counted as one, as `radau5.f`'s
//! `NDEC`).

use nalgebra::{Complex, SMatrix, SVector};

#[cfg(doc)]
use super::{MIN_STEP_FACTOR, Stats};
use super::{Run, SimError, Span, State, keep_uncut_proposal};
use crate::input::Input;
use crate::{MassMatrixError, System};

/// √6.
const SQ6: f64 = 2.449_489_742_783_178;
/// The nodes c₁ = (4 − √6)/10, c₂ = (4 + √6)/10, c₃ = 1.
const C1: f64 = (4.0 - SQ6) / 10.0;
const C2: f64 = (4.0 + SQ6) / 10.0;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;
/// Error estimate coefficients `DD1`, `DD2`, `DD3` of `radau5.f`.
const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
const DD3: f64 = -1.0 / 3.0;
/// The real eigenvalue γ of A⁻¹: 30 / (6 + 81^(1/3) − 9^(1/3)) (`U1` after
/// inversion in `radau5.f`).
const GAMMA: f64 = 3.637_834_252_744_496;
/// Real part α of the complex eigenvalues of A⁻¹ (`ALPH / CNO`).
const ALPHA: f64 = 2.681_082_873_627_752_3;
/// Imaginary part β of the complex eigenvalues of A⁻¹ (`BETA / CNO`).
const BETA: f64 = 3.050_430_199_247_410_5;
/// T, with T⁻¹ A⁻¹ T = diag(γ, [α −β; β α]) (`T11` … `T31` of `radau5.f`;
/// T32 = 1, T33 = 0), with the digits `radau5.f` prints.
#[allow(clippy::excessive_precision)]
const T: [[f64; 3]; 3] = [
    [
        9.123_239_487_089_294_279_2e-2,
        -0.141_255_295_020_954_208_43,
        -3.002_919_410_514_742_449_2e-2,
    ],
    [
        0.241_717_932_707_107_018_96,
        0.204_129_352_293_799_931_99,
        0.382_942_112_757_261_937_79,
    ],
    [0.966_048_182_615_092_936_19, 1.0, 0.0],
];
/// T⁻¹ (`TI11` … `TI33` of `radau5.f`), with the digits it prints.
#[allow(clippy::excessive_precision)]
const TI: [[f64; 3]; 3] = [
    [
        4.325_579_890_063_155_351_0,
        0.339_199_251_815_809_869_54,
        0.541_770_539_935_874_871_19,
    ],
    [
        -4.178_718_591_551_904_727_3,
        -0.327_682_820_761_062_387_08,
        0.476_623_554_500_550_451_96,
    ],
    [
        -0.502_872_634_945_786_875_95,
        2.571_926_949_855_605_429_2,
        -0.596_039_204_828_224_924_97,
    ],
];

/// Maximum Newton iterations per step (`NIT`).
pub const MAX_NEWTON: u32 = 7;
/// Safety factor of the step-size prediction (`SAFE`).
const SAFETY: f64 = 0.9;
/// Smallest step ratio h_new/h is 1/`FAC_L` (`FACL`).
const FAC_L: f64 = 5.0;
/// Largest step ratio h_new/h is 1/`FAC_R` (`FACR`).
const FAC_R: f64 = 1.0 / 8.0;
/// The Jacobian is re-used after a step whose Newton rate θ was at most this (`THET`).
const THET: f64 = 0.001;
/// The LU is kept when h_new/h is in [`QUOT1`, `QUOT2`].
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// Default initial step, s (`radau5.f`'s `H = 1e-6` when none is given).
pub const DEFAULT_INITIAL_STEP: f64 = 1e-6;
/// Relative step of the central differences of the input in the Jacobian:
/// ε^(1/3), the step that balances truncation and round-off.
pub const INPUT_RELATIVE_STEP: f64 = 6.055_454_452_393_343e-6;
/// Unit round-off (`UROUND`).
const UROUND: f64 = f64::EPSILON;

/// Settings of the Radau IIA integrator, validated by [`Radau5::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radau5 {
    rtol: f64,
    atol: f64,
    initial_step: Option<f64>,
    max_step: Option<f64>,
}

impl Radau5 {
    /// Radau IIA with relative tolerance `rtol` (at least 10 ε, finite) and
    /// absolute tolerance `atol` (finite, ≥ 0), the default initial step and
    /// no step limit.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, SimError> {
        if !(rtol.is_finite() && rtol >= 10.0 * f64::EPSILON) {
            return Err(SimError::invalid(
                "rtol",
                format!(
                    "must be finite and at least {:e}, got {rtol}",
                    10.0 * f64::EPSILON
                ),
            ));
        }
        if !(atol.is_finite() && atol >= 0.0) {
            return Err(SimError::invalid(
                "atol",
                format!("must be finite and non-negative, got {atol}"),
            ));
        }
        Ok(Radau5 {
            rtol,
            atol,
            initial_step: None,
            max_step: None,
        })
    }

    /// The first step (positive, finite); default [`DEFAULT_INITIAL_STEP`].
    pub fn initial_step(mut self, h0: f64) -> Result<Self, SimError> {
        self.initial_step = Some(positive("initial_step", h0)?);
        Ok(self)
    }

    /// The largest step (positive, finite); default the whole time span.
    pub fn max_step(mut self, h_max: f64) -> Result<Self, SimError> {
        self.max_step = Some(positive("max_step", h_max)?);
        Ok(self)
    }

    /// Relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// Absolute tolerance.
    pub fn atol(&self) -> f64 {
        self.atol
    }

    /// The settings of `Method::Radau5`, validated as [`Radau5::new`],
    /// [`Radau5::initial_step`] and [`Radau5::max_step`] do.
    pub(crate) fn from_method(
        rtol: f64,
        atol: f64,
        initial_step: Option<f64>,
        max_step: Option<f64>,
    ) -> Result<Self, SimError> {
        let mut radau = Radau5::new(rtol, atol)?;
        if let Some(h0) = initial_step {
            radau = radau.initial_step(h0)?;
        }
        if let Some(h_max) = max_step {
            radau = radau.max_step(h_max)?;
        }
        Ok(radau)
    }

    /// The settings for a run over `[t0, t_end]`.
    pub(crate) fn options(&self, t0: f64, t_end: f64) -> Options {
        let rtol = 0.1 * self.rtol.powf(2.0 / 3.0);
        let atol = rtol * self.atol / self.rtol;
        Options {
            rtol,
            atol,
            initial_step: self.initial_step.unwrap_or(DEFAULT_INITIAL_STEP),
            max_step: self.max_step.unwrap_or(t_end - t0),
            newton_tolerance: (10.0 * UROUND / rtol).max(0.03f64.min(rtol.sqrt())),
        }
    }
}

fn positive(option: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(
            option,
            format!("must be positive and finite, got {value}"),
        ))
    }
}

/// Settings of one run, tolerances already transformed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Options {
    rtol: f64,
    atol: f64,
    initial_step: f64,
    max_step: f64,
    newton_tolerance: f64,
}

impl Options {
    /// Σ (x_i / (atol + rtol |y_i|))², over the 2N + 1 components.
    fn sum_sq<const N: usize>(&self, x: &State<N>, y: &State<N>) -> f64 {
        let mut sum = 0.0;
        for (xi, yi) in x.components().zip(y.components()) {
            let scale = self.atol + self.rtol * yi.abs();
            let r = if scale > 0.0 {
                xi / scale
            } else if xi == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            sum += r * r;
        }
        sum
    }
}

/// The Jacobian blocks Jq, Jv of the first-order system.
struct Jacobian<const N: usize> {
    jq: SMatrix<f64, N, N>,
    jv: SMatrix<f64, N, N>,
}

/// The factorized iteration matrices for one step size.
struct Factors<const N: usize> {
    h: f64,
    /// s₁ = γ/h.
    s1: f64,
    /// s₂ = (α + iβ)/h.
    s2: Complex<f64>,
    jv: SMatrix<f64, N, N>,
    jv_c: SMatrix<Complex<f64>, N, N>,
    real: Lu<f64, N>,
    complex: Lu<Complex<f64>, N>,
}

/// An LU factorization with partial pivoting, P A = L U, of a small dense
/// matrix (nalgebra's `LU` needs type-level dimensions, which a generic
/// `const N` does not give).
struct Lu<T, const N: usize> {
    /// L below the diagonal (unit diagonal implied), U on and above it.
    lu: SMatrix<T, N, N>,
    /// Row `i` of P A is row `perm[i]` of A.
    perm: [usize; N],
}

impl<T, const N: usize> Lu<T, N>
where
    T: nalgebra::ComplexField<RealField = f64> + Copy,
{
    /// `None` when a pivot is zero or not finite.
    fn new(mut a: SMatrix<T, N, N>) -> Option<Self> {
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        for k in 0..N {
            let (mut p, mut best) = (k, a[(k, k)].norm1());
            for i in k + 1..N {
                let m = a[(i, k)].norm1();
                if m > best {
                    (p, best) = (i, m);
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return None;
            }
            if p != k {
                a.swap_rows(k, p);
                perm.swap(k, p);
            }
            let pivot = a[(k, k)];
            for i in k + 1..N {
                let l = a[(i, k)] / pivot;
                a[(i, k)] = l;
                for j in k + 1..N {
                    let akj = a[(k, j)];
                    a[(i, j)] -= l * akj;
                }
            }
        }
        Some(Lu { lu: a, perm })
    }

    /// x with A x = b.
    fn solve(&self, b: &SVector<T, N>) -> SVector<T, N> {
        let mut x = SVector::<T, N>::from_fn(|i, _| b[self.perm[i]]);
        for i in 0..N {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[(i, j)] * x[j];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in i + 1..N {
                s -= self.lu[(i, j)] * x[j];
            }
            x[i] = s / self.lu[(i, i)];
        }
        x
    }
}

impl<const N: usize> Factors<N> {
    /// LU of s₁² − s₁ Jv − Jq and s₂² − s₂ Jv − Jq; `None` when either is
    /// singular.
    fn new(j: &Jacobian<N>, h: f64) -> Option<Self> {
        let s1 = GAMMA / h;
        let s2 = Complex::new(ALPHA / h, BETA / h);
        let id = SMatrix::<f64, N, N>::identity();
        let e1 = id * (s1 * s1) - j.jv * s1 - j.jq;
        let to_c = |m: &SMatrix<f64, N, N>| m.map(|x| Complex::new(x, 0.0));
        let jv_c = to_c(&j.jv);
        let e2 = to_c(&id) * (s2 * s2) - jv_c * s2 - to_c(&j.jq);
        Some(Factors {
            h,
            s1,
            s2,
            jv: j.jv,
            jv_c,
            real: Lu::new(e1)?,
            complex: Lu::new(e2)?,
        })
    }

    /// x with (s₁ − J) x = r.
    fn solve_real(&self, r: &State<N>) -> Option<State<N>> {
        let s = self.s1;
        let b = r.v + r.q * s - self.jv * r.q;
        let q = self.real.solve(&b);
        finite(q.as_slice())?;
        Some(State {
            q,
            v: q * s - r.q,
            w: r.w / s,
        })
    }

    /// x₂ + i x₃ with (s₂ − J)(x₂ + i x₃) = r₂ + i r₃.
    fn solve_complex(&self, r2: &State<N>, r3: &State<N>) -> Option<(State<N>, State<N>)> {
        let s = self.s2;
        let c = |a: &SVector<f64, N>, b: &SVector<f64, N>| {
            SVector::<Complex<f64>, N>::from_fn(|i, _| Complex::new(a[i], b[i]))
        };
        let rq = c(&r2.q, &r3.q);
        let rv = c(&r2.v, &r3.v);
        let b = rv + rq * s - self.jv_c * rq;
        let q = self.complex.solve(&b);
        finite(q.as_slice())?;
        let v = q * s - rq;
        let w = Complex::new(r2.w, r3.w) / s;
        Some((
            State {
                q: q.map(|z| z.re),
                v: v.map(|z| z.re),
                w: w.re,
            },
            State {
                q: q.map(|z| z.im),
                v: v.map(|z| z.im),
                w: w.im,
            },
        ))
    }
}

/// `Some` when every entry is finite.
fn finite<T: nalgebra::ComplexField<RealField = f64> + Copy>(xs: &[T]) -> Option<()> {
    xs.iter().all(|x| x.is_finite()).then_some(())
}

/// Σ_j m[i][j] x_j for the three stage vectors.
fn transform<const N: usize>(m: &[[f64; 3]; 3], x: &[State<N>; 3]) -> [State<N>; 3] {
    std::array::from_fn(|i| m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2])
}

/// The collocation polynomial of an accepted step, `CONT` of `radau5.f`:
/// u(s) = y_new + s (d₁ + (s − c₂ + 1)(d₂ + (s − c₁ + 1) d₃)), s = (t − t_new)/h.
#[derive(Clone, Copy)]
struct Dense<const N: usize> {
    y_new: State<N>,
    d: [State<N>; 3],
    h: f64,
}

impl<const N: usize> Dense<N> {
    fn new(y: &State<N>, z: &[State<N>; 3], h: f64) -> Self {
        let d1 = (1.0 / C2M1) * (z[1] - z[2]);
        let ak = (1.0 / C1MC2) * (z[0] - z[1]);
        let acont3 = (1.0 / C2) * (ak - (1.0 / C1) * z[0]);
        let d2 = (1.0 / C1M1) * (ak - d1);
        let d3 = d2 - acont3;
        Dense {
            y_new: *y + z[2],
            d: [d1, d2, d3],
            h,
        }
    }

    /// u at s = (t − t_new)/h ∈ [−1, 0].
    fn at(&self, s: f64) -> State<N> {
        let [d1, d2, d3] = self.d;
        self.y_new + s * (d1 + (s - C2M1) * (d2 + (s - C1M1) * d3))
    }
}

/// Why a Newton iteration gave up, and by how much to cut the step.
struct NewtonFailure {
    factor: f64,
    iterations: u32,
    increment: f64,
}

/// The Radau IIA integrator between steps: settings, step proposal, the
/// Jacobian and factorizations kept while they serve, the collocation
/// polynomial of the last accepted step (its dense output and the Newton
/// iteration's starting values) and the step controller's memory.
pub(crate) struct Radau5State<const N: usize> {
    options: Options,
    h: f64,
    /// f(t, y) at the current step start, `None` when it must be evaluated.
    f0: Option<State<N>>,
    jacobian: Option<Jacobian<N>>,
    /// Whether `jacobian` was evaluated at the current (t, y).
    jacobian_current: bool,
    factors: Option<Factors<N>>,
    /// No step accepted since t0 or the last switch time.
    first: bool,
    /// The state was replaced since the last step: no extrapolation.
    replaced: bool,
    reject: bool,
    previous: Option<Dense<N>>,
    /// (h, err) of the last accepted step, for Gustafsson's controller.
    accepted: Option<(f64, f64)>,
    faccon: f64,
    last_failure: Option<NewtonFailure>,
}

impl<const N: usize> Radau5State<N> {
    pub fn new(options: Options, _y0: &State<N>) -> Self {
        Radau5State {
            options,
            h: options.initial_step.min(options.max_step),
            f0: None,
            jacobian: None,
            jacobian_current: false,
            factors: None,
            first: true,
            replaced: false,
            reject: false,
            previous: None,
            accepted: None,
            faccon: 1.0,
            last_failure: None,
        }
    }

    /// [`Radau5State::new`] on the heap, built out of line, so the frames of
    /// a run with another method hold none of its N × N matrices.
    #[inline(never)]
    pub fn boxed(options: Options, y0: &State<N>) -> Box<Self> {
        Box::new(Self::new(options, y0))
    }

    /// The state was replaced or a step cut short: f(t, y) is evaluated
    /// anew and the next Newton iteration starts from zero. The Jacobian is
    /// kept (the iteration only needs an approximation; it is re-evaluated
    /// when the iteration fails), so a small correction after every step
    /// does not cost a Jacobian each.
    pub fn forget(&mut self) {
        self.f0 = None;
        self.replaced = true;
        self.jacobian_current = false;
    }

    /// The solution at the end of the last accepted step.
    pub fn y_new(&self) -> Option<&State<N>> {
        self.previous.as_ref().map(|d| &d.y_new)
    }

    /// The collocation polynomial of the last accepted step `span` at `t`.
    pub fn interpolate(&self, span: &Span, t: f64) -> Option<State<N>> {
        self.previous
            .as_ref()
            .map(|dense| dense.at((t - span.t_new) / span.h()))
    }

    /// One accepted step from (t, y), after as many rejected attempts as the
    /// error test and the Newton iteration need. Never inlined: its N × N
    /// temporaries stay out of the stepper's frame, which every method shares.
    #[inline(never)]
    pub fn step<S, I, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, I>,
        t: f64,
        y: &State<N>,
        start_is_switch: bool,
    ) -> Result<Span, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
    {
        let options = self.options;
        let start_input = if start_is_switch {
            super::next_up(t)
        } else {
            t
        };
        let f0 = match self.f0 {
            Some(f0) => f0,
            None => *self.f0.insert(run.rhs.eval(t, start_input, y)?),
        };
        let mut h = self.h;
        loop {
            run.check_budget(t, y)?;
            h = h.min(options.max_step);
            if h < run.min_step(t) || !h.is_finite() {
                self.h = h;
                return Err(match &self.last_failure {
                    Some(f) => SimError::ImplicitNotConverged {
                        t,
                        h,
                        state: y.state_vec(),
                        iterations: f.iterations,
                        increment: f.increment,
                        tolerance: options.newton_tolerance,
                    },
                    None => SimError::StepSizeTooSmall {
                        t,
                        h,
                        min_step: run.min_step(t),
                        state: y.state_vec(),
                    },
                });
            }
            let (span, lands) = run.landing(t, h, start_is_switch);
            let h_step = span.h();
            if self.jacobian.is_none() {
                self.jacobian = Some(first_order_jacobian(run, &span, y, &f0)?);
                run.rhs.stats.jacobians += 1;
                self.jacobian_current = true;
                self.factors = None;
            }
            let Some(jac) = self.jacobian.as_ref() else {
                unreachable!("the Jacobian was just set")
            };
            if self.factors.as_ref().is_none_or(|f| f.h != h_step) {
                run.rhs.stats.lu_decompositions += 1;
                self.factors = Factors::new(jac, h_step);
            }
            let extrapolate = !(self.first || self.replaced);
            let newton = match self.factors.as_ref() {
                Some(fs) => newton(
                    run,
                    &options,
                    &span,
                    y,
                    fs,
                    if extrapolate {
                        self.previous.as_ref()
                    } else {
                        None
                    },
                    &mut self.faccon,
                )?,
                None => Err(NewtonFailure {
                    factor: 0.5,
                    iterations: 0,
                    increment: f64::INFINITY,
                }),
            };
            let (z, iterations, theta) = match newton {
                Ok(done) => done,
                Err(failure) => {
                    run.rhs.stats.rejected_steps += 1;
                    h = failure.factor * h_step;
                    self.last_failure = Some(failure);
                    self.reject = true;
                    if !self.jacobian_current {
                        self.jacobian = None;
                    }
                    continue;
                }
            };
            let Some(fs) = self.factors.as_ref() else {
                unreachable!("Newton converged with these factors")
            };
            let err = error_estimate(
                run,
                &options,
                &span,
                y,
                &f0,
                &z,
                fs,
                self.first || self.reject,
            )?;
            let fac = SAFETY.min(
                SAFETY * f64::from(1 + 2 * MAX_NEWTON) / f64::from(iterations + 2 * MAX_NEWTON),
            );
            let mut quot = FAC_R.max(FAC_L.min(err.powf(0.25) / fac));
            let mut h_new = h_step / quot;
            if err < 1.0 {
                if let Some((h_acc, err_acc)) = self.accepted {
                    let facgus = (h_acc / h_step * (err * err / err_acc).powf(0.25) / SAFETY)
                        .clamp(FAC_R, FAC_L);
                    quot = quot.max(facgus);
                    h_new = h_step / quot;
                }
                self.accepted = Some((h_step, err.max(1e-2)));
                let dense = Dense::new(y, &z, h_step);
                if !dense.y_new.is_finite() {
                    self.h = h;
                    return Err(SimError::NonFiniteState {
                        t: span.t_new,
                        state: dense.y_new.state_vec(),
                        work: dense.y_new.w,
                    });
                }
                run.rhs.stats.steps += 1;
                self.last_failure = None;
                self.jacobian_current = false;
                self.replaced = false;
                if span.end_is_switch {
                    self.first = true;
                    self.accepted = None;
                    self.jacobian = None;
                } else {
                    self.first = false;
                    if theta > THET {
                        self.jacobian = None;
                    }
                }
                self.previous = Some(dense);
                // f(t_new, y_new), evaluated at the next step's start.
                self.f0 = None;
                h_new = h_new.min(options.max_step);
                if self.reject {
                    h_new = h_new.min(h_step);
                }
                self.reject = false;
                h_new = keep_uncut_proposal(lands, h_step, h, h_new);
                let ratio = h_new / h_step;
                if self.jacobian.is_some() && (QUOT1..=QUOT2).contains(&ratio) {
                    // Keep the step and the LU (`radau5.f`, label 30).
                    h_new = h_step;
                }
                self.h = h_new;
                return Ok(span);
            }
            run.rhs.stats.rejected_steps += 1;
            self.reject = true;
            self.last_failure = None;
            h = if self.first { 0.1 * h_step } else { h_new };
            if !self.jacobian_current {
                self.jacobian = None;
            }
        }
    }
}

/// Jq, Jv at the step start, from [`System::jacobians`] and q̈ = f0.v.
fn first_order_jacobian<S, I, const N: usize, const M: usize>(
    run: &Run<'_, S, I>,
    span: &Span,
    y: &State<N>,
    f0: &State<N>,
) -> Result<Jacobian<N>, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let system = run.rhs.system;
    let t = span.t;
    let u = run.rhs.input.input(span.input_at_start(), &y.q, &y.v);
    let mass = system.mass_matrix(t, &y.q);
    let j = system.jacobians(t, &y.q, &y.v, &u);
    let fail = |source| SimError::MassMatrix {
        t,
        state: y.state_vec(),
        stage: Box::new(super::error::FailedStage {
            t,
            state: y.state_vec(),
        }),
        source,
    };
    let t_input = span.input_at_start();
    let input = |q: &SVector<f64, N>, v: &SVector<f64, N>| run.rhs.input.input(t_input, q, v);
    let mut stiffness = j.forcing_q;
    let mut damping = j.forcing_v;
    for k in 0..N {
        let col = stiffness.column(k) - j.mass_q[k] * f0.v;
        stiffness.set_column(k, &col);
        if M == 0 {
            continue;
        }
        let (mut qp, mut qm) = (y.q, y.q);
        let dq = INPUT_RELATIVE_STEP * y.q[k].abs().max(1.0);
        qp[k] += dq;
        qm[k] -= dq;
        let du = (input(&qp, &y.v) - input(&qm, &y.v)) / (qp[k] - qm[k]);
        if du.iter().all(|x| x.is_finite()) {
            let col = stiffness.column(k) + j.forcing_u * du;
            stiffness.set_column(k, &col);
        }
        let (mut vp, mut vm) = (y.v, y.v);
        let dv = INPUT_RELATIVE_STEP * y.v[k].abs().max(1.0);
        vp[k] += dv;
        vm[k] -= dv;
        let du = (input(&y.q, &vp) - input(&y.q, &vm)) / (vp[k] - vm[k]);
        if du.iter().all(|x| x.is_finite()) {
            let col = damping.column(k) + j.forcing_u * du;
            damping.set_column(k, &col);
        }
    }
    let chol =
        nalgebra::Cholesky::new(mass).ok_or_else(|| fail(MassMatrixError::NotPositiveDefinite))?;
    let jq = chol.solve(&stiffness);
    let jv = chol.solve(&damping);
    if jq.iter().chain(jv.iter()).all(|x| x.is_finite()) {
        Ok(Jacobian { jq, jv })
    } else {
        Err(fail(MassMatrixError::NonFinite))
    }
}

/// The simplified Newton iteration of one step: the converged stage
/// increments Z_i = Y_i − y, the iterations used and the last rate θ; or how
/// to cut the step.
#[allow(clippy::type_complexity)]
fn newton<S, I, const N: usize, const M: usize>(
    run: &mut Run<'_, S, I>,
    options: &Options,
    span: &Span,
    y: &State<N>,
    fs: &Factors<N>,
    previous: Option<&Dense<N>>,
    faccon: &mut f64,
) -> Result<Result<([State<N>; 3], u32, f64), NewtonFailure>, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let h = span.h();
    let zero = State {
        q: SVector::zeros(),
        v: SVector::zeros(),
        w: 0.0,
    };
    let mut z = match previous {
        Some(p) => {
            // Extrapolate the last collocation polynomial: s = c_i h / h_old.
            let c3q = h / p.h;
            [C1 * c3q, C2 * c3q, c3q].map(|s| p.at(s) - p.y_new)
        }
        None => [zero; 3],
    };
    let mut w = transform(&TI, &z);
    *faccon = faccon.max(UROUND).powf(0.8);
    let mut theta = THET;
    let mut theta_q_old = 1.0;
    let mut dyno_old = 1.0;
    let n3 = (3 * (2 * N + 1)) as f64;
    let (t1, t2) = (span.t + C1 * h, span.t + C2 * h);
    let mut iterations = 0u32;
    loop {
        if iterations >= MAX_NEWTON {
            return Ok(Err(NewtonFailure {
                factor: 0.5,
                iterations,
                increment: dyno_old,
            }));
        }
        let stage = |r: Result<State<N>, SimError>| match r {
            Ok(f) => Ok(Some(f)),
            Err(SimError::NonFiniteState { .. }) => Ok(None),
            Err(e) => Err(e),
        };
        let f1 = stage(run.rhs.eval(t1, t1, &(*y + z[0])))?;
        let f2 = stage(run.rhs.eval(t2, t2, &(*y + z[1])))?;
        let f3 = stage(run.rhs.eval(span.t_new, span.input_at_end(), &(*y + z[2])))?;
        run.rhs.stats.implicit_iterations += 1;
        iterations += 1;
        let (Some(f1), Some(f2), Some(f3)) = (f1, f2, f3) else {
            return Ok(Err(NewtonFailure {
                factor: 0.5,
                iterations,
                increment: f64::INFINITY,
            }));
        };
        let g = transform(&TI, &[f1, f2, f3]);
        let r1 = g[0] - fs.s1 * w[0];
        let r2 = g[1] - (fs.s2.re * w[1] - fs.s2.im * w[2]);
        let r3 = g[2] - (fs.s2.im * w[1] + fs.s2.re * w[2]);
        let solved = fs
            .solve_real(&r1)
            .and_then(|d1| fs.solve_complex(&r2, &r3).map(|(d2, d3)| [d1, d2, d3]));
        let Some(dw) = solved else {
            return Ok(Err(NewtonFailure {
                factor: 0.5,
                iterations,
                increment: f64::INFINITY,
            }));
        };
        let dyno = (dw.iter().map(|d| options.sum_sq(d, y)).sum::<f64>() / n3).sqrt();
        if !dyno.is_finite() {
            return Ok(Err(NewtonFailure {
                factor: 0.5,
                iterations,
                increment: dyno,
            }));
        }
        if iterations > 1 && iterations < MAX_NEWTON {
            let thq = dyno / dyno_old;
            theta = if iterations == 2 {
                thq
            } else {
                (thq * theta_q_old).sqrt()
            };
            theta_q_old = thq;
            if theta < 0.99 {
                *faccon = theta / (1.0 - theta);
                let left = f64::from(MAX_NEWTON - 1 - iterations);
                let dyth = *faccon * dyno * theta.powf(left) / options.newton_tolerance;
                if dyth >= 1.0 {
                    // The predicted error after the remaining iterations is
                    // too large: cut the step (`radau5.f`, `QNEWT`).
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    return Ok(Err(NewtonFailure {
                        factor: 0.8 * qnewt.powf(-1.0 / (4.0 + left)),
                        iterations,
                        increment: dyno,
                    }));
                }
            } else {
                return Ok(Err(NewtonFailure {
                    factor: 0.5,
                    iterations,
                    increment: dyno,
                }));
            }
        }
        dyno_old = dyno.max(UROUND);
        for (wi, di) in w.iter_mut().zip(&dw) {
            *wi += *di;
        }
        z = transform(&T, &w);
        if *faccon * dyno <= options.newton_tolerance {
            return Ok(Ok((z, iterations, theta)));
        }
    }
}

/// The scaled error of the step (`ESTRAD`), at least 1e-10.
#[allow(clippy::too_many_arguments)]
fn error_estimate<S, I, const N: usize, const M: usize>(
    run: &mut Run<'_, S, I>,
    options: &Options,
    span: &Span,
    y: &State<N>,
    f0: &State<N>,
    z: &[State<N>; 3],
    fs: &Factors<N>,
    refine: bool,
) -> Result<f64, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let h = span.h();
    let n = (2 * N + 1) as f64;
    let f2 = (DD1 / h) * z[0] + (DD2 / h) * z[1] + (DD3 / h) * z[2];
    let norm = |e: Option<State<N>>| match e {
        Some(e) => {
            let err = (options.sum_sq(&e, y) / n).sqrt();
            if err.is_nan() {
                f64::INFINITY
            } else {
                err.max(1e-10)
            }
        }
        None => f64::INFINITY,
    };
    let e = fs.solve_real(&(*f0 + f2));
    let err = norm(e);
    if err < 1.0 || !refine {
        return Ok(err);
    }
    let Some(e) = e else { return Ok(err) };
    match run.rhs.eval(span.t, span.input_at_start(), &(*y + e)) {
        Ok(f1) => Ok(norm(fs.solve_real(&(f1 + f2)))),
        Err(SimError::NonFiniteState { .. }) => Ok(err),
        Err(error) => Err(error),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// The Radau IIA matrix A (Hairer & Wanner II, Table IV.5.6).
    fn radau_a() -> Matrix3<f64> {
        let s6 = 6f64.sqrt();
        Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        )
    }

    fn m3(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| m[i][j])
    }

    #[test]
    fn constants_match_their_closed_forms() {
        let s6 = 6f64.sqrt();
        assert_eq!(SQ6, s6);
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        let u1 = (6.0 + c81 - c9) / 30.0;
        let (al, be) = ((12.0 - c81 + c9) / 60.0, (c81 + c9) * 3f64.sqrt() / 60.0);
        let cno = al * al + be * be;
        assert!((GAMMA - 1.0 / u1).abs() < 1e-15 * GAMMA);
        assert!((ALPHA - al / cno).abs() < 1e-15 * ALPHA);
        assert!((BETA - be / cno).abs() < 1e-15 * BETA);
    }

    /// T⁻¹ is the inverse of T and diagonalizes A⁻¹ to diag(γ, [α −β; β α]).
    #[test]
    fn transformation_block_diagonalizes_a_inverse() {
        let (t, ti) = (m3(&T), m3(&TI));
        assert!((ti * t - Matrix3::identity()).amax() < 1e-14);
        let lambda = ti * radau_a().try_inverse().unwrap() * t;
        let expected = Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        assert!((lambda - expected).amax() < 1e-12, "T⁻¹ A⁻¹ T = {lambda}");
        // The nodes are the row sums of A.
        let c = radau_a() * nalgebra::Vector3::repeat(1.0);
        assert!((c - nalgebra::Vector3::new(C1, C2, 1.0)).amax() < 1e-15);
    }

    /// f(t0) + Σ e_i z_i / h vanishes to O(h³) on polynomials of degree ≤ 3:
    /// Σ e_i c_i = −1, Σ e_i c_i² = Σ e_i c_i³ = 0.
    #[test]
    fn error_estimate_coefficients_are_exact_on_cubics() {
        let c = [C1, C2, 1.0];
        let e = [DD1, DD2, DD3];
        let moment = |k: i32| (0..3).map(|i| e[i] * c[i].powi(k)).sum::<f64>();
        assert!((moment(1) + 1.0).abs() < 1e-14);
        assert!(moment(2).abs() < 1e-14 && moment(3).abs() < 1e-14);
        assert!(moment(4).abs() > 1e-3, "not exact on quartics");
    }

    /// The collocation polynomial passes through y at s = −1 and y + Z_i at
    /// s = c_i − 1.
    #[test]
    fn dense_output_interpolates_the_stages() {
        let st = |x: f64| State::<1> {
            q: SVector::from([x]),
            v: SVector::from([2.0 * x]),
            w: -x,
        };
        let y = st(0.3);
        let z = [st(1.5), st(-0.7), st(2.25)];
        let d = Dense::new(&y, &z, 0.1);
        let close = |a: State<1>, b: State<1>| {
            a.components()
                .zip(b.components())
                .all(|(x, y)| (x - y).abs() < 1e-13)
        };
        assert!(close(d.at(-1.0), y));
        assert!(close(d.at(C1 - 1.0), y + z[0]));
        assert!(close(d.at(C2 - 1.0), y + z[1]));
        assert!(close(d.at(0.0), y + z[2]));
    }

    #[test]
    fn rejects_bad_tolerances_and_steps() {
        assert!(Radau5::new(0.0, 1e-6).is_err());
        assert!(Radau5::new(f64::NAN, 1e-6).is_err());
        assert!(Radau5::new(1e-6, -1.0).is_err());
        assert!(Radau5::new(1e-6, f64::INFINITY).is_err());
        let ok = Radau5::new(1e-6, 1e-8).unwrap();
        assert!(ok.initial_step(0.0).is_err());
        assert!(ok.max_step(f64::NAN).is_err());
        let e = Radau5::new(1e-20, 0.0).unwrap_err().to_string();
        assert!(e.contains("`rtol`"), "{e}");
    }
}
