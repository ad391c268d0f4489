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
        winners.add(obs.last_integer_values(ctl, [cv["winner"]])[0])
    x0, y0 = poses[0]
    moved = max(abs(x - x0) + abs(y - y0) for x, y in poses)
    assert moved > 0.05, "the arena drove on the controller's wheel speeds"
    assert collisions > 0, "the untrained robot met an obstacle"
    assert max(fear) > 0.0, "collisions reached the controller, and its fear drive fired"
    assert len(winners) > 1, "the map turned the robot: learned avoidance"
