<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="early_return3" instantiationToken="{f3ea51e3-0000-4000-8000-000000000003}"
  description="Counts time events at k * period; returns early from a step at an event when the importer allows it (test FMU)"
  generationTool="hand-written C (tests/foreign-fmus)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="early_return3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Int32 name="count" valueReference="0" causality="output" variability="discrete" description="number of events t_k = k * period so far"/>
    <Float64 name="since" valueReference="1" causality="output" variability="continuous" unit="s" description="time since the last event (since t = 0 before the first)"/>
    <Float64 name="period" valueReference="2" causality="parameter" variability="fixed" unit="s" start="0.37" min="1e-9" description="time between events"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0"/>
    <Output valueReference="1"/>
    <InitialUnknown valueReference="0" dependencies=""/>
    <InitialUnknown valueReference="1" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
