//! What a fuzz run does ([`FuzzConfig`]) and what it found ([`FuzzReport`]).

use super::*;

/// What to fuzz and how long.
#[derive(Clone, Debug)]
pub struct FuzzConfig {
    /// Seed of the call stream: the same seed gives the same calls.
    pub seed: u64,
    /// FMI calls to make (every call counts, legal or not).
    pub calls: u64,
    /// Steps of each reference episode.
    pub reference_steps: u64,
    /// Random calls between reference episodes.
    pub episode_interval: u64,
    /// Whether the model accepts a communication step of this many
    /// nanoseconds with its default parameters (beyond the core's checks).
    pub accepts_step: fn(u64) -> bool,
    /// A Real parameter and a value that make stepping fail into the Error
    /// state (so that state is fuzzed too); while it is set, an accepted
    /// step may instead return `fmi2Error` and enter the Error state.
    pub diverging: Option<(&'static str, f64)>,
    /// Largest magnitude of a Real input value that a legal call applies
    /// (larger finite values are only used where they are refused).
    pub input_limit: f64,
    /// Longest step, in seconds, that may be accepted.
    pub max_accepted_step: f64,
    /// Serialized states of another FMU (must be refused).
    pub foreign_blobs: Vec<Vec<u8>>,
    /// Violations kept as text in the report (all are counted).
    pub max_reported: usize,
    /// Record every call on the fuzzed instance (slow) and append the calls
    /// on the instance to each violation; `FUZZ_TRACE=1` sets it.
    pub trace: bool,
}

impl FuzzConfig {
    pub fn new(seed: u64, calls: u64) -> FuzzConfig {
        FuzzConfig {
            seed,
            calls,
            reference_steps: 30,
            episode_interval: 2_000,
            accepts_step: |_| true,
            diverging: None,
            input_limit: f64::MAX,
            max_accepted_step: 1.0,
            foreign_blobs: Vec::new(),
            max_reported: 20,
            trace: std::env::var_os("FUZZ_TRACE").is_some_and(|v| v != "0"),
        }
    }
}

/// The result of a run.
#[derive(Clone, Debug)]
pub struct FuzzReport {
    pub model: &'static str,
    pub seed: u64,
    /// FMI calls made.
    pub calls: u64,
    /// Calls whose status, log or effect contradicted the oracle, plus
    /// reference episodes that did not reproduce the reference.
    pub violations: u64,
    /// The first violations, with the call and its log.
    pub messages: Vec<String>,
    pub reference_episodes: u64,
    /// Calls per function and returned status (`fmi2OK` .. `fmi2Pending`).
    pub status_counts: Vec<(&'static str, [u64; 6])>,
    /// Calls made on the fuzzed instance in each state (Instantiated ..
    /// Error, in [`MachineState`] order).
    pub state_counts: [u64; 6],
    /// Instances created (the fuzzed one is replaced now and then).
    pub instances: u64,
    pub duration: Duration,
}

pub(super) const STATES: [MachineState; 6] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::Terminated,
    MachineState::Error,
];

pub(super) const STATUS_NAMES: [&str; 6] = [
    "fmi2OK",
    "fmi2Warning",
    "fmi2Discard",
    "fmi2Error",
    "fmi2Fatal",
    "fmi2Pending",
];

impl FuzzReport {
    /// Functions that were never called.
    pub fn functions_not_called(&self) -> Vec<&'static str> {
        self.status_counts
            .iter()
            .filter(|(_, c)| c.iter().sum::<u64>() == 0)
            .map(|(f, _)| *f)
            .collect()
    }

    /// States in which no call was made.
    pub fn states_not_visited(&self) -> Vec<&'static str> {
        STATES
            .iter()
            .zip(self.state_counts)
            .filter(|(_, n)| *n == 0)
            .map(|(s, _)| s.name())
            .collect()
    }

    /// Calls per returned status, over all functions.
    pub fn status_totals(&self) -> [u64; 6] {
        let mut total = [0; 6];
        for (_, c) in &self.status_counts {
            for (t, n) in total.iter_mut().zip(c) {
                *t += n;
            }
        }
        total
    }
}

impl fmt::Display for FuzzReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: seed {:#x}, {} calls, {} violations, {} reference episodes, {} instances, {:.1} s ({:.2} us/call)",
            self.model,
            self.seed,
            self.calls,
            self.violations,
            self.reference_episodes,
            self.instances,
            self.duration.as_secs_f64(),
            self.duration.as_secs_f64() * 1e6 / self.calls.max(1) as f64
        )?;
        let totals = self.status_totals();
        let statuses: Vec<String> = STATUS_NAMES
            .iter()
            .zip(totals)
            .filter(|(_, n)| *n > 0)
            .map(|(s, n)| format!("{s} {n}"))
            .collect();
        writeln!(f, "  statuses: {}", statuses.join(", "))?;
        let states: Vec<String> = STATES
            .iter()
            .zip(self.state_counts)
            .map(|(s, n)| format!("{} {n}", s.name()))
            .collect();
        writeln!(f, "  calls per state: {}", states.join(", "))?;
        for (name, c) in &self.status_counts {
            let parts: Vec<String> = STATUS_NAMES
                .iter()
                .zip(c)
                .filter(|(_, n)| **n > 0)
                .map(|(s, n)| format!("{} {n}", &s[4..]))
                .collect();
            writeln!(f, "  {name:<30} {}", parts.join(", "))?;
        }
        for m in &self.messages {
            writeln!(f, "VIOLATION: {m}")?;
        }
        Ok(())
    }
}

/// `FUZZ_CALLS` from the environment (a plain or `1e7`-style number), else `default`.
pub fn calls_from_env(default: u64) -> u64 {
    match std::env::var("FUZZ_CALLS") {
        Ok(text) => text
            .trim()
            .parse::<u64>()
            .ok()
            .or_else(|| text.trim().parse::<f64>().ok().map(|x| x as u64))
            .unwrap_or_else(|| panic!("FUZZ_CALLS = {text:?} is not a number")),
        Err(_) => default,
    }
}

/// `FUZZ_SEED` from the environment (decimal or 0x-hex), else `default`.
pub fn seed_from_env(default: u64) -> u64 {
    match std::env::var("FUZZ_SEED") {
        Ok(text) => {
            let t = text.trim();
            t.strip_prefix("0x")
                .map_or_else(|| t.parse::<u64>(), |h| u64::from_str_radix(h, 16))
                .unwrap_or_else(|_| panic!("FUZZ_SEED = {text:?} is not a number"))
        }
        Err(_) => default,
    }
}

/// `n` serialized states of the FMU `O` in `library` (after 0, 5, 10, ...
/// steps), e.g. as [`FuzzConfig::foreign_blobs`] of another FMU.
pub fn state_blobs<O: Model>(library: &Path, n: usize) -> Vec<Vec<u8>> {
    let lib = load(library);
    let s = Slave::instantiate(&lib, "blob-source", O::GUID, false)
        .unwrap_or_else(|log| panic!("fmi2Instantiate of {}: {log:?}", O::MODEL_IDENTIFIER));
    assert_eq!(s.initialize(), Status::Ok, "{:?}", s.take_log());
    let h = O::DEFAULT_EXPERIMENT.step_size;
    let mut blobs = Vec::new();
    let mut k = 0u64;
    for _ in 0..n {
        let (status, handle) = s.get_state();
        assert_eq!(status, Status::Ok, "{:?}", s.take_log());
        blobs.push(s.serialize(handle).expect("serialize"));
        assert_eq!(s.free_state(handle), Status::Ok);
        for _ in 0..5 {
            assert_eq!(s.do_step(k as f64 * h, h), Status::Ok, "{:?}", s.take_log());
            k += 1;
        }
    }
    blobs
}
