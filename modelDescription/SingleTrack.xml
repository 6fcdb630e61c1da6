<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of truth for SingleTrack.fmu's interface: build.rs parses this file and
     generates the value references, start values and causality tables the Rust code uses. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SingleTrack"
  guid="{9ac86070-c97c-4184-90bd-4137160187e5}"
  description="CTU Prague nonlinear single-track (bicycle) vehicle model: 5 DOF chassis and wheel dynamics, simplified Pacejka tires with traction ellipse, plus ground-frame pose"
  author="vehicle-fmu developers"
  version="0.2.0"
  copyright="Copyright (c) 2026 the vehicle-fmu developers"
  license="MIT OR Apache-2.0"
  generationTool="vehicle-fmu 0.2.0 (Rust; cargo xtask fmu)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <ModelExchange
    modelIdentifier="SingleTrack"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <CoSimulation
    modelIdentifier="SingleTrack"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/><DisplayUnit name="km/h" factor="3.6"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/><DisplayUnit name="deg/s2" factor="57.29577951308232"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad/(kg.m)"><BaseUnit kg="-1" m="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Length"><Real quantity="Length" unit="m"/></SimpleType>
    <SimpleType name="Area"><Real quantity="Area" unit="m2" min="0"/></SimpleType>
    <SimpleType name="Velocity"><Real quantity="Velocity" unit="m/s" displayUnit="km/h"/></SimpleType>
    <SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s2"/></SimpleType>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" displayUnit="deg"/></SimpleType>
    <SimpleType name="AngularVelocity"><Real quantity="AngularVelocity" unit="rad/s" displayUnit="deg/s"/></SimpleType>
    <SimpleType name="AngularAcceleration"><Real quantity="AngularAcceleration" unit="rad/s2" displayUnit="deg/s2"/></SimpleType>
    <SimpleType name="Mass"><Real quantity="Mass" unit="kg" min="0"/></SimpleType>
    <SimpleType name="Inertia"><Real quantity="MomentOfInertia" unit="kg.m2" min="0"/></SimpleType>
    <SimpleType name="Density"><Real quantity="Density" unit="kg/m3" min="0"/></SimpleType>
    <SimpleType name="Force"><Real quantity="Force" unit="N"/></SimpleType>
    <SimpleType name="Torque"><Real quantity="Torque" unit="N.m"/></SimpleType>
    <SimpleType name="RollingResistance"><Real quantity="RollingResistanceCoefficient" unit="rad/(kg.m)" min="0"/></SimpleType>
    <SimpleType name="Time"><Real quantity="Time" unit="s" min="0"/></SimpleType>
    <SimpleType name="Dimensionless"><Real unit="1"/></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: invalid arguments, illegal call sequence, failed steps"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discards: status information the slave does not have (fmi2Get*Status)"/>
    <Category name="logStatusFatal" description="Fatal errors: the instance can no longer be trusted"/>
    <Category name="logStep" description="Integrator statistics of each fmi2DoStep (steps, rejections, RHS and Jacobian evaluations, linear parts of the exponential integrator made)"/>
    <Category name="logCalls" description="Every call of an fmi2 function"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
  <ScalarVariable name="m" valueReference="0" causality="parameter" variability="fixed" initial="exact"
    description="Vehicle mass (Table 2)">
    <Real declaredType="Mass" start="1200" min="100" max="50000" nominal="1500"/>
  </ScalarVariable>
  <ScalarVariable name="I_z" valueReference="1" causality="parameter" variability="fixed" initial="exact"
    description="Yaw moment of inertia about the CG (Table 2, the text's I)">
    <Real declaredType="Inertia" start="2688" min="10" max="1e6" nominal="2500"/>
  </ScalarVariable>
  <ScalarVariable name="l_f" valueReference="2" causality="parameter" variability="fixed" initial="exact"
    description="Distance from the CG to the front axle (Table 2)">
    <Real declaredType="Length" start="1.4" min="0.1" max="10" nominal="1.5"/>
  </ScalarVariable>
  <ScalarVariable name="l_r" valueReference="3" causality="parameter" variability="fixed" initial="exact"
    description="Distance from the CG to the rear axle (Table 2)">
    <Real declaredType="Length" start="1.6" min="0.1" max="10" nominal="1.5"/>
  </ScalarVariable>
  <ScalarVariable name="R_w" valueReference="4" causality="parameter" variability="fixed" initial="exact"
    description="Effective wheel radius (Table 2, the text's p)">
    <Real declaredType="Length" start="0.33" min="0.1" max="2" nominal="0.33"/>
  </ScalarVariable>
  <ScalarVariable name="I_w" valueReference="5" causality="parameter" variability="fixed" initial="exact"
    description="Moment of inertia of one wheel about its spin axis (Table 2)">
    <Real declaredType="Inertia" start="1.0" min="0.1" max="100" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="k_roll" valueReference="6" causality="parameter" variability="fixed" initial="exact"
    description="Rolling-resistance coefficient: the wheel decelerates by k_roll*F_z (Table 2, the text's k)">
    <Real declaredType="RollingResistance" start="0.01" min="0" max="1" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="c_air" valueReference="7" causality="parameter" variability="fixed" initial="exact"
    description="Aerodynamic drag coefficient (Table 2)">
    <Real declaredType="Dimensionless" start="0.3" min="0" max="2" nominal="0.3"/>
  </ScalarVariable>
  <ScalarVariable name="rho_air" valueReference="8" causality="parameter" variability="fixed" initial="exact"
    description="Air density (Table 2)">
    <Real declaredType="Density" start="1.2" min="0" max="2" nominal="1.2"/>
  </ScalarVariable>
  <ScalarVariable name="A_front" valueReference="9" causality="parameter" variability="fixed" initial="exact"
    description="Frontal area of the car (Table 2)">
    <Real declaredType="Area" start="2.0" min="0" max="20" nominal="2"/>
  </ScalarVariable>
  <ScalarVariable name="g" valueReference="10" causality="parameter" variability="fixed" initial="exact"
    description="Gravitational acceleration, used for the static axle loads of eq (11)">
    <Real declaredType="Acceleration" start="9.81" min="0" max="30" nominal="9.81"/>
  </ScalarVariable>
  <ScalarVariable name="B_x_f" valueReference="11" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, longitudinal, front axle (Table 2 c_B,x)">
    <Real declaredType="Dimensionless" start="15" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_x_f" valueReference="12" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, longitudinal, front axle (Table 2 c_C,x)">
    <Real declaredType="Dimensionless" start="1.7" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_x_f" valueReference="13" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), longitudinal, front axle (Table 2 c_D,x)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_x_f" valueReference="14" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, longitudinal, front axle (Table 2 c_E,x)">
    <Real declaredType="Dimensionless" start="-0.5" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_y_f" valueReference="15" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, lateral, front axle (Table 2 c_B,y)">
    <Real declaredType="Dimensionless" start="6.9" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_y_f" valueReference="16" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, lateral, front axle (Table 2 c_C,y)">
    <Real declaredType="Dimensionless" start="1.8" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_y_f" valueReference="17" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), lateral, front axle (Table 2 c_D,y)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_y_f" valueReference="18" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, lateral, front axle (Table 2 c_E,y)">
    <Real declaredType="Dimensionless" start="0.1" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_x_r" valueReference="19" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, longitudinal, rear axle (Table 2 c_B,x)">
    <Real declaredType="Dimensionless" start="15" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_x_r" valueReference="20" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, longitudinal, rear axle (Table 2 c_C,x)">
    <Real declaredType="Dimensionless" start="1.7" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_x_r" valueReference="21" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), longitudinal, rear axle (Table 2 c_D,x)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_x_r" valueReference="22" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, longitudinal, rear axle (Table 2 c_E,x)">
    <Real declaredType="Dimensionless" start="-0.5" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_y_r" valueReference="23" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, lateral, rear axle (Table 2 c_B,y)">
    <Real declaredType="Dimensionless" start="6.9" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_y_r" valueReference="24" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, lateral, rear axle (Table 2 c_C,y)">
    <Real declaredType="Dimensionless" start="1.8" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_y_r" valueReference="25" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), lateral, rear axle (Table 2 c_D,y)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_y_r" valueReference="26" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, lateral, rear axle (Table 2 c_E,y)">
    <Real declaredType="Dimensionless" start="0.1" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="delta_f" valueReference="27" causality="input" variability="continuous"
    description="Road-wheel steering angle of the front axle, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="delta_r" valueReference="28" causality="input" variability="continuous"
    description="Road-wheel steering angle of the rear axle, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_f" valueReference="29" causality="input" variability="continuous"
    description="Drive torque on the front wheel (axle); negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_f" valueReference="30" causality="input" variability="continuous"
    description="Brake torque on the front wheel (axle), >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_r" valueReference="31" causality="input" variability="continuous"
    description="Drive torque on the rear wheel (axle); negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_r" valueReference="32" causality="input" variability="continuous"
    description="Brake torque on the rear wheel (axle), >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="mu" valueReference="33" causality="input" variability="continuous"
    description="Road friction coefficient; it scales the Magic Formula peak factors D and the traction-ellipse limits">
    <Real declaredType="Dimensionless" start="1" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="v" valueReference="34" causality="output" variability="continuous" initial="calculated"
    description="Speed of the CG, sqrt(v_x^2+v_y^2); its initial value is the parameter v_init">
    <Real declaredType="Velocity" min="-250" max="250"/>
  </ScalarVariable>
  <ScalarVariable name="beta" valueReference="35" causality="output" variability="continuous" initial="calculated"
    description="Vehicle side-slip angle atan2(v_y, v_x); its initial value is the parameter beta_init">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="r" valueReference="36" causality="output" variability="continuous" initial="calculated"
    description="Yaw rate; its initial value is the parameter r_init">
    <Real declaredType="AngularVelocity" min="-20" max="20"/>
  </ScalarVariable>
  <ScalarVariable name="omega_f" valueReference="37" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the front wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="omega_r" valueReference="38" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the rear wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="x" valueReference="39" causality="output" variability="continuous" initial="calculated"
    description="Ground-frame x position of the CG; its initial value is the parameter x_init">
    <Real declaredType="Length"/>
  </ScalarVariable>
  <ScalarVariable name="y" valueReference="40" causality="output" variability="continuous" initial="calculated"
    description="Ground-frame y position of the CG; its initial value is the parameter y_init">
    <Real declaredType="Length"/>
  </ScalarVariable>
  <ScalarVariable name="psi" valueReference="41" causality="output" variability="continuous" initial="calculated"
    description="Yaw angle (heading of the body x axis in the ground frame); its initial value is the parameter psi_init">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="v_x" valueReference="42" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal velocity of the CG in the body frame, v*cos(beta)">
    <Real declaredType="Velocity" min="-150" max="150"/>
  </ScalarVariable>
  <ScalarVariable name="v_y" valueReference="43" causality="output" variability="continuous" initial="calculated"
    description="Lateral velocity of the CG in the body frame, v*sin(beta)">
    <Real declaredType="Velocity" min="-150" max="150"/>
  </ScalarVariable>
  <ScalarVariable name="a_x" valueReference="44" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal CG acceleration in the body frame, centripetal part included: dv_x/dt - r*v_y">
    <Real declaredType="Acceleration"/>
  </ScalarVariable>
  <ScalarVariable name="a_y" valueReference="45" causality="output" variability="continuous" initial="calculated"
    description="Lateral CG acceleration in the body frame, centripetal part included: dv_y/dt + r*v_x">
    <Real declaredType="Acceleration"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_f" valueReference="46" causality="output" variability="continuous" initial="calculated"
    description="Front tire slip angle, eq (20)">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_r" valueReference="47" causality="output" variability="continuous" initial="calculated"
    description="Rear tire slip angle, eq (21)">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_f" valueReference="48" causality="output" variability="continuous" initial="calculated"
    description="Front longitudinal slip ratio, eq (22), in [-1, 1]">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_r" valueReference="49" causality="output" variability="continuous" initial="calculated"
    description="Rear longitudinal slip ratio, eq (22), in [-1, 1]">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_f" valueReference="50" causality="output" variability="continuous" initial="calculated"
    description="Front longitudinal tire force in the wheel frame, after the traction ellipse">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_f" valueReference="51" causality="output" variability="continuous" initial="calculated"
    description="Front lateral tire force in the wheel frame, after the traction ellipse">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_r" valueReference="52" causality="output" variability="continuous" initial="calculated"
    description="Rear longitudinal tire force in the wheel frame, after the traction ellipse">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_r" valueReference="53" causality="output" variability="continuous" initial="calculated"
    description="Rear lateral tire force in the wheel frame, after the traction ellipse">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="v_low" valueReference="54" causality="parameter" variability="fixed" initial="exact"
    description="Low-speed threshold: below 2*v_low the slip denominators |v_xw| and max(|omega R_w|, |v_xw|) are floored smoothly at v_low + s^2/(4 v_low); above it the seed equations hold exactly">
    <Real declaredType="Velocity" start="0.5" min="0" max="10" nominal="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="t_stick" valueReference="55" causality="parameter" variability="fixed" initial="exact"
    description="Relaxation time of a wheel held by brake and rolling resistance (dry friction): a held wheel's residual speed decays as exp(-t/t_stick)">
    <Real declaredType="Time" start="1e-4" min="1e-6" max="1" nominal="1e-4"/>
  </ScalarVariable>
  <ScalarVariable name="der(v_x)" valueReference="56" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state v_x (body-frame longitudinal velocity)">
    <Real declaredType="Acceleration" derivative="43"/>
  </ScalarVariable>
  <ScalarVariable name="der(v_y)" valueReference="57" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state v_y (body-frame lateral velocity)">
    <Real declaredType="Acceleration" derivative="44"/>
  </ScalarVariable>
  <ScalarVariable name="der(r)" valueReference="58" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state r: the yaw acceleration">
    <Real declaredType="AngularAcceleration" derivative="37"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_f)" valueReference="59" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_f: the front wheel's angular acceleration">
    <Real declaredType="AngularAcceleration" derivative="38"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_r)" valueReference="60" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_r: the rear wheel's angular acceleration">
    <Real declaredType="AngularAcceleration" derivative="39"/>
  </ScalarVariable>
  <ScalarVariable name="der(x)" valueReference="61" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state x: the ground-frame x velocity of the CG">
    <Real declaredType="Velocity" derivative="40"/>
  </ScalarVariable>
  <ScalarVariable name="der(y)" valueReference="62" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state y: the ground-frame y velocity of the CG">
    <Real declaredType="Velocity" derivative="41"/>
  </ScalarVariable>
  <ScalarVariable name="der(psi)" valueReference="63" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state psi (equal to the yaw rate r)">
    <Real declaredType="AngularVelocity" derivative="42"/>
  </ScalarVariable>
  <ScalarVariable name="v_init" valueReference="64" causality="parameter" variability="fixed" initial="exact"
    description="Initial speed of the CG at the start time, sqrt(v_x^2+v_y^2) (negative: reversing); with beta_init it sets the initial v_x and v_y">
    <Real declaredType="Velocity" start="20" min="-150" max="150" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="beta_init" valueReference="65" causality="parameter" variability="fixed" initial="exact"
    description="Initial vehicle side-slip angle atan2(v_y, v_x) at the start time">
    <Real declaredType="Angle" start="0" min="-3.141592653589793" max="3.141592653589793" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="r_init" valueReference="66" causality="parameter" variability="fixed" initial="exact"
    description="Initial yaw rate at the start time">
    <Real declaredType="AngularVelocity" start="0" min="-20" max="20" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="x_init" valueReference="67" causality="parameter" variability="fixed" initial="exact"
    description="Initial ground-frame x position of the CG at the start time">
    <Real declaredType="Length" start="0" min="-1e7" max="1e7" nominal="100"/>
  </ScalarVariable>
  <ScalarVariable name="y_init" valueReference="68" causality="parameter" variability="fixed" initial="exact"
    description="Initial ground-frame y position of the CG at the start time">
    <Real declaredType="Length" start="0" min="-1e7" max="1e7" nominal="100"/>
  </ScalarVariable>
  <ScalarVariable name="psi_init" valueReference="69" causality="parameter" variability="fixed" initial="exact"
    description="Initial yaw angle (heading of the body x axis in the ground frame) at the start time">
    <Real declaredType="Angle" start="0" min="-6.283185307179586" max="6.283185307179586" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="fixed_steps" valueReference="70" causality="parameter" variability="fixed" initial="exact"
    description="Co-simulation's fixed-step real-time mode, in ETDRK4 steps per communication step: 0 (default) integrates under error control at the experiment's tolerance; n = 1..1000 takes exactly n equal ETDRK4 steps per fmi2DoStep with one linearization at its start, no error control and no fallback, for a bounded, constant CPU time per call (HIL, driving simulators). Model exchange ignores it">
    <Integer start="0" min="0" max="1000"/>
  </ScalarVariable>
  </ModelVariables>
  <!-- Dependencies: Outputs and Derivatives on the continuous states and inputs, exactly
       the sparsity of the exact Jacobian (tests/derivatives.rs checks both directions);
       InitialUnknowns on the inputs and the initial conditions (the parameters *_init)
       they are computed from, and, where the model's forces enter, conservatively on
       every parameter. -->
  <ModelStructure>
    <Outputs>
      <Unknown index="35" dependencies="43 44"/>
      <Unknown index="36" dependencies="43 44"/>
      <Unknown index="37" dependencies="37"/>
      <Unknown index="38" dependencies="38"/>
      <Unknown index="39" dependencies="39"/>
      <Unknown index="40" dependencies="40"/>
      <Unknown index="41" dependencies="41"/>
      <Unknown index="42" dependencies="42"/>
      <Unknown index="43" dependencies="43"/>
      <Unknown index="44" dependencies="44"/>
      <Unknown index="45" dependencies="28 29 34 37 38 39 43 44"/>
      <Unknown index="46" dependencies="28 29 34 37 38 39 43 44"/>
      <Unknown index="47" dependencies="28 37 43 44"/>
      <Unknown index="48" dependencies="29 37 43 44"/>
      <Unknown index="49" dependencies="28 37 38 43 44"/>
      <Unknown index="50" dependencies="29 37 39 43 44"/>
      <Unknown index="51" dependencies="28 34 37 38 43 44"/>
      <Unknown index="52" dependencies="28 34 37 38 43 44"/>
      <Unknown index="53" dependencies="29 34 37 39 43 44"/>
      <Unknown index="54" dependencies="29 34 37 39 43 44"/>
    </Outputs>
    <Derivatives>
      <Unknown index="57" dependencies="28 29 34 37 38 39 43 44"/>
      <Unknown index="58" dependencies="28 29 34 37 38 39 43 44"/>
      <Unknown index="59" dependencies="28 29 34 37 38 39 43 44"/>
      <Unknown index="60" dependencies="28 30 31 34 37 38 43 44"/>
      <Unknown index="61" dependencies="29 32 33 34 37 39 43 44"/>
      <Unknown index="62" dependencies="42 43 44"/>
      <Unknown index="63" dependencies="42 43 44"/>
      <Unknown index="64" dependencies="37"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="35" dependencies="65 66"/>
      <Unknown index="36" dependencies="65 66"/>
      <Unknown index="37" dependencies="67"/>
      <Unknown index="38" dependencies="3 5 28 65 66 67"/>
      <Unknown index="39" dependencies="4 5 29 65 66 67"/>
      <Unknown index="40" dependencies="68"/>
      <Unknown index="41" dependencies="69"/>
      <Unknown index="42" dependencies="70"/>
      <Unknown index="43" dependencies="65 66"/>
      <Unknown index="44" dependencies="65 66"/>
      <Unknown index="45" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="46" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="47" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 55 56 65 66 67 68 69 70"/>
      <Unknown index="48" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 55 56 65 66 67 68 69 70"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 55 56 65 66 67 68 69 70"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 55 56 65 66 67 68 69 70"/>
      <Unknown index="51" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="52" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 30 31 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 29 32 33 34 55 56 65 66 67 68 69 70"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 55 56 65 66 67 68 69 70"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 55 56 65 66 67 68 69 70"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 55 56 65 66 67 68 69 70"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
