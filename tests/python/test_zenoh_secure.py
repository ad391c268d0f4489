"""The secured deployment of crates/zenoh_bridge/config/secure/ (issue #5):
mutual TLS on the service's only endpoint and zenoh access control keyed on
the client certificate's common name, exercised on loopback with
certificates made at test time by the shipped make-certs.sh (openssl), and Python
eclipse-zenoh as the robots and the operator."""

import json
import signal
import subprocess
import time

import pytest
import zenoh

from conftest import ROOT, cargo_bin, free_port
from test_zenoh import service_exe  # noqa: F401 (fixture)

SECURE = ROOT / "crates" / "zenoh_bridge" / "config" / "secure"


@pytest.fixture
def secured(service_exe, tmp_path):  # noqa: F811
    """The service with service.json5 as shipped, run from a directory whose
    certs/ make-certs.sh just made; yields (port, open_session, CA file)."""
    subprocess.run([str(SECURE / "make-certs.sh"), "certs"], cwd=tmp_path, check=True, capture_output=True)
    subprocess.run([str(SECURE / "make-certs.sh"), "other-ca", "r1"], cwd=tmp_path, check=True, capture_output=True)
    port = free_port()
    p = subprocess.Popen(
        [str(service_exe), "--config", str(SECURE / "service.json5"), "--listen", f"tls/127.0.0.1:{port}",
         "serve", "--state-dir", "state"],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
    )

    def open_session(name, certs="certs", endpoint=None):
        c = zenoh.Config.from_file(str(SECURE / "robot.json5"))
        c.insert_json5("connect/endpoints", json.dumps([endpoint or f"tls/localhost:{port}"]))
        tls = "transport/link/tls/"
        c.insert_json5(tls + "root_ca_certificate", json.dumps(str(tmp_path / "certs" / "ca.pem")))
        c.insert_json5(tls + "connect_certificate", json.dumps(str(tmp_path / certs / f"{name}.pem")))
        c.insert_json5(tls + "connect_private_key", json.dumps(str(tmp_path / certs / f"{name}.key")))
        return zenoh.open(c)

    # The service is up once the operator can open a session.
    deadline, first = time.time() + 20, None
    while first is None:
        try:
            first = open_session("operator")
        except zenoh.ZError:
            if time.time() > deadline or p.poll() is not None:
                raise
            time.sleep(0.2)
    first.close()
    try:
        yield port, open_session, tmp_path / "certs" / "ca.pem"
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(timeout=10)


def frame(seq, robot_near=0.0):
    return json.dumps({
        "seq": seq, "time": seq * 0.1, "proximity": [0.0, 900.0 * robot_near, 0, 0, 0, 0, 0, 0],
        "light": [480.0] * 8, "collision": False, "target_angle": 0.0,
    })


def drain(sub, wait=0.0):
    time.sleep(wait)
    got = []
    while (s := sub.try_recv()) is not None:
        got.append(json.loads(s.payload.to_bytes())["seq"])
    return got


def exchange(s, robot, sub, seq):
    """Put frame `seq` on the robot's sense key until its command comes back."""
    deadline = time.time() + 10
    while time.time() < deadline:
        s.put(f"operant/{robot}/sense", frame(seq), encoding=zenoh.Encoding.APPLICATION_JSON)
        end = time.time() + 0.3
        while time.time() < end:
            if seq in drain(sub, 0.01):
                return
    raise AssertionError(f"{robot}: no command for seq {seq}")


def replies(s, key):
    return [json.loads(r.ok.payload.to_bytes()) for r in s.get(key, timeout=2.0) if r.ok is not None]


def test_each_robot_reaches_only_its_own_keys(secured):
    _, open_session, _ = secured
    r1, r2, op = open_session("r1"), open_session("r2"), open_session("operator")
    cmd1 = r1.declare_subscriber("operant/r1/cmd")
    spy = r1.declare_subscriber("operant/r2/cmd")  # r1 listening to r2's commands
    exchange(r1, "r1", cmd1, 1)
    assert [c for c in drain(cmd1, 0.2)] == [], "one command per frame"

    # r1 forges r2's frames: the service never hears them, so r2 has no controller.
    for seq in range(100, 110):
        r1.put("operant/r2/sense", frame(seq), encoding=zenoh.Encoding.APPLICATION_JSON)
    time.sleep(0.5)
    assert replies(op, "operant/r2/state") == [], "a forged frame created r2's controller"
    assert replies(op, "operant/r1/state")[0]["format"] == "operant-controller"

    # r2 itself is served, and r1 hears none of r2's commands.
    cmd2 = r2.declare_subscriber("operant/r2/cmd")
    exchange(r2, "r2", cmd2, 7)
    assert 7 not in drain(spy, 0.3) and drain(spy) == [], "r1 overheard r2's commands"

    # Queries: each robot its own state and control, never another's.
    assert replies(r1, "operant/r2/state") == [], "r1 read r2's learned state"
    assert replies(r1, "operant/r2/control?op=reset") == [], "r1 reset r2"
    assert replies(r1, "operant/r1/control?op=learn_off")[0]["result"].startswith("learn_off")
    status = op.declare_subscriber("operant/r1/status")
    deadline, learning = time.time() + 5, None
    while learning is None and time.time() < deadline:
        s = status.try_recv()
        learning = None if s is None else json.loads(s.payload.to_bytes())["learning"]
        time.sleep(0.02)
    assert learning is False, "the operator sees r1's status, learning off"
    alive = [str(r.ok.key_expr) for r in op.liveliness().get("operant/*/alive", timeout=2.0) if r.ok]
    assert sorted(alive) == ["operant/r1/alive", "operant/r2/alive"]
    for s in (r1, r2, op):
        s.close()


def test_connections_without_a_certificate_of_the_ca_are_refused(secured):
    port, open_session, ca = secured
    with pytest.raises(zenoh.ZError):
        open_session("r1", certs="other-ca")  # a certificate of another CA
    bare = zenoh.Config.from_file(str(SECURE / "robot.json5"))  # TLS, but no client certificate
    bare.insert_json5("connect/endpoints", json.dumps([f"tls/localhost:{port}"]))
    bare.insert_json5("transport/link/tls", json.dumps({"root_ca_certificate": str(ca), "enable_mtls": False}))
    with pytest.raises(zenoh.ZError):
        zenoh.open(bare)
    c = zenoh.Config()
    c.insert_json5("mode", '"client"')
    c.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    c.insert_json5("scouting/multicast/enabled", "false")
    with pytest.raises(zenoh.ZError):
        zenoh.open(c)  # plain TCP: the service listens on TLS only


def test_a_khepera_link_drives_through_the_secured_service_as_itself_only(secured, tmp_path):
    """khepera-link --zenoh with robot.json5 (its certificate, common name r1):
    as r1 it runs; claiming to be r2 with r1's certificate it hears no command
    and stops with an error (exit 1)."""
    port, _, _ = secured
    exe = cargo_bin("khepera-link")

    def drive(robot_id):
        sim = subprocess.Popen(
            [str(exe), "simulate", "--pty", "--lockstep", "--baud", "0", "--seed", "3"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )
        try:
            pty = sim.stdout.readline().split()[1]
            return subprocess.run(
                [str(exe), f"serial:{pty}", "--zenoh", "--robot-id", robot_id,
                 "--zenoh-config", str(SECURE / "robot.json5"), "--zenoh-connect", f"tls/localhost:{port}",
                 "--free-run", "wander", "--steps", "50", "--summary", f"{robot_id}.json"],
                cwd=tmp_path, capture_output=True, text=True, timeout=60,
            )
        finally:
            sim.terminate()
            sim.wait(timeout=10)

    ok = drive("r1")
    assert ok.returncode == 0, ok.stderr
    assert json.loads((tmp_path / "r1.json").read_text())["cycles"] == 50
    forged = drive("r2")
    assert forged.returncode == 1, forged.stderr
    assert "no command on operant/r2/cmd" in forged.stderr, forged.stderr
