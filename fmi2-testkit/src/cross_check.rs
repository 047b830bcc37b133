//! Replays an FMI cross-check case (`<id>_in.csv`, `<id>_ref.opt`) through a
//! binary's C ABI exactly as `fmpy simulate` does, and compares every output
//! with `<id>_ref.csv` bit for bit.
//!
//! The committed references were recorded by FMPy from the Linux binary. A
//! binary that reproduces them bit for bit on another platform or CPU proves
//! that the models do not depend on the platform's math library: the
//! project's determinism guarantee. To be bit-exact the replay copies FMPy's
//! co-simulation loop: communication points `start + n h`, step sizes as
//! their differences, inputs applied before each step by FMPy's
//! interpolation rule (weights `w0 = (t1 - t) / (t1 - t0)`, `w1 = 1 - w0`;
//! right-hand values at repeated times; discrete inputs held), and
//! `math.isclose` with its default relative tolerance 1e-9.

use crate::loader::{Library, Slave};
use fmi2::model::Model;
use fmi2::variables::{Access, Causality, Variability};
use fmi2::Status;
use std::path::Path;

/// One CSV table: the header and the rows, every value parsed as f64
/// (integers are exact).
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let names = lines
            .next()
            .ok_or_else(|| format!("{}: empty", path.display()))?
            .split(',')
            .map(|n| n.trim().trim_matches('"').to_string())
            .collect::<Vec<_>>();
        let rows = lines
            .enumerate()
            .map(|(i, line)| {
                line.split(',')
                    .map(|cell| {
                        cell.trim().parse::<f64>().map_err(|e| {
                            format!("{}: line {}: {cell:?}: {e}", path.display(), i + 2)
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Table { names, rows })
    }

    fn column(&self, index: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[index]).collect()
    }
}

/// `math.isclose(a, b)` with its defaults (rel_tol 1e-9, abs_tol 0).
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Where `time` falls in `t` (FMPy's first cases of both interpolations):
/// `Err(value)` where the signal is held (one sample, before the first or
/// after the last), otherwise `Ok(i0)`, numpy's `searchsorted(t, time)`.
fn bracket(t: &[f64], v: &[f64], time: f64) -> Result<usize, f64> {
    let n = t.len();
    if n < 2 {
        return Err(v[0]);
    }
    match t.partition_point(|&x| x < time) {
        0 => Err(v[0]),
        i0 if i0 == n => Err(v[n - 1]),
        i0 => Ok(i0),
    }
}

/// FMPy's `Input.interpolate` for a continuous signal.
fn interpolate_continuous(t: &[f64], v: &[f64], time: f64, after_event: bool) -> f64 {
    let n = t.len();
    let i0 = match bracket(t, v, time) {
        Ok(i0) => i0,
        Err(held) => return held,
    };
    if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
        let mut i = i0;
        if after_event {
            while i < n - 1 && isclose(t[i], t[i + 1]) {
                i += 1;
            }
        }
        return v[i];
    }
    let (i0, i1) = (i0 - 1, i0);
    let w0 = (t[i1] - time) / (t[i1] - t[i0]);
    let w1 = 1.0 - w0;
    w0 * v[i0] + w1 * v[i1]
}

/// FMPy's `Input.interpolate` for a discrete signal (held, right-hand value
/// after an event).
fn interpolate_discrete(t: &[f64], v: &[f64], time: f64, after_event: bool) -> f64 {
    let n = t.len();
    let mut i = match bracket(t, v, time) {
        Ok(i0) => i0 - 1,
        Err(held) => return held,
    };
    if after_event {
        while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
            i += 1;
        }
    }
    v[i]
}

/// An input column bound to its variable.
struct Input {
    value_reference: u32,
    integer: bool,
    discrete: bool,
    values: Vec<f64>,
}

/// A cross-check case: the three files of `<folder>/<model identifier>_*`.
pub struct Case {
    inputs: Table,
    reference: Table,
    start: f64,
    stop: f64,
    step: f64,
    tolerance: f64,
}

impl Case {
    pub fn read(folder: &Path, model_identifier: &str) -> Result<Case, String> {
        let file = |suffix: &str| folder.join(format!("{model_identifier}_{suffix}"));
        let options_path = file("ref.opt");
        let options = std::fs::read_to_string(&options_path)
            .map_err(|e| format!("{}: {e}", options_path.display()))?;
        let option = |key: &str| -> Result<f64, String> {
            options
                .lines()
                .find_map(|l| l.split_once(',').filter(|(k, _)| k.trim() == key))
                .ok_or_else(|| format!("{}: no {key}", options_path.display()))?
                .1
                .trim()
                .parse()
                .map_err(|e| format!("{}: {key}: {e}", options_path.display()))
        };
        Ok(Case {
            inputs: Table::read(&file("in.csv"))?,
            reference: Table::read(&file("ref.csv"))?,
            start: option("StartTime")?,
            stop: option("StopTime")?,
            step: option("StepSize")?,
            tolerance: option("RelTol")?,
        })
    }
}

/// The first difference between a replay and the reference.
#[derive(Debug)]
pub struct Mismatch {
    pub row: usize,
    pub time: f64,
    pub variable: String,
    pub expected: f64,
    pub got: f64,
}

/// Replay `case` on `library` (an FMU of model `M`) and compare every output
/// of the reference bit for bit; returns the number of values compared.
pub fn replay<M: Model>(library: &Path, case: &Case) -> Result<usize, String> {
    let lib = Library::load(library)?;
    let slave = Slave::instantiate(&lib, "cross-check", M::GUID, false)
        .map_err(|log| format!("fmi2Instantiate failed: {log:?}"))?;
    let variable = |name: &str| {
        M::VARIABLES
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| format!("{} has no variable {name}", M::MODEL_IDENTIFIER))
    };
    let times = case.inputs.column(0);
    let inputs = case.inputs.names[1..]
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let v = variable(name)?;
            if v.causality != Causality::Input {
                return Err(format!("{name} is not an input"));
            }
            let integer = !matches!(v.access, Access::Real { .. });
            Ok(Input {
                value_reference: v.value_reference,
                integer,
                discrete: integer || v.variability != Variability::Continuous,
                values: case.inputs.column(i + 1),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let outputs = case.reference.names[1..]
        .iter()
        .map(|name| {
            let v = variable(name)?;
            Ok((
                name.as_str(),
                v.value_reference,
                !matches!(v.access, Access::Real { .. }),
            ))
        })
        .collect::<Result<Vec<_>, String>>()?;
    let events = input_events(&times, &inputs);

    let check = |what: &str, status: Status| -> Result<(), String> {
        if status == Status::Ok {
            Ok(())
        } else {
            Err(format!("{what}: {status:?}: {:?}", slave.take_log()))
        }
    };
    let apply = |time: f64, after_event: bool| -> Result<(), String> {
        for input in &inputs {
            let value = if input.discrete {
                interpolate_discrete(&times, &input.values, time, after_event)
            } else {
                interpolate_continuous(&times, &input.values, time, after_event)
            };
            let status = if input.integer {
                slave.set_integer(&[input.value_reference], &[value as i32])
            } else {
                slave.set_real(&[input.value_reference], &[value])
            };
            check("setting an input", status)?;
        }
        Ok(())
    };
    let mut compared = 0;
    let mut sample = |row: usize, time: f64| -> Result<(), String> {
        let expected = case
            .reference
            .rows
            .get(row)
            .ok_or_else(|| format!("the reference ends before t = {time}"))?;
        if expected[0].to_bits() != time.to_bits() {
            return Err(format!("row {row}: time {time} against {}", expected[0]));
        }
        for (k, &(name, vr, integer)) in outputs.iter().enumerate() {
            let got = if integer {
                f64::from(slave.get_integer(&[vr]).1[0])
            } else {
                slave.get_real(&[vr]).1[0]
            };
            if got.to_bits() != expected[k + 1].to_bits() {
                return Err(format!(
                    "{:?}",
                    Mismatch {
                        row,
                        time,
                        variable: name.to_string(),
                        expected: expected[k + 1],
                        got,
                    }
                ));
            }
            compared += 1;
        }
        Ok(())
    };

    // fmpy.simulate_fmu, FMI 2.0 co-simulation.
    let mut time = case.start;
    check(
        "fmi2SetupExperiment",
        slave.setup_experiment(Some(case.tolerance), time, Some(case.stop)),
    )?;
    check(
        "fmi2EnterInitializationMode",
        slave.enter_initialization_mode(),
    )?;
    apply(time, false)?;
    check(
        "fmi2ExitInitializationMode",
        slave.exit_initialization_mode(),
    )?;
    let mut row = 0;
    sample(row, time)?;
    let mut regular_steps = 0u32;
    while !(time > case.stop || isclose(time, case.stop)) {
        let next_regular = case.start + f64::from(regular_steps + 1) * case.step;
        let mut next = next_regular;
        // Our FMUs take variable communication steps: FMPy stops at input events.
        if let Some(&event) = events.iter().find(|&&t| t > time && !isclose(t, time)) {
            if next > event && !isclose(next, event) {
                next = event;
            }
        }
        if next > case.stop && !isclose(next, case.stop) {
            next = case.stop;
        }
        apply(time, true)?;
        check("fmi2DoStep", slave.do_step(time, next - time))?;
        time = next;
        row += 1;
        sample(row, time)?;
        if isclose(time, next_regular) {
            regular_steps += 1;
        }
    }
    if row + 1 != case.reference.rows.len() {
        return Err(format!(
            "the replay ended at row {row}, the reference has {} rows",
            case.reference.rows.len()
        ));
    }
    Ok(compared)
}

/// The check of the FMU crates' ABI tests: `M`'s committed case under
/// `interop/cross_check/<model identifier>/`, replayed on `library`,
/// reproduces the reference bit for bit (panics with the first difference).
pub fn committed_reference_reproduced<M: Model>(library: &Path) {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../interop/cross_check")
        .join(M::MODEL_IDENTIFIER);
    let case = Case::read(&folder, M::MODEL_IDENTIFIER).unwrap_or_else(|e| panic!("{e}"));
    match replay::<M>(library, &case) {
        Ok(compared) => println!(
            "{}: {compared} output values equal to {} bit for bit",
            library.display(),
            folder.display()
        ),
        Err(e) => panic!("{}: {e}", library.display()),
    }
}

/// FMPy's `Input.findEvents`: repeated times, and the times at which a
/// discrete input changes.
fn input_events(times: &[f64], inputs: &[Input]) -> Vec<f64> {
    let mut events: Vec<f64> = times
        .windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0])
        .collect();
    for input in inputs.iter().filter(|i| i.discrete) {
        for (k, w) in input.values.windows(2).enumerate() {
            if w[0] != w[1] {
                events.push(times[k + 1]);
            }
        }
    }
    events.sort_by(f64::total_cmp);
    events.dedup();
    events
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_follows_fmpy() {
        let t = [0.0, 0.1, 0.2, 0.2, 0.3];
        let v = [1.0, 2.0, 3.0, 5.0, 7.0];
        // Exactly on a sample: the sample.
        assert_eq!(interpolate_continuous(&t, &v, 0.1, true), 2.0);
        // FMPy's 3 * 0.1 is past 0.3's neighbour 0.2: interpolated, not held.
        let w0 = (0.3 - 0.25) / (0.3 - 0.2);
        assert_eq!(
            interpolate_continuous(&t, &v, 0.25, true),
            w0 * 5.0 + (1.0 - w0) * 7.0
        );
        // A repeated time: left-hand value before the event, right-hand after.
        assert_eq!(interpolate_continuous(&t, &v, 0.2, false), 3.0);
        assert_eq!(interpolate_continuous(&t, &v, 0.2, true), 5.0);
        // Held before the first and after the last sample.
        assert_eq!(interpolate_continuous(&t, &v, -1.0, true), 1.0);
        assert_eq!(interpolate_continuous(&t, &v, 9.0, true), 7.0);
        // Discrete: held from the left, the new value at (or within 1e-9 of) its time.
        assert_eq!(interpolate_discrete(&t, &v, 0.15, true), 2.0);
        assert_eq!(interpolate_discrete(&t, &v, 0.2 - 1e-12, true), 5.0);
        assert_eq!(interpolate_discrete(&t, &v, 0.2 - 1e-12, false), 2.0);
    }

    #[test]
    fn isclose_is_pythons() {
        assert!(isclose(0.0, 0.0));
        assert!(!isclose(0.0, 1e-300));
        assert!(isclose(1.0, 1.0 + 1e-10));
        assert!(!isclose(1.0, 1.0 + 1e-8));
    }
}
