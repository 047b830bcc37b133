//! C types of the FMI 3.0 API (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: the opaque instance pointer handed to the importer.
pub type Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer, passed back to its callbacks.
pub type InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type ValueReference = u32;
/// `fmi3Boolean` is C `bool`. Read as a byte so that a value other than 0 or
/// 1 from the importer is not undefined behaviour; non-zero counts as true.
pub type Boolean = u8;
/// `fmi3String`.
pub type FmiString = *const c_char;
/// `fmi3Byte`.
pub type Byte = u8;
/// `fmi3Binary`.
pub type Binary = *const u8;
/// `fmi3Clock` (a `bool`).
pub type Clock = u8;
/// `fmi3IntervalQualifier` (a C enum).
pub type IntervalQualifier = c_int;
/// `fmi3DependencyKind` (a C enum).
pub type DependencyKind = c_int;

pub const TRUE: Boolean = 1;
pub const FALSE: Boolean = 0;

/// `fmi3LogMessageCallback`.
pub type LogMessageCallback =
    Option<unsafe extern "C" fn(InstanceEnvironment, c_int, FmiString, FmiString)>;
/// `fmi3IntermediateUpdateCallback` (never called: no intermediate update).
pub type IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        InstanceEnvironment,
        f64,
        Boolean,
        Boolean,
        Boolean,
        Boolean,
        *mut Boolean,
        *mut f64,
    ),
>;
/// `fmi3ClockUpdateCallback` (scheduled execution, not supported).
pub type ClockUpdateCallback = Option<unsafe extern "C" fn(InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` / `fmi3UnlockPreemptionCallback`.
pub type PreemptionCallback = Option<unsafe extern "C" fn()>;
