<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OperantArenaEpuck" guid="{5cc2de85-591a-b97b-86a4-fe489f42f810}" description="A differential-drive robot in a 2D arena (operant-sim): wheel speeds in, raw sensor readings, collision and pose out" generationTool="operant-fmu 0.2.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="OperantArenaEpuck" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m"/>
    <Unit name="m/s"/>
    <Unit name="rad"/>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="calls into the FMU and what they did"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusError" description="calls that returned fmi2Error or fmi2Fatal"/>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="scenario" valueReference="0" causality="parameter" variability="fixed" description="A built-in scenario&apos;s name, or a TOML file in the FMU&apos;s resources.">
      <String start="epuck_boxes"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="1" causality="parameter" variability="fixed" description="Seed of the start pose, sensor noise and slip. Dimensionless (any integer).">
      <Integer start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_left" valueReference="2" causality="input" variability="continuous" description="left wheel speed">
      <Real start="0.0" unit="m/s" min="-0.128" max="0.128"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_right" valueReference="3" causality="input" variability="continuous" description="right wheel speed">
      <Real start="0.0" unit="m/s" min="-0.128" max="0.128"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[1]" valueReference="4" causality="output" variability="continuous" description="IR proximity (larger = closer) at -18 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[2]" valueReference="5" causality="output" variability="continuous" description="IR proximity (larger = closer) at -49 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[3]" valueReference="6" causality="output" variability="continuous" description="IR proximity (larger = closer) at -90 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[4]" valueReference="7" causality="output" variability="continuous" description="IR proximity (larger = closer) at -150 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[5]" valueReference="8" causality="output" variability="continuous" description="IR proximity (larger = closer) at +150 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[6]" valueReference="9" causality="output" variability="continuous" description="IR proximity (larger = closer) at +90 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[7]" valueReference="10" causality="output" variability="continuous" description="IR proximity (larger = closer) at +49 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[8]" valueReference="11" causality="output" variability="continuous" description="IR proximity (larger = closer) at +18 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="collision" valueReference="12" causality="output" variability="discrete" description="the UCS: the body pushes into an obstacle, or a sonar reads its minimum range" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="light_increase" valueReference="13" causality="output" variability="discrete" description="summed normalised light rose by more than 0.02 since the last step" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="14" causality="output" variability="continuous" description="true position x" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="15" causality="output" variability="continuous" description="true position y" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="16" causality="output" variability="continuous" description="true heading, counter-clockwise from +x" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
