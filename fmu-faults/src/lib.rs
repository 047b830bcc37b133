//! `FaultyPlant`: a heading plant (`psi' = rudder_command`) with the
//! interface of `AuvHeadingPlant`'s coupled variables that fails on purpose
//! at `fault_time`, as a foreign FMU might: `fault` = 1 fails the step with
//! `fmi2Error`, 2 makes `heading_measured` NaN, 3 aborts the process (a
//! crash no `catch_unwind` can contain). It exists to test how the engine
//! and the campaign runners report failures; it is not shipped.

use fmi2::fmu_state::{StateError, StateReader, StateWriter};
use fmi2::variables::{si, Unit, Variable};
use fmi2::{Logger, Model, Step, StepError, StepOutcome};

/// The model: a heading and the fault settings.
#[derive(Clone, Debug, Default)]
pub struct FaultyPlant {
    pub rudder_command: f64,
    pub sea_state: i32,
    pub heading: f64,
    pub time: f64,
    pub fault: i32,
    pub fault_time: f64,
}

impl FaultyPlant {
    fn faulted(&self) -> bool {
        self.fault != 0 && self.time >= self.fault_time
    }
}

type V = Variable<FaultyPlant>;

static VARIABLES: &[V] = &[
    V::real(0, "rudder_command", |p| p.rudder_command)
        .input_real(|p, x| p.rudder_command = x)
        .unit("rad")
        .describe("Commanded rudder angle"),
    V::integer(1, "sea_state", |p| p.sea_state)
        .input_integer(|p, x| p.sea_state = x)
        .range(0.0, 9.0)
        .describe("Sea-state code (unused)"),
    V::real(2, "heading", |p| p.heading)
        .unit("rad")
        .describe("Heading, wrapped to [0, 2 pi)"),
    V::real(3, "heading_measured", |p| {
        if p.fault == 2 && p.faulted() {
            f64::NAN
        } else {
            p.heading
        }
    })
    .unit("rad")
    .describe("Measured heading: NaN from fault_time on when fault = 2"),
    V::integer(100, "fault", |p| p.fault)
        .parameter_integer(|p, x| p.fault = x)
        .range(0.0, 3.0)
        .describe("0 none, 1 fmi2Error in the step at fault_time, 2 NaN heading_measured from fault_time, 3 abort the process at fault_time"),
    V::real(101, "fault_time", |p| p.fault_time)
        .parameter_real(|p, x| p.fault_time = x)
        .unit("s")
        .min(0.0)
        .describe("When the fault happens"),
];

static UNITS: &[Unit] = &[si::RAD, si::S];

impl Model for FaultyPlant {
    const MODEL_IDENTIFIER: &'static str = "FaultyPlant";
    const DESCRIPTION: &'static str = "A heading plant that fails on purpose (test FMU)";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const GUID: &'static str = "{fmu-faults-test-plant}";
    const INSTANTIATION_TOKEN: &'static str = "{fmu-faults-test-plant}";
    const STATE_VERSION: u16 = 1;
    const VARIABLES: &'static [Variable<Self>] = VARIABLES;
    const UNITS: &'static [Unit] = UNITS;
    const DOCUMENTATION_HTML: &'static str = "<p>A test plant that fails on purpose.</p>";

    fn new() -> Self {
        FaultyPlant::default()
    }

    fn initialize(&mut self, start_time: f64, _log: &mut Logger) -> Result<(), String> {
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, step: &Step, log: &mut Logger) -> Result<StepOutcome, StepError> {
        if self.faulted() {
            match self.fault {
                1 => return Err(StepError::Failed(format!("fault 1 at t = {}", self.time))),
                3 => {
                    log.error(format_args!(
                        "fault 3: aborting the process at t = {}",
                        self.time
                    ));
                    std::process::abort();
                }
                _ => {}
            }
        }
        self.heading =
            (self.heading + self.rudder_command * step.size).rem_euclid(std::f64::consts::TAU);
        self.time = step.time + step.size;
        Ok(StepOutcome::Continue)
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.heading);
        out.f64(self.time);
    }

    fn load_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.heading = input.finite_f64("heading")?;
        self.time = input.finite_f64("time")?;
        Ok(())
    }
}

fmi2::export_fmi2!(FaultyPlant);
