"""The FMUs against fmpy, an independent FMI 2.0 importer (issue #4)."""

import json
import math
import re

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import MODELS, ROOT
from fmu_util import Slave, names

KHEPERA_CTL = "OperantControllerKhepera.fmu"
KHEPERA_ARENA = "OperantArenaKhepera.fmu"
SENSORS = names("proximity", 8) + names("light", 8)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validation_finds_no_problem(dist, model):
    assert validate_fmu(str(dist / f"{model}.fmu")) == []


def _schema_docs():
    """Params' doc comments as schemas/params.schema.json has them, by dotted name."""
    root = json.loads((ROOT / "schemas" / "params.schema.json").read_text())
    out = {}

    def walk(prefix, node):
        for k, p in node.get("properties", {}).items():
            ref = p.get("$ref", "").removeprefix("#/$defs/")
            if ref and "properties" in root["$defs"].get(ref, {}):
                walk(f"{prefix}{k}.", root["$defs"][ref])
            else:
                out[prefix + k] = " ".join(p.get("description", "").split())

    walk("", root)
    return out


@pytest.mark.parametrize("model", MODELS)
def test_every_parameter_has_a_distinct_description_and_a_unit_or_says_dimensionless(dist, model):
    md = read_model_description(str(dist / f"{model}.fmu"))
    declared = {u.name for u in md.unitDefinitions}
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    assert params, "the model has parameters"
    texts = [v.description for v in params]
    assert all(t and len(t) > 10 for t in texts), [v.name for v in params if not v.description]
    assert len(set(texts)) == len(texts), "two parameters share a description"
    for v in params:
        assert "see the crate docs" not in v.description, v.name
        if v.type in ("Real", "Integer"):
            assert v.unit or "Dimensionless" in v.description, f"{v.name}: no unit, not said dimensionless"
        if v.unit:
            assert v.unit in declared, f"{v.name}: unit {v.unit} not in UnitDefinitions"
    if model.startswith("OperantController"):
        docs = _schema_docs()
        core = [v for v in params if v.name in docs]
        assert len(core) > 30, "Params' fields are parameters"
        for v in core:
            # The same text as the schema, less its "Unit: U." sentence.
            expected = docs[v.name].replace("[`", "`").replace("`]", "`")
            if v.unit:
                expected = expected.removesuffix(f" Unit: {v.unit}.")
            assert v.description == expected, v.name
        units = {v.name: v.unit for v in params}
        assert units["w_m"] == "rad/s" and units["target_gain"] == "1/s"
        assert units["training.node_time"] == "s"


def _signals(pulses):
    """Left obstacle pattern paired with collisions while turning left (0-10 s),
    nothing (10-12 s), the same pattern straight on with no collision (12-20 s)."""
    t = np.round(np.arange(0, 20.0001, 0.1), 10)
    dtype = [("time", float), ("collision", bool), ("target_angle", float)] + [
        (f"proximity[{i}]", float) for i in range(1, 9)
    ]
    s = np.zeros(len(t), dtype=dtype)
    s["time"] = t
    pattern = (t < 10) | (t >= 12)
    for i, v in [(1, 300.0), (2, 800.0), (3, 500.0)]:
        s[f"proximity[{i}]"] = np.where(pattern, v, 0.0)
    s["target_angle"] = np.where(t < 10, 0.6, 0.0)
    if pulses:
        s["collision"] = (t < 10) & (np.abs(t - np.round(t)) < 1e-6) & (t >= 1)
    return s


def test_simulate_fmu_collisions_paired_with_a_pattern_teach_a_turn_away(dist):
    """Eq 7: after collisions paired with an obstacle on the left while turning
    left, the same pattern alone makes the map turn right (omega < 0)."""
    out = ["omega", "winner", "fear"]
    trained = simulate_fmu(str(dist / KHEPERA_CTL), stop_time=20.0, step_size=0.1, input=_signals(True), output=out)
    control = simulate_fmu(str(dist / KHEPERA_CTL), stop_time=20.0, step_size=0.1, input=_signals(False), output=out)
    late = lambda r: r[(r["time"] > 13) & (r["time"] < 20)]
    assert np.all(late(control)["omega"] == 0.0), "no UCS, no learning: straight on"
    assert np.all(late(trained)["omega"] < -0.1), late(trained)[:5]
    assert np.all(late(trained)["fear"] > 0), "the CS pattern alone now fires the fear drive (eq 2)"


def _sense(arena, ctl):
    ctl.set_reals(SENSORS, arena.get_reals(SENSORS))
    col = arena.get("collision")
    ctl.set("collision", col)
    return col


def _act(ctl, arena):
    ctl.step()
    arena.set_reals(["wheel_left", "wheel_right"], ctl.get_reals(["wheel_left", "wheel_right"]))
    arena.step()


def _evaluate(dist, ctl, seed):
    """500 steps, learning and training off, from a new start; the
    controller's state (its training protocol's included) is put back."""
    saved = ctl.fmu.getFMUstate()
    ctl.set("learning", False)
    ctl.set("train", False)
    ctl.set("explore_node", -1)
    ctl.set("target_angle", 0.0)
    arena = Slave(dist / KHEPERA_ARENA, name="eval", start={"seed": seed}).init()
    hits = 0
    for _ in range(500):
        _sense(arena, ctl)
        _act(ctl, arena)
        hits += arena.get("collision")
    arena.close()
    ctl.fmu.setFMUstate(saved)
    ctl.fmu.freeFMUstate(saved)
    return hits


def _train_to(ctl, arena, collisions):
    """Section 5's protocol run by the controller FMU (`train`): the loop
    only feeds the sensors and the collision flag and drives the wheels."""
    ctl.set("train", True)
    steps = 0
    while ctl.get("training_collisions") < collisions:
        _sense(arena, ctl)
        _act(ctl, arena)
        steps += 1
        assert steps < 400_000, "training stalled"
    return steps


def _controller_snapshot(ctl):
    """The learned state inside the FMU's serialized state (8 bytes of the
    communication time, 1 of the lifecycle stage, then the model's JSON)."""
    state = ctl.fmu.getFMUstate()
    blob = bytes(ctl.fmu.serializeFMUstate(state))
    ctl.fmu.freeFMUstate(state)
    return json.loads(blob[9:])["controller"]


def test_fig11_through_the_fmu_pair_with_train_is_the_simulators_run_bit_for_bit(dist, operant_cli):
    """Fig 11 through two FMUs and fmpy with the controller FMU's `train`
    input (its defaults: section 5's protocol as every door runs it),
    evaluated before training and after 20, 50, 60 and 80 training
    collisions: the same collision steps per 500 as the simulator's
    `learning-curve --all-sensors` (seeds 1-3), the Fig 11 bar, and, for
    seed 1, the learned state equal to the simulator's after 60 collisions
    (Fig 12's, `experiment weights`)."""
    marks = [20, 50, 60, 80]
    rust = operant_cli("experiment", "learning-curve", "--trials", "3", "--seed", "1", "--all-sensors")
    ours = []
    for seed in (1, 2, 3):
        ctl = Slave(dist / KHEPERA_CTL, name=f"controller{seed}", start={"training.seed": seed}).init()
        arena = Slave(dist / KHEPERA_ARENA, name=f"arena{seed}", start={"seed": seed}).init()
        evals = [_evaluate(dist, ctl, seed * 1_000_003)]
        for k in marks:
            _train_to(ctl, arena, k)
            if seed == 1 and k == 60:
                snapshot = _controller_snapshot(ctl)
            evals.append(_evaluate(dist, ctl, seed * 1_000_003 + k))
        assert ctl.get("manoeuvre_contacts") <= ctl.get("training_collisions") * 10
        ctl.close()
        arena.close()
        sim = [e["collision_steps"] for e in rust["trials"][seed - 1]]
        assert evals == [sim[0]] + [sim[k // 5] for k in marks], (seed, evals, sim)
        ours.append(evals)
    median = lambda k: sorted(e[k] for e in ours)[1]
    assert median(0) >= 400, ours
    # With all 8 IR (the two rear ones too) the Khepera learns later than
    # with the paper's six front ones: by 80 here (docs/findings.md).
    assert median(4) <= 10, ours
    operant_cli("experiment", "weights", "--all-sensors", "--wander-trials", "1")
    from conftest import ROOT

    sim_state = json.loads((ROOT / "target" / "pytest-out" / "controller_khepera.json").read_text())
    assert json.dumps(snapshot, sort_keys=True) == json.dumps(sim_state, sort_keys=True)


# What learning owns in the controller's state: both drives' CS weights
# (eq 5), both maps (eqs 7, 11) and `a_adapt`'s trace and level.
LEARNED = ["z_fear", "z_pleasure", "zm_fear", "zm_pleasure", "lead", "lead_level", "lead_count"]


def test_learning_off_leaves_what_learning_owns_through_collisions(dist):
    """Trained to 10 collisions through `train`, then 400 steps with the
    parameter `learning` off, `train` off and collisions: every learned
    field of the FMU's state is as it was, bit for bit (JSON floats are
    exact), while the controller did run."""
    ctl = Slave(dist / KHEPERA_CTL, name="controller", start={"training.seed": 4}).init()
    arena = Slave(dist / KHEPERA_ARENA, name="arena", start={"seed": 4}).init()
    _train_to(ctl, arena, 10)
    before = _controller_snapshot(ctl)["state"]
    assert before["lead_count"] > 0, "training learned from collisions"
    ctl.set("learning", False)
    ctl.set("train", False)
    ctl.set("explore_node", -1)
    hits = 0
    for _ in range(400):
        _sense(arena, ctl)
        _act(ctl, arena)
        hits += arena.get("collision")
    after = _controller_snapshot(ctl)["state"]
    ctl.close()
    arena.close()
    assert hits > 0, "the evaluation touched nothing: it tests nothing"
    assert after["steps"] > before["steps"] + 399
    for key in LEARNED:
        assert json.dumps(after[key]) == json.dumps(before[key]), key


def test_train_refuses_explore_node_and_bad_settings_with_a_message(dist):
    log = []
    s = Slave(dist / KHEPERA_CTL, name="train-bad", log=log).init()
    s.set("train", True)
    s.set("explore_node", 2)
    with pytest.raises(FMICallException):
        s.step()
    assert any("train and explore_node" in m for _, _, m in log), log
    s.fmu.reset()
    with pytest.raises(FMICallException):
        s.set("training.order", "sideways")
    assert any("training.order" in m for _, _, m in log), log
    s.fmu.reset()
    s.set("training.node_time", 0.0)
    s.init()
    s.set("train", True)
    with pytest.raises(FMICallException):
        s.step()
    assert any("node_time" in m and "positive" in m for _, _, m in log), log
    s.close()


def _drive_controller(ctl, steps, k0):
    out = []
    for k in range(k0, k0 + steps):
        near = (k % 30) / 30.0
        ctl.set_reals(SENSORS, [1023 * near if i == (k // 30) % 8 else 0.0 for i in range(8)] + [400.0 - 50 * math.sin(k / 9 + i) for i in range(8)])
        ctl.set("collision", k % 30 == 29)
        ctl.step()
        out.append(tuple(ctl.get_reals(["omega", "wheel_left", "wheel_right", "fear", "pleasure", "hunger"])) + (ctl.get("winner"),))
    return out


def test_serialized_state_restored_in_another_instance_gives_identical_outputs(dist):
    a = Slave(dist / KHEPERA_CTL, name="a", start={"hunger_cycle": True}).init()
    _drive_controller(a, 400, 0)
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    a.fmu.freeFMUstate(state)
    expected = _drive_controller(a, 600, 400)
    a.close()
    b = Slave(dist / KHEPERA_CTL, name="b").init()
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    b.fmu.freeFMUstate(restored)
    assert b.get("hunger_cycle") is True, "parameters travel with the state"
    got = _drive_controller(b, 600, 400)
    b.close()
    assert got == expected
    assert len({o[3] for o in expected}) > 100, "the fear drive varies: the comparison means something"


def test_arena_state_round_trip_continues_bit_for_bit(dist):
    a = Slave(dist / KHEPERA_ARENA, name="a", start={"seed": 5}).init()
    def run(s, n):
        rows = []
        for k in range(n):
            s.set_reals(["wheel_left", "wheel_right"], [0.04, 0.04 + 0.02 * math.sin(k / 7)])
            s.step()
            rows.append(tuple(s.get_reals(SENSORS + ["x", "y", "theta"])) + (s.get("collision"),))
        return rows
    run(a, 100)
    st = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(st)
    a.fmu.freeFMUstate(st)
    expected = run(a, 300)
    a.close()
    b = Slave(dist / KHEPERA_ARENA, name="b").init()
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert run(b, 300) == expected
    b.close()


def test_bad_input_is_an_error_status_with_a_logged_message_and_reset_recovers(dist):
    log = []
    s = Slave(dist / KHEPERA_CTL, name="bad", log=log).init()
    with pytest.raises(FMICallException) as e:
        s.set("proximity[1]", float("nan"))
    assert e.value.status == 3  # fmi2Error
    assert any("proximity[1]" in m and "not finite" in m for _, _, m in log), log
    with pytest.raises(FMICallException):
        s.step()  # the instance is in the error state until reset
    s.fmu.reset()
    s.init()
    s.set("proximity[1]", 500.0)
    s.step()
    with pytest.raises(FMICallException):
        s.set("proximity[2]", -3.0)
    assert any("outside its declared range" in m for _, _, m in log), log
    s.fmu.reset()
    with pytest.raises(FMICallException):
        s.fmu.setReal([999_999], [1.0])
    assert any("unknown value reference 999999" in m for _, _, m in log), log
    s.fmu.reset()
    with pytest.raises(FMICallException):
        s.step()  # doStep before initialisation: an illegal call order
    assert any("fmi2DoStep" in m and "not allowed" in m for _, _, m in log), log
    s.fmu.reset()
    s.init()
    with pytest.raises(FMICallException):
        s.set("nodes", 9)  # a fixed parameter after initialisation
    with pytest.raises(FMICallException):
        s.fmu.getDirectionalDerivative([0], [1], [1.0])
    assert any("not supported" in m for _, _, m in log), log
    s.close()


def test_wrong_guid_fails_instantiation_cleanly(dist):
    log = []
    with pytest.raises(Exception, match="instantiate"):
        Slave(dist / KHEPERA_CTL, name="wrong", guid="{00000000-0000-0000-0000-000000000000}", log=log)
    assert any("fmuGUID" in m for _, _, m in log), log
    # The process and other instances are unaffected.
    ok = Slave(dist / KHEPERA_CTL, name="ok").init()
    ok.step()
    ok.close()


def test_weights_learned_with_the_cli_are_the_controllers_start_state(operant_cli, tmp_path):
    """`operant experiment weights --all-sensors` (the FMU's layout, trained
    as its `train` input trains) writes a controller snapshot;
    `cargo xtask fmu --state` puts it in resources/; the FMU starts trained."""
    import subprocess

    from conftest import ROOT

    operant_cli("experiment", "weights", "--all-sensors", "--wander-trials", "1")
    snap = ROOT / "target" / "pytest-out" / "controller_khepera.json"
    assert snap.exists()
    subprocess.run(
        ["cargo", "xtask", "fmu", "--state", str(snap), "--out", str(tmp_path)], cwd=ROOT, check=True
    )
    fresh = Slave(tmp_path / KHEPERA_CTL, name="trained").init()
    fresh.set_reals(["proximity[2]", "proximity[3]"], [900.0, 600.0])
    for _ in range(10):
        fresh.step()
    assert fresh.get("fear") > 0.0, "the learned CS weights fire the fear drive at once"
    assert fresh.get("omega") != 0.0, "and the learned map turns the robot"
    fresh.close()


def test_debug_logging_follows_the_categories_and_errors_always_reach_the_logger(dist):
    log = []
    s = Slave(dist / KHEPERA_CTL, name="logs", log=log, logging_on=False)
    s.init()
    assert not any("ready" in m for _, _, m in log), "logging off: no events"
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.fmu.reset()
    s.init()
    events = [(c, m) for _, c, m in log if "ready" in m]
    assert events and events[-1][0] == "logEvents", log
    n = len(log)
    s.fmu.setDebugLogging(True, ["logStatusError"])
    s.fmu.reset()
    s.init()
    assert not any("ready" in m for _, _, m in log[n:]), "events filtered out"
    with pytest.raises(FMICallException):
        s.set("target_angle", 9.0)
    assert any(c == "logStatusError" and "target_angle" in m for _, c, m in log[n:]), log[n:]
    with pytest.raises(FMICallException):
        s.fmu.setDebugLogging(True, ["noSuchCategory"])
    assert any("noSuchCategory" in m for _, _, m in log), log
    s.close()


def _raw(slave, name, *argtypes):
    """An FMU function called as a C importer would, without fmpy's argument
    types (so a state can be passed where fmpy would insist on its address)."""
    import ctypes

    addr = ctypes.cast(getattr(slave.fmu.dll, name), ctypes.c_void_p).value
    return ctypes.CFUNCTYPE(ctypes.c_int, *argtypes)(addr)


@pytest.mark.parametrize("model", MODELS)
def test_the_fmusim_state_pattern_frees_once_logs_a_warning_and_restores(dist, model):
    """fmusim 0.0.39's --final-fmu-state-file / --initial-fmu-state-file:
    `fmi2FreeFMUstate(c, s)` with the state itself, not its address. Each
    FMU frees it once (fmi2OK, the slip logged as a warning), refuses a second free with a
    logged error, and steps on from the restored bytes as it did from the
    saved state; an out-of-range fmi2StatusKind is an error, not a crash."""
    import ctypes

    vp = ctypes.c_void_p
    log = []
    s = Slave(dist / f"{model}.fmu", name="fmusim", log=log, logging_on=True).init()
    free = _raw(s, "fmi2FreeFMUstate", vp, vp)
    status = _raw(s, "fmi2GetRealStatus", vp, ctypes.c_int, ctypes.POINTER(ctypes.c_double))
    outputs = [v.name for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"]
    for _ in range(5):
        s.step()
    state = s.fmu.getFMUstate()
    saved = s.fmu.serializeFMUstate(state)
    after = []
    for _ in range(5):
        s.step()
        after.append(s.get_reals(outputs))
    assert free(s.fmu.component, state) == 0, "fmi2OK: freed as the caller meant"
    assert any(st == 1 and "itself" in m for st, _, m in log), "the slip logged as a warning"
    assert free(s.fmu.component, state) == 3, "a double free is fmi2Error"
    assert any(st == 3 and "already freed" in m for st, _, m in log), log
    t = ctypes.c_double(-1.0)
    assert status(s.fmu.component, 7, ctypes.byref(t)) == 3
    assert t.value == -1.0
    assert any("fmi2StatusKind 7" in m for _, _, m in log), log
    restored = s.fmu.deSerializeFMUstate(saved)
    s.fmu.setFMUstate(restored)
    assert free(s.fmu.component, restored) == 0
    s.t -= 0.5
    again = []
    for _ in range(5):
        s.step()
        again.append(s.get_reals(outputs))
    assert again == after, "restored from the bytes, the FMU continues as it did"
    s.close()


def _fmusim_free(slave, state):
    """fmusim's `FMI2FreeFMUstate(S, FMUState)`: the state itself where its
    address belongs (FMIUtil.c)."""
    import ctypes

    return _raw(slave, "fmi2FreeFMUstate", ctypes.c_void_p, ctypes.c_void_p)(slave.fmu.component, state)


def _pair_rows(ctl, arena, k0, k1):
    """The controller and its arena closed in a loop from step k0 to k1 (the
    controller's `train` on): every output of both after each step."""
    outs = [
        [v.name for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"] for s in (ctl, arena)
    ]
    inputs = {v.name for v in ctl.md.modelVariables if v.causality == "input"}
    sensed = [v.name for v in arena.md.modelVariables if v.causality == "output" and v.type == "Real" and v.name in inputs]
    rows = []
    for k in range(k0, k1):
        ctl.set_reals(sensed, arena.get_reals(sensed))
        ctl.set("collision", arena.get("collision"))
        for s in (ctl, arena):
            s.fmu.doStep(currentCommunicationPoint=k * 0.1, communicationStepSize=0.1)
            if s is ctl:
                arena.set_reals(["wheel_left", "wheel_right"], ctl.get_reals(["wheel_left", "wheel_right"]))
        rows.append([list(s.get_reals(o)) for s, o in zip((ctl, arena), outs)] + [arena.get("collision")])
    return rows


@pytest.mark.parametrize("body", ["Khepera", "Pioneer", "Epuck"])
def test_fmusims_save_and_resume_continue_a_run_exactly(dist, body):
    """fmusim 0.0.39's `--final-fmu-state-file` then `--initial-fmu-state-file`
    with `--start-time 5`, call for call (FMI2CSSimulation.c, FMIUtil.c), on
    the controller and the arena of one body closed in a loop: save =
    initialise, step to 5 s, get and serialize the state, free it the way
    fmusim does (the state itself), terminate; resume = a fresh instance,
    deserialize, set, free the same way, step on from 5 s with no
    initialization. Every call of both FMUs returns fmi2OK, and 0-5 saved
    plus 5-10 resumed equals a continuous 0-10 in every output, every step."""
    ctl_fmu, arena_fmu = dist / f"OperantController{body}.fmu", dist / f"OperantArena{body}.fmu"
    pair = lambda tag, calls: (
        Slave(ctl_fmu, name=f"ctl-{tag}", start={"train": True, "training.seed": 3}, calls=calls),
        Slave(arena_fmu, name=f"arena-{tag}", start={"seed": 3}, calls=calls),
    )
    ctl, arena = (s.init() for s in pair("continuous", None))
    continuous = _pair_rows(ctl, arena, 0, 100)
    ctl.close()
    arena.close()
    assert any(r[-1] for r in continuous), "the arena's robot collides within 10 s"
    assert len({tuple(r[1]) for r in continuous}) > 50, "and moves"

    calls = []
    ctl, arena = (s.init() for s in pair("save", calls))
    saved_rows = _pair_rows(ctl, arena, 0, 50)
    files = []
    for s in (ctl, arena):
        state = s.fmu.getFMUstate()
        files.append(bytes(s.fmu.serializeFMUstate(state)))
        assert _fmusim_free(s, state) == 0, "fmi2OK for fmusim's free"
        s.fmu.terminate()
        s.fmu.freeInstance()
    ctl, arena = pair("resume", calls)
    for s, b in zip((ctl, arena), files):
        state = s.fmu.deSerializeFMUstate(b)
        s.fmu.setFMUstate(state)
        assert _fmusim_free(s, state) == 0
    resumed_rows = _pair_rows(ctl, arena, 50, 100)
    for s in (ctl, arena):
        s.fmu.terminate()
        s.fmu.freeInstance()
    statuses = [c for c in calls if re.search(r" -> [A-Z]+$", c) and not c.endswith(" -> OK")]
    assert not statuses, statuses[:5]
    assert any("fmi2SetFMUstate" in c for c in calls) and any("fmi2DoStep" in c for c in calls)
    assert saved_rows + resumed_rows == continuous
