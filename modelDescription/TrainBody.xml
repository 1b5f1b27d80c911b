<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TrainBody" guid="{71b8dcb9-11b1-69db-5fb3-8a4e4f8cfbaf}" description="Car body (bounce and pitch on the secondary suspension) excited by the vertical track irregularity, carrying up to four pantographs on its roof" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="TrainBody" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="km/h">
      <BaseUnit m="1" s="-1" factor="0.2777777777777778"/>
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
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: instantiation, initialization, termination, reset, FMU state set"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal (always reported)"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="mass_kg" valueReference="0" description="Car body mass" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Mass" unit="kg" min="0" start="32000"/>
    </ScalarVariable>
    <ScalarVariable name="pitch_inertia_kg_m2" valueReference="1" description="Car body pitch moment of inertia about its centre of mass" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="MomentOfInertia" unit="kg.m2" min="0" start="1970000"/>
    </ScalarVariable>
    <ScalarVariable name="bogie_spacing_m" valueReference="2" description="Distance between the two bogie centres" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="19"/>
    </ScalarVariable>
    <ScalarVariable name="secondary_stiffness_n_per_m" valueReference="3" description="Vertical secondary suspension stiffness of one bogie (both air springs)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="TranslationalSpringConstant" unit="N/m" min="0" start="600000"/>
    </ScalarVariable>
    <ScalarVariable name="secondary_damping_n_s_per_m" valueReference="4" description="Vertical secondary suspension damping of one bogie" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="TranslationalDampingConstant" unit="N.s/m" min="0" start="20000"/>
    </ScalarVariable>
    <ScalarVariable name="wheelbase_m" valueReference="5" description="Distance between a bogie&apos;s two wheelsets (the bogie follows their mean rail height)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="2.5"/>
    </ScalarVariable>
    <ScalarVariable name="start_position_m" valueReference="6" description="Position of the car body&apos;s centre along the line at t = startTime" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="13"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity_std_m" valueReference="7" description="Standard deviation of the built-in vertical track irregularity (3-120 m wavelengths; 0: level track)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity_file" valueReference="8" description="CSV x_m,z_m of the rail height along the line instead of the built-in profile; relative paths are looked up in the FMU&apos;s resources" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_count" valueReference="9" description="Number of pantographs on the roof (1-4)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kmh" valueReference="100" description="Train speed" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="km/h" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph1_position_m" valueReference="10" description="Position of pantograph 1 along the car from its centre (+ forward)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="-8"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_force_n" valueReference="101" description="Force of pantograph 1 on the roof (down positive; Pantograph.fmu&apos;s roof_force_n)" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_displacement_m" valueReference="200" description="Roof displacement under pantograph 1 (up, from the start state)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_velocity_m_per_s" valueReference="210" description="Roof velocity under pantograph 1 (up)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_position_m" valueReference="11" description="Position of pantograph 2 along the car from its centre (+ forward)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_force_n" valueReference="102" description="Force of pantograph 2 on the roof (down positive; Pantograph.fmu&apos;s roof_force_n)" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_displacement_m" valueReference="201" description="Roof displacement under pantograph 2 (up, from the start state)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_velocity_m_per_s" valueReference="211" description="Roof velocity under pantograph 2 (up)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_position_m" valueReference="12" description="Position of pantograph 3 along the car from its centre (+ forward)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_force_n" valueReference="103" description="Force of pantograph 3 on the roof (down positive; Pantograph.fmu&apos;s roof_force_n)" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_displacement_m" valueReference="202" description="Roof displacement under pantograph 3 (up, from the start state)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_velocity_m_per_s" valueReference="212" description="Roof velocity under pantograph 3 (up)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_position_m" valueReference="13" description="Position of pantograph 4 along the car from its centre (+ forward)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="-4"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_force_n" valueReference="104" description="Force of pantograph 4 on the roof (down positive; Pantograph.fmu&apos;s roof_force_n)" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_displacement_m" valueReference="203" description="Roof displacement under pantograph 4 (up, from the start state)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_velocity_m_per_s" valueReference="213" description="Roof velocity under pantograph 4 (up)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="bounce_m" valueReference="220" description="Car body bounce (up) from its static state on a level track" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pitch_rad" valueReference="221" description="Car body pitch (nose up)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="position_m" valueReference="222" description="Position of the car body&apos;s centre along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="front_bogie_m" valueReference="223" description="Vertical displacement of the front bogie (mean rail height under its wheelsets)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="rear_bogie_m" valueReference="224" description="Vertical displacement of the rear bogie" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
