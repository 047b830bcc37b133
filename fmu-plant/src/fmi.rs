//! FMI adapter: the variable table of `AuvHeadingPlant` and its [`Model`] impl.

use crate::nonlinear::SurgeMode;
use crate::plant::Plant;
use crate::spectral::SpectrumKind;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{si, ArrayVariable, EnumerationItem, EnumerationType, Unit, Variable};
use fmi2::{Logger, Model, Step, StepError, StepOutcome};

type V = Variable<Plant>;

/// A row of the Hs-per-code table.
macro_rules! hs_row {
    ($vr:literal, $name:literal, $code:literal) => {
        V::real($vr, $name, |p| p.sea.significant_wave_height[$code])
            .parameter_real(|p, x| p.sea.significant_wave_height[$code] = x)
            .unit("m")
            .min(0.0)
            .describe(concat!(
                "Significant wave height Hs for sea-state code ",
                $code,
                " (paper Table 2)"
            ))
    };
}

/// A row of the mean-current-per-code table.
macro_rules! current_row {
    ($vr:literal, $name:literal, $code:literal) => {
        V::real($vr, $name, |p| p.sea.current_speed[$code])
            .parameter_real(|p, x| p.sea.current_speed[$code] = x)
            .unit("m/s")
            .min(0.0)
            .describe(concat!("Mean current speed for sea-state code ", $code))
    };
}

const fn item(name: &'static str, value: i32, description: &'static str) -> EnumerationItem {
    EnumerationItem {
        name,
        value,
        description,
    }
}

static WAVE_MODEL: EnumerationType = EnumerationType {
    name: "WaveModel",
    description: "Wave disturbance model",
    items: &[
        item("none", 0, "No waves"),
        item(
            "paper",
            1,
            "Fossen response model, RMS yaw moment = wave_gain * Hs",
        ),
        item(
            "spectral",
            2,
            "JONSWAP / modified Pierson-Moskowitz spectrum, strip theory",
        ),
    ],
};

static CURRENT_MODEL: EnumerationType = EnumerationType {
    name: "CurrentModel",
    description: "Ocean current model",
    items: &[
        item("none", 0, "No current"),
        item(
            "gauss_markov",
            1,
            "Gauss-Markov speed with random-walk direction",
        ),
    ],
};

static HULL_MODEL: EnumerationType = EnumerationType {
    name: "HullModel",
    description: "Hull dynamics",
    items: &[
        item("linear", 0, "Linear sway-yaw model (Eq. 12)"),
        item(
            "nonlinear",
            1,
            "Nonlinear horizontal plane: surge, cross-flow drag, Munk moment",
        ),
    ],
};

static SURGE_MODE: EnumerationType = EnumerationType {
    name: "SurgeMode",
    description: "What the nonlinear hull holds constant",
    items: &[
        item("constant_speed", 0, "Constant speed through the water"),
        item("constant_thrust", 1, "Constant propeller thrust"),
    ],
};

static WAVE_SPECTRUM: EnumerationType = EnumerationType {
    name: "WaveSpectrum",
    description: "Wave spectrum of the spectral wave model",
    items: &[
        item("jonswap", 0, "JONSWAP"),
        item(
            "modified_pierson_moskowitz",
            1,
            "Modified Pierson-Moskowitz (ITTC two-parameter)",
        ),
    ],
};

/// The per-code tables, one array each in FMI 3.0.
static ARRAYS: &[ArrayVariable] = &[
    ArrayVariable {
        name: "significant_wave_height_per_code",
        description: "Significant wave height Hs for sea-state codes 0..9 (paper Table 2)",
        first_value_reference: 231,
        len: 10,
    },
    ArrayVariable {
        name: "current_speed_per_code",
        description: "Mean current speed for sea-state codes 0..9",
        first_value_reference: 251,
        len: 10,
    },
];

/// The interface of the plant FMU. Value references are stable: append new
/// variables with new references, never renumber.
static VARIABLES: &[V] = &[
    // Inputs
    V::real(0, "rudder_command", |p| p.inputs.rudder_command)
        .input_real(|p, x| p.inputs.rudder_command = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Commanded rudder angle; positive turns to starboard (saturated by the servo)"),
    V::integer(1, "sea_state", |p| p.inputs.sea_state)
        .input_integer(|p, x| p.inputs.sea_state = x)
        .range(0.0, 9.0)
        .clamp()
        .describe("WMO sea-state code 0..9 (paper Table 2); out-of-range codes are clamped with a warning"),
    // Outputs
    V::real(2, "heading", |p| p.heading())
        .unit("rad")
        .display_unit("deg")
        .describe("True heading psi, wrapped to [0, 2 pi)"),
    V::real(3, "heading_measured", |p| p.heading_measured())
        .unit("rad")
        .display_unit("deg")
        .describe("Heading as reported by the heading sensor, wrapped to [0, 2 pi)"),
    V::real(4, "yaw_rate", |p| p.state.r)
        .unit("rad/s")
        .display_unit("deg/s")
        .describe("Yaw rate r (Eq. 12)"),
    V::real(5, "sway_velocity", |p| p.state.v)
        .unit("m/s")
        .describe("Sway velocity v (Eq. 12)"),
    V::real(6, "rudder_angle", |p| p.state.delta)
        .unit("rad")
        .display_unit("deg")
        .describe("Rudder angle delta actually applied (after servo lag, rate limit and saturation)"),
    // Hull parameters (Eq. 12)
    V::real(100, "mass", |p| p.hull.mass)
        .parameter_real(|p, x| p.hull.mass = x)
        .unit("kg")
        .min(1e-9)
        .describe("Vehicle mass m"),
    V::real(101, "yaw_inertia", |p| p.hull.yaw_inertia)
        .parameter_real(|p, x| p.hull.yaw_inertia = x)
        .unit("kg.m2")
        .min(1e-9)
        .describe("Moment of inertia about z, I_z"),
    V::real(102, "Y_vdot", |p| p.hull.y_vdot)
        .parameter_real(|p, x| p.hull.y_vdot = x)
        .unit("kg")
        .describe("Sway added mass Y_vdot (negative)"),
    V::real(103, "N_rdot", |p| p.hull.n_rdot)
        .parameter_real(|p, x| p.hull.n_rdot = x)
        .unit("kg.m2")
        .describe("Yaw added inertia N_rdot (negative)"),
    V::real(104, "Y_v", |p| p.hull.y_v)
        .parameter_real(|p, x| p.hull.y_v = x)
        .unit("N.s/m")
        .describe("Sway force per sway velocity Y_v"),
    V::real(105, "Y_r", |p| p.hull.y_r)
        .parameter_real(|p, x| p.hull.y_r = x)
        .unit("N.s")
        .describe("Sway force per yaw rate Y_r"),
    V::real(106, "N_v", |p| p.hull.n_v)
        .parameter_real(|p, x| p.hull.n_v = x)
        .unit("N.s")
        .describe("Yaw moment per sway velocity N_v"),
    V::real(107, "N_r", |p| p.hull.n_r)
        .parameter_real(|p, x| p.hull.n_r = x)
        .unit("N.m.s")
        .describe("Yaw moment per yaw rate N_r"),
    V::real(108, "Y_delta", |p| p.hull.y_delta)
        .parameter_real(|p, x| p.hull.y_delta = x)
        .unit("N/rad")
        .describe("Sway force per rudder angle Y_delta"),
    V::real(109, "N_delta", |p| p.hull.n_delta)
        .parameter_real(|p, x| p.hull.n_delta = x)
        .unit("N.m/rad")
        .describe("Yaw moment per rudder angle N_delta (positive: starboard turn)"),
    V::real(110, "speed", |p| p.hull.speed)
        .parameter_real(|p, x| p.hull.speed = x)
        .unit("m/s")
        .min(0.0)
        .describe("Constant forward speed U"),
    V::real(111, "length", |p| p.hull.length)
        .parameter_real(|p, x| p.hull.length = x)
        .unit("m")
        .min(1e-9)
        .describe("Hull length L"),
    // Rudder servo
    V::real(120, "rudder_time_constant", |p| p.servo.time_constant)
        .parameter_real(|p, x| p.servo.time_constant = x)
        .unit("s")
        .min(1e-6)
        .describe("First-order lag time constant of the rudder servo"),
    V::real(121, "rudder_rate_limit", |p| p.servo.rate_limit)
        .parameter_real(|p, x| p.servo.rate_limit = x)
        .unit("rad/s")
        .display_unit("deg/s")
        .min(1e-9)
        .describe("Largest rudder rate"),
    V::real(122, "rudder_limit", |p| p.servo.limit)
        .parameter_real(|p, x| p.servo.limit = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Largest rudder deflection (saturation)"),
    // Simulation
    V::real(130, "initial_heading", |p| p.settings.initial_heading)
        .parameter_real(|p, x| p.settings.initial_heading = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Heading at the start time"),
    V::real(131, "max_internal_step", |p| p.settings.max_internal_step)
        .parameter_real(|p, x| p.settings.max_internal_step = x)
        .unit("s")
        .range(1e-6, 1.0)
        .describe("Largest RK4 sub-step inside a communication step"),
    V::real(132, "environment_sample_period", |p| p.settings.environment_sample_period)
        .parameter_real(|p, x| p.settings.environment_sample_period = x)
        .unit("s")
        .range(1e-4, 1.0)
        .describe("Period of the grid on which waves and current are generated (interpolated linearly in between), independent of the communication step"),
    V::integer(200, "seed", |p| p.settings.seed)
        .parameter_integer(|p, x| p.settings.seed = x)
        .describe("Seed of the instance's random-number generator (waves, current, sensor noise)"),
    V::integer(201, "wave_model", |p| p.settings.wave_model)
        .parameter_integer(|p, x| p.settings.wave_model = x)
        .enumeration(&WAVE_MODEL)
        .range(0.0, 2.0)
        .describe("Wave disturbance: 0 none, 1 paper (Fossen response model, RMS yaw moment = wave_gain * Hs), 2 spectral (JONSWAP / modified Pierson-Moskowitz, strip theory)"),
    V::integer(202, "current_model", |p| p.settings.current_model)
        .parameter_integer(|p, x| p.settings.current_model = x)
        .enumeration(&CURRENT_MODEL)
        .range(0.0, 1.0)
        .describe("Ocean current: 0 none, 1 Gauss-Markov speed with random-walk direction"),
    V::integer(203, "hull_model", |p| p.settings.hull_model)
        .parameter_integer(|p, x| p.settings.hull_model = x)
        .enumeration(&HULL_MODEL)
        .range(0.0, 1.0)
        .describe("Hull dynamics: 0 linear sway-yaw (Eq. 12), 1 nonlinear horizontal plane (surge, cross-flow drag, Munk moment, speed-scaled lift)"),
    // Nonlinear hull (hull_model = 1)
    V::integer(140, "surge_mode", |p| p.nonlinear.surge_mode.parameter())
        .parameter_integer(|p, x| {
            p.nonlinear.surge_mode = SurgeMode::from_parameter(x).unwrap_or(SurgeMode::ConstantSpeed)
        })
        .enumeration(&SURGE_MODE)
        .range(0.0, 1.0)
        .describe("Nonlinear hull: 0 constant speed through the water, 1 constant propeller thrust"),
    V::real(141, "propeller_thrust", |p| p.nonlinear.thrust.unwrap_or(-1.0))
        .parameter_real(|p, x| p.nonlinear.thrust = (x >= 0.0).then_some(x))
        .unit("N")
        .describe("Propeller thrust in constant-thrust mode; negative = the thrust that balances the drag at speed"),
    V::real(142, "X_udot", |p| p.nonlinear.x_udot)
        .parameter_real(|p, x| p.nonlinear.x_udot = x)
        .unit("kg")
        .describe("Surge added mass X_udot (negative; nonlinear hull)"),
    V::real(143, "X_uu", |p| p.nonlinear.x_uu)
        .parameter_real(|p, x| p.nonlinear.x_uu = x)
        .unit("kg/m")
        .describe("Quadratic axial drag X_u|u| (negative; nonlinear hull)"),
    V::real(144, "hull_diameter", |p| p.nonlinear.diameter)
        .parameter_real(|p, x| p.nonlinear.diameter = x)
        .unit("m")
        .min(1e-6)
        .describe("Hull diameter D of the cross-flow strip integral (nonlinear hull)"),
    V::real(145, "cross_flow_drag_coefficient", |p| p.nonlinear.cross_flow_drag_coefficient)
        .parameter_real(|p, x| p.nonlinear.cross_flow_drag_coefficient = x)
        .unit("1")
        .min(0.0)
        .describe("Cross-flow drag coefficient C_dc (nonlinear hull)"),
    V::real(146, "Y_v_cross_flow", |p| p.nonlinear.y_v_cross_flow)
        .parameter_real(|p, x| p.nonlinear.y_v_cross_flow = x)
        .unit("N.s/m")
        .max(0.0)
        .describe("Linearised cross-flow drag contained in Y_v (and as Y_vc L^2/12 in N_r); 0 = pure quadratic drag (nonlinear hull)"),
    V::real(147, "water_density", |p| p.nonlinear.density)
        .parameter_real(|p, x| p.nonlinear.density = x)
        .unit("kg/m3")
        .min(1.0)
        .describe("Water density rho (nonlinear hull)"),
    // Heading sensor
    V::real(210, "heading_noise_std", |p| p.sensor.noise_std)
        .parameter_real(|p, x| p.sensor.noise_std = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Standard deviation of the white noise on heading_measured (one sample per communication step)"),
    V::real(211, "heading_bias", |p| p.sensor.bias)
        .parameter_real(|p, x| p.sensor.bias = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Constant bias of heading_measured"),
    // Paper-mode waves
    V::real(220, "wave_gain", |p| p.paper_waves.gain)
        .parameter_real(|p, x| p.paper_waves.gain = x)
        .unit("N.m/m")
        .min(0.0)
        .describe("G_N: RMS wave yaw moment per metre of significant wave height (paper mode)"),
    V::real(221, "wave_natural_frequency", |p| p.paper_waves.natural_frequency)
        .parameter_real(|p, x| p.paper_waves.natural_frequency = x)
        .unit("rad/s")
        .range(1e-3, 100.0)
        .describe("w0 of the wave-response filter K_w s / (s^2 + 2 lambda w0 s + w0^2)"),
    V::real(222, "wave_damping", |p| p.paper_waves.damping)
        .parameter_real(|p, x| p.paper_waves.damping = x)
        .unit("1")
        .range(1e-3, 100.0)
        .describe("lambda, relative damping of the wave-response filter"),
    V::real(223, "wave_transition_time", |p| p.paper_waves.transition_time)
        .parameter_real(|p, x| p.paper_waves.transition_time = x)
        .unit("s")
        .min(1e-3)
        .describe("Time constant with which the wave intensity follows a sea-state change (no jump in the moment)"),
    // Spectral waves (wave_model = 2)
    V::integer(270, "wave_spectrum", |p| match p.spectral_waves.spectrum {
        SpectrumKind::Jonswap { .. } => 0,
        SpectrumKind::ModifiedPiersonMoskowitz => 1,
    })
    .parameter_integer(|p, x| {
        p.spectral_waves.spectrum = if x == 1 {
            SpectrumKind::ModifiedPiersonMoskowitz
        } else {
            SpectrumKind::Jonswap { gamma: p.jonswap_gamma() }
        }
    })
    .enumeration(&WAVE_SPECTRUM)
        .range(0.0, 1.0)
    .describe("Spectral mode: 0 JONSWAP, 1 modified Pierson-Moskowitz (ITTC two-parameter)"),
    V::real(271, "jonswap_gamma", |p| p.jonswap_gamma())
        .parameter_real(|p, x| {
            if let SpectrumKind::Jonswap { gamma } = &mut p.spectral_waves.spectrum {
                *gamma = x
            }
            p.settings.jonswap_gamma = x
        })
        .unit("1")
        .range(1.0, 7.0)
        .describe("JONSWAP peak enhancement factor gamma (DNV-RP-C205 normalisation)"),
    V::integer(272, "wave_components", |p| p.spectral_waves.components as i32)
        .parameter_integer(|p, x| p.spectral_waves.components = x as usize)
        .range(1.0, 10000.0)
        .describe("Number of wave components (random phases, frequencies jittered inside equal bins)"),
    V::real(273, "peak_period_override", |p| p.spectral_waves.peak_period.unwrap_or(-1.0))
        .parameter_real(|p, x| p.spectral_waves.peak_period = (x > 0.0).then_some(x))
        .unit("s")
        .describe("Peak period Tp; negative = NORSOK Tp = 4.883 + 2.68 Hs^0.54"),
    V::real(274, "wave_direction", |p| p.spectral_waves.direction)
        .parameter_real(|p, x| p.spectral_waves.direction = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Direction the waves travel towards relative to the vehicle's x axis (0 following, 90 deg from port, 180 deg head seas)"),
    V::real(275, "wave_depth", |p| p.spectral_waves.depth)
        .parameter_real(|p, x| p.spectral_waves.depth = x)
        .unit("m")
        .min(0.0)
        .describe("Depth of the vehicle below the surface for the exp(-k z) attenuation"),
    V::real(276, "spectral_min_frequency", |p| p.spectral_waves.min_frequency)
        .parameter_real(|p, x| p.spectral_waves.min_frequency = x)
        .unit("rad/s")
        .min(1e-3)
        .describe("Lowest wave frequency of the component grid"),
    V::real(277, "spectral_max_frequency", |p| p.spectral_waves.max_frequency)
        .parameter_real(|p, x| p.spectral_waves.max_frequency = x)
        .unit("rad/s")
        .min(1e-3)
        .describe("Highest wave frequency of the component grid"),
    // Sea-state table (paper Table 2)
    V::real(230, "significant_wave_height_override", |p| p.sea.significant_wave_height_override)
        .parameter_real(|p, x| p.sea.significant_wave_height_override = x)
        .tunable()
        .unit("m")
        .describe("Significant wave height to use instead of the sea-state table; negative = use the table"),
    hs_row!(231, "significant_wave_height_code_0", 0),
    hs_row!(232, "significant_wave_height_code_1", 1),
    hs_row!(233, "significant_wave_height_code_2", 2),
    hs_row!(234, "significant_wave_height_code_3", 3),
    hs_row!(235, "significant_wave_height_code_4", 4),
    hs_row!(236, "significant_wave_height_code_5", 5),
    hs_row!(237, "significant_wave_height_code_6", 6),
    hs_row!(238, "significant_wave_height_code_7", 7),
    hs_row!(239, "significant_wave_height_code_8", 8),
    hs_row!(240, "significant_wave_height_code_9", 9),
    // Current
    V::real(250, "current_speed_override", |p| p.sea.current_speed_override)
        .parameter_real(|p, x| p.sea.current_speed_override = x)
        .tunable()
        .unit("m/s")
        .describe("Mean current speed to use instead of the sea-state table; negative = use the table"),
    current_row!(251, "current_speed_code_0", 0),
    current_row!(252, "current_speed_code_1", 1),
    current_row!(253, "current_speed_code_2", 2),
    current_row!(254, "current_speed_code_3", 3),
    current_row!(255, "current_speed_code_4", 4),
    current_row!(256, "current_speed_code_5", 5),
    current_row!(257, "current_speed_code_6", 6),
    current_row!(258, "current_speed_code_7", 7),
    current_row!(259, "current_speed_code_8", 8),
    current_row!(260, "current_speed_code_9", 9),
    V::real(261, "current_direction", |p| p.current_settings.direction)
        .parameter_real(|p, x| p.current_settings.direction = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Initial direction the current flows towards, from north, clockwise"),
    V::real(262, "current_time_constant", |p| p.current_settings.time_constant)
        .parameter_real(|p, x| p.current_settings.time_constant = x)
        .unit("s")
        .min(1e-3)
        .describe("Correlation time 1/mu of the Gauss-Markov current-speed fluctuation"),
    V::real(263, "current_speed_variation", |p| p.current_settings.speed_variation)
        .parameter_real(|p, x| p.current_settings.speed_variation = x)
        .unit("1")
        .min(0.0)
        .describe("Stationary standard deviation of the current-speed fluctuation, as a fraction of the mean; 0 fixes the speed"),
    V::real(264, "current_direction_diffusion", |p| p.current_settings.direction_diffusion)
        .parameter_real(|p, x| p.current_settings.direction_diffusion = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Random walk of the current direction: standard deviation of its change over 1 s (grows with sqrt(t)); 0 fixes the direction"),
    V::real(265, "current_transition_time", |p| p.current_settings.transition_time)
        .parameter_real(|p, x| p.current_settings.transition_time = x)
        .unit("s")
        .min(1e-3)
        .describe("Time constant with which the mean current follows a sea-state change"),
    // Environment outputs
    V::real(7, "wave_yaw_moment", |p| p.loads.wave_yaw_moment)
        .unit("N.m")
        .describe("Wave yaw moment N_w acting on the hull"),
    V::real(8, "wave_sway_force", |p| p.loads.wave_sway_force)
        .unit("N")
        .describe("Wave sway force acting on the hull (0 in paper mode, which models the yaw moment only)"),
    V::real(9, "significant_wave_height", |p| p.significant_wave_height())
        .unit("m")
        .describe("Significant wave height Hs in force (sea-state table or override; 0 without waves)"),
    V::real(10, "wave_elevation", |p| p.loads.wave_elevation)
        .unit("m")
        .describe("Wave elevation at the vehicle; in paper mode the filter's companion state scaled to RMS Hs/4"),
    V::real(11, "current_speed", |p| p.loads.current_speed)
        .unit("m/s")
        .describe("Ocean current speed"),
    V::real(14, "surge_velocity", |p| p.state.u)
        .unit("m/s")
        .describe("Surge velocity u over ground (constant U plus current in the linear model)"),
    V::real(12, "north", |p| p.state.north)
        .unit("m")
        .describe("North position of the vehicle in the earth-fixed frame"),
    V::real(13, "east", |p| p.state.east)
        .unit("m")
        .describe("East position of the vehicle in the earth-fixed frame"),
    // Calculated parameters: the plant in use (Eq. 13-15, Nomoto)
    V::real(300, "tf_A1", |p| p.hull.transfer_function().a1)
        .calculated_parameter()
        .unit("kg2.m2/(s2.rad)")
        .describe("A1 = (m - Y_vdot) N_delta of G_psi(s) = (A1 s + A0) / (B2 s^3 + B1 s^2 + B0 s) (Eq. 13-14)"),
    V::real(301, "tf_A0", |p| p.hull.transfer_function().a0)
        .calculated_parameter()
        .unit("kg2.m2/(s3.rad)")
        .describe("A0 = Y_delta N_v - N_delta Y_v (Eq. 14)"),
    V::real(302, "tf_B2", |p| p.hull.transfer_function().b2)
        .calculated_parameter()
        .unit("kg2.m2")
        .describe("B2 = (I_z - N_rdot)(m - Y_vdot) (Eq. 15)"),
    V::real(303, "tf_B1", |p| p.hull.transfer_function().b1)
        .calculated_parameter()
        .unit("kg2.m2/s")
        .describe("B1 = -Y_v (I_z - N_rdot) - N_r (m - Y_vdot) (Eq. 15)"),
    V::real(304, "tf_B0", |p| p.hull.transfer_function().b0)
        .calculated_parameter()
        .unit("kg2.m2/s2")
        .describe("B0 = N_v (m U - Y_r) + Y_v N_r (Eq. 15)"),
    V::real(305, "nomoto_K", |p| p.hull.nomoto().gain)
        .calculated_parameter()
        .unit("1/s")
        .describe("Nomoto gain K = A0 / B0 of psi/delta = K / (s (T s + 1))"),
    V::real(306, "nomoto_T", |p| p.hull.nomoto().time_constant)
        .calculated_parameter()
        .unit("s")
        .describe("Nomoto time constant T = T1 + T2 - T3 from the poles and the zero of Eq. 13"),
];

static UNITS: &[Unit] = &[
    si::ONE,
    si::N,
    si::N_M,
    si::KG_PER_M3,
    Unit::new("kg/m", 1, -1, 0, 0),
    Unit::new("N.m/m", 1, 1, -2, 0),
    Unit::new("kg2.m2/(s2.rad)", 2, 2, -2, -1),
    Unit::new("kg2.m2/(s3.rad)", 2, 2, -3, -1),
    Unit::new("kg2.m2", 2, 2, 0, 0),
    Unit::new("kg2.m2/s", 2, 2, -1, 0),
    Unit::new("kg2.m2/s2", 2, 2, -2, 0),
    si::ONE_PER_S,
    si::RAD,
    si::RAD_PER_S,
    si::M_PER_S,
    si::KG,
    si::KG_M2,
    si::N_S_PER_M,
    si::N_S,
    si::N_M_S,
    si::N_PER_RAD,
    si::N_M_PER_RAD,
    si::M,
    si::S,
];

impl Model for Plant {
    const MODEL_IDENTIFIER: &'static str = "AuvHeadingPlant";
    const GUID: &'static str = include!(concat!(env!("OUT_DIR"), "/guid.rs"));
    const DESCRIPTION: &'static str =
        "AUV heading subsystem (sway-yaw dynamics, rudder servo, heading sensor, sea-state waves and current) after \
         'Multi-strategy fusion based on sea state codes for AUV motion control', Eq. 11-15";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const STATE_VERSION: u16 = 6;
    const VARIABLES: &'static [Variable<Self>] = VARIABLES;
    const UNITS: &'static [Unit] = UNITS;
    const ARRAYS: &'static [ArrayVariable] = ARRAYS;
    const INSTANTIATION_TOKEN: &'static str =
        include!(concat!(env!("OUT_DIR"), "/instantiation_token.rs"));
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    fn new() -> Self {
        Plant::default()
    }

    fn initialize(&mut self, _start_time: f64, _log: &mut Logger) -> Result<(), String> {
        Plant::initialize(self)
    }

    fn do_step(&mut self, step: &Step, _log: &mut Logger) -> Result<StepOutcome, StepError> {
        self.advance(step.elapsed_ns, step.size_ns)
            .map_err(StepError::Failed)?;
        Ok(StepOutcome::Continue)
    }

    fn save_state(&self, out: &mut StateWriter) {
        Persist::save(self, out);
    }

    fn load_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        Persist::load(self, input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn variable_table_is_consistent() {
        fmi2_description::check_table::<Plant>().unwrap();
    }

    #[test]
    fn checked_in_model_description_matches_the_generator() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription");
        fmi2_description::check_generated_files::<Plant>(&dir).unwrap();
    }

    /// A blob of the previous model state version (the layout before
    /// [`Persist`]) is refused with the frame's version message.
    #[test]
    fn a_previous_state_version_is_refused() {
        fmi2_testkit::persist::previous_state_version_is_refused::<Plant>(
            "model state version 5 does not match this FMU's version 6",
        );
    }
}
