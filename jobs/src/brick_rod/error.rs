//! Why the job failed: each error names the scenario and, where there is
//! one, its field and the simulation time.

use std::fmt;
use std::path::PathBuf;

use lagrangian::runtime::plot::PlotError;
use lagrangian::runtime::{
    csv::CsvError, input::ProfileError, integrate::SimError, integrate::Stats,
};

use super::scenario::ScenarioError;
use super::staging::OutputError;

/// Why the job failed.
#[derive(Debug)]
pub enum AppError {
    /// The scenario file could not be read, parsed or checked.
    Scenario(ScenarioError),
    /// The thrust profile could not be built (for instance a swing-free
    /// distance too short for the thrust).
    Profile {
        /// The job's label (the scenario file).
        scenario: String,
        /// The scenario field at fault (`profile.distance`).
        field: String,
        /// What the profile builder reported.
        source: ProfileError,
    },
    /// A model's integration failed.
    Simulation {
        /// The job's label (the scenario file).
        scenario: String,
        /// Which model.
        model: &'static str,
        /// The solver's error, with the time it happened.
        source: SimError,
        /// How far the run got, when it failed during the run (`None` when
        /// the solver's options were refused); boxed to keep the error small.
        stats: Option<Box<Stats>>,
    },
    /// A CSV file could not be written.
    Csv(CsvError),
    /// A plot could not be drawn or written.
    Plot(PlotError),
    /// The output files could not be prepared or put in place (see
    /// [`staging`](super::staging)).
    Output(OutputError),
    /// A file operation failed.
    Io {
        /// What was being done.
        action: &'static str,
        /// On which path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl AppError {
    /// The dotted scenario field the error is about, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            AppError::Scenario(e) => e.field(),
            AppError::Profile { field, .. } => Some(field),
            _ => None,
        }
    }

    /// The simulation time the error happened at, if it happened during a run.
    pub fn time(&self) -> Option<f64> {
        match self {
            AppError::Simulation { source, .. } => source.time(),
            _ => None,
        }
    }
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AppError::Scenario(e) => write!(f, "bad scenario: {e}"),
            AppError::Profile {
                scenario,
                field,
                source,
            } => write!(
                f,
                "{scenario}: `{field}`: cannot build the thrust profile: {source}"
            ),
            AppError::Simulation {
                scenario,
                model,
                source,
                stats,
            } => {
                write!(
                    f,
                    "{scenario}: the {model} model's integration failed: {source}"
                )?;
                match stats {
                    Some(s) => write!(
                        f,
                        " after {} steps ({} rejected, {} right-hand-side evaluations)",
                        s.steps, s.rejected_steps, s.rhs_evaluations
                    ),
                    None => Ok(()),
                }
            }
            AppError::Csv(e) => write!(f, "CSV output failed: {e}"),
            AppError::Plot(e) => write!(f, "plot failed: {e}"),
            AppError::Output(e) => write!(f, "output files: {e}"),
            AppError::Io {
                action,
                path,
                source,
            } => write!(f, "cannot {action} {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for AppError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            AppError::Scenario(e) => Some(e),
            AppError::Profile { source, .. } => Some(source),
            AppError::Simulation { source, .. } => Some(source),
            AppError::Csv(e) => Some(e),
            AppError::Plot(e) => Some(e),
            AppError::Output(e) => Some(e),
            AppError::Io { source, .. } => Some(source),
        }
    }
}

impl From<ScenarioError> for AppError {
    fn from(e: ScenarioError) -> Self {
        AppError::Scenario(e)
    }
}

impl From<CsvError> for AppError {
    fn from(e: CsvError) -> Self {
        AppError::Csv(e)
    }
}

impl From<PlotError> for AppError {
    fn from(e: PlotError) -> Self {
        AppError::Plot(e)
    }
}

impl From<OutputError> for AppError {
    fn from(e: OutputError) -> Self {
        AppError::Output(e)
    }
}
