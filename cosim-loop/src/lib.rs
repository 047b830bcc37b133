//! Compiled stepping loop of the Python co-simulation master.
//!
//! The master in `scripts/auvsim/cosim.py` (`ClosedLoop._loop` and
//! `ClosedLoop._exchange`) couples the plant and controller FMUs with about
//! ten FMI calls per communication step.  Made from Python through ctypes,
//! each call costs a couple of microseconds of interpreter and argument
//! conversion overhead, several times what the FMUs themselves need for a
//! step; campaigns of thousands of runs spend most of their time there.
//!
//! [`cosim_loop_run`] makes exactly the same calls from native code: the
//! Python master resolves everything once (the C functions of both FMUs as
//! FMPy loaded them, the component pointers, the value references and value
//! buffers of every value block, the per-step reference and sea-state
//! series, the record buffers) and hands it over in one [`LoopArgs`].  The
//! loop mirrors `ClosedLoop._loop` step for step, in the same order and with
//! the same values (plain copies of `f64`/`i32`, the communication point
//! computed as `t0 + (k as f64) * h` like Python's `t0 + k * h`), so its
//! results are bit-identical to the Python loop's, which stays the reference
//! implementation.
//!
//! At each communication point `k = 0 ..= n`:
//!
//! 1. read all plant outputs (Real, Integer, Boolean blocks);
//! 2. set the controller inputs `heading_reference = reference[k]`,
//!    `heading_measured = plant Real output [i_measured]`, then the Integer
//!    `sea_state = controller_sea_state[k]` if it differs from the value
//!    last set (or nothing was set since `fmi2Reset`);
//! 3. read all controller outputs;
//! 4. set the plant input `rudder_command = controller Real output
//!    [i_rudder]`, then the plant's Integer `sea_state = sea_state[k]`
//!    (if the plant has one) under the same rule as in step 2;
//! 5. record row `k` of every block that has a record buffer;
//! 6. if `k < n`: `fmi2DoStep(t0 + k h, h, fmi2True)` on the controller,
//!    then on the plant.
//!
//! A call returning a status above `fmi2Warning` stops the loop; the
//! [`LoopOutcome`] names the step, the phase and the function, so the master
//! can raise the same error as its Python loop.  The loop allocates nothing
//! and holds no global state (it is reentrant).

use std::ffi::{c_int, c_void};
use std::ptr;

/// Version of the [`LoopArgs`] / [`LoopOutcome`] layout; bump on any change.
pub const ABI_VERSION: u32 = 1;

/// `fmi2Warning`: statuses above it are failures (as FMPy checks them).
pub const FMI2_WARNING: c_int = 1;

/// `fmi2True`, the `noSetFMUStatePriorToCurrentPoint` argument of every step.
pub const FMI2_TRUE: c_int = 1;

/// [`cosim_loop_run`] return value: all `n + 1` exchanges and `n` steps done.
pub const RUN_COMPLETED: c_int = 0;
/// [`cosim_loop_run`] return value: an FMI call failed ([`LoopOutcome`] says which).
pub const RUN_FAILED: c_int = 1;
/// [`cosim_loop_run`] return value: the arguments were rejected; no FMI call was made.
pub const RUN_INVALID_ARGUMENTS: c_int = -1;

/// [`LoopOutcome::phase`] codes, the phases `ClosedLoop` names in its errors.
pub mod phase {
    use std::ffi::c_int;
    /// No failure.
    pub const NONE: c_int = 0;
    /// "reading the plant outputs"
    pub const READING_PLANT_OUTPUTS: c_int = 1;
    /// "setting the controller inputs"
    pub const SETTING_CONTROLLER_INPUTS: c_int = 2;
    /// "reading the controller outputs"
    pub const READING_CONTROLLER_OUTPUTS: c_int = 3;
    /// "setting the plant inputs"
    pub const SETTING_PLANT_INPUTS: c_int = 4;
    /// "controller fmi2DoStep"
    pub const CONTROLLER_DO_STEP: c_int = 5;
    /// "plant fmi2DoStep"
    pub const PLANT_DO_STEP: c_int = 6;
}

/// [`LoopOutcome::function`] codes: the FMI function that failed.
pub mod function {
    use std::ffi::c_int;
    /// No failure.
    pub const NONE: c_int = 0;
    /// `fmi2GetReal`
    pub const GET_REAL: c_int = 1;
    /// `fmi2GetInteger`
    pub const GET_INTEGER: c_int = 2;
    /// `fmi2GetBoolean`
    pub const GET_BOOLEAN: c_int = 3;
    /// `fmi2SetReal`
    pub const SET_REAL: c_int = 4;
    /// `fmi2SetInteger`
    pub const SET_INTEGER: c_int = 5;
    /// `fmi2DoStep`
    pub const DO_STEP: c_int = 6;
}

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2GetReal` / `fmi2GetInteger` / `fmi2GetBoolean` (`fmi2Boolean` is a C `int`).
pub type GetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *mut T) -> c_int;
/// `fmi2SetReal` / `fmi2SetInteger`.
pub type SetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *const T) -> c_int;
/// `fmi2DoStep`.
pub type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;

/// One FMU instance: its component and the C functions the loop calls.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Fmu {
    /// The instance's `fmi2Component`.
    pub component: Component,
    /// `fmi2GetReal`.
    pub get_real: Option<GetFn<f64>>,
    /// `fmi2GetInteger`.
    pub get_integer: Option<GetFn<i32>>,
    /// `fmi2GetBoolean`.
    pub get_boolean: Option<GetFn<c_int>>,
    /// `fmi2SetReal`.
    pub set_real: Option<SetFn<f64>>,
    /// `fmi2SetInteger`.
    pub set_integer: Option<SetFn<i32>>,
    /// `fmi2DoStep`.
    pub do_step: Option<DoStepFn>,
}

/// A value block of the Python master (`auvsim.slave.ValueBlock`): `len`
/// variables of one type, their value references and the value buffer the
/// FMI calls read or fill, plus the run's record of the block.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Block<T> {
    /// `len` value references.
    pub vr: *const u32,
    /// `len` values: the buffer passed to `fmi2Get*` / `fmi2Set*`.
    pub values: *mut T,
    /// Number of variables; 0: the block is skipped (no call, no record).
    pub len: usize,
    /// Row-major `(n + 1) x len` record (row `k` = the values after exchange
    /// `k`), or null: not recorded.
    pub record: *mut T,
}

/// Everything [`cosim_loop_run`] needs, resolved by the master beforehand.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct LoopArgs {
    /// The plant instance.
    pub plant: Fmu,
    /// The controller instance.
    pub controller: Fmu,
    /// Plant Real outputs (holds `heading_measured` at `i_measured`).
    pub plant_out_real: Block<f64>,
    /// Plant Integer outputs.
    pub plant_out_integer: Block<i32>,
    /// Plant Boolean outputs.
    pub plant_out_boolean: Block<c_int>,
    /// Controller Real outputs (holds `rudder_command` at `i_rudder`).
    pub controller_out_real: Block<f64>,
    /// Controller Integer outputs.
    pub controller_out_integer: Block<i32>,
    /// Controller Boolean outputs.
    pub controller_out_boolean: Block<c_int>,
    /// Plant Real input: `[rudder_command]` (length 1).
    pub plant_in_real: Block<f64>,
    /// Plant Integer input: `[sea_state]` (length 1) or empty (length 0).
    pub plant_in_integer: Block<i32>,
    /// Controller Real inputs: `[heading_reference, heading_measured]` (length 2).
    pub controller_in_real: Block<f64>,
    /// Controller Integer input: `[sea_state]` (length 1).
    pub controller_in_integer: Block<i32>,
    /// Index of `heading_measured` in `plant_out_real`.
    pub i_measured: usize,
    /// Index of `rudder_command` in `controller_out_real`.
    pub i_rudder: usize,
    /// `n + 1` heading references (rad), one per communication point.
    pub reference: *const f64,
    /// `n + 1` plant sea-state codes.
    pub sea_state: *const i32,
    /// `n + 1` controller sea-state codes (-1: unknown).
    pub controller_sea_state: *const i32,
    /// Start time (s).
    pub t0: f64,
    /// Communication step (s).
    pub h: f64,
    /// Number of steps: exchanges at `k = 0 ..= n`, `fmi2DoStep` for `k < n`.
    pub n: usize,
    /// Non-zero if the Integer inputs were set since the last `fmi2Reset`
    /// (by the initialization exchange): then they are set again only when
    /// the code changes, compared with the value in their buffer.
    pub int_inputs_set: c_int,
}

/// What [`cosim_loop_run`] reports back.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoopOutcome {
    /// The step reached: the failing one, or `n` after a complete run.
    pub step: usize,
    /// A [`phase`] code (`phase::NONE` unless a call failed).
    pub phase: c_int,
    /// A [`function`] code (`function::NONE` unless a call failed).
    pub function: c_int,
    /// The failing call's `fmi2Status` (0 unless a call failed).
    pub status: c_int,
    /// Non-zero if the Integer inputs have been set (the master's
    /// `_int_inputs_set` after the loop).
    pub int_inputs_set: c_int,
}

/// A failed call: its [`phase`], [`function`] code and status.
#[derive(Clone, Copy, Debug)]
struct Failure {
    phase: c_int,
    function: c_int,
    status: c_int,
}

/// The validated arguments with every function pointer resolved.
struct Resolved<'a> {
    args: &'a LoopArgs,
    plant: Functions,
    controller: Functions,
}

#[derive(Clone, Copy)]
struct Functions {
    component: Component,
    get_real: GetFn<f64>,
    get_integer: GetFn<i32>,
    get_boolean: GetFn<c_int>,
    set_real: SetFn<f64>,
    set_integer: SetFn<i32>,
    do_step: DoStepFn,
}

impl Functions {
    fn resolve(fmu: &Fmu) -> Option<Self> {
        Some(Self {
            component: fmu.component,
            get_real: fmu.get_real?,
            get_integer: fmu.get_integer?,
            get_boolean: fmu.get_boolean?,
            set_real: fmu.set_real?,
            set_integer: fmu.set_integer?,
            do_step: fmu.do_step?,
        })
    }
}

fn block_ok<T>(block: &Block<T>, n: usize) -> bool {
    block.len == 0
        || (!block.vr.is_null()
            && !block.values.is_null()
            && (block.record.is_null()
                || (n + 1)
                    .checked_mul(block.len)
                    .and_then(|count| count.checked_mul(std::mem::size_of::<T>()))
                    .is_some_and(|bytes| bytes <= isize::MAX as usize)))
}

impl<'a> Resolved<'a> {
    /// Check everything that can be checked without dereferencing a pointer
    /// the caller vouches for: lengths, indices, null pointers.
    fn new(args: &'a LoopArgs) -> Option<Self> {
        let plant = Functions::resolve(&args.plant)?;
        let controller = Functions::resolve(&args.controller)?;
        let n = args.n;
        let blocks_ok = n < usize::MAX
            && block_ok(&args.plant_out_real, n)
            && block_ok(&args.plant_out_integer, n)
            && block_ok(&args.plant_out_boolean, n)
            && block_ok(&args.controller_out_real, n)
            && block_ok(&args.controller_out_integer, n)
            && block_ok(&args.controller_out_boolean, n)
            && block_ok(&args.plant_in_real, n)
            && block_ok(&args.plant_in_integer, n)
            && block_ok(&args.controller_in_real, n)
            && block_ok(&args.controller_in_integer, n);
        let shapes_ok = args.i_measured < args.plant_out_real.len
            && args.i_rudder < args.controller_out_real.len
            && args.plant_in_real.len == 1
            && args.plant_in_integer.len <= 1
            && args.controller_in_real.len == 2
            && args.controller_in_integer.len == 1;
        let series_ok = !args.reference.is_null()
            && !args.sea_state.is_null()
            && !args.controller_sea_state.is_null();
        (blocks_ok && shapes_ok && series_ok).then_some(Self {
            args,
            plant,
            controller,
        })
    }

    /// Steps 1-6 for `k = 0 ..= n`; `outcome.step` follows `k`.
    ///
    /// # Safety
    /// The contract of [`cosim_loop_run`].
    unsafe fn run(&self, outcome: &mut LoopOutcome) -> Result<(), Failure> {
        let a = self.args;
        let mut int_inputs_set = a.int_inputs_set != 0;
        outcome.int_inputs_set = c_int::from(int_inputs_set);
        for k in 0..=a.n {
            outcome.step = k;
            self.exchange(k, &mut int_inputs_set)?;
            outcome.int_inputs_set = c_int::from(int_inputs_set);
            record(&a.plant_in_real, k);
            record(&a.plant_in_integer, k);
            record(&a.plant_out_real, k);
            record(&a.plant_out_integer, k);
            record(&a.plant_out_boolean, k);
            record(&a.controller_in_real, k);
            record(&a.controller_in_integer, k);
            record(&a.controller_out_real, k);
            record(&a.controller_out_integer, k);
            record(&a.controller_out_boolean, k);
            if k < a.n {
                // Python's `t0 + k * h`: k converted to float, times h, plus t0.
                let t = a.t0 + (k as f64) * a.h;
                let (c, p) = (&self.controller, &self.plant);
                check(
                    (c.do_step)(c.component, t, a.h, FMI2_TRUE),
                    phase::CONTROLLER_DO_STEP,
                    function::DO_STEP,
                )?;
                check(
                    (p.do_step)(p.component, t, a.h, FMI2_TRUE),
                    phase::PLANT_DO_STEP,
                    function::DO_STEP,
                )?;
            }
        }
        Ok(())
    }

    /// One exchange (steps 1-4), as `ClosedLoop._exchange` without conversion.
    ///
    /// # Safety
    /// The contract of [`cosim_loop_run`].
    unsafe fn exchange(&self, k: usize, int_inputs_set: &mut bool) -> Result<(), Failure> {
        let a = self.args;
        let (p, c) = (&self.plant, &self.controller);

        let ph = phase::READING_PLANT_OUTPUTS;
        get(
            p.get_real,
            p.component,
            &a.plant_out_real,
            ph,
            function::GET_REAL,
        )?;
        get(
            p.get_integer,
            p.component,
            &a.plant_out_integer,
            ph,
            function::GET_INTEGER,
        )?;
        get(
            p.get_boolean,
            p.component,
            &a.plant_out_boolean,
            ph,
            function::GET_BOOLEAN,
        )?;

        let ph = phase::SETTING_CONTROLLER_INPUTS;
        let c_in_real = a.controller_in_real.values;
        c_in_real.write(a.reference.add(k).read());
        c_in_real
            .add(1)
            .write(a.plant_out_real.values.add(a.i_measured).read());
        set(
            c.set_real,
            c.component,
            &a.controller_in_real,
            ph,
            function::SET_REAL,
        )?;
        let code = a.controller_sea_state.add(k).read();
        let c_in_int = a.controller_in_integer.values;
        if code != c_in_int.read() || !*int_inputs_set {
            c_in_int.write(code);
            set(
                c.set_integer,
                c.component,
                &a.controller_in_integer,
                ph,
                function::SET_INTEGER,
            )?;
        }

        let ph = phase::READING_CONTROLLER_OUTPUTS;
        get(
            c.get_real,
            c.component,
            &a.controller_out_real,
            ph,
            function::GET_REAL,
        )?;
        get(
            c.get_integer,
            c.component,
            &a.controller_out_integer,
            ph,
            function::GET_INTEGER,
        )?;
        get(
            c.get_boolean,
            c.component,
            &a.controller_out_boolean,
            ph,
            function::GET_BOOLEAN,
        )?;

        let ph = phase::SETTING_PLANT_INPUTS;
        a.plant_in_real
            .values
            .write(a.controller_out_real.values.add(a.i_rudder).read());
        set(
            p.set_real,
            p.component,
            &a.plant_in_real,
            ph,
            function::SET_REAL,
        )?;
        if a.plant_in_integer.len > 0 {
            let code = a.sea_state.add(k).read();
            let p_in_int = a.plant_in_integer.values;
            if code != p_in_int.read() || !*int_inputs_set {
                p_in_int.write(code);
                set(
                    p.set_integer,
                    p.component,
                    &a.plant_in_integer,
                    ph,
                    function::SET_INTEGER,
                )?;
            }
        }
        *int_inputs_set = true;
        Ok(())
    }
}

fn check(status: c_int, phase: c_int, function: c_int) -> Result<(), Failure> {
    if status > FMI2_WARNING {
        Err(Failure {
            phase,
            function,
            status,
        })
    } else {
        Ok(())
    }
}

/// `fmi2Get*` of a whole block (nothing for an empty block, as `ValueBlock.get`).
///
/// # Safety
/// `block` valid as in [`cosim_loop_run`]; `f` an FMI getter of `component`.
unsafe fn get<T>(
    f: GetFn<T>,
    component: Component,
    block: &Block<T>,
    phase: c_int,
    function: c_int,
) -> Result<(), Failure> {
    if block.len == 0 {
        return Ok(());
    }
    check(
        f(component, block.vr, block.len, block.values),
        phase,
        function,
    )
}

/// `fmi2Set*` of a whole block (nothing for an empty block, as `ValueBlock.put`).
///
/// # Safety
/// `block` valid as in [`cosim_loop_run`]; `f` an FMI setter of `component`.
unsafe fn set<T>(
    f: SetFn<T>,
    component: Component,
    block: &Block<T>,
    phase: c_int,
    function: c_int,
) -> Result<(), Failure> {
    if block.len == 0 {
        return Ok(());
    }
    check(
        f(component, block.vr, block.len, block.values),
        phase,
        function,
    )
}

/// Copy the block's values into row `k` of its record (if it has one).
///
/// # Safety
/// `block` valid as in [`cosim_loop_run`], `k <= n`.
unsafe fn record<T: Copy>(block: &Block<T>, k: usize) {
    if block.len > 0 && !block.record.is_null() {
        ptr::copy_nonoverlapping(block.values, block.record.add(k * block.len), block.len);
    }
}

/// Run the co-simulation loop of `ClosedLoop._loop` (steps 1-6 for
/// `k = 0 ..= n`) with the FMI calls made from native code.
///
/// Returns [`RUN_COMPLETED`], [`RUN_FAILED`] (an FMI call returned a status
/// above `fmi2Warning`; `outcome` holds the step, [`phase`], [`function`]
/// and status, and the rows of the steps before it are recorded) or
/// [`RUN_INVALID_ARGUMENTS`] (a null pointer, a missing function, an index
/// or block length out of range; no call was made, `outcome` is zeroed).
///
/// # Safety
/// The caller guarantees, for the duration of the call:
/// * `args` and `outcome` are valid, aligned, non-overlapping pointers;
/// * each `Fmu::component` is a live instance of the FMU whose functions are
///   given with it, in a state in which `fmi2Get*`/`fmi2Set*`/`fmi2DoStep`
///   may be called (after `fmi2ExitInitializationMode`), and each function
///   pointer is that FMU's FMI 2.0 function of the named kind;
/// * for every block with `len > 0`: `vr` points to `len` readable value
///   references, `values` to `len` readable and writable elements, and
///   `record`, unless null, to `(n + 1) * len` writable elements; the
///   records do not overlap each other or any value buffer;
/// * `reference`, `sea_state` and `controller_sea_state` point to `n + 1`
///   readable elements each;
/// * no other thread uses these buffers or instances meanwhile.
///
/// Lengths, indices and null pointers are checked here; everything else is
/// the caller's promise.  The function does not allocate, does not panic and
/// keeps no pointer after it returns.
#[no_mangle]
pub unsafe extern "C" fn cosim_loop_run(args: *const LoopArgs, outcome: *mut LoopOutcome) -> c_int {
    if args.is_null() || outcome.is_null() {
        return RUN_INVALID_ARGUMENTS;
    }
    let outcome = &mut *outcome;
    *outcome = LoopOutcome::default();
    let Some(resolved) = Resolved::new(&*args) else {
        return RUN_INVALID_ARGUMENTS;
    };
    match resolved.run(outcome) {
        Ok(()) => RUN_COMPLETED,
        Err(failure) => {
            outcome.phase = failure.phase;
            outcome.function = failure.function;
            outcome.status = failure.status;
            RUN_FAILED
        }
    }
}

/// [`ABI_VERSION`], for the caller to check it loaded a matching library.
#[no_mangle]
pub extern "C" fn cosim_loop_abi_version() -> u32 {
    ABI_VERSION
}

/// `size_of::<LoopArgs>()`, for the caller to check its mirror of the struct.
#[no_mangle]
pub extern "C" fn cosim_loop_args_size() -> usize {
    std::mem::size_of::<LoopArgs>()
}

/// `size_of::<LoopOutcome>()`, for the caller to check its mirror of the struct.
#[no_mangle]
pub extern "C" fn cosim_loop_outcome_size() -> usize {
    std::mem::size_of::<LoopOutcome>()
}

#[cfg(test)]
mod tests;
