<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="AuvHeadingController" instantiationToken="{bfb09108-970c-133b-eaf0-723ecba8984e}" description="Multi-strategy AUV heading controller: PID (Eq. 16), ADRC (Eq. 17-19), fractional-order ADRC (Eq. 20-24) and their hysteresis-switched fusion by sea-state code (Eq. 25-26)" version="0.1.0" generationTool="fmi2-rs 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="AuvHeadingController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad/(s2.m)">
      <BaseUnit m="-1" s="-2" rad="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="1/s3">
      <BaseUnit s="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="deg2">
      <BaseUnit rad="2"/>
    </Unit>
    <Unit name="m/rad">
      <BaseUnit m="1" rad="-1"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
    </Unit>
    <Unit name="m/(s2.rad)">
      <BaseUnit m="1" s="-2" rad="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Strategy" description="Heading-control strategy">
      <Item name="fusion" value="0" description="Automatic, hysteresis-switched fusion of the three laws"/>
      <Item name="PID" value="1" description="PID (Eq. 16)"/>
      <Item name="ADRC" value="2" description="Active disturbance rejection control (Eq. 17-19)"/>
      <Item name="FOADRC" value="3" description="Fractional-order ADRC (Eq. 20-23)"/>
    </EnumerationType>
    <EnumerationType name="FractionalMethod" description="Discretisation of FOADRC's fractional operators">
      <Item name="grunwald_letnikov" value="0" description="Grunwald-Letnikov sum (Eq. 21-23)"/>
      <Item name="oustaloup" value="1" description="Oustaloup recursive approximation (N = 9)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Discrete events such as a strategy switch or a clamped input"/>
    <Category name="logStatusWarning" description="Messages returned with fmi2Warning"/>
    <Category name="logStatusError" description="Messages returned with fmi2Error or fmi2Fatal (always logged)"/>
    <Category name="logAll" description="Every message, including a trace of each FMI call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="36" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="65535" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="heading_reference" valueReference="0" description="Desired heading psi_d (any angle; the error is the smallest signed angle)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="heading_measured" valueReference="1" description="Measured heading psi (wrapped or unwrapped)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Int32 name="sea_state" valueReference="2" description="WMO sea-state code 0..9, or -1 when unknown (then estimated)" causality="input" variability="discrete" min="-1" max="9" start="0"/>
    <Float64 name="wave_height" valueReference="6" description="Measured significant wave height for the sea-state estimate; negative = not available" causality="input" variability="continuous" unit="m" start="-1"/>
    <Float64 name="rudder_command" valueReference="3" description="Commanded rudder angle, saturated to rudder_limit" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Enumeration name="active_strategy" valueReference="4" description="Strategy driving the rudder: 1 PID, 2 ADRC, 3 FOADRC" causality="output" variability="discrete" initial="calculated" declaredType="Strategy"/>
    <Float64 name="heading_error" valueReference="5" description="Smallest signed heading error ssa(psi_d - psi) at the last sample" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="cost_pid" valueReference="7" description="Switching objective J of PID (Eq. 26) on its shadow loop; 0 unless strategy = 0" causality="output" variability="continuous" initial="calculated" unit="deg2"/>
    <Float64 name="cost_adrc" valueReference="8" description="Switching objective J of ADRC (Eq. 26) on its shadow loop; 0 unless strategy = 0" causality="output" variability="continuous" initial="calculated" unit="deg2"/>
    <Float64 name="cost_foadrc" valueReference="9" description="Switching objective J of FOADRC (Eq. 26) on its shadow loop; 0 unless strategy = 0" causality="output" variability="continuous" initial="calculated" unit="deg2"/>
    <Float64 name="disturbance_estimate" valueReference="10" description="ESO extended state z3: with eso_model_assisted the yaw acceleration the nominal model does not explain (psi'' = z3 + f0 + b0 delta), else the total disturbance (psi'' = z3 + b0 delta)" causality="output" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2"/>
    <Int32 name="sea_state_used" valueReference="11" description="Sea-state code in force: the input, or the estimate when the input is -1 (-1 until the estimator has one)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="switch_count" valueReference="12" description="Number of strategy switches since the start" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="estimated_wave_height" valueReference="13" description="Significant wave height behind the sea-state estimate" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Enumeration name="strategy" valueReference="100" description="0 fusion (automatic, hysteresis-switched), 1 PID, 2 ADRC, 3 FOADRC" causality="parameter" variability="fixed" declaredType="Strategy" min="0" max="3" start="0"/>
    <Float64 name="sample_period" valueReference="101" description="Internal sample period h; communication steps must be whole multiples of it" causality="parameter" variability="fixed" unit="s" min="0.0001" max="1" start="0.01"/>
    <Float64 name="pid_kp" valueReference="102" description="PID proportional gain K_p (Eq. 16), rad of rudder per rad of error" causality="parameter" variability="tunable" unit="1" start="0.6"/>
    <Float64 name="pid_ki" valueReference="103" description="PID integral gain K_i (Eq. 16); integrates only inside pid_integral_gate while the vehicle holds its heading, not while the error is closing or the rudder saturates" causality="parameter" variability="tunable" unit="1/s" start="0.2"/>
    <Float64 name="pid_kd" valueReference="104" description="PID derivative gain K_d (Eq. 16), applied to the filtered measured heading rate" causality="parameter" variability="tunable" unit="s" start="1.8"/>
    <Float64 name="pid_integral_gate" valueReference="105" description="The PID integrates only while |error| is below this gate (anti-windup)" causality="parameter" variability="tunable" unit="rad" displayUnit="deg" min="0" start="0.05235987755982989"/>
    <Float64 name="rudder_limit" valueReference="106" description="Largest rudder command (also the saturation of the internal servo model)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.4363323129985824"/>
    <Float64 name="rate_filter_frequency" valueReference="107" description="Natural frequency of the 2nd-order filter that estimates the heading rate for PID" causality="parameter" variability="fixed" unit="rad/s" min="1e-6" start="15"/>
    <Float64 name="rate_filter_damping" valueReference="108" description="Damping ratio of the heading-rate filter" causality="parameter" variability="fixed" unit="1" min="1e-6" start="0.7"/>
    <Float64 name="eso_b0" valueReference="110" description="ESO input gain b0, (deg/s^2) per deg of rudder (default N_delta / (I_z - N_rdot) of the default plant; the paper's 0.01 makes the loop fail)" causality="parameter" variability="fixed" unit="1/s2" min="1e-9" start="0.27637130801687765"/>
    <Boolean name="eso_nonlinear" valueReference="111" description="Use the paper's nonlinear ESO (beta1..3 with fal) instead of the linear bandwidth ESO" causality="parameter" variability="fixed" start="false"/>
    <Boolean name="eso_model_assisted" valueReference="193" description="Give the ESO the nominal model's yaw acceleration a21 v + a22 r (model_a21, model_a22, with the sway velocity observed), so z3 carries only what the model does not explain; false: the plain ESO of Eq. 17" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="eso_bandwidth" valueReference="112" description="Linear ESO bandwidth w0 (beta = 3 w0, 3 w0^2, w0^3; default 4 rad/s)" causality="parameter" variability="fixed" unit="rad/s" min="1e-6" start="4"/>
    <Float64 name="eso_beta1" valueReference="113" description="Nonlinear ESO gain beta1 (paper: 100)" causality="parameter" variability="fixed" unit="1/s" start="100"/>
    <Float64 name="eso_beta2" valueReference="114" description="Nonlinear ESO gain beta2 (paper: 300)" causality="parameter" variability="fixed" unit="1/s2" start="300"/>
    <Float64 name="eso_beta3" valueReference="115" description="Nonlinear ESO gain beta3 (paper: 500)" causality="parameter" variability="fixed" unit="1/s3" start="500"/>
    <Float64 name="eso_epsilon" valueReference="116" description="Linear zone of the nonlinear ESO's fal (paper: 0.0025 deg)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="1e-12" start="4.363323129985824e-5"/>
    <Float64 name="adrc_td_acceleration" valueReference="120" description="ADRC tracking-differentiator acceleration r (default 0.27 deg/s^2: the paper's 10 s response; the paper's r = 5 is in deg/s^2)" causality="parameter" variability="fixed" unit="rad/s2" displayUnit="deg/s2" min="1e-9" start="0.00471238898038469"/>
    <Float64 name="adrc_k1" valueReference="121" description="NLSEF gain k1 on fal(e1, alpha1, eps), deg of rudder (default 1.316 / b0: with k2, both small-signal poles at -1 rad/s)" causality="parameter" variability="fixed" unit="1" start="4.761977726255583"/>
    <Float64 name="adrc_k2" valueReference="122" description="NLSEF gain k2 on fal(e2, alpha2, eps), deg of rudder (default 1.155 / b0)" causality="parameter" variability="fixed" unit="1" start="4.178076757189047"/>
    <Float64 name="adrc_alpha1" valueReference="123" description="NLSEF exponent alpha1 (0 &lt; alpha1 &lt; 1; paper 0.75)" causality="parameter" variability="fixed" unit="1" min="1e-6" max="1" start="0.75"/>
    <Float64 name="adrc_alpha2" valueReference="124" description="NLSEF exponent alpha2 (alpha2 &gt; 1; paper 1.5)" causality="parameter" variability="fixed" unit="1" min="1" start="1.5"/>
    <Float64 name="adrc_epsilon" valueReference="125" description="NLSEF linear zone eps (default 3 deg; the paper's 0.0025 deg leaves no small-signal damping)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="1e-12" start="0.05235987755982989"/>
    <Boolean name="feed_forward" valueReference="126" description="Add the TD acceleration v2_dot / b0 in ADRC and FOADRC (false: the paper's u = u0 - z3 / b0)" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="foadrc_td_acceleration" valueReference="130" description="FOADRC tracking-differentiator acceleration r (0.6 deg/s^2: about 6 s response)" causality="parameter" variability="fixed" unit="rad/s2" displayUnit="deg/s2" min="1e-9" start="0.010471975511965976"/>
    <Float64 name="foadrc_kfp" valueReference="131" description="FOADRC proportional gain K_fp on e1, deg per deg (default 6 / b0)" causality="parameter" variability="fixed" unit="1" start="21.709923664122137"/>
    <Float64 name="foadrc_kfi" valueReference="132" description="FOADRC gain K_fi on D^-lambda e1 (default 0.5 / b0)" causality="parameter" variability="fixed" unit="1" start="1.8091603053435115"/>
    <Float64 name="foadrc_kfd" valueReference="133" description="FOADRC gain K_fd on D^mu e2 (default 2.5 / b0)" causality="parameter" variability="fixed" unit="1" start="9.045801526717558"/>
    <Float64 name="foadrc_lambda" valueReference="134" description="Order lambda of the fractional integral D^-lambda" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0.5"/>
    <Float64 name="foadrc_mu" valueReference="135" description="Order mu of the fractional derivative D^mu" causality="parameter" variability="fixed" unit="1" min="0" max="1" start="0.3"/>
    <Float64 name="foadrc_rate_band" valueReference="138" description="Rate error up to which FOADRC's D^mu term is linear (beyond it the error grows with foadrc_rate_exponent)" causality="parameter" variability="fixed" unit="rad/s" displayUnit="deg/s" min="1e-9" start="0.017453292519943295"/>
    <Float64 name="foadrc_rate_exponent" valueReference="139" description="Exponent of FOADRC's rate error beyond foadrc_rate_band (1: the linear law of Eq. 20 throughout)" causality="parameter" variability="fixed" unit="1" min="1" max="5" start="2"/>
    <Int32 name="foadrc_memory" valueReference="136" description="Grunwald-Letnikov memory L in samples (ring buffer allocated at initialization)" causality="parameter" variability="fixed" min="1" max="100000" start="1000"/>
    <Enumeration name="fractional_method" valueReference="137" description="Fractional operators: 0 Grunwald-Letnikov (Eq. 21-23), 1 Oustaloup recursive approximation (N = 9)" causality="parameter" variability="fixed" declaredType="FractionalMethod" min="0" max="1" start="0"/>
    <Float64 name="actuator_time_constant" valueReference="140" description="Lag of the controller's rudder-servo model" causality="parameter" variability="fixed" unit="s" min="1e-6" start="0.1"/>
    <Float64 name="actuator_rate_limit" valueReference="141" description="Rate limit of the controller's rudder-servo model" causality="parameter" variability="fixed" unit="rad/s" displayUnit="deg/s" min="1e-9" start="0.5235987755982988"/>
    <Float64 name="model_a11" valueReference="150" description="Nominal Eq. 12 model of the shadow loops and the disturbance index: Y_v / (m - Y_vdot)" causality="parameter" variability="fixed" unit="1/s" start="-0.5864265319569515"/>
    <Float64 name="model_a12" valueReference="151" description="Nominal model: (Y_r - m U) / (m - Y_vdot), (m/s^2) per (rad/s)" causality="parameter" variability="fixed" unit="m/rad" start="-0.644629914342192"/>
    <Float64 name="model_a21" valueReference="147" description="Nominal model: N_v / (I_z - N_rdot), (rad/s^2) per (m/s)" causality="parameter" variability="fixed" unit="rad/m" start="-0.13170584689572032"/>
    <Float64 name="model_a22" valueReference="148" description="Nominal model: N_r / (I_z - N_rdot)" causality="parameter" variability="fixed" unit="1/s" start="-0.47679324894514763"/>
    <Float64 name="model_b1" valueReference="149" description="Nominal model: Y_delta / (m - Y_vdot)" causality="parameter" variability="fixed" unit="m/(s2.rad)" start="-0.12299582692730068"/>
    <Float64 name="model_b2" valueReference="146" description="Nominal model: N_delta / (I_z - N_rdot)" causality="parameter" variability="fixed" unit="1/s2" start="0.27637130801687765"/>
    <Float64 name="cost_alpha" valueReference="152" description="alpha of Eq. 26 (weight of the current squared error)" causality="parameter" variability="fixed" unit="1" min="0" start="0.00498752080731768"/>
    <Float64 name="cost_beta" valueReference="153" description="beta of Eq. 26 (weight of the discounted window); default 1 - exp(-tau) makes J a mean square" causality="parameter" variability="fixed" unit="1" min="0" start="0.00498752080731768"/>
    <Float64 name="cost_tau" valueReference="154" description="Forgetting factor tau of Eq. 26, per sample" causality="parameter" variability="fixed" unit="1" min="0" start="0.005"/>
    <Int32 name="cost_window" valueReference="155" description="Window length l of Eq. 26, samples" causality="parameter" variability="fixed" min="1" max="100000" start="1000"/>
    <Float64 name="switch_hysteresis" valueReference="156" description="Hysteresis constant rho: switch from p to q only when J_p &gt;= J_q + rho" causality="parameter" variability="tunable" unit="deg2" min="0" start="0.1"/>
    <Float64 name="dwell_time" valueReference="157" description="Shortest time between two switches" causality="parameter" variability="tunable" unit="s" min="0" start="2"/>
    <Float64 name="schedule_bias" valueReference="158" description="Cost added to every strategy that the sea-state schedule does not prefer" causality="parameter" variability="tunable" unit="deg2" min="0" start="100"/>
    <Float64 name="transfer_time" valueReference="159" description="Time constant of the bumpless-transfer offset after a switch" causality="parameter" variability="fixed" unit="s" min="1e-6" start="1"/>
    <Float64 name="switch_agreement" valueReference="171" description="Largest difference between the rudder sent and the new law's command at the moment of a switch (the switch waits for it)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.0017453292519943296"/>
    <Enumeration name="schedule_per_code" valueReference="160" description="Strategy the fusion prefers at sea-state codes 0..9" causality="parameter" variability="fixed" declaredType="Strategy" min="1" max="3" start="1 1 2 2 3 3 3 3 3 3">
      <Dimension start="10"/>
    </Enumeration>
    <Enumeration name="schedule_undecided" valueReference="170" description="Strategy the fusion runs while the sea state is unknown and its estimate cannot yet decide (1 PID, 2 ADRC, 3 FOADRC)" causality="parameter" variability="fixed" declaredType="Strategy" min="1" max="3" start="3"/>
    <Float64 name="estimator_disturbance_per_hs" valueReference="180" description="RMS wave yaw acceleration per metre of Hs (default 0.89 wave_gain / (I_z - N_rdot) of the default plant, as measured through the model-assisted ESO)" causality="parameter" variability="fixed" unit="rad/(s2.m)" min="1e-12" start="0.009924653405666065"/>
    <Float64 name="estimator_averaging_time" valueReference="181" description="Shortest record that gives an estimate, and time constant of the recent average that detects a sea change" causality="parameter" variability="fixed" unit="s" min="0.001" start="25"/>
    <Float64 name="estimator_record_time" valueReference="185" description="Longest record of the disturbance index; older data are forgotten exponentially" causality="parameter" variability="fixed" unit="s" min="0.001" start="150"/>
    <Float64 name="estimator_correlation_time" valueReference="186" description="Integral correlation time of the squared index: a record of T s scatters by 0.5 sqrt(correlation_time / T) in log Hs (14 s for the default waves)" causality="parameter" variability="fixed" unit="s" min="0" start="14"/>
    <Float64 name="estimator_confidence" valueReference="187" description="Half-width of the estimated code interval in scatters; the fusion acts once every code in it schedules one strategy" causality="parameter" variability="fixed" unit="1" min="0" start="2"/>
    <Float64 name="estimator_change_ratio" valueReference="188" description="Ratio of the recent (estimator_averaging_time) to the recorded Hs, either way, that marks a sea change and restarts the record" causality="parameter" variability="fixed" unit="1" min="1" start="1.6"/>
    <Float64 name="estimator_hold_time" valueReference="183" description="How long a sea change, or a measured wave height's new code, must persist before it counts" causality="parameter" variability="fixed" unit="s" min="0" start="8"/>
    <Float64 name="manoeuvre_filter_time" valueReference="190" description="Time constant of each of the two low-pass stages that remove the wave band from the heading error and yaw rate" causality="parameter" variability="fixed" unit="s" min="0.001" start="4"/>
    <Float64 name="manoeuvre_error_band" valueReference="191" description="Largest low-frequency heading error at which the vehicle counts as holding its heading" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.05235987755982989"/>
    <Float64 name="manoeuvre_rate_band" valueReference="192" description="Largest low-frequency yaw rate at which the vehicle counts as holding its heading" causality="parameter" variability="fixed" unit="rad/s" displayUnit="deg/s" min="0" start="0.008726646259971648"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3"/>
    <Output valueReference="4"/>
    <Output valueReference="5"/>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
  </ModelStructure>
</fmiModelDescription>
