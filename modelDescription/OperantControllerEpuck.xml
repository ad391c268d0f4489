<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OperantControllerEpuck" guid="{478d932a-57af-1369-a39c-b4c02aade124}" description="Chang &amp; Gaudiano&apos;s conditioning network (eqs 1-11, fear and pleasure drives, hunger cycle): one cycle per doStep" generationTool="operant-fmu 0.2.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="OperantControllerEpuck" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s"/>
    <Unit name="m/s"/>
    <Unit name="rad"/>
    <Unit name="rad/s"/>
    <Unit name="s"/>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="calls into the FMU and what they did"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusError" description="calls that returned fmi2Error or fmi2Fatal"/>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="a" valueReference="0" causality="parameter" variability="fixed" description="A, the shunting constant of sensory STM: x_i = I_i / (A + sum_j I_j). A = 0 is eq 1 as printed, which is scale-invariant (a faint far obstacle gives the same pattern as a near one); A &gt; 0 lets x grow with proximity. Inputs are normalised to 0..1 by each CS&apos;s full scale, so A is dimensionless. Prototype: 1000 for 0..1023 readings, about 1.0 here. With `a_adapt` the proximity CSs use it only until the first collision. Dimensionless.">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="a_adapt" valueReference="1" causality="parameter" variability="fixed" description="A learned from collisions (eq 1 for the proximity CSs; light CSs keep `a`): after the first collision UCS, A is this times the mean, over collision UCSs, of a trace of the largest proximity input before contact. 0: A stays `a`. A robot&apos;s sensors tell how near &quot;about to touch&quot; is only by what they read just before it touches, and that differs across robots (the trace at contact: Khepera IR 0.72, the octagon Pioneer&apos;s sonars 0.55, the e-puck&apos;s IR 0.29), so one fixed A suits one robot (best fixed A, Fig 13&apos;s coverage against the Braitenberg avoider: Khepera 1, Pioneer 1-1.5, e-puck 0.25-0.5). Default 1.7 (docs/findings.md): coverage 1.09, 0.83 and 0.94 on the three simulated robots (Khepera, Pioneer, e-puck) and 0.79-0.94 in Enki at 1-1.5 contact steps per 500 (A fixed at 1: 1.05, 0.76, 0.75 and 0.74-0.77 at 10); 1.6 to 1.9 meet the simulated robots&apos; bars, 1.4 drops the Pioneer to 0.70. Dimensionless.">
      <Real start="1.7"/>
    </ScalarVariable>
    <ScalarVariable name="a_adapt_decay" valueReference="2" causality="parameter" variability="fixed" description="Decay per step of `a_adapt`&apos;s trace of the largest proximity input (held while in contact, as `trace_freeze_on_collision` holds x1&apos;s). 0.9: about the last 10 steps before contact; at 0.8 the trace is nearly the reading at contact and tells the robots less apart. Dimensionless (a factor per step).">
      <Real start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="a_w" valueReference="3" causality="parameter" variability="fixed" description="a_w, slope of the map&apos;s sigmoid (eqs 6, 10). Dimensionless.">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="conditioned_gain" valueReference="4" causality="parameter" variability="fixed" description="Gain of eq 9&apos;s conditioned component (sum_i x2_i zm_ij) against the excitatory Gaussian&apos;s height 1; 1 is eq 9 as printed. Default 15: the sweep&apos;s best for the Khepera and the Pioneer (20 trials each). With A fixed at 1, Enki&apos;s e-puck, whose IR reads a twentieth of full scale 3 cm out, wanted 20-30; `a_adapt` gives it its own A instead. Dimensionless.">
      <Real start="15.0"/>
    </ScalarVariable>
    <ScalarVariable name="credit" valueReference="5" causality="parameter" variability="fixed" description="Which node eqs 7 and 11 credit. Default G (desired), as printed: the node the Fig 11 protocol turned on (sweep: crediting J does much worse).">
      <String start="desired"/>
    </ScalarVariable>
    <ScalarVariable name="cs_threshold" valueReference="6" causality="parameter" variability="fixed" description="Gamma, the threshold of each proximity CS node&apos;s output signal, [x1 - Gamma]+ (Grossberg&apos;s threshold-linear signal function), applied after eq 1 and before everything that reads x1; 0 (the default) is eq 1 as printed. Sensor noise stays below it, so grown drive weights (eq 5) cannot fire fear on noise alone. Dimensionless.">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="desired_in_approach" valueReference="7" causality="parameter" variability="fixed" description="Use `sigma_desired` also when the pleasure drive wins. Off (the default): approach uses eq 8&apos;s `sigma` as printed, so the learned light weights (eq 11) alone pick the turn and a robot that has passed the light turns back to it; the narrow Gaussian is for avoidance, where a faint obstacle should leave the robot on its course. Measured (`reproduce`, 5 trials): the mean distance to the moving light (Fig 15) 0.171 m with it on, 0.096 off (untrained 0.316); multi-drive&apos;s steps near a light 148 on, 265 off; static light reached 20 of 20 either way.">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="drive_decay" valueReference="8" causality="parameter" variability="fixed" description="When L acts (eq 5).">
      <String start="always"/>
    </ScalarVariable>
    <ScalarVariable name="escape" valueReference="9" causality="parameter" variability="fixed" description="At a collision (the frame&apos;s UCS) with fear winning, the least-inhibited node of the map wins, whatever the desired one: &quot;the robot makes wide and fast turns when it gets very close&quot; (section 5). A trained robot that touches then turns away instead of pushing on (an untrained one, whose inhibition is flat, still pushes: Fig 11&apos;s first trial). Off: eq 10&apos;s argmax of eq 9 as printed. Measured (20 trials, seeds 1-20, Fig 11&apos;s evaluation at 80 training collisions): trials at most 25 collision steps per 500 go from 14 to 17 (Khepera) and 2 to 17 (the simulator&apos;s e-puck), Pioneer 14 either way, Fig 13&apos;s coverage unchanged. Escaping whenever no node is active, not only at contact, spins the Khepera in place (0.40 of the avoider&apos;s cells).">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="escape_hold" valueReference="10" causality="parameter" variability="fixed" description="With `escape_persist`: control steps each of the escape&apos;s commands is held before the next is tried. 1 (the default): a command that did not free the robot in one step is not repeated, right for a robot whose wheels answer within a step. A vehicle whose speed lags (0.3 s at 10 Hz: a forward step of 0.1 s before a backing one moves it nowhere) needs about 1.5 time constants&apos; worth of steps (5 at 10 Hz for 0.3 s, docs/findings.md). Dimensionless (control steps).">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="escape_persist" valueReference="11" causality="parameter" variability="fixed" description="With `escape`: at a contact the escape reads the fear population&apos;s learned map on the STM trace (the pattern before contact, held while it lasts), takes the side of the map whose summed inhibition is least (Fig 12&apos;s contrast, not the near-tie between the map&apos;s two ends), and while the contact lasts steps through that side&apos;s nodes in order of least inhibition, each forward then backing, then the other side&apos;s: a command that did not free the robot is not repeated. Off: `escape` picks the least-inhibited node on every contact step. Measured (seeds 1-20, Fig 11&apos;s evaluation, docs/findings.md): the trained Khepera, flipping between the map&apos;s two ends 46 degrees a step against a box, and the octagon Pioneer, turning into a wall it cannot turn against, no longer stay stuck.">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.dt" valueReference="12" causality="parameter" variability="fixed" description="Time units per controller step for the dipoles&apos; Euler integration. Dimensionless.">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.eat_rate" valueReference="13" causality="parameter" variability="fixed" description="Phasic input to the food dipole&apos;s on-channel while eating. Dimensionless.">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_depletion" valueReference="14" causality="parameter" variability="fixed" description="Transmitter depletion rate of the food dipole (times S^2). Dimensionless (a rate per dipole time unit).">
      <Real start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_level" valueReference="15" causality="parameter" variability="fixed" description="Normalised brightness (0..1) of the brightest light CS at which food is present. Dimensionless.">
      <Real start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_recovery" valueReference="16" causality="parameter" variability="fixed" description="Transmitter recovery rate of the food dipole (per time unit). Dimensionless (a rate per dipole time unit).">
      <Real start="0.006"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.food_tonic" valueReference="17" causality="parameter" variability="fixed" description="Tonic arousal of both food-dipole channels. Dimensionless.">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_depletion" valueReference="18" causality="parameter" variability="fixed" description="Transmitter depletion rate of the hunger dipole (times S). Dimensionless (a rate per dipole time unit).">
      <Real start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_need" valueReference="19" causality="parameter" variability="fixed" description="Constant need added to the hunger on-channel: hunger returns when fullness fades. Dimensionless.">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_recovery" valueReference="20" causality="parameter" variability="fixed" description="Transmitter recovery rate of the hunger dipole. Dimensionless (a rate per dipole time unit).">
      <Real start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.hunger_tonic" valueReference="21" causality="parameter" variability="fixed" description="Tonic arousal of both hunger-dipole channels. Dimensionless.">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="hunger.satiety_gain" valueReference="22" causality="parameter" variability="fixed" description="Gain from the food dipole&apos;s rebound (satiety) to the hunger off-channel. Dimensionless.">
      <Real start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="hunger_cycle" valueReference="23" causality="parameter" variability="fixed" description="Run the gated-dipole hunger cycle (section 4.3). Off: hunger is always on, the simplification of section 4.2.">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="24" causality="parameter" variability="fixed" description="L, decay of CS-to-drive weights per step (eq 5). Dimensionless.">
      <Real start="0.999"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="25" causality="parameter" variability="fixed" description="M, learning rate of polyvalent-cell-to-map weights (eqs 7, 11); at most 1 so that the weights stay in [-1, 0] and [0, 1]. Sweep: 0.2 (0.5 learns as fast with a weaker Fig 12 pattern; 0.1 is slower). Dimensionless.">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="map_learning" valueReference="26" causality="parameter" variability="fixed" description="When eqs 7 and 11 learn.">
      <String start="ucs_only"/>
    </ScalarVariable>
    <ScalarVariable name="nodes" valueReference="27" causality="parameter" variability="fixed" description="N, nodes in the angular-velocity map (Fig 3). The paper used 11; the prototype needed few nodes (7) for the map to turn the robot at all. Dimensionless (a count).">
      <Integer start="7"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="28" causality="parameter" variability="fixed" description="P, learning rate of CS-to-drive weights (eq 5). Dimensionless.">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="reward_floor" valueReference="29" causality="parameter" variability="fixed" description="The reward UCS also needs the summed light input (eq 1 over the light CSs) at or above this: a rise in the dark is sensor noise. 0 drops the condition. Measured: with 0, a Khepera&apos;s 8 light CSs in a dark arena fire the reward on 7.6% of steps, and the pleasure drive then learns the proximity CSs (eq 5) and beats fear with an unlearned map; with 0.1 (the default), none. With the brief protocol in every door, the 8 + 8 Khepera link learns by 80 training collisions only with it (median collision steps per 500: 0 of 5 trials at most 10 without, 4 with). Dimensionless.">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="reward_threshold" valueReference="30" causality="parameter" variability="fixed" description="Reward UCS: a rise of summed normalised light input above this in one step. Dimensionless.">
      <Real start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="side_hysteresis" valueReference="31" causality="parameter" variability="fixed" description="Head start, while fear wins, of the side of the map (the nodes turning the same way) that the last winner was on, as a fraction of the mean size of eq 9&apos;s conditioned input: a robot facing an obstacle keeps turning one way instead of flipping between the map&apos;s two ends, and none when nothing is near. 0 (the default): eq 10 as printed. At 0.2 the Pioneer meets Fig 11&apos;s 20-trial count, but Fig 13&apos;s Khepera covers 0.64 of the avoider&apos;s cells and section 5&apos;s goals fall to 13 of 20 (docs/findings.md). Dimensionless.">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="sigma" valueReference="32" causality="parameter" variability="fixed" description="sigma of the map&apos;s Gaussian (eq 8), in nodes. Prototype: 20, broad against the node spacing, so that the learned inhibition picks the node. Dimensionless (node spacings).">
      <Real start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_desired" valueReference="33" causality="parameter" variability="fixed" description="sigma of eq 9&apos;s excitatory component alone (eq 8 centred on the desired node n_d), in nodes; 0 uses `sigma`, as printed. The default 2 (with `conditioned_gain` 15): a faint obstacle leaves the robot on its course and a near one turns it, so the trained robot wanders; with the printed flat Gaussian any fear picks the least-inhibited node, an outer one, and it turns in place (Fig 13: 0.11 of a Braitenberg avoider&apos;s cells against 1.05; docs/findings.md). Dimensionless (node spacings).">
      <Real start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="stm_trace" valueReference="34" causality="parameter" variability="fixed" description="Decay of the STM trace of x1 (0 gives eq 1 exactly). With d &gt; 0 the network uses x~(t) = d x~(t-1) + (1-d) x1(t), so that the pattern just before a collision is what the UCS meets. Dimensionless (a factor per step).">
      <Real start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="t_y" valueReference="35" causality="parameter" variability="fixed" description="T_y, the drive threshold (eq 2). Prototype: 0.02. Dimensionless.">
      <Real start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="target_gain" valueReference="36" causality="parameter" variability="fixed" description="Gain from the target angle (rad) to the desired angular velocity alpha (rad/s): &quot;the angular velocity is proportional to the angle between the robot&apos;s heading and the target&quot; (section 4.1). Default 0.25: a gentle pull, so the learned avoidance deviates the robot around obstacles (section 5&apos;s goals: 19 of 20 reached in the cluttered arena, 16 at 0.5, 14 at 0.75, 12 at 1). Training is unaffected: a node&apos;s target angle scales with it.">
      <Real start="0.25" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="trace_freeze_on_collision" valueReference="37" causality="parameter" variability="fixed" description="With `stm_trace` &gt; 0: hold the trace while in collision, so the UCS meets the pattern of the step before contact.">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="trace_role" valueReference="38" causality="parameter" variability="fixed" description="Where the trace is used. Default `Learning`: the drives and the map act on the present x1, so fear ends as soon as the obstacle is out of view (with `All` the trace keeps a spin going past the free heading).">
      <String start="learning"/>
    </ScalarVariable>
    <ScalarVariable name="ucs_onset_only" valueReference="39" causality="parameter" variability="fixed" description="UCS of eq 2 only at a collision&apos;s onset (one learning step per collision event) rather than on every step spent in contact.">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="w_m" valueReference="40" causality="parameter" variability="fixed" description="w_m, the maximum angular velocity constant (eqs 6, 10), rad/s. The outer node turns at w_m / (2 a_w); prototype: 8 rad/s.">
      <Real start="8.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="learning" valueReference="41" causality="parameter" variability="tunable" description="learning on (false: evaluation mode, weights untouched)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_margin" valueReference="42" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Sensed: time backing on after the contact has cleared, s.">
      <Real start="1.4" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_max" valueReference="43" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Sensed: the longest backing, s.">
      <Real start="3.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="training.back_time" valueReference="44" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Blind: time backing, s.">
      <Real start="1.4799999999999998" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="training.collisions" valueReference="45" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Training collisions after which training is over and the controller drives on its own (the &quot;evaluation&quot; phase); 0: train on. Dimensionless (a count).">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="training.executed" valueReference="46" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): The turned-on node is executed (its eq 10 angular velocity at cruise speed) rather than only desired (its target angle, the map steering).">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="training.manoeuvre" valueReference="47" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): The get-free manoeuvre.">
      <String start="sensed"/>
    </ScalarVariable>
    <ScalarVariable name="training.near_rise" valueReference="48" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Sensed: a rear CS whose input (eq 1&apos;s I, 0 to 1) rises by more than this above its value when backing began stops the backing. Dimensionless.">
      <Real start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="training.node_time" valueReference="49" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): How long one node stays on without a collision, s: &quot;a brief time&quot;.">
      <Real start="1.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="training.order" valueReference="50" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): The order of nodes.">
      <String start="brief"/>
    </ScalarVariable>
    <ScalarVariable name="training.seed" valueReference="51" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Seed of the fresh headings. Dimensionless (any integer).">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="training.turn_speed" valueReference="52" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Wheel speed turning in place, in cruise speeds (at most the wheels&apos; `max_speed`). Dimensionless (cruise speeds).">
      <Real start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="training.unstuck" valueReference="53" causality="parameter" variability="tunable" description="Training (section 5, while `train` is true): Once training is over (`Phase::Done`, or a trainer made by `Trainer::driving`), a contact (a stall or a touch) runs the get-free manoeuvre and hands back to the controller: getting unstuck is a behaviour, not only a training step. Off: the controller alone drives.">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[1]" valueReference="54" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[2]" valueReference="55" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[3]" valueReference="56" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[4]" valueReference="57" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[5]" valueReference="58" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[6]" valueReference="59" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[7]" valueReference="60" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="proximity[8]" valueReference="61" causality="input" variability="continuous" description="raw IR reading, larger = closer">
      <Real start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="collision" valueReference="62" causality="input" variability="discrete" description="the UCS: bump, minimum range or stalled wheels">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="target_angle" valueReference="63" causality="input" variability="continuous" description="heading error to a target, counter-clockwise positive (0 = straight on)">
      <Real start="0.0" unit="rad" min="-3.141592653589793" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="explore_node" valueReference="64" causality="input" variability="discrete" description="section 5 training: node k turned on (desired and executed); -1 = off">
      <Integer start="-1" min="-1" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="train" valueReference="65" causality="input" variability="discrete" description="section 5&apos;s training protocol run by the FMU: while true the wheel outputs carry the turned-on node or the get-free manoeuvre; the importer only feeds the sensors and the collision flag">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="66" causality="output" variability="continuous" description="angular velocity of the winning node (eq 10), counter-clockwise positive" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_left" valueReference="67" causality="output" variability="continuous" description="left wheel speed" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_right" valueReference="68" causality="output" variability="continuous" description="right wheel speed" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="winner" valueReference="69" causality="output" variability="discrete" description="J, the winning angular-map node (0 = fastest right turn)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="fear" valueReference="70" causality="output" variability="continuous" description="fear drive activation y (eq 2)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="pleasure" valueReference="71" causality="output" variability="continuous" description="pleasure drive activation y (eq 2)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="hunger" valueReference="72" causality="output" variability="continuous" description="hunger signal (section 4.3; 1 when the cycle is off)" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="training_phase" valueReference="73" causality="output" variability="discrete" description="the training protocol&apos;s phase this step: 0 node on, 1 backing, 2 turning, 3 done (its collisions reached), -1 not training" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="training_node" valueReference="74" causality="output" variability="discrete" description="the node the training protocol turned on (or last turned on)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="training_collisions" valueReference="75" causality="output" variability="discrete" description="training collisions so far (UCS onsets with a node on)" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="manoeuvre_contacts" valueReference="76" causality="output" variability="discrete" description="steps in contact during the get-free manoeuvre so far (never training collisions)" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
