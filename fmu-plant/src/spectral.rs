//! "Spectral" wave disturbance of the plant: a sum of regular
//! wave components drawn from a JONSWAP or modified Pierson-Moskowitz
//! spectrum, seen from the moving vehicle, turned into a sway force and a yaw
//! moment by long-wave slender-body strip theory.
//!
//! # Spectra
//!
//! Both spectra are one-sided, in m^2 s/rad, parameterised by the significant
//! wave height `Hs` and the peak period `Tp` (`w_p = 2 pi / Tp`):
//!
//! * modified Pierson-Moskowitz, the ITTC two-parameter form (15th ITTC 1978;
//!   Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
//!   ch. 8, wave spectra; DNV-RP-C205 §3.5.5):
//!   `S_PM(w) = (5/16) Hs^2 w_p^4 w^-5 exp(-(5/4) (w_p/w)^4)`, i.e.
//!   `A w^-5 exp(-B w^-4)` with `A = 487 Hs^2 / Tp^4`, `B = 1948 / Tp^4`.
//!   Its zeroth moment is exactly `Hs^2 / 16` and its maximum is at `w_p`.
//! * JONSWAP (Hasselmann et al. 1973), normalised as in DNV-RP-C205 §3.5.5.2:
//!   `S_J(w) = (1 - 0.287 ln gamma) S_PM(w) gamma^exp(-(w - w_p)^2 / (2 sigma^2 w_p^2))`,
//!   `sigma = 0.07` for `w <= w_p`, `0.09` above. The normalising factor is
//!   DNV's approximation: `m0 = Hs^2/16` within 0.3 % for `1 <= gamma <= 5`
//!   (1.8 % low at `gamma = 7`, the upper end of the accepted range).
//!
//! Without a fixed peak period, `Tp` follows `Hs` through the NORSOK relation
//! `Tp = 4.883 + 2.68 Hs^0.54` ([`peak_period_norsok`]).
//!
//! # Realisation
//!
//! The frequency range `[min_frequency, max_frequency]` is cut into
//! `components` bins of equal width `dw`; component `i` gets one frequency
//! drawn uniformly inside its bin and one phase drawn uniformly in
//! `[0, 2 pi)`. The frequencies are therefore incommensurate and the record
//! has no repeat period (an unjittered grid would repeat after `2 pi / dw`,
//! 224 s for the defaults). The amplitude is deterministic,
//! `a_i = sqrt(2 S(w_i) dw)`. The grid does not depend on `Hs`, so a change of
//! sea-state code only changes amplitudes, never frequencies or phases.
//!
//! # Kinematics and loads
//!
//! Axes and signs (Fossen/SNAME, as the hull model): body `x`
//! forward, `y` to starboard, `z` down; the sway force `Y` is positive towards
//! starboard, the yaw moment `N` is positive bow-to-starboard (the sign of a
//! positive yaw rate `r` and of a positive rudder). The wave direction `beta` is
//! the direction the waves travel *towards*, measured from the vehicle's `x`
//! axis towards `y`: `beta = 0` following seas, `90 deg` waves running to
//! starboard (coming from port), `180 deg` head seas (Fossen's convention). It
//! is taken as constant: heading excursions of the vehicle are neglected.
//!
//! Deep-water linear waves (Airy): wave number `k = w^2 / g`; the vehicle at
//! depth `z >= 0` sees the orbital motion attenuated by `exp(-k z)`. With the
//! vehicle moving at `U` along `x`, a point at body position `x_b` is at earth
//! position `x_b + U t`, so component `i` has phase
//! `theta_i(t, x_b) = w_e,i t - k_i x_b cos(beta) + phi_i` with the encounter
//! frequency (Fossen 2011, ch. 8)
//! `w_e = w - k U cos(beta) = w - w^2 U cos(beta) / g`.
//!
//! * Elevation at the vehicle (output, positive up):
//!   `zeta = sum a_i exp(-k_i z) cos(theta_i(t, 0))`. It is the *encounter-frame*
//!   elevation: the record a sensor riding with the vehicle would see
//!   (attenuated to the vehicle's depth; at `z = 0` the surface elevation above
//!   it). With `beta = 90 deg`, `w_e = w` and it is the absolute-frequency
//!   record at a fixed point.
//! * Water particle acceleration across the hull: the horizontal orbital
//!   velocity along the propagation direction is `w a e^{-kz} cos(theta)`, so
//!   its `y` component accelerates at
//!   `a_y(x_b, t) = -w^2 a e^{-kz} sin(beta) sin(theta(t, x_b))` (absolute `w`:
//!   the water, not the vehicle, oscillates at `w`).
//! * Strip load (G. I. Taylor's long-wave approximation, Froude-Krylov plus
//!   added mass; Faltinsen 1990, *Sea Loads on Ships and Offshore
//!   Structures*, long-wave approximation): a section of length
//!   `dx` feels `dY = (m' + m_a') a_y dx`, the pressure-gradient (Froude-Krylov)
//!   force of the displaced water plus the added mass times the fluid
//!   acceleration. For a neutrally buoyant vehicle (`rho V = m`) the hull
//!   totals are `m` and `-Y_vdot`; we spread `m - Y_vdot` uniformly over the
//!   length `L` (the same assumption that gives the `L^2/12` below).
//! * Sway force: `Y = (m - Y_vdot)/L * int_{-L/2}^{L/2} a_y dx`
//!   `= -(m - Y_vdot) w^2 a e^{-kz} sin(beta) F_Y(q) sin(theta)`,
//!   with `q = k L cos(beta) / 2` and `F_Y(q) = sin(q)/q`.
//! * Yaw moment: `N = (m - Y_vdot)/L * int x_b a_y dx`
//!   `= (m - Y_vdot) (L^2/12) (w^4/g) a e^{-kz} sin(beta) cos(beta) F_N(q) cos(theta)`,
//!   `F_N(q) = 3 (sin q - q cos q) / q^3`.
//!
//! The long-wave limit (`k L -> 0`, `F_Y = F_N = 1`) is the formula
//! `N ~ (m - Y_vdot) (L^2/12) (w^4/g) a e^{-kz} sin b cos b`, and is
//! the default. [`SpectralSettings::length_correction`] switches to the exact
//! uniform-strip integrals `F_Y`, `F_N` (both -> 1 for long waves; at the
//! default grid's top, 3 rad/s and 45 deg, they are 0.83 and 0.90). Note that
//! near the surface the yaw-moment spectrum `~ w^8 S(w)` rises like `w^3` in
//! the spectral tail, so the yaw moment's variance depends on
//! `max_frequency` unless the vehicle is deep enough for `exp(-2 k z)` to cut
//! it (Hs 1 m, JONSWAP, 45 deg, z = 0: RMS 11.6 / 27.4 / 49 N m for
//! `max_frequency` 2 / 3 / 4 rad/s; with 3 rad/s, 9.5 N m at z = 2 m and
//! 3.7 N m at z = 5 m).
//!
//! # Time stepping
//!
//! Each component keeps its phasor `p_i = e^{j theta_i}`; a step of `dt`
//! multiplies it by the precomputed rotator `e^{j w_e,i dt}` (recomputed only
//! when `dt` changes), and every [`RESYNC_INTERVAL`] samples the phasor is
//! recomputed exactly from `w_e,i t + phi_i` so rounding cannot accumulate.
//! [`SpectralSea::sample`] allocates nothing.

use crate::hull::HullCoefficients;
use crate::rng::Pcg64;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use std::f64::consts::TAU;

/// Acceleration of gravity, m/s^2.
pub const GRAVITY: f64 = 9.81;
/// Default number of wave components (at least 100, so the record has no repeat period).
pub const DEFAULT_COMPONENTS: usize = 100;
/// Default JONSWAP peak-enhancement factor (mean JONSWAP value).
pub const DEFAULT_GAMMA: f64 = 3.3;
/// Samples between exact phasor resynchronisations.
pub const RESYNC_INTERVAL: u32 = 1000;
/// Relative tolerance when checking that `elapsed` advanced by `dt`.
const TIME_TOLERANCE: f64 = 1e-9;
/// Below this transition weight the amplitudes snap to their targets.
const WEIGHT_FLOOR: f64 = 1e-12;

/// Which wave spectrum (see the module documentation for the formulas).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpectrumKind {
    /// JONSWAP with peak-enhancement factor `gamma` (1..7; 1 is Pierson-Moskowitz).
    Jonswap { gamma: f64 },
    /// Modified Pierson-Moskowitz (ITTC two-parameter).
    ModifiedPiersonMoskowitz,
}

impl Default for SpectrumKind {
    fn default() -> Self {
        SpectrumKind::Jonswap {
            gamma: DEFAULT_GAMMA,
        }
    }
}

/// Parameters of the spectral sea ("spectral" wave mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpectralSettings {
    /// Spectrum shape (default JONSWAP, gamma 3.3).
    pub spectrum: SpectrumKind,
    /// Number of wave components, >= 1 (default 100).
    pub components: usize,
    /// Fixed peak period Tp, s; `None` (default): NORSOK Tp from Hs.
    pub peak_period: Option<f64>,
    /// Wave propagation direction relative to the vehicle's x axis, rad,
    /// positive towards starboard (0 following, pi head seas; default 45 deg).
    pub direction: f64,
    /// Depth of the vehicle below the mean free surface, m, >= 0 (default 0).
    pub depth: f64,
    /// Lower edge of the frequency grid, rad/s (default 0.2).
    pub min_frequency: f64,
    /// Upper edge of the frequency grid, rad/s (default 3.0). The grid is the
    /// same for every Hs, so changing the code keeps the frequencies. The
    /// default range holds at least 97 % of the variance (Hs within 1.5 %)
    /// from code 1 (Tp 5.4 s; the loss is the tail above 3 rad/s) to code 9
    /// (Tp 16 s), and more than 99 % from code 3 up.
    pub max_frequency: f64,
    /// Time constant of the amplitude transition after a change of Hs, s,
    /// >= 0 (default 2 s; 0 switches instantly).
    pub transition_time: f64,
    /// `false` (default): long-wave limit. `true`: exact
    /// uniform-strip integrals over the hull length (factors `F_Y`, `F_N`).
    pub length_correction: bool,
}

impl Default for SpectralSettings {
    fn default() -> Self {
        SpectralSettings {
            spectrum: SpectrumKind::default(),
            components: DEFAULT_COMPONENTS,
            peak_period: None,
            direction: 45f64.to_radians(),
            depth: 0.0,
            min_frequency: 0.2,
            max_frequency: 3.0,
            transition_time: 2.0,
            length_correction: false,
        }
    }
}

impl SpectralSettings {
    /// Check the settings; the error names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        if let SpectrumKind::Jonswap { gamma } = self.spectrum {
            if !(1.0..=7.0).contains(&gamma) {
                return Err(format!("JONSWAP gamma = {gamma} must be in [1, 7]"));
            }
        }
        if self.components == 0 {
            return Err("components must be at least 1".into());
        }
        if let Some(tp) = self.peak_period {
            if !(tp.is_finite() && tp > 0.0) {
                return Err(format!("peak period = {tp} must be positive"));
            }
        }
        if !self.direction.is_finite() {
            return Err(format!(
                "wave direction = {} must be finite",
                self.direction
            ));
        }
        if !(self.depth.is_finite() && self.depth >= 0.0) {
            return Err(format!("depth = {} must be >= 0", self.depth));
        }
        if !(self.min_frequency.is_finite()
            && self.max_frequency.is_finite()
            && self.min_frequency > 0.0
            && self.max_frequency > self.min_frequency)
        {
            return Err(format!(
                "frequency range [{}, {}] must satisfy 0 < min < max",
                self.min_frequency, self.max_frequency
            ));
        }
        if !(self.transition_time.is_finite() && self.transition_time >= 0.0) {
            return Err(format!(
                "transition time = {} must be >= 0",
                self.transition_time
            ));
        }
        Ok(())
    }

    /// Peak period used for significant wave height `hs`, s.
    pub fn peak_period_for(&self, hs: f64) -> f64 {
        self.peak_period.unwrap_or_else(|| peak_period_norsok(hs))
    }
}

/// NORSOK peak period for significant wave height `hs`:
/// `Tp = 4.883 + 2.68 Hs^0.54`, s.
pub fn peak_period_norsok(hs: f64) -> f64 {
    4.883 + 2.68 * libm::pow(hs.max(0.0), 0.54)
}

/// One-sided wave spectrum `S(omega)`, m^2 s/rad, for significant wave height
/// `hs` (m) and peak period `tp` (s); zero for `omega <= 0`, `hs <= 0` or
/// `tp <= 0`. Its zeroth moment is `hs^2/16` (exact for modified PM, DNV's
/// normalisation for JONSWAP; see the module documentation).
pub fn spectral_density(kind: &SpectrumKind, hs: f64, tp: f64, omega: f64) -> f64 {
    if !(omega > 0.0 && hs > 0.0 && tp > 0.0) {
        return 0.0;
    }
    let wp = TAU / tp;
    let ratio = wp / omega;
    let r4 = ratio * ratio * ratio * ratio;
    // (5/16) Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4), written with wp/w to stay finite.
    let pm = 5.0 / 16.0 * hs * hs * r4 / omega * libm::exp(-1.25 * r4);
    match *kind {
        SpectrumKind::ModifiedPiersonMoskowitz => pm,
        SpectrumKind::Jonswap { gamma } => {
            let sigma = if omega <= wp { 0.07 } else { 0.09 };
            let x = (omega - wp) / (sigma * wp);
            let normalisation = 1.0 - 0.287 * libm::log(gamma);
            normalisation * pm * libm::pow(gamma, libm::exp(-0.5 * x * x))
        }
    }
}

/// `sin(q)/q`, the sway strip-integral factor `F_Y`.
fn sway_length_factor(q: f64) -> f64 {
    if q.abs() < 1e-2 {
        let q2 = q * q;
        1.0 - q2 / 6.0 + q2 * q2 / 120.0
    } else {
        libm::sin(q) / q
    }
}

/// `3 (sin q - q cos q) / q^3`, the yaw strip-integral factor `F_N`.
fn yaw_length_factor(q: f64) -> f64 {
    if q.abs() < 1e-2 {
        let q2 = q * q;
        1.0 - q2 / 10.0 + q2 * q2 / 280.0
    } else {
        let (s, c) = libm::sincos(q);
        3.0 * (s - q * c) / (q * q * q)
    }
}

/// Wave outputs at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WaveLoad {
    /// Encounter-frame wave elevation at the vehicle (depth-attenuated), m, positive up.
    pub elevation: f64,
    /// Wave sway force, N, positive to starboard.
    pub sway_force: f64,
    /// Wave yaw moment, N m, positive bow-to-starboard.
    pub yaw_moment: f64,
}

/// Per-component data touched by every sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Phasor {
    /// cos(theta).
    re: f64,
    /// sin(theta).
    im: f64,
    /// cos(w_e dt).
    rot_re: f64,
    /// sin(w_e dt).
    rot_im: f64,
    /// amplitude * elevation gain.
    c_elevation: f64,
    /// amplitude * sway gain.
    c_sway: f64,
    /// amplitude * yaw gain.
    c_yaw: f64,
}

/// The spectral sea seen by one vehicle. Component arrays are allocated in
/// [`SpectralSea::new`] and never resized afterwards.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectralSea {
    settings: SpectralSettings,
    /// m - Y_vdot, kg.
    sway_inertia: f64,
    /// L, m.
    length: f64,
    /// U, m/s.
    speed: f64,
    /// Bin width dw, rad/s.
    bin_width: f64,
    /// Target significant wave height, m.
    hs: f64,
    /// Absolute frequency w_i (jittered), rad/s. Drawn.
    frequency: Vec<f64>,
    /// Phase phi_i, rad. Drawn.
    phase: Vec<f64>,
    /// Encounter frequency w_e,i, rad/s. Derived.
    encounter: Vec<f64>,
    /// Loads per metre of amplitude. Derived.
    gain_elevation: Vec<f64>,
    gain_sway: Vec<f64>,
    gain_yaw: Vec<f64>,
    /// Target amplitude a_i = sqrt(2 S(w_i) dw), m.
    target: Vec<f64>,
    /// Amplitude in force = target + offset * weight, m.
    offset: Vec<f64>,
    /// Transition weight, decays as exp(-t / transition_time); 0 when settled.
    weight: f64,
    phasors: Vec<Phasor>,
    /// Time of the phasors, s since start.
    time: f64,
    /// Samples since the last exact resynchronisation.
    since_resync: u32,
    /// The dt the rotators and `decay` were computed for (0: none yet).
    rotator_dt: f64,
    /// exp(-rotator_dt / transition_time).
    decay: f64,
}

impl SpectralSea {
    /// Draw the sea: for each component a frequency inside its bin, then a
    /// phase (two `rng.uniform()` calls per component, in component order).
    /// Amplitudes start at the spectrum for `hs` (no transition), phasors at
    /// time 0. `settings` should have passed [`SpectralSettings::validate`];
    /// the hull's `mass - y_vdot`, `length` and `speed` are copied.
    pub fn new(
        settings: &SpectralSettings,
        hull: &HullCoefficients,
        hs: f64,
        rng: &mut Pcg64,
    ) -> SpectralSea {
        debug_assert!(settings.validate().is_ok(), "{:?}", settings.validate());
        let n = settings.components.max(1);
        let bin_width = (settings.max_frequency - settings.min_frequency) / n as f64;
        let mut frequency = Vec::with_capacity(n);
        let mut phase = Vec::with_capacity(n);
        for i in 0..n {
            frequency.push(settings.min_frequency + (i as f64 + rng.uniform()) * bin_width);
            phase.push(TAU * rng.uniform());
        }
        let mut sea = SpectralSea {
            settings: *settings,
            sway_inertia: hull.sway_inertia(),
            length: hull.length,
            speed: hull.speed,
            bin_width,
            hs: sanitize_hs(hs),
            frequency,
            phase,
            encounter: vec![0.0; n],
            gain_elevation: vec![0.0; n],
            gain_sway: vec![0.0; n],
            gain_yaw: vec![0.0; n],
            target: vec![0.0; n],
            offset: vec![0.0; n],
            weight: 0.0,
            phasors: vec![Phasor::default(); n],
            time: 0.0,
            since_resync: 0,
            rotator_dt: 0.0,
            decay: 0.0,
        };
        sea.refresh_derived();
        sea.compute_targets();
        sea.set_step(0.0);
        sea.update_coefficients();
        sea.resync(0.0);
        sea
    }

    /// The settings this sea was built with.
    pub fn settings(&self) -> &SpectralSettings {
        &self.settings
    }

    /// Target significant wave height, m.
    pub fn significant_wave_height(&self) -> f64 {
        self.hs
    }

    /// Peak period of the target spectrum, s.
    pub fn peak_period(&self) -> f64 {
        self.settings.peak_period_for(self.hs)
    }

    /// Number of components.
    pub fn components(&self) -> usize {
        self.frequency.len()
    }

    /// Absolute (jittered) component frequencies, rad/s.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequency
    }

    /// Encounter frequencies, rad/s.
    pub fn encounter_frequencies(&self) -> &[f64] {
        &self.encounter
    }

    /// True while the amplitudes are still moving towards a new Hs.
    pub fn in_transition(&self) -> bool {
        self.weight != 0.0
    }

    /// Time of the last sample, s since start.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Change the target significant wave height (e.g. a new sea-state code).
    /// Target amplitudes follow the spectrum for the new `hs` (with Tp from
    /// the new Hs unless `peak_period` is fixed); the amplitudes in force move
    /// towards them as `exp(-t / transition_time)`, starting from where they
    /// are, so neither elevation nor loads jump. Takes effect from the next
    /// [`SpectralSea::sample`]. Calling it again with the same `hs` does
    /// nothing (cheap to call every step). Negative or non-finite `hs` is 0.
    pub fn set_significant_wave_height(&mut self, hs: f64) {
        let hs = sanitize_hs(hs);
        if hs.to_bits() == self.hs.to_bits() {
            return;
        }
        // Amplitudes in force, before the targets change.
        for (offset, target) in self.offset.iter_mut().zip(&self.target) {
            *offset = amplitude(*target, *offset, self.weight);
        }
        self.hs = hs;
        self.compute_targets();
        for (offset, target) in self.offset.iter_mut().zip(&self.target) {
            *offset -= *target;
        }
        if self.settings.transition_time > 0.0 {
            self.weight = 1.0;
        } else {
            self.weight = 0.0;
            self.offset.fill(0.0);
        }
        self.update_coefficients();
    }

    /// Advance the sea to time `elapsed` (s since start) and return the load
    /// there. `dt` is the step from the previous sample: the normal case is
    /// `elapsed == previous elapsed + dt` (up to a relative 1e-9), done by
    /// phasor rotation. `elapsed` is authoritative: if it did not move, the
    /// current load is returned unchanged (e.g. `sample(0.0, 0.0)` at start);
    /// if it moved by anything but `dt`, the phasors are recomputed exactly at
    /// `elapsed`. Keep `dt` constant for speed (rotators are recomputed when it
    /// changes). Allocation-free.
    pub fn sample(&mut self, elapsed: f64, dt: f64) -> WaveLoad {
        let step = elapsed - self.time;
        let tolerance = TIME_TOLERANCE * (1.0 + elapsed.abs());
        if dt > 0.0 && (step - dt).abs() <= tolerance {
            if dt.to_bits() != self.rotator_dt.to_bits() {
                self.set_step(dt);
            }
            self.advance_weight(self.decay);
            self.time = elapsed;
            self.since_resync += 1;
            if self.since_resync >= RESYNC_INTERVAL {
                self.resync(elapsed);
                self.wave_load()
            } else {
                self.rotate()
            }
        } else if step.abs() <= tolerance {
            self.wave_load()
        } else {
            let tau = self.settings.transition_time;
            let decay = if tau > 0.0 {
                libm::exp(-step.max(0.0) / tau)
            } else {
                0.0
            };
            self.advance_weight(decay);
            self.time = elapsed;
            self.resync(elapsed);
            self.wave_load()
        }
    }

    /// The load at the time of the last sample, without advancing.
    pub fn wave_load(&self) -> WaveLoad {
        let mut out = WaveLoad::default();
        for p in &self.phasors {
            out.elevation += p.c_elevation * p.re;
            out.sway_force += p.c_sway * p.im;
            out.yaw_moment += p.c_yaw * p.re;
        }
        out
    }

    /// Encounter frequencies and load gains per metre of amplitude from the
    /// frequencies, settings and hull (module documentation for the formulas).
    fn refresh_derived(&mut self) {
        let (sin_b, cos_b) = libm::sincos(self.settings.direction);
        let mv = self.sway_inertia;
        let length = self.length;
        let depth = self.settings.depth;
        for i in 0..self.frequency.len() {
            let w = self.frequency[i];
            let k = w * w / GRAVITY;
            let attenuation = libm::exp(-k * depth);
            let (f_y, f_n) = if self.settings.length_correction {
                let q = 0.5 * k * length * cos_b;
                (sway_length_factor(q), yaw_length_factor(q))
            } else {
                (1.0, 1.0)
            };
            self.encounter[i] = w - k * self.speed * cos_b;
            self.gain_elevation[i] = attenuation;
            self.gain_sway[i] = -mv * w * w * attenuation * sin_b * f_y;
            self.gain_yaw[i] =
                mv * (length * length / 12.0) * (w * w * k) * attenuation * sin_b * cos_b * f_n;
        }
    }

    /// Target amplitudes sqrt(2 S(w_i) dw) for the current Hs.
    fn compute_targets(&mut self) {
        let tp = self.settings.peak_period_for(self.hs);
        for (a, &w) in self.target.iter_mut().zip(&self.frequency) {
            *a = (2.0 * spectral_density(&self.settings.spectrum, self.hs, tp, w) * self.bin_width)
                .sqrt();
        }
    }

    /// Rotators and amplitude decay for step `dt`.
    fn set_step(&mut self, dt: f64) {
        self.rotator_dt = dt;
        for (p, &we) in self.phasors.iter_mut().zip(&self.encounter) {
            let (s, c) = libm::sincos(we * dt);
            p.rot_re = c;
            p.rot_im = s;
        }
        let tau = self.settings.transition_time;
        self.decay = if tau > 0.0 { libm::exp(-dt / tau) } else { 0.0 };
    }

    /// Per-component load coefficients from the amplitudes in force.
    fn update_coefficients(&mut self) {
        for i in 0..self.phasors.len() {
            let a = amplitude(self.target[i], self.offset[i], self.weight);
            let p = &mut self.phasors[i];
            p.c_elevation = a * self.gain_elevation[i];
            p.c_sway = a * self.gain_sway[i];
            p.c_yaw = a * self.gain_yaw[i];
        }
    }

    /// Multiply the transition weight by `decay` (no-op when settled).
    fn advance_weight(&mut self, decay: f64) {
        if self.weight == 0.0 {
            return;
        }
        self.weight *= decay;
        if self.weight < WEIGHT_FLOOR {
            self.weight = 0.0;
            self.offset.fill(0.0);
        }
        self.update_coefficients();
    }

    /// Exact phasors e^{j (w_e t + phi)} at time `t`.
    fn resync(&mut self, t: f64) {
        self.since_resync = 0;
        for ((p, &we), &phi) in self
            .phasors
            .iter_mut()
            .zip(&self.encounter)
            .zip(&self.phase)
        {
            let (s, c) = libm::sincos(we * t + phi);
            p.re = c;
            p.im = s;
        }
    }

    /// Rotate every phasor by one step and sum the loads.
    #[inline]
    fn rotate(&mut self) -> WaveLoad {
        let mut out = WaveLoad::default();
        for p in &mut self.phasors {
            let re = p.re * p.rot_re - p.im * p.rot_im;
            let im = p.re * p.rot_im + p.im * p.rot_re;
            p.re = re;
            p.im = im;
            out.elevation += p.c_elevation * re;
            out.sway_force += p.c_sway * im;
            out.yaw_moment += p.c_yaw * re;
        }
        out
    }
}

impl Persist for SpectralSea {
    /// Serialize the drawn and evolving state: component count, Hs, time,
    /// resync counter, rotator step, transition weight, then frequencies,
    /// phases, target amplitudes, amplitude offsets, phasor real and imaginary
    /// parts (each a length-prefixed f64 run). Settings and hull are the
    /// instance's own and are not written.
    fn save(&self, out: &mut StateWriter) {
        out.u64(self.frequency.len() as u64);
        out.f64(self.hs);
        out.f64(self.time);
        out.u32(self.since_resync);
        out.f64(self.rotator_dt);
        out.f64(self.weight);
        out.f64_slice(&self.frequency);
        out.f64_slice(&self.phase);
        out.f64_slice(&self.target);
        out.f64_slice(&self.offset);
        let re: Vec<f64> = self.phasors.iter().map(|p| p.re).collect();
        let im: Vec<f64> = self.phasors.iter().map(|p| p.im).collect();
        out.f64_slice(&re);
        out.f64_slice(&im);
    }

    /// Restore what [`Persist::save`] wrote. The instance must have
    /// the same settings and hull as the saved one (build it with `new` and
    /// any generator, then load); the derived per-component quantities are
    /// recomputed from them, so the continuation is bit-identical. Everything
    /// is checked (component count, finite values, frequencies inside the
    /// grid, unit phasors) before anything is changed: on error the instance
    /// is untouched.
    fn load(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        let n = self.frequency.len();
        let count = input.u64("spectral component count")?;
        if count != n as u64 {
            return Err(StateError(format!(
                "spectral sea has {count} components in the state, this instance has {n}"
            )));
        }
        let hs = input.finite_f64("spectral Hs")?;
        if hs < 0.0 {
            return Err(StateError(format!("spectral Hs = {hs} is negative")));
        }
        let time = input.finite_f64("spectral time")?;
        let since_resync = input.u32("spectral resync counter")?;
        if since_resync >= RESYNC_INTERVAL {
            return Err(StateError(format!(
                "spectral resync counter {since_resync} is not below {RESYNC_INTERVAL}"
            )));
        }
        let rotator_dt = input.finite_f64("spectral rotator step")?;
        if rotator_dt < 0.0 {
            return Err(StateError(format!(
                "spectral rotator step {rotator_dt} is negative"
            )));
        }
        let weight = input.finite_f64("spectral transition weight")?;
        if !(0.0..=1.0).contains(&weight) {
            return Err(StateError(format!(
                "spectral transition weight {weight} is outside [0, 1]"
            )));
        }
        let mut frequency = vec![0.0; n];
        let mut phase = vec![0.0; n];
        let mut target = vec![0.0; n];
        let mut offset = vec![0.0; n];
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        input.f64_slice_into("spectral frequencies", &mut frequency)?;
        input.f64_slice_into("spectral phases", &mut phase)?;
        input.f64_slice_into("spectral target amplitudes", &mut target)?;
        input.f64_slice_into("spectral amplitude offsets", &mut offset)?;
        input.f64_slice_into("spectral phasor real parts", &mut re)?;
        input.f64_slice_into("spectral phasor imaginary parts", &mut im)?;
        let (lo, hi) = (self.settings.min_frequency, self.settings.max_frequency);
        if let Some(w) = frequency.iter().find(|w| !(lo..=hi).contains(*w)) {
            return Err(StateError(format!(
                "spectral frequency {w} is outside the grid [{lo}, {hi}]"
            )));
        }
        if let Some(a) = target.iter().find(|a| **a < 0.0) {
            return Err(StateError(format!(
                "spectral target amplitude {a} is negative"
            )));
        }
        if let Some((r, i)) = re
            .iter()
            .zip(&im)
            .find(|(r, i)| ((*r * *r + *i * *i) - 1.0).abs() > 1e-6)
        {
            return Err(StateError(format!(
                "spectral phasor ({r}, {i}) is not of unit length"
            )));
        }
        self.hs = hs;
        self.time = time;
        self.since_resync = since_resync;
        self.weight = weight;
        self.frequency = frequency;
        self.phase = phase;
        self.target = target;
        self.offset = offset;
        self.refresh_derived();
        self.set_step(rotator_dt);
        self.update_coefficients();
        for ((p, r), i) in self.phasors.iter_mut().zip(re).zip(im) {
            p.re = r;
            p.im = i;
        }
        Ok(())
    }
}

#[inline]
fn amplitude(target: f64, offset: f64, weight: f64) -> f64 {
    target + offset * weight
}

fn sanitize_hs(hs: f64) -> f64 {
    if hs.is_finite() && hs > 0.0 {
        hs
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sea_with(settings: &SpectralSettings, hs: f64, seed: i32) -> SpectralSea {
        let mut rng = Pcg64::from_seed(seed);
        SpectralSea::new(settings, &HullCoefficients::default(), hs, &mut rng)
    }

    fn beam_seas() -> SpectralSettings {
        SpectralSettings {
            direction: 90f64.to_radians(),
            ..SpectralSettings::default()
        }
    }

    /// `n` samples at `dt`, sample k at time k dt (k = 1..=n).
    fn record(sea: &mut SpectralSea, n: usize, dt: f64) -> Vec<WaveLoad> {
        (1..=n).map(|k| sea.sample(k as f64 * dt, dt)).collect()
    }

    fn variance(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64
    }

    /// Load by direct evaluation of the cosines at time `t`.
    fn direct(sea: &SpectralSea, t: f64) -> WaveLoad {
        let mut out = WaveLoad::default();
        for i in 0..sea.components() {
            let a = amplitude(sea.target[i], sea.offset[i], sea.weight);
            let (s, c) = libm::sincos(sea.encounter[i] * t + sea.phase[i]);
            out.elevation += a * sea.gain_elevation[i] * c;
            out.sway_force += a * sea.gain_sway[i] * s;
            out.yaw_moment += a * sea.gain_yaw[i] * c;
        }
        out
    }

    /// Bound on the correlation of a record with itself shifted by 60 s ..
    /// 1 h. A repeating record reaches 1 (see the control test below, 0.999+).
    /// A sum of 100 components cannot stay below 0.5: a JONSWAP (gamma 3.3)
    /// peak puts the variance in N_eff = (sum a^2)^2 / sum a^4 = 17..25
    /// components, and a sum of that few unit phasors returns to 0.5..0.65
    /// somewhere within an hour (20 seeds, Hs 1-2 m: mean 0.54-0.57, max 0.63;
    /// 200 components: max 0.49; 400: max 0.37).
    const REPEAT_LIMIT: f64 = 0.7;

    /// Largest Pearson correlation between the first `window` samples and the
    /// window shifted by `shift` for every shift in `shifts`.
    fn max_window_correlation(x: &[f64], window: usize, shifts: std::ops::Range<usize>) -> f64 {
        let reference = &x[..window];
        let mean_r = reference.iter().sum::<f64>() / window as f64;
        let centred: Vec<f64> = reference.iter().map(|v| v - mean_r).collect();
        let norm_r = centred.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut best = f64::NEG_INFINITY;
        for shift in shifts {
            let other = &x[shift..shift + window];
            let (mut sum, mut sum2, mut cross) = (0.0, 0.0, 0.0);
            for (a, b) in centred.iter().zip(other) {
                sum += b;
                sum2 += b * b;
                cross += a * b;
            }
            // sum(a (b - mean_b)) = cross since sum(a) = 0.
            let var_b = sum2 - sum * sum / window as f64;
            best = best.max(cross / (norm_r * var_b.sqrt()));
        }
        best
    }

    #[test]
    fn spectra_integrate_to_hs_squared_over_16_and_peak_at_wp() {
        let kinds = [
            SpectrumKind::ModifiedPiersonMoskowitz,
            SpectrumKind::Jonswap { gamma: 1.0 },
            SpectrumKind::Jonswap { gamma: 2.0 },
            SpectrumKind::Jonswap { gamma: 3.3 },
            SpectrumKind::Jonswap { gamma: 5.0 },
        ];
        for kind in kinds {
            for hs in [0.1, 1.0, 2.0, 6.0, 14.0] {
                let tp = peak_period_norsok(hs);
                let wp = TAU / tp;
                // Midpoint rule on (0, 30 wp]: the w^-5 tail beyond holds
                // 1.5e-6 of m0 and the low side is exp(-5/4 (wp/w)^4)-small.
                let n = 200_000;
                let dw = 30.0 * wp / n as f64;
                let m0: f64 = (0..n)
                    .map(|i| spectral_density(&kind, hs, tp, (i as f64 + 0.5) * dw) * dw)
                    .sum();
                let expected = hs * hs / 16.0;
                assert!(
                    ((m0 - expected) / expected).abs() < 0.01,
                    "{kind:?} Hs {hs}: m0 = {m0}, expected {expected}"
                );
                // Peak on a grid of 1e-4 wp over [0.5, 2] wp.
                let (mut best_w, mut best_s) = (0.0, 0.0);
                for j in 0..=15_000 {
                    let w = wp * (0.5 + j as f64 * 1e-4);
                    let s = spectral_density(&kind, hs, tp, w);
                    if s > best_s {
                        (best_w, best_s) = (w, s);
                    }
                }
                assert!(
                    ((best_w - wp) / wp).abs() < 0.01,
                    "{kind:?} Hs {hs}: peak at {best_w}, wp {wp}"
                );
            }
        }
        assert_eq!(
            spectral_density(&SpectrumKind::default(), 0.0, 5.0, 1.0),
            0.0
        );
        assert_eq!(
            spectral_density(&SpectrumKind::default(), 1.0, 5.0, 0.0),
            0.0
        );
        assert!((peak_period_norsok(1.0) - 7.563).abs() < 1e-12);
        assert!((peak_period_norsok(0.0) - 4.883).abs() < 1e-12);
    }

    #[test]
    fn one_hour_record_has_requested_hs_and_peak_and_does_not_repeat() {
        let dt = 0.1;
        let n = 36_000;
        for (hs, seed) in [(1.0, 11), (2.0, 12)] {
            let mut sea = sea_with(&beam_seas(), hs, seed);
            // beta = 90 deg: encounter frequency is the absolute frequency.
            for (w, we) in sea.frequencies().iter().zip(sea.encounter_frequencies()) {
                assert!((w - we).abs() < 1e-12 * w);
            }
            let elevation: Vec<f64> = record(&mut sea, n, dt)
                .iter()
                .map(|l| l.elevation)
                .collect();

            let hs_estimate = 4.0 * variance(&elevation).sqrt();
            assert!(
                ((hs_estimate - hs) / hs).abs() < 0.05,
                "Hs {hs}: 4 sqrt(m0) = {hs_estimate}"
            );

            // Welch estimate of the spectrum: the record decimated to 0.5 s
            // (content < 3 rad/s, Nyquist 6.3 rad/s), 600 s Hann segments with
            // 50 % overlap, on a 0.002 rad/s grid (the Hann main lobe is
            // +-0.021 rad/s wide, so the lines are smoothed, not sampled).
            let decimated: Vec<f64> = elevation.iter().step_by(5).copied().collect();
            let h = 5.0 * dt;
            let segment = 1200;
            let hann: Vec<f64> = (0..segment)
                .map(|j| 0.5 - 0.5 * libm::cos(TAU * j as f64 / segment as f64))
                .collect();
            let starts: Vec<usize> = (0..=decimated.len() - segment)
                .step_by(segment / 2)
                .collect();
            let (mut peak_w, mut peak_p) = (0.0, 0.0);
            for j in 0..=1400 {
                let w = 0.2 + j as f64 * 0.002;
                let (rs, rc) = libm::sincos(-w * h);
                let mut p = 0.0;
                for &start in &starts {
                    let (mut zr, mut zi) = (1.0, 0.0);
                    let (mut ar, mut ai) = (0.0, 0.0);
                    for (x, win) in decimated[start..start + segment].iter().zip(&hann) {
                        ar += x * win * zr;
                        ai += x * win * zi;
                        (zr, zi) = (zr * rc - zi * rs, zr * rs + zi * rc);
                    }
                    p += ar * ar + ai * ai;
                }
                if p > peak_p {
                    (peak_w, peak_p) = (w, p);
                }
            }
            let wp = TAU / peak_period_norsok(hs);
            assert!(
                ((peak_w - wp) / wp).abs() < 0.10,
                "Hs {hs}: spectral peak {peak_w} rad/s, requested {wp}"
            );

            // No repeat: the first 10 minutes against every window shifted by
            // 60 s .. 3000 s, at the 0.5 s resolution of the decimated record
            // (the autocorrelation below covers every 0.1 s lag).
            let window = 1200;
            let corr =
                max_window_correlation(&decimated, window, 120..decimated.len() - window + 1);
            assert!(corr < REPEAT_LIMIT, "Hs {hs}: window correlation {corr}");

            // And the realised autocorrelation sum(a^2 cos(w tau)) / sum(a^2)
            // at every lag from 60 s to 3540 s.
            let a2: Vec<f64> = sea.target.iter().map(|a| a * a).collect();
            let total: f64 = a2.iter().sum();
            let mut worst: f64 = 0.0;
            for lag in 600..=35_400 {
                let tau = lag as f64 * dt;
                let r: f64 = a2
                    .iter()
                    .zip(sea.frequencies())
                    .map(|(a, w)| a * libm::cos(w * tau))
                    .sum();
                worst = worst.max(r / total);
            }
            assert!(worst < REPEAT_LIMIT, "Hs {hs}: autocorrelation {worst}");
            eprintln!(
                "Hs {hs}: 4 sqrt(m0) = {hs_estimate:.4} m, Welch peak {peak_w:.3} \
                 rad/s (wp {wp:.3}), max window correlation {corr:.3}, max autocorrelation {worst:.3}"
            );
        }
    }

    #[test]
    fn repeat_detector_catches_a_commensurate_grid() {
        // Negative control for the no-repeat check: frequencies on multiples
        // of 2 pi / 300 s repeat every 300 s.
        let mut sea = sea_with(&beam_seas(), 1.0, 5);
        let base = TAU / 300.0;
        for w in sea.frequency.iter_mut() {
            *w = (*w / base).round() * base;
        }
        sea.refresh_derived();
        sea.compute_targets();
        sea.update_coefficients();
        sea.resync(0.0);
        // Same detector as above: 0.5 s samples, 10 min window, shifts from 60 s.
        let decimated: Vec<f64> = record(&mut sea, 12_000, 0.1)
            .iter()
            .step_by(5)
            .map(|l| l.elevation)
            .collect();
        let corr = max_window_correlation(&decimated, 1200, 120..1201);
        assert!(corr > 0.999, "{corr}");
    }

    /// Largest one-sample change of the yaw moment in (t_c, t_c + 0.5] and in
    /// (t_c + 0.5, t_c + 5.5] after Hs goes 0.1 -> 1.0 m at t_c = 60 s.
    fn jumps_after_code_change(transition_time: f64) -> (f64, f64, f64, f64) {
        let settings = SpectralSettings {
            transition_time,
            ..SpectralSettings::default()
        };
        let mut sea = sea_with(&settings, 0.1, 21);
        let dt = 0.01;
        let mut previous = WaveLoad::default();
        for k in 1..=6000 {
            previous = sea.sample(k as f64 * dt, dt);
        }
        sea.set_significant_wave_height(1.0);
        let (mut early, mut later) = (0.0f64, 0.0f64);
        let (mut early_y, mut later_y) = (0.0f64, 0.0f64);
        for k in 6001..=6550 {
            let load = sea.sample(k as f64 * dt, dt);
            let step = (load.yaw_moment - previous.yaw_moment).abs();
            let step_y = (load.sway_force - previous.sway_force).abs();
            if k <= 6050 {
                early = early.max(step);
                early_y = early_y.max(step_y);
            } else {
                later = later.max(step);
                later_y = later_y.max(step_y);
            }
            previous = load;
        }
        (early, later, early_y, later_y)
    }

    #[test]
    fn sea_state_change_does_not_jump() {
        let (early, later, early_y, later_y) = jumps_after_code_change(2.0);
        eprintln!(
            "tau 2 s: max |dN| {early:.4} (0.5 s after) vs {later:.4} (next 5 s); \
             max |dY| {early_y:.4} vs {later_y:.4}"
        );
        assert!(early <= later, "{early} > {later}");
        assert!(early_y <= later_y, "{early_y} > {later_y}");
        // Control: switching instantly does jump.
        let (early, later, _, _) = jumps_after_code_change(0.0);
        eprintln!("tau 0: max |dN| {early:.4} vs {later:.4}");
        assert!(early > later, "{early} <= {later}");
    }

    #[test]
    fn amplitudes_settle_on_the_new_spectrum() {
        let mut sea = sea_with(&SpectralSettings::default(), 0.1, 2);
        sea.set_significant_wave_height(1.0);
        assert!(sea.in_transition());
        record(&mut sea, 10_000, 0.01); // 100 s = 50 time constants
        assert!(!sea.in_transition());
        let fresh = sea_with(&SpectralSettings::default(), 1.0, 2);
        assert_eq!(sea.target, fresh.target);
        assert_eq!(sea.phasors[0].c_yaw, fresh.phasors[0].c_yaw);
    }

    #[test]
    fn phasor_recursion_matches_direct_evaluation() {
        let mut sea = sea_with(&SpectralSettings::default(), 2.0, 3);
        let dt = 0.01;
        let scale_y: f64 = sea.phasors.iter().map(|p| p.c_sway.abs()).sum();
        let scale_n: f64 = sea.phasors.iter().map(|p| p.c_yaw.abs()).sum();
        let (mut err_e, mut err_y, mut err_n) = (0.0f64, 0.0f64, 0.0f64);
        for k in 1..=100_000u32 {
            let t = k as f64 * dt;
            let load = sea.sample(t, dt);
            if k % 7 == 0 || k > 98_000 {
                let exact = direct(&sea, t);
                err_e = err_e.max((load.elevation - exact.elevation).abs());
                err_y = err_y.max((load.sway_force - exact.sway_force).abs() / scale_y);
                err_n = err_n.max((load.yaw_moment - exact.yaw_moment).abs() / scale_n);
            }
        }
        eprintln!("max error: elevation {err_e:e} m, sway {err_y:e}, yaw {err_n:e} (relative)");
        assert!(err_e < 1e-9 && err_y < 1e-9 && err_n < 1e-9);

        // Resynchronisation repairs a corrupted phasor within one interval.
        for p in sea.phasors.iter_mut() {
            (p.re, p.im) = (p.re * 1.001 - p.im * 1e-3, p.im * 1.001 + p.re * 1e-3);
        }
        let start = 100_000u32;
        let mut corrupted = 0.0f64;
        for k in start + 1..=start + RESYNC_INTERVAL + 10 {
            let t = k as f64 * dt;
            let error = (sea.sample(t, dt).elevation - direct(&sea, t).elevation).abs();
            if k == start + 1 {
                corrupted = error;
            }
            if k > start + RESYNC_INTERVAL {
                assert!(error < 1e-12, "after resync: {error}");
            }
        }
        assert!(corrupted > 1e-5, "{corrupted}");
    }

    #[test]
    fn elapsed_is_authoritative() {
        let settings = SpectralSettings::default();
        let mut a = sea_with(&settings, 1.0, 4);
        let at_start = a.sample(0.0, 0.0);
        assert_eq!(at_start, direct(&a, 0.0));
        assert_eq!(a.sample(0.0, 0.01), at_start);
        // A jump in time resynchronises exactly.
        let jumped = a.sample(123.456, 0.01);
        let exact = direct(&a, 123.456);
        assert!((jumped.elevation - exact.elevation).abs() < 1e-12);
        // A change of dt recomputes the rotators.
        let mut t = 123.456;
        for dt in [0.01, 0.02, 0.005] {
            for _ in 0..50 {
                t += dt;
                let load = a.sample(t, dt);
                assert!((load.yaw_moment - direct(&a, t).yaw_moment).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn save_and_load_continue_bit_identically() {
        let settings = SpectralSettings::default();
        let mut a = sea_with(&settings, 0.1, 6);
        let dt = 0.01;
        for k in 1..=700 {
            a.sample(k as f64 * dt, dt);
        }
        a.set_significant_wave_height(2.0);
        for k in 701..=800 {
            a.sample(k as f64 * dt, dt);
        }
        assert!(a.in_transition());
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();

        // A different seed draws different frequencies: load must replace them.
        let mut b = sea_with(&settings, 1.0, 99);
        let mut r = StateReader::new(&bytes);
        b.load(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(a, b);
        for k in 801..=3800 {
            let t = k as f64 * dt;
            let (la, lb) = (a.sample(t, dt), b.sample(t, dt));
            assert_eq!(la.elevation.to_bits(), lb.elevation.to_bits());
            assert_eq!(la.sway_force.to_bits(), lb.sway_force.to_bits());
            assert_eq!(la.yaw_moment.to_bits(), lb.yaw_moment.to_bits());
        }

        // Truncated, wrong-count and non-finite states are rejected and leave
        // the instance untouched.
        let before = b.clone();
        for len in [0, 8, 40, bytes.len() / 2, bytes.len() - 1] {
            assert!(b.load(&mut StateReader::new(&bytes[..len])).is_err());
            assert_eq!(b, before);
        }
        let mut fewer = sea_with(
            &SpectralSettings {
                components: 50,
                ..settings
            },
            1.0,
            1,
        );
        let error = fewer.load(&mut StateReader::new(&bytes)).unwrap_err();
        assert!(error.0.contains("components"), "{error}");
        let mut bad = bytes.clone();
        // The first phase value: count, hs, time, counter(4), dt, weight,
        // frequencies (8 + 8 n), phases length (8).
        let offset = 8 + 8 + 8 + 4 + 8 + 8 + (8 + 8 * 100) + 8;
        bad[offset..offset + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        assert!(b.load(&mut StateReader::new(&bad)).is_err());
        assert_eq!(b, before);
    }

    #[test]
    fn seed_determines_the_sea() {
        let settings = SpectralSettings::default();
        let run = |seed| {
            let mut sea = sea_with(&settings, 1.0, seed);
            record(&mut sea, 1000, 0.01)
        };
        assert_eq!(run(1), run(1));
        assert_ne!(run(1), run(2));
    }

    #[test]
    fn loads_follow_the_strip_theory_formulas() {
        // One component checked against a numerical strip integral over the hull.
        let hull = HullCoefficients::default();
        let mv = hull.sway_inertia();
        let l = hull.length;
        for (beta_deg, w, depth) in [(45.0, 2.5, 0.0), (150.0, 1.2, 3.0), (90.0, 0.8, 1.0)] {
            let beta = f64::to_radians(beta_deg);
            let settings = SpectralSettings {
                components: 1,
                direction: beta,
                depth,
                length_correction: true,
                ..SpectralSettings::default()
            };
            let mut sea = sea_with(&settings, 1.0, 8);
            sea.frequency[0] = w;
            sea.refresh_derived();
            let k = w * w / GRAVITY;
            let att = libm::exp(-k * depth);
            assert!((sea.encounter[0] - (w - k * hull.speed * libm::cos(beta))).abs() < 1e-12);
            // a_y(x) = -w^2 e^{-kz} sin b sin(theta0 - k x cos b), theta0 = pi/3.
            let theta0 = std::f64::consts::FRAC_PI_3;
            let strips = 20_000;
            let dx = l / strips as f64;
            let (mut y, mut n) = (0.0, 0.0);
            for s in 0..strips {
                let x = -l / 2.0 + (s as f64 + 0.5) * dx;
                let ay =
                    -w * w * att * libm::sin(beta) * libm::sin(theta0 - k * x * libm::cos(beta));
                y += mv / l * ay * dx;
                n += mv / l * x * ay * dx;
            }
            let y_model = sea.gain_sway[0] * libm::sin(theta0);
            let n_model = sea.gain_yaw[0] * libm::cos(theta0);
            assert!(
                (y - y_model).abs() < 1e-6 * y.abs().max(1.0),
                "{y} vs {y_model}"
            );
            assert!(
                (n - n_model).abs() < 1e-6 * n.abs().max(1.0),
                "{n} vs {n_model}"
            );
            // Long-wave limit (the default formula) without the correction.
            let long = SpectralSettings {
                length_correction: false,
                ..settings
            };
            let mut sea = sea_with(&long, 1.0, 8);
            sea.frequency[0] = w;
            sea.refresh_derived();
            let design =
                mv * (l * l / 12.0) * w.powi(4) / GRAVITY * att * libm::sin(beta) * libm::cos(beta);
            assert!((sea.gain_yaw[0] - design).abs() < 1e-12 * design.abs().max(1.0));
            assert!((sea.gain_sway[0] + mv * w * w * att * libm::sin(beta)).abs() < 1e-9);
            assert!((sea.gain_elevation[0] - att).abs() < 1e-15);
        }
        // Factors: series and closed form agree at the switch-over.
        for q in [0.0099, 0.0101] {
            assert!((sway_length_factor(q) - libm::sin(q) / q).abs() < 1e-13);
            let closed = 3.0 * (libm::sin(q) - q * libm::cos(q)) / (q * q * q);
            assert!((yaw_length_factor(q) - closed).abs() < 1e-9);
        }
    }

    #[test]
    fn default_settings_are_valid_and_bad_ones_are_named() {
        assert_eq!(SpectralSettings::default().validate(), Ok(()));
        let bad = [
            SpectralSettings {
                components: 0,
                ..SpectralSettings::default()
            },
            SpectralSettings {
                depth: -1.0,
                ..SpectralSettings::default()
            },
            SpectralSettings {
                min_frequency: 3.0,
                ..SpectralSettings::default()
            },
            SpectralSettings {
                peak_period: Some(0.0),
                ..SpectralSettings::default()
            },
            SpectralSettings {
                spectrum: SpectrumKind::Jonswap { gamma: 0.5 },
                ..SpectralSettings::default()
            },
        ];
        for s in bad {
            assert!(s.validate().is_err(), "{s:?}");
        }
    }

    /// `cargo test --release -p fmu-plant spectral_timing -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn spectral_timing() {
        let mut sea = sea_with(&SpectralSettings::default(), 1.0, 1);
        let dt = 0.01;
        let n = 2_000_000u32;
        let start = std::time::Instant::now();
        let mut sum = 0.0;
        for k in 1..=n {
            sum += sea.sample(k as f64 * dt, dt).yaw_moment;
        }
        let per_step = start.elapsed().as_secs_f64() / n as f64;
        eprintln!("{:.1} ns per sample (checksum {sum})", per_step * 1e9);
    }
}
