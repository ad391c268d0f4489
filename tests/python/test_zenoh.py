"""The zenoh service against eclipse-zenoh's Python binding (same minor
version as the Rust crate): frames in, commands matched by seq, state and
control queryables, and a restart after kill -9 (issue #5)."""

import json
import os
import signal
import subprocess
import time

import jsonschema
import pytest
import zenoh

from conftest import ROOT, cargo_bin, free_port, zenoh_router

ROBOT = "py1"


@pytest.fixture(scope="module")
def service_exe():
    return cargo_bin("operant-zenoh")


def start(exe, port, state_dir):
    p = subprocess.Popen(
        [str(exe), "--listen", f"tcp/127.0.0.1:{port}", "serve", "--state-dir", str(state_dir), "--save-every", "0.2"],
        stderr=subprocess.PIPE,
    )
    time.sleep(0.5)
    return p


def session(port):
    conf = zenoh.Config()
    conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


class Robot:
    def __init__(self, s):
        self.s = s
        self.sub = s.declare_subscriber(f"operant/{ROBOT}/cmd")
        self.seq = 0

    def send(self, near, collision):
        self.seq += 1
        frame = {
            "seq": self.seq,
            "time": self.seq * 0.1,
            "proximity": [0.0, 900.0 * near, 700.0 * near, 0, 0, 0, 0, 0],
            "light": [480.0] * 8,
            "collision": collision,
            "target_angle": 0.3,
        }
        self.s.put(f"operant/{ROBOT}/sense", json.dumps(frame), encoding=zenoh.Encoding.APPLICATION_JSON)
        deadline = time.time() + 5
        while time.time() < deadline:
            sample = self.sub.try_recv()
            if sample is None:
                time.sleep(0.001)
                continue
            cmd = json.loads(sample.payload.to_bytes())
            if cmd["seq"] == self.seq:
                return cmd
        raise AssertionError(f"no command for seq {self.seq}")

    def query(self, leaf, params=""):
        for r in self.s.get(f"operant/{ROBOT}/{leaf}{params}", timeout=5.0):
            if r.ok is not None:
                return json.loads(r.ok.payload.to_bytes())
            raise AssertionError(r.err.payload.to_bytes())
        raise AssertionError(f"no reply on {leaf}")


def wait_ready(robot):
    for _ in range(50):
        try:
            return robot.send(0.0, False)
        except AssertionError:
            continue
    raise AssertionError("service never answered")


def test_python_client_frames_commands_state_and_learning_switch(service_exe, tmp_path):
    port = free_port()
    p = start(service_exe, port, tmp_path)
    try:
        s = session(port)
        r = Robot(s)
        wait_ready(r)
        cmds = [r.send(k % 10 / 10, k % 10 == 9) for k in range(60)]
        schemas = ROOT / "schemas"
        load = lambda n: json.loads((schemas / n).read_text())
        for c in cmds:
            jsonschema.validate(c, load("cmd.schema.json"))
        assert [c["seq"] for c in cmds] == list(range(2, 62)), "each command answers its frame"
        assert set(cmds[0]) >= {"omega", "wheel_left", "wheel_right", "winner", "fear", "pleasure", "hunger"}
        state = r.query("state")
        jsonschema.validate(state, load("state.schema.json"))
        jsonschema.validate(r.query("params"), load("params.schema.json"))
        assert state["format"] == "operant-controller"
        learned = state["state"]["zm_fear"]
        assert r.query("params")["nodes"] == 7
        assert "learn_off" in r.query("control", "?op=learn_off")["result"]
        for k in range(30):
            r.send(k % 10 / 10, k % 10 == 9)
        assert r.query("state")["state"]["zm_fear"] == learned, "learning off: weights untouched"
        r.query("control", "?op=learn_on")
        for k in range(30):
            r.send(k % 10 / 10, k % 10 == 9)
        assert r.query("state")["state"]["zm_fear"] != learned, "learning on again"
        # A malformed frame is answered on error and counted; the robot carries on.
        errs = s.declare_subscriber(f"operant/{ROBOT}/error")
        s.put(f"operant/{ROBOT}/sense", b"{not json")
        deadline, err = time.time() + 5, None
        while err is None and time.time() < deadline:
            err = errs.try_recv()
            time.sleep(0.005)
        assert err is not None and "not a sense frame" in json.loads(err.payload.to_bytes())["error"]
        r.send(0.5, False)
        s.close()
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(timeout=10)
    assert (tmp_path / f"{ROBOT}.json").exists(), "state saved on SIGINT"


def _flat(zm):
    """nalgebra's DMatrix serialises as [data, nrows, ncols]."""
    return zm[0]


def test_kill_9_mid_learning_then_restart_restores_the_learned_state(service_exe, tmp_path):
    port = free_port()
    p = start(service_exe, port, tmp_path)
    s = session(port)
    r = Robot(s)
    wait_ready(r)
    for k in range(80):
        r.send(k % 10 / 10, k % 10 == 9)
    time.sleep(0.6)  # at least two periodic saves
    for k in range(200):  # keep learning while it dies
        r.send(k % 10 / 10, k % 10 == 9)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=10)
    s.close()
    on_disk = json.loads((tmp_path / f"{ROBOT}.json").read_text())
    assert on_disk["format"] == "operant-controller", "the file is whole after kill -9"
    assert min(_flat(on_disk["state"]["zm_fear"])) < -0.01, "what was saved had learned"
    p2 = start(service_exe, port, tmp_path)
    try:
        s2 = session(port)
        r2 = Robot(s2)
        wait_ready(r2)  # one frame without collision: eq 7 does not learn
        restored = r2.query("state")["state"]["zm_fear"]
        assert restored == on_disk["state"]["zm_fear"], "the restarted service continues from the file"
        s2.close()
    finally:
        p2.send_signal(signal.SIGINT)
        p2.wait(timeout=10)


def test_cbor_frames_get_cbor_commands_declared_in_the_encoding(service_exe, tmp_path):
    import cbor2

    port = free_port()
    p = start(service_exe, port, tmp_path)
    try:
        s = session(port)
        sub = s.declare_subscriber("operant/cb1/cmd")
        got = None
        for attempt in range(50):
            frame = {"seq": attempt + 1, "proximity": [0.0, 500.0, 0, 0, 0, 0, 0, 0], "light": [480.0] * 8}
            s.put("operant/cb1/sense", cbor2.dumps(frame), encoding=zenoh.Encoding.APPLICATION_CBOR)
            deadline = time.time() + 0.2
            while got is None and time.time() < deadline:
                got = sub.try_recv()
                time.sleep(0.002)
            if got is not None:
                break
        assert got is not None, "no command"
        assert str(got.encoding).startswith("application/cbor"), got.encoding
        cmd = cbor2.loads(got.payload.to_bytes())
        assert cmd["seq"] >= 1 and {"omega", "wheel_left", "wheel_right"} <= set(cmd)
        s.close()
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(timeout=10)


def test_through_a_zenoh_router(service_exe, tmp_path):
    """The service and a robot that only know a router (here eclipse-zenoh's
    own router mode, as zenohd runs it): the robot is a client of the router,
    the service connects to it, and frames are answered through it."""
    rport = free_port()
    router = zenoh_router(rport)
    p = subprocess.Popen(
        [str(service_exe), "--connect", f"tcp/127.0.0.1:{rport}", "serve", "--state-dir", str(tmp_path)],
        stderr=subprocess.PIPE,
    )
    try:
        conf = zenoh.Config()
        conf.insert_json5("mode", '"client"')
        conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{rport}"]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        s = zenoh.open(conf)
        r = Robot(s)
        wait_ready(r)
        cmds = [r.send(k % 10 / 10, k % 10 == 9) for k in range(20)]
        assert [c["seq"] for c in cmds] == [r.seq - 19 + k for k in range(20)]
        assert r.query("state")["format"] == "operant-controller"
        s.close()
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(timeout=10)
        router.close()


def cpu_seconds(pid):
    """User + system CPU time of a process so far, from /proc."""
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_a_flood_of_ids_is_refused_fast_then_forgotten_and_costs_nothing_idle(service_exe, tmp_path):
    """Issue #20's sequence at the default --max-robots (10,000): 12,000 ids
    send one frame each. Within 2 s every id past the limit is refused, and
    a new id's frame then gets its refusal within 100 ms (before this, none
    came within 3 s); once everything is silent past --forget-after the service
    idles under 2% of a core with no robot tokens left, and a live robot's
    round trips are as before. (How long a refusal queued right behind the
    whole flood waits, in a release build, is a benchmark: BENCHMARKS.md.)"""
    port = free_port()
    p = subprocess.Popen(
        [str(service_exe), "--listen", f"tcp/127.0.0.1:{port}", "serve", "--forget-after", "3", "--save-every", "0"],
        stderr=subprocess.PIPE,
    )
    try:
        time.sleep(0.5)
        s = session(port)
        r = Robot(s)
        wait_ready(r)

        def rtts(n):
            out = []
            for k in range(n):
                t = time.perf_counter()
                r.send(k % 10 / 10, k % 10 == 9)
                out.append(time.perf_counter() - t)
            return sorted(out)

        before = rtts(300)
        count = [0]
        refused = s.declare_subscriber("operant/flood$*/error", lambda _: count.__setitem__(0, count[0] + 1))
        probes = [s.declare_subscriber(f"operant/probe{j}/error") for j in range(5)]
        frame = json.dumps({"seq": 1, "time": 0.0, "proximity": [0.0] * 8, "light": [480.0] * 8})
        time.sleep(0.3)
        for i in range(12_000):
            s.put(f"operant/flood{i:05d}/sense", frame, encoding=zenoh.Encoding.APPLICATION_JSON)
        time.sleep(2.0)  # the flood is in: every id past the limit refused, the 10,000 made
        for j, sub in enumerate(probes):
            t = time.perf_counter()
            s.put(f"operant/probe{j}/sense", frame, encoding=zenoh.Encoding.APPLICATION_JSON)
            got = None
            while got is None and time.perf_counter() - t < 5:
                got = sub.try_recv()
                time.sleep(0.0005)
            assert got is not None and "refused" in json.loads(got.payload.to_bytes())["error"]
            late = time.perf_counter() - t
            assert late <= 0.1, f"probe {j}: refused after {late:.3f} s"
            time.sleep(0.02)
        n = count[0]
        refused.undeclare()
        assert n == 12_000 - 9_999, f"{n} refusals (the live robot holds one slot)"
        time.sleep(5.0)  # all silent (the live robot too) past --forget-after, forgotten at the next check
        c0, t0 = cpu_seconds(p.pid), time.time()
        time.sleep(5.0)
        idle = (cpu_seconds(p.pid) - c0) / (time.time() - t0)
        assert idle < 0.02, f"idle with only forgotten robots: {idle:.1%} of a core"
        t = time.time()
        alive = [str(x.ok.key_expr) for x in s.liveliness().get("operant/*/alive", timeout=5.0) if x.ok]
        assert time.time() - t < 5.0 and alive == [], f"every robot forgotten, tokens too: {alive[:5]}"
        after = rtts(300)
        p99 = lambda v: v[int(0.99 * len(v))]
        assert p99(after) <= 1.5 * p99(before) + 0.002, f"p99 {p99(before) * 1e3:.2f} ms before, {p99(after) * 1e3:.2f} ms after"
        s.close()
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(timeout=20)
