<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EHRA controller" instantiationToken="{cddab1a9-6152-fd7a-5419-b41ccbb0ca65}" description="PID, SMC, SMC + EHGO and HOSMC + EHGO position controllers for the electro-hydraulic rotary actuator, sampled at Ts, with the extended high-gain observer&apos;s estimates as outputs" author="EHRA FMU toolkit developers" version="0.1.0" generationTool="ehra-controller-model (Rust)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="ehra_controller" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
      <DisplayUnit name="cm3" factor="1000000"/>
    </Unit>
    <Unit name="m3/rad">
      <BaseUnit m="3" rad="-1"/>
      <DisplayUnit name="cm3/rev" factor="6283185.307179586"/>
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
    <Float64 name="theta_meas" valueReference="1" description="Measured shaft angle y_k (encoder)" causality="input" variability="continuous" unit="rad" start="0"/>
    <Float64 name="p1_meas" valueReference="2" description="Measured chamber 1 pressure (accepted, not used by the laws)" causality="input" variability="continuous" unit="Pa" start="0"/>
    <Float64 name="p2_meas" valueReference="3" description="Measured chamber 2 pressure (accepted, not used by the laws)" causality="input" variability="continuous" unit="Pa" start="0"/>
    <Float64 name="theta_ref_ext" valueReference="4" description="External reference angle (used when ref_kind = External)" causality="input" variability="continuous" unit="rad" start="0"/>
    <Float64 name="pump_speed_cmd" valueReference="10" description="Pump speed command u_k, saturated at u_max, held until the next sample" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="theta_ref" valueReference="11" description="Reference angle x1d(t_k)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="theta_ref_dot" valueReference="12" description="Reference velocity x1d&apos;" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="theta_ref_ddot" valueReference="13" description="Reference acceleration x1d&apos;&apos;" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Float64 name="theta_ref_dddot" valueReference="14" description="Reference jerk x1d&apos;&apos;&apos;" causality="output" variability="continuous" initial="calculated" unit="rad/s3"/>
    <Float64 name="zeta1_hat" valueReference="15" description="EHGO estimate of the angle" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="zeta2_hat" valueReference="16" description="EHGO estimate of the angular velocity" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="zeta3_hat" valueReference="17" description="EHGO estimate of the angular acceleration x34 + d1" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Float64 name="zeta4_hat" valueReference="18" description="EHGO estimate of the lumped disturbance" causality="output" variability="continuous" initial="calculated" unit="rad/s3"/>
    <Float64 name="s1" valueReference="19" description="Sliding surface s1 = c0*e1 + c1*e2 + e3 of the active law&apos;s states" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Float64 name="s2_hat" valueReference="20" description="Estimate of s2 = s1&apos; + k3*s1 by the chosen s2_estimator" causality="output" variability="continuous" initial="calculated" unit="rad/s3"/>
    <Float64 name="u_r" valueReference="21" description="HOSMC switching state u_r (zero for the other laws)" causality="output" variability="continuous" initial="calculated" unit="rad/s3"/>
    <Float64 name="pump_speed_unsat" valueReference="22" description="Pump speed command before saturation" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="innovation" valueReference="23" description="EHGO innovation y_k - prior angle estimate" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="diff_velocity" valueReference="24" description="Model-free differentiator velocity (the SMC&apos;s state)" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="diff_acceleration" valueReference="25" description="Model-free differentiator acceleration (the SMC&apos;s state)" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Int32 name="controller" valueReference="100" description="Control law: 1 PID (filtered derivative, conditional-integration anti-windup), 2 SMC (model-free differentiator, no observer), 3 SMC_EHGO (sliding mode with the extended high-gain observer), 4 HOSMC_EHGO (higher-order sliding mode with the EHGO, the paper&apos;s proposal)" causality="parameter" variability="fixed" initial="exact" min="1" max="4" start="4"/>
    <Int32 name="timing" valueReference="109" description="When a command reaches the pump: 1 zero_delay (u_k computed from theta_meas at t_k and output at t_k, the paper&apos;s), 2 one_sample_delay (the command output at t_k was computed from theta_meas at t_(k-1) and is held one period: no output depends on a current input, so every master computes the same loop)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="2"/>
    <Float64 name="Ts" valueReference="101" description="Sampling period; any communication step is accepted (samples at t0 + k*Ts with the inputs as set for the step that reaches them)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.01"/>
    <Int32 name="ref_kind" valueReference="102" description="Reference: 1 Sine (ref_amplitude*sin(2*pi*ref_frequency*t) + ref_offset), 2 Step (septic smooth step from ref_offset by ref_amplitude at ref_step_time over ref_rise_time), 3 External (theta_ref_ext through the filter 1/(ref_filter_tau*s + 1)^4)" causality="parameter" variability="fixed" initial="exact" min="1" max="3" start="1"/>
    <Float64 name="ref_amplitude" valueReference="103" description="Sine amplitude, or step height" causality="parameter" variability="fixed" initial="exact" unit="rad" start="1"/>
    <Float64 name="ref_frequency" valueReference="104" description="Sine frequency" causality="parameter" variability="fixed" initial="exact" unit="Hz" start="0.1"/>
    <Float64 name="ref_offset" valueReference="105" description="Sine offset, or value before the step" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="ref_step_time" valueReference="106" description="Start of the step rise" causality="parameter" variability="fixed" initial="exact" unit="s" start="1"/>
    <Float64 name="ref_rise_time" valueReference="107" description="Duration of the smooth step rise" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.5"/>
    <Float64 name="ref_filter_tau" valueReference="108" description="Time constant of the external-reference filter 1/(tau*s + 1)^4" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.05"/>
    <Float64 name="Kp" valueReference="110" description="PID proportional gain [(rad/s)/rad]" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="500"/>
    <Float64 name="Ki" valueReference="111" description="PID integral gain [(rad/s)/(rad*s)]" causality="parameter" variability="fixed" initial="exact" unit="1/s2" start="0"/>
    <Float64 name="Kd" valueReference="112" description="PID derivative gain [(rad/s)/(rad/s)]" causality="parameter" variability="fixed" initial="exact" unit="1" start="50"/>
    <Float64 name="N_d" valueReference="113" description="PID derivative filter bandwidth" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="100"/>
    <Float64 name="c0" valueReference="120" description="Surface gain c0 (p^2 + c1 p + c0 Hurwitz)" causality="parameter" variability="fixed" initial="exact" unit="1/s2" start="280"/>
    <Float64 name="c1" valueReference="121" description="Surface gain c1" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="83.5"/>
    <Float64 name="k3" valueReference="122" description="Gain k3 of s2 = s1&apos; + k3*s1 and of u_eq" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="50"/>
    <Float64 name="eta" valueReference="123" description="Switching gain eta = eta0 + eta1 + eta2" causality="parameter" variability="fixed" initial="exact" unit="rad/s3" start="1000"/>
    <Float64 name="T_hosmc" valueReference="124" description="HOSMC rate T of u_r&apos; = -T*u_r + v (the pole of u_r sits at -T; 1/T is its time constant)" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="1"/>
    <Int32 name="s2_estimator" valueReference="125" description="HOSMC s2 estimate: 1 Innovation (s2_hat = u_r + (M3/Ts)*innovation), 2 FiniteDifference (s2_hat = (s1_k - s1_(k-1))/Ts + k3*s1_k)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="2"/>
    <Float64 name="alpha0" valueReference="130" description="EHGO bandwidth (continuous error poles at -alpha0)" causality="parameter" variability="fixed" initial="exact" unit="1/s" start="80"/>
    <Float64 name="lambda1" valueReference="131" description="EHGO polynomial coefficient lambda1" causality="parameter" variability="fixed" initial="exact" start="4"/>
    <Float64 name="lambda2" valueReference="132" description="EHGO polynomial coefficient lambda2" causality="parameter" variability="fixed" initial="exact" start="6"/>
    <Float64 name="lambda3" valueReference="133" description="EHGO polynomial coefficient lambda3" causality="parameter" variability="fixed" initial="exact" start="4"/>
    <Float64 name="lambda4" valueReference="134" description="EHGO polynomial coefficient lambda4" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="diff_tau" valueReference="135" description="Time constant of the SMC&apos;s model-free differentiator" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.02"/>
    <Float64 name="u_max" valueReference="140" description="Pump speed limit (3000 rpm)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="314.1592653589793"/>
    <Float64 name="J_nom" valueReference="150" description="Nominal load inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="1"/>
    <Float64 name="D_R_nom" valueReference="151" description="Nominal actuator displacement" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" start="4.3831271327507975e-6"/>
    <Float64 name="D_p_nom" valueReference="152" description="Nominal pump displacement" causality="parameter" variability="fixed" initial="exact" unit="m3/rad" start="1.543802947991385e-7"/>
    <Float64 name="beta_e_nom" valueReference="153" description="Nominal effective bulk modulus" causality="parameter" variability="fixed" initial="exact" unit="Pa" start="1.5e9"/>
    <Float64 name="V01_nom" valueReference="154" description="Nominal chamber 1 volume at theta = 0" causality="parameter" variability="fixed" initial="exact" unit="m3" start="4e-5"/>
    <Float64 name="V02_nom" valueReference="155" description="Nominal chamber 2 volume at theta = 0" causality="parameter" variability="fixed" initial="exact" unit="m3" start="4e-5"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="1 4"/>
    <Output valueReference="11" dependencies="4"/>
    <Output valueReference="12" dependencies="4"/>
    <Output valueReference="13" dependencies="4"/>
    <Output valueReference="14" dependencies="4"/>
    <Output valueReference="15" dependencies="1"/>
    <Output valueReference="16" dependencies="1"/>
    <Output valueReference="17" dependencies="1"/>
    <Output valueReference="18" dependencies="1"/>
    <Output valueReference="19" dependencies="1 4"/>
    <Output valueReference="20" dependencies="1 4"/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies="1 4"/>
    <Output valueReference="23" dependencies="1"/>
    <Output valueReference="24" dependencies="1"/>
    <Output valueReference="25" dependencies="1"/>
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
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
  </ModelStructure>
</fmiModelDescription>
