//! Where an integrator's [`Sample`]s go: the [`Sink`] trait.
//!
//! A sink takes the samples of a run in time order and may stop it with an
//! error. It is implemented for
//!
//! - closures `FnMut(&Sample<N>) -> Result<(), E>`;
//! - the [`Recorder`](crate::trajectory::Recorder), which collects a
//!   [`Trajectory`](crate::trajectory::Trajectory), and the
//!   [`CsvSink`](crate::csv::CsvSink), which streams rows to a
//!   [`CsvWriter`](crate::csv::CsvWriter) (each also through `&mut`, so the
//!   caller keeps it to finish it after the run);
//! - `Vec<Sample<N>>` (through `&mut`), which keeps the samples as they are;
//! - pairs and triples of sinks, which hand each sample to every member in
//!   order and stop at the first error, so a run is recorded and written at
//!   once without glue.
//!
//! A sink may also take the run's located events ([`Sink::event`], ignored
//! unless a sink overrides it).
//!
//! ```
//! use lagrangian_runtime::Sample;
//! use lagrangian_runtime::csv::CsvSink;
//! use lagrangian_runtime::input::BangCoastBang;
//! use lagrangian_runtime::sink::Sink;
//! use lagrangian_runtime::test_systems::HarmonicOscillator;
//! use lagrangian_runtime::trajectory::Recorder;
//! use nalgebra::SVector;
//!
//! let system = HarmonicOscillator { mass: 2.0, stiffness: 8.0 };
//! let input = BangCoastBang::<1>::new(1.0, 1.0, 1.0)?;
//! let path = std::env::temp_dir().join(format!("sink-doc-{}.csv", std::process::id()));
//! let mut recorder = Recorder::new(&system, &input);
//! let mut csv = CsvSink::create(&path, &system, &input, &["x"])?;
//! // What an integrator does with its sink (`Solver::solve` takes any `Sink`).
//! let mut both = (&mut recorder, &mut csv);
//! for i in 0..=10 {
//!     let t = 0.1 * f64::from(i);
//!     let sample = Sample { t, q: SVector::from([t.sin()]), v: SVector::from([t.cos()]), work: 0.0 };
//!     both.record(&sample)?;
//! }
//! assert_eq!(recorder.finish().len(), 11);
//! assert_eq!(csv.rows(), 11);
//! let written = csv.finish()?;
//! assert_eq!(std::fs::read_to_string(&written)?.lines().count(), 12);
//! # std::fs::remove_file(written)?;
//! # Ok::<(), Box<dyn std::error::Error + Send + Sync>>(())
//! ```

use std::convert::Infallible;

use crate::Sample;
use crate::integrate::SinkError;
use crate::integrate::event::EventHit;

/// Takes the samples of a run, in time order; an error stops the run.
pub trait Sink<const N: usize> {
    /// Why the sink could not take a sample.
    type Error;

    /// Takes one sample.
    fn record(&mut self, sample: &Sample<N>) -> Result<(), Self::Error>;

    /// Takes one located event ([`Stepper::run`](crate::integrate::stepper::Stepper::run)
    /// hands them over after the samples of the step they occur in). The
    /// default ignores it.
    fn event(&mut self, hit: &EventHit<N>) -> Result<(), Self::Error> {
        let _ = hit;
        Ok(())
    }
}

impl<F, E, const N: usize> Sink<N> for F
where
    F: FnMut(&Sample<N>) -> Result<(), E>,
{
    type Error = E;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), E> {
        self(sample)
    }
}

/// Keeps every sample as it is.
impl<const N: usize> Sink<N> for &mut Vec<Sample<N>> {
    type Error = Infallible;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), Infallible> {
        self.push(*sample);
        Ok(())
    }
}

/// Pairs and triples: every member gets the sample, in order; the first
/// error stops the run (later members do not see that sample). The members'
/// errors are boxed into one [`SinkError`], the integrators' type for it.
macro_rules! tuple_sink {
    ($($name:ident $index:tt),+) => {
        impl<$($name,)+ const N: usize> Sink<N> for ($($name,)+)
        where
            $($name: Sink<N>, $name::Error: Into<SinkError>,)+
        {
            type Error = SinkError;

            fn record(&mut self, sample: &Sample<N>) -> Result<(), SinkError> {
                $(self.$index.record(sample).map_err(Into::into)?;)+
                Ok(())
            }

            fn event(&mut self, hit: &EventHit<N>) -> Result<(), SinkError> {
                $(self.$index.event(hit).map_err(Into::into)?;)+
                Ok(())
            }
        }
    };
}

tuple_sink!(A 0, B 1);
tuple_sink!(A 0, B 1, C 2);

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    fn sample(t: f64) -> Sample<1> {
        Sample {
            t,
            q: SVector::from([t]),
            v: SVector::from([1.0]),
            work: 0.0,
        }
    }

    /// A generic caller, as an integrator is: only the trait bound.
    fn feed<K: Sink<1>>(mut sink: K, times: &[f64]) -> Result<(), K::Error> {
        times.iter().try_for_each(|&t| sink.record(&sample(t)))
    }

    #[test]
    fn closures_vectors_and_tuples_see_every_sample_in_order() {
        let mut seen = Vec::new();
        let mut kept: Vec<Sample<1>> = Vec::new();
        let mut third = Vec::new();
        feed(
            (
                |s: &Sample<1>| {
                    seen.push(s.t);
                    Ok::<(), Infallible>(())
                },
                &mut kept,
                |s: &Sample<1>| {
                    third.push(s.q[0]);
                    Ok::<(), std::io::Error>(())
                },
            ),
            &[0.0, 0.5, 1.0],
        )
        .unwrap();
        assert_eq!(seen, [0.0, 0.5, 1.0]);
        assert_eq!(kept.iter().map(|s| s.t).collect::<Vec<_>>(), seen);
        assert_eq!(third, seen);
    }

    #[test]
    fn a_run_is_recorded_and_written_at_once() {
        use crate::csv::CsvSink;
        use crate::input::BangCoastBang;
        use crate::integrate::Solver;
        use crate::test_systems::HarmonicOscillator;
        use crate::trajectory::Recorder;

        let system = HarmonicOscillator {
            mass: 2.0,
            stiffness: 8.0,
        };
        let input = BangCoastBang::<1>::new(1.0, 0.5, 0.5).unwrap();
        let path = std::env::temp_dir().join(format!(
            "sink-test-{}-{:?}.csv",
            std::process::id(),
            std::thread::current().id()
        ));
        let mut recorder = Recorder::new(&system, &input);
        let mut csv = CsvSink::create(&path, &system, &input, &["x"]).unwrap();
        let both = (&mut recorder, &mut csv);
        Solver::builder()
            .dopri5(1e-10, 1e-12)
            .t_span(0.0, 2.0)
            .output_dt(0.1)
            .build()
            .unwrap()
            .solve(
                &system,
                &input,
                SVector::from([0.1]),
                SVector::zeros(),
                both,
            )
            .unwrap();
        let trajectory = recorder.finish();
        let written = csv.finish().unwrap();
        let text = std::fs::read_to_string(&written).unwrap();
        std::fs::remove_file(&written).unwrap();
        assert_eq!(trajectory.len(), 21);
        let lines: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(lines.len(), trajectory.len());
        for (line, row) in lines.iter().zip(&trajectory.rows) {
            let mut fields = line.split(',').map(|x| x.parse::<f64>().unwrap());
            assert_eq!(fields.next(), Some(row.t));
            assert_eq!(fields.next(), Some(row.q[0]));
        }
    }

    #[test]
    fn the_first_error_of_a_tuple_stops_it_before_the_next_member() {
        let mut later = Vec::new();
        let e = feed(
            (
                |s: &Sample<1>| {
                    if s.t > 0.2 {
                        Err(std::io::Error::other(format!("full at t = {}", s.t)))
                    } else {
                        Ok(())
                    }
                },
                |s: &Sample<1>| {
                    later.push(s.t);
                    Ok::<(), Infallible>(())
                },
            ),
            &[0.0, 0.1, 0.3, 0.4],
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "full at t = 0.3");
        assert_eq!(later, [0.0, 0.1]);
    }
}
