//! The controller's parameters as the interface sets them, and the laws'
//! degree-based copies derived from them at initialization (the paper
//! states ADRC's and FOADRC's parameters for degrees).

use crate::actuator::ActuatorModel;
use crate::adrc::AdrcParams;
use crate::controller::strategy;
use crate::cost::CostWeights;
use crate::eso::EsoGains;
use crate::foadrc::FoadrcParams;
use crate::manoeuvre::ManoeuvreParams;
use crate::pid::PidGains;
use crate::sea_state_estimator::EstimatorParams;
use crate::shadow::{LawParams, NominalModel};
use crate::supervisor::SwitchingParams;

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
        self.laws.adrc.nlsef.prepare();
        self.laws.actuator.prepare(self.laws.h);
        self.switching.prepare(self.laws.h);
    }
}
