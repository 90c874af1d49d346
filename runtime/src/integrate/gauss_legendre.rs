//! The 2-stage Gauss–Legendre collocation method: implicit, order 4,
//! A-stable, symmetric and symplectic, for separable and non-separable
//! Hamiltonian systems alike. Its energy error stays bounded over very long
//! runs where explicit methods drift.
//!
//! Tableau: J. C. Butcher (1964), "Implicit Runge–Kutta processes", *Math.
//! Comp.* 18, 50–64; as printed in Hairer, Lubich & Wanner, *Geometric
//! Numerical Integration*, 2nd ed., Sect. II.1.3 (Gauss collocation, s = 2):
//!
//! ```text
//! 1/2 − √3/6 | 1/4          1/4 − √3/6
//! 1/2 + √3/6 | 1/4 + √3/6   1/4
//! -----------+-------------------------
//!            | 1/2          1/2
//! ```
//!
//! The stage equations K_i = f(t + c_i h, y + h Σ_j a_ij K_j) are solved by
//! fixed-point (Picard) iteration, which converges when h·L·‖A‖ < 1 (L the
//! Lipschitz constant of f), until every component of the increment satisfies
//! h·|ΔK_i| ≤ tol·(1 + |y_i|). The starting guess extrapolates the previous
//! step's collocation polynomial (Hairer, Lubich & Wanner, Sect. VIII.6.1);
//! on the first step, after a switch time and after the state was replaced
//! it is K_i = f(t, y).

use super::fixed::FixedStep;
use super::{Run, SimError, Span, State};
use crate::{System, input::Input};

/// √3/6.
const SQRT3_6: f64 = 0.288_675_134_594_812_9;
const C1: f64 = 0.5 - SQRT3_6;
const C2: f64 = 0.5 + SQRT3_6;
const A11: f64 = 0.25;
const A12: f64 = 0.25 - SQRT3_6;
const A21: f64 = 0.25 + SQRT3_6;
const A22: f64 = 0.25;

/// Gauss–Legendre stepper, keeping the last step's stages for the guess.
pub(crate) struct GaussLegendre<const N: usize> {
    tolerance: f64,
    max_iterations: u32,
    previous: Option<(f64, State<N>, State<N>)>,
}

impl<const N: usize> GaussLegendre<N> {
    pub fn new(tolerance: f64, max_iterations: u32) -> Self {
        GaussLegendre {
            tolerance,
            max_iterations,
            previous: None,
        }
    }

    /// Drops the last step's stages: the next guess is K_i = f(t, y).
    pub fn forget(&mut self) {
        self.previous = None;
    }
}

impl<const N: usize> FixedStep<N> for GaussLegendre<N> {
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
        let (t, h) = (span.t, span.h());
        let (mut k1, mut k2) = match self.previous {
            Some((h_old, p1, p2)) if !span.start_is_switch => {
                // The derivative of the collocation polynomial is linear
                // through (c1, K1), (c2, K2) in units of the old step.
                let at = |c: f64| {
                    let s = 1.0 + c * h / h_old;
                    p1 + ((s - C1) / (C2 - C1)) * (p2 - p1)
                };
                (at(C1), at(C2))
            }
            _ => {
                let f0 = run.rhs.eval(t, span.input_at_start(), y)?;
                (f0, f0)
            }
        };
        let (t1, t2) = (t + C1 * h, t + C2 * h);
        let mut increment = f64::INFINITY;
        let mut iterations = 0;
        while iterations < self.max_iterations {
            iterations += 1;
            let y1 = *y + h * (A11 * k1 + A12 * k2);
            let y2 = *y + h * (A21 * k1 + A22 * k2);
            let n1 = run.rhs.eval(t1, t1, &y1)?;
            let n2 = run.rhs.eval(t2, t2, &y2)?;
            run.rhs.stats.implicit_iterations += 1;
            increment = 0.0;
            for (((a1, b1), (a2, b2)), yi) in n1
                .components()
                .zip(k1.components())
                .zip(n2.components().zip(k2.components()))
                .zip(y.components())
            {
                let d = h * (a1 - b1).abs().max((a2 - b2).abs()) / (1.0 + yi.abs());
                increment = increment.max(d);
            }
            k1 = n1;
            k2 = n2;
            if increment <= self.tolerance {
                self.previous = Some((h, k1, k2));
                return Ok(*y + (0.5 * h) * (k1 + k2));
            }
            if !increment.is_finite() {
                break;
            }
        }
        Err(SimError::ImplicitNotConverged {
            t,
            h,
            state: y.state_vec(),
            iterations,
            increment,
            tolerance: self.tolerance,
        })
    }
}
