"""The fleet's learned state in zenoh's own storage manager (issue 20): two
routers run zenohd's storage plugin (`operant-zenoh store
--storage-manager`, zenoh-plugin-storage-manager at the pinned zenoh
version, a memory volume with the plugin's replication). The second router
starts only after every member is dead, so it can hold the robots' states
only by aligning with the first; then the first is killed too, and a new
member restores every robot from the second alone, learning intact.
Python's zenoh checks the storages' replies itself.

With OPERANT_ZENOHD=DIR/zenohd (crates/zenoh_bridge/config/build-zenohd.sh
DIR: zenohd 1.10.2 and its storage manager plugin from crates.io) the same
test also runs on two zenohd routers holding the same storage; the test
command builds zenohd (unoptimised, about 3 minutes) and sets it."""

import json
import os
import pathlib
import signal
import subprocess
import time

import pytest
import zenoh

from conftest import free_port, stop_all, wait_listening, zenoh_spawner
from fleet_common import HZ, SAVE_EVERY, Robots, wait_for, zenoh_config

ROBOTS = [f"bot{i}" for i in range(12)]
ZENOHD = os.environ.get("OPERANT_ZENOHD")

# The storage `store --storage-manager` holds by default
# (storage_manager::default_storages), as a zenohd configuration states it.
STORAGE = {
    "key_expr": "operant/*/snapshot",
    "volume": {"id": "memory"},
    "replication": {"interval": 1.0, "sub_intervals": 5, "hot": 6, "warm": 30, "propagation_delay": 250},
}


def snapshots(session):
    """Every reply to a get of all snapshots, unconsolidated: (robot, frames)."""
    replies = session.get("operant/*/snapshot", consolidation=zenoh.ConsolidationMode.NONE, timeout=2.0)
    out = []
    for r in replies:
        if r.ok is not None:
            state = json.loads(r.ok.payload.to_bytes())
            assert str(r.ok.key_expr) == f"operant/{state['robot']}/snapshot"
            out.append((state["robot"], state["frames"]))
    return out


def client(port, within=10.0):
    """A zenoh client of the router on `port`, once it listens."""
    c = zenoh.Config()
    c.insert_json5("mode", '"client"')
    c.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    c.insert_json5("scouting/multicast/enabled", "false")
    deadline = time.monotonic() + within
    while True:
        try:
            return zenoh.open(c)
        except zenoh.ZError:
            assert time.monotonic() < deadline, f"no router listening on {port} within {within} s"
            time.sleep(0.1)


@pytest.mark.parametrize(
    "router",
    [
        "operant-zenoh",
        pytest.param(
            "zenohd", marks=pytest.mark.skipif(not ZENOHD, reason="OPERANT_ZENOHD (a zenohd binary) is not set: tests/run_all.sh builds one unless OPERANT_BUILD_ZENOHD=0")
        ),
    ],
)
def test_zenohs_storage_manager_replicates_the_states_so_a_router_alone_restores_the_fleet(tmp_path, router):
    pa, pb = free_port(), free_port()
    procs = {}

    spawn = zenoh_spawner(procs, tmp_path)

    def storage_router(name, port, connect):
        cfg = zenoh_config(tmp_path / f"{name}.json5", connect, mode="router")
        if router == "operant-zenoh":
            spawn(name, ["--config", str(cfg), "--listen", f"tcp/127.0.0.1:{port}", "store", "--storage-manager"])
            return
        c = json.loads(cfg.read_text())
        c["listen"] = {"endpoints": [f"tcp/127.0.0.1:{port}"]}
        c["timestamping"] = {"enabled": {"router": True}}
        c["plugins_loading"] = {"enabled": True, "search_dirs": [str(pathlib.Path(ZENOHD).resolve().parent)]}
        c["plugins"] = {"storage_manager": {"__required__": True, "storages": {"operant_snapshots": STORAGE}}}
        cfg.write_text(json.dumps(c))
        log = open(tmp_path / f"{name}.log", "w")
        procs[name] = subprocess.Popen([ZENOHD, "-c", str(cfg)], stderr=log, stdout=log)

    def member(sid, ports):
        cfg = zenoh_config(tmp_path / f"{sid}.json5", [f"tcp/127.0.0.1:{p}" for p in ports])
        spawn(sid, ["--config", str(cfg), "serve", "--fleet", sid, "--save-every", str(SAVE_EVERY)])

    try:
        storage_router("store_a", pa, [])
        wait_listening(pa)
        member("s1", [pa])
        member("s2", [pa])
        time.sleep(1.0)

        # The robots learn through s1 and s2 for 4 s, then fall silent; their
        # owners put their states at least once a save interval.
        robots = Robots([f"tcp/127.0.0.1:{pa}"], ROBOTS)
        try:
            wait_for("every robot answered", lambda: all(n > 0 for n in robots.counts().values()), 20)
            time.sleep(4.0)
        finally:
            robots.close()
        heard = robots.counts()
        assert min(heard.values()) > 3 * HZ, heard
        time.sleep(3 * SAVE_EVERY)

        # Every member dies: router A's storage holds the only copies.
        for sid in ("s1", "s2"):
            procs[sid].send_signal(signal.SIGKILL)
            procs[sid].wait()
        watch_a = client(pa)
        try:
            held = dict(snapshots(watch_a))
        finally:
            watch_a.close()
        assert sorted(held) == sorted(ROBOTS), held
        for r in ROBOTS:
            assert held[r] >= heard[r] - SAVE_EVERY * HZ - 6, (r, held[r], heard[r])

        # Router B starts now, empty: it holds the states once its storage
        # has aligned with A's (both answer then), and keeps them when A dies.
        storage_router("store_b", pb, [f"tcp/127.0.0.1:{pa}"])
        watch_b = client(pb)
        try:
            t = time.monotonic()
            wait_for(
                "router B's storage aligned with A's",
                lambda: sorted(r for r, _ in snapshots(watch_b)) == sorted(ROBOTS * 2),
                30,
            )
            aligned = time.monotonic() - t
            procs["store_a"].send_signal(signal.SIGKILL)
            procs["store_a"].wait()
            time.sleep(0.5)
            only_b = snapshots(watch_b)
        finally:
            watch_b.close()
        assert sorted(only_b) == sorted(held.items()), (only_b, held)

        # A new member, on B alone, restores every robot from B's storage:
        # its first statuses count the frames learnt before, not from zero.
        member("s3", [pb])
        time.sleep(1.0)
        robots = Robots([f"tcp/127.0.0.1:{pb}"], ROBOTS)
        try:
            t = time.monotonic()
            wait_for("s3 answering every robot", lambda: robots.statuses_name_owners({"s3"}, t), 20)
            st = robots.latest_statuses()
        finally:
            robots.close()
        for r in ROBOTS:
            status, heard_since = st[r]
            restored = status["frames"] - heard_since
            assert restored >= held[r] - 6, (r, status["frames"], heard_since, held[r])
        print(
            f"storage manager ({router}): {len(ROBOTS)} robots' states replicated to a router started late "
            f"in {aligned:.1f} s; restored from it alone after every member and router A died"
        )
    finally:
        stop_all(procs)
