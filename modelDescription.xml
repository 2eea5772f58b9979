<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WormGear" guid="{267d21cd-404c-d900-b4b4-fe20920f551f}" description="8-DOF bending-torsional-axial worm-gear pair with backlash, support clearances, time-varying mesh stiffness and transmission error" author="wormgear" version="0.1.0" generationTool="wormgear 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="14">
  <ModelExchange modelIdentifier="WormGear" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="WormGear" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Formulation">
      <Enumeration>
        <Item name="newton_consistent" value="1" description="Newton-consistent equations (docs/model.md section 3), the default"/>
        <Item name="seed_literal" value="2" description="The seed's equations as printed (docs/model.md section 3); diverges for the defaults"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ExcitationMode">
      <Enumeration>
        <Item name="prescribed_frequency" value="1" description="The mesh frequency is z1 times the prescribed worm_speed (docs/model.md section 8), the default"/>
        <Item name="shaft_angle" value="2" description="The mesh phase follows the worm's own angle; the rotations are states (docs/model.md section 8)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Contact events located during a step: impacts, separations, support contacts"/>
    <Category name="logSolver" description="Solver statistics per communication step"/>
    <Category name="logStatusWarning" description="Messages returned with fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages returned with fmi2Discard (divergence)"/>
    <Category name="logStatusError" description="Messages returned with fmi2Error (bad calls, bad values)"/>
    <Category name="logStatusFatal" description="Messages returned with fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.05" tolerance="1e-8" stepSize="1e-5"/>
  <ModelVariables>
    <ScalarVariable name="characteristic_length" valueReference="1" description="Characteristic length b_c that makes displacements dimensionless" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="backlash" valueReference="2" description="Half-width B of the mesh backlash (dead zone of the mesh spring)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="support_clearance" valueReference="3" description="Half-width Bj of the radial/axial clearance of every support" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="input_torque" valueReference="4" description="Input torque Tg on the worm" causality="input" variability="continuous">
      <Real unit="N.m" start="300.0"/>
    </ScalarVariable>
    <ScalarVariable name="load_torque" valueReference="5" description="Load torque Te on the wheel, positive when it resists; static balance is Tg z2/z1 = 3700 N.m" causality="input" variability="continuous">
      <Real unit="N.m" start="3700.0"/>
    </ScalarVariable>
    <ScalarVariable name="load_torque_fluctuation" valueReference="6" description="Relative fluctuation eps_e of the load torque, Te (1 + eps_e cos(omega tau))" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_error_amplitude" valueReference="7" description="Amplitude Em of the comprehensive transmission error" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="2e-5"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_error_phase" valueReference="8" description="Phase psi1 of the transmission error" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_stiffness" valueReference="9" description="Mean mesh stiffness Km" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="2000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_stiffness_fluctuation" valueReference="10" description="Relative fluctuation ka of the mesh stiffness, Km (1 + ka cos(Omega t + phi1))" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_stiffness_phase" valueReference="11" description="Phase phi1 of the mesh stiffness fluctuation" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_damping_ratio" valueReference="12" description="Mesh damping ratio xi_p = Cn / (2 M1 omega_n)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.08"/>
    </ScalarVariable>
    <ScalarVariable name="normal_module" valueReference="13" description="Normal module of the gear pair" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.004"/>
    </ScalarVariable>
    <ScalarVariable name="worm_threads" valueReference="14" description="Number of worm threads (starts) z1" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_teeth" valueReference="15" description="Number of wheel teeth z2" causality="parameter" variability="fixed" initial="exact">
      <Real start="37.0"/>
    </ScalarVariable>
    <ScalarVariable name="worm_pitch_diameter" valueReference="16" description="Worm pitch diameter d1 (R1 = d1/2, lead angle beta = atan(z1 m / d1))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.044"/>
    </ScalarVariable>
    <ScalarVariable name="normal_pressure_angle" valueReference="17" description="Normal pressure angle alpha_n (20 deg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.3490658503988659"/>
    </ScalarVariable>
    <ScalarVariable name="worm_mass" valueReference="18" description="Worm mass M1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="worm_inertia" valueReference="19" description="Worm polar moment of inertia I1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.00029"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_mass" valueReference="20" description="Wheel mass M2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="5.9"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_inertia" valueReference="21" description="Wheel polar moment of inertia I2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.016"/>
    </ScalarVariable>
    <ScalarVariable name="worm_support_stiffness_x" valueReference="22" description="Worm support stiffness along x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="worm_support_stiffness_y" valueReference="23" description="Worm support stiffness along y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="worm_support_stiffness_z" valueReference="24" description="Worm support stiffness along z (axial)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_support_stiffness_x" valueReference="25" description="Wheel support stiffness along x (axial)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_support_stiffness_y" valueReference="26" description="Wheel support stiffness along y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_support_stiffness_z" valueReference="27" description="Wheel support stiffness along z" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="support_damping_ratio" valueReference="28" description="Damping ratio zeta of every support mode, C = 2 zeta sqrt(K M)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="worm_torsional_damping_ratio" valueReference="29" description="Worm torsional damping ratio xi_7 = C_theta1 / (2 I1 omega_n), on the vibration about the prescribed motion (prescribed-frequency mode only: in shaft-angle mode the rotations are free)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_torsional_damping_ratio" valueReference="30" description="Wheel torsional damping ratio xi_8 = C_theta2 / (2 I2 omega_n), on the vibration about the prescribed motion (prescribed-frequency mode only)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="natural_frequency" valueReference="31" description="Reference frequency omega_n of the time scale; 0 means sqrt(Km / M1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="worm_speed" valueReference="32" description="Prescribed worm shaft speed; the mesh frequency is Omega = z1 * speed (prescribed-frequency mode; unused in shaft-angle mode)" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="16329.93161855452"/>
    </ScalarVariable>
    <ScalarVariable name="initial_worm_speed" valueReference="33" description="Worm shaft speed at the start in shaft-angle mode, the wheel at the kinematic ratio z1/z2 (unused in prescribed-frequency mode)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" start="16329.93161855452"/>
    </ScalarVariable>
    <ScalarVariable name="formulation" valueReference="40" description="Equations of motion: 1 = Newton-consistent, 2 = seed-literal (as printed, diverges); docs/model.md section 3" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Formulation" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="solver_relative_tolerance" valueReference="41" description="Relative tolerance of the Dormand-Prince solver (the experiment's tolerance sets it too: fmi2SetupExperiment, fmi3EnterInitializationMode)" causality="parameter" variability="tunable" initial="exact">
      <Real start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="solver_absolute_tolerance" valueReference="42" description="Absolute tolerance of the solver, in units of the characteristic length b_c" causality="parameter" variability="tunable" initial="exact">
      <Real start="1e-10"/>
    </ScalarVariable>
    <ScalarVariable name="solver_max_step" valueReference="43" description="Largest internal step; 0 means a tenth of the forcing period" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="excitation_mode" valueReference="44" description="What sets the mesh phase: 1 = prescribed frequency (worm_speed, the bifurcation study's mode), 2 = shaft angle (the worm's own angle: for a drivetrain); docs/model.md section 8" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ExcitationMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_deflection" valueReference="100" description="Dynamic mesh deflection Xn along the line of action" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xn" valueReference="101" description="Dimensionless mesh deflection xn = Xn / b_c" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="xn_dot" valueReference="102" description="Dimensionless mesh deflection rate dxn/dtau" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mesh_force" valueReference="103" description="Dynamic mesh force Fm = Kn f(Xn) + Cn Xn'" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="dynamic_factor" valueReference="104" description="Dynamic factor: mesh force over the static mesh force (0 when that is 0 or too small to divide by)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="static_mesh_force" valueReference="105" description="Static mesh force of the mean load path for the current torques" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_worm_x" valueReference="110" description="Support force on the worm x (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_worm_x" valueReference="120" description="Translational displacement of the worm x" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_worm_x" valueReference="130" description="Translational velocity of the worm x" causality="output" variability="continuous">
      <Real derivative="46" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_worm_y" valueReference="111" description="Support force on the worm y (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_worm_y" valueReference="121" description="Translational displacement of the worm y" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_worm_y" valueReference="131" description="Translational velocity of the worm y" causality="output" variability="continuous">
      <Real derivative="49" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_worm_z" valueReference="112" description="Support force on the worm z (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_worm_z" valueReference="122" description="Translational displacement of the worm z" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_worm_z" valueReference="132" description="Translational velocity of the worm z" causality="output" variability="continuous">
      <Real derivative="52" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_wheel_x" valueReference="113" description="Support force on the wheel x (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_wheel_x" valueReference="123" description="Translational displacement of the wheel x" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_wheel_x" valueReference="133" description="Translational velocity of the wheel x" causality="output" variability="continuous">
      <Real derivative="55" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_wheel_y" valueReference="114" description="Support force on the wheel y (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_wheel_y" valueReference="124" description="Translational displacement of the wheel y" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_wheel_y" valueReference="134" description="Translational velocity of the wheel y" causality="output" variability="continuous">
      <Real derivative="58" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="support_force_wheel_z" valueReference="115" description="Support force on the wheel z (spring with clearance plus damper)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="displacement_wheel_z" valueReference="125" description="Translational displacement of the wheel z" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_wheel_z" valueReference="135" description="Translational velocity of the wheel z" causality="output" variability="continuous">
      <Real derivative="61" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_worm" valueReference="140" description="Vibratory rotation of the worm about its nominal rotation" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_rate_worm" valueReference="142" description="Vibratory rotation rate of the worm" causality="output" variability="continuous">
      <Real derivative="63" unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_wheel" valueReference="141" description="Vibratory rotation of the wheel about its nominal rotation" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_rate_wheel" valueReference="143" description="Vibratory rotation rate of the wheel" causality="output" variability="continuous">
      <Real derivative="65" unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="150" description="Dimensionless mesh frequency omega = z1 speed / omega_n" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="contact_state" valueReference="160" description="Flank contact: 1 drive side, 0 separated, -1 back side" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="impact_count" valueReference="161" description="Impacts (entries into flank contact, both sides) since the start" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="in_contact" valueReference="162" description="True while the flanks are in contact (either side)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="worm_shaft_speed" valueReference="170" description="Absolute worm shaft speed (the worm port's speed output)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="worm_shaft_angle" valueReference="171" description="Absolute worm shaft angle since the start" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_shaft_speed" valueReference="172" description="Absolute wheel shaft speed in its driven sense (the wheel port's speed output)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_shaft_angle" valueReference="173" description="Absolute wheel shaft angle since the start, in its driven sense" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="worm_mesh_torque" valueReference="174" description="Torque the mesh puts on the worm shaft, positive in its driving sense (resists: about -a1 R1 Fm)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_mesh_torque" valueReference="175" description="Torque the mesh puts on the wheel shaft, positive in its driven sense (a3 R2 Fm)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="input_power" valueReference="176" description="Power of the input torque on the worm shaft" causality="output" variability="continuous">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="output_power" valueReference="177" description="Power delivered to the load torque on the wheel shaft" causality="output" variability="continuous">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="dissipated_power" valueReference="178" description="Power dissipated by the mesh, support and (prescribed-frequency mode) torsional dampers" causality="output" variability="continuous">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="stored_energy" valueReference="179" description="Energy stored in the pair: kinetic (absolute speeds) and elastic (supports, mesh)" causality="output" variability="continuous">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_frequency" valueReference="180" description="Mesh frequency Omega: z1 times the prescribed speed, or in shaft-angle mode the worm shaft's" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_phase" valueReference="181" description="Mesh phase of the excitation, reduced to [0, 2 pi)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_worm_x" valueReference="190" description="Time derivative of velocity_worm_x (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="47" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_worm_y" valueReference="191" description="Time derivative of velocity_worm_y (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="50" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_worm_z" valueReference="192" description="Time derivative of velocity_worm_z (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="53" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_wheel_x" valueReference="193" description="Time derivative of velocity_wheel_x (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="56" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_wheel_y" valueReference="194" description="Time derivative of velocity_wheel_y (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="59" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_wheel_z" valueReference="195" description="Time derivative of velocity_wheel_z (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="62" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_acceleration_worm" valueReference="196" description="Time derivative of rotation_rate_worm (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="64" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="rotation_acceleration_wheel" valueReference="197" description="Time derivative of rotation_rate_wheel (the state derivative of Model Exchange)" causality="local" variability="continuous">
      <Real derivative="66" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="indicator_mesh_drive" valueReference="200" description="Event indicator 0, in units of b_c: xn - b: positive in drive-side flank contact (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_mesh_back" valueReference="201" description="Event indicator 1, in units of b_c: xn + b: negative in back-side flank contact (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_x_upper" valueReference="202" description="Event indicator 2, in units of b_c: q - bj: positive beyond the upper clearance of the worm_x support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_x_lower" valueReference="203" description="Event indicator 3, in units of b_c: q + bj: negative beyond the lower clearance of the worm_x support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_y_upper" valueReference="204" description="Event indicator 4, in units of b_c: q - bj: positive beyond the upper clearance of the worm_y support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_y_lower" valueReference="205" description="Event indicator 5, in units of b_c: q + bj: negative beyond the lower clearance of the worm_y support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_z_upper" valueReference="206" description="Event indicator 6, in units of b_c: q - bj: positive beyond the upper clearance of the worm_z support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_worm_z_lower" valueReference="207" description="Event indicator 7, in units of b_c: q + bj: negative beyond the lower clearance of the worm_z support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_x_upper" valueReference="208" description="Event indicator 8, in units of b_c: q - bj: positive beyond the upper clearance of the wheel_x support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_x_lower" valueReference="209" description="Event indicator 9, in units of b_c: q + bj: negative beyond the lower clearance of the wheel_x support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_y_upper" valueReference="210" description="Event indicator 10, in units of b_c: q - bj: positive beyond the upper clearance of the wheel_y support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_y_lower" valueReference="211" description="Event indicator 11, in units of b_c: q + bj: negative beyond the lower clearance of the wheel_y support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_z_upper" valueReference="212" description="Event indicator 12, in units of b_c: q - bj: positive beyond the upper clearance of the wheel_z support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="indicator_wheel_z_lower" valueReference="213" description="Event indicator 13, in units of b_c: q + bj: negative beyond the lower clearance of the wheel_z support (a continuous residual, never exactly 0 under Model Exchange)" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies="32"/>
      <Unknown index="42" dependencies="32"/>
      <Unknown index="43" dependencies="4 5 32"/>
      <Unknown index="44" dependencies="4 5"/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies="32"/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies="32"/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies="32"/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies="32"/>
      <Unknown index="76" dependencies="32"/>
      <Unknown index="77" dependencies="4 32"/>
      <Unknown index="78" dependencies="5 32"/>
      <Unknown index="79" dependencies="32"/>
      <Unknown index="80" dependencies="32"/>
      <Unknown index="81" dependencies="32"/>
      <Unknown index="82" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="47"/>
      <Unknown index="50"/>
      <Unknown index="53"/>
      <Unknown index="56"/>
      <Unknown index="59"/>
      <Unknown index="62"/>
      <Unknown index="64"/>
      <Unknown index="66"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
