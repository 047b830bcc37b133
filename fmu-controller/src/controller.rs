//! The heading controller: samples its inputs every `sample_period` and runs
//! PID (Eq. 16), ADRC (Eq. 17-19), FOADRC (Eq. 20-24) or their
//! hysteresis-switched fusion (Eq. 25-26, Fig. 5-6).
//!
//! Angles: the interface is in radians; ADRC and FOADRC run in degrees
//! (the paper states their parameters for degrees, so b0 is
//! (deg/s^2)/deg). The error is always the smallest signed angle, and every
//! law tracks the unwrapped target `y + ssa(ref - y)`, so a 300 deg reference
//! turns the short way round.

use crate::adrc::Adrc;
use crate::angles::HeadingUnwrapper;
use crate::eso::Eso;
use crate::foadrc::{Foadrc, FoadrcParams};
use crate::manoeuvre::ManoeuvreDetector;
use crate::params::ControllerParams;
use crate::pid::Pid;
use crate::rate_filter::{RateFilter, MAX_SAMPLED_RATE};
use crate::sea_state_estimator::SeaStateEstimator;
use crate::shadow::{pid_command, DisturbanceObserver, LawParams, ShadowLoop};
use crate::supervisor::{Observation, Supervisor, Switch, SwitchingParams, ADRC, FOADRC, PID};
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Strategy codes of the `strategy` parameter and the `active_strategy` output.
pub mod strategy {
    pub const FUSION: i32 = 0;
    pub use crate::supervisor::{ADRC, FOADRC, PID};
}

/// Controller inputs (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerInputs {
    pub heading_reference: f64,
    /// Measured heading, wrapped or not.
    pub heading: f64,
    /// Sea-state code 0..9, or -1 when unknown.
    pub sea_state: i32,
    /// Measured significant wave height, m; negative when not available.
    pub wave_height: f64,
}

impl Default for ControllerInputs {
    fn default() -> Self {
        ControllerInputs {
            heading_reference: 0.0,
            heading: 0.0,
            sea_state: 0,
            wave_height: -1.0,
        }
    }
}

/// Controller outputs (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerOutputs {
    pub rudder_command: f64,
    pub active_strategy: i32,
    /// ssa(reference - heading), rad.
    pub heading_error: f64,
    /// J of PID, ADRC, FOADRC (Eq. 26, deg^2; fusion only).
    pub costs: [f64; 3],
    /// ESO total disturbance z3, rad/s^2.
    pub disturbance_estimate: f64,
    pub sea_state_used: i32,
    pub switch_count: i32,
    /// The estimator's significant wave height, m.
    pub estimated_wave_height: f64,
}

/// The laws acting on the real plant; all run every sample in fusion
/// (tracking mode), only the selected one otherwise. One ESO serves ADRC,
/// FOADRC and the disturbance estimate.
#[derive(Clone, Debug)]
pub struct RealLoop {
    pub rate_filter: RateFilter,
    pub pid: Pid,
    pub eso: Eso,
    pub adrc: Adrc,
    pub foadrc: Foadrc,
    /// The controller's estimate of the applied rudder, deg.
    pub applied: f64,
    pub disturbance: DisturbanceObserver,
}

/// The multi-strategy heading controller.
#[derive(Clone, Debug)]
pub struct Controller {
    pub params: ControllerParams,
    pub inputs: ControllerInputs,
    pub outputs: ControllerOutputs,
    pub heading: HeadingUnwrapper,
    pub real: RealLoop,
    /// Shadow loops of PID, ADRC, FOADRC (fusion only; empty otherwise).
    pub shadows: Vec<ShadowLoop>,
    pub supervisor: Supervisor,
    /// Manoeuvring or holding.
    pub manoeuvre: ManoeuvreDetector,
    pub estimator: SeaStateEstimator,
    /// Input-referred disturbance estimate d, deg/s^2.
    pub disturbance: f64,
    /// Samples taken since the start.
    pub samples: u64,
}

impl Default for Controller {
    fn default() -> Self {
        let params = ControllerParams::default();
        // Initialization builds every law for the parameters then in force;
        // until then a one-sample fractional memory keeps fmi2Instantiate
        // cheap (the default 1000-sample operators were 90 % of its cost).
        // The model state is serialized only once initialized.
        let unconfigured = LawParams {
            foadrc: FoadrcParams {
                memory: 1,
                ..params.laws.foadrc
            },
            ..params.laws
        };
        let mut controller = Controller {
            real: RealLoop::new(&unconfigured, 0.0),
            shadows: Vec::new(),
            supervisor: Supervisor::new(PID),
            manoeuvre: ManoeuvreDetector::default(),
            estimator: SeaStateEstimator::new(&params.estimator, params.laws.h),
            params,
            inputs: ControllerInputs::default(),
            outputs: ControllerOutputs::default(),
            heading: HeadingUnwrapper::default(),
            disturbance: 0.0,
            samples: 0,
        };
        controller.outputs.active_strategy = PID;
        controller
    }
}

impl RealLoop {
    fn new(p: &LawParams, psi_deg: f64) -> RealLoop {
        let mut rate_filter = RateFilter::new(p.rate_filter_frequency, p.rate_filter_damping, p.h);
        rate_filter.reset(psi_deg.to_radians());
        RealLoop {
            rate_filter,
            pid: Pid::default(),
            eso: Eso::new(psi_deg),
            adrc: Adrc::new(psi_deg),
            foadrc: Foadrc::new(&p.foadrc, psi_deg, p.h),
            applied: 0.0,
            disturbance: DisturbanceObserver::default(),
        }
    }
}

/// See [`Controller::scheduled`] (a function of the parts, for use while
/// the loop state is borrowed).
fn scheduled_strategy(
    sea_state: i32,
    estimator: &SeaStateEstimator,
    switching: &SwitchingParams,
) -> Option<i32> {
    if sea_state >= 0 {
        return Some(switching.preferred(sea_state));
    }
    match estimator.interval() {
        // Nothing known (yet, or since a sea change): the undecided law.
        None => Some(switching.undecided),
        // One strategy for every code the sea may have, or, between two,
        // the law in force stays.
        Some((low, high)) => switching.common(low, high),
    }
}

impl Controller {
    pub fn is_fusion(&self) -> bool {
        self.params.strategy == strategy::FUSION
    }

    /// The sea-state code in force: told, or the estimator's (-1 before its
    /// first estimate).
    fn code(&self) -> i32 {
        if self.inputs.sea_state >= 0 {
            self.inputs.sea_state
        } else {
            self.estimator.code
        }
    }

    /// The strategy the sea state asks for: the told code's, the one every
    /// code of the estimator's interval schedules, or the undecided law
    /// before the first estimate and after a sea change; None while the
    /// interval spans two strategies (the law in force stays).
    fn scheduled(&self) -> Option<i32> {
        scheduled_strategy(
            self.inputs.sea_state,
            &self.estimator,
            &self.params.switching,
        )
    }

    /// Build every law and observer for the current parameters and start on
    /// the current inputs (the only allocations: GL buffers, cost windows).
    pub fn initialize(&mut self) -> Result<(), String> {
        self.params.derive();
        let p = self.params;
        if p.laws.foadrc.memory == 0 {
            return Err("foadrc_memory must be at least 1".into());
        }
        let (wn_h, damping_h) = (
            p.laws.rate_filter_frequency * p.laws.h,
            2.0 * p.laws.rate_filter_damping * p.laws.rate_filter_frequency * p.laws.h,
        );
        if !(wn_h <= MAX_SAMPLED_RATE && damping_h <= MAX_SAMPLED_RATE) {
            return Err(format!(
                "rate_filter_frequency = {} rad/s with rate_filter_damping = {} and sample_period = {} s \
                 is beyond the rate filter's range (frequency x period and 2 x damping x frequency x \
                 period at most {MAX_SAMPLED_RATE})",
                p.laws.rate_filter_frequency, p.laws.rate_filter_damping, p.laws.h
            ));
        }
        // Start on the wrapped measurement: the laws only use differences, and
        // a huge (but finite) input must not overflow the degree conversion.
        self.heading = HeadingUnwrapper::new(self.inputs.heading.rem_euclid(std::f64::consts::TAU));
        let psi_deg = self.heading.value().to_degrees();
        self.real = RealLoop::new(&p.laws, psi_deg);
        self.estimator = SeaStateEstimator::new(&p.estimator, p.laws.h);
        let code = self.code();
        let active = if self.is_fusion() {
            self.scheduled().unwrap_or(p.switching.undecided)
        } else {
            p.strategy
        };
        self.supervisor = Supervisor::new(active);
        let target = self.heading.target(self.inputs.heading_reference);
        let error_deg = (target - self.heading.value()).to_degrees();
        self.manoeuvre = ManoeuvreDetector::new(&p.manoeuvre, error_deg, p.laws.h);
        self.shadows = if self.is_fusion() {
            [PID, ADRC, FOADRC]
                .iter()
                .map(|&s| ShadowLoop::new(s, &p.laws, p.cost, p.cost_window))
                .collect()
        } else {
            Vec::new()
        };
        self.disturbance = 0.0;
        self.samples = 0;
        self.outputs = ControllerOutputs {
            active_strategy: active,
            heading_error: target - self.heading.value(),
            sea_state_used: code,
            ..ControllerOutputs::default()
        };
        Ok(())
    }

    /// The sample period in nanoseconds.
    pub fn sample_ns(&self) -> u64 {
        ((self.params.laws.h * 1e9).round() as u64).max(1)
    }

    /// How many samples a communication step of `size_ns` covers, if whole.
    pub fn samples_in(&self, size_ns: u64) -> Option<u64> {
        let sample = self.sample_ns();
        size_ns.is_multiple_of(sample).then_some(size_ns / sample)
    }

    /// One controller sample with the inputs held. Returns a strategy switch
    /// if one happened. Allocation-free.
    #[inline]
    pub fn sample(&mut self) -> Option<Switch> {
        let p = &self.params;
        let laws = &p.laws;
        let h = laws.h;
        let y = self.heading.update(self.inputs.heading);
        let target = self.heading.target(self.inputs.heading_reference);
        let (y_deg, target_deg) = (y.to_degrees(), target.to_degrees());
        let real = &mut self.real;
        let applied = real.applied;
        let known = laws.known(real.disturbance.v, &real.eso);
        real.eso
            .update(&laws.eso, y_deg, applied, laws.b0, known, h);
        let disturbance = real
            .disturbance
            .update(&laws.model, &real.eso, applied, laws.b0, h);
        let holding = self
            .manoeuvre
            .holding(&p.manoeuvre, target_deg - real.eso.z1, real.eso.z2);
        self.estimator.update(
            &p.estimator,
            disturbance,
            self.inputs.wave_height,
            holding,
            h,
        );

        let fusion = p.strategy == strategy::FUSION;
        let runs = |s: i32| fusion || p.strategy == s;
        // While the vehicle manoeuvres, a law that does not drive it restarts
        // every sample from the vehicle's observed heading (its TD at rest on
        // z1), so its errors and fractional memories stay those of the vehicle
        // it would take over, not of a transient it never flew. Holding, it
        // tracks the reference as if it were driving.
        let follows = |s: i32| fusion && !holding && self.supervisor.active != s;
        if follows(ADRC) {
            real.adrc.td.follow(&real.eso);
        }
        if follows(FOADRC) {
            real.foadrc.td.follow(&real.eso);
        }
        let mut commands = [0.0; 3];
        if runs(PID) {
            commands[0] = pid_command(
                &mut real.pid,
                &mut real.rate_filter,
                &laws.pid,
                y_deg,
                target_deg,
                h,
                holding,
            );
        }
        if runs(ADRC) {
            commands[1] = real
                .adrc
                .command(&laws.adrc, target_deg, &real.eso, laws.b0, h);
        }
        if runs(FOADRC) {
            commands[2] = real
                .foadrc
                .command(&laws.foadrc, target_deg, &real.eso, laws.b0, h);
        }

        let limit = laws.pid.rudder_limit.to_degrees();
        let mut switch = None;
        if fusion {
            let mut costs = [0.0; 3];
            for (cost, shadow) in costs.iter_mut().zip(self.shadows.iter_mut()) {
                *cost = shadow.step(laws, disturbance);
            }
            let previous = self.outputs.rudder_command.to_degrees();
            let saturated = previous.abs() >= limit || applied.abs() >= laws.actuator.limit;
            let scheduled =
                scheduled_strategy(self.inputs.sea_state, &self.estimator, &p.switching);
            let seen = Observation {
                costs,
                preferred: scheduled.unwrap_or(self.supervisor.active),
                saturated,
                settled: holding && scheduled.is_some(),
                commands,
                output: previous,
            };
            switch = self.supervisor.update(&p.switching, &seen, h);
            self.outputs.costs = costs;
        }
        let active = if fusion {
            self.supervisor.active
        } else {
            p.strategy
        };
        let offset = if fusion { self.supervisor.offset } else { 0.0 };
        let command = (commands[(active - 1) as usize] + offset).clamp(-limit, limit);
        if fusion && active != PID && holding {
            // PID carries a steady rudder in its integral, not in an observer
            // as ADRC and FOADRC do: while another law drives, the integral
            // tracks the rudder sent, so a switch to PID finds it charged.
            real.pid
                .track(&laws.pid, (command - commands[0]).to_radians(), h);
        }
        real.applied = laws.actuator.advance(applied, command, h);

        self.disturbance = disturbance;
        self.samples += 1;
        self.outputs.rudder_command = command.to_radians();
        self.outputs.active_strategy = active;
        self.outputs.heading_error = target - y;
        self.outputs.disturbance_estimate = real.eso.z3.to_radians();
        self.outputs.sea_state_used = self.code();
        self.outputs.switch_count = self.supervisor.switch_count;
        self.outputs.estimated_wave_height = self.estimator.hs;
        switch
    }
}

impl Persist for RealLoop {
    fn save(&self, w: &mut StateWriter) {
        self.pid.save(w);
        self.rate_filter.save(w);
        self.eso.save(w);
        self.adrc.save(w);
        self.foadrc.save(w);
        w.f64(self.applied);
        self.disturbance.save(w);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.pid.load(r)?;
        self.rate_filter.load(r)?;
        self.eso.load(r)?;
        self.adrc.load(r)?;
        self.foadrc.load(r)?;
        self.applied = r.finite_f64("applied rudder estimate")?;
        self.disturbance.load(r)
    }
}

/// An `i32` field of the state inside `lo..=hi`.
fn code_in(r: &mut StateReader<'_>, what: &str, lo: i32, hi: i32) -> Result<i32, StateError> {
    let v = r.i32(what)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(StateError(format!(
            "field '{what}' = {v} is outside {lo}..{hi}"
        )))
    }
}

/// The outputs of the last sample (they are held between samples).
impl Persist for ControllerOutputs {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.rudder_command);
        w.i32(self.active_strategy);
        w.f64(self.heading_error);
        for cost in self.costs {
            w.f64(cost);
        }
        w.f64(self.disturbance_estimate);
        w.i32(self.sea_state_used);
        w.i32(self.switch_count);
        w.f64(self.estimated_wave_height);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.rudder_command = r.finite_f64("rudder command")?;
        self.active_strategy = code_in(r, "active strategy", PID, FOADRC)?;
        self.heading_error = r.finite_f64("heading error")?;
        for cost in self.costs.iter_mut() {
            *cost = r.finite_f64("cost")?;
        }
        self.disturbance_estimate = r.finite_f64("disturbance estimate")?;
        self.sea_state_used = code_in(r, "sea state used", -1, 9)?;
        self.switch_count = code_in(r, "switch count", 0, i32::MAX)?;
        self.estimated_wave_height = r.finite_f64("estimated wave height")?;
        Ok(())
    }
}

/// The controller's internal state in a fixed order: heading unwrapper,
/// real loop, shadows (as many as the strategy runs), supervisor,
/// manoeuvre detector, sea-state estimator, disturbance, sample count and
/// the held outputs.
impl Persist for Controller {
    fn save(&self, w: &mut StateWriter) {
        self.heading.save(w);
        self.real.save(w);
        w.u32(self.shadows.len() as u32);
        for shadow in &self.shadows {
            shadow.save(w);
        }
        self.supervisor.save(w);
        self.manoeuvre.save(w);
        self.estimator.save(w);
        w.f64(self.disturbance);
        w.u64(self.samples);
        self.outputs.save(w);
    }

    /// Rebuilds every structure for the restored parameters (as
    /// initialization does, which also checks them), then reads into it.
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.initialize().map_err(StateError)?;
        self.heading.load(r)?;
        self.real.load(r)?;
        let shadows = r.u32("shadow loop count")?;
        if shadows as usize != self.shadows.len() {
            return Err(StateError(format!(
                "the state has {shadows} shadow loops, strategy {} runs {}",
                self.params.strategy,
                self.shadows.len()
            )));
        }
        for shadow in self.shadows.iter_mut() {
            shadow.load(r)?;
        }
        self.supervisor.load(r)?;
        self.manoeuvre.load(r)?;
        self.estimator.load(r)?;
        self.disturbance = r.finite_f64("disturbance")?;
        self.samples = r.u64("sample count")?;
        self.outputs.load(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fractional::FractionalMethod;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved};

    /// A huge but finite rate-filter frequency (which the variable table
    /// accepts: it has no maximum) is refused by name at initialization
    /// instead of overflowing the filter's discretization.
    #[test]
    fn an_out_of_range_rate_filter_is_refused_at_initialization() {
        for (frequency, damping) in [(1e300, 0.7), (f64::MAX, 0.7), (15.0, 1e300)] {
            let mut c = Controller::default();
            c.params.laws.rate_filter_frequency = frequency;
            c.params.laws.rate_filter_damping = damping;
            let error = c.initialize().unwrap_err();
            assert!(error.contains("rate_filter_frequency"), "{error}");
        }
        let mut c = Controller::default();
        c.params.laws.rate_filter_frequency = 1e7;
        c.initialize().unwrap();
    }

    #[test]
    fn steps_must_be_whole_samples() {
        let mut c = Controller::default();
        c.initialize().unwrap();
        assert_eq!(c.samples_in(10_000_000), Some(1));
        assert_eq!(c.samples_in(50_000_000), Some(5));
        assert_eq!(c.samples_in(15_000_000), None);
    }

    #[test]
    fn every_strategy_turns_the_short_way_to_300_degrees() {
        for s in [
            strategy::PID,
            strategy::ADRC,
            strategy::FOADRC,
            strategy::FUSION,
        ] {
            let mut c = Controller::default();
            c.params.strategy = s;
            c.inputs.heading_reference = 300f64.to_radians();
            c.initialize().unwrap();
            for _ in 0..50 {
                c.sample();
            }
            assert!(c.outputs.heading_error < 0.0);
            assert!(
                c.outputs.rudder_command < 0.0,
                "strategy {s}: port rudder for a port turn"
            );
        }
    }

    /// A default controller carrying `c`'s parameters and inputs, as the
    /// core builds one before loading a state into it.
    fn with_parameters_of(c: &Controller) -> Controller {
        Controller {
            params: c.params,
            inputs: c.inputs,
            ..Controller::default()
        }
    }

    fn running(strategy: i32, method: FractionalMethod) -> Controller {
        let mut a = Controller::default();
        a.params.strategy = strategy;
        a.params.laws.foadrc.method = method;
        a.params.laws.foadrc.memory = 300;
        a.params.cost_window = 200;
        a.inputs.heading_reference = 0.2;
        a.inputs.sea_state = -1;
        a.initialize().unwrap();
        for k in 0..500 {
            a.inputs.heading = 0.001 * k as f64;
            a.inputs.wave_height = if k > 250 { 1.5 } else { -1.0 };
            a.sample();
        }
        a
    }

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        for (strategy, method) in [
            (strategy::FUSION, FractionalMethod::GrunwaldLetnikov),
            (strategy::FUSION, FractionalMethod::Oustaloup),
            (strategy::FOADRC, FractionalMethod::GrunwaldLetnikov),
            (strategy::PID, FractionalMethod::GrunwaldLetnikov),
        ] {
            let mut a = running(strategy, method);
            let bytes = saved(&a);
            let mut b = with_parameters_of(&a);
            load(&mut b, &bytes).unwrap();
            assert_eq!(saved(&b), bytes);
            for k in 0..500 {
                a.inputs.heading = 0.3 - 0.001 * k as f64;
                b.inputs.heading = a.inputs.heading;
                assert_eq!(a.sample(), b.sample());
                assert_eq!(a.outputs, b.outputs);
            }
            assert_eq!(saved(&a), saved(&b));
        }
    }

    #[test]
    fn states_of_other_sizes_truncated_or_extended_are_refused() {
        let a = running(strategy::FUSION, FractionalMethod::GrunwaldLetnikov);
        let bytes = saved(&a);
        let fresh = with_parameters_of(&a);
        every_truncation_is_refused(&fresh, &bytes);
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(load(&mut fresh.clone(), &longer).is_err());
        // Another GL memory length or cost window: refused by name.
        let mut other = fresh.clone();
        other.params.laws.foadrc.memory = 301;
        let error = load(&mut other, &bytes).unwrap_err();
        assert!(
            error
                .0
                .contains("'GL history' has 300 elements, expected 301"),
            "{error}"
        );
        let mut other = fresh.clone();
        other.params.cost_window = 201;
        let error = load(&mut other, &bytes).unwrap_err();
        assert!(
            error
                .0
                .contains("'cost window squares' has 200 elements, expected 201"),
            "{error}"
        );
        let mut other = fresh.clone();
        other.params.strategy = strategy::ADRC;
        let error = load(&mut other, &bytes).unwrap_err();
        assert!(error.0.contains("shadow loops"), "{error}");
    }

    #[test]
    fn a_huge_heading_input_stays_finite() {
        let mut c = Controller::default();
        c.inputs.heading = 1e308;
        c.initialize().unwrap();
        for _ in 0..100 {
            c.sample();
        }
        assert!(c.outputs.rudder_command.is_finite() && c.outputs.heading_error.is_finite());
    }

    #[test]
    fn fusion_starts_on_the_scheduled_strategy() {
        for (code, expected) in [(1, PID), (3, ADRC), (4, FOADRC)] {
            let mut c = Controller::default();
            c.inputs.sea_state = code;
            c.initialize().unwrap();
            assert_eq!(c.outputs.active_strategy, expected);
        }
    }
}
