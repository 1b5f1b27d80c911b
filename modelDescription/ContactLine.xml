<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ContactLine" guid="{0c4c380c-4a78-6ef1-d6c1-e1969c85ef42}" description="Catenary, 1-4 pantographs and their contacts coupled inside one FMU (contactline run), driven by the roof motion under each pantograph" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="ContactLine" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.m2">
      <BaseUnit kg="1" m="3" s="-2"/>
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
  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="pantograph" valueReference="0" description="Pantograph: a preset (multibody, en50318-2002, benchmark-3mass, dsa380; the first: the paper&apos;s multibody frame, eqs. 1-7) or a pantograph JSON file (relative paths are looked up in the FMU&apos;s resources)" causality="parameter" variability="fixed" initial="exact">
      <String start="multibody"/>
    </ScalarVariable>
    <ScalarVariable name="catenary_file" valueReference="1" description="Catenary JSON; relative paths are looked up in the FMU&apos;s resources (which hold the project&apos;s data/*.json lines); empty = built-in benchmark (over 20 spans for 2 or more pantographs)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="aerodynamics" valueReference="10" description="Where the air&apos;s part of the uplift (EN 50367: 0.00097 v^2 N, v in km/h) acts: lumped (at the head) or knee-leading / knee-trailing (drag and lift on each body of a multibody frame, running in that direction, the reference coefficients of data/pantographs/multibody-aero-*.json; the drive gives 70 N). A pantograph file with its own aerodynamics keeps them under lumped" causality="parameter" variability="fixed" initial="exact">
      <String start="lumped"/>
    </ScalarVariable>
    <ScalarVariable name="catenary_model" valueReference="2" description="Formulation of the catenary&apos;s dynamics: fe-modal (the finite elements reduced to their modes, every line file), modal (the paper&apos;s sine series), fe (the finite elements themselves) or fe-components (the finite elements stepped in their component modes: long lines)" causality="parameter" variability="fixed" initial="exact">
      <String start="fe-modal"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_count" valueReference="3" description="Number of pantographs (1-4), pantograph 1 leading" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="spacing_m" valueReference="4" description="Distance between consecutive pantographs (if pantograph_count &gt;= 2)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="start_m" valueReference="5" description="Where the last pantograph starts, from the first support (contactline run&apos;s start_m; the lead starts (pantograph_count - 1) * spacing_m ahead)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="start" valueReference="6" description="How the run starts: equilibrium (the joint static equilibrium of pantographs and catenary) or at-rest (the strips on the undeflected wire)" causality="parameter" variability="fixed" initial="exact">
      <String start="equilibrium"/>
    </ScalarVariable>
    <ScalarVariable name="contact_stiffness_n_per_m" valueReference="7" description="Penalty stiffness of each strip-wire contact" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="TranslationalSpringConstant" unit="N/m" min="0" start="50000"/>
    </ScalarVariable>
    <ScalarVariable name="use_model_cache" valueReference="8" description="Load the catenary&apos;s reduced model (fe-modal, fe-components, modal) from the user&apos;s model cache ($XDG_CACHE_HOME/contactline or ~/.cache/contactline), storing it there after building it; false: always build it" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="max_step_s" valueReference="9" description="Longest internal step of the coupled run (contactline run&apos;s dt_s; at most 0.005 s, the longest the stiff contact is stable at): a longer communication step is split into equal internal steps" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Time" unit="s" min="0" max="0.005" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kmh" valueReference="100" description="Train speed, held over each step; the mean uplift follows it (EN 50367: 70 N + 0.00097 * speed_kmh^2)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="km/h" min="0" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="upper_frame_bending_stiffness_n_m2" valueReference="11" description="Bending stiffness EI of the multibody frame&apos;s upper arm, a flexible body beyond the knee (src/pantograph/multibody/flexible.rs; data/pantographs/multibody-flexible.json: 7.0e4); 0: rigid, the paper&apos;s frame" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="BendingStiffness" unit="N.m2" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="upper_frame_modes" valueReference="12" description="Bending modes of the flexible upper arm kept (1-6), if upper_frame_bending_stiffness_n_m2 &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="6" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_displacement_m" valueReference="110" description="Vertical displacement of the roof under pantograph 1 (up, from the start state; TrainBody.fmu&apos;s roof displacement; 0: rigid roof)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_velocity_m_per_s" valueReference="120" description="Vertical velocity of the roof under pantograph 1 (up)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_displacement_m" valueReference="111" description="Vertical displacement of the roof under pantograph 2 (up, from the start state; TrainBody.fmu&apos;s roof displacement; 0: rigid roof)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_velocity_m_per_s" valueReference="121" description="Vertical velocity of the roof under pantograph 2 (up)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_displacement_m" valueReference="112" description="Vertical displacement of the roof under pantograph 3 (up, from the start state; TrainBody.fmu&apos;s roof displacement; 0: rigid roof)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_velocity_m_per_s" valueReference="122" description="Vertical velocity of the roof under pantograph 3 (up)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_displacement_m" valueReference="113" description="Vertical displacement of the roof under pantograph 4 (up, from the start state; TrainBody.fmu&apos;s roof displacement; 0: rigid roof)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_velocity_m_per_s" valueReference="123" description="Vertical velocity of the roof under pantograph 4 (up)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof1_force_n" valueReference="200" description="Force of pantograph 1&apos;s frame base on the roof (down positive; TrainBody.fmu&apos;s roof force input): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="roof2_force_n" valueReference="201" description="Force of pantograph 2&apos;s frame base on the roof (down positive; TrainBody.fmu&apos;s roof force input): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="roof3_force_n" valueReference="202" description="Force of pantograph 3&apos;s frame base on the roof (down positive; TrainBody.fmu&apos;s roof force input): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="roof4_force_n" valueReference="203" description="Force of pantograph 4&apos;s frame base on the roof (down positive; TrainBody.fmu&apos;s roof force input): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph1_strip1_contact_force_n" valueReference="210" description="Contact force on pantograph 1&apos;s collector strip 1 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph1_strip2_contact_force_n" valueReference="211" description="Contact force on pantograph 1&apos;s collector strip 2 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph1_contact_force_n" valueReference="212" description="Total contact force of pantograph 1 (raw; EN 50317 statistics take it through a 20 Hz low-pass)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph1_position_m" valueReference="213" description="Position of pantograph 1&apos;s reference point along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_contact_force_n" valueReference="220" description="Contact force on pantograph 2&apos;s collector strip 1 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_contact_force_n" valueReference="221" description="Contact force on pantograph 2&apos;s collector strip 2 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_contact_force_n" valueReference="222" description="Total contact force of pantograph 2 (raw; EN 50317 statistics take it through a 20 Hz low-pass)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_position_m" valueReference="223" description="Position of pantograph 2&apos;s reference point along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_contact_force_n" valueReference="230" description="Contact force on pantograph 3&apos;s collector strip 1 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_contact_force_n" valueReference="231" description="Contact force on pantograph 3&apos;s collector strip 2 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_contact_force_n" valueReference="232" description="Total contact force of pantograph 3 (raw; EN 50317 statistics take it through a 20 Hz low-pass)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_position_m" valueReference="233" description="Position of pantograph 3&apos;s reference point along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_contact_force_n" valueReference="240" description="Contact force on pantograph 4&apos;s collector strip 1 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_contact_force_n" valueReference="241" description="Contact force on pantograph 4&apos;s collector strip 2 (&gt;= 0, the wire pushes the strip down; raw, unfiltered)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_contact_force_n" valueReference="242" description="Total contact force of pantograph 4 (raw; EN 50317 statistics take it through a 20 Hz low-pass)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_position_m" valueReference="243" description="Position of pantograph 4&apos;s reference point along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="max_support_uplift_m" valueReference="250" description="Largest uplift of the contact wire at any interior support (steady arm) so far" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
