//! Sea-state estimation when the `sea_state` input is -1.
//!
//! An input-referred disturbance index: the ESO's yaw acceleration with the
//! nominal model's part removed (see [`crate::shadow::DisturbanceObserver`])
//! is the wave acceleration acting on the hull whatever controller is active.
//! It is band-passed around the wave band, its mean square averaged
//! exponentially, and the RMS converted to a significant wave height with the
//! calibration `disturbance_per_hs` (RMS yaw acceleration per metre of Hs).
//! A wave-height measurement, when given (>= 0), replaces that estimate.
//! The code is the nearest representative Hs of paper Table 2 (log scale),
//! changed only when the estimate stays past the boundary by a relative
//! margin (hysteresis) for a hold time. Output-referred indices (heading error RMS, z3 RMS)
//! depend on the active controller and flip-flop; this one does not.

/// Representative Hs per code (the plant's defaults; Table 2 ranges), m.
pub const REPRESENTATIVE_HS: [f64; 10] = [0.0, 0.1, 0.3, 1.0, 2.0, 3.25, 5.0, 7.5, 11.5, 16.0];

/// Hs boundary between code c and c + 1 (geometric mean of the
/// representatives: code 1's 0.1 m sits at the top of its Table 2 range, so
/// Table 2's own 0.1 m boundary would split a sea-state 1 record in two).
pub fn boundary(c: usize) -> f64 {
    if c == 0 {
        0.5 * REPRESENTATIVE_HS[1]
    } else {
        (REPRESENTATIVE_HS[c] * REPRESENTATIVE_HS[c + 1]).sqrt()
    }
}

/// The code whose representative Hs is nearest to `hs` (log scale).
pub fn nearest_code(hs: f64) -> i32 {
    (0..9).take_while(|&c| hs > boundary(c)).count() as i32
}

/// Estimator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorParams {
    /// RMS of the band-passed disturbance index per metre of Hs, deg/s^2 per
    /// m. Default: G_N / (I_z - N_rdot) of the default plant (3.7 / 331.8
    /// rad/s^2 per m) times [`INDEX_CALIBRATION`].
    pub disturbance_per_hs: f64,
    /// Time constant of the mean-square average, s.
    pub averaging_time: f64,
    /// Relative margin above a boundary before the code rises (0.05: a
    /// 40 s average of a weak sea-state 4 record on seed 3 reads 1.45-1.5 m,
    /// under 1.1 x the 1.41 m boundary for 20 % of the time).
    pub rise_margin: f64,
    /// Relative margin below a boundary before the code falls. Larger than
    /// the rise margin: keeping too weak a controller in a rising sea costs
    /// more than a stronger one in a calming sea, and the index scatters by
    /// about 20 % over a minute.
    pub fall_margin: f64,
    /// How long the estimate must stay past the boundary, s.
    pub hold_time: f64,
    /// Centre of the band-pass, rad/s (the wave band).
    pub band_center: f64,
    /// Quality factor of the band-pass.
    pub band_quality: f64,
}

/// Measured ratio of the index's RMS to the wave yaw acceleration's on the
/// default plant with the model-assisted ESO (paper-mode waves, heading
/// held, 3 seeds x 300 s at codes 1, 3, 4 and 5; the estimated over the
/// plant's Hs with the calibration at 0.92): 0.969 under PID, 0.965 under
/// ADRC, 0.983 under FOADRC, so 0.92 x 0.97.
pub const INDEX_CALIBRATION: f64 = 0.89;

impl EstimatorParams {
    /// How long the estimated code needs at most to reach a steady sea's
    /// code once the vehicle holds its heading: one averaging time of
    /// warm-up, then the hold time.
    pub fn settling_time(&self) -> f64 {
        self.averaging_time + self.hold_time
    }
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams {
            disturbance_per_hs: INDEX_CALIBRATION * (3.7f64 / 331.8).to_degrees(),
            averaging_time: 40.0,
            rise_margin: 0.05,
            fall_margin: 0.2,
            hold_time: 8.0,
            band_center: 0.8,
            band_quality: 0.5,
        }
    }
}

/// Biquad band-pass (bilinear, 0 dB at the centre), direct form I.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct BandPass {
    b0: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    x: [f64; 2],
    y: [f64; 2],
}

impl BandPass {
    fn new(center: f64, quality: f64, h: f64) -> BandPass {
        let w = center * h;
        let alpha = libm::sin(w) / (2.0 * quality);
        let a0 = 1.0 + alpha;
        BandPass {
            b0: alpha / a0,
            b2: -alpha / a0,
            a1: -2.0 * libm::cos(w) / a0,
            a2: (1.0 - alpha) / a0,
            x: [0.0; 2],
            y: [0.0; 2],
        }
    }

    #[inline]
    fn update(&mut self, x: f64) -> f64 {
        let y = self.b0 * x + self.b2 * self.x[1] - self.a1 * self.y[0] - self.a2 * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

/// Running estimator state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeaStateEstimator {
    band_pass: BandPass,
    mean_square: f64,
    blend: f64,
    /// Samples averaged so far: until 1/samples falls below `blend` the
    /// mean square is the plain running mean, so the first estimate is not
    /// biased towards the zero it would otherwise start from.
    samples: f64,
    /// Estimated significant wave height, m.
    pub hs: f64,
    /// Estimated code.
    pub code: i32,
    /// Code the estimate points to while it waits out the hold time.
    candidate: i32,
    candidate_time: f64,
}

impl SeaStateEstimator {
    pub fn new(p: &EstimatorParams, h: f64) -> SeaStateEstimator {
        SeaStateEstimator {
            band_pass: BandPass::new(p.band_center, p.band_quality, h),
            mean_square: 0.0,
            blend: 1.0 - libm::exp(-h / p.averaging_time),
            samples: 0.0,
            hs: 0.0,
            code: 0,
            candidate: 0,
            candidate_time: 0.0,
        }
    }

    /// One sample: `disturbance` (deg/s^2), a wave-height measurement `wave_height`
    /// (m, negative = none), whether the vehicle `holding` its heading, period
    /// `h`. Returns the code in force.
    ///
    /// The index is averaged only while the vehicle holds: in a turn the
    /// nominal model explains the yaw acceleration less well, and a 90 deg
    /// turn at sea state 2 read as Hs 1 m (code 3) in the average.
    #[inline]
    pub fn update(
        &mut self,
        p: &EstimatorParams,
        disturbance: f64,
        wave_height: f64,
        holding: bool,
        h: f64,
    ) -> i32 {
        let band = self.band_pass.update(disturbance);
        if holding {
            if self.warming_up() {
                self.samples += 1.0;
            }
            let weight = self.blend.max(1.0 / self.samples);
            self.mean_square += (band * band - self.mean_square) * weight;
        }
        self.hs = if wave_height >= 0.0 {
            wave_height
        } else {
            self.mean_square.sqrt() / p.disturbance_per_hs
        };
        if wave_height < 0.0 && self.warming_up() {
            // Warming up: the code moves only once one averaging time of
            // data stands behind the estimate (a running mean of a few wave
            // periods scatters by a code either way and made the fusion
            // switch back and forth). Settling time: averaging + hold time.
            return self.code;
        }
        let raw = nearest_code(self.hs);
        let past_margin = if raw > self.code {
            self.hs > boundary(self.code as usize) * (1.0 + p.rise_margin)
        } else if raw < self.code {
            self.hs < boundary(self.code as usize - 1) * (1.0 - p.fall_margin)
        } else {
            false
        };
        if !past_margin {
            self.candidate = self.code;
            self.candidate_time = 0.0;
            return self.code;
        }
        if raw != self.candidate {
            self.candidate = raw;
            self.candidate_time = 0.0;
        }
        self.candidate_time += h;
        if self.candidate_time >= p.hold_time {
            self.code = raw;
            self.candidate_time = 0.0;
        }
        self.code
    }

    /// True until one averaging time of data stands behind the estimate
    /// (then the code may move; before, it is the initial 0).
    #[inline]
    pub fn warming_up(&self) -> bool {
        self.samples * self.blend < 1.0
    }

    /// Every field, for the FMU state.
    pub fn export(&self) -> [f64; 10] {
        let b = &self.band_pass;
        [
            b.x[0],
            b.x[1],
            b.y[0],
            b.y[1],
            self.mean_square,
            self.hs,
            self.code as f64,
            self.candidate as f64,
            self.candidate_time,
            self.samples,
        ]
    }

    pub fn import(&mut self, v: &[f64; 10]) -> Result<(), String> {
        let codes_ok = |c: f64| (0.0..=9.0).contains(&c) && c.fract() == 0.0;
        if v.iter().any(|x| !x.is_finite())
            || !codes_ok(v[6])
            || !codes_ok(v[7])
            || v[4] < 0.0
            || v[9] < 0.0
            || v[9].fract() != 0.0
        {
            return Err("sea-state estimator state is invalid".into());
        }
        self.band_pass.x = [v[0], v[1]];
        self.band_pass.y = [v[2], v[3]];
        self.mean_square = v[4];
        self.hs = v[5];
        self.code = v[6] as i32;
        self.candidate = v[7] as i32;
        self.candidate_time = v[8];
        self.samples = v[9];
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn representatives_map_to_their_codes() {
        for (code, hs) in REPRESENTATIVE_HS.iter().enumerate() {
            assert_eq!(nearest_code(*hs), code as i32, "{hs}");
        }
        assert_eq!(nearest_code(1.3), 3);
        assert_eq!(nearest_code(1.5), 4);
    }

    #[test]
    fn a_wave_height_input_drives_the_code_with_hold_time() {
        let p = EstimatorParams::default();
        let h = 0.01;
        let mut e = SeaStateEstimator::new(&p, h);
        let mut switched_at = None;
        for k in 0..3000 {
            let code = e.update(&p, 0.0, 1.0, true, h);
            if code == 3 && switched_at.is_none() {
                switched_at = Some(k as f64 * h);
            }
        }
        let t = switched_at.unwrap();
        assert!((t - p.hold_time).abs() < 0.02, "{t}");
        // Past the 3/4 boundary but inside the rise margin: code 3 holds.
        for _ in 0..3000 {
            assert_eq!(e.update(&p, 0.0, boundary(3) * 1.03, true, h), 3);
        }
        // Past the margin for the hold time: code 4.
        for _ in 0..3000 {
            e.update(&p, 0.0, boundary(3) * 1.15, true, h);
        }
        assert_eq!(e.code, 4);
        // Just below the boundary, inside the hysteresis: code 4 holds.
        for _ in 0..3000 {
            assert_eq!(e.update(&p, 0.0, boundary(3) * 0.9, true, h), 4);
        }
        // Below the margin for the hold time: back to 3.
        for _ in 0..3000 {
            e.update(&p, 0.0, boundary(3) * 0.7, true, h);
        }
        assert_eq!(e.code, 3);
    }

    #[test]
    fn band_pass_passes_the_wave_band_and_rejects_dc() {
        let h = 0.01;
        let mut bp = BandPass::new(0.8, 0.5, h);
        let mut peak: f64 = 0.0;
        for k in 0..200_000 {
            let t = k as f64 * h;
            let y = bp.update(1.0 + libm::sin(0.8 * t));
            if t > 1000.0 {
                peak = peak.max(y.abs());
            }
        }
        assert!((peak - 1.0).abs() < 0.01, "{peak}");
    }
}
