//! FMI adapter: the variable table of `AuvHeadingController` and its [`Model`] impl.

use crate::controller::Controller;
use crate::fractional::FractionalMethod;
use crate::supervisor::strategy_name;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{
    si, ArrayVariable, DisplayUnit, EnumerationItem, EnumerationType, Unit, Variable,
};
use fmi2::{Logger, Model, Step, StepError, StepOutcome};

type V = Variable<Controller>;

/// A row of the strategy-per-code schedule.
macro_rules! schedule_row {
    ($vr:literal, $name:literal, $code:literal) => {
        V::integer($vr, $name, |c| c.params.switching.schedule[$code])
            .parameter_integer(|c, x| c.params.switching.schedule[$code] = x)
            .enumeration(&STRATEGY)
            .range(1.0, 3.0)
            .describe(concat!(
                "Strategy the fusion prefers at sea-state code ",
                $code,
                " (1 PID, 2 ADRC, 3 FOADRC)"
            ))
    };
}

const fn item(name: &'static str, value: i32, description: &'static str) -> EnumerationItem {
    EnumerationItem {
        name,
        value,
        description,
    }
}

static STRATEGY: EnumerationType = EnumerationType {
    name: "Strategy",
    description: "Heading-control strategy",
    items: &[
        item(
            "fusion",
            0,
            "Automatic, hysteresis-switched fusion of the three laws",
        ),
        item("PID", 1, "PID (Eq. 16)"),
        item(
            "ADRC",
            2,
            "Active disturbance rejection control (Eq. 17-19)",
        ),
        item("FOADRC", 3, "Fractional-order ADRC (Eq. 20-23)"),
    ],
};

static FRACTIONAL_METHOD: EnumerationType = EnumerationType {
    name: "FractionalMethod",
    description: "Discretisation of FOADRC's fractional operators",
    items: &[
        item("grunwald_letnikov", 0, "Grunwald-Letnikov sum (Eq. 21-23)"),
        item("oustaloup", 1, "Oustaloup recursive approximation (N = 9)"),
    ],
};

/// The strategy-per-code schedule, one array in FMI 3.0.
static ARRAYS: &[ArrayVariable] = &[ArrayVariable {
    name: "schedule_per_code",
    description: "Strategy the fusion prefers at sea-state codes 0..9",
    first_value_reference: 160,
    len: 10,
}];

/// The interface of the controller FMU. Value references are stable: append
/// new variables with new references, never renumber.
static VARIABLES: &[V] = &[
    // Inputs
    V::real(0, "heading_reference", |c| c.inputs.heading_reference)
        .input_real(|c, x| c.inputs.heading_reference = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Desired heading psi_d (any angle; the error is the smallest signed angle)"),
    V::real(1, "heading_measured", |c| c.inputs.heading)
        .input_real(|c, x| c.inputs.heading = x)
        .unit("rad")
        .display_unit("deg")
        .describe("Measured heading psi (wrapped or unwrapped)"),
    V::integer(2, "sea_state", |c| c.inputs.sea_state)
        .input_integer(|c, x| c.inputs.sea_state = x)
        .range(-1.0, 9.0)
        .clamp()
        .describe("WMO sea-state code 0..9, or -1 when unknown (then estimated)"),
    V::real(6, "wave_height", |c| c.inputs.wave_height)
        .input_real(|c, x| c.inputs.wave_height = x)
        .unit("m")
        .describe("Measured significant wave height for the sea-state estimate; negative = not available"),
    // Outputs
    V::real(3, "rudder_command", |c| c.outputs.rudder_command)
        .unit("rad")
        .display_unit("deg")
        .describe("Commanded rudder angle, saturated to rudder_limit"),
    V::integer(4, "active_strategy", |c| c.outputs.active_strategy)
        .enumeration(&STRATEGY)
        .describe("Strategy driving the rudder: 1 PID, 2 ADRC, 3 FOADRC"),
    V::real(5, "heading_error", |c| c.outputs.heading_error)
        .unit("rad")
        .display_unit("deg")
        .describe("Smallest signed heading error ssa(psi_d - psi) at the last sample"),
    V::real(7, "cost_pid", |c| c.outputs.costs[0])
        .unit("deg2")
        .describe("Switching objective J of PID (Eq. 26) on its shadow loop; 0 unless strategy = 0"),
    V::real(8, "cost_adrc", |c| c.outputs.costs[1])
        .unit("deg2")
        .describe("Switching objective J of ADRC (Eq. 26) on its shadow loop; 0 unless strategy = 0"),
    V::real(9, "cost_foadrc", |c| c.outputs.costs[2])
        .unit("deg2")
        .describe("Switching objective J of FOADRC (Eq. 26) on its shadow loop; 0 unless strategy = 0"),
    V::real(10, "disturbance_estimate", |c| c.outputs.disturbance_estimate)
        .unit("rad/s2")
        .display_unit("deg/s2")
        .describe("ESO extended state z3: with eso_model_assisted the yaw acceleration the nominal model does not explain (psi'' = z3 + f0 + b0 delta), else the total disturbance (psi'' = z3 + b0 delta)"),
    V::integer(11, "sea_state_used", |c| c.outputs.sea_state_used)
        .describe("Sea-state code in force: the input, or the estimate when the input is -1 (-1 until the estimator has one)"),
    V::integer(12, "switch_count", |c| c.outputs.switch_count)
        .describe("Number of strategy switches since the start"),
    V::real(13, "estimated_wave_height", |c| c.outputs.estimated_wave_height)
        .unit("m")
        .describe("Significant wave height behind the sea-state estimate"),
    // Strategy and timing
    V::integer(100, "strategy", |c| c.params.strategy)
        .parameter_integer(|c, x| c.params.strategy = x)
        .enumeration(&STRATEGY)
        .range(0.0, 3.0)
        .describe("0 fusion (automatic, hysteresis-switched), 1 PID, 2 ADRC, 3 FOADRC"),
    V::real(101, "sample_period", |c| c.params.laws.h)
        .parameter_real(|c, x| c.params.laws.h = x)
        .unit("s")
        .range(1e-4, 1.0)
        .describe("Internal sample period h; communication steps must be whole multiples of it"),
    // PID (Eq. 16)
    V::real(102, "pid_kp", |c| c.params.laws.pid.kp)
        .parameter_real(|c, x| c.params.laws.pid.kp = x)
        .tunable()
        .unit("1")
        .describe("PID proportional gain K_p (Eq. 16), rad of rudder per rad of error"),
    V::real(103, "pid_ki", |c| c.params.laws.pid.ki)
        .parameter_real(|c, x| c.params.laws.pid.ki = x)
        .tunable()
        .unit("1/s")
        .describe("PID integral gain K_i (Eq. 16); integrates only inside pid_integral_gate while the vehicle holds its heading, not while the error is closing or the rudder saturates"),
    V::real(104, "pid_kd", |c| c.params.laws.pid.kd)
        .parameter_real(|c, x| c.params.laws.pid.kd = x)
        .tunable()
        .unit("s")
        .describe("PID derivative gain K_d (Eq. 16), applied to the filtered measured heading rate"),
    V::real(105, "pid_integral_gate", |c| c.params.laws.pid.integral_gate)
        .parameter_real(|c, x| c.params.laws.pid.integral_gate = x)
        .tunable()
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("The PID integrates only while |error| is below this gate (anti-windup)"),
    V::real(106, "rudder_limit", |c| c.params.laws.pid.rudder_limit)
        .parameter_real(|c, x| c.params.laws.pid.rudder_limit = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Largest rudder command (also the saturation of the internal servo model)"),
    V::real(107, "rate_filter_frequency", |c| c.params.laws.rate_filter_frequency)
        .parameter_real(|c, x| c.params.laws.rate_filter_frequency = x)
        .unit("rad/s")
        .min(1e-6)
        .describe("Natural frequency of the 2nd-order filter that estimates the heading rate for PID"),
    V::real(108, "rate_filter_damping", |c| c.params.laws.rate_filter_damping)
        .parameter_real(|c, x| c.params.laws.rate_filter_damping = x)
        .unit("1")
        .min(1e-6)
        .describe("Damping ratio of the heading-rate filter"),
    // ESO (Eq. 17)
    V::real(110, "eso_b0", |c| c.params.laws.b0)
        .parameter_real(|c, x| c.params.laws.b0 = x)
        .unit("1/s2")
        .min(1e-9)
        .describe("ESO input gain b0, (deg/s^2) per deg of rudder (default N_delta / (I_z - N_rdot) of the default plant; the paper's 0.01 makes the loop fail)"),
    V::boolean(111, "eso_nonlinear", |c| c.params.eso.nonlinear)
        .parameter_boolean(|c, on| c.params.eso.nonlinear = on)
        .describe("Use the paper's nonlinear ESO (beta1..3 with fal) instead of the linear bandwidth ESO"),
    V::boolean(193, "eso_model_assisted", |c| c.params.laws.model_assisted_eso)
        .parameter_boolean(|c, on| c.params.laws.model_assisted_eso = on)
        .describe("Give the ESO the nominal model's yaw acceleration a21 v + a22 r (model_a21, model_a22, with the sway velocity observed), so z3 carries only what the model does not explain; false: the plain ESO of Eq. 17"),
    V::real(112, "eso_bandwidth", |c| c.params.eso.bandwidth)
        .parameter_real(|c, x| c.params.eso.bandwidth = x)
        .unit("rad/s")
        .min(1e-6)
        .describe("Linear ESO bandwidth w0 (beta = 3 w0, 3 w0^2, w0^3; default 4 rad/s)"),
    V::real(113, "eso_beta1", |c| c.params.eso.beta[0])
        .parameter_real(|c, x| c.params.eso.beta[0] = x)
        .unit("1/s")
        .describe("Nonlinear ESO gain beta1 (paper: 100)"),
    V::real(114, "eso_beta2", |c| c.params.eso.beta[1])
        .parameter_real(|c, x| c.params.eso.beta[1] = x)
        .unit("1/s2")
        .describe("Nonlinear ESO gain beta2 (paper: 300)"),
    V::real(115, "eso_beta3", |c| c.params.eso.beta[2])
        .parameter_real(|c, x| c.params.eso.beta[2] = x)
        .unit("1/s3")
        .describe("Nonlinear ESO gain beta3 (paper: 500)"),
    V::real(116, "eso_epsilon", |c| c.params.si.eso_epsilon)
        .parameter_real(|c, x| c.params.si.eso_epsilon = x)
        .unit("rad")
        .display_unit("deg")
        .min(1e-12)
        .describe("Linear zone of the nonlinear ESO's fal (paper: 0.0025 deg)"),
    // ADRC (Eq. 17-19)
    V::real(120, "adrc_td_acceleration", |c| c.params.si.adrc_td_acceleration)
        .parameter_real(|c, x| c.params.si.adrc_td_acceleration = x)
        .unit("rad/s2")
        .display_unit("deg/s2")
        .min(1e-9)
        .describe("ADRC tracking-differentiator acceleration r (default 0.27 deg/s^2: the paper's 10 s response; the paper's r = 5 is in deg/s^2)"),
    V::real(121, "adrc_k1", |c| c.params.laws.adrc.nlsef.k1)
        .parameter_real(|c, x| c.params.laws.adrc.nlsef.k1 = x)
        .unit("1")
        .describe("NLSEF gain k1 on fal(e1, alpha1, eps), deg of rudder (default 1.316 / b0: with k2, both small-signal poles at -1 rad/s)"),
    V::real(122, "adrc_k2", |c| c.params.laws.adrc.nlsef.k2)
        .parameter_real(|c, x| c.params.laws.adrc.nlsef.k2 = x)
        .unit("1")
        .describe("NLSEF gain k2 on fal(e2, alpha2, eps), deg of rudder (default 1.155 / b0)"),
    V::real(123, "adrc_alpha1", |c| c.params.laws.adrc.nlsef.alpha1)
        .parameter_real(|c, x| c.params.laws.adrc.nlsef.alpha1 = x)
        .unit("1")
        .range(1e-6, 1.0)
        .describe("NLSEF exponent alpha1 (0 < alpha1 < 1; paper 0.75)"),
    V::real(124, "adrc_alpha2", |c| c.params.laws.adrc.nlsef.alpha2)
        .parameter_real(|c, x| c.params.laws.adrc.nlsef.alpha2 = x)
        .unit("1")
        .min(1.0)
        .describe("NLSEF exponent alpha2 (alpha2 > 1; paper 1.5)"),
    V::real(125, "adrc_epsilon", |c| c.params.si.adrc_epsilon)
        .parameter_real(|c, x| c.params.si.adrc_epsilon = x)
        .unit("rad")
        .display_unit("deg")
        .min(1e-12)
        .describe("NLSEF linear zone eps (default 3 deg; the paper's 0.0025 deg leaves no small-signal damping)"),
    V::boolean(126, "feed_forward", |c| c.params.laws.adrc.feed_forward)
        .parameter_boolean(|c, on| {
            c.params.laws.adrc.feed_forward = on;
            c.params.laws.foadrc.feed_forward = on;
        })
        .describe("Add the TD acceleration v2_dot / b0 in ADRC and FOADRC (false: the paper's u = u0 - z3 / b0)"),
    // FOADRC (Eq. 20-24)
    V::real(130, "foadrc_td_acceleration", |c| c.params.si.foadrc_td_acceleration)
        .parameter_real(|c, x| c.params.si.foadrc_td_acceleration = x)
        .unit("rad/s2")
        .display_unit("deg/s2")
        .min(1e-9)
        .describe("FOADRC tracking-differentiator acceleration r (0.6 deg/s^2: about 6 s response)"),
    V::real(131, "foadrc_kfp", |c| c.params.laws.foadrc.kfp)
        .parameter_real(|c, x| c.params.laws.foadrc.kfp = x)
        .unit("1")
        .describe("FOADRC proportional gain K_fp on e1, deg per deg (default 6 / b0)"),
    V::real(132, "foadrc_kfi", |c| c.params.laws.foadrc.kfi)
        .parameter_real(|c, x| c.params.laws.foadrc.kfi = x)
        .unit("1")
        .describe("FOADRC gain K_fi on D^-lambda e1 (default 0.5 / b0)"),
    V::real(133, "foadrc_kfd", |c| c.params.laws.foadrc.kfd)
        .parameter_real(|c, x| c.params.laws.foadrc.kfd = x)
        .unit("1")
        .describe("FOADRC gain K_fd on D^mu e2 (default 2.5 / b0)"),
    V::real(134, "foadrc_lambda", |c| c.params.laws.foadrc.lambda)
        .parameter_real(|c, x| c.params.laws.foadrc.lambda = x)
        .unit("1")
        .range(0.0, 1.0)
        .describe("Order lambda of the fractional integral D^-lambda"),
    V::real(135, "foadrc_mu", |c| c.params.laws.foadrc.mu)
        .parameter_real(|c, x| c.params.laws.foadrc.mu = x)
        .unit("1")
        .range(0.0, 1.0)
        .describe("Order mu of the fractional derivative D^mu"),
    V::real(138, "foadrc_rate_band", |c| c.params.si.foadrc_rate_band)
        .parameter_real(|c, x| c.params.si.foadrc_rate_band = x)
        .unit("rad/s")
        .display_unit("deg/s")
        .min(1e-9)
        .describe("Rate error up to which FOADRC's D^mu term is linear (beyond it the error grows with foadrc_rate_exponent)"),
    V::real(139, "foadrc_rate_exponent", |c| c.params.laws.foadrc.rate_exponent)
        .parameter_real(|c, x| c.params.laws.foadrc.rate_exponent = x)
        .unit("1")
        .range(1.0, 5.0)
        .describe("Exponent of FOADRC's rate error beyond foadrc_rate_band (1: the linear law of Eq. 20 throughout)"),
    V::integer(136, "foadrc_memory", |c| c.params.laws.foadrc.memory as i32)
        .parameter_integer(|c, x| c.params.laws.foadrc.memory = x as usize)
        .range(1.0, 100000.0)
        .describe("Grunwald-Letnikov memory L in samples (ring buffer allocated at initialization)"),
    V::integer(137, "fractional_method", |c| c.params.laws.foadrc.method.code())
        .parameter_integer(|c, x| {
            c.params.laws.foadrc.method = FractionalMethod::from_code(x).unwrap_or(FractionalMethod::GrunwaldLetnikov)
        })
        .enumeration(&FRACTIONAL_METHOD)
        .range(0.0, 1.0)
        .describe("Fractional operators: 0 Grunwald-Letnikov (Eq. 21-23), 1 Oustaloup recursive approximation (N = 9)"),
    // Internal servo model (feeds the ESO with the rudder actually applied)
    V::real(140, "actuator_time_constant", |c| c.params.laws.actuator.time_constant)
        .parameter_real(|c, x| c.params.laws.actuator.time_constant = x)
        .unit("s")
        .min(1e-6)
        .describe("Lag of the controller's rudder-servo model"),
    V::real(141, "actuator_rate_limit", |c| c.params.si.actuator_rate_limit)
        .parameter_real(|c, x| c.params.si.actuator_rate_limit = x)
        .unit("rad/s")
        .display_unit("deg/s")
        .min(1e-9)
        .describe("Rate limit of the controller's rudder-servo model"),
    // Fusion: shadow-loop model, Eq. 26 and hysteresis switching
    V::real(150, "model_a11", |c| c.params.laws.model.a11)
        .parameter_real(|c, x| c.params.laws.model.a11 = x)
        .unit("1/s")
        .describe("Nominal Eq. 12 model of the shadow loops and the disturbance index: Y_v / (m - Y_vdot)"),
    V::real(151, "model_a12", |c| c.params.laws.model.a12)
        .parameter_real(|c, x| c.params.laws.model.a12 = x)
        .unit("m/rad")
        .describe("Nominal model: (Y_r - m U) / (m - Y_vdot), (m/s^2) per (rad/s)"),
    V::real(147, "model_a21", |c| c.params.laws.model.a21)
        .parameter_real(|c, x| c.params.laws.model.a21 = x)
        .unit("rad/m")
        .describe("Nominal model: N_v / (I_z - N_rdot), (rad/s^2) per (m/s)"),
    V::real(148, "model_a22", |c| c.params.laws.model.a22)
        .parameter_real(|c, x| c.params.laws.model.a22 = x)
        .unit("1/s")
        .describe("Nominal model: N_r / (I_z - N_rdot)"),
    V::real(149, "model_b1", |c| c.params.laws.model.b1)
        .parameter_real(|c, x| c.params.laws.model.b1 = x)
        .unit("m/(s2.rad)")
        .describe("Nominal model: Y_delta / (m - Y_vdot)"),
    V::real(146, "model_b2", |c| c.params.laws.model.b2)
        .parameter_real(|c, x| c.params.laws.model.b2 = x)
        .unit("1/s2")
        .describe("Nominal model: N_delta / (I_z - N_rdot)"),
    V::real(152, "cost_alpha", |c| c.params.cost.alpha)
        .parameter_real(|c, x| c.params.cost.alpha = x)
        .unit("1")
        .min(0.0)
        .describe("alpha of Eq. 26 (weight of the current squared error)"),
    V::real(153, "cost_beta", |c| c.params.cost.beta)
        .parameter_real(|c, x| c.params.cost.beta = x)
        .unit("1")
        .min(0.0)
        .describe("beta of Eq. 26 (weight of the discounted window); default 1 - exp(-tau) makes J a mean square"),
    V::real(154, "cost_tau", |c| c.params.cost.tau)
        .parameter_real(|c, x| c.params.cost.tau = x)
        .unit("1")
        .min(0.0)
        .describe("Forgetting factor tau of Eq. 26, per sample"),
    V::integer(155, "cost_window", |c| c.params.cost_window as i32)
        .parameter_integer(|c, x| c.params.cost_window = x as usize)
        .range(1.0, 100000.0)
        .describe("Window length l of Eq. 26, samples"),
    V::real(156, "switch_hysteresis", |c| c.params.switching.hysteresis)
        .parameter_real(|c, x| c.params.switching.hysteresis = x)
        .tunable()
        .unit("deg2")
        .min(0.0)
        .describe("Hysteresis constant rho: switch from p to q only when J_p >= J_q + rho"),
    V::real(157, "dwell_time", |c| c.params.switching.dwell_time)
        .parameter_real(|c, x| c.params.switching.dwell_time = x)
        .tunable()
        .unit("s")
        .min(0.0)
        .describe("Shortest time between two switches"),
    V::real(158, "schedule_bias", |c| c.params.switching.schedule_bias)
        .parameter_real(|c, x| c.params.switching.schedule_bias = x)
        .tunable()
        .unit("deg2")
        .min(0.0)
        .describe("Cost added to every strategy that the sea-state schedule does not prefer"),
    V::real(159, "transfer_time", |c| c.params.switching.transfer_time)
        .parameter_real(|c, x| c.params.switching.transfer_time = x)
        .unit("s")
        .min(1e-6)
        .describe("Time constant of the bumpless-transfer offset after a switch"),
    V::real(171, "switch_agreement", |c| c.params.si.switch_agreement)
        .parameter_real(|c, x| c.params.si.switch_agreement = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Largest difference between the rudder sent and the new law's command at the moment of a switch (the switch waits for it)"),
    schedule_row!(160, "schedule_code_0", 0),
    schedule_row!(161, "schedule_code_1", 1),
    schedule_row!(162, "schedule_code_2", 2),
    schedule_row!(163, "schedule_code_3", 3),
    schedule_row!(164, "schedule_code_4", 4),
    schedule_row!(165, "schedule_code_5", 5),
    schedule_row!(166, "schedule_code_6", 6),
    schedule_row!(167, "schedule_code_7", 7),
    schedule_row!(168, "schedule_code_8", 8),
    schedule_row!(169, "schedule_code_9", 9),
    V::integer(170, "schedule_undecided", |c| c.params.switching.undecided)
        .parameter_integer(|c, x| c.params.switching.undecided = x)
        .enumeration(&STRATEGY)
        .range(1.0, 3.0)
        .describe("Strategy the fusion runs while the sea state is unknown and its estimate cannot yet decide (1 PID, 2 ADRC, 3 FOADRC)"),
    // Sea-state estimation (sea_state = -1)
    V::real(180, "estimator_disturbance_per_hs", |c| c.params.si.disturbance_per_hs)
        .parameter_real(|c, x| c.params.si.disturbance_per_hs = x)
        .unit("rad/(s2.m)")
        .min(1e-12)
        .describe("RMS wave yaw acceleration per metre of Hs (default 0.89 wave_gain / (I_z - N_rdot) of the default plant, as measured through the model-assisted ESO)"),
    V::real(181, "estimator_averaging_time", |c| c.params.estimator.averaging_time)
        .parameter_real(|c, x| c.params.estimator.averaging_time = x)
        .unit("s")
        .min(1e-3)
        .describe("Shortest record that gives an estimate, and time constant of the recent average that detects a sea change"),
    V::real(185, "estimator_record_time", |c| c.params.estimator.record_time)
        .parameter_real(|c, x| c.params.estimator.record_time = x)
        .unit("s")
        .min(1e-3)
        .describe("Longest record of the disturbance index; older data are forgotten exponentially"),
    V::real(186, "estimator_correlation_time", |c| c.params.estimator.correlation_time)
        .parameter_real(|c, x| c.params.estimator.correlation_time = x)
        .unit("s")
        .min(0.0)
        .describe("Integral correlation time of the squared index: a record of T s scatters by 0.5 sqrt(correlation_time / T) in log Hs (14 s for the default waves)"),
    V::real(187, "estimator_confidence", |c| c.params.estimator.confidence)
        .parameter_real(|c, x| c.params.estimator.confidence = x)
        .unit("1")
        .min(0.0)
        .describe("Half-width of the estimated code interval in scatters; the fusion acts once every code in it schedules one strategy"),
    V::real(188, "estimator_change_ratio", |c| c.params.estimator.change_ratio)
        .parameter_real(|c, x| c.params.estimator.change_ratio = x)
        .unit("1")
        .min(1.0)
        .describe("Ratio of the recent (estimator_averaging_time) to the recorded Hs, either way, that marks a sea change and restarts the record"),
    V::real(183, "estimator_hold_time", |c| c.params.estimator.hold_time)
        .parameter_real(|c, x| c.params.estimator.hold_time = x)
        .unit("s")
        .min(0.0)
        .describe("How long a sea change, or a measured wave height's new code, must persist before it counts"),
    // When the vehicle holds its heading (the fusion switches only then)
    V::real(190, "manoeuvre_filter_time", |c| c.params.manoeuvre.filter_time)
        .parameter_real(|c, x| c.params.manoeuvre.filter_time = x)
        .unit("s")
        .min(1e-3)
        .describe("Time constant of each of the two low-pass stages that remove the wave band from the heading error and yaw rate"),
    V::real(191, "manoeuvre_error_band", |c| c.params.si.manoeuvre_error_band)
        .parameter_real(|c, x| c.params.si.manoeuvre_error_band = x)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("Largest low-frequency heading error at which the vehicle counts as holding its heading"),
    V::real(192, "manoeuvre_rate_band", |c| c.params.si.manoeuvre_rate_band)
        .parameter_real(|c, x| c.params.si.manoeuvre_rate_band = x)
        .unit("rad/s")
        .display_unit("deg/s")
        .min(0.0)
        .describe("Largest low-frequency yaw rate at which the vehicle counts as holding its heading"),
];

static UNITS: &[Unit] = &[
    si::RAD,
    si::RAD_PER_S,
    Unit::new("rad/s2", 0, 0, -2, 1).with_display(&[DEG_PER_S2]),
    Unit::new("rad/(s2.m)", 0, -1, -2, 1),
    si::ONE_PER_S,
    Unit::new("1/s2", 0, 0, -2, 0),
    Unit::new("1/s3", 0, 0, -3, 0),
    si::S,
    si::M,
    si::ONE,
    Unit::new("deg2", 0, 0, 0, 2),
    Unit::new("m/rad", 0, 1, 0, -1),
    Unit::new("rad/m", 0, -1, 0, 1),
    Unit::new("m/(s2.rad)", 0, 1, -2, -1),
];

const DEG_PER_S2: DisplayUnit = DisplayUnit {
    name: "deg/s2",
    factor: 180.0 / std::f64::consts::PI,
    offset: 0.0,
};

impl Model for Controller {
    const MODEL_IDENTIFIER: &'static str = "AuvHeadingController";
    const GUID: &'static str = include!(concat!(env!("OUT_DIR"), "/guid.rs"));
    const DESCRIPTION: &'static str =
        "Multi-strategy AUV heading controller: PID (Eq. 16), ADRC (Eq. 17-19), fractional-order \
         ADRC (Eq. 20-24) and their hysteresis-switched fusion by sea-state code (Eq. 25-26)";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const STATE_VERSION: u16 = 5;
    const VARIABLES: &'static [Variable<Self>] = VARIABLES;
    const UNITS: &'static [Unit] = UNITS;
    const ARRAYS: &'static [ArrayVariable] = ARRAYS;
    const INSTANTIATION_TOKEN: &'static str =
        include!(concat!(env!("OUT_DIR"), "/instantiation_token.rs"));
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    fn new() -> Self {
        Controller::default()
    }

    fn initialize(&mut self, _start_time: f64, _log: &mut Logger) -> Result<(), String> {
        Controller::initialize(self)
    }

    fn do_step(&mut self, step: &Step, log: &mut Logger) -> Result<StepOutcome, StepError> {
        let Some(samples) = self.samples_in(step.size_ns) else {
            return Err(StepError::Rejected(format!(
                "communicationStepSize = {} s is not a whole number of sample_period = {} s",
                step.size, self.params.laws.h
            )));
        };
        for k in 0..samples {
            if let Some(switch) = self.sample() {
                let [pid, adrc, foadrc] = self.outputs.costs;
                log.event(format_args!(
                    "t = {:.2} s: strategy switch {} -> {} (J_PID = {pid:.4}, J_ADRC = {adrc:.4}, \
                     J_FOADRC = {foadrc:.4} deg^2, sea state {})",
                    step.time + (k + 1) as f64 * self.params.laws.h,
                    strategy_name(switch.from),
                    strategy_name(switch.to),
                    self.outputs.sea_state_used
                ));
            }
        }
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
        fmi2_description::check_table::<Controller>().unwrap();
    }

    #[test]
    fn checked_in_model_description_matches_the_generator() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription");
        fmi2_description::check_generated_files::<Controller>(&dir).unwrap();
    }

    /// A blob of the previous model state version (the flat f64 layout) is
    /// refused with the frame's version message.
    #[test]
    fn a_previous_state_version_is_refused() {
        fmi2_testkit::persist::previous_state_version_is_refused::<Controller>(
            "model state version 4 does not match this FMU's version 5",
        );
    }
}
