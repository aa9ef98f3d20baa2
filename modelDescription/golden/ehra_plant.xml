<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EHRA plant" guid="{832eda2c-a398-1a86-8ecb-1d641d9921f4}" description="Electro-hydraulic rotary actuator (pump-controlled vane actuator with check and relief valves, leakage, friction, gravity payload, end stops, encoder and pressure sensors) with its own adaptive solver" author="EHRA FMU toolkit developers" version="0.1.0" generationTool="ehra-plant-model 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="ehra_plant" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="ehra_plant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <!-- Index 1 -->
    <ScalarVariable name="pump_speed_cmd" valueReference="1" description="Commanded pump shaft speed u; saturated at +-u_max inside the model (motor limit). Positive pumps oil into chamber 1 and turns theta positive" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="payload_force" valueReference="2" description="Gravity payload force on the drum; the payload torque payload_force*r opposes positive theta" causality="input" variability="continuous">
      <Real unit="N" start="50"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="theta_meas" valueReference="10" description="Encoder reading: (2*pi/enc_counts)*round((theta + noise)/(2*pi/enc_counts)), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="p1_meas" valueReference="11" description="Chamber 1 pressure transducer reading p1 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="p2_meas" valueReference="12" description="Chamber 2 pressure transducer reading p2 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between" causality="output" variability="discrete" initial="calculated">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="theta" valueReference="13" description="True shaft angle (0 = mid-stroke)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="omega" valueReference="14" description="True shaft angular velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="p1" valueReference="15" description="True chamber 1 pressure (gauge)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="p2" valueReference="16" description="True chamber 2 pressure (gauge)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="load_torque" valueReference="17" description="Payload torque payload_force*r (opposes positive theta)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="zeta4" valueReference="18" description="True lumped disturbance zeta4 = d/dt(domega/dt) - f_nom(theta, omega) - g_nom(theta)*u with the controller&apos;s nominal model (the *_nom parameters) and the saturated pump speed u" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s3"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="q_check1" valueReference="19" description="Check (supplement) valve flow, tank to chamber 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="q_check2" valueReference="20" description="Check (supplement) valve flow, tank to chamber 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="q_relief1" valueReference="21" description="Relief valve flow, chamber 1 to tank" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- Index 15 -->
    <ScalarVariable name="q_relief2" valueReference="22" description="Relief valve flow, chamber 2 to tank" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- Index 16 -->
    <ScalarVariable name="D_p" valueReference="100" description="Pump displacement (0.97 cc/rev)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/rad" displayUnit="cm3/rev" min="0" start="1.543802947991385e-7"/>
    </ScalarVariable>
    <!-- Index 17 -->
    <ScalarVariable name="D_R" valueReference="101" description="Actuator displacement (27.54 cc/rev); V1 = V01 + D_R*theta" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/rad" displayUnit="cm3/rev" min="0" start="4.3831271327507975e-6"/>
    </ScalarVariable>
    <!-- Index 18 -->
    <ScalarVariable name="J" valueReference="102" description="Load inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 19 -->
    <ScalarVariable name="beta_e" valueReference="103" description="Effective bulk modulus of the oil" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" start="1.5e9"/>
    </ScalarVariable>
    <!-- Index 20 -->
    <ScalarVariable name="k_lk" valueReference="104" description="Lumped cross-port leakage (pump + actuator): leakage flow k_lk*(p1 - p2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="1.6666666666666668e-12"/>
    </ScalarVariable>
    <!-- Index 21 -->
    <ScalarVariable name="B" valueReference="105" description="Viscous friction coefficient" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="10"/>
    </ScalarVariable>
    <!-- Index 22 -->
    <ScalarVariable name="T_c" valueReference="106" description="Coulomb friction torque T_c*tanh(omega/v_c) (1 N.m in the exp-like variant)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- Index 23 -->
    <ScalarVariable name="v_c" valueReference="107" description="Velocity scale of the tanh regularisation of Coulomb friction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0" start="0.001"/>
    </ScalarVariable>
    <!-- Index 24 -->
    <ScalarVariable name="r" valueReference="108" description="Payload drum radius: load torque = payload_force*r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.02"/>
    </ScalarVariable>
    <!-- Index 25 -->
    <ScalarVariable name="V01" valueReference="109" description="Chamber 1 volume (chamber + line) at theta = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    </ScalarVariable>
    <!-- Index 26 -->
    <ScalarVariable name="V02" valueReference="110" description="Chamber 2 volume (chamber + line) at theta = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    </ScalarVariable>
    <!-- Index 27 -->
    <ScalarVariable name="P_T" valueReference="111" description="Tank pressure (gauge)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" start="0"/>
    </ScalarVariable>
    <!-- Index 28 -->
    <ScalarVariable name="P_cr" valueReference="112" description="Check valve cracking pressure: a check valve opens below P_T - P_cr" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="30000"/>
    </ScalarVariable>
    <!-- Index 29 -->
    <ScalarVariable name="K_cv" valueReference="113" description="Check valve flow gradient" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="3.3333333333333337e-10"/>
    </ScalarVariable>
    <!-- Index 30 -->
    <ScalarVariable name="P_set" valueReference="114" description="Relief valve setting (gauge)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" start="1e7"/>
    </ScalarVariable>
    <!-- Index 31 -->
    <ScalarVariable name="K_rv" valueReference="115" description="Relief valve flow gradient" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" start="1.6666666666666669e-10"/>
    </ScalarVariable>
    <!-- Index 32 -->
    <ScalarVariable name="theta_max" valueReference="116" description="End-stop angle: the stroke is +-theta_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="0" start="2.356194490192345"/>
    </ScalarVariable>
    <!-- Index 33 -->
    <ScalarVariable name="u_max" valueReference="117" description="Pump speed limit (3000 rpm); pump_speed_cmd is saturated at +-u_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0" start="314.1592653589793"/>
    </ScalarVariable>
    <!-- Index 34 -->
    <ScalarVariable name="enc_counts" valueReference="118" description="Encoder counts per revolution (5000 P/R x 4 quadrature)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2147483647" start="20000"/>
    </ScalarVariable>
    <!-- Index 35 -->
    <ScalarVariable name="sigma_theta" valueReference="119" description="Standard deviation of the encoder noise added before quantisation" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0" start="0"/>
    </ScalarVariable>
    <!-- Index 36 -->
    <ScalarVariable name="sigma_p" valueReference="120" description="Standard deviation of the pressure transducer noise" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="5000"/>
    </ScalarVariable>
    <!-- Index 37 -->
    <ScalarVariable name="seed" valueReference="121" description="Seed of the sensor noise generator (xoshiro256++); three normal draws per sensor sample, whatever the sigmas" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- Index 38 -->
    <ScalarVariable name="sensor_period" valueReference="127" description="Sampling period of theta_meas, p1_meas and p2_meas: sampled at t0 + k*sensor_period (a time event in Model Exchange) and held in between, whatever the master&apos;s step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" start="0.01"/>
    </ScalarVariable>
    <!-- Index 39 -->
    <ScalarVariable name="theta0" valueReference="122" description="Initial angle; the initial pressures hold the payload in static equilibrium" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 40 -->
    <ScalarVariable name="payload_inertia" valueReference="123" description="Add the payload mass |payload_force|/g*r^2 to the inertia J" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- Index 41 -->
    <ScalarVariable name="k_es" valueReference="124" description="End-stop stiffness beyond +-theta_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="0" start="100000"/>
    </ScalarVariable>
    <!-- Index 42 -->
    <ScalarVariable name="c_es" valueReference="125" description="End-stop damping beyond +-theta_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="200"/>
    </ScalarVariable>
    <!-- Index 43 -->
    <ScalarVariable name="eps_pos" valueReference="126" description="Width of the smooth regularisation pos(x) = (x + sqrt(x^2 + eps^2))/2 of the valve characteristics (0.02 bar)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="2000"/>
    </ScalarVariable>
    <!-- Index 44 -->
    <ScalarVariable name="solver_rel_tol" valueReference="130" description="Relative tolerance of the internal adaptive solver" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="1e-9"/>
    </ScalarVariable>
    <!-- Index 45 -->
    <ScalarVariable name="solver_abs_tol_theta" valueReference="131" description="Absolute tolerance of the internal solver on theta" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0" start="1e-11"/>
    </ScalarVariable>
    <!-- Index 46 -->
    <ScalarVariable name="solver_abs_tol_omega" valueReference="132" description="Absolute tolerance of the internal solver on omega" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0" start="1e-9"/>
    </ScalarVariable>
    <!-- Index 47 -->
    <ScalarVariable name="solver_abs_tol_p" valueReference="133" description="Absolute tolerance of the internal solver on the pressures" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" start="0.01"/>
    </ScalarVariable>
    <!-- Index 48 -->
    <ScalarVariable name="solver_max_step" valueReference="134" description="Largest internal step of the solver (it never steps across a communication point)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0.005"/>
    </ScalarVariable>
    <!-- Index 49 -->
    <ScalarVariable name="solver_max_substeps" valueReference="135" description="Most internal step attempts per communication step; beyond it fmi2DoStep returns fmi2Discard" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2147483647" start="100000"/>
    </ScalarVariable>
    <!-- Index 50 -->
    <ScalarVariable name="solver" valueReference="136" description="Method of the internal solver, by its order: 5 = Dormand-Prince 5(4), 8 = Dormand-Prince 8(5,3) (other values are rejected)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="5" max="8" start="5"/>
    </ScalarVariable>
    <!-- Index 51 -->
    <ScalarVariable name="J_nom" valueReference="140" description="Nominal inertia of the controller&apos;s model, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 52 -->
    <ScalarVariable name="D_R_nom" valueReference="141" description="Nominal actuator displacement, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/rad" displayUnit="cm3/rev" min="0" start="4.3831271327507975e-6"/>
    </ScalarVariable>
    <!-- Index 53 -->
    <ScalarVariable name="D_p_nom" valueReference="142" description="Nominal pump displacement, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/rad" displayUnit="cm3/rev" min="0" start="1.543802947991385e-7"/>
    </ScalarVariable>
    <!-- Index 54 -->
    <ScalarVariable name="beta_e_nom" valueReference="143" description="Nominal bulk modulus, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0" start="1.5e9"/>
    </ScalarVariable>
    <!-- Index 55 -->
    <ScalarVariable name="V01_nom" valueReference="144" description="Nominal chamber 1 volume at theta = 0, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    </ScalarVariable>
    <!-- Index 56 -->
    <ScalarVariable name="V02_nom" valueReference="145" description="Nominal chamber 2 volume at theta = 0, used for the zeta4 output" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" displayUnit="cm3" min="0" start="4e-5"/>
    </ScalarVariable>
    <!-- Index 57 -->
    <ScalarVariable name="der(theta)" valueReference="30" description="State derivative d(theta)/dt = omega (Model Exchange)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="6"/>
    </ScalarVariable>
    <!-- Index 58 -->
    <ScalarVariable name="der(omega)" valueReference="31" description="State derivative d(omega)/dt: net torque over inertia, the end stops&apos; regime held between events (Model Exchange)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="7"/>
    </ScalarVariable>
    <!-- Index 59 -->
    <ScalarVariable name="der(p1)" valueReference="32" description="State derivative d(p1)/dt: bulk modulus law of chamber 1 (Model Exchange)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="8"/>
    </ScalarVariable>
    <!-- Index 60 -->
    <ScalarVariable name="der(p2)" valueReference="33" description="State derivative d(p2)/dt: bulk modulus law of chamber 2 (Model Exchange)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="9"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="6"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="2"/>
      <Unknown index="11" dependencies="1 2 6 7 8 9"/>
      <Unknown index="12" dependencies="8"/>
      <Unknown index="13" dependencies="9"/>
      <Unknown index="14" dependencies="8"/>
      <Unknown index="15" dependencies="9"/>
    </Outputs>
    <Derivatives>
      <Unknown index="57" dependencies="7"/>
      <Unknown index="58" dependencies="2 6 7 8 9"/>
      <Unknown index="59" dependencies="1 6 7 8 9"/>
      <Unknown index="60" dependencies="1 6 7 8 9"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
