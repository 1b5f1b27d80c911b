<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Pantograph" guid="{1f23c18c-a2e2-a196-4bea-fc6e15882f66}" description="Single-arm high-speed pantograph (collector strips&apos; heights under contact forces and roof motion)" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Pantograph" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="preset" valueReference="0" description="Pantograph model: multibody (the paper&apos;s frame, eqs. 1-7), en50318-2002, benchmark-3mass or dsa380" causality="parameter" variability="fixed" initial="exact">
      <String start="multibody"/>
    </ScalarVariable>
    <ScalarVariable name="working_height_m" valueReference="3" description="Height of the strips&apos; working position above rail level" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5.3"/>
    </ScalarVariable>
    <ScalarVariable name="uplift_n" valueReference="1" description="Mean uplift force on the head if aerodynamic_uplift is false (all of it static; 157.3 N: EN 50367 AC target at 300 km/h)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" start="157.3"/>
    </ScalarVariable>
    <ScalarVariable name="aerodynamic_uplift" valueReference="4" description="If true the mean uplift follows the speed input: uplift_static_n + uplift_aero_n_per_kmh2 * speed_kmh^2 (EN 50367); else uplift_n" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="uplift_static_n" valueReference="5" description="Static part of the mean uplift (raising drive), if aerodynamic_uplift" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" start="70"/>
    </ScalarVariable>
    <ScalarVariable name="uplift_aero_n_per_kmh2" valueReference="6" description="Aerodynamic coefficient c of the uplift c * v^2 (v in km/h, force in N), if aerodynamic_uplift" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="0.00097"/>
    </ScalarVariable>
    <ScalarVariable name="contact_stiffness_n_per_m" valueReference="2" description="Penalty stiffness of the strip-wire contact (same value as in the Catenary FMU)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0" start="50000"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_contact_force_n" valueReference="100" description="Contact force on strip 1 (pushes the strip down)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_contact_force_n" valueReference="101" description="Contact force on strip 2 (pushes the strip down)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof_displacement_m" valueReference="102" description="Vertical displacement of the car roof (frame base)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="roof_velocity_m_per_s" valueReference="103" description="Vertical velocity of the car roof" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="speed_kmh" valueReference="104" description="Train speed (sets the aerodynamic part of the uplift)" causality="input" variability="continuous">
      <Real unit="km/h" min="0" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_height_m" valueReference="200" description="Height of collector strip 1 above rail level" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_height_m" valueReference="201" description="Height of collector strip 2 above rail level" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="strip1_velocity_m_per_s" valueReference="202" description="Vertical velocity of strip 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="strip2_velocity_m_per_s" valueReference="203" description="Vertical velocity of strip 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="strip_count" valueReference="204" description="Number of collector strips (1 or 2)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="roof_force_n" valueReference="205" description="Vertical force of the frame base on the roof (down positive): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
