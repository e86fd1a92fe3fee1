<?xml version="1.0" encoding="UTF-8"?>
<!-- Kept identical to src/instance.rs (VARIABLES, GUID) by the test tests/model_description.rs: the value reference of a variable is its index there. -->
<fmiModelDescription fmiVersion="2.0" modelName="SdofOscillator" guid="{5d0f7c1e-8a2b-4c6d-9e3f-50f0a11a7e01}" description="Single-degree-of-freedom oscillator (compliant pile on a towing carriage), exact zero-order-hold discretisation" generationTool="sdof-oscillator (hand-written)" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SdofOscillator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="informational messages (with debug logging on)"/>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logStatusDiscard" description="discarded calls"/>
    <Category name="logStatusError" description="errors"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="modal_mass" valueReference="0" causality="parameter" variability="fixed" description="modal mass m">
      <Real start="1.0e6" unit="kg"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="natural_frequency" valueReference="1" causality="parameter" variability="fixed" description="undamped natural frequency f_n">
      <Real start="0.33" unit="Hz"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="damping_ratio" valueReference="2" causality="parameter" variability="fixed" description="damping ratio (fraction of critical)">
      <Real start="0.02"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x0" valueReference="3" causality="parameter" variability="fixed" description="initial displacement relative to the carriage">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v0" valueReference="4" causality="parameter" variability="fixed" description="initial velocity relative to the carriage">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="carriage_position" valueReference="5" causality="parameter" variability="fixed" description="carriage position at the start time">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="carriage_velocity" valueReference="6" causality="parameter" variability="fixed" description="constant carriage velocity">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="force" valueReference="7" causality="input" variability="continuous" description="external force on the mass along x (held over each step)">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="x" valueReference="8" causality="output" variability="continuous" initial="calculated" description="displacement of the pile relative to the carriage">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="v" valueReference="9" causality="output" variability="continuous" initial="calculated" description="velocity of the pile relative to the carriage">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="a" valueReference="10" causality="output" variability="continuous" initial="calculated" description="acceleration at the end of the step, under that step's force">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="position" valueReference="11" causality="output" variability="continuous" initial="calculated" description="world position: carriage position + x">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="velocity" valueReference="12" causality="output" variability="continuous" initial="calculated" description="world velocity: carriage velocity + v">
      <Real unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
