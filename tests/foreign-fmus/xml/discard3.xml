<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="discard3" instantiationToken="{f3d15ca3-0000-4000-8000-000000000003}"
  description="Explicit Euler decay that discards (without terminating) steps longer than max_step (test FMU)"
  generationTool="hand-written C (tests/foreign-fmus)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="discard3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.05"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="x" valueReference="0" causality="output" variability="continuous" description="the decaying state (one Euler step per communication step)"/>
    <Float64 name="x0" valueReference="1" causality="parameter" variability="fixed" start="1" description="x at the start"/>
    <Float64 name="lambda" valueReference="2" causality="parameter" variability="fixed" unit="1/s" start="7" min="1e-9" description="decay rate"/>
    <Float64 name="max_step" valueReference="3" causality="parameter" variability="fixed" unit="s" start="0.05" min="1e-9" description="the longest step accepted; longer ones return fmi3Discard"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0"/>
    <InitialUnknown valueReference="0" dependencies="1"/>
  </ModelStructure>
</fmiModelDescription>
