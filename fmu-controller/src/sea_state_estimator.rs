//! Sea-state estimation when the `sea_state` input is -1.
//!
//! An input-referred disturbance index: the ESO's yaw acceleration with the
//! nominal model's part removed (see [`crate::shadow::DisturbanceObserver`])
//! is the wave acceleration acting on the hull whatever controller is active.
//! It is band-passed around the wave band, its mean square averaged
//! exponentially, and the RMS converted to a significant wave height with the
//! calibration `disturbance_per_hs` (RMS yaw acceleration per metre of Hs).
//! A wave-height measurement, when given (>= 0), replaces that estimate.
//! The code is the nearest representative Hs of paper Table 2 (log scale).
//! Output-referred indices (heading error RMS, z3 RMS) depend on the active
//! controller and flip-flop; this one does not.
//!
//! How sure the estimate is matters more than the estimate. The wave index
//! is narrow-band (the default sea's wave groups last about 1 / (lambda w0)
//! = 12.5 s), so a record of T seconds holds only about T / 14 independent
//! samples: over 40 s the estimated Hs scatters by 27 % (log standard
//! deviation), over 200 s by 13 %, while the boundaries around code 4 are
//! 29 % and 24 % away from its representative 2 m. A fixed-length average
//! therefore reads a neighbouring code every so often however long it runs,
//! and each misreading was a strategy switch. Here the record grows while
//! the vehicle holds its heading (up to `record_time`), its scatter is
//! `0.5 sqrt(correlation_time / T)`, and [`SeaStateEstimator::interval`]
//! gives the codes within `confidence` of those scatters: the fusion acts
//! only once the whole interval schedules one strategy. A sea change shows
//! as a short recent average that leaves the record by `change_ratio`; the
//! record then starts again.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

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
    /// The shortest record that gives an estimate, and the time constant of
    /// the recent average that detects a sea change, s.
    pub averaging_time: f64,
    /// The longest record: older data are forgotten exponentially, s.
    pub record_time: f64,
    /// Integral correlation time of the squared index, s: a record of T
    /// seconds scatters by `0.5 sqrt(correlation_time / T)` in log Hs.
    pub correlation_time: f64,
    /// Width of the code interval, in those scatters.
    pub confidence: f64,
    /// Ratio of the recent to the recorded Hs (either way) that marks a sea
    /// change.
    pub change_ratio: f64,
    /// How long a sea change (or a measured wave height's new code) must
    /// persist before it counts, s.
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

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams {
            disturbance_per_hs: INDEX_CALIBRATION * (3.7f64 / 331.8).to_degrees(),
            averaging_time: 25.0,
            record_time: 150.0,
            correlation_time: 14.0,
            confidence: 2.0,
            change_ratio: 1.6,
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

/// A mean square that starts as the plain running mean and, once `limit`
/// samples are in, forgets exponentially with weight 1 / `limit`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct MeanSquare {
    value: f64,
    /// Samples in, up to the limit.
    samples: f64,
}

impl MeanSquare {
    #[inline]
    fn add(&mut self, square: f64, limit: f64) {
        if self.samples < limit {
            self.samples += 1.0;
        }
        self.value += (square - self.value) / self.samples;
    }

    /// Length of the record, s.
    fn length(&self, h: f64) -> f64 {
        self.samples * h
    }
}

/// Running estimator state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeaStateEstimator {
    band_pass: BandPass,
    /// The record the estimate rests on.
    record: MeanSquare,
    /// The recent average that detects a sea change.
    recent: MeanSquare,
    /// How long the recent average has stood `change_ratio` off the record, s.
    change_time: f64,
    /// Estimated (or measured) significant wave height, m.
    pub hs: f64,
    /// Nearest code to `hs`; -1 until the record is `averaging_time` long.
    pub code: i32,
    /// Codes within the confidence interval (both -1 while there is no estimate).
    low: i32,
    high: i32,
    /// A measured wave height's new code, and how long it has pointed there.
    candidate: i32,
    candidate_time: f64,
}

impl SeaStateEstimator {
    pub fn new(p: &EstimatorParams, h: f64) -> SeaStateEstimator {
        SeaStateEstimator {
            band_pass: BandPass::new(p.band_center, p.band_quality, h),
            record: MeanSquare::default(),
            recent: MeanSquare::default(),
            change_time: 0.0,
            hs: 0.0,
            code: -1,
            low: -1,
            high: -1,
            candidate: -1,
            candidate_time: 0.0,
        }
    }

    /// One sample: `disturbance` (deg/s^2), a wave-height measurement `wave_height`
    /// (m, negative = none), whether the vehicle `holding` its heading, period
    /// `h`.
    ///
    /// The index is recorded only while the vehicle holds: in a turn the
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
    ) {
        let band = self.band_pass.update(disturbance);
        if wave_height >= 0.0 {
            self.measured(p, wave_height, h);
            return;
        }
        if !holding {
            return;
        }
        let square = band * band;
        self.record.add(square, p.record_time / h);
        self.recent.add(square, p.averaging_time / h);
        if self.sea_changed(p, h) {
            self.record = MeanSquare::default();
            self.recent = MeanSquare::default();
            self.change_time = 0.0;
            // What the old record decided no longer holds; the code stands
            // until the new record gives an estimate.
            (self.low, self.high) = (-1, -1);
            return;
        }
        let length = self.record.length(h);
        if length < p.averaging_time {
            return;
        }
        self.hs = self.record.value.sqrt() / p.disturbance_per_hs;
        self.code = nearest_code(self.hs);
        let spread = libm::exp(p.confidence * 0.5 * (p.correlation_time / length).sqrt());
        self.low = nearest_code(self.hs / spread);
        self.high = nearest_code(self.hs * spread);
    }

    /// Whether the recent average has stood off the record by the change
    /// ratio for the hold time (both averages full enough to compare).
    fn sea_changed(&mut self, p: &EstimatorParams, h: f64) -> bool {
        if self.recent.length(h) < p.averaging_time {
            return false;
        }
        let ratio_squared = p.change_ratio * p.change_ratio;
        let (recent, record) = (self.recent.value, self.record.value);
        if recent > record * ratio_squared || recent * ratio_squared < record {
            self.change_time += h;
        } else {
            self.change_time = 0.0;
        }
        self.change_time >= p.hold_time
    }

    /// A measured wave height: its code, once it has pointed to a new code
    /// for the hold time (a reading on a boundary must not flip the code).
    fn measured(&mut self, p: &EstimatorParams, wave_height: f64, h: f64) {
        self.hs = wave_height;
        let raw = nearest_code(wave_height);
        if self.code < 0 {
            self.code = raw;
        } else if raw == self.code {
            self.candidate = -1;
        } else {
            if raw != self.candidate {
                self.candidate = raw;
                self.candidate_time = 0.0;
            }
            self.candidate_time += h;
            if self.candidate_time >= p.hold_time {
                self.code = raw;
                self.candidate = -1;
            }
        }
        (self.low, self.high) = (self.code, self.code);
    }

    /// The codes the sea may have, lowest and highest, at the estimator's
    /// confidence; None until the first estimate and after a sea change.
    #[inline]
    pub fn interval(&self) -> Option<(i32, i32)> {
        (self.low >= 0).then_some((self.low, self.high))
    }
}

/// Every field but the band-pass coefficients (parameters): filter
/// history, the record and the recent average with their sample counts
/// (whole, never negative), timers, the estimate, and the codes (-1..9,
/// an interval both -1 or ordered).
impl Persist for SeaStateEstimator {
    fn save(&self, w: &mut StateWriter) {
        let b = &self.band_pass;
        for x in [b.x[0], b.x[1], b.y[0], b.y[1]] {
            w.f64(x);
        }
        for m in [self.record, self.recent] {
            w.f64(m.value);
            w.f64(m.samples);
        }
        w.f64(self.change_time);
        w.f64(self.hs);
        for code in [self.code, self.low, self.high, self.candidate] {
            w.i32(code);
        }
        w.f64(self.candidate_time);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.band_pass.x = [
            r.finite_f64("estimator band-pass x")?,
            r.finite_f64("estimator band-pass x")?,
        ];
        self.band_pass.y = [
            r.finite_f64("estimator band-pass y")?,
            r.finite_f64("estimator band-pass y")?,
        ];
        for (m, what) in [
            (&mut self.record, "estimator record"),
            (&mut self.recent, "estimator recent average"),
        ] {
            let value = r.finite_f64(what)?;
            let samples = r.finite_f64(what)?;
            if value < 0.0 || samples < 0.0 || samples.fract() != 0.0 {
                return Err(StateError(format!(
                    "{what}: mean square {value} over {samples} samples is invalid"
                )));
            }
            *m = MeanSquare { value, samples };
        }
        self.change_time = r.finite_f64("estimator change time")?;
        self.hs = r.finite_f64("estimator wave height")?;
        let mut codes = [0; 4];
        for c in codes.iter_mut() {
            *c = r.i32("estimator code")?;
        }
        let [code, low, high, candidate] = codes;
        if !codes.iter().all(|c| (-1..=9).contains(c)) || (low < 0) != (high < 0) || low > high {
            return Err(StateError(format!(
                "estimator codes (code {code}, interval {low}..{high}, candidate {candidate}) \
                 are invalid"
            )));
        }
        (self.code, self.low, self.high, self.candidate) = (code, low, high, candidate);
        self.candidate_time = r.finite_f64("estimator candidate time")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};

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
        e.update(&p, 0.0, 1.0, true, h);
        assert_eq!((e.code, e.interval()), (3, Some((3, 3))));
        // Past the 3/4 boundary: code 4 once the hold time has passed.
        let mut switched_at = None;
        for k in 1..3000 {
            e.update(&p, 0.0, boundary(3) * 1.05, true, h);
            if e.code == 4 && switched_at.is_none() {
                switched_at = Some(k as f64 * h);
            }
        }
        let t = switched_at.unwrap();
        assert!((t - p.hold_time).abs() < 0.02, "{t}");
        // A reading that flickers across the boundary faster than the hold
        // time leaves the code alone.
        for k in 0..3000 {
            let side = if (k / 100) % 2 == 0 { 0.98 } else { 1.02 };
            e.update(&p, 0.0, boundary(3) * side, true, h);
            assert_eq!(e.code, 4);
        }
    }

    /// A sea of `hs` seen through the index: a narrow-band process like the
    /// plant's waves (a damped resonance at 0.8 rad/s driven by noise).
    struct Sea {
        x: [f64; 2],
        rng: crate::rng_for_tests::Lcg,
    }

    impl Sea {
        /// A default estimator and a sea drawn from `seed`.
        fn with_estimator(seed: u64) -> (EstimatorParams, SeaStateEstimator, Sea) {
            let p = EstimatorParams::default();
            let sea = Sea {
                x: [0.0, 0.0],
                rng: crate::rng_for_tests::Lcg(seed),
            };
            (p, SeaStateEstimator::new(&p, 0.01), sea)
        }

        fn sample(&mut self, p: &EstimatorParams, hs: f64, h: f64) -> f64 {
            let (w0, damping) = (0.8, 0.1);
            let noise = self.rng.range(-1.0, 1.0) * (3.0f64 * 4.0 * damping * w0 / h).sqrt();
            let [x1, x2] = self.x;
            let x2 = x2 + h * (-w0 * w0 * x1 - 2.0 * damping * w0 * x2 + noise);
            self.x = [x1 + h * x2, x2];
            // Unit variance, scaled to the index of `hs`.
            x2 * hs * p.disturbance_per_hs / INDEX_CALIBRATION
        }
    }

    fn settle(
        p: &EstimatorParams,
        e: &mut SeaStateEstimator,
        sea: &mut Sea,
        hs: f64,
        seconds: f64,
    ) {
        let h = 0.01;
        for _ in 0..(seconds / h) as usize {
            let d = sea.sample(p, hs, h);
            e.update(p, d, -1.0, true, h);
        }
    }

    #[test]
    fn the_interval_narrows_as_the_record_grows_and_finds_the_sea() {
        let (p, mut e, mut sea) = Sea::with_estimator(7);
        settle(&p, &mut e, &mut sea, 2.0, p.averaging_time - 1.0);
        assert_eq!(e.interval(), None, "no estimate before one averaging time");
        settle(&p, &mut e, &mut sea, 2.0, 2.0);
        let (low, high) = e.interval().unwrap();
        assert!(
            low < 4 && 4 < high,
            "a short record spans the neighbours: {low}..{high}"
        );
        settle(&p, &mut e, &mut sea, 2.0, 600.0);
        assert!((e.hs / 2.0 - 1.0).abs() < 0.1, "hs {}", e.hs);
        let (low, high) = e.interval().unwrap();
        assert!(
            low <= 4 && 4 <= high && high - low <= 1,
            "{low}..{high}, hs {}",
            e.hs
        );
    }

    #[test]
    fn a_sea_change_restarts_the_record() {
        let (p, mut e, mut sea) = Sea::with_estimator(11);
        settle(&p, &mut e, &mut sea, 2.0, 600.0);
        assert_eq!(e.code, 4, "hs {}", e.hs);
        // Calm: the 150 s record alone would take minutes to forget the
        // rough sea; the recent average marks the change, and a new record
        // finds code 1.
        settle(&p, &mut e, &mut sea, 0.1, 120.0);
        assert_eq!(e.code, 1, "hs {}", e.hs);
        assert!(e.interval().unwrap().1 <= 2, "{:?}", e.interval());
    }

    #[test]
    fn the_record_pauses_while_the_vehicle_manoeuvres() {
        let p = EstimatorParams::default();
        let h = 0.01;
        let mut e = SeaStateEstimator::new(&p, h);
        for _ in 0..10_000 {
            e.update(&p, 50.0, -1.0, false, h);
        }
        assert_eq!((e.code, e.interval()), (-1, None));
    }

    #[test]
    fn state_round_trips_and_rejects_bad_codes() {
        let (p, mut e, mut sea) = Sea::with_estimator(3);
        settle(&p, &mut e, &mut sea, 1.0, 60.0);
        let bytes = saved(&e);
        let mut copy = SeaStateEstimator::new(&p, 0.01);
        load(&mut copy, &bytes).unwrap();
        assert_eq!(copy, e);
        for _ in 0..1000 {
            e.update(&p, 20.0, -1.0, true, 0.01);
            copy.update(&p, 20.0, -1.0, true, 0.01);
        }
        assert_eq!(copy, e);
        every_truncation_is_refused(&copy, &bytes);
        // Codes at bytes 80 (code), 84 (low), 88 (high), 92 (candidate).
        let mut bad = bytes.clone();
        bad[84..88].copy_from_slice(&5i32.to_le_bytes());
        bad[88..92].copy_from_slice(&4i32.to_le_bytes());
        assert!(load(&mut copy.clone(), &bad).is_err());
        let mut bad = bytes.clone();
        bad[80..84].copy_from_slice(&10i32.to_le_bytes());
        assert!(load(&mut copy.clone(), &bad).is_err());
        let mut bad = bytes.clone();
        bad[40..48].copy_from_slice(&0.5f64.to_bits().to_le_bytes()); // a record of half a sample
        assert!(load(&mut copy.clone(), &bad).is_err());
        assert!(load(&mut copy.clone(), &with_nan_at(&bytes, 0)).is_err());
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
