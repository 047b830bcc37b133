//! What the checks that do not depend on the FMI version need from an
//! instance: one trait over the FMI 2.0 [`Slave`] and the FMI 3.0
//! [`Instance3`], so that trajectories, observation, log checks and the
//! thread checks are written once and run through either interface of the
//! same binary.

use crate::fmi3::loader::Instance3;
use crate::loader::{LogRecord, Slave};
use fmi2::variables::VarType;
use fmi2::{Model, Status};

/// An initialized-or-not FMU instance behind one of the two C interfaces.
pub trait Driver {
    /// "fmi2" or "fmi3": the prefix of the functions' names in messages.
    const FMI: &'static str;
    /// Lines logged since the last call.
    fn take_log(&self) -> Vec<LogRecord>;
    /// Set Real (FMI 3.0: Float64) scalars.
    fn set_reals(&self, vrs: &[u32], values: &[f64]) -> Status;
    /// Get Real (FMI 3.0: Float64) scalars.
    fn get_reals(&self, vrs: &[u32]) -> (Status, Vec<f64>);
    /// Get Integer scalars of `M` (FMI 3.0: Int32, or Int64 for the
    /// enumerations, which FMI 3.0 accesses as Int64).
    fn get_integers<M: Model>(&self, vrs: &[u32]) -> (Status, Vec<i32>);
    /// One communication step `t -> t + h`.
    fn step(&self, t: f64, h: f64) -> Status;
    /// Start 0, no stop time, enter and exit initialization.
    fn init(&self) -> Status;
    /// Start 0, no stop time, enter Initialization Mode (FMI 2.0: setup
    /// and enter).
    fn enter_init(&self) -> Status;
    fn reset_instance(&self) -> Status;
    fn terminate_instance(&self) -> Status;
}

impl Driver for Slave<'_> {
    const FMI: &'static str = "fmi2";
    fn take_log(&self) -> Vec<LogRecord> {
        Slave::take_log(self)
    }
    fn set_reals(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_real(vrs, values)
    }
    fn get_reals(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        self.get_real(vrs)
    }
    fn get_integers<M: Model>(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        self.get_integer(vrs)
    }
    fn step(&self, t: f64, h: f64) -> Status {
        self.do_step(t, h)
    }
    fn init(&self) -> Status {
        self.initialize()
    }
    fn enter_init(&self) -> Status {
        self.setup_experiment(None, 0.0, None)
            .worst(self.enter_initialization_mode())
    }
    fn reset_instance(&self) -> Status {
        self.reset()
    }
    fn terminate_instance(&self) -> Status {
        // SAFETY: live component.
        crate::loader::status(unsafe { (self.api.terminate)(self.component) })
    }
}

/// Whether `vr` is an Integer variable of `M` with an enumeration type
/// (FMI 3.0: an `Enumeration`, read and written as Int64).
pub fn is_enumeration<M: Model>(vr: u32) -> bool {
    M::VARIABLES.iter().any(|v| {
        v.value_reference == vr && v.var_type() == VarType::Integer && v.enumeration.is_some()
    })
}

impl Driver for Instance3<'_> {
    const FMI: &'static str = "fmi3";
    fn take_log(&self) -> Vec<LogRecord> {
        Instance3::take_log(self)
    }
    fn set_reals(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_float64(vrs, values)
    }
    fn get_reals(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        self.get_float64(vrs, vrs.len())
    }
    fn get_integers<M: Model>(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let (enums, ints): (Vec<usize>, Vec<usize>) =
            (0..vrs.len()).partition(|&i| is_enumeration::<M>(vrs[i]));
        let pick = |idx: &[usize]| idx.iter().map(|&i| vrs[i]).collect::<Vec<u32>>();
        let (s32, v32) = self.get_int32(&pick(&ints), ints.len());
        let (s64, v64) = self.get_int64(&pick(&enums), enums.len());
        let mut out = vec![i32::MIN; vrs.len()];
        for (&i, &v) in ints.iter().zip(&v32) {
            out[i] = v;
        }
        for (&i, &v) in enums.iter().zip(&v64) {
            // An enumeration code outside i32 shows as i32::MIN, which no
            // code of these FMUs is.
            out[i] = i32::try_from(v).unwrap_or(i32::MIN);
        }
        (s32.worst(s64), out)
    }
    fn step(&self, t: f64, h: f64) -> Status {
        self.do_step(t, h).0
    }
    fn init(&self) -> Status {
        self.initialize()
    }
    fn enter_init(&self) -> Status {
        self.enter_initialization_mode(None, 0.0, None)
    }
    fn reset_instance(&self) -> Status {
        self.reset()
    }
    fn terminate_instance(&self) -> Status {
        self.terminate()
    }
}
