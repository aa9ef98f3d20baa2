<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EHRA plant" instantiationToken="{832eda2c-a398-1a86-8ecb-1d641d9921f4}" description="Electro-hydraulic rotary actuator (pump-controlled vane actuator with check and relief valves, leakage, friction, gravity payload, end stops, encoder and pressure sensors) with its own adaptive solver" author="EHRA FMU toolkit developers" version="0.1.0" generationTool="ehra-plant-model 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ehra_plant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="ehra_plant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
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
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5"/>
    </Unit>
    <Unit name="Pa/s">
      <BaseUnit kg="1" m="-1" s="-3"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
      <DisplayUnit name="cm3" factor="1000000"/>
    </Unit>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
      <DisplayUnit name="l/(min.bar)" factor="6e9"/>
    </Unit>
    <Unit name="m3/rad">
      <BaseUnit m="3" rad="-1"/>
      <DisplayUnit name="cm3/rev" factor="6283185.307179586"/>
    </Unit>
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
      <DisplayUnit name="l/min" factor="60000"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="rad/s3">
      <BaseUnit s="-3" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Log events: initialisation, terminate, reset"/>
    <Category name="logStatusWarning" description="Log messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Log messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Log messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Log messages with status fmi2Fatal"/>
    <Category name="logAll" description="Log everything, including every API call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="pump_speed_cmd" valueReference="1" description="Commanded pump shaft speed u; saturated at +-u_max inside the model (motor limit). Positive pumps oil into chamber 1 and turns theta positive" causality="input" variability="continuous" unit="rad/s" displayUnit="rpm" start="0"/>
    <Float64 name="payload_force" valueReference="2" description="Gravity payload force on the drum; the payload torque payload_force*r opposes positive theta" causality="input" variability="continuous" unit="N" start="50"/>
    <Float64 name="theta_meas" valueReference="10" description="Encoder reading: (2*pi/enc_counts)*round((theta + noise)/(2*pi/enc_counts)), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="p1_meas" valueReference="11" description="Chamber 1 pressure transducer reading p1 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated" unit="Pa" displayUnit="bar"/>
    <Float64 name="p2_meas" valueReference="12" description="Chamber 2 pressure transducer reading p2 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated" unit="Pa" displayUnit="bar"/>
    <Float64 name="theta" valueReference="13" description="True shaft angle (0 = mid-stroke)" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="omega" valueReference="14" description="True shaft angular velocity" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="p1" valueReference="15" description="True chamber 1 pressure (gauge)" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar"/>
    <Float64 name="p2" valueReference="16" description="True chamber 2 pressure (gauge)" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar"/>
    <Float64 name="load_torque" valueReference="17" description="Payload torque payload_force*r (opposes positive theta)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="zeta4" valueReference="18" description="True lumped disturbance zeta4 = d/dt(domega/dt) - f_nom(theta, omega) - g_nom(theta)*u with the controller&apos;s nominal model (the *_nom parameters) and the saturated pump speed u" causality="output" variability="continuous" initial="calculated" unit="rad/s3"/>
    <Float64 name="q_check1" valueReference="19" description="Check (supplement) valve flow, tank to chamber 1" causality="output" variability="continuous" initial="calculated" unit="m3/s" displayUnit="l/min"/>
    <Float64 name="q_check2" valueReference="20" description="Check (supplement) valve flow, tank to chamber 2" causality="output" variability="continuous" initial="calculated" unit="m3/s" displayUnit="l/min"/>
    <Float64 name="q_relief1" valueReference="21" description="Relief valve flow, chamber 1 to tank" causality="output" variability="continuous" initial="calculated" unit="m3/s" displayUnit="l/min"/>
    <Float64 name="q_relief2" valueReference="22" description="Relief valve flow, chamber 2 to tank" causality="output" variability="continuous" initial="calculated" unit="m3/s" displayUnit="l/min"/>
    <Float64 name="D_p" valueReference="100" description="Pump displacement (0.97 cc/rev)" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" displayUnit="cm3/rev" min="0" start="1.543802947991385e-7"/>
    <Float64 name="D_R" valueReference="101" description="Actuator displacement (27.54 cc/rev); V1 = V01 + D_R*theta" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" displayUnit="cm3/rev" min="0" start="4.3831271327507975e-6"/>
    <Float64 name="J" valueReference="102" description="Load inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0" start="1"/>
    <Float64 name="beta_e" valueReference="103" description="Effective bulk modulus of the oil" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="0" start="1.5e9"/>
    <Float64 name="k_lk" valueReference="104" description="Lumped cross-port leakage (pump + actuator): leakage flow k_lk*(p1 - p2)" causality="parameter" variability="fixed" initial="exact" unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="1.6666666666666668e-12"/>
    <Float64 name="B" valueReference="105" description="Viscous friction coefficient" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" min="0" start="10"/>
    <Float64 name="T_c" valueReference="106" description="Coulomb friction torque T_c*tanh(omega/v_c) (1 N.m in the exp-like variant)" causality="parameter" variability="fixed" initial="exact" unit="N.m" min="0" start="0"/>
    <Float64 name="v_c" valueReference="107" description="Velocity scale of the tanh regularisation of Coulomb friction" causality="parameter" variability="fixed" initial="exact" unit="rad/s" min="0" start="0.001"/>
    <Float64 name="r" valueReference="108" description="Payload drum radius: load torque = payload_force*r" causality="parameter" variability="fixed" initial="exact" unit="m" min="0" start="0.02"/>
    <Float64 name="V01" valueReference="109" description="Chamber 1 volume (chamber + line) at theta = 0" causality="parameter" variability="fixed" initial="exact" unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    <Float64 name="V02" valueReference="110" description="Chamber 2 volume (chamber + line) at theta = 0" causality="parameter" variability="fixed" initial="exact" unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    <Float64 name="P_T" valueReference="111" description="Tank pressure (gauge)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" start="0"/>
    <Float64 name="P_cr" valueReference="112" description="Check valve cracking pressure: a check valve opens below P_T - P_cr" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="30000"/>
    <Float64 name="K_cv" valueReference="113" description="Check valve flow gradient" causality="parameter" variability="fixed" initial="exact" unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="3.3333333333333337e-10"/>
    <Float64 name="P_set" valueReference="114" description="Relief valve setting (gauge)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" start="1e7"/>
    <Float64 name="K_rv" valueReference="115" description="Relief valve flow gradient" causality="parameter" variability="fixed" initial="exact" unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="1.6666666666666669e-10"/>
    <Float64 name="theta_max" valueReference="116" description="End-stop angle: the stroke is +-theta_max" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="0" start="2.356194490192345"/>
    <Float64 name="u_max" valueReference="117" description="Pump speed limit (3000 rpm); pump_speed_cmd is saturated at +-u_max" causality="parameter" variability="fixed" initial="exact" unit="rad/s" displayUnit="rpm" min="0" start="314.1592653589793"/>
    <Int32 name="enc_counts" valueReference="118" description="Encoder counts per revolution (5000 P/R x 4 quadrature)" causality="parameter" variability="fixed" initial="exact" min="1" max="2147483647" start="20000"/>
    <Float64 name="sigma_theta" valueReference="119" description="Standard deviation of the encoder noise added before quantisation" causality="parameter" variability="fixed" initial="exact" unit="rad" min="0" start="0"/>
    <Float64 name="sigma_p" valueReference="120" description="Standard deviation of the pressure transducer noise" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="5000"/>
    <Int32 name="seed" valueReference="121" description="Seed of the sensor noise generator (xoshiro256++); three normal draws per sensor sample, whatever the sigmas" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="sensor_period" valueReference="127" description="Sampling period of theta_meas, p1_meas and p2_meas: sampled at t0 + k*sensor_period (a time event in Model Exchange) and held in between, whatever the master&apos;s step" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-6" start="0.01"/>
    <Float64 name="theta0" valueReference="122" description="Initial angle; the initial pressures hold the payload in static equilibrium" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0"/>
    <Boolean name="payload_inertia" valueReference="123" description="Add the payload mass |payload_force|/g*r^2 to the inertia J" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="k_es" valueReference="124" description="End-stop stiffness beyond +-theta_max" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" min="0" start="100000"/>
    <Float64 name="c_es" valueReference="125" description="End-stop damping beyond +-theta_max" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" min="0" start="200"/>
    <Float64 name="eps_pos" valueReference="126" description="Width of the smooth regularisation pos(x) = (x + sqrt(x^2 + eps^2))/2 of the valve characteristics (0.02 bar)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="2000"/>
    <Float64 name="solver_rel_tol" valueReference="130" description="Relative tolerance of the internal adaptive solver" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" start="1e-9"/>
    <Float64 name="solver_abs_tol_theta" valueReference="131" description="Absolute tolerance of the internal solver on theta" causality="parameter" variability="fixed" initial="exact" unit="rad" min="0" start="1e-11"/>
    <Float64 name="solver_abs_tol_omega" valueReference="132" description="Absolute tolerance of the internal solver on omega" causality="parameter" variability="fixed" initial="exact" unit="rad/s" min="0" start="1e-9"/>
    <Float64 name="solver_abs_tol_p" valueReference="133" description="Absolute tolerance of the internal solver on the pressures" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="0" start="0.01"/>
    <Float64 name="solver_max_step" valueReference="134" description="Largest internal step of the solver (it never steps across a communication point)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="0.005"/>
    <Int32 name="solver_max_substeps" valueReference="135" description="Most internal step attempts per communication step; beyond it fmi2DoStep returns fmi2Discard" causality="parameter" variability="fixed" initial="exact" min="1" max="2147483647" start="100000"/>
    <Int32 name="solver" valueReference="136" description="Method of the internal solver, by its order: 5 = Dormand-Prince 5(4), 8 = Dormand-Prince 8(5,3) (other values are rejected)" causality="parameter" variability="fixed" initial="exact" min="5" max="8" start="5"/>
    <Float64 name="J_nom" valueReference="140" description="Nominal inertia of the controller&apos;s model, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0" start="1"/>
    <Float64 name="D_R_nom" valueReference="141" description="Nominal actuator displacement, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" displayUnit="cm3/rev" min="0" start="4.3831271327507975e-6"/>
    <Float64 name="D_p_nom" valueReference="142" description="Nominal pump displacement, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" displayUnit="cm3/rev" min="0" start="1.543802947991385e-7"/>
    <Float64 name="beta_e_nom" valueReference="143" description="Nominal bulk modulus, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="0" start="1.5e9"/>
    <Float64 name="V01_nom" valueReference="144" description="Nominal chamber 1 volume at theta = 0, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    <Float64 name="V02_nom" valueReference="145" description="Nominal chamber 2 volume at theta = 0, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact" unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    <Float64 name="der(theta)" valueReference="30" description="State derivative d(theta)/dt = omega (Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="13"/>
    <Float64 name="der(omega)" valueReference="31" description="State derivative d(omega)/dt: net torque over inertia, the end stops&apos; regime held between events (Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="14"/>
    <Float64 name="der(p1)" valueReference="32" description="State derivative d(p1)/dt: bulk modulus law of chamber 1 (Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="15"/>
    <Float64 name="der(p2)" valueReference="33" description="State derivative d(p2)/dt: bulk modulus law of chamber 2 (Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="16"/>
    <Float64 name="event_indicator_upper_stop" valueReference="150" description="Event indicator theta - theta_max: the upper end stop is met where it changes sign (FMI 3.0 Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="event_indicator_lower_stop" valueReference="151" description="Event indicator theta + theta_max: the lower end stop is met where it changes sign (FMI 3.0 Model Exchange)" causality="local" variability="continuous" initial="calculated" unit="rad"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies="13"/>
    <Output valueReference="14" dependencies="14"/>
    <Output valueReference="15" dependencies="15"/>
    <Output valueReference="16" dependencies="16"/>
    <Output valueReference="17" dependencies="2"/>
    <Output valueReference="18" dependencies="1 2 13 14 15 16"/>
    <Output valueReference="19" dependencies="15"/>
    <Output valueReference="20" dependencies="16"/>
    <Output valueReference="21" dependencies="15"/>
    <Output valueReference="22" dependencies="16"/>
    <ContinuousStateDerivative valueReference="30" dependencies="14"/>
    <ContinuousStateDerivative valueReference="31" dependencies="2 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="32" dependencies="1 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="33" dependencies="1 13 14 15 16"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <EventIndicator valueReference="150"/>
    <EventIndicator valueReference="151"/>
  </ModelStructure>
</fmiModelDescription>
