"""A fleet across hosts (issue 20): two `operant-zenoh store` routers, three
`serve --fleet` services and a robot generator (150 robots at 20 Hz, the
example `robots` of operant-zenoh), each in its own network namespace on
one switch. Every zenoh link runs through a relay of the test's own in the
router's host (the example `relay` of operant-zenoh: 5 ms each way and 1%
of chunks held back as a TCP retransmission would), since this kernel has
no netem. Then kill -9 of a service, kill -9 of a router, and a service's
cable pulled at the switch and put back."""

import json
import os
import signal
import subprocess
import time

import pytest

from conftest import cargo_bin, cargo_example, stop_all
from fleet_common import assert_nothing_lost, assert_restored, kill_member, owner, wait_for, zenoh_config
from netns import Net, unavailable

# How many robots: 150 by default, issue 20's 300 with
# OPERANT_NETNS_ROBOTS=300. At 200 the test failed in two of three clean
# runs of the test command on a 2-core machine whose other tenants' load
# varied (2026-12-25, at 275f831 and c930758: a killed member's robots
# answered again after 2 s; restored from a state 1.5 s old), and passed in
# every run alone. On a 2-core AMD EPYC machine (2026-12-25, at
# d6af50b) the whole fleet saturates both cores between 250 and 300
# robots: kill -9 of a member was answered again in 0.47 s at 120, 0.64 s
# at 200 and 0.81 s at 250, but in 5.8-6.9 s at 300, where the member's
# token deletion itself reached the others 1.7-2.7 s late, queued in the
# routers' links behind frames the members could not take in as fast as
# they came (docs/zenoh.md, "Across hosts"). At 200, 6 runs of 6 passed,
# two of them beside a busy loop, each kill answered in 0.53-0.61 s.
N = int(os.environ.get("OPERANT_NETNS_ROBOTS", 150))
ROBOTS = [f"bot{i}" for i in range(N)]
PORT = 7447
DELAY_MS = float(os.environ.get("OPERANT_NETNS_DELAY_MS", 5))
LOSS = float(os.environ.get("OPERANT_NETNS_LOSS", 0.01))
# zenoh's lease: long enough that a process starved of CPU for a moment
# (the whole fleet shares two cores) is not taken for cut off, short enough
# that a pulled cable is noticed in seconds (zenoh's default is 10 s).
LEASE_MS = 3000
# The routers' `wait_before_close`, as in config/secure/router.json5: with
# zenoh's 5 s, a router forwarding shared states (congestion control Block)
# to the member whose cable is pulled stalled everything it routes until
# the lease (3 s) closed that member; under load the members' watchdogs
# then fired for every robot. Beside two busy loops, 3 runs of 18 failed
# with 5 s (two at the cable pull, that stall; one at the kill, a token's
# deletion 1.6 s late), none of 13 with 1 s (at f106f86, 2026-12-24).
BLOCK_MS = 1000
SAVE_EVERY = float(os.environ.get("OPERANT_NETNS_SAVE_EVERY", 0.5))
HOSTS = {"r1": 1, "r2": 2, "s1": 11, "s2": 12, "s3": 13, "g": 20}

# Checked when the module loads, so that a machine without namespaces shows
# the reason among the skips rather than an error.
WHY_NOT = unavailable()


class Generator:
    """The robot generator in its own namespace (operant-zenoh's example
    `robots`, in Rust: the Python one, `fleet_common.Robots`, took 55-70% of
    a core at 300 robots), called one JSON line at a time, with the calls of
    `fleet_common.Robots`. Who owns a robot is computed here (`owner`) and
    sent along."""

    def __init__(self, proc):
        self.proc = proc
        ready = proc.stdout.readline()
        assert json.loads(ready or "{}").get("ready"), f"generator did not start: {ready!r}"

    def _call(self, name, *args):
        self.proc.stdin.write(json.dumps({"call": name, "args": list(args)}) + "\n")
        self.proc.stdin.flush()
        out = json.loads(self.proc.stdout.readline())
        assert "error" not in out, out["error"]
        return out["ok"]

    def __getattr__(self, name):
        return lambda *args: self._call(name, *args)

    def statuses_name_owners(self, live, since, fresh):
        return self._call("statuses_name", {r: owner(r, live) for r in ROBOTS}, since, fresh)

    def owner_report(self, live, since, fresh):
        return self._call("owner_report", {r: owner(r, live) for r in ROBOTS}, since, fresh)

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.write(json.dumps({"call": "close"}) + "\n")
            self.proc.stdin.flush()
            self.proc.wait(timeout=20)


# A status counts when its robot's last frame was stepped under this long
# before (20 frames at 20 Hz): with every process of the fleet on two cores,
# a robot's frames now and then wait a few hundred ms (0.3 s on loopback).
FRESH = 1.0


def wait_for_owners(robots, what, live, within):
    """Every robot answered, and its status naming its owner over `live`."""
    t = time.monotonic()
    wait_for(
        what,
        lambda: robots.statuses_name_owners(live, t, FRESH),
        within,
        lambda: robots.owner_report(live, t, FRESH),
    )
    return time.monotonic() - t


@pytest.fixture
def hosts(tmp_path):
    if WHY_NOT:
        pytest.skip(WHY_NOT)
    exe = str(cargo_bin("operant-zenoh"))
    relay = str(cargo_example("relay"))
    net = Net(HOSTS)
    procs, relays = {}, {}
    gen = None
    at = {h: f"tcp/{net.addr[h]}:{PORT}" for h in ("r1", "r2")}

    def spawn(host, name, argv, **kw):
        log = open(tmp_path / f"{name}.log", "w")
        kw.setdefault("stdout", log)
        procs[name] = net.popen(host, argv, stderr=log, **kw)
        return procs[name]

    try:
        for i, r in enumerate(("r1", "r2")):
            # The router listens on its host's loopback; its relay on the
            # host's address is the only way in.
            cfg = zenoh_config(
                tmp_path / f"{r}.json5", [at["r1"]] if i else [], mode="router", lease_ms=LEASE_MS, block_ms=BLOCK_MS
            )
            spawn(r, r, [exe, "--config", str(cfg), "--listen", f"tcp/127.0.0.1:{PORT}", "store"])
            relays[r] = spawn(
                r,
                f"relay_{r}",
                [
                    relay,
                    f"{net.addr[r]}:{PORT}",
                    f"127.0.0.1:{PORT}",
                    "--delay-ms",
                    str(DELAY_MS),
                    "--loss",
                    str(LOSS),
                    "--seed",
                    str(i + 1),
                ],
                stdout=subprocess.PIPE,
                text=True,
            )
            assert "listening" in relays[r].stdout.readline()
            time.sleep(0.3)
        for i, s in enumerate(("s1", "s2", "s3")):
            order = [at["r1"], at["r2"]] if i % 2 == 0 else [at["r2"], at["r1"]]
            cfg = zenoh_config(tmp_path / f"{s}.json5", order, lease_ms=LEASE_MS)
            spawn(s, s, [exe, "--config", str(cfg), "serve", "--fleet", s, "--save-every", str(SAVE_EVERY)])
        time.sleep(1.0)
        gp = spawn(
            "g",
            "generator",
            [str(cargo_example("robots")), at["r1"], at["r2"], "--robots", str(N)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        gen = Generator(gp)
        yield net, procs, relays, gen
    finally:
        if gen is not None:
            gen.close()
        stop_all(procs)
        net.close()


def test_a_fleet_across_namespaces_survives_kill_9_of_a_service_and_a_router_and_a_partition(hosts):
    net, procs, relays, robots = hosts
    live = ["s1", "s2", "s3"]
    converged = wait_for_owners(robots, "every robot answered by its owner", live, 60)

    # kill -9 s2: its robots get commands from another service within 2 s,
    # restored from states no older than the save interval.
    victims, heard_at_kill, took = kill_member(robots, procs, "s2", live, ROBOTS)
    live = ["s1", "s3"]
    wait_for_owners(robots, "statuses from the new owners", live, 10)
    assert_restored(robots.latest_statuses(), victims, heard_at_kill, SAVE_EVERY)

    # kill -9 router r1: its clients move to r2, nothing lost.
    procs["r1"].send_signal(signal.SIGKILL)
    procs["r1"].wait()
    failover = wait_for_owners(robots, "every robot answered through r2", live, 30)
    assert_nothing_lost(robots.latest_statuses(), ROBOTS, SAVE_EVERY)

    # Pull s3's cable at the switch: after the lease s1 answers s3's robots;
    # put it back: one owner per robot again, nothing lost.
    cut = [r for r in ROBOTS if owner(r, live) == "s3"]
    net.link("s3", up=False)
    pulled = time.monotonic()
    wait_for("s3's robots answered by s1", lambda: robots.answered_since(pulled + LEASE_MS / 1e3, cut), 15)
    wait_for_owners(robots, "s1 answering all", ["s1"], 15)
    net.link("s3", up=True)
    healed = wait_for_owners(robots, "one owner per robot after the heal", live, 30)
    st = robots.latest_statuses()
    assert all(st[r][0]["service"] == owner(r, live) for r in ROBOTS)
    assert_nothing_lost(st, ROBOTS, SAVE_EVERY)

    twice = robots.twice()
    assert not twice, f"frames answered twice: {sorted(twice)[:10]}"
    late = robots.ticks_late()
    stops = robots.watchdog_stops()

    # The relays carried the fleet's traffic and held chunks back.
    carried = {}
    for r, p in relays.items():
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
        out, _ = p.communicate(timeout=10)
        carried[r] = json.loads(out.strip().splitlines()[-1])
    for r, c in carried.items():
        assert c["connections"] >= 4 and c["lost"] > 0, (r, c)
    print(
        f"fleet across namespaces, {N} robots: owners agreed in {converged:.1f} s; s2's {len(victims)} robots "
        f"answered again {took * 1e3:.0f} ms after kill -9; r1 killed: all answered through r2 in "
        f"{failover:.1f} s; s3's cable pulled and put back: one owner per robot {healed:.1f} s after; "
        f"relays {carried}; generator ticks late {late}; watchdog stops heard {stops}"
    )
