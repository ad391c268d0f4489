"""The two FMUs connected by an OSP system structure (tests/osp), run by
libcosim (libcosimpy, the Open Simulation Platform's co-simulation library)."""

import pathlib

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver

OSP = pathlib.Path(__file__).resolve().parents[1] / "osp"


def test_osp_system_structure_closes_the_loop_in_libcosim(dist):
    ex = CosimExecution.from_osp_config_file(str(OSP))
    assert ex.num_slaves() == 2
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    arena = ex.slave_index_from_instance_name("arena")
    ctl = ex.slave_index_from_instance_name("controller")
    av = {v.name.decode(): v.reference for v in ex.slave_variables(arena)}
    cv = {v.name.decode(): v.reference for v in ex.slave_variables(ctl)}
    poses, fear, collisions, winners = [], [], 0, set()
    for _ in range(300):  # 300 x 5 steps of 0.1 s
        assert ex.step(5)
        poses.append(obs.last_real_values(arena, [av["x"], av["y"]]))
        fear.append(obs.last_real_values(ctl, [cv["fear"]])[0])
        collisions += obs.last_boolean_values(arena, [av["collision"]])[0]
        if not collisions:
            winners.add(obs.last_integer_values(ctl, [cv["winner"]])[0])
    x0, y0 = poses[0]
    moved = max(abs(x - x0) + abs(y - y0) for x, y in poses)
    assert moved > 0.05, "the arena drove on the controller's wheel speeds"
    assert collisions > 0, "the untrained robot met an obstacle"
    assert max(fear) > 0.0, "collisions reached the controller, and its fear drive fired"
    # Untrained, before its first collision, the map stays on node 3,
    # straight on (afterwards `escape` turns it away at a touch with what
    # that collision taught); learned avoidance through libcosim is the
    # next test's, trained.
    assert winners == {3}, winners


def _execution(seed, start):
    """The OSP structure's two FMUs, the arena at `seed`, the controller's
    start values `start` ({name: bool or int}), with an override manipulator."""
    from libcosimpy.CosimManipulator import CosimManipulator

    ex = CosimExecution.from_osp_config_file(str(OSP))
    arena = ex.slave_index_from_instance_name("arena")
    ctl = ex.slave_index_from_instance_name("controller")
    av = {v.name.decode(): v.reference for v in ex.slave_variables(arena)}
    cv = {v.name.decode(): v.reference for v in ex.slave_variables(ctl)}
    ex.integer_initial_value(arena, av["seed"], seed)
    for name, value in start.items():
        if isinstance(value, bool):
            ex.boolean_initial_value(ctl, cv[name], value)
        else:
            ex.integer_initial_value(ctl, cv[name], value)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    return ex, obs, man, arena, ctl, av, cv


def _collision_steps(ex, obs, arena, av, steps=500):
    hits = 0
    for _ in range(steps):
        assert ex.step(1)
        hits += obs.last_boolean_values(arena, [av["collision"]])[0]
    return hits


def test_fig11_in_libcosim_the_controller_fmu_trains_itself_then_avoids():
    """Fig 11 through libcosim: untrained (learning off), 500 steps mostly in
    collision; trained by the controller FMU's own protocol (`train`, the
    loop only connects sensors and wheels) to 80 training collisions, then
    500 steps with training and learning off from where it stands: nearly none."""
    untrained, trained = [], []
    for seed in (1, 2, 3):
        ex, obs, _, arena, _, av, _ = _execution(seed, {"learning": False})
        untrained.append(_collision_steps(ex, obs, arena, av))
        ex, obs, man, arena, ctl, av, cv = _execution(seed, {"train": True, "training.collisions": 80})
        for k in range(200_000):
            assert ex.step(1)
            if obs.last_integer_values(ctl, [cv["training_phase"]])[0] == 3:
                break
        assert obs.last_integer_values(ctl, [cv["training_collisions"]])[0] == 80
        man.slave_boolean_values(ctl, [cv["train"], cv["learning"]], [False, False])
        trained.append(_collision_steps(ex, obs, arena, av))
    print("collision steps per 500, untrained / trained:", untrained, trained)
    med = lambda v: sorted(v)[1]
    assert med(untrained) >= 400, (untrained, trained)
    assert med(trained) <= 10, (untrained, trained)
