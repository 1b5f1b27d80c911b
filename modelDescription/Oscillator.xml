<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Oscillator" guid="{f0e1a827-138d-0b20-165a-6774dd93db79}" description="Test FMU of the contactline FMI layer: damped mass-spring oscillator m x&apos;&apos; + d x&apos; + k x = F" author="contactline" version="0.1.0" license="MIT OR Apache-2.0" generationTool="contactline 0.1.0 (fmi2 layer)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Oscillator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: instantiation, initialization, termination, reset, FMU state set"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal (always reported)"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="mass_kg" valueReference="0" description="Moving mass (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Mass" unit="kg" min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="stiffness_n_per_m" valueReference="1" description="Spring stiffness" causality="parameter" variability="tunable" initial="exact">
      <Real quantity="TranslationalSpringConstant" unit="N/m" min="0" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="damping_n_s_per_m" valueReference="2" description="Viscous damping" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="TranslationalDampingConstant" unit="N.s/m" min="0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="x0_m" valueReference="3" description="Initial position" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Length" unit="m" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep_s" valueReference="4" description="Largest internal time step (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real quantity="Time" unit="s" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="5" description="Free text, copied to label_out" causality="parameter" variability="fixed" initial="exact">
      <String start="osc"/>
    </ScalarVariable>
    <ScalarVariable name="freeze" valueReference="6" description="If true the state does not evolve" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="force_n" valueReference="10" description="External force on the mass" causality="input" variability="continuous">
      <Real quantity="Force" unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="position_m" valueReference="20" description="Position of the mass" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_m_per_s" valueReference="21" description="Velocity of the mass" causality="output" variability="continuous" initial="calculated">
      <Real quantity="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="step_count" valueReference="22" description="Number of fmi2DoStep calls" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="label_out" valueReference="23" description="The label parameter" causality="output" variability="discrete" initial="calculated">
      <String/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
