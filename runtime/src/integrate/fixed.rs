//! The step driver shared by fixed-step methods.
//!
//! Steps follow the grid t0 + k·dt (computed by multiplication, so round-off
//! does not accumulate over long runs). A step that would cross a switch time,
//! an output time or `t_end` is shortened to end exactly on it; a stop within
//! `MERGE_FRACTION · dt` of a grid point replaces that grid point, so no
//! sliver steps appear when output times are multiples of `dt`. Outputs are
//! therefore exact step-end values, never interpolated.
//!
//! Between step ends (events, [`Stepper::interpolate`](super::stepper::Stepper::interpolate))
//! the solution is the cubic Hermite interpolant of the step's end values and
//! their derivatives y' = f(t, y) (order 3, error O(h⁴)); the two
//! derivatives cost two right-hand-side evaluations, made the first time a
//! step is interpolated.

use super::gauss_legendre::GaussLegendre;
use super::rk4::Rk4;
use super::{Run, SimError, Span, State};
use crate::{System, input::Input};

/// Stops closer than this fraction of `dt` to a grid point replace it.
const MERGE_FRACTION: f64 = 1e-7;

/// One step of a fixed-step method.
pub(crate) trait FixedStep<const N: usize> {
    /// Advances `y` over `span`.
    fn step<S, I, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, I>,
        span: Span,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized;
}

/// The fixed-step methods.
pub(crate) enum FixedKind<const N: usize> {
    Rk4(Rk4),
    GaussLegendre(GaussLegendre<N>),
}

/// A fixed-step method on its grid, with the derivatives of the last step's
/// Hermite interpolant once computed.
pub(crate) struct Fixed<const N: usize> {
    kind: FixedKind<N>,
    dt: f64,
    t0: f64,
    merge: f64,
    /// Grid points passed.
    k: u64,
    /// `k` before the last step, restored when the step is cut short.
    k_before: u64,
    /// The last step's end value.
    y1: State<N>,
    /// y' at the last step's start and end.
    d0: Option<State<N>>,
    d1: Option<State<N>>,
}

impl<const N: usize> Fixed<N> {
    pub fn new(kind: FixedKind<N>, dt: f64, t0: f64, t_end: f64, y0: &State<N>) -> Self {
        Fixed {
            kind,
            dt,
            t0,
            merge: MERGE_FRACTION * dt + 8.0 * f64::EPSILON * t0.abs().max(t_end.abs()),
            k: 0,
            k_before: 0,
            y1: *y0,
            d0: None,
            d1: None,
        }
    }

    /// One step from (t, y), landing on the next stop or output time.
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
        run.check_budget(t, y)?;
        let next_switch = run.next_switch();
        let mut required = run.next_stop();
        if let Some(out) = run.outputs.peek() {
            required = required.min(out);
        }
        self.k_before = self.k;
        let grid = self.t0 + (self.k + 1) as f64 * self.dt;
        let t_new = if grid < required - self.merge {
            self.k += 1;
            grid
        } else {
            if grid <= required + self.merge {
                self.k += 1;
            }
            required
        };
        let span = Span {
            t,
            t_new,
            start_is_switch,
            end_is_switch: next_switch == Some(t_new),
        };
        let y_new = match &mut self.kind {
            FixedKind::Rk4(m) => m.step(run, span, y)?,
            FixedKind::GaussLegendre(m) => m.step(run, span, y)?,
        };
        if !y_new.is_finite() {
            return Err(SimError::NonFiniteState {
                t: t_new,
                state: y_new.state_vec(),
                work: y_new.w,
            });
        }
        run.rhs.stats.steps += 1;
        self.y1 = y_new;
        self.d0 = None;
        self.d1 = None;
        Ok(span)
    }

    /// The end value of the last step.
    pub fn y_new(&self) -> &State<N> {
        &self.y1
    }

    /// The state was replaced: no extrapolation from the last step.
    pub fn forget(&mut self) {
        if let FixedKind::GaussLegendre(m) = &mut self.kind {
            m.forget();
        }
    }

    /// The last step was cut short (by an event): the next one aims at the
    /// grid point it aimed at.
    pub fn cut_short(&mut self) {
        self.k = self.k_before;
    }

    /// The cubic Hermite interpolant of the last step `span` from `y0`.
    pub fn interpolate<S, I, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, I>,
        span: &Span,
        y0: &State<N>,
        t: f64,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
    {
        let d0 = match self.d0 {
            Some(d) => d,
            None => *self
                .d0
                .insert(run.rhs.eval(span.t, span.input_at_start(), y0)?),
        };
        let d1 = match self.d1 {
            Some(d) => d,
            None => *self
                .d1
                .insert(run.rhs.eval(span.t_new, span.input_at_end(), &self.y1)?),
        };
        Ok(hermite(
            span.h(),
            (t - span.t) / span.h(),
            y0,
            &d0,
            &self.y1,
            &d1,
        ))
    }
}

/// The cubic Hermite interpolant at θ = (t − t₀)/h.
fn hermite<const N: usize>(
    h: f64,
    theta: f64,
    y0: &State<N>,
    d0: &State<N>,
    y1: &State<N>,
    d1: &State<N>,
) -> State<N> {
    let s = 1.0 - theta;
    let h00 = (1.0 + 2.0 * theta) * s * s;
    let h10 = theta * s * s;
    let h01 = theta * theta * (3.0 - 2.0 * theta);
    let h11 = -theta * theta * s;
    h00 * *y0 + (h10 * h) * *d0 + h01 * *y1 + (h11 * h) * *d1
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    /// Exact on cubics: y = t³ − 2t² + t + 1 over [0.5, 2].
    #[test]
    fn hermite_is_exact_on_cubics() {
        let y = |t: f64| t * t * t - 2.0 * t * t + t + 1.0;
        let dy = |t: f64| 3.0 * t * t - 4.0 * t + 1.0;
        let st = |x: f64| State::<1> {
            q: SVector::from([x]),
            v: SVector::from([-x]),
            w: 2.0 * x,
        };
        let (a, b) = (0.5, 2.0);
        for t in [0.5, 0.7, 1.1, 1.9, 2.0] {
            let got = hermite(
                b - a,
                (t - a) / (b - a),
                &st(y(a)),
                &st(dy(a)),
                &st(y(b)),
                &st(dy(b)),
            );
            // Round-off of a few operations on values of order 1.
            assert!(
                (got.q[0] - y(t)).abs() < 1e-14,
                "{t}: {} vs {}",
                got.q[0],
                y(t)
            );
            assert!((got.v[0] + y(t)).abs() < 1e-14 && (got.w - 2.0 * y(t)).abs() < 1e-14);
        }
    }
}
