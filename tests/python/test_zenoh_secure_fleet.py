"""The secured fleet of crates/zenoh_bridge/config/secure/ (issue 20): two
routers with router.json5 (mutual TLS, access control by certificate common
name), running zenohd's storage manager (`store --storage-manager`, its
replication allowed between them), two members with member.json5, and robots and
an operator from eclipse-zenoh's Python binding, with certificates made at
test time by the shipped make-certs.sh. Each robot is answered by its
owner; a robot can neither put a learned state nor pose as a member; a
member killed has its robots answered by the other; a router started afresh
fills in the learned states from the other (replication through the access
control) and holds them alone. With OPERANT_ZENOHD set, all of it runs on
zenohd routers as well, reading the same router.json5."""

import json
import os
import signal
import subprocess
import time

import pytest
import zenoh

from conftest import ROOT, free_port, stop_all, wait_listening, zenoh_spawner
from fleet_common import owner

SECURE = ROOT / "crates" / "zenoh_bridge" / "config" / "secure"
# A zenohd with its storage manager plugin (config/build-zenohd.sh): when
# set, the test runs on it as well, with the same router.json5.
ZENOHD = os.environ.get("OPERANT_ZENOHD")


@pytest.fixture(
    params=[
        "operant-zenoh",
        pytest.param(
            "zenohd", marks=pytest.mark.skipif(not ZENOHD, reason="OPERANT_ZENOHD (a zenohd binary) is not set: tests/run_all.sh builds one unless OPERANT_BUILD_ZENOHD=0")
        ),
    ]
)
def secured_fleet(tmp_path, request):
    subprocess.run(
        [str(SECURE / "make-certs.sh"), "certs", "r1", "r2", "operator", "s1", "s2"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
    )
    pa, pb = free_port(), free_port()
    procs = {}

    spawn = zenoh_spawner(procs, tmp_path, cwd=tmp_path)
    router = str(SECURE / "router.json5")

    def spawn_router(name, port, connect=()):
        """The same router.json5 in `store --storage-manager` or in zenohd."""
        if request.param == "zenohd":
            log = open(tmp_path / f"{name}.log", "w")
            args = ["-c", router, "-l", f"tls/127.0.0.1:{port}", *(a for c in connect for a in ("-e", c))]
            procs[name] = subprocess.Popen([ZENOHD, *args], cwd=tmp_path, stderr=log, stdout=log)
        else:
            args = ["--config", router, "--listen", f"tls/127.0.0.1:{port}"]
            args += [a for c in connect for a in ("--connect", c)]
            spawn(name, [*args, "store", "--storage-manager"])

    spawn_router("router_a", pa)
    wait_listening(pa)

    def spawn_router_b(port):
        spawn_router("router_b", port, [f"tls/localhost:{pa}"])

    spawn_router_b(pb)
    wait_listening(pb)
    member = (SECURE / "member.json5").read_text()
    for sid in ["s1", "s2"]:
        cfg = tmp_path / f"member-{sid}.json5"
        cfg.write_text(member.replace("certs/s1.", f"certs/{sid}."))
        spawn(sid, ["--config", str(cfg), "--connect", f"tls/localhost:{pa}", "--connect", f"tls/localhost:{pb}",
                    "serve", "--fleet", sid, "--save-every", "0.5"])

    def open_session(name, port=pa):
        c = zenoh.Config.from_file(str(SECURE / "robot.json5"))
        c.insert_json5("connect/endpoints", json.dumps([f"tls/localhost:{port}"]))
        tls = "transport/link/tls/"
        c.insert_json5(tls + "root_ca_certificate", json.dumps(str(tmp_path / "certs" / "ca.pem")))
        c.insert_json5(tls + "connect_certificate", json.dumps(str(tmp_path / "certs" / f"{name}.pem")))
        c.insert_json5(tls + "connect_private_key", json.dumps(str(tmp_path / "certs" / f"{name}.key")))
        return zenoh.open(c)

    deadline = time.time() + 20
    while True:
        try:
            open_session("operator").close()
            break
        except zenoh.ZError:
            if time.time() > deadline:
                raise
            time.sleep(0.2)
    time.sleep(1.0)
    try:
        yield procs, open_session, spawn_router_b
    finally:
        stop_all(procs)


def frame(seq):
    return json.dumps({"seq": seq, "proximity": [0.0] * 8, "light": [480.0] * 8, "collision": seq % 20 == 0})


def serve_until(s, robot, sub, seq, within=10.0):
    """Put frames from `seq` on until one is answered; the seq answered."""
    deadline = time.time() + within
    while time.time() < deadline:
        s.put(f"operant/{robot}/sense", frame(seq), encoding=zenoh.Encoding.APPLICATION_JSON)
        time.sleep(0.05)
        while (c := sub.try_recv()) is not None:
            got = json.loads(c.payload.to_bytes())["seq"]
            if got == seq:
                return seq
        seq += 1
    raise AssertionError(f"{robot}: no command within {within} s")


def snapshots(op, robot):
    """Every storage's copy (unconsolidated): the members' and the routers'."""
    replies = op.get(f"operant/{robot}/snapshot", consolidation=zenoh.ConsolidationMode.NONE, timeout=2.0)
    return [json.loads(r.ok.payload.to_bytes()) for r in replies if r.ok]


def test_a_secured_fleet_serves_robots_and_refuses_forged_state_and_members(secured_fleet):
    procs, open_session, spawn_router_b = secured_fleet
    r1, r2, op = open_session("r1"), open_session("r2"), open_session("operator")
    subs = {r: s.declare_subscriber(f"operant/{r}/cmd") for r, s in (("r1", r1), ("r2", r2))}
    status = op.declare_subscriber("operant/*/status")
    seq = {"r1": serve_until(r1, "r1", subs["r1"], 1), "r2": serve_until(r2, "r2", subs["r2"], 1)}
    for _ in range(30):
        for r, s in (("r1", r1), ("r2", r2)):
            seq[r] = serve_until(s, r, subs[r], seq[r] + 1)
    # Each robot's status names its owner, as rendezvous hashing says.
    named, deadline = {}, time.time() + 5
    while len(named) < 2 and time.time() < deadline:
        if (st := status.try_recv()) is not None:
            st = json.loads(st.payload.to_bytes())
            named[st["robot"]] = st.get("service")
        time.sleep(0.01)
    assert named == {r: owner(r, {"s1", "s2"}) for r in ("r1", "r2")}, named
    time.sleep(1.0)
    shared = snapshots(op, "r1")
    # Two members' storages and the two routers' storage managers.
    assert len(shared) == 4, shared
    assert all(c["service"] == owner("r1", {"s1", "s2"}) for c in shared), shared

    # r1 forges its own learned state (more frames than any, released): the
    # routers drop the put, so no storage holds it.
    forged = dict(shared[0], service="s9", frames=10**9, released=True)
    r1.put("operant/r1/snapshot", json.dumps(forged), encoding=zenoh.Encoding.APPLICATION_JSON)
    # r1 poses as a member that would own both robots: its token is refused,
    # so the members' shares do not move.
    fake = next(f"m{i}" for i in range(10**4) if all(owner(r, {"s1", "s2", f"m{i}"}) == f"m{i}" for r in ("r1", "r2")))
    token = r1.liveliness().declare_token(f"operant/@fleet/{fake}")
    time.sleep(1.0)
    assert all(c["frames"] < 10**9 for c in snapshots(op, "r1")), "a robot put a learned state"
    members = sorted(str(r.ok.key_expr) for r in op.liveliness().get("operant/@fleet/*", timeout=2.0) if r.ok)
    assert members == ["operant/@fleet/s1", "operant/@fleet/s2"], members
    for r, s in (("r1", r1), ("r2", r2)):
        seq[r] = serve_until(s, r, subs[r], seq[r] + 1, within=2.0)
    token.undeclare()

    # kill -9 r1's owner: the other member answers it within 2 s.
    victim = owner("r1", {"s1", "s2"})
    procs[victim].send_signal(signal.SIGKILL)
    procs[victim].wait()
    killed = time.time()
    seq["r1"] = serve_until(r1, "r1", subs["r1"], seq["r1"] + 1, within=2.0)
    print(f"secured fleet: r1 answered by the other member {time.time() - killed:.2f} s after kill -9 of {victim}")
    for s in (r1, r2):
        s.close()
    time.sleep(1.0)
    held = max(c["frames"] for c in snapshots(op, "r1"))

    # The routers' replication passes their access control ("routers
    # replicate"): with both members gone, router B killed and started
    # afresh fills in r1's state from A, and holds it alone once A is killed.
    for name in ("s1", "s2", "router_b"):
        if procs[name].poll() is None:
            procs[name].send_signal(signal.SIGKILL)
            procs[name].wait()
    pc = free_port()
    spawn_router_b(pc)
    time.sleep(5.0)
    procs["router_a"].send_signal(signal.SIGKILL)
    procs["router_a"].wait()
    op.close()
    op = open_session("operator", pc)
    time.sleep(0.5)
    alone = snapshots(op, "r1")
    assert [c["frames"] for c in alone] == [held], (held, alone)
    op.close()
