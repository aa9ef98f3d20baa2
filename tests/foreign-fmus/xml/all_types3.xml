<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="all_types3" instantiationToken="{f3a11e7a-0000-4000-8000-a11e79e5f3f3}"
  description="Every FMI 3.0 scalar type as parameter, input and output, with wrap-around and rounding (test FMU)"
  generationTool="hand-written C (tests/foreign-fmus)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="all_types3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="low" value="1"/>
      <Item name="mid" value="2"/>
      <Item name="high" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float32 name="start_f32" valueReference="1" causality="parameter" variability="fixed" start="16777200" description="initial value of y_f32"/>
    <Float64 name="start_f64" valueReference="2" causality="parameter" variability="fixed" start="9007199254740980" description="initial value of y_f64"/>
    <Int8 name="start_i8" valueReference="3" causality="parameter" variability="fixed" start="120" description="initial value of y_i8"/>
    <UInt8 name="start_u8" valueReference="4" causality="parameter" variability="fixed" start="250" description="initial value of y_u8"/>
    <Int16 name="start_i16" valueReference="5" causality="parameter" variability="fixed" start="32760" description="initial value of y_i16"/>
    <UInt16 name="start_u16" valueReference="6" causality="parameter" variability="fixed" start="65530" description="initial value of y_u16"/>
    <Int32 name="start_i32" valueReference="7" causality="parameter" variability="fixed" start="2147483640" description="initial value of y_i32"/>
    <UInt32 name="start_u32" valueReference="8" causality="parameter" variability="fixed" start="4294967290" description="initial value of y_u32"/>
    <Int64 name="start_i64" valueReference="9" causality="parameter" variability="fixed" start="9223372036854775800" description="initial value of y_i64"/>
    <UInt64 name="start_u64" valueReference="10" causality="parameter" variability="fixed" start="18446744073709551610" description="initial value of y_u64"/>
    <Boolean name="start_bool" valueReference="11" causality="parameter" variability="fixed" start="false" description="initial value of y_bool"/>
    <String name="start_str" valueReference="12" causality="parameter" variability="fixed" description="initial value of y_str">
      <Start value="s"/>
    </String>
    <Binary name="start_bin" valueReference="13" causality="parameter" variability="fixed" description="initial value of y_bin">
      <Start value="007fff"/>
    </Binary>
    <Enumeration name="start_mode" declaredType="Mode" valueReference="14" causality="parameter" variability="fixed" start="2" description="initial value of y_mode"/>
    <Float32 name="inc_f32" valueReference="101" causality="input" variability="discrete" start="3" description="applied to y_f32 once per step"/>
    <Float64 name="inc_f64" valueReference="102" causality="input" variability="discrete" start="3" description="applied to y_f64 once per step"/>
    <Int8 name="inc_i8" valueReference="103" causality="input" variability="discrete" start="5" description="applied to y_i8 once per step"/>
    <UInt8 name="inc_u8" valueReference="104" causality="input" variability="discrete" start="3" description="applied to y_u8 once per step"/>
    <Int16 name="inc_i16" valueReference="105" causality="input" variability="discrete" start="7" description="applied to y_i16 once per step"/>
    <UInt16 name="inc_u16" valueReference="106" causality="input" variability="discrete" start="4" description="applied to y_u16 once per step"/>
    <Int32 name="inc_i32" valueReference="107" causality="input" variability="discrete" start="5" description="applied to y_i32 once per step"/>
    <UInt32 name="inc_u32" valueReference="108" causality="input" variability="discrete" start="3" description="applied to y_u32 once per step"/>
    <Int64 name="inc_i64" valueReference="109" causality="input" variability="discrete" start="3" description="applied to y_i64 once per step"/>
    <UInt64 name="inc_u64" valueReference="110" causality="input" variability="discrete" start="3" description="applied to y_u64 once per step"/>
    <Boolean name="inc_bool" valueReference="111" causality="input" variability="discrete" start="true" description="applied to y_bool once per step"/>
    <String name="inc_str" valueReference="112" causality="input" variability="discrete" description="applied to y_str once per step">
      <Start value="ab"/>
    </String>
    <Binary name="inc_bin" valueReference="113" causality="input" variability="discrete" description="applied to y_bin once per step">
      <Start value="0180"/>
    </Binary>
    <Float32 name="y_f32" valueReference="201" causality="output" variability="discrete" description="start_f32, then y_f32 (+) inc_f32 each step"/>
    <Float64 name="y_f64" valueReference="202" causality="output" variability="discrete" description="start_f64, then y_f64 (+) inc_f64 each step"/>
    <Int8 name="y_i8" valueReference="203" causality="output" variability="discrete" description="start_i8, then y_i8 (+) inc_i8 each step"/>
    <UInt8 name="y_u8" valueReference="204" causality="output" variability="discrete" description="start_u8, then y_u8 (+) inc_u8 each step"/>
    <Int16 name="y_i16" valueReference="205" causality="output" variability="discrete" description="start_i16, then y_i16 (+) inc_i16 each step"/>
    <UInt16 name="y_u16" valueReference="206" causality="output" variability="discrete" description="start_u16, then y_u16 (+) inc_u16 each step"/>
    <Int32 name="y_i32" valueReference="207" causality="output" variability="discrete" description="start_i32, then y_i32 (+) inc_i32 each step"/>
    <UInt32 name="y_u32" valueReference="208" causality="output" variability="discrete" description="start_u32, then y_u32 (+) inc_u32 each step"/>
    <Int64 name="y_i64" valueReference="209" causality="output" variability="discrete" description="start_i64, then y_i64 (+) inc_i64 each step"/>
    <UInt64 name="y_u64" valueReference="210" causality="output" variability="discrete" description="start_u64, then y_u64 (+) inc_u64 each step"/>
    <Boolean name="y_bool" valueReference="211" causality="output" variability="discrete" description="start_bool, then y_bool (+) inc_bool each step"/>
    <String name="y_str" valueReference="212" causality="output" variability="discrete" description="start_str, then y_str (+) inc_str each step"/>
    <Binary name="y_bin" valueReference="213" causality="output" variability="discrete" description="start_bin, then y_bin (+) inc_bin each step"/>
    <Enumeration name="y_mode" declaredType="Mode" valueReference="214" causality="output" variability="discrete" description="start_mode, then the next item of Mode each step"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="201"/>
    <Output valueReference="202"/>
    <Output valueReference="203"/>
    <Output valueReference="204"/>
    <Output valueReference="205"/>
    <Output valueReference="206"/>
    <Output valueReference="207"/>
    <Output valueReference="208"/>
    <Output valueReference="209"/>
    <Output valueReference="210"/>
    <Output valueReference="211"/>
    <Output valueReference="212"/>
    <Output valueReference="213"/>
    <Output valueReference="214"/>
    <InitialUnknown valueReference="201"/>
    <InitialUnknown valueReference="202"/>
    <InitialUnknown valueReference="203"/>
    <InitialUnknown valueReference="204"/>
    <InitialUnknown valueReference="205"/>
    <InitialUnknown valueReference="206"/>
    <InitialUnknown valueReference="207"/>
    <InitialUnknown valueReference="208"/>
    <InitialUnknown valueReference="209"/>
    <InitialUnknown valueReference="210"/>
    <InitialUnknown valueReference="211"/>
    <InitialUnknown valueReference="212"/>
    <InitialUnknown valueReference="213"/>
    <InitialUnknown valueReference="214"/>
  </ModelStructure>
</fmiModelDescription>
