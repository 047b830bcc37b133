//! Shadow loops: how the strategies that do not drive the plant would do.
//!
//! Only one controller drives the plant, so e_i of Eq. 25 for the others must
//! come from a model. Each candidate runs, in closed loop, on a nominal model
//! of the plant (Eq. 12) driven by the disturbance estimated on the real plant.
//! Chosen over a windowed counterfactual replay because it is O(1) per sample
//! (no replay bursts), gives every candidate a continuous J, and treats all
//! candidates alike: the active one is scored on its shadow too, so no
//! candidate is favoured by being judged on the real plant.
//!
//! The shadows hold a fixed heading: their error is the candidate's response
//! to the disturbance alone. The fusion chooses a law for the sea it faces;
//! a heading change would otherwise score each law's reference response (the
//! slow arranged transient of ADRC against the fast one of FOADRC or PID's
//! saturated turn), which says nothing about the sea and, during every
//! manoeuvre, outweighed the schedule by tens of deg^2 and made the fusion
//! switch back and forth. For the linear nominal loop the error splits into a
//! reference part and a disturbance part, so nothing the sea decides is lost.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

use crate::actuator::ActuatorModel;
use crate::adrc::{Adrc, AdrcParams};
use crate::cost::{CostWeights, CostWindow};
use crate::eso::{Eso, EsoGains};
use crate::foadrc::{Foadrc, FoadrcParams};
use crate::pid::{Pid, PidGains};
use crate::rate_filter::RateFilter;

/// The plant as the supervisor models it: the linear sway-yaw model of
/// paper Eq. 12 in SI units (v in m/s, r in rad/s, delta in rad):
/// v' = a11 v + a12 r + b1 delta, r' = a21 v + a22 r + b2 delta + d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalModel {
    pub a11: f64,
    pub a12: f64,
    pub a21: f64,
    pub a22: f64,
    pub b1: f64,
    pub b2: f64,
}

impl Default for NominalModel {
    /// Eq. 12 with the default plant's coefficients.
    fn default() -> Self {
        let (m, iz, y_vdot, n_rdot, u) = (210.0, 137.4, -245.3, -194.4, 1.5);
        let (y_v, y_r, n_v, n_r, y_delta, n_delta) = (-267.0, 21.5, -43.7, -158.2, -56.0, 91.7);
        let (mv, izz) = (m - y_vdot, iz - n_rdot);
        NominalModel {
            a11: y_v / mv,
            a12: (y_r - m * u) / mv,
            a21: n_v / izz,
            a22: n_r / izz,
            b1: y_delta / mv,
            b2: n_delta / izz,
        }
    }
}

const DEG: f64 = std::f64::consts::PI / 180.0;

impl NominalModel {
    /// The yaw acceleration the hull's own motion explains, a21 v + a22 r
    /// (deg/s^2; v in m/s, r in deg/s): the known part f0 of a
    /// model-assisted ESO.
    #[inline]
    pub fn yaw_part(&self, v: f64, r_deg: f64) -> f64 {
        self.a21 * v / DEG + self.a22 * r_deg
    }

    /// (v', r') with r, delta and d in degrees (v in m/s, r' in deg/s^2).
    #[inline]
    fn derivatives(&self, v: f64, r_deg: f64, delta_deg: f64, d_deg: f64) -> (f64, f64) {
        (
            self.a11 * v + DEG * (self.a12 * r_deg + self.b1 * delta_deg),
            self.a21 * v / DEG + self.a22 * r_deg + self.b2 * delta_deg + d_deg,
        )
    }
}

/// The input-referred disturbance: the ESO's yaw acceleration z3 + b0 delta
/// minus what the nominal model explains (its yaw damping, rudder and the
/// sway coupling, with the sway velocity reconstructed by a model observer).
/// What is left, d in r' = a21 v + a22 r + b2 delta + d, is the external
/// (wave) yaw acceleration, whichever controller drives the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisturbanceObserver {
    /// Reconstructed sway velocity, m/s.
    pub v: f64,
}

impl DisturbanceObserver {
    /// One sample; returns d in deg/s^2.
    #[inline]
    pub fn update(
        &mut self,
        model: &NominalModel,
        eso: &Eso,
        applied_deg: f64,
        b0: f64,
        h: f64,
    ) -> f64 {
        let (v_dot, r_dot_model) = model.derivatives(self.v, eso.z2, applied_deg, 0.0);
        self.v += h * v_dot;
        eso.z3 + eso.known + b0 * applied_deg - r_dot_model
    }
}

/// The laws' parameters, shared by the real loop and the shadows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawParams {
    pub pid: PidGains,
    pub eso: EsoGains,
    /// ESO input gain b0, (deg/s^2)/deg.
    pub b0: f64,
    pub adrc: AdrcParams,
    pub foadrc: FoadrcParams,
    pub actuator: ActuatorModel,
    pub model: NominalModel,
    /// Give the ESO the nominal model's yaw acceleration f0 = a21 v + a22 r.
    pub model_assisted_eso: bool,
    pub rate_filter_frequency: f64,
    pub rate_filter_damping: f64,
    /// Sample period h, s.
    pub h: f64,
}

impl LawParams {
    /// The known acceleration f0 for an ESO at sway velocity `v` (m/s): the
    /// nominal model's part with a model-assisted ESO, else 0.
    #[inline]
    pub fn known(&self, v: f64, eso: &Eso) -> f64 {
        if self.model_assisted_eso {
            self.model.yaw_part(v, eso.z2)
        } else {
            0.0
        }
    }
}

/// PID command in degrees from heading and target in degrees (PID gains
/// are in radians; the law is linear, so only the limits need converting).
#[inline]
pub fn pid_command(
    pid: &mut Pid,
    filter: &mut RateFilter,
    gains: &PidGains,
    y_deg: f64,
    target_deg: f64,
    h: f64,
    holding: bool,
) -> f64 {
    let y = y_deg.to_radians();
    let (_, rate) = filter.update(y);
    pid.update(gains, (target_deg - y_deg).to_radians(), rate, h, holding)
        .to_degrees()
}

/// One candidate's law with its own observer.
#[derive(Clone, Debug, PartialEq)]
pub enum CandidateLaw {
    Pid { pid: Pid, filter: RateFilter },
    Adrc { adrc: Adrc, eso: Eso },
    Foadrc { foadrc: Foadrc, eso: Eso },
}

/// A candidate in closed loop with the nominal model.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowLoop {
    pub law: CandidateLaw,
    /// Shadow sway velocity, m/s.
    pub v: f64,
    /// Shadow heading, deg.
    pub psi: f64,
    /// Shadow yaw rate, deg/s.
    pub r: f64,
    /// Shadow applied rudder, deg.
    pub delta: f64,
    pub cost: CostWindow,
}

impl ShadowLoop {
    /// Candidate `strategy` (1 PID, 2 ADRC, 3 FOADRC) at rest on its held heading 0.
    pub fn new(strategy: i32, p: &LawParams, weights: CostWeights, window: usize) -> ShadowLoop {
        let law = match strategy {
            1 => {
                let mut filter =
                    RateFilter::new(p.rate_filter_frequency, p.rate_filter_damping, p.h);
                filter.reset(0.0);
                CandidateLaw::Pid {
                    pid: Pid::default(),
                    filter,
                }
            }
            2 => CandidateLaw::Adrc {
                adrc: Adrc::new(0.0),
                eso: Eso::new(0.0),
            },
            _ => CandidateLaw::Foadrc {
                foadrc: Foadrc::new(&p.foadrc, 0.0, p.h),
                eso: Eso::new(0.0),
            },
        };
        ShadowLoop {
            law,
            v: 0.0,
            psi: 0.0,
            r: 0.0,
            delta: 0.0,
            cost: CostWindow::new(weights, window),
        }
    }

    /// One sample under disturbance `d` (deg/s^2), holding heading 0;
    /// returns J of this candidate.
    #[inline]
    pub fn step(&mut self, p: &LawParams, d: f64) -> f64 {
        let h = p.h;
        let target_deg = 0.0;
        let command = match &mut self.law {
            CandidateLaw::Pid { pid, filter } => {
                pid_command(pid, filter, &p.pid, self.psi, target_deg, h, true)
            }
            CandidateLaw::Adrc { adrc, eso } => {
                eso.update(&p.eso, self.psi, self.delta, p.b0, p.known(self.v, eso), h);
                adrc.command(&p.adrc, target_deg, eso, p.b0, h)
            }
            CandidateLaw::Foadrc { foadrc, eso } => {
                eso.update(&p.eso, self.psi, self.delta, p.b0, p.known(self.v, eso), h);
                foadrc.command(&p.foadrc, target_deg, eso, p.b0, h)
            }
        };
        // Semi-implicit Euler on the nominal model, rudder held over the sample.
        let (v_dot, r_dot) = p.model.derivatives(self.v, self.r, self.delta, d);
        self.v += h * v_dot;
        self.r += h * r_dot;
        self.psi += h * self.r;
        self.delta = p.actuator.advance(self.delta, command, h);
        self.cost.update(target_deg - self.psi)
    }
}

impl Persist for DisturbanceObserver {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.v);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.v = r.finite_f64("disturbance observer sway velocity")?;
        Ok(())
    }
}

/// The nominal model's state, the candidate law's (and its ESO's), then the
/// cost window. Which law a shadow runs follows from its position.
impl Persist for ShadowLoop {
    fn save(&self, w: &mut StateWriter) {
        for x in [self.v, self.psi, self.r, self.delta] {
            w.f64(x);
        }
        match &self.law {
            CandidateLaw::Pid { pid, filter } => {
                pid.save(w);
                filter.save(w);
            }
            CandidateLaw::Adrc { adrc, eso } => {
                adrc.save(w);
                eso.save(w);
            }
            CandidateLaw::Foadrc { foadrc, eso } => {
                foadrc.save(w);
                eso.save(w);
            }
        }
        self.cost.save(w);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.v = r.finite_f64("shadow sway velocity")?;
        self.psi = r.finite_f64("shadow heading")?;
        self.r = r.finite_f64("shadow yaw rate")?;
        self.delta = r.finite_f64("shadow rudder")?;
        match &mut self.law {
            CandidateLaw::Pid { pid, filter } => {
                pid.load(r)?;
                filter.load(r)?;
            }
            CandidateLaw::Adrc { adrc, eso } => {
                adrc.load(r)?;
                eso.load(r)?;
            }
            CandidateLaw::Foadrc { foadrc, eso } => {
                foadrc.load(r)?;
                eso.load(r)?;
            }
        }
        self.cost.load(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::supervisor::{ADRC, FOADRC, PID};
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        use fmi2_testkit::persist::{load, saved};
        let params = crate::params::ControllerParams::default();
        let laws = params.laws;
        for strategy in [PID, ADRC, FOADRC] {
            let fresh = ShadowLoop::new(strategy, &laws, params.cost, 50);
            let mut a = fresh.clone();
            for k in 0..200 {
                a.step(&laws, 0.1 * (k % 7) as f64);
            }
            round_trips_and_refuses(&a, &fresh, 4);
            let mut b = fresh.clone();
            load(&mut b, &saved(&a)).unwrap();
            for _ in 0..200 {
                assert_eq!(a.step(&laws, 0.3).to_bits(), b.step(&laws, 0.3).to_bits());
            }
        }
        round_trips_and_refuses(
            &DisturbanceObserver { v: 0.4 },
            &DisturbanceObserver::default(),
            1,
        );
    }
}
