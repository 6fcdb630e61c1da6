<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of truth for DoubleTrack.fmu's interface: build.rs parses this file and
     generates the value references, start values and causality tables the Rust code uses. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DoubleTrack"
  guid="{13e7d4c3-fb07-4039-b028-7c1bdf9b8d12}"
  description="Berntorp (Lund 2013) double-track vehicle model: yaw, roll and pitch chassis by Kane's equations, four wheels with spin dynamics, load transfer, Magic Formula or HSRI tires with selectable combined slip"
  author="vehicle-fmu developers"
  version="0.2.0"
  copyright="Copyright (c) 2026 the vehicle-fmu developers"
  license="MIT OR Apache-2.0"
  generationTool="vehicle-fmu 0.2.0 (Rust; cargo xtask fmu)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <ModelExchange
    modelIdentifier="DoubleTrack"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <CoSimulation
    modelIdentifier="DoubleTrack"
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
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N/rad"><BaseUnit kg="1" m="1" s="-2" rad="-1"/></Unit>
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
    <SimpleType name="RotationalStiffness"><Real quantity="RotationalStiffness" unit="N.m/rad" min="0"/></SimpleType>
    <SimpleType name="RotationalDamping"><Real quantity="RotationalDampingCoefficient" unit="N.m.s/rad" min="0"/></SimpleType>
    <SimpleType name="CorneringStiffness"><Real quantity="CorneringStiffness" unit="N/rad"/></SimpleType>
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
    description="Vehicle mass, all of it in the sprung body (CTU Table 2)">
    <Real declaredType="Mass" start="1200" min="100" max="50000" nominal="1500"/>
  </ScalarVariable>
  <ScalarVariable name="I_xx" valueReference="1" causality="parameter" variability="fixed" initial="exact"
    description="Roll moment of inertia about the CG (compact car; physics notes: default vehicle)">
    <Real declaredType="Inertia" start="450" min="10" max="1e5" nominal="500"/>
  </ScalarVariable>
  <ScalarVariable name="I_yy" valueReference="2" causality="parameter" variability="fixed" initial="exact"
    description="Pitch moment of inertia about the CG (compact car; physics notes: default vehicle)">
    <Real declaredType="Inertia" start="2100" min="10" max="1e6" nominal="2000"/>
  </ScalarVariable>
  <ScalarVariable name="I_zz" valueReference="3" causality="parameter" variability="fixed" initial="exact"
    description="Yaw moment of inertia about the CG (CTU Table 2)">
    <Real declaredType="Inertia" start="2688" min="10" max="1e6" nominal="2500"/>
  </ScalarVariable>
  <ScalarVariable name="l_f" valueReference="4" causality="parameter" variability="fixed" initial="exact"
    description="Distance from the CG to the front axle (CTU Table 2)">
    <Real declaredType="Length" start="1.4" min="0.1" max="10" nominal="1.5"/>
  </ScalarVariable>
  <ScalarVariable name="l_r" valueReference="5" causality="parameter" variability="fixed" initial="exact"
    description="Distance from the CG to the rear axle (CTU Table 2)">
    <Real declaredType="Length" start="1.6" min="0.1" max="10" nominal="1.5"/>
  </ScalarVariable>
  <ScalarVariable name="w_f" valueReference="6" causality="parameter" variability="fixed" initial="exact"
    description="Front half track: lateral distance from the centre line to a front wheel (compact car, 1.50 m track); must be > 0 when h > 0, and 0 only for the single-track limit h = 0 with a level start">
    <Real declaredType="Length" start="0.75" min="0" max="2" nominal="0.75"/>
  </ScalarVariable>
  <ScalarVariable name="w_r" valueReference="7" causality="parameter" variability="fixed" initial="exact"
    description="Rear half track (compact car, 1.50 m track); must be > 0 when h > 0, and 0 only for the single-track limit h = 0 with a level start">
    <Real declaredType="Length" start="0.75" min="0" max="2" nominal="0.75"/>
  </ScalarVariable>
  <ScalarVariable name="h" valueReference="8" causality="parameter" variability="fixed" initial="exact"
    description="CG height above the roll and pitch axes, which lie on the ground (compact car)">
    <Real declaredType="Length" start="0.5" min="0" max="3" nominal="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="K_phi" valueReference="9" causality="parameter" variability="fixed" initial="exact"
    description="Roll stiffness of the suspension (gives about 5 deg/g roll gradient)">
    <Real declaredType="RotationalStiffness" start="70000" min="1000" max="1e7" nominal="70000"/>
  </ScalarVariable>
  <ScalarVariable name="D_phi" valueReference="10" causality="parameter" variability="fixed" initial="exact"
    description="Roll damping of the suspension (damping ratio about 0.3)">
    <Real declaredType="RotationalDamping" start="4000" min="0" max="1e6" nominal="4000"/>
  </ScalarVariable>
  <ScalarVariable name="K_theta" valueReference="11" causality="parameter" variability="fixed" initial="exact"
    description="Pitch stiffness of the suspension (gives about 2 deg/g pitch gradient)">
    <Real declaredType="RotationalStiffness" start="175000" min="1000" max="1e7" nominal="175000"/>
  </ScalarVariable>
  <ScalarVariable name="D_theta" valueReference="12" causality="parameter" variability="fixed" initial="exact"
    description="Pitch damping of the suspension (damping ratio about 0.3)">
    <Real declaredType="RotationalDamping" start="12000" min="0" max="1e6" nominal="12000"/>
  </ScalarVariable>
  <ScalarVariable name="R_w" valueReference="13" causality="parameter" variability="fixed" initial="exact"
    description="Effective wheel radius, all four wheels (CTU Table 2)">
    <Real declaredType="Length" start="0.33" min="0.1" max="2" nominal="0.33"/>
  </ScalarVariable>
  <ScalarVariable name="I_w" valueReference="14" causality="parameter" variability="fixed" initial="exact"
    description="Spin moment of inertia of one wheel (CTU Table 2)">
    <Real declaredType="Inertia" start="1.0" min="0.1" max="100" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="k_roll" valueReference="15" causality="parameter" variability="fixed" initial="exact"
    description="Rolling-resistance coefficient: a rolling wheel decelerates by k_roll*F_z (CTU Table 2)">
    <Real declaredType="RollingResistance" start="0.01" min="0" max="1" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="c_air" valueReference="16" causality="parameter" variability="fixed" initial="exact"
    description="Aerodynamic drag coefficient (CTU Table 2)">
    <Real declaredType="Dimensionless" start="0.3" min="0" max="2" nominal="0.3"/>
  </ScalarVariable>
  <ScalarVariable name="rho_air" valueReference="17" causality="parameter" variability="fixed" initial="exact"
    description="Air density (CTU Table 2)">
    <Real declaredType="Density" start="1.2" min="0" max="2" nominal="1.2"/>
  </ScalarVariable>
  <ScalarVariable name="A_front" valueReference="18" causality="parameter" variability="fixed" initial="exact"
    description="Frontal area (CTU Table 2)">
    <Real declaredType="Area" start="2.0" min="0" max="20" nominal="2"/>
  </ScalarVariable>
  <ScalarVariable name="g" valueReference="19" causality="parameter" variability="fixed" initial="exact"
    description="Gravitational acceleration">
    <Real declaredType="Acceleration" start="9.81" min="0" max="30" nominal="9.81"/>
  </ScalarVariable>
  <ScalarVariable name="B_x_f" valueReference="20" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, longitudinal, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="15" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_x_f" valueReference="21" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, longitudinal, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1.7" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_x_f" valueReference="22" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), longitudinal, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_x_f" valueReference="23" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, longitudinal, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="-0.5" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_y_f" valueReference="24" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, lateral, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="6.9" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_y_f" valueReference="25" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, lateral, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1.8" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_y_f" valueReference="26" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), lateral, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_y_f" valueReference="27" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, lateral, front wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="0.1" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_x_r" valueReference="28" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, longitudinal, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="15" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_x_r" valueReference="29" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, longitudinal, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1.7" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_x_r" valueReference="30" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), longitudinal, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_x_r" valueReference="31" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, longitudinal, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="-0.5" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="B_y_r" valueReference="32" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula stiffness factor, lateral, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="6.9" min="0.1" max="50" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="C_y_r" valueReference="33" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula shape factor, lateral, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1.8" min="0.1" max="5" nominal="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="D_y_r" valueReference="34" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula peak factor (friction coefficient; multiplied by mu and F_z), lateral, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="E_y_r" valueReference="35" causality="parameter" variability="fixed" initial="exact"
    description="Magic Formula curvature factor, lateral, rear wheels (CTU Table 2)">
    <Real declaredType="Dimensionless" start="0.1" min="-10" max="1" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="C_alpha_f" valueReference="36" causality="parameter" variability="fixed" initial="exact"
    description="HSRI cornering stiffness of one front tire (the Magic Formula's B*C*D*F_z at the static load)">
    <Real declaredType="CorneringStiffness" start="39000" min="1000" max="1e6" nominal="40000"/>
  </ScalarVariable>
  <ScalarVariable name="C_alpha_r" valueReference="37" causality="parameter" variability="fixed" initial="exact"
    description="HSRI cornering stiffness of one rear tire (the Magic Formula's B*C*D*F_z at the static load)">
    <Real declaredType="CorneringStiffness" start="34100" min="1000" max="1e6" nominal="40000"/>
  </ScalarVariable>
  <ScalarVariable name="C_lambda_f" valueReference="38" causality="parameter" variability="fixed" initial="exact"
    description="HSRI longitudinal slip stiffness of one front tire (Magic Formula's B*C*D*F_z at the static load)">
    <Real declaredType="Force" start="80000" min="1000" max="1e6" nominal="80000"/>
  </ScalarVariable>
  <ScalarVariable name="C_lambda_r" valueReference="39" causality="parameter" variability="fixed" initial="exact"
    description="HSRI longitudinal slip stiffness of one rear tire (Magic Formula's B*C*D*F_z at the static load)">
    <Real declaredType="Force" start="70000" min="1000" max="1e6" nominal="80000"/>
  </ScalarVariable>
  <ScalarVariable name="r_Bx1" valueReference="40" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (28): B_alpha = r_Bx1*cos(atan(r_Bx2*lambda)); a .tir file's RBX1">
    <Real declaredType="Dimensionless" start="13.046" min="0" max="100" nominal="13"/>
  </ScalarVariable>
  <ScalarVariable name="r_Bx2" valueReference="41" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (28); a .tir file's RBX2">
    <Real declaredType="Dimensionless" start="9.718" min="0" max="100" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="r_Cx1" valueReference="42" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (29): G_alpha = cos(r_Cx1*atan(B_alpha*alpha)); a .tir file's RCX1">
    <Real declaredType="Dimensionless" start="0.9995" min="0" max="2" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="r_By1" valueReference="43" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (31): B_lambda = r_By1*cos(atan(r_By2*(alpha - r_By3))); a .tir file's RBY1">
    <Real declaredType="Dimensionless" start="10.622" min="0" max="100" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="r_By2" valueReference="44" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (31); a .tir file's RBY2">
    <Real declaredType="Dimensionless" start="7.82" min="0" max="100" nominal="8"/>
  </ScalarVariable>
  <ScalarVariable name="r_By3" valueReference="45" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (31): slip-angle shift (the text's B_lambda,i); a .tir file's RBY3 with its sign flipped, since a .tir file (ISO) measures the slip angle the other way round">
    <Real declaredType="Angle" start="-0.002037" min="-0.5" max="0.5" nominal="0.002"/>
  </ScalarVariable>
  <ScalarVariable name="r_Cy1" valueReference="46" causality="parameter" variability="fixed" initial="exact"
    description="Weighting functions, eq (32): G_lambda = cos(r_Cy1*atan(B_lambda*lambda)); a .tir file's RCY1">
    <Real declaredType="Dimensionless" start="1.0587" min="0" max="2" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="v_low" valueReference="47" causality="parameter" variability="fixed" initial="exact"
    description="Low-speed threshold: below 2*v_low the slip denominators are floored smoothly at v_low + s^2/(4 v_low); above it the equations hold exactly">
    <Real declaredType="Velocity" start="0.5" min="0" max="10" nominal="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="t_stick" valueReference="48" causality="parameter" variability="fixed" initial="exact"
    description="Relaxation time of a wheel held by brake and rolling resistance (dry friction)">
    <Real declaredType="Time" start="0.0001" min="1e-6" max="1" nominal="1e-4"/>
  </ScalarVariable>
  <ScalarVariable name="tire_model" valueReference="49" causality="parameter" variability="fixed" initial="exact"
    description="Tire model: 1 MagicFormula (eq 23), 2 HSRI (eq 24, Dugoff)">
    <Integer start="1" min="1" max="2"/>
  </ScalarVariable>
  <ScalarVariable name="combined_slip" valueReference="50" causality="parameter" variability="fixed" initial="exact"
    description="Combined-slip method: 1 None (pure slip), 2 FrictionEllipse (eqs 26-27), 3 WeightingFunctions (eqs 28-33), 4 TractionEllipse (CTU eqs 13-17)">
    <Integer start="4" min="1" max="4"/>
  </ScalarVariable>
  <ScalarVariable name="delta_fl" valueReference="51" causality="input" variability="continuous"
    description="Road-wheel steering angle of the front-left wheel, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="delta_fr" valueReference="52" causality="input" variability="continuous"
    description="Road-wheel steering angle of the front-right wheel, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="delta_rl" valueReference="53" causality="input" variability="continuous"
    description="Road-wheel steering angle of the rear-left wheel, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="delta_rr" valueReference="54" causality="input" variability="continuous"
    description="Road-wheel steering angle of the rear-right wheel, positive to the left">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_fl" valueReference="55" causality="input" variability="continuous"
    description="Drive torque on the front-left wheel; negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_fr" valueReference="56" causality="input" variability="continuous"
    description="Drive torque on the front-right wheel; negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_rl" valueReference="57" causality="input" variability="continuous"
    description="Drive torque on the rear-left wheel; negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_drive_rr" valueReference="58" causality="input" variability="continuous"
    description="Drive torque on the rear-right wheel; negative values drive backwards">
    <Real declaredType="Torque" start="0" min="-100000" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_fl" valueReference="59" causality="input" variability="continuous"
    description="Brake torque on the front-left wheel, >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_fr" valueReference="60" causality="input" variability="continuous"
    description="Brake torque on the front-right wheel, >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_rl" valueReference="61" causality="input" variability="continuous"
    description="Brake torque on the rear-left wheel, >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="tau_brake_rr" valueReference="62" causality="input" variability="continuous"
    description="Brake torque on the rear-right wheel, >= 0; it opposes the wheel's rotation">
    <Real declaredType="Torque" start="0" min="0" max="100000"/>
  </ScalarVariable>
  <ScalarVariable name="mu_fl" valueReference="63" causality="input" variability="continuous"
    description="Road friction coefficient under the front-left wheel (split-mu)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="mu_fr" valueReference="64" causality="input" variability="continuous"
    description="Road friction coefficient under the front-right wheel (split-mu)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="mu_rl" valueReference="65" causality="input" variability="continuous"
    description="Road friction coefficient under the rear-left wheel (split-mu)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="mu_rr" valueReference="66" causality="input" variability="continuous"
    description="Road friction coefficient under the rear-right wheel (split-mu)">
    <Real declaredType="Dimensionless" start="1" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="v" valueReference="67" causality="output" variability="continuous" initial="calculated"
    description="Speed of the vehicle-frame origin O (on the ground below the CG), sqrt(v_x^2+v_y^2); its initial value is the parameter v_init">
    <Real declaredType="Velocity" min="-250" max="250"/>
  </ScalarVariable>
  <ScalarVariable name="beta" valueReference="68" causality="output" variability="continuous" initial="calculated"
    description="Side-slip angle atan2(v_y, v_x); its initial value is the parameter beta_init">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="r" valueReference="69" causality="output" variability="continuous" initial="calculated"
    description="Yaw rate; its initial value is the parameter r_init">
    <Real declaredType="AngularVelocity" min="-20" max="20"/>
  </ScalarVariable>
  <ScalarVariable name="phi" valueReference="70" causality="output" variability="continuous" initial="calculated"
    description="Roll angle, positive when the body leans to the right (as in a left turn); its initial value is the parameter phi_init">
    <Real declaredType="Angle" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="p" valueReference="71" causality="output" variability="continuous" initial="calculated"
    description="Roll rate d(phi)/dt; its initial value is the parameter p_init">
    <Real declaredType="AngularVelocity" min="-20" max="20"/>
  </ScalarVariable>
  <ScalarVariable name="theta" valueReference="72" causality="output" variability="continuous" initial="calculated"
    description="Pitch angle, positive nose down (as under braking); its initial value is the parameter theta_init">
    <Real declaredType="Angle" min="-1.5707963267948966" max="1.5707963267948966"/>
  </ScalarVariable>
  <ScalarVariable name="q" valueReference="73" causality="output" variability="continuous" initial="calculated"
    description="Pitch rate d(theta)/dt; its initial value is the parameter q_init">
    <Real declaredType="AngularVelocity" min="-20" max="20"/>
  </ScalarVariable>
  <ScalarVariable name="omega_fl" valueReference="74" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the front-left wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="omega_fr" valueReference="75" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the front-right wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="omega_rl" valueReference="76" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the rear-left wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="omega_rr" valueReference="77" causality="output" variability="continuous" initial="calculated"
    description="Angular velocity of the rear-right wheel; starts free-rolling (zero slip)">
    <Real declaredType="AngularVelocity" min="-10000" max="10000"/>
  </ScalarVariable>
  <ScalarVariable name="x" valueReference="78" causality="output" variability="continuous" initial="calculated"
    description="Ground-frame x position of O; its initial value is the parameter x_init">
    <Real declaredType="Length"/>
  </ScalarVariable>
  <ScalarVariable name="y" valueReference="79" causality="output" variability="continuous" initial="calculated"
    description="Ground-frame y position of O; its initial value is the parameter y_init">
    <Real declaredType="Length"/>
  </ScalarVariable>
  <ScalarVariable name="psi" valueReference="80" causality="output" variability="continuous" initial="calculated"
    description="Yaw angle; its initial value is the parameter psi_init">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="v_x" valueReference="81" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal velocity of O in the vehicle frame">
    <Real declaredType="Velocity" min="-150" max="150"/>
  </ScalarVariable>
  <ScalarVariable name="v_y" valueReference="82" causality="output" variability="continuous" initial="calculated"
    description="Lateral velocity of O in the vehicle frame">
    <Real declaredType="Velocity" min="-150" max="150"/>
  </ScalarVariable>
  <ScalarVariable name="a_x" valueReference="83" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal CG acceleration in the vehicle frame (all horizontal forces over m)">
    <Real declaredType="Acceleration"/>
  </ScalarVariable>
  <ScalarVariable name="a_y" valueReference="84" causality="output" variability="continuous" initial="calculated"
    description="Lateral CG acceleration in the vehicle frame (all horizontal forces over m)">
    <Real declaredType="Acceleration"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_fl" valueReference="85" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal tire force of the front-left wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_fl" valueReference="86" causality="output" variability="continuous" initial="calculated"
    description="Lateral tire force of the front-left wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_z_fl" valueReference="87" causality="output" variability="continuous" initial="calculated"
    description="Vertical load of the front-left wheel: static plus roll and pitch transfer, clamped at 0">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_fl" valueReference="88" causality="output" variability="continuous" initial="calculated"
    description="Slip angle of the front-left tire">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_fl" valueReference="89" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal slip ratio of the front-left tire">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="lift_fl" valueReference="90" causality="output" variability="continuous" initial="calculated"
    description="1 while the front-left wheel is lifted off (its load would be negative and is clamped to 0), else 0">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_fr" valueReference="91" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal tire force of the front-right wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_fr" valueReference="92" causality="output" variability="continuous" initial="calculated"
    description="Lateral tire force of the front-right wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_z_fr" valueReference="93" causality="output" variability="continuous" initial="calculated"
    description="Vertical load of the front-right wheel: static plus roll and pitch transfer, clamped at 0">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_fr" valueReference="94" causality="output" variability="continuous" initial="calculated"
    description="Slip angle of the front-right tire">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_fr" valueReference="95" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal slip ratio of the front-right tire">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="lift_fr" valueReference="96" causality="output" variability="continuous" initial="calculated"
    description="1 while the front-right wheel is lifted off (its load would be negative and is clamped to 0), else 0">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_rl" valueReference="97" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal tire force of the rear-left wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_rl" valueReference="98" causality="output" variability="continuous" initial="calculated"
    description="Lateral tire force of the rear-left wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_z_rl" valueReference="99" causality="output" variability="continuous" initial="calculated"
    description="Vertical load of the rear-left wheel: static plus roll and pitch transfer, clamped at 0">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_rl" valueReference="100" causality="output" variability="continuous" initial="calculated"
    description="Slip angle of the rear-left tire">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_rl" valueReference="101" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal slip ratio of the rear-left tire">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="lift_rl" valueReference="102" causality="output" variability="continuous" initial="calculated"
    description="1 while the rear-left wheel is lifted off (its load would be negative and is clamped to 0), else 0">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="F_x_rr" valueReference="103" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal tire force of the rear-right wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_y_rr" valueReference="104" causality="output" variability="continuous" initial="calculated"
    description="Lateral tire force of the rear-right wheel, wheel frame">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="F_z_rr" valueReference="105" causality="output" variability="continuous" initial="calculated"
    description="Vertical load of the rear-right wheel: static plus roll and pitch transfer, clamped at 0">
    <Real declaredType="Force"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_rr" valueReference="106" causality="output" variability="continuous" initial="calculated"
    description="Slip angle of the rear-right tire">
    <Real declaredType="Angle"/>
  </ScalarVariable>
  <ScalarVariable name="lambda_rr" valueReference="107" causality="output" variability="continuous" initial="calculated"
    description="Longitudinal slip ratio of the rear-right tire">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="lift_rr" valueReference="108" causality="output" variability="continuous" initial="calculated"
    description="1 while the rear-right wheel is lifted off (its load would be negative and is clamped to 0), else 0">
    <Real declaredType="Dimensionless"/>
  </ScalarVariable>
  <ScalarVariable name="der(v_x)" valueReference="109" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state v_x">
    <Real declaredType="Acceleration" derivative="82"/>
  </ScalarVariable>
  <ScalarVariable name="der(v_y)" valueReference="110" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state v_y">
    <Real declaredType="Acceleration" derivative="83"/>
  </ScalarVariable>
  <ScalarVariable name="der(r)" valueReference="111" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state r">
    <Real declaredType="AngularAcceleration" derivative="70"/>
  </ScalarVariable>
  <ScalarVariable name="der(phi)" valueReference="112" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state phi">
    <Real declaredType="AngularVelocity" derivative="71"/>
  </ScalarVariable>
  <ScalarVariable name="der(p)" valueReference="113" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state p">
    <Real declaredType="AngularAcceleration" derivative="72"/>
  </ScalarVariable>
  <ScalarVariable name="der(theta)" valueReference="114" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state theta">
    <Real declaredType="AngularVelocity" derivative="73"/>
  </ScalarVariable>
  <ScalarVariable name="der(q)" valueReference="115" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state q">
    <Real declaredType="AngularAcceleration" derivative="74"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_fl)" valueReference="116" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_fl">
    <Real declaredType="AngularAcceleration" derivative="75"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_fr)" valueReference="117" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_fr">
    <Real declaredType="AngularAcceleration" derivative="76"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_rl)" valueReference="118" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_rl">
    <Real declaredType="AngularAcceleration" derivative="77"/>
  </ScalarVariable>
  <ScalarVariable name="der(omega_rr)" valueReference="119" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state omega_rr">
    <Real declaredType="AngularAcceleration" derivative="78"/>
  </ScalarVariable>
  <ScalarVariable name="der(x)" valueReference="120" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state x">
    <Real declaredType="Velocity" derivative="79"/>
  </ScalarVariable>
  <ScalarVariable name="der(y)" valueReference="121" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state y">
    <Real declaredType="Velocity" derivative="80"/>
  </ScalarVariable>
  <ScalarVariable name="der(psi)" valueReference="122" causality="local" variability="continuous" initial="calculated"
    description="Time derivative of the continuous state psi">
    <Real declaredType="AngularVelocity" derivative="81"/>
  </ScalarVariable>
  <ScalarVariable name="v_init" valueReference="123" causality="parameter" variability="fixed" initial="exact"
    description="Initial speed of the CG at the start time, sqrt(v_x^2+v_y^2) (negative: reversing); with beta_init it sets the initial v_x and v_y">
    <Real declaredType="Velocity" start="20" min="-150" max="150" nominal="10"/>
  </ScalarVariable>
  <ScalarVariable name="beta_init" valueReference="124" causality="parameter" variability="fixed" initial="exact"
    description="Initial vehicle side-slip angle atan2(v_y, v_x) at the start time">
    <Real declaredType="Angle" start="0" min="-3.141592653589793" max="3.141592653589793" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="r_init" valueReference="125" causality="parameter" variability="fixed" initial="exact"
    description="Initial yaw rate at the start time">
    <Real declaredType="AngularVelocity" start="0" min="-20" max="20" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="x_init" valueReference="126" causality="parameter" variability="fixed" initial="exact"
    description="Initial ground-frame x position of O (the vehicle-frame origin on the ground below the CG) at the start time">
    <Real declaredType="Length" start="0" min="-1e7" max="1e7" nominal="100"/>
  </ScalarVariable>
  <ScalarVariable name="y_init" valueReference="127" causality="parameter" variability="fixed" initial="exact"
    description="Initial ground-frame y position of O (the vehicle-frame origin on the ground below the CG) at the start time">
    <Real declaredType="Length" start="0" min="-1e7" max="1e7" nominal="100"/>
  </ScalarVariable>
  <ScalarVariable name="psi_init" valueReference="128" causality="parameter" variability="fixed" initial="exact"
    description="Initial yaw angle (heading of the body x axis in the ground frame) at the start time">
    <Real declaredType="Angle" start="0" min="-6.283185307179586" max="6.283185307179586" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="phi_init" valueReference="129" causality="parameter" variability="fixed" initial="exact"
    description="Initial roll angle at the start time (positive: body leaning to the right)">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966" nominal="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="p_init" valueReference="130" causality="parameter" variability="fixed" initial="exact"
    description="Initial roll rate d(phi)/dt at the start time">
    <Real declaredType="AngularVelocity" start="0" min="-20" max="20" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="theta_init" valueReference="131" causality="parameter" variability="fixed" initial="exact"
    description="Initial pitch angle at the start time (positive: nose down)">
    <Real declaredType="Angle" start="0" min="-1.5707963267948966" max="1.5707963267948966" nominal="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="q_init" valueReference="132" causality="parameter" variability="fixed" initial="exact"
    description="Initial pitch rate d(theta)/dt at the start time">
    <Real declaredType="AngularVelocity" start="0" min="-20" max="20" nominal="1"/>
  </ScalarVariable>
  <ScalarVariable name="fixed_steps" valueReference="133" causality="parameter" variability="fixed" initial="exact"
    description="Co-simulation's fixed-step real-time mode, in ETDRK4 steps per communication step: 0 (default) integrates under error control at the experiment's tolerance; n = 1..1000 takes exactly n equal ETDRK4 steps per fmi2DoStep with one linearization at its start, no error control and no fallback, for a bounded, constant CPU time per call (HIL, driving simulators). Model exchange ignores it">
    <Integer start="0" min="0" max="1000"/>
  </ScalarVariable>
  </ModelVariables>
  <!-- Outputs and Derivatives declare exactly the sparsity of the exact Jacobian with respect
       to states and inputs (tests/dependencies_double_track.rs), and the lift flags, step
       functions of the raw wheel loads, those of F_z; InitialUnknowns on the
       inputs and the initial conditions (the parameters *_init) they are computed from
       (their run-time dependencies composed with the initial state: v_x, v_y from v_init
       and beta_init, each wheel free-rolling from v_init, beta_init, r_init and its
       steering angle), and conservatively on every parameter. -->
  <ModelStructure>
    <Outputs>
      <Unknown index="68" dependencies="82 83"/>
      <Unknown index="69" dependencies="82 83"/>
      <Unknown index="70" dependencies="70"/>
      <Unknown index="71" dependencies="71"/>
      <Unknown index="72" dependencies="72"/>
      <Unknown index="73" dependencies="73"/>
      <Unknown index="74" dependencies="74"/>
      <Unknown index="75" dependencies="75"/>
      <Unknown index="76" dependencies="76"/>
      <Unknown index="77" dependencies="77"/>
      <Unknown index="78" dependencies="78"/>
      <Unknown index="79" dependencies="79"/>
      <Unknown index="80" dependencies="80"/>
      <Unknown index="81" dependencies="81"/>
      <Unknown index="82" dependencies="82"/>
      <Unknown index="83" dependencies="83"/>
      <Unknown index="84" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="85" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="86" dependencies="52 64 70 71 72 73 74 75 82 83"/>
      <Unknown index="87" dependencies="52 64 70 71 72 73 74 75 82 83"/>
      <Unknown index="88" dependencies="71 72 73 74"/>
      <Unknown index="89" dependencies="52 70 82 83"/>
      <Unknown index="90" dependencies="52 70 75 82 83"/>
      <Unknown index="91" dependencies="71 72 73 74"/>
      <Unknown index="92" dependencies="53 65 70 71 72 73 74 76 82 83"/>
      <Unknown index="93" dependencies="53 65 70 71 72 73 74 76 82 83"/>
      <Unknown index="94" dependencies="71 72 73 74"/>
      <Unknown index="95" dependencies="53 70 82 83"/>
      <Unknown index="96" dependencies="53 70 76 82 83"/>
      <Unknown index="97" dependencies="71 72 73 74"/>
      <Unknown index="98" dependencies="54 66 70 71 72 73 74 77 82 83"/>
      <Unknown index="99" dependencies="54 66 70 71 72 73 74 77 82 83"/>
      <Unknown index="100" dependencies="71 72 73 74"/>
      <Unknown index="101" dependencies="54 70 82 83"/>
      <Unknown index="102" dependencies="54 70 77 82 83"/>
      <Unknown index="103" dependencies="71 72 73 74"/>
      <Unknown index="104" dependencies="55 67 70 71 72 73 74 78 82 83"/>
      <Unknown index="105" dependencies="55 67 70 71 72 73 74 78 82 83"/>
      <Unknown index="106" dependencies="71 72 73 74"/>
      <Unknown index="107" dependencies="55 70 82 83"/>
      <Unknown index="108" dependencies="55 70 78 82 83"/>
      <Unknown index="109" dependencies="71 72 73 74"/>
    </Outputs>
    <Derivatives>
      <Unknown index="110" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="111" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="112" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="113" dependencies="72"/>
      <Unknown index="114" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="115" dependencies="74"/>
      <Unknown index="116" dependencies="52 53 54 55 64 65 66 67 70 71 72 73 74 75 76 77 78 82 83"/>
      <Unknown index="117" dependencies="52 56 60 64 70 71 72 73 74 75 82 83"/>
      <Unknown index="118" dependencies="53 57 61 65 70 71 72 73 74 76 82 83"/>
      <Unknown index="119" dependencies="54 58 62 66 70 71 72 73 74 77 82 83"/>
      <Unknown index="120" dependencies="55 59 63 67 70 71 72 73 74 78 82 83"/>
      <Unknown index="121" dependencies="81 82 83"/>
      <Unknown index="122" dependencies="81 82 83"/>
      <Unknown index="123" dependencies="70"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="68" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="69" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="73" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="74" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="75" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="76" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="77" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="78" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="79" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="80" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="81" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="82" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="83" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="84" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="85" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="86" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 64 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="87" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 64 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="88" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="89" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="90" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="91" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="92" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 65 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="93" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 65 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="94" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="95" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="96" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="97" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="98" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 66 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="99" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 66 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="100" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="101" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="102" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="103" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="104" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="105" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="106" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="107" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="108" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="109" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="110" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="111" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="112" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="113" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="114" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="115" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="116" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 64 65 66 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="117" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 56 60 64 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="118" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 53 57 61 65 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="119" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 54 58 62 66 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="120" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 55 59 63 67 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="121" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="122" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
      <Unknown index="123" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 124 125 126 127 128 129 130 131 132 133 134"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
