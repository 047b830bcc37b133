//! The heading plant: hull (Eq. 12), rudder servo, sea state, waves, current
//! and heading sensor, integrated with fixed-step RK4 sub-steps inside each
//! communication step. The disturbances come from the environment grid
//! ([`crate::environment`]); the stages' sin and cos from [`crate::trig`].

use crate::current::{Current, CurrentSettings, CurrentStep};
use crate::environment::{stream, Environment, EnvironmentSample};
use crate::hull::{HullCoefficients, LinearHull};
use crate::nonlinear::{self, Forces, HorizontalState, NonlinearCoefficients};
use crate::rng::Pcg64;
use crate::sea_state::SeaStateTable;
use crate::servo::RudderServo;
use crate::spectral::{SpectralSea, SpectralSettings};
use crate::trig::{relative, Trig, TrigCache};
use crate::waves::{PaperWave, PaperWaveSettings};
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use std::f64::consts::TAU;

/// Wrap an angle to [0, 2 pi).
#[inline]
pub fn wrap_to_two_pi(angle: f64) -> f64 {
    if (0.0..TAU).contains(&angle) {
        return angle; // what rem_euclid returns, without its fmod
    }
    if (-TAU..0.0).contains(&angle) {
        let wrapped = angle + TAU; // rem_euclid's own arithmetic here
        return if wrapped >= TAU { 0.0 } else { wrapped };
    }
    let wrapped = angle.rem_euclid(TAU);
    // rem_euclid can round up to exactly TAU for tiny negative inputs.
    if wrapped >= TAU {
        0.0
    } else {
        wrapped
    }
}

/// `wave_model` parameter values.
pub mod wave_model {
    pub const NONE: i32 = 0;
    pub const PAPER: i32 = 1;
    pub const SPECTRAL: i32 = 2;
}

/// `hull_model` parameter values.
pub mod hull_model {
    pub const LINEAR: i32 = 0;
    pub const NONLINEAR: i32 = 1;
}

/// `current_model` parameter values.
pub mod current_model {
    pub const NONE: i32 = 0;
    pub const GAUSS_MARKOV: i32 = 1;
}

/// Continuous state: surge and sway velocity, yaw rate, unwrapped heading,
/// applied rudder, and the earth-fixed position. Velocities are absolute
/// (relative to the earth), in the body frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantState {
    pub u: f64,
    pub v: f64,
    pub r: f64,
    pub psi: f64,
    pub delta: f64,
    pub north: f64,
    pub east: f64,
}

impl PlantState {
    #[inline]
    fn add(&self, k: &PlantState, f: f64) -> PlantState {
        PlantState {
            u: self.u + f * k.u,
            v: self.v + f * k.v,
            r: self.r + f * k.r,
            psi: self.psi + f * k.psi,
            delta: self.delta + f * k.delta,
            north: self.north + f * k.north,
            east: self.east + f * k.east,
        }
    }

    fn is_finite(&self) -> bool {
        [
            self.u, self.v, self.r, self.psi, self.delta, self.north, self.east,
        ]
        .iter()
        .all(|x| x.is_finite())
    }
}

/// Parameters that are neither hull, servo nor environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Heading at the start time, rad.
    pub initial_heading: f64,
    /// Largest RK4 sub-step, s.
    pub max_internal_step: f64,
    /// Period of the waves-and-current grid, s.
    pub environment_sample_period: f64,
    /// Seed of the instance's random-number generator.
    pub seed: i32,
    /// 0 none, 1 paper (Fossen response model), 2 spectral.
    pub wave_model: i32,
    /// 0 none, 1 Gauss-Markov.
    pub current_model: i32,
    /// 0 linear (Eq. 12), 1 nonlinear horizontal plane.
    pub hull_model: i32,
    /// JONSWAP gamma, kept while the modified PM spectrum is selected.
    pub jonswap_gamma: f64,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            initial_heading: 0.0,
            max_internal_step: 0.01,
            environment_sample_period: 0.01,
            seed: 1,
            wave_model: wave_model::PAPER,
            current_model: current_model::GAUSS_MARKOV,
            hull_model: hull_model::LINEAR,
            jonswap_gamma: crate::spectral::DEFAULT_GAMMA,
        }
    }
}

/// Heading sensor: white noise and a constant bias on the measured heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorSettings {
    /// Standard deviation of the white heading noise, rad (default 0.05 deg).
    pub noise_std: f64,
    /// Constant bias, rad.
    pub bias: f64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        SensorSettings {
            noise_std: 0.05f64.to_radians(),
            bias: 0.0,
        }
    }
}

/// Inputs of the plant FMU.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    /// Commanded rudder angle, rad.
    pub rudder_command: f64,
    /// WMO sea-state code 0..9 (paper Table 2).
    pub sea_state: i32,
}

/// The AUV heading plant.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub hull: HullCoefficients,
    pub nonlinear: NonlinearCoefficients,
    pub servo: RudderServo,
    pub settings: SimulationSettings,
    pub sea: SeaStateTable,
    pub paper_waves: PaperWaveSettings,
    pub spectral_waves: SpectralSettings,
    pub current_settings: CurrentSettings,
    pub sensor: SensorSettings,
    pub inputs: PlantInputs,
    pub state: PlantState,
    pub environment: Environment,
    /// The disturbances at the last communication point (outputs).
    pub loads: EnvironmentSample,
    pub sensor_rng: Pcg64,
    heading_measured: f64,
    dynamics: LinearHull,
    heading_trig: TrigCache,
    direction_trig: TrigCache,
}

impl Default for Plant {
    fn default() -> Self {
        let hull = HullCoefficients::default();
        let settings = SimulationSettings::default();
        let mut rng = Pcg64::from_seed(settings.seed);
        let paper_waves = PaperWaveSettings::default();
        let current_settings = CurrentSettings::default();
        Plant {
            dynamics: LinearHull::new(&hull),
            hull,
            nonlinear: NonlinearCoefficients::default(),
            servo: RudderServo::default(),
            environment: Environment {
                wave: PaperWave::new(paper_waves, 0.0, &mut rng),
                spectral: None,
                current: Current::new(&current_settings, 0.0, &mut rng),
                wave_rng: rng,
                current_rng: rng,
                period_ns: 10_000_000,
                index: 1,
                previous: EnvironmentSample::default(),
                next: EnvironmentSample::default(),
                current_step: CurrentStep::new(&current_settings, 0.01),
            },
            sensor_rng: rng,
            settings,
            sea: SeaStateTable::default(),
            paper_waves,
            spectral_waves: SpectralSettings::default(),
            current_settings,
            sensor: SensorSettings::default(),
            inputs: PlantInputs::default(),
            state: PlantState::default(),
            loads: EnvironmentSample::default(),
            heading_measured: 0.0,
            heading_trig: TrigCache::default(),
            direction_trig: TrigCache::default(),
        }
    }
}

impl Plant {
    /// Check the parameters, seed the generator streams, and set the initial
    /// state: waves and current start in their stationary regime for the
    /// current code, and the vehicle drifts with the water.
    pub fn initialize(&mut self) -> Result<(), String> {
        // Single-parameter ranges are enforced by the setters; check the combinations.
        self.validate()?;
        self.refresh_dynamics();
        let seed = self.settings.seed;
        let code = self.inputs.sea_state;
        let mut wave_rng = Pcg64::stream(seed, stream::WAVES);
        let mut current_rng = Pcg64::stream(seed, stream::CURRENT);
        let wave = PaperWave::new(self.paper_waves, self.sea.hs(code), &mut wave_rng);
        let spectral = (self.settings.wave_model == wave_model::SPECTRAL).then(|| {
            let settings = self.spectral_settings();
            SpectralSea::new(&settings, &self.hull, self.sea.hs(code), &mut wave_rng)
        });
        let current = Current::new(
            &self.current_settings,
            self.sea.mean_current(code),
            &mut current_rng,
        );
        let period_ns = self.environment_period_ns();
        self.environment = Environment {
            wave,
            spectral,
            current,
            wave_rng,
            current_rng,
            period_ns,
            index: 0,
            previous: EnvironmentSample::default(),
            next: EnvironmentSample::default(),
            current_step: CurrentStep::new(&self.current_settings, period_ns as f64 * 1e-9),
        };
        self.environment.next = self
            .environment
            .sample(self.settings.wave_model, self.settings.current_model);
        self.advance_environment();
        self.sensor_rng = Pcg64::stream(seed, stream::SENSOR);
        self.loads = self.environment.at(0.0);
        let psi = self.settings.initial_heading;
        let running =
            HorizontalState::straight_running(&self.hull, self.loads.current_body_velocity(psi));
        self.state = PlantState {
            u: running.u,
            v: running.v,
            psi,
            ..PlantState::default()
        };
        self.heading_measured = self.measure();
        Ok(())
    }

    /// The JONSWAP gamma parameter.
    pub fn jonswap_gamma(&self) -> f64 {
        self.settings.jonswap_gamma
    }

    /// The spectral settings in force (the transition time is shared with paper mode).
    pub fn spectral_settings(&self) -> SpectralSettings {
        SpectralSettings {
            transition_time: self.paper_waves.transition_time,
            ..self.spectral_waves
        }
    }

    /// Checks that involve several parameters (each one's range is enforced
    /// by its setter).
    pub fn validate(&self) -> Result<(), String> {
        self.hull.validate()?;
        if self.settings.wave_model == wave_model::SPECTRAL {
            self.spectral_settings().validate()?;
        }
        if self.settings.hull_model == hull_model::NONLINEAR {
            self.nonlinear.validate(&self.hull)?;
        }
        Ok(())
    }

    /// Recompute the state-space matrices from the coefficients.
    pub fn refresh_dynamics(&mut self) {
        self.dynamics = LinearHull::new(&self.hull);
    }

    /// The environment grid period for `environment_sample_period`, ns.
    fn environment_period_ns(&self) -> u64 {
        ((self.settings.environment_sample_period * 1e9).round() as u64).max(1)
    }

    /// An environment shaped by the parameters (grid period, current step,
    /// spectral components allocated or not) for [`Persist::load`] to fill.
    fn configured_environment(&self) -> Environment {
        let mut rng = Pcg64::from_seed(0);
        let period_ns = self.environment_period_ns();
        Environment {
            wave: PaperWave::new(self.paper_waves, 0.0, &mut rng),
            spectral: (self.settings.wave_model == wave_model::SPECTRAL)
                .then(|| SpectralSea::new(&self.spectral_settings(), &self.hull, 0.0, &mut rng)),
            current: Current::new(&self.current_settings, 0.0, &mut rng),
            wave_rng: rng,
            current_rng: rng,
            period_ns,
            index: 1,
            previous: EnvironmentSample::default(),
            next: EnvironmentSample::default(),
            current_step: CurrentStep::new(&self.current_settings, period_ns as f64 * 1e-9),
        }
    }

    /// Significant wave height in force for the current code, m.
    pub fn significant_wave_height(&self) -> f64 {
        match self.settings.wave_model {
            wave_model::NONE => 0.0,
            _ => self.sea.hs(self.inputs.sea_state),
        }
    }

    /// Move the environment grid one period on (see [`Environment::advance`]).
    fn advance_environment(&mut self) {
        let code = self.inputs.sea_state;
        self.environment.advance(
            self.sea.hs(code),
            self.sea.mean_current(code),
            &self.current_settings,
            self.settings.wave_model,
            self.settings.current_model,
        );
    }

    /// Time derivative of the state for rudder command `command` under the
    /// disturbances `env` (Eq. 12 with the wave loads and the current).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn derivative(
        &self,
        s: &PlantState,
        command: f64,
        env: &EnvironmentSample,
        heading: &Trig,
        direction: &Trig,
        inverse_time_constant: f64,
    ) -> PlantState {
        let (sin_psi, cos_psi) = heading.at(s.psi);
        let current = env.current_body_velocity_trig(relative(
            direction,
            env.current_direction,
            sin_psi,
            cos_psi,
        ));
        let (u_dot, v_dot, r_dot, u) = if self.settings.hull_model == hull_model::NONLINEAR {
            let horizontal = HorizontalState {
                u: s.u,
                v: s.v,
                r: s.r,
            };
            let external = Forces {
                sway: env.wave_sway_force,
                yaw: env.wave_yaw_moment,
            };
            let d = nonlinear::derivatives(
                &self.hull,
                &self.nonlinear,
                &horizontal,
                s.delta,
                current,
                &external,
            );
            (d.u, d.v, d.r, s.u)
        } else {
            // Eq. 12; hydrodynamic forces act on the velocity relative to the
            // water, at constant speed U through the water.
            let (v_dot, r_dot) = self.dynamics.derivatives(s.v - current.1, s.r, s.delta);
            (
                0.0,
                v_dot + env.wave_sway_force * self.dynamics.inverse_sway_inertia,
                r_dot + env.wave_yaw_moment * self.dynamics.inverse_yaw_inertia,
                self.hull.speed + current.0,
            )
        };
        let (north, east) = nonlinear::position_rates_trig(
            sin_psi,
            cos_psi,
            &HorizontalState { u, v: s.v, r: s.r },
        );
        PlantState {
            u: u_dot,
            v: v_dot,
            r: r_dot,
            psi: s.r,
            delta: self
                .servo
                .rate_towards(s.delta, command, inverse_time_constant),
            north,
            east,
        }
    }

    /// One classical Runge-Kutta step from `start_ns` over `dt_ns` (inside one
    /// environment interval), with the command held.
    #[inline]
    fn rk4(
        &self,
        s: PlantState,
        command: f64,
        start_ns: f64,
        dt_ns: f64,
        heading: &Trig,
        direction: &Trig,
    ) -> PlantState {
        let dt = dt_ns * 1e-9;
        let env0 = self.environment.at(start_ns);
        let env_mid = self.environment.at(start_ns + 0.5 * dt_ns);
        let env1 = self.environment.at(start_ns + dt_ns);
        let (h, r, t) = (heading, direction, 1.0 / self.servo.time_constant);
        let k1 = self.derivative(&s, command, &env0, h, r, t);
        let k2 = self.derivative(&s.add(&k1, dt / 2.0), command, &env_mid, h, r, t);
        let k3 = self.derivative(&s.add(&k2, dt / 2.0), command, &env_mid, h, r, t);
        let k4 = self.derivative(&s.add(&k3, dt), command, &env1, h, r, t);
        let mut next = s;
        let w = dt / 6.0;
        for (k, f) in [(k1, w), (k2, 2.0 * w), (k3, 2.0 * w), (k4, w)] {
            next = next.add(&k, f);
        }
        next.delta = next.delta.clamp(-self.servo.limit, self.servo.limit);
        let (sin_psi, cos_psi) = heading.at(next.psi);
        let current = env1.current_body_velocity_trig(relative(
            direction,
            env1.current_direction,
            sin_psi,
            cos_psi,
        ));
        if self.settings.hull_model == hull_model::NONLINEAR {
            let horizontal = HorizontalState {
                u: next.u,
                v: next.v,
                r: next.r,
            };
            next.u =
                nonlinear::constrain_surge(&self.hull, &self.nonlinear, &horizontal, current).u;
        } else {
            next.u = self.hull.speed + current.0;
        }
        next
    }

    /// Advance from `start_ns` by `size_ns` (ns since the start time): RK4
    /// sub-steps no longer than `max_internal_step` that never straddle an
    /// environment grid point, then one heading measurement. Returns an error
    /// text if the state went non-finite.
    pub fn advance(&mut self, start_ns: u64, size_ns: u64) -> Result<(), String> {
        let env = &self.environment;
        let next_ns = env.time_of_next_ns();
        if start_ns > next_ns || start_ns + env.period_ns < next_ns {
            // Only a restored state whose clock and grid disagree gets here.
            return Err(format!(
                "the environment grid (next sample at {next_ns} ns) does not match the FMU time \
                 {start_ns} ns"
            ));
        }
        let end_ns = start_ns + size_ns;
        let max_substep_ns = ((self.settings.max_internal_step * 1e9) as u64).max(1);
        let command = self.inputs.rudder_command;
        let mut s = self.state;
        let mut t_ns = start_ns;
        while t_ns < end_ns {
            let grid_ns = self.environment.time_of_next_ns();
            if t_ns >= grid_ns {
                self.advance_environment();
                continue;
            }
            let segment_end = end_ns.min(grid_ns);
            let substeps = (segment_end - t_ns).div_ceil(max_substep_ns);
            let dt_ns = (segment_end - t_ns) as f64 / substeps as f64;
            for j in 0..substeps {
                let heading = self.heading_trig.near(s.psi);
                let direction = self
                    .direction_trig
                    .near(self.environment.next.current_direction);
                s = self.rk4(
                    s,
                    command,
                    t_ns as f64 + j as f64 * dt_ns,
                    dt_ns,
                    &heading,
                    &direction,
                );
            }
            t_ns = segment_end;
        }
        if !s.is_finite() {
            return Err(format!(
                "plant state went non-finite (u = {}, v = {}, r = {}, psi = {}, delta = {})",
                s.u, s.v, s.r, s.psi, s.delta
            ));
        }
        // Keep the heading in [-pi, pi] (one turn at a time, no fmod): the
        // wraps of the outputs then always take their short paths.
        if s.psi > std::f64::consts::PI {
            s.psi -= TAU;
        } else if s.psi < -std::f64::consts::PI {
            s.psi += TAU;
        }
        self.state = s;
        self.loads = self.environment.at(end_ns as f64);
        self.heading_measured = self.measure();
        Ok(())
    }

    /// One sensor reading: true heading + bias + white noise, wrapped.
    fn measure(&mut self) -> f64 {
        let noise = if self.sensor.noise_std > 0.0 {
            self.sensor.noise_std * self.sensor_rng.normal()
        } else {
            0.0
        };
        wrap_to_two_pi(self.state.psi + self.sensor.bias + noise)
    }

    /// True heading wrapped to [0, 2 pi), rad.
    pub fn heading(&self) -> f64 {
        wrap_to_two_pi(self.state.psi)
    }

    /// Heading as the sensor reported it at the last communication point, rad.
    pub fn heading_measured(&self) -> f64 {
        self.heading_measured
    }
}

impl Persist for PlantState {
    fn save(&self, w: &mut StateWriter) {
        for x in [
            self.u, self.v, self.r, self.psi, self.delta, self.north, self.east,
        ] {
            w.f64(x);
        }
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = PlantState {
            u: r.finite_f64("surge velocity")?,
            v: r.finite_f64("sway velocity")?,
            r: r.finite_f64("yaw rate")?,
            psi: r.finite_f64("heading")?,
            delta: r.finite_f64("rudder angle")?,
            north: r.finite_f64("north")?,
            east: r.finite_f64("east")?,
        };
        Ok(())
    }
}

/// The plant's internal state in a fixed order: hull and servo state, the
/// last heading reading and the sensor's stream, the environment, and the
/// loads at the last communication point. The servo and the hull
/// coefficients are parameters (restored by the core); the state-space
/// matrices and the sin/cos caches are derived.
impl Persist for Plant {
    fn save(&self, w: &mut StateWriter) {
        self.state.save(w);
        w.f64(self.heading_measured);
        self.sensor_rng.save(w);
        self.environment.save(w);
        self.loads.save(w);
    }

    /// Checks the restored parameters as initialization does, then reads
    /// into an environment built for them.
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.validate().map_err(StateError)?;
        self.refresh_dynamics();
        self.environment = self.configured_environment();
        self.state.load(r)?;
        self.heading_measured = r.finite_f64("measured heading")?;
        self.sensor_rng.load(r)?;
        self.environment.load(r)?;
        self.loads.load(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved};

    /// Advance `n` communication steps of `h` seconds from where `p` is.
    fn run(p: &mut Plant, n: usize, h: f64, clock_ns: &mut u64) {
        let size = (h * 1e9).round() as u64;
        for _ in 0..n {
            p.advance(*clock_ns, size).unwrap();
            *clock_ns += size;
        }
    }

    /// A calm plant: no waves, current or sensor noise.
    fn calm() -> Plant {
        let mut p = Plant::default();
        p.sensor.noise_std = 0.0;
        p.initialize().unwrap();
        p
    }

    #[test]
    fn wrap_is_in_range() {
        for a in [-1e-18, -0.1, 0.0, 1.0, TAU, 7.0 * TAU + 0.5, -3.0 * TAU] {
            let w = wrap_to_two_pi(a);
            assert!((0.0..TAU).contains(&w), "{a} -> {w}");
        }
    }

    #[test]
    fn steady_turn_rate_matches_nomoto_gain() {
        let mut p = calm();
        p.inputs.rudder_command = 2f64.to_radians();
        run(&mut p, 10_000, 0.01, &mut 0);
        let expected = p.hull.nomoto().gain * 2f64.to_radians();
        assert!(
            (p.state.r - expected).abs() < 1e-9 * expected.abs().max(1.0),
            "{} vs {expected}",
            p.state.r
        );
        assert!((p.state.delta - 2f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn substeps_converge_to_the_same_trajectory() {
        let final_state = |h: f64, n: usize| {
            let mut p = calm();
            p.inputs.rudder_command = 0.2;
            run(&mut p, n, h, &mut 0);
            p.state
        };
        let fine = final_state(0.001, 10_000);
        let coarse = final_state(0.1, 100); // ten sub-steps each
        assert!(
            (fine.psi - coarse.psi).abs() < 1e-6,
            "{} {}",
            fine.psi,
            coarse.psi
        );
    }

    #[test]
    fn wave_realisation_does_not_depend_on_the_communication_step() {
        let moment_at_10_s = |h: f64| {
            let mut p = Plant::default();
            p.inputs.sea_state = 3;
            p.initialize().unwrap();
            run(&mut p, (10.0 / h).round() as usize, h, &mut 0);
            (p.loads.wave_yaw_moment, p.loads.current_speed)
        };
        let reference = moment_at_10_s(0.01);
        assert!(reference.0 != 0.0);
        for h in [0.005, 0.05, 0.25] {
            let other = moment_at_10_s(h);
            assert!(
                (other.0 - reference.0).abs() < 1e-12,
                "h {h}: {other:?} vs {reference:?}"
            );
            assert!((other.1 - reference.1).abs() < 1e-12);
        }
    }

    #[test]
    fn rudder_respects_saturation() {
        let mut p = calm();
        p.inputs.rudder_command = 1.0;
        let mut clock = 0;
        for _ in 0..500 {
            run(&mut p, 1, 0.01, &mut clock);
            assert!(p.state.delta <= p.servo.limit);
        }
        assert!((p.state.delta - p.servo.limit).abs() < 1e-12);
    }

    #[test]
    fn straight_run_goes_north_at_the_forward_speed() {
        let mut p = calm();
        p.settings.current_model = current_model::NONE;
        run(&mut p, 1000, 0.01, &mut 0);
        assert!((p.state.north - 15.0).abs() < 1e-9 && p.state.east.abs() < 1e-12);
    }

    #[test]
    fn a_steady_current_only_makes_the_vehicle_drift() {
        let mut p = Plant::default();
        p.sensor.noise_std = 0.0;
        p.settings.wave_model = wave_model::NONE;
        p.inputs.sea_state = 3;
        p.current_settings.speed_variation = 0.0;
        p.current_settings.direction_diffusion = 0.0;
        p.initialize().unwrap();
        run(&mut p, 60_000, 0.01, &mut 0);
        // Heading unchanged, sway velocity equal to the current's.
        let (_, v_c) = p.loads.current_body_velocity(p.state.psi);
        assert!(v_c.abs() > 0.1);
        assert!(p.state.psi.abs() < 1e-9, "{}", p.state.psi);
        assert!((p.state.v - v_c).abs() < 1e-9);
    }

    #[test]
    fn nonlinear_model_follows_the_linear_one_for_a_small_rudder_step() {
        let yaw_rates = |model: i32| {
            let mut p = calm();
            p.settings.current_model = current_model::NONE;
            p.settings.hull_model = model;
            p.initialize().unwrap();
            p.inputs.rudder_command = 2f64.to_radians();
            let mut clock = 0;
            (0..6000)
                .map(|_| {
                    run(&mut p, 1, 0.01, &mut clock);
                    p.state.r
                })
                .collect::<Vec<f64>>()
        };
        let linear = yaw_rates(hull_model::LINEAR);
        let nonlinear = yaw_rates(hull_model::NONLINEAR);
        let scale = linear.last().unwrap().abs();
        let worst = linear
            .iter()
            .zip(&nonlinear)
            .skip(100)
            .map(|(a, b)| (a - b).abs() / scale)
            .fold(0.0, f64::max);
        assert!(worst < 0.05, "{worst}");
    }

    #[test]
    fn spectral_waves_load_the_hull_and_report_the_elevation() {
        let mut p = Plant::default();
        p.settings.wave_model = wave_model::SPECTRAL;
        p.inputs.sea_state = 3;
        p.initialize().unwrap();
        let mut clock = 0;
        let mut elevation_square = 0.0;
        let n = 60_000;
        for _ in 0..n {
            run(&mut p, 1, 0.01, &mut clock);
            elevation_square += p.loads.wave_elevation.powi(2);
        }
        let hs = 4.0 * (elevation_square / n as f64).sqrt();
        assert!((hs - 1.0).abs() < 0.15, "{hs}");
        assert!(p.loads.wave_yaw_moment != 0.0 && p.loads.wave_sway_force != 0.0);
    }

    #[test]
    fn nonlinear_model_runs_stably_at_full_rudder_in_waves() {
        let mut p = Plant::default();
        p.settings.hull_model = hull_model::NONLINEAR;
        p.inputs.sea_state = 4;
        p.initialize().unwrap();
        p.inputs.rudder_command = 1.0; // saturates at 25 deg
        run(&mut p, 30_000, 0.01, &mut 0);
        assert!(
            p.state.is_finite() && p.state.u > 0.5 && p.state.r.abs() < 1.0,
            "{:?}",
            p.state
        );
    }

    #[test]
    fn sensor_noise_has_the_requested_std_and_true_heading_stays_clean() {
        let mut p = Plant::default();
        p.settings.wave_model = wave_model::NONE;
        p.settings.current_model = current_model::NONE;
        p.settings.initial_heading = 1.0;
        p.sensor.bias = 0.01;
        p.initialize().unwrap();
        let n = 20_000;
        let mut clock = 0;
        let errors: Vec<f64> = (0..n)
            .map(|_| {
                run(&mut p, 1, 0.01, &mut clock);
                p.heading_measured() - p.heading()
            })
            .collect();
        assert_eq!(p.heading(), 1.0);
        let mean = errors.iter().sum::<f64>() / n as f64;
        let std = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!((mean - 0.01).abs() < 1e-5, "{mean}");
        assert!((std / p.sensor.noise_std - 1.0).abs() < 0.03, "{std}");
    }

    /// A default plant carrying `p`'s parameters and inputs, as the core
    /// builds one before loading a state into it.
    fn with_parameters_of(p: &Plant) -> Plant {
        Plant {
            hull: p.hull,
            nonlinear: p.nonlinear,
            servo: p.servo,
            settings: p.settings,
            sea: p.sea,
            paper_waves: p.paper_waves,
            spectral_waves: p.spectral_waves,
            current_settings: p.current_settings,
            sensor: p.sensor,
            inputs: p.inputs,
            ..Plant::default()
        }
    }

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        for (waves, hull) in [
            (wave_model::PAPER, hull_model::LINEAR),
            (wave_model::SPECTRAL, hull_model::NONLINEAR),
        ] {
            let mut a = Plant::default();
            a.settings.wave_model = waves;
            a.settings.hull_model = hull;
            a.settings.environment_sample_period = 0.05;
            a.current_settings.time_constant = 7.0;
            a.current_settings.transition_time = 2.0;
            a.inputs.sea_state = 5;
            a.initialize().unwrap();
            a.inputs.rudder_command = 0.1;
            let mut clock = 0;
            run(&mut a, 321, 0.01, &mut clock);
            let bytes = saved(&a);
            let mut b = with_parameters_of(&a);
            load(&mut b, &bytes).unwrap();
            // Equal but for derived data (the waves' discretisation is
            // recomputed at the next grid step).
            assert_eq!(saved(&b), bytes);
            for _ in 0..2000 {
                let mut clock_b = clock;
                run(&mut a, 1, 0.01, &mut clock);
                run(&mut b, 1, 0.01, &mut clock_b);
                assert_eq!(a.state, b.state);
                assert_eq!(
                    a.heading_measured().to_bits(),
                    b.heading_measured().to_bits()
                );
                assert_eq!(a.loads, b.loads);
            }
            assert_eq!(a, b);
        }
    }

    #[test]
    fn truncated_and_non_finite_states_are_refused() {
        let mut a = Plant::default();
        a.initialize().unwrap();
        run(&mut a, 10, 0.01, &mut 0);
        let bytes = saved(&a);
        every_truncation_is_refused(&with_parameters_of(&a), &bytes);
        for field in 0..8 {
            let bad = fmi2_testkit::persist::with_nan_at(&bytes, 8 * field);
            assert!(
                load(&mut with_parameters_of(&a), &bad).is_err(),
                "field {field}"
            );
        }
        // Parameters that initialization would refuse are refused here too.
        let mut invalid = with_parameters_of(&a);
        invalid.hull.mass = -1e9;
        assert!(load(&mut invalid, &bytes).is_err());
    }
}
