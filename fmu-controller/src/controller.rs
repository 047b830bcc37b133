//! The heading controller: samples its inputs every `sample_period` and runs
//! PID (Eq. 16), ADRC (Eq. 17-19), FOADRC (Eq. 20-24) or their
//! hysteresis-switched fusion (Eq. 25-26, Fig. 5-6).
//!
//! Angles: the interface is in radians; ADRC and FOADRC run in degrees
//! (the paper states their parameters for degrees, so b0 is
//! (deg/s^2)/deg). The error is always the smallest signed angle, and every
//! law tracks the unwrapped target `y + ssa(ref - y)`, so a 300 deg reference
//! turns the short way round.

use crate::actuator::ActuatorModel;
use crate::adrc::{Adrc, AdrcParams};
use crate::angles::HeadingUnwrapper;
use crate::cost::CostWeights;
use crate::eso::{Eso, EsoGains};
use crate::foadrc::{Foadrc, FoadrcParams};
use crate::manoeuvre::{ManoeuvreDetector, ManoeuvreParams};
use crate::pid::{Pid, PidGains};
use crate::rate_filter::RateFilter;
use crate::sea_state_estimator::{EstimatorParams, SeaStateEstimator};
use crate::shadow::{
    pid_command, CandidateLaw, DisturbanceObserver, LawParams, NominalModel, ShadowLoop,
};
use crate::supervisor::{Observation, Supervisor, Switch, SwitchingParams, ADRC, FOADRC, PID};
use crate::td::TrackingDifferentiator;

/// Strategy codes of the `strategy` parameter and the `active_strategy` output.
pub mod strategy {
    pub const FUSION: i32 = 0;
    pub use crate::supervisor::{ADRC, FOADRC, PID};
}

/// The high-frequency yaw gain of the default plant, N_delta / (I_z - N_rdot),
/// (deg/s^2)/deg: the default ESO input gain b0.
pub const DEFAULT_B0: f64 = 91.7 / 331.8;

/// ESO parameters as the interface sets them (the gain law is built from
/// them at initialization).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoSettings {
    pub nonlinear: bool,
    /// Linear ESO bandwidth w0, rad/s.
    pub bandwidth: f64,
    /// Nonlinear ESO gains beta1..3 (paper: 100, 300, 500).
    pub beta: [f64; 3],
    /// Nonlinear ESO fal linear zone, deg (paper: 0.0025; derived from
    /// [`SiParams::eso_epsilon`]).
    pub epsilon: f64,
}

impl Default for EsoSettings {
    fn default() -> Self {
        EsoSettings {
            nonlinear: false,
            bandwidth: 4.0,
            beta: [100.0, 300.0, 500.0],
            epsilon: 0.0025,
        }
    }
}

impl EsoSettings {
    pub fn gains(&self) -> EsoGains {
        if self.nonlinear {
            EsoGains::Nonlinear {
                beta1: self.beta[0],
                beta2: self.beta[1],
                beta3: self.beta[2],
                epsilon: self.epsilon,
            }
        } else {
            EsoGains::Linear {
                bandwidth: self.bandwidth,
            }
        }
    }
}

/// Parameters that the interface states in SI units (radians) but the laws
/// use in degrees. The interface value is stored as given, so get and set
/// round-trip bit-exactly; the laws' copies are derived at initialization.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiParams {
    /// ADRC TD acceleration r, rad/s^2.
    pub adrc_td_acceleration: f64,
    /// NLSEF linear zone eps, rad.
    pub adrc_epsilon: f64,
    /// FOADRC TD acceleration r, rad/s^2.
    pub foadrc_td_acceleration: f64,
    /// FOADRC rate error's linear band, rad/s.
    pub foadrc_rate_band: f64,
    /// Largest command difference at a switch, rad.
    pub switch_agreement: f64,
    /// Nonlinear ESO fal linear zone, rad.
    pub eso_epsilon: f64,
    /// Servo-model rate limit, rad/s.
    pub actuator_rate_limit: f64,
    /// Estimator calibration, rad/s^2 per m.
    pub disturbance_per_hs: f64,
    /// Largest low-frequency heading error of a hold, rad.
    pub manoeuvre_error_band: f64,
    /// Largest low-frequency yaw rate of a hold, rad/s.
    pub manoeuvre_rate_band: f64,
}

/// Controller parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerParams {
    /// 0 fusion, 1 PID, 2 ADRC, 3 FOADRC.
    pub strategy: i32,
    pub si: SiParams,
    pub eso: EsoSettings,
    /// The laws' parameters; `laws.eso` is rebuilt from `eso` at initialization.
    pub laws: LawParams,
    pub cost: CostWeights,
    /// Window length l of Eq. 26, samples.
    pub cost_window: usize,
    pub switching: SwitchingParams,
    /// When the vehicle counts as holding its heading (the fusion switches only then).
    pub manoeuvre: ManoeuvreParams,
    pub estimator: EstimatorParams,
}

impl Default for ControllerParams {
    fn default() -> Self {
        let b0 = DEFAULT_B0;
        // J as a mean square (deg^2) with a 2 s memory: beta = 1 - e^-tau.
        let tau: f64 = 0.005;
        let weight = 1.0 - libm::exp(-tau);
        let eso = EsoSettings::default();
        let adrc = AdrcParams::defaults(b0);
        let foadrc = FoadrcParams::defaults(b0);
        let actuator = ActuatorModel::default();
        let estimator = EstimatorParams::default();
        let manoeuvre = ManoeuvreParams::default();
        let switching = SwitchingParams::default();
        let mut params = ControllerParams {
            strategy: strategy::FUSION,
            si: SiParams {
                adrc_td_acceleration: adrc.td_acceleration.to_radians(),
                adrc_epsilon: adrc.nlsef.epsilon.to_radians(),
                foadrc_td_acceleration: foadrc.td_acceleration.to_radians(),
                foadrc_rate_band: foadrc.rate_band.to_radians(),
                switch_agreement: switching.agreement.to_radians(),
                eso_epsilon: eso.epsilon.to_radians(),
                actuator_rate_limit: actuator.rate_limit.to_radians(),
                disturbance_per_hs: estimator.disturbance_per_hs.to_radians(),
                manoeuvre_error_band: manoeuvre.error_band.to_radians(),
                manoeuvre_rate_band: manoeuvre.rate_band.to_radians(),
            },
            eso,
            laws: LawParams {
                pid: PidGains::default(),
                eso: eso.gains(),
                b0,
                adrc,
                foadrc,
                actuator,
                model: NominalModel::default(),
                model_assisted_eso: true,
                rate_filter_frequency: 15.0,
                rate_filter_damping: 0.7,
                h: 0.01,
            },
            cost: CostWeights {
                alpha: weight,
                beta: weight,
                tau,
            },
            cost_window: 1000,
            switching,
            manoeuvre,
            estimator,
        };
        params.derive();
        params
    }
}

impl ControllerParams {
    /// Bring the laws' degree-based copies in line with the interface values.
    pub fn derive(&mut self) {
        let si = self.si;
        self.laws.adrc.td_acceleration = si.adrc_td_acceleration.to_degrees();
        self.laws.adrc.nlsef.epsilon = si.adrc_epsilon.to_degrees();
        self.laws.foadrc.td_acceleration = si.foadrc_td_acceleration.to_degrees();
        self.laws.foadrc.rate_band = si.foadrc_rate_band.to_degrees();
        self.switching.agreement = si.switch_agreement.to_degrees();
        self.eso.epsilon = si.eso_epsilon.to_degrees();
        self.laws.eso = self.eso.gains();
        self.laws.actuator.rate_limit = si.actuator_rate_limit.to_degrees();
        self.laws.actuator.limit = self.laws.pid.rudder_limit.to_degrees();
        self.estimator.disturbance_per_hs = si.disturbance_per_hs.to_degrees();
        self.manoeuvre.error_band = si.manoeuvre_error_band.to_degrees();
        self.manoeuvre.rate_band = si.manoeuvre_rate_band.to_degrees();
    }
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
        let mut controller = Controller {
            real: RealLoop::new(&params.laws, 0.0),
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

/// Reads a flat state vector in the order [`Controller::export_state`] wrote it.
struct Cursor<'a> {
    values: &'a [f64],
    at: usize,
}

impl Cursor<'_> {
    fn next(&mut self) -> Result<f64, String> {
        let v = *self
            .values
            .get(self.at)
            .ok_or("controller state ends early")?;
        self.at += 1;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!(
                "controller state value {} is not finite",
                self.at - 1
            ))
        }
    }

    fn slice(&mut self, n: usize) -> Result<&[f64], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.values.len());
        let end = end.ok_or("controller state ends early")?;
        let s = &self.values[self.at..end];
        if s.iter().any(|v| !v.is_finite()) {
            return Err("controller state holds a non-finite value".into());
        }
        self.at = end;
        Ok(s)
    }

    fn fill(&mut self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(self.slice(out.len())?);
        Ok(())
    }

    fn code(&mut self, lo: i32, hi: i32) -> Result<i32, String> {
        let v = self.next()?;
        if v.fract() != 0.0 || v < lo as f64 || v > hi as f64 {
            return Err(format!("controller state code {v} is outside {lo}..{hi}"));
        }
        Ok(v as i32)
    }
}

fn export_td(td: &TrackingDifferentiator, out: &mut Vec<f64>) {
    out.extend([td.v1, td.v2, td.acceleration]);
}

fn import_td(td: &mut TrackingDifferentiator, c: &mut Cursor) -> Result<(), String> {
    td.v1 = c.next()?;
    td.v2 = c.next()?;
    td.acceleration = c.next()?;
    Ok(())
}

fn export_eso(eso: &Eso, out: &mut Vec<f64>) {
    out.extend([eso.z1, eso.z2, eso.z3]);
}

fn import_eso(eso: &mut Eso, c: &mut Cursor) -> Result<(), String> {
    eso.z1 = c.next()?;
    eso.z2 = c.next()?;
    eso.z3 = c.next()?;
    Ok(())
}

fn export_foadrc(f: &Foadrc, out: &mut Vec<f64>) {
    export_td(&f.td, out);
    for op in [&f.integral, &f.derivative] {
        let start = out.len();
        out.resize(start + op.state_len(), 0.0);
        op.save_state(&mut out[start..]);
    }
}

fn import_foadrc(f: &mut Foadrc, c: &mut Cursor) -> Result<(), String> {
    import_td(&mut f.td, c)?;
    for op in [&mut f.integral, &mut f.derivative] {
        let n = op.state_len();
        op.load_state(c.slice(n)?);
    }
    Ok(())
}

fn export_pid(pid: &Pid, filter: &RateFilter, out: &mut Vec<f64>) {
    out.push(pid.integral);
    out.extend(filter.state());
}

fn import_pid(pid: &mut Pid, filter: &mut RateFilter, c: &mut Cursor) -> Result<(), String> {
    pid.integral = c.next()?;
    let mut x = [0.0; 2];
    c.fill(&mut x)?;
    filter.set_state(x);
    Ok(())
}

impl Controller {
    /// Every internal state value, flat, for the FMU state. The layout
    /// follows from the parameters, which are restored first.
    pub fn export_state(&self, out: &mut Vec<f64>) {
        out.push(self.heading.unwrapped);
        let r = &self.real;
        export_pid(&r.pid, &r.rate_filter, out);
        export_eso(&r.eso, out);
        export_td(&r.adrc.td, out);
        export_foadrc(&r.foadrc, out);
        out.extend([r.applied, r.disturbance.v]);
        for shadow in &self.shadows {
            out.extend([shadow.v, shadow.psi, shadow.r, shadow.delta]);
            match &shadow.law {
                CandidateLaw::Pid { pid, filter } => export_pid(pid, filter, out),
                CandidateLaw::Adrc { adrc, eso } => {
                    export_td(&adrc.td, out);
                    export_eso(eso, out);
                }
                CandidateLaw::Foadrc { foadrc, eso } => {
                    export_foadrc(foadrc, out);
                    export_eso(eso, out);
                }
            }
            shadow.cost.export(out);
        }
        let s = &self.supervisor;
        out.extend([
            s.active as f64,
            s.since_switch,
            s.switch_count as f64,
            s.offset,
            s.waiting,
        ]);
        let m = &self.manoeuvre;
        out.extend(m.error.stages.iter().chain(&m.rate.stages));
        out.extend(self.estimator.export());
        out.extend([self.disturbance, self.samples as f64]);
        let o = &self.outputs;
        out.extend([
            o.rudder_command,
            o.active_strategy as f64,
            o.heading_error,
            o.costs[0],
            o.costs[1],
            o.costs[2],
            o.disturbance_estimate,
            o.sea_state_used as f64,
            o.switch_count as f64,
            o.estimated_wave_height,
        ]);
    }

    /// Rebuild the structures for the current parameters and read back what
    /// [`Controller::export_state`] wrote; every value is checked.
    pub fn import_state(&mut self, values: &[f64]) -> Result<(), String> {
        self.initialize()?;
        let mut c = Cursor { values, at: 0 };
        self.heading.unwrapped = c.next()?;
        let r = &mut self.real;
        import_pid(&mut r.pid, &mut r.rate_filter, &mut c)?;
        import_eso(&mut r.eso, &mut c)?;
        import_td(&mut r.adrc.td, &mut c)?;
        import_foadrc(&mut r.foadrc, &mut c)?;
        r.applied = c.next()?;
        r.disturbance.v = c.next()?;
        for shadow in self.shadows.iter_mut() {
            shadow.v = c.next()?;
            shadow.psi = c.next()?;
            shadow.r = c.next()?;
            shadow.delta = c.next()?;
            match &mut shadow.law {
                CandidateLaw::Pid { pid, filter } => import_pid(pid, filter, &mut c)?,
                CandidateLaw::Adrc { adrc, eso } => {
                    import_td(&mut adrc.td, &mut c)?;
                    import_eso(eso, &mut c)?;
                }
                CandidateLaw::Foadrc { foadrc, eso } => {
                    import_foadrc(foadrc, &mut c)?;
                    import_eso(eso, &mut c)?;
                }
            }
            let n = shadow.cost.length() + 3;
            shadow.cost.import(c.slice(n)?)?;
        }
        let s = &mut self.supervisor;
        s.active = c.code(1, 3)?;
        s.since_switch = c.next()?;
        s.switch_count = c.code(0, i32::MAX)?;
        s.offset = c.next()?;
        s.waiting = c.next()?;
        let m = &mut self.manoeuvre;
        c.fill(&mut m.error.stages)?;
        c.fill(&mut m.rate.stages)?;
        let mut estimator = [0.0; SeaStateEstimator::FIELDS];
        c.fill(&mut estimator)?;
        self.estimator.import(&estimator)?;
        self.disturbance = c.next()?;
        self.samples = c.next()? as u64;
        let o = &mut self.outputs;
        o.rudder_command = c.next()?;
        o.active_strategy = c.code(1, 3)?;
        o.heading_error = c.next()?;
        for cost in o.costs.iter_mut() {
            *cost = c.next()?;
        }
        o.disturbance_estimate = c.next()?;
        o.sea_state_used = c.code(-1, 9)?;
        o.switch_count = c.code(0, i32::MAX)?;
        o.estimated_wave_height = c.next()?;
        if c.at != values.len() {
            return Err(format!(
                "controller state has {} extra values",
                values.len() - c.at
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn state_export_import_continues_bit_identically() {
        let mut a = Controller::default();
        a.inputs.heading_reference = 0.2;
        a.inputs.sea_state = 3;
        a.initialize().unwrap();
        for k in 0..500 {
            a.inputs.heading = 0.001 * k as f64;
            a.sample();
        }
        let mut saved = Vec::new();
        a.export_state(&mut saved);
        let mut b = Controller {
            inputs: a.inputs,
            ..Controller::default()
        };
        b.import_state(&saved).unwrap();
        for k in 0..500 {
            a.inputs.heading = 0.3 - 0.001 * k as f64;
            b.inputs.heading = a.inputs.heading;
            a.sample();
            b.sample();
            assert_eq!(a.outputs, b.outputs);
        }
        saved.push(1.0);
        assert!(b.import_state(&saved).is_err());
        saved.truncate(10);
        assert!(b.import_state(&saved).is_err());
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
