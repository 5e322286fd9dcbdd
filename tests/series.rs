//! The table of a run's per-sample series (`snakepf::Series`): names unique and in the order
//! the Python result has always had, each series' values the sample's quantity it names, in
//! exactly the numbers its shape says.

use snakepf::{Scenario, Series, SeriesShape, Snake, simulate};

#[test]
fn the_table_keeps_the_names_and_order_of_the_python_result() {
    let names: Vec<&str> = Series::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(
        names,
        [
            "t",
            "q",
            "qd",
            "phi_o",
            "phi_o_dot",
            "phi_o_ddot",
            "torques",
            "joint_references",
            "joint_errors",
            "joint_surfaces",
            "head_error",
            "head_surface",
            "theta_ref",
            "cross_track",
            "along_track",
            "leg",
            "los_integral",
            "beta_sum",
            "torque_limited",
            "link_positions",
            "friction_estimate",
        ]
    );
    // Per-joint series are singular in a step's diagnostics; the state is not a control output.
    assert_eq!(Series::JointReferences.step_key(), Some("joint_reference"));
    assert_eq!(Series::Coordinates.step_key(), None);
    assert_eq!(Series::CrossTrack.step_key(), Some("cross_track"));
    // Only the link positions stay out of the CSV.
    let without_columns: Vec<Series> = Series::ALL
        .into_iter()
        .filter(|s| s.column_stem().is_none())
        .collect();
    assert_eq!(without_columns, [Series::LinkPositions]);
}

#[test]
fn each_series_writes_the_quantity_it_names_in_the_numbers_its_shape_says() {
    let mut scenario = Scenario::<5, 4, 7>::circle();
    scenario.simulation.duration = 0.5;
    scenario.simulation.output_interval = 0.1;
    let plant = Snake::<5, 4, 7>::new(scenario.robot).unwrap();
    let mut samples = Vec::new();
    simulate(&scenario, |s| samples.push(*s)).unwrap();
    let sample = samples.last().unwrap();
    let value = |series: Series| {
        // One number more than the shape says, left untouched.
        let mut out = vec![f64::NAN; series.shape().len(5) + 1];
        series.write(&plant, sample, &mut out);
        assert!(
            out[..out.len() - 1].iter().all(|x| x.is_finite()),
            "{series:?}"
        );
        assert!(
            out[out.len() - 1].is_nan(),
            "{series:?} wrote past its shape"
        );
        out.pop();
        out
    };
    assert_eq!(value(Series::Time), [sample.t]);
    assert_eq!(value(Series::Coordinates), sample.state.plant.q.as_slice());
    assert_eq!(value(Series::Velocities), sample.state.plant.qd.as_slice());
    assert_eq!(value(Series::Torques), sample.output.torques.as_slice());
    assert_eq!(
        value(Series::JointReferences),
        sample.output.joint_reference.as_slice()
    );
    assert_eq!(
        value(Series::CrossTrack),
        [sample.output.heading.frame.cross_track]
    );
    assert_eq!(value(Series::Offset), [sample.output.compensator.phi_o]);
    let positions = plant.link_positions(&sample.state.plant.q);
    let points: Vec<f64> = (0..5)
        .flat_map(|k| [positions[(k, 0)], positions[(k, 1)]])
        .collect();
    assert_eq!(value(Series::LinkPositions), points);
    assert_eq!(
        value(Series::FrictionEstimate),
        sample.output.friction_estimate.as_slice()
    );
    for series in Series::ALL {
        let expected = match series.shape() {
            SeriesShape::Scalar => 1,
            SeriesShape::Coordinates => 7,
            SeriesShape::Joints => 4,
            SeriesShape::LinkPoints => 10,
            SeriesShape::Friction => 2,
        };
        assert_eq!(value(series).len(), expected, "{series:?}");
    }
}
