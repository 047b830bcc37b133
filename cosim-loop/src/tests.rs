//! The loop against two mock FMUs that log every call: order of the calls,
//! values exchanged, change-only Integer inputs, records, failure reports.

use super::*;
use std::cell::RefCell;

thread_local! {
    /// Calls of both mocks, in order.
    static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

fn log(entry: String) {
    LOG.with(|l| l.borrow_mut().push(entry));
}

fn take_log() -> Vec<String> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

/// A mock instance: Real and Integer variables indexed by value reference.
/// Plant: `real[0]` heading_measured, `real[1]` heading, `real[2]` rudder
/// input, `int[0]` step counter output, `int[1]` sea_state input, `int[2]`
/// a Boolean output.  Controller: `real[0]` reference, `real[1]`
/// heading_measured, `real[2]` rudder output, `int[0]` sea_state input,
/// `int[1]` sea state used (output), `int[2]` a Boolean output.
struct Mock {
    name: &'static str,
    real: [f64; 3],
    int: [i32; 3],
    calls: usize,
    /// Fail the call with this (0-based) number with `fail_status`.
    fail_call: Option<usize>,
    fail_status: c_int,
    /// Status of every call that does not fail (0 or `fmi2Warning`).
    ok_status: c_int,
}

impl Mock {
    fn new(name: &'static str) -> Self {
        Self {
            name,
            real: [0.0; 3],
            int: [0; 3],
            calls: 0,
            fail_call: None,
            fail_status: 3,
            ok_status: 0,
        }
    }

    fn status(&mut self) -> c_int {
        let n = self.calls;
        self.calls += 1;
        if self.fail_call == Some(n) {
            self.fail_status
        } else {
            self.ok_status
        }
    }
}

unsafe fn mock<'a>(c: Component) -> &'a mut Mock {
    &mut *c.cast::<Mock>()
}

unsafe fn refs<'a>(vr: *const u32, n: usize) -> &'a [u32] {
    std::slice::from_raw_parts(vr, n)
}

unsafe extern "C" fn get_real(c: Component, vr: *const u32, n: usize, v: *mut f64) -> c_int {
    let m = mock(c);
    if m.name == "controller" {
        m.real[2] = 0.5 * (m.real[0] - m.real[1]); // direct feed-through law
        m.int[1] = m.int[0];
    }
    for (i, &r) in refs(vr, n).iter().enumerate() {
        v.add(i).write(m.real[r as usize]);
    }
    log(format!("{}.GetReal{:?}", m.name, refs(vr, n)));
    m.status()
}

unsafe extern "C" fn get_integer(c: Component, vr: *const u32, n: usize, v: *mut i32) -> c_int {
    let m = mock(c);
    for (i, &r) in refs(vr, n).iter().enumerate() {
        v.add(i).write(m.int[r as usize]);
    }
    log(format!("{}.GetInteger{:?}", m.name, refs(vr, n)));
    m.status()
}

unsafe extern "C" fn get_boolean(c: Component, vr: *const u32, n: usize, v: *mut c_int) -> c_int {
    let m = mock(c);
    for (i, &r) in refs(vr, n).iter().enumerate() {
        v.add(i).write(m.int[r as usize] & 1);
    }
    log(format!("{}.GetBoolean{:?}", m.name, refs(vr, n)));
    m.status()
}

unsafe extern "C" fn set_real(c: Component, vr: *const u32, n: usize, v: *const f64) -> c_int {
    let m = mock(c);
    let values: Vec<f64> = (0..n).map(|i| v.add(i).read()).collect();
    for (i, &r) in refs(vr, n).iter().enumerate() {
        m.real[r as usize] = values[i];
    }
    log(format!("{}.SetReal{:?}={:?}", m.name, refs(vr, n), values));
    m.status()
}

unsafe extern "C" fn set_integer(c: Component, vr: *const u32, n: usize, v: *const i32) -> c_int {
    let m = mock(c);
    let values: Vec<i32> = (0..n).map(|i| v.add(i).read()).collect();
    for (i, &r) in refs(vr, n).iter().enumerate() {
        m.int[r as usize] = values[i];
    }
    log(format!(
        "{}.SetInteger{:?}={:?}",
        m.name,
        refs(vr, n),
        values
    ));
    m.status()
}

unsafe extern "C" fn do_step(c: Component, t: f64, h: f64, no_prior: c_int) -> c_int {
    let m = mock(c);
    if m.name == "plant" {
        m.real[1] += m.real[2] * h;
        m.real[0] = m.real[1];
        m.int[0] += 1;
    }
    log(format!(
        "{}.DoStep({:?},{:?},{})",
        m.name,
        t.to_bits(),
        h,
        no_prior
    ));
    m.status()
}

fn fmu(m: &mut Mock) -> Fmu {
    Fmu {
        component: (m as *mut Mock).cast(),
        get_real: Some(get_real),
        get_integer: Some(get_integer),
        get_boolean: Some(get_boolean),
        set_real: Some(set_real),
        set_integer: Some(set_integer),
        do_step: Some(do_step),
    }
}

/// Value buffers, value references and records of every block, as the
/// Python master lays them out.
struct Rig {
    n: usize,
    plant: Mock,
    controller: Mock,
    vr: Vec<Vec<u32>>,
    real: Vec<Vec<f64>>,
    int: Vec<Vec<i32>>,
    real_rec: Vec<Vec<f64>>,
    int_rec: Vec<Vec<i32>>,
    reference: Vec<f64>,
    sea_state: Vec<i32>,
    controller_sea_state: Vec<i32>,
    plant_has_sea_state: bool,
    int_inputs_set: bool,
    t0: f64,
    h: f64,
}

// Block numbers: Real 0 p_out, 1 c_out, 2 p_in, 3 c_in; Integer 0 p_out,
// 1 p_out Boolean, 2 c_out, 3 c_out Boolean, 4 p_in, 5 c_in.
const REAL_VR: [&[u32]; 4] = [&[0, 1], &[2], &[2], &[0, 1]];
const INT_VR: [&[u32]; 6] = [&[0], &[2], &[1], &[2], &[1], &[0]];

impl Rig {
    fn new(n: usize) -> Self {
        let mut vr: Vec<Vec<u32>> = REAL_VR.iter().map(|v| v.to_vec()).collect();
        vr.extend(INT_VR.iter().map(|v| v.to_vec()));
        Self {
            n,
            plant: Mock::new("plant"),
            controller: Mock::new("controller"),
            vr,
            real: REAL_VR.iter().map(|v| vec![0.0; v.len()]).collect(),
            int: INT_VR.iter().map(|v| vec![0; v.len()]).collect(),
            real_rec: REAL_VR
                .iter()
                .map(|v| vec![f64::NAN; (n + 1) * v.len()])
                .collect(),
            int_rec: INT_VR.iter().map(|v| vec![-7; (n + 1) * v.len()]).collect(),
            reference: (0..=n).map(|k| 0.1 * k as f64).collect(),
            sea_state: vec![0; n + 1],
            controller_sea_state: vec![0; n + 1],
            plant_has_sea_state: true,
            int_inputs_set: true,
            t0: 0.25,
            h: 0.01,
        }
    }

    fn args(&mut self) -> LoopArgs {
        fn real(rig: &mut Rig, i: usize) -> Block<f64> {
            Block {
                vr: rig.vr[i].as_ptr(),
                values: rig.real[i].as_mut_ptr(),
                len: rig.real[i].len(),
                record: rig.real_rec[i].as_mut_ptr(),
            }
        }
        fn int(rig: &mut Rig, i: usize) -> Block<i32> {
            Block {
                vr: rig.vr[4 + i].as_ptr(),
                values: rig.int[i].as_mut_ptr(),
                len: rig.int[i].len(),
                record: rig.int_rec[i].as_mut_ptr(),
            }
        }
        let mut plant_in_integer = int(self, 4);
        if !self.plant_has_sea_state {
            plant_in_integer.len = 0;
        }
        LoopArgs {
            plant: fmu(&mut self.plant),
            controller: fmu(&mut self.controller),
            plant_out_real: real(self, 0),
            plant_out_integer: int(self, 0),
            plant_out_boolean: int(self, 1),
            controller_out_real: real(self, 1),
            controller_out_integer: int(self, 2),
            controller_out_boolean: int(self, 3),
            plant_in_real: real(self, 2),
            plant_in_integer,
            controller_in_real: real(self, 3),
            controller_in_integer: int(self, 5),
            i_measured: 0,
            i_rudder: 0,
            reference: self.reference.as_ptr(),
            sea_state: self.sea_state.as_ptr(),
            controller_sea_state: self.controller_sea_state.as_ptr(),
            t0: self.t0,
            h: self.h,
            n: self.n,
            int_inputs_set: c_int::from(self.int_inputs_set),
        }
    }

    fn run(&mut self) -> (c_int, LoopOutcome) {
        let args = self.args();
        let mut outcome = LoopOutcome::default();
        take_log();
        let code = unsafe { cosim_loop_run(&args, &mut outcome) };
        (code, outcome)
    }
}

fn exchange_log(reference: f64, heading: f64, rudder: f64) -> Vec<String> {
    vec![
        "plant.GetReal[0, 1]".to_string(),
        "plant.GetInteger[0]".to_string(),
        "plant.GetBoolean[2]".to_string(),
        format!("controller.SetReal[0, 1]=[{reference:?}, {heading:?}]"),
        "controller.GetReal[2]".to_string(),
        "controller.GetInteger[1]".to_string(),
        "controller.GetBoolean[2]".to_string(),
        format!("plant.SetReal[2]=[{rudder:?}]"),
    ]
}

#[test]
fn calls_in_the_order_of_the_python_loop() {
    let mut rig = Rig::new(2);
    let (code, outcome) = rig.run();
    assert_eq!(code, RUN_COMPLETED);
    assert_eq!(
        outcome,
        LoopOutcome {
            step: 2,
            int_inputs_set: 1,
            ..LoopOutcome::default()
        }
    );
    let log = take_log();
    // Sea state 0 everywhere and already set: no SetInteger at all.
    let mut want = Vec::new();
    let mut heading = 0.0;
    for k in 0..=2usize {
        let reference = 0.1 * k as f64;
        let rudder = 0.5 * (reference - heading);
        want.extend(exchange_log(reference, heading, rudder));
        if k < 2 {
            let t = 0.25 + (k as f64) * 0.01;
            want.push(format!("controller.DoStep({:?},0.01,1)", t.to_bits()));
            want.push(format!("plant.DoStep({:?},0.01,1)", t.to_bits()));
            heading += rudder * 0.01;
        }
    }
    assert_eq!(log, want);
    // Records: row k holds the values exchanged at k.
    assert_eq!(rig.real_rec[3][2..4], [0.1, 0.0]);
    assert_eq!(rig.int_rec[0], [0, 1, 2]);
    assert_eq!(rig.real_rec[1][1], 0.5 * 0.1);
}

#[test]
fn integer_inputs_are_set_when_the_code_changes_or_after_a_reset() {
    let mut rig = Rig::new(3);
    rig.int_inputs_set = false;
    rig.sea_state = vec![2, 2, 5, 5];
    rig.controller_sea_state = vec![-1, -1, -1, 4];
    let (code, _) = rig.run();
    assert_eq!(code, RUN_COMPLETED);
    let sets: Vec<String> = take_log()
        .into_iter()
        .filter(|s| s.contains("SetInteger"))
        .collect();
    assert_eq!(
        sets,
        [
            "controller.SetInteger[0]=[-1]",
            "plant.SetInteger[1]=[2]",
            "plant.SetInteger[1]=[5]",
            "controller.SetInteger[0]=[4]",
        ]
    );
    assert_eq!(rig.int_rec[4], [2, 2, 5, 5]);
    assert_eq!(rig.int_rec[5], [-1, -1, -1, 4]);
    assert_eq!(rig.int_rec[2], [-1, -1, -1, 4]); // the controller's echo
}

#[test]
fn a_plant_without_sea_state_input_gets_no_set_integer() {
    let mut rig = Rig::new(1);
    rig.plant_has_sea_state = false;
    rig.int_inputs_set = false;
    rig.sea_state = vec![3, 4];
    let (code, _) = rig.run();
    assert_eq!(code, RUN_COMPLETED);
    assert!(!take_log().iter().any(|s| s.starts_with("plant.SetInteger")));
    assert_eq!(rig.int_rec[4], [-7, -7]); // an empty block is not recorded
}

#[test]
fn a_failed_call_reports_step_phase_function_and_status() {
    // Plant calls per step: 3 gets + SetReal + DoStep = 5; call 2*5 + 3 is
    // the SetReal of step 2 (0-based count).
    let mut rig = Rig::new(4);
    rig.plant.fail_call = Some(2 * 5 + 3);
    let (code, outcome) = rig.run();
    assert_eq!(code, RUN_FAILED);
    assert_eq!(
        outcome,
        LoopOutcome {
            step: 2,
            phase: phase::SETTING_PLANT_INPUTS,
            function: function::SET_REAL,
            status: 3,
            int_inputs_set: 1,
        }
    );
    // Rows 0 and 1 recorded, row 2 not.
    assert!(rig.real_rec[0][..4].iter().all(|v| v.is_finite()));
    assert!(rig.real_rec[0][4..].iter().all(|v| v.is_nan()));
    assert!(take_log().last().unwrap().starts_with("plant.SetReal"));

    // Controller call 4 * 1 + 4: fmi2DoStep at step 1 (5 controller calls a step).
    let mut rig = Rig::new(4);
    rig.controller.fail_call = Some(5 + 4);
    rig.controller.fail_status = 4;
    let (code, outcome) = rig.run();
    assert_eq!(code, RUN_FAILED);
    assert_eq!(
        (
            outcome.step,
            outcome.phase,
            outcome.function,
            outcome.status
        ),
        (1, phase::CONTROLLER_DO_STEP, function::DO_STEP, 4)
    );
    assert!(rig.real_rec[0][2..4].iter().all(|v| v.is_finite())); // row 1 recorded before the step
}

#[test]
fn warnings_and_discard_are_told_apart_as_fmpy_does() {
    let mut rig = Rig::new(3);
    rig.plant.ok_status = FMI2_WARNING;
    rig.controller.ok_status = FMI2_WARNING;
    assert_eq!(rig.run().0, RUN_COMPLETED);

    let mut rig = Rig::new(3);
    rig.plant.fail_call = Some(0);
    rig.plant.fail_status = 2; // fmi2Discard
    let (code, outcome) = rig.run();
    assert_eq!(code, RUN_FAILED);
    assert_eq!(
        (
            outcome.step,
            outcome.phase,
            outcome.function,
            outcome.status
        ),
        (0, phase::READING_PLANT_OUTPUTS, function::GET_REAL, 2)
    );
    assert_eq!(outcome.int_inputs_set, 1); // unchanged from the argument
}

#[test]
fn bad_arguments_are_refused_before_any_call() {
    let mut rig = Rig::new(2);
    let mut args = rig.args();
    args.i_measured = 2;
    let mut outcome = LoopOutcome {
        step: 9,
        ..LoopOutcome::default()
    };
    take_log();
    assert_eq!(
        unsafe { cosim_loop_run(&args, &mut outcome) },
        RUN_INVALID_ARGUMENTS
    );
    assert_eq!(outcome, LoopOutcome::default());

    let mut args = rig.args();
    args.controller.do_step = None;
    assert_eq!(
        unsafe { cosim_loop_run(&args, &mut outcome) },
        RUN_INVALID_ARGUMENTS
    );

    let mut args = rig.args();
    args.reference = ptr::null();
    assert_eq!(
        unsafe { cosim_loop_run(&args, &mut outcome) },
        RUN_INVALID_ARGUMENTS
    );

    let mut args = rig.args();
    args.controller_in_real.len = 1;
    assert_eq!(
        unsafe { cosim_loop_run(&args, &mut outcome) },
        RUN_INVALID_ARGUMENTS
    );

    let args = rig.args();
    assert_eq!(
        unsafe { cosim_loop_run(&args, ptr::null_mut()) },
        RUN_INVALID_ARGUMENTS
    );
    assert_eq!(
        unsafe { cosim_loop_run(ptr::null(), &mut outcome) },
        RUN_INVALID_ARGUMENTS
    );
    assert!(take_log().is_empty());
}

#[test]
fn zero_steps_is_one_exchange_and_no_step() {
    let mut rig = Rig::new(0);
    let (code, outcome) = rig.run();
    assert_eq!((code, outcome.step), (RUN_COMPLETED, 0));
    let log = take_log();
    assert_eq!(log.len(), 8);
    assert!(!log.iter().any(|s| s.contains("DoStep")));
}

#[test]
fn layout_helpers() {
    assert_eq!(cosim_loop_abi_version(), ABI_VERSION);
    assert_eq!(cosim_loop_args_size(), std::mem::size_of::<LoopArgs>());
    assert_eq!(
        cosim_loop_outcome_size(),
        std::mem::size_of::<LoopOutcome>()
    );
}
