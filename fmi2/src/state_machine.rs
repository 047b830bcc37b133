//! The FMI 2.0 co-simulation call-state machine (standard §4.2.4) as bit masks.

/// Instance states. `StepInProgress` and `StepCanceled` never occur: steps are
/// synchronous (`canRunAsynchronuously = false`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
}

impl MachineState {
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "Instantiated",
            MachineState::InitializationMode => "InitializationMode",
            MachineState::StepComplete => "StepComplete",
            MachineState::StepFailed => "StepFailed",
            MachineState::Terminated => "Terminated",
            MachineState::Error => "Error",
        }
    }

    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<MachineState> {
        [
            MachineState::Instantiated,
            MachineState::InitializationMode,
            MachineState::StepComplete,
            MachineState::StepFailed,
            MachineState::Terminated,
            MachineState::Error,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }

    pub fn is_in(self, mask: u8) -> bool {
        self as u8 & mask != 0
    }
}

use MachineState as S;

const INSTANTIATED: u8 = S::Instantiated as u8;
const INIT: u8 = S::InitializationMode as u8;
const STEP_COMPLETE: u8 = S::StepComplete as u8;
const STEP_FAILED: u8 = S::StepFailed as u8;
const TERMINATED: u8 = S::Terminated as u8;
const ERROR: u8 = S::Error as u8;
const ANY: u8 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;

/// Where each call is allowed. Lenient where importers are (docs/design.md, FMI contract):
/// getters work in Instantiated (start values), `fmi2Terminate` is accepted
/// right after `fmi2Reset`, and `fmi2Reset` works from every state.
pub mod allowed {
    use super::*;
    pub const SET_DEBUG_LOGGING: u8 = ANY;
    pub const SETUP_EXPERIMENT: u8 = INSTANTIATED;
    pub const ENTER_INITIALIZATION_MODE: u8 = INSTANTIATED;
    pub const EXIT_INITIALIZATION_MODE: u8 = INIT;
    pub const TERMINATE: u8 = STEP_COMPLETE | STEP_FAILED | INSTANTIATED;
    pub const RESET: u8 = ANY;
    pub const GET: u8 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
    pub const SET: u8 = INSTANTIATED | INIT | STEP_COMPLETE;
    pub const FMU_STATE: u8 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED;
    pub const FREE_FMU_STATE: u8 = ANY;
    pub const DIRECTIONAL_DERIVATIVE: u8 = INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED;
    pub const INPUT_DERIVATIVES: u8 = INSTANTIATED | INIT | STEP_COMPLETE;
    pub const OUTPUT_DERIVATIVES: u8 = STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
    pub const DO_STEP: u8 = STEP_COMPLETE;
    /// Only legal while a step is in progress, which never happens here.
    pub const CANCEL_STEP: u8 = 0;
    pub const GET_STATUS: u8 = STEP_COMPLETE | STEP_FAILED | TERMINATED;
}
