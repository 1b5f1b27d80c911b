<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Catenary" guid="{0d6bfb20-a96b-9a40-b5ad-c0a460278ee9}" description="Two-wire overhead catenary with implicit penalty contact at the pantograph&apos;s collector strips" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Catenary" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="km/h">
      <BaseUnit m="1" s="-1" factor="0.2777777777777778"/>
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
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="catenary_file" valueReference="0" description="Catenary JSON; relative paths are looked up in the FMU&apos;s resources; empty = built-in benchmark" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="contact_stiffness_n_per_m" valueReference="1" description="Penalty stiffness of the strip-wire contact" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0" start="50000"/>
    </ScalarVariable>
    <ScalarVariable name="start_position_m" valueReference="2" description="Pantograph position along the line at t = startTime" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="strip_offset_m" valueReference="3" description="Along-track distance from strip 1 back to strip 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="use_position_input" valueReference="4" description="If true the position is the input pantograph_position_m, else speed_kmh is integrated" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_uplift_n" valueReference="5" description="Mean uplift the pantograph is set for (places the strips&apos; working position)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" start="157.3"/>
    </ScalarVariable>
    <ScalarVariable name="contact_wire_height_m" valueReference="6" description="Height of the contact wire&apos;s support level above rail level" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kmh" valueReference="100" description="Train speed (integrated to the position unless use_position_input)" causality="input" variability="continuous">
      <Real unit="km/h" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_position_m" valueReference="101" description="Position of strip 1 along the line (if use_position_input)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_height_m" valueReference="102" description="Height of collector strip 1 (its working position is at contact_wire_height_m)" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_height_m" valueReference="103" description="Height of collector strip 2 (its working position is at contact_wire_height_m)" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_contact_force_n" valueReference="200" description="Contact force on strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_contact_force_n" valueReference="201" description="Contact force on strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wire1_height_m" valueReference="202" description="Contact wire height at strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="wire2_height_m" valueReference="203" description="Contact wire height at strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="position_m" valueReference="204" description="Position of strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="max_support_uplift_m" valueReference="205" description="Largest uplift of the contact wire at a support so far" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph_count" valueReference="7" description="Number of pantographs under the catenary (1-4), pantograph 1 leading" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_offset_m" valueReference="8" description="Distance of pantograph 2 behind pantograph 1 along the train (if pantograph_count &gt;= 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_height_m" valueReference="110" description="Height of pantograph 2&apos;s collector strip 1" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_height_m" valueReference="111" description="Height of pantograph 2&apos;s collector strip 2" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip1_contact_force_n" valueReference="210" description="Contact force on pantograph 2&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_strip2_contact_force_n" valueReference="211" description="Contact force on pantograph 2&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_wire1_height_m" valueReference="212" description="Contact wire height at pantograph 2&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_wire2_height_m" valueReference="213" description="Contact wire height at pantograph 2&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph2_position_m" valueReference="214" description="Position of pantograph 2&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_offset_m" valueReference="9" description="Distance of pantograph 3 behind pantograph 1 along the train (if pantograph_count &gt;= 3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="400"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_height_m" valueReference="120" description="Height of pantograph 3&apos;s collector strip 1" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_height_m" valueReference="121" description="Height of pantograph 3&apos;s collector strip 2" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip1_contact_force_n" valueReference="220" description="Contact force on pantograph 3&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_strip2_contact_force_n" valueReference="221" description="Contact force on pantograph 3&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_wire1_height_m" valueReference="222" description="Contact wire height at pantograph 3&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_wire2_height_m" valueReference="223" description="Contact wire height at pantograph 3&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph3_position_m" valueReference="224" description="Position of pantograph 3&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_offset_m" valueReference="10" description="Distance of pantograph 4 behind pantograph 1 along the train (if pantograph_count &gt;= 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="600"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_height_m" valueReference="130" description="Height of pantograph 4&apos;s collector strip 1" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_height_m" valueReference="131" description="Height of pantograph 4&apos;s collector strip 2" causality="input" variability="continuous">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip1_contact_force_n" valueReference="230" description="Contact force on pantograph 4&apos;s strip 1 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_strip2_contact_force_n" valueReference="231" description="Contact force on pantograph 4&apos;s strip 2 (&gt;= 0, pushes it down)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_wire1_height_m" valueReference="232" description="Contact wire height at pantograph 4&apos;s strip 1, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_wire2_height_m" valueReference="233" description="Contact wire height at pantograph 4&apos;s strip 2, on the strips&apos; footing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pantograph4_position_m" valueReference="234" description="Position of pantograph 4&apos;s strip 1 along the line" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
