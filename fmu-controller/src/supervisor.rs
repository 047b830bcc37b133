//! Hysteresis-based switching among PID, ADRC and FOADRC (paper §3.4-3.5,
//! Eq. 25-26, Fig. 5-6, after Hespanha et al. 2003).
//!
//! The sea-state code selects the preferred strategy (a parameter table:
//! PID for codes 0-1, ADRC for 2-3, FOADRC from 4 by default); every other
//! candidate carries a bias in its cost. With p active and q = argmin of the
//! biased costs, the supervisor switches to q only when J_p >= J_q + rho, the
//! dwell time since the last switch has passed, the rudder does not
//! saturate, the vehicle holds its heading (no manoeuvre in progress:
//! [`crate::manoeuvre`]), and the code is told or its estimate decides the
//! strategy (while it cannot, the fusion keeps the law it started with,
//! `undecided`: the costs of a sea the schedule has not seen yet cross the
//! schedule bias back and forth). A switch is bumpless: the output keeps the
//! old command and the difference decays (first order, `transfer_time`)
//! onto the new law.

use crate::prepared::Prepared;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Strategy codes.
pub const PID: i32 = 1;
pub const ADRC: i32 = 2;
pub const FOADRC: i32 = 3;

pub fn strategy_name(strategy: i32) -> &'static str {
    match strategy {
        PID => "PID",
        ADRC => "ADRC",
        FOADRC => "FOADRC",
        _ => "?",
    }
}

/// Switching parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchingParams {
    /// Preferred strategy per sea-state code 0..9.
    pub schedule: [i32; 10],
    /// Cost added to every candidate that the schedule does not prefer.
    pub schedule_bias: f64,
    /// The law while the sea state is unknown and its estimate cannot yet
    /// decide (FOADRC: the one that holds every sea state best).
    pub undecided: i32,
    /// Hysteresis constant rho.
    pub hysteresis: f64,
    /// Shortest time between two switches, s.
    pub dwell_time: f64,
    /// Time constant of the bumpless-transfer offset, s.
    pub transfer_time: f64,
    /// Largest difference between the command sent and the new law's at
    /// the moment of a switch, deg (waited for at most `transfer_time`).
    pub agreement: f64,
    /// The offset's `exp(-h / transfer_time)` over one sample, of `[h, transfer_time]`.
    pub offset_decay: Prepared<2>,
}

fn offset_decay([h, transfer_time]: [f64; 2]) -> f64 {
    libm::exp(-h / transfer_time)
}

impl Default for SwitchingParams {
    fn default() -> Self {
        SwitchingParams {
            // The paper's PID for sea state 1, ADRC for 3 and FOADRC for 4.
            // Code 2, which the paper leaves open, takes ADRC: there PID's
            // integral follows the current's slow variation too slowly (its
            // 30 s mean wanders by up to 0.085 deg), the ESO does not. FOADRC
            // continues upwards: with its rate shaping it holds sea state 5
            // best, and from code 6 on neither law holds the heading with a
            // 25 deg rudder (controller documentation, "Rough seas").
            schedule: [
                PID, PID, ADRC, ADRC, FOADRC, FOADRC, FOADRC, FOADRC, FOADRC, FOADRC,
            ],
            schedule_bias: 100.0,
            undecided: FOADRC,
            hysteresis: 0.1,
            dwell_time: 2.0,
            transfer_time: 1.0,
            agreement: 0.1,
            offset_decay: Prepared::default(),
        }
    }
}

impl SwitchingParams {
    /// Compute the offset's decay for samples of period `h`.
    pub fn prepare(&mut self, h: f64) {
        self.offset_decay = Prepared::new([h, self.transfer_time], offset_decay);
    }

    pub fn preferred(&self, code: i32) -> i32 {
        self.schedule[code.clamp(0, 9) as usize]
    }

    /// The strategy that every code from `low` to `high` schedules, if one does.
    pub fn common(&self, low: i32, high: i32) -> Option<i32> {
        let first = self.preferred(low);
        (low..=high)
            .all(|code| self.preferred(code) == first)
            .then_some(first)
    }
}

/// What the supervisor sees at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// J of PID, ADRC, FOADRC (Eq. 26).
    pub costs: [f64; 3],
    /// The strategy the sea state schedules (the active one while the
    /// sea state is not yet known).
    pub preferred: i32,
    /// The rudder saturates.
    pub saturated: bool,
    /// Nothing in progress that a switch must wait for: the vehicle holds
    /// its heading, and the sea-state code is told or its estimate decides
    /// the strategy.
    pub settled: bool,
    /// The three laws' commands, deg.
    pub commands: [f64; 3],
    /// The command sent last sample, deg.
    pub output: f64,
}

/// A switch that happened, for the event log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    pub from: i32,
    pub to: i32,
}

/// Supervisor state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supervisor {
    pub active: i32,
    /// Time since the last switch, s (large at the start).
    pub since_switch: f64,
    pub switch_count: i32,
    /// Bumpless-transfer offset added to the active law's command, deg.
    pub offset: f64,
    /// How long a due switch has waited for the laws' commands to agree, s.
    pub waiting: f64,
}

impl Supervisor {
    pub fn new(active: i32) -> Supervisor {
        Supervisor {
            active,
            since_switch: f64::MAX,
            switch_count: 0,
            offset: 0.0,
            waiting: 0.0,
        }
    }

    /// The biased costs of the three candidates (index = strategy - 1).
    pub fn biased_costs(p: &SwitchingParams, costs: &[f64; 3], preferred: i32) -> [f64; 3] {
        let mut biased = *costs;
        for (i, c) in biased.iter_mut().enumerate() {
            if i as i32 + 1 != preferred {
                *c += p.schedule_bias;
            }
        }
        biased
    }

    /// One sample of the switching logic with period `h`.
    pub fn update(&mut self, p: &SwitchingParams, seen: &Observation, h: f64) -> Option<Switch> {
        let Observation {
            costs,
            preferred,
            saturated,
            settled,
            commands,
            output,
        } = *seen;
        self.since_switch = (self.since_switch + h).min(f64::MAX / 2.0);
        self.offset *= p.offset_decay.get([h, p.transfer_time], offset_decay);
        let biased = Self::biased_costs(p, &costs, preferred);
        let mut best = 0;
        for i in 1..3 {
            if biased[i] < biased[best] {
                best = i;
            }
        }
        let q = best as i32 + 1;
        let current = (self.active - 1) as usize;
        if q == self.active
            || biased[current] < biased[best] + p.hysteresis
            || self.since_switch < p.dwell_time
            || saturated
            || !settled
        {
            self.waiting = 0.0;
            return None;
        }
        // Wait (at most one transfer time) for a moment when the new law's
        // command is near the rudder sent, so the offset is no pulse.
        if (output - commands[best]).abs() > p.agreement && self.waiting < p.transfer_time {
            self.waiting += h;
            return None;
        }
        self.waiting = 0.0;
        let from = self.active;
        // Bumpless: the output stays where it was; the offset decays onto the new law.
        self.offset = output - commands[best];
        self.active = q;
        self.since_switch = 0.0;
        self.switch_count += 1;
        Some(Switch { from, to: q })
    }
}

/// The active law (1..3), timers, switch count (never negative) and offset.
impl Persist for Supervisor {
    fn save(&self, w: &mut StateWriter) {
        w.i32(self.active);
        w.f64(self.since_switch);
        w.i32(self.switch_count);
        w.f64(self.offset);
        w.f64(self.waiting);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let active = r.i32("supervisor active strategy")?;
        if !(PID..=FOADRC).contains(&active) {
            return Err(StateError(format!(
                "supervisor active strategy {active} is outside {PID}..{FOADRC}"
            )));
        }
        self.active = active;
        self.since_switch = r.finite_f64("supervisor time since switch")?;
        let switch_count = r.i32("supervisor switch count")?;
        if switch_count < 0 {
            return Err(StateError(format!(
                "supervisor switch count {switch_count} is negative"
            )));
        }
        self.switch_count = switch_count;
        self.offset = r.finite_f64("supervisor offset")?;
        self.waiting = r.finite_f64("supervisor waiting time")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        use fmi2_testkit::persist::{load, saved};
        let a = Supervisor {
            active: FOADRC,
            since_switch: 12.5,
            switch_count: 3,
            offset: -0.5,
            waiting: 0.25,
        };
        let fresh = Supervisor::new(PID);
        round_trips_and_refuses(&a, &fresh, 0);
        let bytes = saved(&a);
        for (at, value) in [(0, 0), (0, 4), (12, -1)] {
            let mut bad = bytes.clone();
            bad[at..at + 4].copy_from_slice(&i32::to_le_bytes(value));
            assert!(load(&mut fresh.clone(), &bad).is_err(), "{value} at {at}");
        }
        let bad = fmi2_testkit::persist::with_nan_at(&bytes, 4);
        assert!(load(&mut fresh.clone(), &bad).is_err());
    }

    fn seen(costs: [f64; 3], preferred: i32, saturated: bool) -> Observation {
        Observation {
            costs,
            preferred,
            saturated,
            settled: true,
            commands: [1.0, 2.0, 3.0],
            output: 1.0,
        }
    }

    #[test]
    fn switches_only_past_the_hysteresis_and_the_dwell_time() {
        let p = SwitchingParams {
            schedule_bias: 0.0,
            agreement: f64::INFINITY,
            ..SwitchingParams::default()
        };
        let mut s = Supervisor::new(PID);
        // ADRC better, but by less than rho: no switch.
        assert!(s
            .update(&p, &seen([1.0, 0.95, 2.0], 1, false), 0.01)
            .is_none());
        // Better by more than rho: switch, with the output kept.
        let switch = s
            .update(&p, &seen([1.0, 0.5, 2.0], 1, false), 0.01)
            .unwrap();
        assert_eq!((switch.from, switch.to), (PID, ADRC));
        assert!((s.offset - (1.0 - 2.0)).abs() < 1e-12);
        // Within the dwell time nothing moves, even for a much better FOADRC.
        assert!(s
            .update(&p, &seen([1.0, 1.0, 0.0], 1, false), 0.01)
            .is_none());
        for _ in 0..200 {
            s.update(&p, &seen([1.0, 1.0, 1.0], 1, false), 0.01);
        }
        // Never while saturated, nor while a manoeuvre or the estimator's
        // warm-up is in progress.
        assert!(s
            .update(&p, &seen([1.0, 1.0, 0.0], 1, true), 0.01)
            .is_none());
        let unsettled = Observation {
            settled: false,
            ..seen([1.0, 1.0, 0.0], 1, false)
        };
        assert!(s.update(&p, &unsettled, 0.01).is_none());
        assert!(s
            .update(&p, &seen([1.0, 1.0, 0.0], 1, false), 0.01)
            .is_some());
        assert_eq!(s.switch_count, 2);
    }

    #[test]
    fn the_schedule_prefers_by_sea_state() {
        let p = SwitchingParams::default();
        let costs = [0.2, 0.1, 0.05];
        assert_eq!(
            Supervisor::biased_costs(&p, &costs, p.preferred(1)),
            [0.2, 100.1, 100.05]
        );
        let mut s = Supervisor::new(PID);
        assert!(s
            .update(
                &p,
                &Observation {
                    commands: [0.0; 3],
                    output: 0.0,
                    ..seen(costs, 1, false)
                },
                0.01
            )
            .is_none());
        assert_eq!(
            s.update(
                &p,
                &Observation {
                    commands: [0.0; 3],
                    output: 0.0,
                    ..seen(costs, ADRC, false)
                },
                0.01
            )
            .unwrap()
            .to,
            ADRC
        );
    }

    #[test]
    fn a_switch_waits_until_the_new_law_agrees_with_the_rudder_sent() {
        let p = SwitchingParams {
            schedule_bias: 0.0,
            ..SwitchingParams::default()
        };
        let mut s = Supervisor::new(PID);
        let far = Observation {
            commands: [1.0, 1.0 + 2.0 * p.agreement, 0.0],
            output: 1.0,
            ..seen([1.0, 0.5, 2.0], PID, false)
        };
        assert!(s.update(&p, &far, 0.01).is_none());
        let near = Observation {
            commands: [1.0, 1.0 + 0.5 * p.agreement, 0.0],
            ..far
        };
        assert_eq!(s.update(&p, &near, 0.01).unwrap().to, ADRC);
        assert!((s.offset + 0.5 * p.agreement).abs() < 1e-12);
        // Laws that do not come to agree: the switch goes after one transfer time.
        let mut s = Supervisor::new(PID);
        let waited = (0..1000)
            .position(|_| s.update(&p, &far, 0.01).is_some())
            .unwrap();
        assert!(
            (waited as f64 * 0.01 - p.transfer_time).abs() < 0.02,
            "{waited}"
        );
    }
}
