<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OperantControllerEpuck" guid="{8c16255f-cf5f-c4d2-e12e-23c2f123ac89}" description="Chang &amp; Gaudiano&apos;s conditioning network (eqs 1-11, fear and pleasure drives, hunger cycle): one cycle per doStep" generationTool="operant-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="OperantControllerEpuck" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s"/>
    <Unit name="rad"/>
    <Unit name="rad/s"/>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="calls into the FMU and what they did"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusError" description="calls that returned fmi2Error or fmi2Fatal"/>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="a" valueReference="0" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="a_w" valueReference="1" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="conditioned_gain" valueReference="2" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="15.0"/>
    </ScalarVariable>
    <ScalarVariable name="credit" valueReference="3" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <String start="desired"/>
    </ScalarVariable>
    <ScalarVariable name="cs_threshold" valueReference="4" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="drive_decay" valueReference="5" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <String start="always"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.dt" valueReference="6" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.eat_rate" valueReference="7" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_depletion" valueReference="8" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_level" valueReference="9" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_recovery" valueReference="10" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.006"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_tonic" valueReference="11" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_depletion" valueReference="12" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_need" valueReference="13" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_recovery" valueReference="14" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_tonic" valueReference="15" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.satiety_gain" valueReference="16" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger_cycle" valueReference="17" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="18" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.999"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="19" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="map_learning" valueReference="20" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <String start="ucs_only"/>
    </ScalarVariable>
    <ScalarVariable name="nodes" valueReference="21" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Integer start="7"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="22" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="reward_floor" valueReference="23" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="reward_threshold" valueReference="24" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="sigma" valueReference="25" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_desired" valueReference="26" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="stm_trace" valueReference="27" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="t_y" valueReference="28" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="target_gain" valueReference="29" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="trace_freeze_on_collision" valueReference="30" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="trace_role" valueReference="31" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <String start="learning"/>
    </ScalarVariable>
    <ScalarVariable name="ucs_onset_only" valueReference="32" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="w_m" valueReference="33" causality="parameter" variability="fixed" description="operant_core::Params field (see the crate docs)">
      <Real start="8.0"/>
    </ScalarVariable>
    <ScalarVariable name="learning" valueReference="34" causality="parameter" variability="tunable" description="learning on (false: evaluation mode, weights untouched)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_margin" valueReference="35" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="1.4"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_max" valueReference="36" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_time" valueReference="37" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="1.4799999999999998"/>
    </ScalarVariable>
    <ScalarVariable name="training.collisions" valueReference="38" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="training.executed" valueReference="39" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="training.manoeuvre" valueReference="40" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <String start="sensed"/>
    </ScalarVariable>
    <ScalarVariable name="training.near_rise" valueReference="41" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="training.node_time" valueReference="42" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="training.order" valueReference="43" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <String start="brief"/>
    </ScalarVariable>
    <ScalarVariable name="training.seed" valueReference="44" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="training.turn_speed" valueReference="45" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Real start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="training.unstuck" valueReference="46" causality="parameter" variability="tunable" description="section 5&apos;s training protocol (operant_core::TrainingConfig field), used while `train` is true">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[1]" valueReference="47" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[2]" valueReference="48" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[3]" valueReference="49" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[4]" valueReference="50" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[5]" valueReference="51" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[6]" valueReference="52" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[7]" valueReference="53" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[8]" valueReference="54" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="collision" valueReference="55" causality="input" variability="discrete" description="the UCS: bump, minimum range or stalled wheels">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="target_angle" valueReference="56" causality="input" variability="continuous" description="heading error to a target, counter-clockwise positive (0 = straight on)">
      <Real start="0.0" unit="rad" min="-3.141592653589793" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="explore_node" valueReference="57" causality="input" variability="discrete" description="section 5 training: node k turned on (desired and executed); -1 = off">
      <Integer start="-1" min="-1" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="train" valueReference="58" causality="input" variability="discrete" description="section 5&apos;s training protocol run by the FMU: while true the wheel outputs carry the turned-on node or the get-free manoeuvre; the importer only feeds the sensors and the collision flag">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="59" causality="output" variability="continuous" description="angular velocity of the winning node (eq 10), counter-clockwise positive" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_left" valueReference="60" causality="output" variability="continuous" description="left wheel speed" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_right" valueReference="61" causality="output" variability="continuous" description="right wheel speed" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="winner" valueReference="62" causality="output" variability="discrete" description="J, the winning angular-map node (0 = fastest right turn)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="fear" valueReference="63" causality="output" variability="continuous" description="fear drive activation y (eq 2)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="pleasure" valueReference="64" causality="output" variability="continuous" description="pleasure drive activation y (eq 2)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="hunger" valueReference="65" causality="output" variability="continuous" description="hunger signal (section 4.3; 1 when the cycle is off)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="training_phase" valueReference="66" causality="output" variability="discrete" description="the training protocol&apos;s phase this step: 0 node on, 1 backing, 2 turning, 3 done (its collisions reached), -1 not training" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="training_node" valueReference="67" causality="output" variability="discrete" description="the node the training protocol turned on (or last turned on)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="training_collisions" valueReference="68" causality="output" variability="discrete" description="training collisions so far (UCS onsets with a node on)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="manoeuvre_contacts" valueReference="69" causality="output" variability="discrete" description="steps in contact during the get-free manoeuvre so far (never training collisions)" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
