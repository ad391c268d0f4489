"""A fleet of operant-zenoh services (issue 20), as separate processes,
driven by eclipse-zenoh's Python binding: two `operant-zenoh store` routers
(each holding the robots' shared states), three `serve --fleet` services
and 48 robots at 20 Hz, every one a zenoh client of either router. Who owns
a robot is computed here, independently of the Rust code (rendezvous
hashing, FNV-1a + SplitMix64), and checked against the `service` each
robot's status names. Then kill -9 of a service, and of a router."""

import json
import signal
import time

import jsonschema
import pytest

from conftest import ROOT, free_port, stop_all, wait_listening, zenoh_spawner
from fleet_common import (
    LEASE_MS,
    SAVE_EVERY,
    Robots,
    assert_nothing_lost,
    assert_restored,
    kill_member,
    owner,
    wait_for,
    zenoh_config,
)

ROBOTS = [f"bot{i}" for i in range(48)]


def client_config(tmp_path, name, ports, mode="client"):
    return zenoh_config(tmp_path / f"{name}.json5", [f"tcp/127.0.0.1:{p}" for p in ports], mode)


@pytest.fixture
def fleet(tmp_path):
    pa, pb = free_port(), free_port()
    procs = {}

    spawn = zenoh_spawner(procs, tmp_path)
    ra = client_config(tmp_path, "store_a", [], mode="router")
    rb = client_config(tmp_path, "store_b", [pa], mode="router")
    spawn("store_a", ["--config", str(ra), "--listen", f"tcp/127.0.0.1:{pa}", "store"])
    wait_listening(pa)
    spawn("store_b", ["--config", str(rb), "--listen", f"tcp/127.0.0.1:{pb}", "store"])
    wait_listening(pb)
    for i, sid in enumerate(["s1", "s2", "s3"]):
        ports = [pa, pb] if i % 2 == 0 else [pb, pa]
        cfg = client_config(tmp_path, sid, ports)
        spawn(sid, ["--config", str(cfg), "serve", "--fleet", sid, "--save-every", str(SAVE_EVERY)])
    time.sleep(1.0)
    yield procs, (pa, pb), tmp_path
    stop_all(procs)


def test_a_fleet_of_processes_shares_robots_and_survives_kill_9_of_a_service_and_a_router(fleet):
    procs, (pa, pb), tmp = fleet
    robots = Robots([f"tcp/127.0.0.1:{p}" for p in (pa, pb)], ROBOTS)
    try:
        live = {"s1", "s2", "s3"}
        t = time.monotonic()
        wait_for("every robot answered by its owner", lambda: robots.statuses_name_owners(live, t), 40)
        shares = {s: sum(owner(r, live) == s for r in ROBOTS) for s in live}
        assert all(n >= 5 for n in shares.values()), shares
        schema = json.loads((ROOT / "schemas" / "status.schema.json").read_text())
        jsonschema.validate(robots.statuses()[ROBOTS[0]][0], schema)

        # kill -9 s2: its robots are answered by the others within 2 s, from
        # states no older than the save interval.
        victims, heard_at_kill, took = kill_member(robots, procs, "s2", live, ROBOTS)
        live = {"s1", "s3"}
        t = time.monotonic()
        wait_for("statuses from the new owners", lambda: robots.statuses_name_owners(live, t), 5)
        assert_restored(robots.latest_statuses(), victims, heard_at_kill, SAVE_EVERY)

        # kill -9 router A: clients of it move to B; nothing lost. Every
        # robot's frame count (what it learnt from) stays within a save
        # interval of the commands it heard, and its owner answers it.
        procs["store_a"].send_signal(signal.SIGKILL)
        procs["store_a"].wait()
        t = time.monotonic()
        wait_for("every robot answered through router B", lambda: robots.statuses_name_owners(live, t), 20)
        assert_nothing_lost(robots.latest_statuses(), ROBOTS, SAVE_EVERY)

        failover = time.monotonic() - t
        twice = robots.twice()
        assert not twice, f"frames answered twice: {sorted(twice)[:10]}"

        # Partition s3 (SIGSTOP: its links go silent, the routers close them
        # after the lease) and heal it (SIGCONT: it reconnects): s1 answers
        # s3's robots meanwhile, and afterwards each robot has one owner
        # again, the one over {s1, s3}, with no learning lost.
        cut = [r for r in ROBOTS if owner(r, live) == "s3"]
        procs["s3"].send_signal(signal.SIGSTOP)
        stopped = time.monotonic()
        wait_for("s3's robots answered by s1", lambda: robots.answered_since(stopped + LEASE_MS / 1e3, cut), 10)
        t = time.monotonic()
        wait_for("s1 answering all", lambda: robots.statuses_name_owners({"s1"}, t), 10)
        procs["s3"].send_signal(signal.SIGCONT)
        t = time.monotonic()
        wait_for("one owner per robot after the heal", lambda: robots.statuses_name_owners(live, t), 20)
        healed = time.monotonic() - t
        st = robots.latest_statuses()
        assert all(st[r][0]["service"] == owner(r, live) for r in ROBOTS)
        assert_nothing_lost(st, ROBOTS, SAVE_EVERY)
        print(
            f"fleet: s2's {len(victims)} robots answered again {took * 1e3:.0f} ms after kill -9; "
            f"router A killed: all answered through B in {failover:.1f} s; "
            f"s3 partitioned and healed: one owner per robot {healed:.1f} s after"
        )
    finally:
        robots.close()
