//! The driver shared by fixed-step methods.
//!
//! Steps follow the grid t0 + k·dt (computed by multiplication, so round-off
//! does not accumulate over long runs). A step that would cross a switch time,
//! an output time or `t_end` is shortened to end exactly on it; a stop within
//! `MERGE_FRACTION · dt` of a grid point replaces that grid point, so no
//! sliver steps appear when output times are multiples of `dt`. Outputs are
//! therefore exact step-end values, never interpolated.

use super::{Run, SimError, Span, State};
use crate::{System, input::Input};

/// Stops closer than this fraction of `dt` to a grid point replace it.
const MERGE_FRACTION: f64 = 1e-7;

/// One step of a fixed-step method.
pub(crate) trait Stepper<const N: usize> {
    /// Advances `y` over `span`.
    fn step<S, I, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, I, N>,
        span: Span,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized;
}

/// Integrates from `t0` to `t_end` with steps of `dt`, landing on every stop.
pub(crate) fn run<St, S, I, const N: usize, const M: usize>(
    run: &mut Run<'_, S, I, N>,
    stepper: &mut St,
    y0: State<N>,
    t0_is_switch: bool,
    dt: f64,
) -> Result<(), SimError>
where
    St: Stepper<N>,
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let (t0, t_end) = (run.t0, run.t_end);
    let merge = MERGE_FRACTION * dt + 8.0 * f64::EPSILON * t0.abs().max(t_end.abs());
    let mut t = t0;
    let mut y = y0;
    let mut k: u64 = 0;
    let mut start_is_switch = t0_is_switch;
    run.emit_initial(&y)?;
    while t < t_end {
        run.check_budget(t, &y)?;
        let next_switch = run.next_switch();
        let mut required = run.next_stop();
        if let Some(out) = run.outputs.peek() {
            required = required.min(out);
        }
        let grid = t0 + (k + 1) as f64 * dt;
        let t_new = if grid < required - merge {
            k += 1;
            grid
        } else {
            if grid <= required + merge {
                k += 1;
            }
            required
        };
        let end_is_switch = next_switch == Some(t_new);
        let span = Span {
            t,
            t_new,
            start_is_switch,
            end_is_switch,
        };
        let y_new = stepper.step(run, span, &y)?;
        if !y_new.is_finite() {
            return Err(SimError::NonFiniteState {
                t: t_new,
                state: y_new.state_vec(),
                work: y_new.w,
            });
        }
        run.rhs.stats.steps += 1;
        t = t_new;
        y = y_new;
        if end_is_switch {
            run.pass_switch();
        }
        start_is_switch = end_is_switch;
        if run.outputs.every_step() {
            run.emit(t, &y)?;
        } else if run.outputs.peek() == Some(t) {
            run.outputs.advance();
            run.emit(t, &y)?;
        }
    }
    Ok(())
}
