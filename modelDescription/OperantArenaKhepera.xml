<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OperantArenaKhepera" guid="{963899f1-4388-a827-7418-a38e1a3f005c}" description="A differential-drive robot in a 2D arena (operant-sim): wheel speeds in, raw sensor readings, collision and pose out" generationTool="operant-fmu 0.2.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="OperantArenaKhepera" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivative="false"/>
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
      <String start="khepera_cluttered"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="1" causality="parameter" variability="fixed" description="Seed of the start pose, sensor noise and slip. Dimensionless (any integer).">
      <Integer start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_left" valueReference="2" causality="input" variability="continuous" description="left wheel speed">
      <Real start="0.0" unit="m/s" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_right" valueReference="3" causality="input" variability="continuous" description="right wheel speed">
      <Real start="0.0" unit="m/s" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[1]" valueReference="4" causality="output" variability="continuous" description="IR proximity (larger = closer) at +90 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[2]" valueReference="5" causality="output" variability="continuous" description="IR proximity (larger = closer) at +45 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[3]" valueReference="6" causality="output" variability="continuous" description="IR proximity (larger = closer) at +10 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[4]" valueReference="7" causality="output" variability="continuous" description="IR proximity (larger = closer) at -10 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[5]" valueReference="8" causality="output" variability="continuous" description="IR proximity (larger = closer) at -45 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[6]" valueReference="9" causality="output" variability="continuous" description="IR proximity (larger = closer) at -90 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[7]" valueReference="10" causality="output" variability="continuous" description="IR proximity (larger = closer) at +180 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="proximity[8]" valueReference="11" causality="output" variability="continuous" description="IR proximity (larger = closer) at +180 deg" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[1]" valueReference="12" causality="output" variability="continuous" description="ambient light at +90 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[2]" valueReference="13" causality="output" variability="continuous" description="ambient light at +45 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[3]" valueReference="14" causality="output" variability="continuous" description="ambient light at +10 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[4]" valueReference="15" causality="output" variability="continuous" description="ambient light at -10 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[5]" valueReference="16" causality="output" variability="continuous" description="ambient light at -45 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[6]" valueReference="17" causality="output" variability="continuous" description="ambient light at -90 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[7]" valueReference="18" causality="output" variability="continuous" description="ambient light at +180 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="light[8]" valueReference="19" causality="output" variability="continuous" description="ambient light at +180 deg (lower = brighter)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="collision" valueReference="20" causality="output" variability="discrete" description="the UCS: the body pushes into an obstacle, or a sonar reads its minimum range" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="light_increase" valueReference="21" causality="output" variability="discrete" description="summed normalised light rose by more than 0.02 since the last step" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="22" causality="output" variability="continuous" description="true position x" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="23" causality="output" variability="continuous" description="true position y" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="24" causality="output" variability="continuous" description="true heading, counter-clockwise from +x" initial="calculated">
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
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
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
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
