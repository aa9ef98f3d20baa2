<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="falling_ball3" instantiationToken="{f3ba11f3-0000-4000-8000-000000000003}"
  description="A ball dropped from h0 that requests the end of the simulation when it reaches the ground (test FMU)"
  generationTool="hand-written C (tests/foreign-fmus)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="falling_ball3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="h" valueReference="0" causality="output" variability="continuous" unit="m" description="height above the ground"/>
    <Float64 name="v" valueReference="1" causality="output" variability="continuous" unit="m/s" description="velocity (up is positive)"/>
    <Float64 name="h0" valueReference="2" causality="parameter" variability="fixed" unit="m" start="1" min="1e-9" description="height at t = 0"/>
    <Float64 name="g" valueReference="3" causality="parameter" variability="fixed" unit="m/s2" start="9.81" min="1e-9" description="gravity"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0"/>
    <Output valueReference="1"/>
    <InitialUnknown valueReference="0" dependencies="2"/>
    <InitialUnknown valueReference="1" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
