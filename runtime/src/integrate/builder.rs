//! [`SolverBuilder`]: the options of a run, each checked before it starts.

use super::*;

/// Builds a [`Solver`], validating its options.
///
/// ```
/// use lagrangian_runtime::integrate::Solver;
/// let solver = Solver::builder().rk4(0.01).t_span(0.0, 1.0).output_dt(0.1).build();
/// assert!(solver.is_ok());
/// let bad = Solver::builder().rk4(-0.01).t_span(0.0, 1.0).build();
/// assert!(bad.unwrap_err().to_string().contains("`dt`"));
/// ```
#[derive(Debug, Clone)]
pub struct SolverBuilder {
    method: Option<Method>,
    t_span: Option<(f64, f64)>,
    output: Output,
    max_steps: u64,
    implicit_tolerance: f64,
    max_iterations: u32,
    event_tolerance: f64,
}

impl Default for SolverBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl SolverBuilder {
    /// A builder with no method and no time span (both required), output at
    /// every step, and the default budgets.
    pub fn new() -> Self {
        SolverBuilder {
            method: None,
            t_span: None,
            output: Output::Steps,
            max_steps: DEFAULT_MAX_STEPS,
            implicit_tolerance: DEFAULT_IMPLICIT_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            event_tolerance: DEFAULT_EVENT_TOLERANCE,
        }
    }

    /// The integrator.
    pub fn method(mut self, method: Method) -> Self {
        self.method = Some(method);
        self
    }

    /// Shorthand for [`Method::Rk4`].
    pub fn rk4(self, dt: f64) -> Self {
        self.method(Method::Rk4 { dt })
    }

    /// Shorthand for [`Method::dopri5`].
    pub fn dopri5(self, rtol: f64, atol: f64) -> Self {
        self.method(Method::dopri5(rtol, atol))
    }

    /// Shorthand for [`Method::GaussLegendre`].
    pub fn gauss_legendre(self, dt: f64) -> Self {
        self.method(Method::GaussLegendre { dt })
    }

    /// Shorthand for [`Method::radau5`].
    pub fn radau5(self, rtol: f64, atol: f64) -> Self {
        self.method(Method::radau5(rtol, atol))
    }

    /// Start and end time; `t_end > t0`, both finite.
    pub fn t_span(mut self, t0: f64, t_end: f64) -> Self {
        self.t_span = Some((t0, t_end));
        self
    }

    /// When to call the sink.
    pub fn output(mut self, output: Output) -> Self {
        self.output = output;
        self
    }

    /// Shorthand for [`Output::Every`].
    pub fn output_dt(self, dt: f64) -> Self {
        self.output(Output::Every(dt))
    }

    /// Shorthand for [`Output::Times`].
    pub fn output_times(self, times: impl Into<Vec<f64>>) -> Self {
        self.output(Output::Times(times.into()))
    }

    /// Step budget: accepted plus rejected steps (default [`DEFAULT_MAX_STEPS`]).
    pub fn max_steps(mut self, max_steps: u64) -> Self {
        self.max_steps = max_steps;
        self
    }

    /// Tolerance of the implicit stage iteration (default
    /// [`DEFAULT_IMPLICIT_TOLERANCE`]); must be in [ε, 1e-3].
    pub fn implicit_tolerance(mut self, tol: f64) -> Self {
        self.implicit_tolerance = tol;
        self
    }

    /// Maximum implicit stage iterations per step (default [`DEFAULT_MAX_ITERATIONS`]), ≥ 1.
    pub fn max_iterations(mut self, n: u32) -> Self {
        self.max_iterations = n;
        self
    }

    /// The time tolerance, in seconds, to which a [`Stepper`]'s events are
    /// located on the dense output of the step they occur in (default
    /// [`DEFAULT_EVENT_TOLERANCE`], 1e-12 s): the reported time is within it
    /// of a zero of g along the interpolant. Must be finite and positive;
    /// below the spacing of `f64` near t the location stops at adjacent
    /// floating-point times.
    pub fn event_tolerance(mut self, tol: f64) -> Self {
        self.event_tolerance = tol;
        self
    }

    /// Checks every option and builds the solver.
    pub fn build(self) -> Result<Solver, SimError> {
        let method = self
            .method
            .ok_or_else(|| SimError::invalid("method", "no integrator was chosen"))?;
        let (t0, t_end) = self
            .t_span
            .ok_or_else(|| SimError::invalid("t_span", "no time span was given"))?;
        if !t0.is_finite() || !t_end.is_finite() {
            return Err(SimError::invalid(
                "t_span",
                format!("t0 = {} and t_end = {} must be finite", Num(t0), Num(t_end)),
            ));
        }
        if t_end <= t0 {
            return Err(SimError::invalid(
                "t_span",
                format!(
                    "t_end = {} must be greater than t0 = {}",
                    Num(t_end),
                    Num(t0)
                ),
            ));
        }
        let positive = |option, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(
                    option,
                    format!("must be positive and finite, got {}", Num(value)),
                ))
            }
        };
        match method {
            Method::Rk4 { dt } | Method::GaussLegendre { dt } => positive("dt", dt)?,
            Method::Dopri5 {
                rtol,
                atol,
                initial_step,
                max_step,
            } => {
                if !(rtol.is_finite() && rtol >= MIN_RTOL) {
                    return Err(SimError::invalid(
                        "rtol",
                        format!("must be finite and at least {MIN_RTOL:e}, got {rtol}"),
                    ));
                }
                if !(atol.is_finite() && atol >= 0.0) {
                    return Err(SimError::invalid(
                        "atol",
                        format!("must be finite and non-negative, got {atol}"),
                    ));
                }
                if let Some(h0) = initial_step {
                    positive("initial_step", h0)?;
                }
                if let Some(h_max) = max_step {
                    positive("max_step", h_max)?;
                }
            }
            Method::Radau5 {
                rtol,
                atol,
                initial_step,
                max_step,
            } => {
                radau5::Radau5::from_method(rtol, atol, initial_step, max_step)?;
            }
        }
        if self.max_steps == 0 {
            return Err(SimError::invalid("max_steps", "must be at least 1, got 0"));
        }
        if !(self.implicit_tolerance >= f64::EPSILON && self.implicit_tolerance <= 1e-3) {
            return Err(SimError::invalid(
                "implicit_tolerance",
                format!(
                    "must be in [{:e}, 1e-3], got {}",
                    f64::EPSILON,
                    self.implicit_tolerance
                ),
            ));
        }
        if !(self.event_tolerance.is_finite() && self.event_tolerance > 0.0) {
            return Err(SimError::invalid(
                "event_tolerance",
                format!(
                    "must be positive and finite, got {}",
                    Num(self.event_tolerance)
                ),
            ));
        }
        if self.max_iterations == 0 {
            return Err(SimError::invalid("max_iterations", "must be at least 1"));
        }
        let output = match self.output {
            Output::Steps => OutputPlan::Steps,
            Output::Every(dt) => {
                positive("output_dt", dt)?;
                let ratio = (t_end - t0) / dt;
                // Checked before any arithmetic on it: an output_dt below
                // about 1e-307 makes the ratio infinite (and the slack below
                // NaN), a span like [-1e308, 1e308] overflows.
                if ratio.is_nan() || ratio > MAX_OUTPUT_INTERVALS {
                    return Err(SimError::invalid(
                        "output_dt",
                        format!(
                            "{} s gives {} output intervals over [{}, {}] s, more than the \
                             {MAX_OUTPUT_INTERVALS:e} allowed",
                            Num(dt),
                            Num(ratio),
                            Num(t0),
                            Num(t_end)
                        ),
                    ));
                }
                // Intervals: a last one shorter than dt by less than this
                // fraction is merged into t_end rather than left as a sliver.
                let slack = 1e-9 + 64.0 * f64::EPSILON * ratio;
                let intervals = (ratio - slack).ceil().max(1.0);
                OutputPlan::Every {
                    dt,
                    intervals: intervals as u64,
                }
            }
            Output::Times(times) => {
                for (i, &ti) in times.iter().enumerate() {
                    if !(ti.is_finite() && ti >= t0 && ti <= t_end) {
                        return Err(SimError::invalid(
                            "output_times",
                            format!(
                                "time {} (index {i}) is not finite or outside [{}, {}]",
                                Num(ti),
                                Num(t0),
                                Num(t_end)
                            ),
                        ));
                    }
                    if i > 0 && ti <= times[i - 1] {
                        return Err(SimError::invalid(
                            "output_times",
                            format!(
                                "times must be strictly ascending, but {} (index {i}) follows {}",
                                Num(ti),
                                Num(times[i - 1])
                            ),
                        ));
                    }
                }
                OutputPlan::Times(times)
            }
        };
        Ok(Solver {
            method,
            t0,
            t_end,
            output,
            max_steps: self.max_steps,
            implicit_tolerance: self.implicit_tolerance,
            max_iterations: self.max_iterations,
            event_tolerance: self.event_tolerance,
        })
    }
}
