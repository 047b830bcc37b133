<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="AuvHeadingPlant" instantiationToken="{178f55c2-5c42-0c20-9c79-2217f121bab6}" description="AUV heading subsystem (sway-yaw dynamics, rudder servo, heading sensor, sea-state waves and current) after 'Multi-strategy fusion based on sea state codes for AUV motion control', Eq. 11-15" version="0.1.0" generationTool="fmi2-rs 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="AuvHeadingPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="N.m/m">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="kg2.m2/(s2.rad)">
      <BaseUnit kg="2" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="kg2.m2/(s3.rad)">
      <BaseUnit kg="2" m="2" s="-3" rad="-1"/>
    </Unit>
    <Unit name="kg2.m2">
      <BaseUnit kg="2" m="2"/>
    </Unit>
    <Unit name="kg2.m2/s">
      <BaseUnit kg="2" m="2" s="-1"/>
    </Unit>
    <Unit name="kg2.m2/s2">
      <BaseUnit kg="2" m="2" s="-2"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
    </Unit>
    <Unit name="N.m.s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="N/rad">
      <BaseUnit kg="1" m="1" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="WaveModel" description="Wave disturbance model">
      <Item name="none" value="0" description="No waves"/>
      <Item name="paper" value="1" description="Fossen response model, RMS yaw moment = wave_gain * Hs"/>
      <Item name="spectral" value="2" description="JONSWAP / modified Pierson-Moskowitz spectrum, strip theory"/>
    </EnumerationType>
    <EnumerationType name="CurrentModel" description="Ocean current model">
      <Item name="none" value="0" description="No current"/>
      <Item name="gauss_markov" value="1" description="Gauss-Markov speed with random-walk direction"/>
    </EnumerationType>
    <EnumerationType name="HullModel" description="Hull dynamics">
      <Item name="linear" value="0" description="Linear sway-yaw model (Eq. 12)"/>
      <Item name="nonlinear" value="1" description="Nonlinear horizontal plane: surge, cross-flow drag, Munk moment"/>
    </EnumerationType>
    <EnumerationType name="SurgeMode" description="What the nonlinear hull holds constant">
      <Item name="constant_speed" value="0" description="Constant speed through the water"/>
      <Item name="constant_thrust" value="1" description="Constant propeller thrust"/>
    </EnumerationType>
    <EnumerationType name="WaveSpectrum" description="Wave spectrum of the spectral wave model">
      <Item name="jonswap" value="0" description="JONSWAP"/>
      <Item name="modified_pierson_moskowitz" value="1" description="Modified Pierson-Moskowitz (ITTC two-parameter)"/>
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
    <Float64 name="rudder_command" valueReference="0" description="Commanded rudder angle; positive turns to starboard (saturated by the servo)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Int32 name="sea_state" valueReference="1" description="WMO sea-state code 0..9 (paper Table 2); out-of-range codes are clamped with a warning" causality="input" variability="discrete" min="0" max="9" start="0"/>
    <Float64 name="heading" valueReference="2" description="True heading psi, wrapped to [0, 2 pi)" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="heading_measured" valueReference="3" description="Heading as reported by the heading sensor, wrapped to [0, 2 pi)" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="yaw_rate" valueReference="4" description="Yaw rate r (Eq. 12)" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="sway_velocity" valueReference="5" description="Sway velocity v (Eq. 12)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="rudder_angle" valueReference="6" description="Rudder angle delta actually applied (after servo lag, rate limit and saturation)" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="mass" valueReference="100" description="Vehicle mass m" causality="parameter" variability="fixed" unit="kg" min="1e-9" start="210"/>
    <Float64 name="yaw_inertia" valueReference="101" description="Moment of inertia about z, I_z" causality="parameter" variability="fixed" unit="kg.m2" min="1e-9" start="137.4"/>
    <Float64 name="Y_vdot" valueReference="102" description="Sway added mass Y_vdot (negative)" causality="parameter" variability="fixed" unit="kg" start="-245.3"/>
    <Float64 name="N_rdot" valueReference="103" description="Yaw added inertia N_rdot (negative)" causality="parameter" variability="fixed" unit="kg.m2" start="-194.4"/>
    <Float64 name="Y_v" valueReference="104" description="Sway force per sway velocity Y_v" causality="parameter" variability="fixed" unit="N.s/m" start="-267"/>
    <Float64 name="Y_r" valueReference="105" description="Sway force per yaw rate Y_r" causality="parameter" variability="fixed" unit="N.s" start="21.5"/>
    <Float64 name="N_v" valueReference="106" description="Yaw moment per sway velocity N_v" causality="parameter" variability="fixed" unit="N.s" start="-43.7"/>
    <Float64 name="N_r" valueReference="107" description="Yaw moment per yaw rate N_r" causality="parameter" variability="fixed" unit="N.m.s" start="-158.2"/>
    <Float64 name="Y_delta" valueReference="108" description="Sway force per rudder angle Y_delta" causality="parameter" variability="fixed" unit="N/rad" start="-56"/>
    <Float64 name="N_delta" valueReference="109" description="Yaw moment per rudder angle N_delta (positive: starboard turn)" causality="parameter" variability="fixed" unit="N.m/rad" start="91.7"/>
    <Float64 name="speed" valueReference="110" description="Constant forward speed U" causality="parameter" variability="fixed" unit="m/s" min="0" start="1.5"/>
    <Float64 name="length" valueReference="111" description="Hull length L" causality="parameter" variability="fixed" unit="m" min="1e-9" start="3.2"/>
    <Float64 name="rudder_time_constant" valueReference="120" description="First-order lag time constant of the rudder servo" causality="parameter" variability="fixed" unit="s" min="1e-6" start="0.1"/>
    <Float64 name="rudder_rate_limit" valueReference="121" description="Largest rudder rate" causality="parameter" variability="fixed" unit="rad/s" displayUnit="deg/s" min="1e-9" start="0.5235987755982988"/>
    <Float64 name="rudder_limit" valueReference="122" description="Largest rudder deflection (saturation)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.4363323129985824"/>
    <Float64 name="initial_heading" valueReference="130" description="Heading at the start time" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="max_internal_step" valueReference="131" description="Largest RK4 sub-step inside a communication step" causality="parameter" variability="fixed" unit="s" min="1e-6" max="1" start="0.01"/>
    <Float64 name="environment_sample_period" valueReference="132" description="Period of the grid on which waves and current are generated (interpolated linearly in between), independent of the communication step" causality="parameter" variability="fixed" unit="s" min="0.0001" max="1" start="0.01"/>
    <Int32 name="seed" valueReference="200" description="Seed of the instance's random-number generator (waves, current, sensor noise)" causality="parameter" variability="fixed" start="1"/>
    <Enumeration name="wave_model" valueReference="201" description="Wave disturbance: 0 none, 1 paper (Fossen response model, RMS yaw moment = wave_gain * Hs), 2 spectral (JONSWAP / modified Pierson-Moskowitz, strip theory)" causality="parameter" variability="fixed" declaredType="WaveModel" min="0" max="2" start="1"/>
    <Enumeration name="current_model" valueReference="202" description="Ocean current: 0 none, 1 Gauss-Markov speed with random-walk direction" causality="parameter" variability="fixed" declaredType="CurrentModel" min="0" max="1" start="1"/>
    <Enumeration name="hull_model" valueReference="203" description="Hull dynamics: 0 linear sway-yaw (Eq. 12), 1 nonlinear horizontal plane (surge, cross-flow drag, Munk moment, speed-scaled lift)" causality="parameter" variability="fixed" declaredType="HullModel" min="0" max="1" start="0"/>
    <Enumeration name="surge_mode" valueReference="140" description="Nonlinear hull: 0 constant speed through the water, 1 constant propeller thrust" causality="parameter" variability="fixed" declaredType="SurgeMode" min="0" max="1" start="0"/>
    <Float64 name="propeller_thrust" valueReference="141" description="Propeller thrust in constant-thrust mode; negative = the thrust that balances the drag at speed" causality="parameter" variability="fixed" unit="N" start="-1"/>
    <Float64 name="X_udot" valueReference="142" description="Surge added mass X_udot (negative; nonlinear hull)" causality="parameter" variability="fixed" unit="kg" start="-6.43"/>
    <Float64 name="X_uu" valueReference="143" description="Quadratic axial drag X_u|u| (negative; nonlinear hull)" causality="parameter" variability="fixed" unit="kg/m" start="-8.45091565408308"/>
    <Float64 name="hull_diameter" valueReference="144" description="Hull diameter D of the cross-flow strip integral (nonlinear hull)" causality="parameter" variability="fixed" unit="m" min="1e-6" start="0.324"/>
    <Float64 name="cross_flow_drag_coefficient" valueReference="145" description="Cross-flow drag coefficient C_dc (nonlinear hull)" causality="parameter" variability="fixed" unit="1" min="0" start="0.6"/>
    <Float64 name="Y_v_cross_flow" valueReference="146" description="Linearised cross-flow drag contained in Y_v (and as Y_vc L^2/12 in N_r); 0 = pure quadratic drag (nonlinear hull)" causality="parameter" variability="fixed" unit="N.s/m" max="0" start="-64"/>
    <Float64 name="water_density" valueReference="147" description="Water density rho (nonlinear hull)" causality="parameter" variability="fixed" unit="kg/m3" min="1" start="1025"/>
    <Float64 name="heading_noise_std" valueReference="210" description="Standard deviation of the white noise on heading_measured (one sample per communication step)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.0008726646259971648"/>
    <Float64 name="heading_bias" valueReference="211" description="Constant bias of heading_measured" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="wave_gain" valueReference="220" description="G_N: RMS wave yaw moment per metre of significant wave height (paper mode)" causality="parameter" variability="fixed" unit="N.m/m" min="0" start="3.7"/>
    <Float64 name="wave_natural_frequency" valueReference="221" description="w0 of the wave-response filter K_w s / (s^2 + 2 lambda w0 s + w0^2)" causality="parameter" variability="fixed" unit="rad/s" min="0.001" max="100" start="0.8"/>
    <Float64 name="wave_damping" valueReference="222" description="lambda, relative damping of the wave-response filter" causality="parameter" variability="fixed" unit="1" min="0.001" max="100" start="0.1"/>
    <Float64 name="wave_transition_time" valueReference="223" description="Time constant with which the wave intensity follows a sea-state change (no jump in the moment)" causality="parameter" variability="fixed" unit="s" min="0.001" start="1"/>
    <Enumeration name="wave_spectrum" valueReference="270" description="Spectral mode: 0 JONSWAP, 1 modified Pierson-Moskowitz (ITTC two-parameter)" causality="parameter" variability="fixed" declaredType="WaveSpectrum" min="0" max="1" start="0"/>
    <Float64 name="jonswap_gamma" valueReference="271" description="JONSWAP peak enhancement factor gamma (DNV-RP-C205 normalisation)" causality="parameter" variability="fixed" unit="1" min="1" max="7" start="3.3"/>
    <Int32 name="wave_components" valueReference="272" description="Number of wave components (random phases, frequencies jittered inside equal bins)" causality="parameter" variability="fixed" min="1" max="10000" start="100"/>
    <Float64 name="peak_period_override" valueReference="273" description="Peak period Tp; negative = NORSOK Tp = 4.883 + 2.68 Hs^0.54" causality="parameter" variability="fixed" unit="s" start="-1"/>
    <Float64 name="wave_direction" valueReference="274" description="Direction the waves travel towards relative to the vehicle's x axis (0 following, 90 deg from port, 180 deg head seas)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="0.7853981633974483"/>
    <Float64 name="wave_depth" valueReference="275" description="Depth of the vehicle below the surface for the exp(-k z) attenuation" causality="parameter" variability="fixed" unit="m" min="0" start="0"/>
    <Float64 name="spectral_min_frequency" valueReference="276" description="Lowest wave frequency of the component grid" causality="parameter" variability="fixed" unit="rad/s" min="0.001" start="0.2"/>
    <Float64 name="spectral_max_frequency" valueReference="277" description="Highest wave frequency of the component grid" causality="parameter" variability="fixed" unit="rad/s" min="0.001" start="3"/>
    <Float64 name="significant_wave_height_override" valueReference="230" description="Significant wave height to use instead of the sea-state table; negative = use the table" causality="parameter" variability="tunable" unit="m" start="-1"/>
    <Float64 name="significant_wave_height_per_code" valueReference="231" description="Significant wave height Hs for sea-state codes 0..9 (paper Table 2)" causality="parameter" variability="fixed" unit="m" min="0" start="0 0.1 0.3 1 2 3.25 5 7.5 11.5 16">
      <Dimension start="10"/>
    </Float64>
    <Float64 name="current_speed_override" valueReference="250" description="Mean current speed to use instead of the sea-state table; negative = use the table" causality="parameter" variability="tunable" unit="m/s" start="-1"/>
    <Float64 name="current_speed_per_code" valueReference="251" description="Mean current speed for sea-state codes 0..9" causality="parameter" variability="fixed" unit="m/s" min="0" start="0 0.1 0.2 0.3 0.5 0.7 0.9 1.1 1.3 1.5">
      <Dimension start="10"/>
    </Float64>
    <Float64 name="current_direction" valueReference="261" description="Initial direction the current flows towards, from north, clockwise" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="1.0471975511965976"/>
    <Float64 name="current_time_constant" valueReference="262" description="Correlation time 1/mu of the Gauss-Markov current-speed fluctuation" causality="parameter" variability="fixed" unit="s" min="0.001" start="60"/>
    <Float64 name="current_speed_variation" valueReference="263" description="Stationary standard deviation of the current-speed fluctuation, as a fraction of the mean; 0 fixes the speed" causality="parameter" variability="fixed" unit="1" min="0" start="0.2"/>
    <Float64 name="current_direction_diffusion" valueReference="264" description="Random walk of the current direction: standard deviation of its change over 1 s (grows with sqrt(t)); 0 fixes the direction" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" min="0" start="0.005"/>
    <Float64 name="current_transition_time" valueReference="265" description="Time constant with which the mean current follows a sea-state change" causality="parameter" variability="fixed" unit="s" min="0.001" start="5"/>
    <Float64 name="wave_yaw_moment" valueReference="7" description="Wave yaw moment N_w acting on the hull" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="wave_sway_force" valueReference="8" description="Wave sway force acting on the hull (0 in paper mode, which models the yaw moment only)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="significant_wave_height" valueReference="9" description="Significant wave height Hs in force (sea-state table or override; 0 without waves)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="wave_elevation" valueReference="10" description="Wave elevation at the vehicle; in paper mode the filter's companion state scaled to RMS Hs/4" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="current_speed" valueReference="11" description="Ocean current speed" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="surge_velocity" valueReference="14" description="Surge velocity u over ground (constant U plus current in the linear model)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="north" valueReference="12" description="North position of the vehicle in the earth-fixed frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="east" valueReference="13" description="East position of the vehicle in the earth-fixed frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="tf_A1" valueReference="300" description="A1 = (m - Y_vdot) N_delta of G_psi(s) = (A1 s + A0) / (B2 s^3 + B1 s^2 + B0 s) (Eq. 13-14)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg2.m2/(s2.rad)"/>
    <Float64 name="tf_A0" valueReference="301" description="A0 = Y_delta N_v - N_delta Y_v (Eq. 14)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg2.m2/(s3.rad)"/>
    <Float64 name="tf_B2" valueReference="302" description="B2 = (I_z - N_rdot)(m - Y_vdot) (Eq. 15)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg2.m2"/>
    <Float64 name="tf_B1" valueReference="303" description="B1 = -Y_v (I_z - N_rdot) - N_r (m - Y_vdot) (Eq. 15)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg2.m2/s"/>
    <Float64 name="tf_B0" valueReference="304" description="B0 = N_v (m U - Y_r) + Y_v N_r (Eq. 15)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg2.m2/s2"/>
    <Float64 name="nomoto_K" valueReference="305" description="Nomoto gain K = A0 / B0 of psi/delta = K / (s (T s + 1))" causality="calculatedParameter" variability="fixed" initial="calculated" unit="1/s"/>
    <Float64 name="nomoto_T" valueReference="306" description="Nomoto time constant T = T1 + T2 - T3 from the poles and the zero of Eq. 13" causality="calculatedParameter" variability="fixed" initial="calculated" unit="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="4"/>
    <Output valueReference="5"/>
    <Output valueReference="6"/>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="14"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="300"/>
    <InitialUnknown valueReference="301"/>
    <InitialUnknown valueReference="302"/>
    <InitialUnknown valueReference="303"/>
    <InitialUnknown valueReference="304"/>
    <InitialUnknown valueReference="305"/>
    <InitialUnknown valueReference="306"/>
  </ModelStructure>
</fmiModelDescription>
