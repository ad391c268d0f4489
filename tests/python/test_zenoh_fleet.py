"""A fleet of operant-zenoh services (issue 20), as separate processes,
driven by eclipse-zenoh's Python binding: two `operant-zenoh store` routers
(each holding the robots' shared states), three `serve --fleet` services
and 48 robots at 20 Hz, every one a zenoh client of either router. Who owns
a robot is computed here, independently of the Rust code (rendezvous
hashing, FNV-1a + SplitMix64), and checked against the `service` each
robot's status names. Then kill -9 of a service, and of a router."""

import json
import os
import signal
import subprocess
import threading
import time

import jsonschema
import pytest
import zenoh

from conftest import ROOT, cargo_bin, free_port, stop_all

ROBOTS = [f"bot{i}" for i in range(48)]
HZ = 20.0
SAVE_EVERY = 0.5
M64 = (1 << 64) - 1


def weight(service, robot):
    h = 0xCBF29CE484222325
    for b in service.encode() + b"\xff" + robot.encode():
        h = ((h ^ b) * 0x100000001B3) & M64
    h = ((h ^ (h >> 30)) * 0xBF58476D1CE4E5B9) & M64
    h = ((h ^ (h >> 27)) * 0x94D049BB133111EB) & M64
    return h ^ (h >> 31)


def owner(robot, live):
    return max(sorted(live), key=lambda s: weight(s, robot))


# A short lease (zenoh's default is 10 s), so that a member cut off is
# noticed in a second and a half.
LEASE_MS = 1500


def client_config(tmp_path, name, ports, mode="client"):
    f = tmp_path / f"{name}.json5"
    f.write_text(
        json.dumps(
            {
                "mode": mode,
                "connect": {"endpoints": [f"tcp/127.0.0.1:{p}" for p in ports]},
                "scouting": {"multicast": {"enabled": False}},
                "transport": {"link": {"tx": {"lease": LEASE_MS, "keep_alive": 4}}},
            }
        )
    )
    return f


class Robots:
    """Every robot's frames from one thread at 20 Hz; every command heard,
    by (robot, seq); the latest status of each robot."""

    def __init__(self, ports):
        c = zenoh.Config()
        c.insert_json5("mode", '"client"')
        c.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{p}" for p in ports]))
        c.insert_json5("scouting/multicast/enabled", "false")
        self.s = zenoh.open(c)
        self.lock = threading.Lock()
        self.answers = {}
        self.count = {r: 0 for r in ROBOTS}
        self.last = {}
        self.status = {}
        self.subs = [
            self.s.declare_subscriber("operant/*/cmd", self.on_cmd),
            self.s.declare_subscriber("operant/*/status", self.on_status),
        ]
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def on_cmd(self, sample):
        robot = str(sample.key_expr).split("/")[1]
        seq = json.loads(sample.payload.to_bytes())["seq"]
        with self.lock:
            self.answers[(robot, seq)] = self.answers.get((robot, seq), 0) + 1
            self.count[robot] += 1
            self.last[robot] = time.monotonic()

    def on_status(self, sample):
        st = json.loads(sample.payload.to_bytes())
        with self.lock:
            # With the number of commands heard when it came.
            self.status[st["robot"]] = (st, self.count[st["robot"]])

    def run(self):
        pubs = {r: self.s.declare_publisher(f"operant/{r}/sense") for r in ROBOTS}
        t0, seq = time.monotonic(), 0
        while not self.stop:
            seq += 1
            for i, r in enumerate(ROBOTS):
                frame = {
                    "seq": seq,
                    "proximity": [900.0 if (seq + i) % 40 < 3 else 0.0] + [0.0] * 7,
                    "light": [500.0] * 8,
                    "collision": (seq + i) % 40 == 0,
                }
                pubs[r].put(json.dumps(frame), encoding=zenoh.Encoding.APPLICATION_JSON)
            time.sleep(max(0.0, t0 + seq / HZ - time.monotonic()))

    def twice(self):
        with self.lock:
            return {k: n for k, n in self.answers.items() if n > 1}

    def answered_since(self, t, robots):
        with self.lock:
            return all(self.last.get(r, 0) > t for r in robots)

    def close(self):
        self.stop = True
        self.thread.join()
        self.s.close()


def wait_for(what, cond, within):
    deadline = time.monotonic() + within
    while not cond():
        assert time.monotonic() < deadline, f"{what} not within {within} s"
        time.sleep(0.02)


def statuses_name_owners(robots, live, since):
    """Every robot's latest status (sent after `since`) names its owner."""
    with robots.lock:
        st = dict(robots.status)
    return all(
        r in st and st[r][0].get("service") == owner(r, live) and st[r][0]["last_frame_age"] < 0.3
        for r in ROBOTS
    ) and all(robots.last.get(r, 0) > since for r in ROBOTS)


def latest_statuses(robots):
    """Each robot's latest status after a little over one status period."""
    time.sleep(1.2)
    with robots.lock:
        return dict(robots.status)


@pytest.fixture
def fleet(tmp_path):
    exe = str(cargo_bin("operant-zenoh"))
    pa, pb = free_port(), free_port()
    procs = {}

    def spawn(name, args):
        log = open(tmp_path / f"{name}.log", "w")
        procs[name] = subprocess.Popen([exe, *args], stderr=log, stdout=log)

    ra = client_config(tmp_path, "store_a", [], mode="router")
    rb = client_config(tmp_path, "store_b", [pa], mode="router")
    spawn("store_a", ["--config", str(ra), "--listen", f"tcp/127.0.0.1:{pa}", "store"])
    time.sleep(0.3)
    spawn("store_b", ["--config", str(rb), "--listen", f"tcp/127.0.0.1:{pb}", "store"])
    time.sleep(0.3)
    for i, sid in enumerate(["s1", "s2", "s3"]):
        ports = [pa, pb] if i % 2 == 0 else [pb, pa]
        cfg = client_config(tmp_path, sid, ports)
        spawn(sid, ["--config", str(cfg), "serve", "--fleet", sid, "--save-every", str(SAVE_EVERY)])
    time.sleep(1.0)
    yield procs, (pa, pb), tmp_path
    stop_all(procs)


def test_a_fleet_of_processes_shares_robots_and_survives_kill_9_of_a_service_and_a_router(fleet):
    procs, (pa, pb), tmp = fleet
    robots = Robots([pa, pb])
    try:
        live = {"s1", "s2", "s3"}
        t = time.monotonic()
        wait_for("every robot answered by its owner", lambda: statuses_name_owners(robots, live, t), 40)
        shares = {s: sum(owner(r, live) == s for r in ROBOTS) for s in live}
        assert all(n >= 5 for n in shares.values()), shares
        schema = json.loads((ROOT / "schemas" / "status.schema.json").read_text())
        jsonschema.validate(robots.status[ROBOTS[0]][0], schema)

        # kill -9 s2: its robots are answered by the others within 2 s, from
        # states no older than the save interval.
        time.sleep(1.5)
        victims = [r for r in ROBOTS if owner(r, live) == "s2"]
        with robots.lock:
            heard_at_kill = dict(robots.count)
        killed = time.monotonic()
        procs["s2"].send_signal(signal.SIGKILL)
        procs["s2"].wait()
        wait_for("s2's robots answered again", lambda: robots.answered_since(killed + 0.01, victims), 2.0)
        took = time.monotonic() - killed
        live = {"s1", "s3"}
        t = time.monotonic()
        wait_for("statuses from the new owners", lambda: statuses_name_owners(robots, live, t), 5)
        st = latest_statuses(robots)
        for r in victims:
            status, heard_then = st[r]
            # Frames the new owner restored: its count less those answered
            # since the kill (up to when the status came).
            restored = status["frames"] - (heard_then - heard_at_kill[r])
            assert restored >= heard_at_kill[r] - SAVE_EVERY * HZ - 6, (r, restored, heard_at_kill[r])

        # kill -9 router A: clients of it move to B; nothing lost. Every
        # robot's frame count (what it learnt from) stays within a save
        # interval of the commands it heard, and its owner answers it.
        procs["store_a"].send_signal(signal.SIGKILL)
        procs["store_a"].wait()
        t = time.monotonic()
        wait_for("every robot answered through router B", lambda: statuses_name_owners(robots, live, t), 20)
        st = latest_statuses(robots)
        for r in ROBOTS:
            status, heard_then = st[r]
            assert status["frames"] >= heard_then - 2 * SAVE_EVERY * HZ - 6, (r, status["frames"], heard_then)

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
        wait_for("s1 answering all", lambda: statuses_name_owners(robots, {"s1"}, t), 10)
        procs["s3"].send_signal(signal.SIGCONT)
        t = time.monotonic()
        wait_for("one owner per robot after the heal", lambda: statuses_name_owners(robots, live, t), 20)
        healed = time.monotonic() - t
        st = latest_statuses(robots)
        for r in ROBOTS:
            status, heard_then = st[r]
            assert status["service"] == owner(r, live)
            assert status["frames"] >= heard_then - 2 * SAVE_EVERY * HZ - 6, (r, status["frames"], heard_then)
        print(
            f"fleet: s2's {len(victims)} robots answered again {took * 1e3:.0f} ms after kill -9; "
            f"router A killed: all answered through B in {failover:.1f} s; "
            f"s3 partitioned and healed: one owner per robot {healed:.1f} s after"
        )
    finally:
        robots.close()
