"""What the fleet tests (issue 20) share: who owns a robot, computed here
independently of the Rust code (rendezvous hashing, FNV-1a + SplitMix64),
zenoh configs for routers and members, and the robots: frames at 20 Hz,
every command heard by (robot, seq), each robot's latest status. (The
network-namespace test's generator is operant-zenoh's example `robots`,
with the same calls as `Robots`.)"""

import json
import math
import signal
import threading
import time

import zenoh

HZ = 20.0
SAVE_EVERY = 0.5
M64 = (1 << 64) - 1

# A short lease (zenoh's default is 10 s), so that a member cut off is
# noticed in a second and a half.
LEASE_MS = 1500


def weight(service, robot):
    h = 0xCBF29CE484222325
    for b in service.encode() + b"\xff" + robot.encode():
        h = ((h ^ b) * 0x100000001B3) & M64
    h = ((h ^ (h >> 30)) * 0xBF58476D1CE4E5B9) & M64
    h = ((h ^ (h >> 27)) * 0x94D049BB133111EB) & M64
    return h ^ (h >> 31)


def owner(robot, live):
    return max(sorted(live), key=lambda s: weight(s, robot))


def zenoh_config(path, endpoints, mode="client", listen=None, lease_ms=LEASE_MS, block_ms=None):
    """A zenoh config file: `mode`, connecting to `endpoints`, no
    multicast scouting, the short lease; `block_ms`, if given, is zenoh's
    `wait_before_close` (how long a sample with congestion control Block
    waits for a stalled link before zenoh closes its session)."""
    tx = {"lease": lease_ms, "keep_alive": 4}
    if block_ms is not None:
        tx["queue"] = {"congestion_control": {"block": {"wait_before_close": int(block_ms * 1000)}}}
    cfg = {
        "mode": mode,
        "connect": {"endpoints": list(endpoints)},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {"link": {"tx": tx}},
    }
    if listen:
        cfg["listen"] = {"endpoints": list(listen)}
    path.write_text(json.dumps(cfg))
    return path


def is_stop(cmd):
    """A zero command, as the service's watchdog stop is (`Cmd::stop`: a
    default command with the last frame's seq) when a robot's frames stop
    for its timeout. A new controller's first answers can be zero too: a
    stop is one whose seq was answered already."""
    return cmd.get("hunger") == 0 and cmd.get("wheel_left") == 0 and cmd.get("wheel_right") == 0


def kill_member(robots, procs, member, live, robot_ids):
    """kill -9 of `member` (after 1.5 s, past a save interval): its robots
    must be answered by another within 2 s. Its robots, the commands each
    had heard at the kill, and the seconds until all were answered again."""
    time.sleep(1.5)
    victims = [r for r in robot_ids if owner(r, live) == member]
    heard_at_kill = robots.counts()
    killed = time.monotonic()
    procs[member].send_signal(signal.SIGKILL)
    procs[member].wait()
    wait_for(f"{member}'s robots answered again", lambda: robots.answered_since(killed + 0.01, victims), 2.0)
    return victims, heard_at_kill, time.monotonic() - killed


def assert_restored(statuses, victims, heard_at_kill, save_every):
    """A killed member's robots restored from states no older than the save
    interval: each new owner's frame count, less the frames answered since
    the kill (up to when its status came), against the commands heard then."""
    for r in victims:
        status, heard_then = statuses[r]
        restored = status["frames"] - (heard_then - heard_at_kill[r])
        assert restored >= heard_at_kill[r] - save_every * HZ - 6, (r, status.get("service"), restored, heard_at_kill[r])


def assert_nothing_lost(statuses, robots, save_every):
    """Every robot's frame count (what it learnt from) within two save
    intervals of the commands it heard."""
    for r in robots:
        status, heard_then = statuses[r]
        assert status["frames"] >= heard_then - 2 * save_every * HZ - 6, (
            r,
            status.get("service"),
            status["frames"],
            heard_then,
        )


def wait_for(what, cond, within, report=None):
    """Poll `cond` until true; fail after `within` s with `report()` if given."""
    deadline = time.monotonic() + within
    while not cond():
        assert time.monotonic() < deadline, f"{what} not within {within} s: {report() if report else ''}"
        time.sleep(0.02)


class Robots:
    """`robots` robots' frames from one thread at 20 Hz, as zenoh clients of
    `endpoints`; every command heard, by (robot, seq); the latest status of
    each robot with the number of its commands heard when it came."""

    def __init__(self, endpoints, robots):
        self.robots = list(robots)
        c = zenoh.Config()
        c.insert_json5("mode", '"client"')
        c.insert_json5("connect/endpoints", json.dumps(list(endpoints)))
        c.insert_json5("scouting/multicast/enabled", "false")
        self.s = zenoh.open(c)
        self.lock = threading.Lock()
        self.answers = {}
        self.count = {r: 0 for r in self.robots}
        self.last = {}
        self.top = {}
        self.t0 = None
        self.status = {}
        self.late = 0
        self.stops = 0
        # Each robot subscribes to its own `cmd`, as a robot's link does
        # (`operant_zenoh_wire::client`): its router then holds the key, and
        # routes the commands from a member behind another router from a
        # cached route instead of matching them against every resource.
        self.subs = [self.s.declare_subscriber(f"operant/{r}/cmd", self.on_cmd) for r in self.robots]
        self.subs.append(self.s.declare_subscriber("operant/*/status", self.on_status))
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def on_cmd(self, sample):
        robot = str(sample.key_expr).split("/")[1]
        cmd = json.loads(sample.payload.to_bytes())
        seq = cmd["seq"]
        with self.lock:
            if is_stop(cmd) and (robot, seq) in self.answers:
                # The watchdog's stop repeats the last frame's seq: not an
                # answer (a new controller's first answers can be zero too).
                self.stops += 1
                return
            self.answers[(robot, seq)] = self.answers.get((robot, seq), 0) + 1
            self.count[robot] += 1
            self.last[robot] = time.monotonic()
            self.top[robot] = max(self.top.get(robot, 0), seq)

    def on_status(self, sample):
        st = json.loads(sample.payload.to_bytes())
        with self.lock:
            self.status[st["robot"]] = (st, self.count.get(st["robot"], 0))

    def run(self):
        # Declared publishers, as a fleet's robots would declare theirs: the
        # router then routes each frame from a cached route instead of
        # matching its key against every resource.
        pubs = {r: self.s.declare_publisher(self.s.declare_keyexpr(f"operant/{r}/sense")) for r in self.robots}
        t0, seq = time.monotonic(), 0
        self.t0 = t0
        while not self.stop:
            seq += 1
            for i, r in enumerate(self.robots):
                frame = {
                    "seq": seq,
                    "proximity": [900.0 if (seq + i) % 40 < 3 else 0.0] + [0.0] * 7,
                    "light": [500.0] * 8,
                    "collision": (seq + i) % 40 == 0,
                }
                pubs[r].put(json.dumps(frame), encoding=zenoh.Encoding.APPLICATION_JSON)
            lag = t0 + seq / HZ - time.monotonic()
            if lag < 0:
                self.late += 1
            time.sleep(max(0.0, lag))

    def twice(self):
        """Frames answered more than once: [[robot, seq, times], ...]."""
        with self.lock:
            return [[r, s, n] for (r, s), n in self.answers.items() if n > 1]

    def answered_since(self, t, robots):
        """Each of `robots` had a frame sent after `t` answered (frame k
        goes out no earlier than t0 + (k - 1) / HZ): not merely an answer
        that came after `t`, as a killed member's do, late through the
        routers."""
        if self.t0 is None:
            return False
        first = max(0, math.floor((t - self.t0) * HZ)) + 2
        with self.lock:
            return all(self.top.get(r, 0) >= first for r in robots)

    def counts(self):
        with self.lock:
            return dict(self.count)

    def statuses(self):
        """Each robot's latest status, with the commands heard when it came."""
        with self.lock:
            return {r: list(v) for r, v in self.status.items()}

    def ticks_late(self):
        return self.late

    def watchdog_stops(self):
        return self.stops

    def statuses_name_owners(self, live, since, fresh=0.3):
        """Every robot's latest status names its owner over `live`, which
        stepped a frame of it less than `fresh` s before, and every robot
        was answered after `since`."""
        with self.lock:
            st = dict(self.status)
            last = dict(self.last)
        return all(
            r in st and st[r][0].get("service") == owner(r, live) and st[r][0]["last_frame_age"] < fresh
            for r in self.robots
        ) and all(last.get(r, 0) > since for r in self.robots)

    def owner_report(self, live, since, fresh=0.3):
        """Why `statuses_name_owners` is false: counts of robots with no
        status, a status naming another service, a stale one, and not
        answered since `since`; and the services the statuses name."""
        with self.lock:
            st = dict(self.status)
            last = dict(self.last)
        named = {}
        for v in st.values():
            named[v[0].get("service")] = named.get(v[0].get("service"), 0) + 1
        return {
            "no_status": sum(r not in st for r in self.robots),
            "other_owner": sum(r in st and st[r][0].get("service") != owner(r, live) for r in self.robots),
            "owners_not_naming_themselves": sorted(
                {owner(r, live) for r in self.robots if r in st and st[r][0].get("service") != owner(r, live)}
            ),
            "stale": sum(r in st and st[r][0]["last_frame_age"] >= fresh for r in self.robots),
            "unanswered": sum(last.get(r, 0) <= since for r in self.robots),
            "named": named,
            "ticks_late": self.late,
        }

    def latest_statuses(self):
        """Each robot's latest status after a little over one status period."""
        time.sleep(1.2)
        return self.statuses()

    def close(self):
        self.stop = True
        self.thread.join()
        self.s.close()
