//! The classic Runge–Kutta method of order 4.
//!
//! Tableau: Kutta (1901), "Beitrag zur näherungsweisen Integration totaler
//! Differentialgleichungen"; as printed in Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., Sect. II.1 ("the" Runge–Kutta
//! method): c = (0, 1/2, 1/2, 1), a21 = a32 = 1/2, a43 = 1, b = (1, 2, 2, 1)/6.

use super::fixed::FixedStep;
use super::{Run, SimError, Span, State};
use crate::{System, input::Input};

/// Classic RK4, stateless.
pub(crate) struct Rk4;

impl<const N: usize> FixedStep<N> for Rk4 {
    fn step<S, I, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, I>,
        span: Span,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
    {
        let h = span.h();
        let t_mid = span.t + 0.5 * h;
        let rhs = &mut run.rhs;
        let k1 = rhs.eval(span.t, span.input_at_start(), y)?;
        let k2 = rhs.eval(t_mid, t_mid, &(*y + (0.5 * h) * k1))?;
        let k3 = rhs.eval(t_mid, t_mid, &(*y + (0.5 * h) * k2))?;
        let k4 = rhs.eval(span.t_new, span.input_at_end(), &(*y + h * k3))?;
        Ok(*y + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4))
    }
}
