//! Extra CSV columns: a system's outputs after the standard columns.

use lagrangian_runtime::csv::{CsvError, CsvWriter, OutputColumns};
use lagrangian_runtime::kinematics::{OutputError, OutputSpec, Outputs, Quantity, Shape};
use lagrangian_runtime::test_systems::Pendulum;
use lagrangian_runtime::trajectory::RowBuilder;
use lagrangian_runtime::{Sample, System};
use nalgebra::SVector;

/// The pendulum's bob (x, y) and its height, written by hand.
struct Bob(Pendulum);

impl Outputs<1> for Bob {
    const OUTPUTS: &'static [OutputSpec] = &[
        OutputSpec {
            name: "bob",
            shape: Shape::Vector(2),
            depends_on_velocity: false,
        },
        OutputSpec {
            name: "height",
            shape: Shape::Scalar,
            depends_on_velocity: false,
        },
    ];
    fn write_output(
        &self,
        index: usize,
        quantity: Quantity,
        _t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        out: &mut [f64],
    ) {
        let l = self.0.length;
        match (index, quantity) {
            (0, Quantity::Value) => out.copy_from_slice(&[l * q[0].sin(), -l * q[0].cos()]),
            // log of a negative angle's cosine: NaN past ±π/2, to test errors.
            (1, Quantity::Value) => out[0] = (q[0].cos()).ln() - l,
            _ => unreachable!("values only in this test"),
        }
    }
}

#[test]
fn output_columns_come_after_the_others() {
    let dir = std::env::temp_dir().join(format!("lagrangian-csv-columns-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bob.csv");
    let pendulum = Pendulum {
        mass: 1.0,
        length: 2.0,
        gravity: 9.81,
    };
    let bob = Bob(pendulum);
    let columns = OutputColumns::new::<Bob, 1>(&["height", "bob"]).unwrap();
    assert_eq!(columns.labels(), ["height", "bob[0]", "bob[1]"]);
    let mut csv = CsvWriter::<1, 1>::with_columns(
        &path,
        Pendulum::COORDINATES,
        Pendulum::INPUTS,
        &[],
        columns.labels(),
    )
    .unwrap();
    let input = |_t: f64, _q: &SVector<f64, 1>, _v: &SVector<f64, 1>| SVector::<f64, 1>::zeros();
    let mut rows = RowBuilder::new(&pendulum, &input);
    let mut values = Vec::new();
    for (i, theta) in [0.0, 0.3, -1.2].into_iter().enumerate() {
        let sample = Sample {
            t: i as f64,
            q: SVector::from([theta]),
            v: SVector::zeros(),
            work: 0.0,
        };
        columns
            .values_into(&bob, sample.t, &sample.q, &sample.v, &mut values)
            .unwrap();
        csv.write_row_with(&rows.row(&sample), &values).unwrap();
    }
    // A row without its extra values is refused.
    let row = rows.row(&Sample {
        t: 3.0,
        q: SVector::zeros(),
        v: SVector::zeros(),
        work: 0.0,
    });
    assert!(matches!(
        csv.write_row(&row),
        Err(CsvError::ExtraColumns {
            expected: 3,
            got: 0,
            ..
        })
    ));
    csv.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,theta,theta_dot,torque,kinetic,potential,energy,input_power,energy_balance,\
         height,bob[0],bob[1]"
    );
    let data: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len(), 3);
    for row in &data {
        let theta = row[1];
        assert_eq!(row[9].to_bits(), (theta.cos().ln() - 2.0).to_bits());
        assert_eq!(row[10].to_bits(), (2.0 * theta.sin()).to_bits());
        assert_eq!(row[11].to_bits(), (-2.0 * theta.cos()).to_bits());
    }
    // A non-finite output and an unknown name are errors, not NaN cells.
    let err = columns
        .values_into(
            &bob,
            0.0,
            &SVector::from([2.0]),
            &SVector::zeros(),
            &mut values,
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            CsvError::Output(OutputError::NonFinite { name: "height", .. })
        ),
        "{err}"
    );
    assert!(matches!(
        OutputColumns::new::<Bob, 1>(&["tip"]),
        Err(CsvError::Output(OutputError::UnknownName { .. }))
    ));
    std::fs::remove_dir_all(dir).unwrap();
}
