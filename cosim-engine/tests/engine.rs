//! The engine on the built FMUs: a closed loop of the project's plant and
//! controller, and every way a run can fail (with the faulty test plant).

use cosim_engine::master::{
    Master, ParameterGroup, Phase, Records, Roles, Run, Target, Value, BLOCKS,
};
use cosim_engine::Fmu;
use fmi2::Model;
use fmi2_testkit::binary::cdylib_path;
use std::path::{Path, PathBuf};

/// An extracted FMU directory: `xml` as modelDescription.xml and the crate's cdylib.
fn fmu_dir(root: &Path, id: &str, xml: &str, crate_name: &str) -> PathBuf {
    let dir = root.join(id);
    let binaries = dir.join("binaries").join("linux64");
    std::fs::create_dir_all(&binaries).unwrap();
    std::fs::write(dir.join("modelDescription.xml"), xml).unwrap();
    std::fs::copy(cdylib_path(crate_name), binaries.join(format!("{id}.so"))).unwrap();
    dir
}

fn checked_in(id: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription")
        .join(format!("{id}.xml"));
    std::fs::read_to_string(path).unwrap()
}

fn tempdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cosim-engine-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn faulty_xml() -> String {
    fmi2_description::model_description::<fmu_faults::FaultyPlant>().replace(
        &fmi2_description::guid::<fmu_faults::FaultyPlant>(),
        fmu_faults::FaultyPlant::GUID,
    )
}

fn roles() -> Roles {
    Roles {
        rudder_command: "rudder_command".into(),
        sea_state: Some("sea_state".into()),
        heading_measured: "heading_measured".into(),
        conversion: None,
    }
}

fn master(root: &Path, plant: (&str, &str, &str)) -> Master {
    let (id, xml, crate_name) = plant;
    let plant = Fmu::open(&fmu_dir(root, id, xml, crate_name), "plant", false, None).unwrap();
    let controller_xml = checked_in("AuvHeadingController");
    let controller_dir = fmu_dir(
        root,
        "AuvHeadingController",
        &controller_xml,
        "fmu_controller",
    );
    let controller = Fmu::open(&controller_dir, "controller", false, None).unwrap();
    Master::new(plant, controller, &roles()).unwrap()
}

/// Run `steps` steps of 0.01 s with a 30 deg reference; the records are returned.
fn run(
    master: &mut Master,
    steps: usize,
    parameters: &[ParameterGroup],
) -> Result<Vec<Vec<f64>>, cosim_engine::RunFailure> {
    run_recording(master, steps, 1, parameters)
}

/// [`run`] recording every `stride`-th exchange (records sized for
/// `steps / stride + 1` rows).
fn run_recording(
    master: &mut Master,
    steps: usize,
    stride: usize,
    parameters: &[ParameterGroup],
) -> Result<Vec<Vec<f64>>, cosim_engine::RunFailure> {
    let rows = steps + 1;
    let recorded_rows = steps / stride.max(1) + 1;
    let layout: Vec<usize> = master
        .layout()
        .iter()
        .map(|names| names.len() * recorded_rows)
        .collect();
    let mut real: Vec<Vec<f64>> = [0, 2, 5, 7].iter().map(|&i| vec![0.0; layout[i]]).collect();
    let mut int: Vec<Vec<i32>> = [1, 3, 4, 6, 8, 9]
        .iter()
        .map(|&i| vec![0; layout[i]])
        .collect();
    let reference = vec![30f64.to_radians(); rows];
    let sea = vec![1; rows];
    let spec = Run {
        start_time: 0.0,
        stop_time: steps as f64 * 0.01,
        step_size: 0.01,
        steps,
        record_stride: stride,
        reference: &reference,
        sea_state: &sea,
        controller_sea_state: &sea,
        parameters,
    };
    let [r0, r1, r2, r3] = &mut real[..] else {
        unreachable!()
    };
    let [i0, i1, i2, i3, i4, i5] = &mut int[..] else {
        unreachable!()
    };
    let mut records = Records {
        real: [r0, r1, r2, r3],
        integer: [i0, i1, i2, i3, i4, i5],
    };
    master.run(&spec, &mut records)?;
    Ok(real)
}

fn fault(kind: i64, at: f64) -> Vec<ParameterGroup> {
    vec![ParameterGroup {
        target: Target::Plant,
        values: vec![
            ("fault".into(), Value::Integer(kind)),
            ("fault_time".into(), Value::Real(at)),
        ],
    }]
}

#[test]
fn the_project_pair_runs_and_turns_toward_the_reference() {
    let root = tempdir("pair");
    let plant_xml = checked_in("AuvHeadingPlant");
    let mut m = master(&root, ("AuvHeadingPlant", &plant_xml, "fmu_plant"));
    m.measure = true;
    let records = run(&mut m, 3000, &[]).unwrap();
    let names = m.layout();
    let heading = names[2].iter().position(|n| n == "heading").unwrap();
    let width = names[2].len();
    let last = records[1][3000 * width + heading].to_degrees();
    assert!((last - 30.0).abs() < 2.0, "heading after 30 s: {last} deg");
    // A second run starts with fmi2Reset and gives the same samples.
    let again = run(&mut m, 3000, &[]).unwrap();
    assert_eq!(records, again);
}

#[test]
fn a_record_stride_keeps_every_strideth_exchange_and_must_divide_the_steps() {
    let root = tempdir("stride");
    let plant_xml = checked_in("AuvHeadingPlant");
    let mut m = master(&root, ("AuvHeadingPlant", &plant_xml, "fmu_plant"));
    let every = run(&mut m, 600, &[]).unwrap();
    let thinned = run_recording(&mut m, 600, 10, &[]).unwrap();
    for (block, (all, kept)) in [0usize, 2, 5, 7].iter().zip(every.iter().zip(&thinned)) {
        let width = m.layout()[*block].len();
        let expected: Vec<f64> = all
            .chunks(width.max(1))
            .step_by(10)
            .flatten()
            .copied()
            .collect();
        assert_eq!(kept.len(), 61 * width, "{}", BLOCKS[*block]);
        if width > 0 {
            assert_eq!(kept, &expected, "{}", BLOCKS[*block]);
        }
    }
    for stride in [0, 7] {
        let failure = run_recording(&mut m, 600, stride, &[]).unwrap_err();
        assert!(
            failure.message.contains("record_stride"),
            "{}",
            failure.message
        );
    }
}

#[test]
fn an_fmu_error_mid_run_names_the_phase_the_time_and_the_fmu_log() {
    let root = tempdir("error");
    let mut m = master(&root, ("FaultyPlant", &faulty_xml(), "fmu_faults"));
    let failure = run(&mut m, 500, &fault(1, 2.0)).unwrap_err();
    assert_eq!(failure.phase, Phase::PlantDoStep);
    assert_eq!(failure.step, 200);
    assert!((failure.time - 2.0).abs() < 1e-9, "{}", failure.time);
    assert_eq!(failure.status, 3);
    assert!(
        failure.message.contains("fault 1 at t = 2"),
        "{}",
        failure.message
    );
    // The engine stays usable: the next run (without the fault) completes.
    run(&mut m, 100, &[]).unwrap();
}

#[test]
fn a_nan_output_stops_the_run_before_the_controller_sees_it() {
    let root = tempdir("nan");
    let mut m = master(&root, ("FaultyPlant", &faulty_xml(), "fmu_faults"));
    let failure = run(&mut m, 500, &fault(2, 1.0)).unwrap_err();
    assert_eq!(failure.phase, Phase::SettingControllerInputs);
    assert_eq!(failure.step, 100);
    assert!(
        failure.message.contains("measured heading is not finite"),
        "{}",
        failure.message
    );
}

#[test]
fn a_refused_parameter_is_reported_with_the_fmus_reason() {
    let root = tempdir("refused");
    let mut m = master(&root, ("FaultyPlant", &faulty_xml(), "fmu_faults"));
    let failure = run(&mut m, 10, &fault(7, 0.0)).unwrap_err();
    assert_eq!(failure.phase, Phase::SettingParameters);
    assert!(
        failure
            .message
            .contains("fault (vr 100) = 7 is outside [0, 3]"),
        "{}",
        failure.message
    );
    let unknown = vec![ParameterGroup {
        target: Target::Controller,
        values: vec![("no_such".into(), Value::Real(1.0))],
    }];
    let failure = run(&mut m, 10, &unknown).unwrap_err();
    assert!(
        failure.message.contains("has no variable \"no_such\""),
        "{}",
        failure.message
    );
}

#[test]
fn fmus_the_engine_cannot_host_are_refused_with_a_clear_error() {
    let root = tempdir("refuse");
    let python = faulty_xml().replace("generationTool=\"", "generationTool=\"PythonFMU 0.6.5 ");
    let dir = fmu_dir(&root, "FaultyPlant", &python, "fmu_faults");
    let error = Fmu::open(&dir, "plant", false, None).err().unwrap();
    assert!(error.contains("Python master"), "{error}");
    let fmi3 = faulty_xml().replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
    std::fs::write(dir.join("modelDescription.xml"), fmi3).unwrap();
    let error = Fmu::open(&dir, "plant", false, None).err().unwrap();
    assert!(error.contains("FMI version 3.0"), "{error}");
}
