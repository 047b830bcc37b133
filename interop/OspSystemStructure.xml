<?xml version="1.0" encoding="UTF-8"?>
<!--
  Open Simulation Platform configuration of the AUV heading loop, fused
  scenario (paper Fig. 9): the same system as build/ssp/AuvHeadingLoop.ssp.
  Sources are relative to this file: the FMUs built into build/fmu/ (see the
  README, "To build only the FMUs").  The sea-state schedule
  (SS3 from 12 s, SS4 from 24 s) is interop/fused_scenario.json, a libcosim
  scenario; the InitialValues below are the parameters of
  auvsim.campaign.experiment(Case("fused", "fusion"), seed=1), SI units.
-->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.01</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="plant" source="../build/fmu/AuvHeadingPlant.fmu" stepSize="0.01">
      <InitialValues>
        <InitialValue variable="seed"><Integer value="1"/></InitialValue>
        <InitialValue variable="wave_gain"><Real value="3.91"/></InitialValue>
        <!-- 8 deg -->
        <InitialValue variable="initial_heading"><Real value="0.13962634015954636"/></InitialValue>
        <InitialValue variable="sea_state"><Integer value="1"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="controller" source="../build/fmu/AuvHeadingController.fmu" stepSize="0.01">
      <InitialValues>
        <!-- 0 = fusion -->
        <InitialValue variable="strategy"><Integer value="0"/></InitialValue>
        <!-- 8 deg -->
        <InitialValue variable="heading_reference"><Real value="0.13962634015954636"/></InitialValue>
        <InitialValue variable="sea_state"><Integer value="1"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="plant" name="heading_measured"/>
      <Variable simulator="controller" name="heading_measured"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="controller" name="rudder_command"/>
      <Variable simulator="plant" name="rudder_command"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
