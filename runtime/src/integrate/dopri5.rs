//! Dormand–Prince 5(4) with error control, PI step-size control and dense
//! output, after E. Hairer's Fortran code `dopri5.f` (version of 2004).
//!
//! - Tableau and error coefficients: J. R. Dormand & P. J. Prince (1980), "A
//!   family of embedded Runge–Kutta formulae", *J. Comput. Appl. Math.* 6,
//!   19–26; Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., Sect. II.5,
//!   Table 5.2; coefficients as in `dopri5.f` (`CDOPRI`).
//! - Error norm, PI ("Lund-stabilized") step-size control with β = 0.04,
//!   safety factor 0.9, step ratio limited to [0.2, 10], and the initial step
//!   (`HINIT`): Hairer, Nørsett & Wanner, Sect. II.4 and IV.2, and `dopri5.f`.
//! - Dense output of order 4 (coefficients d1…d7 by Shampine, routine
//!   `CONTD5`): Hairer, Nørsett & Wanner, Sect. II.6, and `dopri5.f`.
//!
//! Departures from `dopri5.f`: a step ending on a switch time is not FSAL (the
//! first stage of the next step is evaluated anew with the new input value);
//! a step whose stages are not finite is rejected (step ÷ 5) instead of
//! producing NaN, so a blow-up ends in [`SimError::StepSizeTooSmall`] (with
//! the time and state of the last accepted step; the stages are tested
//! through the error norm and the step's end, not at each evaluation); the
//! work W is part of the error norm; there is no stiffness detection.

use nalgebra::SVector;

use super::{Run, SimError, Span, State, keep_uncut_proposal};
use crate::{System, input::Input};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Safety factor of the step-size prediction (`SAFE` in `dopri5.f`).
const SAFETY: f64 = 0.9;
/// Smallest step ratio h_new/h (`FAC1`).
const FAC_MIN: f64 = 0.2;
/// Largest step ratio h_new/h (`FAC2`).
const FAC_MAX: f64 = 10.0;
/// PI control parameter β (`BETA`), Hairer & Wanner's recommended 0.04.
const BETA: f64 = 0.04;
/// Exponent of the current error: 1/5 − 0.75 β (`EXPO1`).
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Floor of the previous error kept for the PI controller (`FACOLD` minimum).
#[cfg(test)]
const ERR_OLD_MIN: f64 = 1e-4;
/// ln 10⁻⁴, the logarithm of the floor of the previous error kept for the
/// PI controller (`FACOLD` minimum 1e-4; the controller keeps the logarithm;
/// `ln` is not a `const fn`, a test checks the value).
const LN_ERR_OLD_MIN: f64 = -9.210_340_371_976_182;

/// Validated settings.
pub(crate) struct Options {
    pub rtol: f64,
    pub atol: f64,
    pub initial_step: Option<f64>,
    pub max_step: f64,
}

impl Options {
    /// RMS norm of the error estimate e = h·Σ eᵢkᵢ scaled by
    /// atol + rtol·max(|y|, |y_new|), e formed component by component (no
    /// temporaries). NaN when any stage is, which rejects the step.
    #[inline]
    fn error_norm<const N: usize>(&self, h: f64, s: &Stages<N>, y: &State<N>) -> f64 {
        // With atol > 0 every scale is positive (y is finite, and `max`
        // ignores a NaN y_new), so the guards of a zero scale are not
        // needed: the same quotients, without two branches per component.
        if self.atol > 0.0 {
            self.error_norm_with::<N, false>(h, s, y)
        } else {
            self.error_norm_with::<N, true>(h, s, y)
        }
    }

    #[inline(always)]
    fn error_norm_with<const N: usize, const GUARDED: bool>(
        &self,
        h: f64,
        s: &Stages<N>,
        y: &State<N>,
    ) -> f64 {
        #[inline(always)]
        fn term<const GUARDED: bool>(
            options: &Options,
            k: [f64; 6],
            h: f64,
            yi: f64,
            zi: f64,
        ) -> f64 {
            let [k1, k3, k4, k5, k6, k7] = k;
            let ei = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7);
            let scale = options.atol + options.rtol * yi.abs().max(zi.abs());
            let r = if !GUARDED || scale > 0.0 {
                ei / scale
            } else if ei == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            r * r
        }
        let k = &s.k;
        let z = &s.y_new;
        let mut sum = 0.0;
        for i in 0..N {
            let c = [
                k[0].q[i], k[2].q[i], k[3].q[i], k[4].q[i], k[5].q[i], k[6].q[i],
            ];
            sum += term::<GUARDED>(self, c, h, y.q[i], z.q[i]);
        }
        for i in 0..N {
            let c = [
                k[0].v[i], k[2].v[i], k[3].v[i], k[4].v[i], k[5].v[i], k[6].v[i],
            ];
            sum += term::<GUARDED>(self, c, h, y.v[i], z.v[i]);
        }
        let c = [k[0].w, k[2].w, k[3].w, k[4].w, k[5].w, k[6].w];
        sum += term::<GUARDED>(self, c, h, y.w, z.w);
        (sum / (2 * N + 1) as f64).sqrt()
    }
}

/// The stages of the attempted step, kept in place from step to step (the
/// first is the last of the previous step when FSAL).
struct Stages<const N: usize> {
    /// The 5th-order solution at the step end.
    y_new: State<N>,
    /// k₁ … k₇.
    k: [State<N>; 7],
}

/// Where the first stage of the next step comes from.
#[derive(Clone, Copy, PartialEq, Eq)]
enum First {
    /// k₇ of the last step (first same as last).
    Fsal,
    /// Evaluated anew: at the start, after a switch time, after the state
    /// was replaced.
    Evaluate,
}

/// The Dormand–Prince integrator between steps: settings, step proposal,
/// the stages of the last accepted step (its dense output) and the PI
/// controller's memory.
pub(crate) struct Dopri5<const N: usize> {
    options: Options,
    /// The next step's proposal; `None` before the first step.
    h: Option<f64>,
    st: Stages<N>,
    first: First,
    /// ln max(err_old, 10⁻⁴): the PI controller's memory, kept
    /// as its logarithm (see [`Dopri5::step`]).
    ln_err_old: f64,
    last_rejected: bool,
    /// `RCONT` of the last accepted step, once computed.
    dense: Option<[State<N>; 5]>,
}

impl<const N: usize> Dopri5<N> {
    pub fn new(options: Options, y0: &State<N>) -> Self {
        Dopri5 {
            options,
            h: None,
            st: Stages {
                y_new: *y0,
                k: [*y0; 7],
            },
            first: First::Evaluate,
            ln_err_old: LN_ERR_OLD_MIN,
            last_rejected: false,
            dense: None,
        }
    }

    /// The state was replaced or a step cut short: the first stage of the
    /// next step is evaluated anew.
    pub fn forget(&mut self) {
        self.first = First::Evaluate;
    }

    /// The 5th-order solution at the end of the last accepted step.
    pub fn y_new(&self) -> &State<N> {
        &self.st.y_new
    }

    /// One accepted step from (t, y), after as many rejected attempts as
    /// the error control needs. Always inlined into the stepper's loop
    /// (the only caller, once per system): the step's `Result` and the
    /// stepper's state then stay out of memory, 2.6 % of the brick-rod's
    /// 20 s run in instructions (`BENCHMARKS.md`).
    #[inline(always)]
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
        let options = &self.options;
        let st = &mut self.st;
        let start = Span {
            t,
            t_new: t,
            start_is_switch,
            end_is_switch: false,
        };
        // The input of every stage of every attempt, when it is constant
        // between switch times (the attempts differ only in their end).
        let u = run.rhs.step_input(t, start.input_at_start(), y)?;
        match self.first {
            First::Fsal => st.k[0] = st.k[6],
            First::Evaluate => {
                if !y.is_finite() {
                    return Err(super::non_finite_state(t, y));
                }
                let (input_time, k0) = (start.input_at_start(), &mut st.k[0]);
                run.rhs
                    .stage_into::<N, M, false>(t, input_time, u.as_ref(), y, k0)?;
            }
        }
        self.first = First::Fsal;
        let mut h = match (self.h, options.initial_step) {
            (Some(h), _) | (None, Some(h)) => h,
            (None, None) => initial_step(run, options, t, y, &st.k[0], start_is_switch)?,
        };
        loop {
            run.check_budget(t, y)?;
            h = h.min(options.max_step);
            if h < run.min_step(t) || !h.is_finite() {
                self.h = Some(h);
                return Err(SimError::StepSizeTooSmall {
                    t,
                    h,
                    min_step: run.min_step(t),
                    state: y.state_vec(),
                });
            }
            let (span, lands) = run.landing(t, h, start_is_switch);
            let h_step = span.h();
            // The stages through the deferred right-hand side (no test of
            // q̈ per evaluation; see below); when the error norm is not
            // finite and the system defers its test, once more through the
            // tested one, which reports what failed, or gives the same
            // values (then the same norm). So too when a later stage's
            // input, evaluated on the state an untested failure made NaN,
            // reports that state: the tested stages stop at the failure.
            let err = match stages::<S, I, N, M, true>(run, options, &span, u.as_ref(), y, st) {
                Ok(err) if S::DEFERS_TEST && !err.is_finite() => {
                    stages_tested(run, options, &span, u.as_ref(), y, st)
                }
                Err(SimError::NonFiniteState { .. }) if S::DEFERS_TEST => {
                    stages_tested(run, options, &span, u.as_ref(), y, st)
                }
                other => other,
            };
            let err = match err {
                Ok(err) => err,
                // Non-finite stages: reject and shrink, like a huge error.
                Err(SimError::NonFiniteState { .. }) => f64::INFINITY,
                Err(e) => return Err(e),
            };
            // The stages are not tested one by one as they are evaluated
            // (neither their states nor, with a deferred right-hand side,
            // their q̈): a non-finite k₁, k₃ … k₇ makes the error norm NaN or
            // infinite (the tested stages again, then a rejection, step ÷ 5,
            // or the solve's error), and so does a non-finite k₂, which is not
            // in the norm: its q̈ enters k₃'s first half, k₃.q = y₃.v =
            // y.v + h(a₃₁k₁.v + a₃₂k₂.v) with a₃₂ ≠ 0, and k₂.q = y₂.v is
            // finite with y and k₁ (overflow aside, as below); k₂'s power is
            // read by nothing (b₂ = 0, the dense output has no k₂ and the
            // stage states carry no W). y_new is tested below. Every stage
            // state is a finite combination of y and those, so none of an
            // accepted step was non-finite (overflow aside, which the norm
            // sees too).
            let err = if err.is_nan() { f64::INFINITY } else { err };
            // The controller's powers through one logarithm and one
            // exponential per step: err^EXPO1 / err_old^β is
            // exp(EXPO1 ln err − β ln err_old), with ln err_old kept from the
            // last accepted step, where dopri5.f calls `**` twice (two `pow`,
            // about 125 instructions each in glibc, against about 100 for
            // this `ln` and `exp` together). The factor differs from the two
            // powers' by a few ulps (the exponent's rounding, at most
            // |EXPO1 ln err| ≈ 10 times ε): a step-size proposal, which the
            // error test then accepts or rejects as before. err = 0 gives
            // exp(−∞) = 0, as 0^EXPO1 does; err = ∞ gives ∞.
            let ln_err = err.ln();
            if err <= 1.0 && st.y_new.is_finite() {
                // PI step-size control (Gustafsson), as in dopri5.f.
                let fac = ((EXPO1 * ln_err - BETA * self.ln_err_old).exp() / SAFETY)
                    .clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = h_step / fac;
                // ln is increasing: ln max(err, ERR_OLD_MIN).
                self.ln_err_old = ln_err.max(LN_ERR_OLD_MIN);
                if self.last_rejected {
                    h_new = h_new.min(h_step);
                }
                h_new = keep_uncut_proposal(lands, h_step, h, h_new);
                self.last_rejected = false;
                run.rhs.stats.steps += 1;
                if span.end_is_switch {
                    // Not FSAL: the input changes at the switch time.
                    self.first = First::Evaluate;
                }
                self.h = Some(h_new);
                self.dense = None;
                return Ok(span);
            }
            run.rhs.stats.rejected_steps += 1;
            let fac11 = (EXPO1 * ln_err).exp();
            h = h_step / (1.0 / FAC_MIN).min(fac11 / SAFETY);
            self.last_rejected = true;
        }
    }

    /// The dense output of the last accepted step `span` (which started at
    /// `y`) at `t`, as `dopri5.f`'s `CONTD5`.
    pub fn interpolate(&mut self, span: &Span, y: &State<N>, t: f64) -> State<N> {
        // Borrowed, not copied: the coefficients are 5 states.
        let r = self
            .dense
            .get_or_insert_with(|| dense_coefficients(span.h(), y, &self.st));
        let theta = (t - span.t) / span.h();
        let theta1 = 1.0 - theta;
        // r₀ + θ(r₁ + θ₁(r₂ + θ(r₃ + θ₁r₄))) component by component, the
        // operations of the `State` operator expression without its
        // temporaries (the same bits).
        let at =
            |c: [f64; 5]| c[0] + theta * (c[1] + theta1 * (c[2] + theta * (c[3] + theta1 * c[4])));
        State {
            q: SVector::from_fn(|i, _| at([r[0].q[i], r[1].q[i], r[2].q[i], r[3].q[i], r[4].q[i]])),
            v: SVector::from_fn(|i, _| at([r[0].v[i], r[1].v[i], r[2].v[i], r[3].v[i], r[4].v[i]])),
            w: at([r[0].w, r[1].w, r[2].w, r[3].w, r[4].w]),
        }
    }
}

/// Stages 2 to 7 and the 5th-order solution, into `st` (whose `k[0]` is k₁),
/// with the input `u` when it is the step's (see [`Rhs::step_input`]), and
/// the step's error norm.
///
/// Each stage is stored into `st` as it is computed but read from a local:
/// the next stage states and the error norm are formed from values in
/// registers (or their spill slots, reloaded as they were spilled), never
/// from the stores just made. Read back from `st`, the vectorized loads of
/// the stage sums straddle the narrower stores of the stage just written
/// (the pair (q₂, v₀) of the brick-rod's state, say), and a load that
/// straddles two stores waits for them to reach the cache instead of being
/// forwarded: about 12 % of the brick-rod's 20 s run in time, measured
/// (`BENCHMARKS.md`).
///
/// With `DEFERRED`, through [`Rhs::stage_deferred`]: a failed solve gives
/// a stage with a value that is not finite, so a norm that is not finite;
/// [`Dopri5::step`] then evaluates the stages again without it.
///
/// [`Rhs::step_input`]: super::Rhs::step_input
/// [`Rhs::stage_deferred`]: super::Rhs::stage_deferred
#[inline]
fn stages<S, I, const N: usize, const M: usize, const DEFERRED: bool>(
    run: &mut Run<'_, S, I>,
    options: &Options,
    span: &Span,
    u: Option<&SVector<f64, M>>,
    y: &State<N>,
    st: &mut Stages<N>,
) -> Result<f64, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let (t, h) = (span.t, span.h());
    let rhs = &mut run.rhs;
    // A macro, not a closure: LLVM left the closure out of line.
    macro_rules! stage {
        ($t:expr, $t_input:expr, $y:expr) => {
            if DEFERRED {
                rhs.stage_deferred($t, $t_input, u, $y)
            } else {
                rhs.stage($t, $t_input, u, $y)
            }
        };
    }
    let k1 = st.k[0];
    let y2 = y.combine_stage(h * A21, &[1.0], [&k1]);
    let k2 = stage!(t + C2 * h, t + C2 * h, &y2)?;
    st.k[1] = k2;
    let y3 = y.combine_stage(h, &[A31, A32], [&k1, &k2]);
    let k3 = stage!(t + C3 * h, t + C3 * h, &y3)?;
    st.k[2] = k3;
    let y4 = y.combine_stage(h, &[A41, A42, A43], [&k1, &k2, &k3]);
    let k4 = stage!(t + C4 * h, t + C4 * h, &y4)?;
    st.k[3] = k4;
    let y5 = y.combine_stage(h, &[A51, A52, A53, A54], [&k1, &k2, &k3, &k4]);
    let k5 = stage!(t + C5 * h, t + C5 * h, &y5)?;
    st.k[4] = k5;
    let y6 = y.combine_stage(h, &[A61, A62, A63, A64, A65], [&k1, &k2, &k3, &k4, &k5]);
    let k6 = stage!(span.t_new, span.input_at_end(), &y6)?;
    st.k[5] = k6;
    let y_new = y.combine(h, &[A71, A73, A74, A75, A76], [&k1, &k3, &k4, &k5, &k6]);
    st.y_new = y_new;
    let k7 = stage!(span.t_new, span.input_at_end(), &y_new)?;
    st.k[6] = k7;
    let local = Stages {
        y_new,
        k: [k1, k2, k3, k4, k5, k6, k7],
    };
    Ok(options.error_norm(h, &local, y))
}

/// [`stages`] through the tested right-hand side, out of line: the rare
/// attempt whose deferred stages gave a norm that is not finite.
#[cold]
#[inline(never)]
fn stages_tested<S, I, const N: usize, const M: usize>(
    run: &mut Run<'_, S, I>,
    options: &Options,
    span: &Span,
    u: Option<&SVector<f64, M>>,
    y: &State<N>,
    st: &mut Stages<N>,
) -> Result<f64, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    stages::<S, I, N, M, false>(run, options, span, u, y, st)
}

/// `RCONT` of `dopri5.f`: the coefficients of the order-4 dense output.
fn dense_coefficients<const N: usize>(h: f64, y: &State<N>, a: &Stages<N>) -> [State<N>; 5] {
    let [k1, _, k3, k4, k5, k6, k7] = a.k;
    let ydiff = a.y_new - *y;
    let bspl = h * k1 - ydiff;
    [
        *y,
        ydiff,
        bspl,
        ydiff - h * k7 - bspl,
        h * (D1 * k1 + D3 * k3 + D4 * k4 + D5 * k5 + D6 * k6 + D7 * k7),
    ]
}

/// Initial step as `HINIT` of `dopri5.f` (order 5) from (t, y), capped by
/// the distance to the next stop and the maximal step.
fn initial_step<S, I, const N: usize, const M: usize>(
    run: &mut Run<'_, S, I>,
    options: &Options,
    t: f64,
    y: &State<N>,
    f0: &State<N>,
    start_is_switch: bool,
) -> Result<f64, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    const ORDER: i32 = 5;
    let stop = run.next_stop();
    let h_cap = options.max_step.min(stop - t);
    let scale = |yi: f64| options.atol + options.rtol * yi.abs();
    let ratio = |num: f64, den: f64| {
        if den > 0.0 {
            num / den
        } else if num == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    };
    let (mut dnf, mut dny) = (0.0, 0.0);
    for (fi, yi) in f0.components().zip(y.components()) {
        dnf += ratio(fi, scale(yi)).powi(2);
        dny += ratio(yi, scale(yi)).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 || !dnf.is_finite() || !dny.is_finite() {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_cap);
    // One explicit Euler step to estimate the second derivative.
    let y1 = *y + h * *f0;
    let span = Span {
        t,
        t_new: t + h,
        start_is_switch,
        end_is_switch: t + h == stop && run.next_switch() == Some(stop),
    };
    let f1 = match run.rhs.eval(span.t_new, span.input_at_end(), &y1) {
        Ok(f1) => f1,
        Err(SimError::NonFiniteState { .. }) => return Ok(h),
        Err(e) => return Err(e),
    };
    let mut der2 = 0.0;
    for ((f1i, f0i), yi) in f1.components().zip(f0.components()).zip(y.components()) {
        der2 += ratio(f1i - f0i, scale(yi)).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 || !der12.is_finite() {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(ORDER))
    };
    Ok((100.0 * h).min(h1).min(h_cap))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_floor_of_the_previous_error_is_its_logarithm() {
        assert_eq!(LN_ERR_OLD_MIN, ERR_OLD_MIN.ln());
    }

    /// The controller's factor through ln and exp against dopri5.f's two
    /// powers, over errors from 1e-12 to 1 and previous errors from the
    /// floor to 1: within 64 ε (the exponent EXPO1 ln err − β ln err_old is
    /// at most about 6 in size, its rounding about 6 ε, and `exp` and `pow`
    /// are each within an ulp or so).
    #[test]
    fn the_logarithmic_controller_agrees_with_the_powers() {
        let mut worst: f64 = 0.0;
        for i in 0..=240 {
            let err = 10f64.powf(-12.0 + 0.05 * f64::from(i));
            for j in 0..=80 {
                let err_old = 10f64.powf(-4.0 + 0.05 * f64::from(j));
                let powers = err.powf(EXPO1) / err_old.powf(BETA);
                let logs = (EXPO1 * err.ln() - BETA * err_old.ln()).exp();
                worst = worst.max((logs - powers).abs() / powers);
            }
        }
        assert!(worst < 64.0 * f64::EPSILON, "{worst:e}");
        // The ends: a zero error grows the step the most, an infinite one
        // shrinks it the most, as with the powers.
        assert_eq!((EXPO1 * 0f64.ln() - BETA * LN_ERR_OLD_MIN).exp(), 0.0);
        assert_eq!((EXPO1 * f64::INFINITY.ln()).exp(), f64::INFINITY);
    }
}
