<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Catenary" guid="{5afa6040-514b-d61f-a6a4-9e21dd0a9370}" description="Two-wire overhead catenary with implicit penalty contact at the pantograph&apos;s collector strips" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Catenary" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: instantiation, initialization, termination, reset, FMU state set"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal (always reported)"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="4" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="catenary_file" valueReference="0" description="Catenary JSON; relative paths are looked up in the FMU&apos;s resources; empty = built-in benchmark" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="contact_stiffness_n_per_m" valueReference="1" description="Penalty stiffness of the strip-wire contact" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="TranslationalSpringConstant" unit="N/m" min="0" start="50000"/>
    </ScalarVariable>
    <ScalarVariable name="start_position_m" valueReference="2" description="Pantograph position along the line at t = startTime" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="strip_offset_m" valueReference="3" description="Along-track distance from strip 1 back to strip 2" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="use_position_input" valueReference="4" description="If true the position is the input pantograph_position_m, else speed_kmh is integrated" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_uplift_n" valueReference="5" description="Mean uplift of the pantograph, from the Pantograph FMU (read at initialization: places the strips&apos; working position and the equilibrium start&apos;s first guess)" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" min="0" start="157.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_strip_count" valueReference="108" description="Collector strips of each pantograph, 1 or 2, from the Pantograph FMU (read at initialization): 1 makes one contact per pantograph at position_m (a single-strip head; strip2_contact_force_n stays 0), 2 one at each strip" causality="input" variability="continuous">
      <Real min="1" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="start" valueReference="21" description="Start state: equilibrium (the joint static state with the pantograph, found through the exchange of values in initialization mode) or at-rest (the line in its static state, the strips&apos; forces their static share of the uplift)" causality="parameter" variability="fixed" initial="exact">
      <String start="equilibrium"/>
    </ScalarVariable>
    <ScalarVariable name="catenary_model" valueReference="22" description="Formulation of the catenary&apos;s dynamics: fe-modal (the finite elements reduced to their modes, fast, every line file), modal (the paper&apos;s sine series, two uniform wires), fe (the finite elements themselves, the check) or fe-components (the finite elements stepped in their component modes, span by span: long lines)" causality="parameter" variability="fixed" initial="exact">
      <String start="fe-modal"/>
    </ScalarVariable>
    <ScalarVariable name="contact_wire_height_m" valueReference="6" description="Height of the contact wire&apos;s support level above rail level" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="use_model_cache" valueReference="20" description="Load the catenary&apos;s reduced model (fe-modal, fe-components, modal) from the user&apos;s model cache ($XDG_CACHE_HOME/contactline or ~/.cache/contactline), storing it there after building it; false: always build it" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kmh" valueReference="100" description="Train speed (integrated to the position unless use_position_input)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="km/h" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_position_m" valueReference="101" description="Position of strip 1 along the line (if use_position_input)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_height_m" valueReference="102" description="Height of collector strip 1 (its working position is at contact_wire_height_m)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_height_m" valueReference="103" description="Height of collector strip 2 (its working position is at contact_wire_height_m)" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_velocity_m_per_s" valueReference="104" description="Vertical velocity of strip 1 (extrapolates its height when it is one step old)" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_velocity_m_per_s" valueReference="105" description="Vertical velocity of strip 2" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip_time_s" valueReference="106" description="Time at which the strip inputs hold, from the Pantograph FMU: the end of the step (Gauss-Seidel, pantograph first) or its start (Jacobi), when the heights are extrapolated over the step with the velocities; -1: not connected, they hold at the end" causality="input" variability="continuous">
      <Real quantity="Time" unit="s" start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="start_iteration_answered" valueReference="107" description="The start_iteration the Pantograph FMU&apos;s strip heights answer (relaxed against its wire heights); the equilibrium start advances only on an answer to its latest iteration" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_contact_force_n" valueReference="200" description="Contact force on strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_contact_force_n" valueReference="201" description="Contact force on strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wire1_height_m" valueReference="202" description="Contact wire height at strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="wire2_height_m" valueReference="203" description="Contact wire height at strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="position_m" valueReference="204" description="Position of strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="max_support_uplift_m" valueReference="205" description="Largest uplift of the contact wire at a support so far" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_contact_stiffness_n_per_m" valueReference="206" description="Derivative of strip 1&apos;s contact force with its height at a fixed wire: the penalty stiffness in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_contact_stiffness_n_per_m" valueReference="207" description="The same for strip 2" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="start_iteration" valueReference="250" description="Iterations of the equilibrium start done in initialization mode (the wire-height outputs belong to the last)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="contact_time_s" valueReference="208" description="Time at which the contact-force outputs hold (the end of the last step)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="catenary_speed_kmh" valueReference="209" description="The speed the pantograph is moved at (the Pantograph FMU checks it against its own speed_kmh)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="km/h"/>
    </ScalarVariable>
    <ScalarVariable name="start_stiffness_11_n_per_m" valueReference="300" description="From the Pantograph FMU (pantograph 1): change of its strip 1&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="start_stiffness_12_n_per_m" valueReference="301" description="From the Pantograph FMU (pantograph 1): change of its strip 1&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="start_stiffness_21_n_per_m" valueReference="302" description="From the Pantograph FMU (pantograph 1): change of its strip 2&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="start_stiffness_22_n_per_m" valueReference="303" description="From the Pantograph FMU (pantograph 1): change of its strip 2&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_start_stiffness_11_n_per_m" valueReference="310" description="From the Pantograph FMU (pantograph 2): change of its strip 1&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_start_stiffness_12_n_per_m" valueReference="311" description="From the Pantograph FMU (pantograph 2): change of its strip 1&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_start_stiffness_21_n_per_m" valueReference="312" description="From the Pantograph FMU (pantograph 2): change of its strip 2&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_start_stiffness_22_n_per_m" valueReference="313" description="From the Pantograph FMU (pantograph 2): change of its strip 2&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_start_stiffness_11_n_per_m" valueReference="320" description="From the Pantograph FMU (pantograph 3): change of its strip 1&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_start_stiffness_12_n_per_m" valueReference="321" description="From the Pantograph FMU (pantograph 3): change of its strip 1&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_start_stiffness_21_n_per_m" valueReference="322" description="From the Pantograph FMU (pantograph 3): change of its strip 2&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_start_stiffness_22_n_per_m" valueReference="323" description="From the Pantograph FMU (pantograph 3): change of its strip 2&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_start_stiffness_11_n_per_m" valueReference="330" description="From the Pantograph FMU (pantograph 4): change of its strip 1&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_start_stiffness_12_n_per_m" valueReference="331" description="From the Pantograph FMU (pantograph 4): change of its strip 1&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_start_stiffness_21_n_per_m" valueReference="332" description="From the Pantograph FMU (pantograph 4): change of its strip 2&apos;s static force per metre the wire over its strip 1 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_start_stiffness_22_n_per_m" valueReference="333" description="From the Pantograph FMU (pantograph 4): change of its strip 2&apos;s static force per metre the wire over its strip 2 rises (the equilibrium start&apos;s Newton step; 0: a plain fixed-point step)" causality="input" variability="continuous">
      <Real quantity="TranslationalSpringConstant" unit="N/m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_count" valueReference="7" description="Number of pantographs under the catenary (1-4), pantograph 1 leading" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_offset_m" valueReference="8" description="Distance of pantograph 2 behind pantograph 1 along the train (if pantograph_count &gt;= 2)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_height_m" valueReference="110" description="Height of pantograph 2&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_height_m" valueReference="111" description="Height of pantograph 2&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_velocity_m_per_s" valueReference="112" description="Vertical velocity of pantograph 2&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_velocity_m_per_s" valueReference="113" description="Vertical velocity of pantograph 2&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_contact_stiffness_n_per_m" valueReference="215" description="Penalty stiffness of pantograph 2&apos;s strip 1 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_contact_stiffness_n_per_m" valueReference="216" description="Penalty stiffness of pantograph 2&apos;s strip 2 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_contact_force_n" valueReference="210" description="Contact force on pantograph 2&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_contact_force_n" valueReference="211" description="Contact force on pantograph 2&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_wire1_height_m" valueReference="212" description="Contact wire height at pantograph 2&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_wire2_height_m" valueReference="213" description="Contact wire height at pantograph 2&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_position_m" valueReference="214" description="Position of pantograph 2&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_offset_m" valueReference="9" description="Distance of pantograph 3 behind pantograph 1 along the train (if pantograph_count &gt;= 3)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="400"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_height_m" valueReference="120" description="Height of pantograph 3&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_height_m" valueReference="121" description="Height of pantograph 3&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_velocity_m_per_s" valueReference="122" description="Vertical velocity of pantograph 3&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_velocity_m_per_s" valueReference="123" description="Vertical velocity of pantograph 3&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_contact_stiffness_n_per_m" valueReference="225" description="Penalty stiffness of pantograph 3&apos;s strip 1 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_contact_stiffness_n_per_m" valueReference="226" description="Penalty stiffness of pantograph 3&apos;s strip 2 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_contact_force_n" valueReference="220" description="Contact force on pantograph 3&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_contact_force_n" valueReference="221" description="Contact force on pantograph 3&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_wire1_height_m" valueReference="222" description="Contact wire height at pantograph 3&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_wire2_height_m" valueReference="223" description="Contact wire height at pantograph 3&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_position_m" valueReference="224" description="Position of pantograph 3&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_offset_m" valueReference="10" description="Distance of pantograph 4 behind pantograph 1 along the train (if pantograph_count &gt;= 4)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" min="0" start="600"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_height_m" valueReference="130" description="Height of pantograph 4&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_height_m" valueReference="131" description="Height of pantograph 4&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Length" unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_velocity_m_per_s" valueReference="132" description="Vertical velocity of pantograph 4&apos;s collector strip 1" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_velocity_m_per_s" valueReference="133" description="Vertical velocity of pantograph 4&apos;s collector strip 2" causality="input" variability="continuous">
      <Real quantity="Velocity" unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_contact_stiffness_n_per_m" valueReference="235" description="Penalty stiffness of pantograph 4&apos;s strip 1 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_contact_stiffness_n_per_m" valueReference="236" description="Penalty stiffness of pantograph 4&apos;s strip 2 in contact, 0 out of it" causality="output" variability="continuous" initial="calculated">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_contact_force_n" valueReference="230" description="Contact force on pantograph 4&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_contact_force_n" valueReference="231" description="Contact force on pantograph 4&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_wire1_height_m" valueReference="232" description="Contact wire height at pantograph 4&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_wire2_height_m" valueReference="233" description="Contact wire height at pantograph 4&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_position_m" valueReference="234" description="Position of pantograph 4&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
