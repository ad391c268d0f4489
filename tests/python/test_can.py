"""can-link against independent peers: python-can's `slcan` interface (with
pyserial) on the far end of a pty pair reads the frames can-link sends, and
cantools decodes them with the DBC shipped in tests/can; feedback frames
(ranges, motion and system state, ODrive heartbeats) go back encoded by
cantools, and faults on the bus stop the link."""

import math
import os
import pty
import select
import subprocess
import threading
import tty

import can
import cantools
import pytest

from conftest import ROOT, cargo_bin, free_port

DBC_PATH = ROOT / "tests" / "can" / "operant_rover.dbc"
RANGES = ",".join([f"RANGES_A.range_{i}" for i in range(4)] + [f"RANGES_B.range_{i}" for i in range(4, 7)])


@pytest.fixture(scope="module")
def can_exe():
    return cargo_bin("can-link")


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_file(str(DBC_PATH))


class NullModem:
    """Two ptys wired back to back (as socat would): what one side writes,
    the other reads."""

    def __init__(self):
        self.m1, s1 = pty.openpty()
        self.m2, s2 = pty.openpty()
        for s in (s1, s2):
            tty.setraw(s)
        self.paths = (os.ttyname(s1), os.ttyname(s2))
        self.slaves = (s1, s2)
        self.stop = False
        self.t = threading.Thread(target=self.run, daemon=True)
        self.t.start()

    def run(self):
        peer = {self.m1: self.m2, self.m2: self.m1}
        while not self.stop:
            r, _, _ = select.select([self.m1, self.m2], [], [], 0.05)
            for fd in r:
                try:
                    data = os.read(fd, 4096)
                except OSError:
                    continue
                if data:
                    os.write(peer[fd], data)

    def close(self):
        self.stop = True
        self.t.join(timeout=1)


class Rover:
    """The far end: python-can on the pty, cantools for every payload."""

    def __init__(self, db, path, kbit):
        self.db = db
        self.bus = can.Bus(interface="slcan", channel=path, bitrate=kbit * 1000, sleep_after_open=0)
        self.frames = []  # (arbitration id, decoded dict)

    def send(self, name, **signals):
        m = self.db.get_message_by_name(name)
        data = m.encode({s.name: signals.get(s.name, 0) for s in m.signals})
        self.bus.send(can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False))

    def ranges(self, mm=3000):
        self.send("RANGES_A", **{f"range_{i}": mm for i in range(4)})
        self.send("RANGES_B", **{f"range_{i}": mm for i in range(4, 7)})

    def recv(self, timeout=3.0):
        msg = self.bus.recv(timeout=timeout)
        if msg is None:
            return None
        decoded = self.db.decode_message(msg.arbitration_id, bytes(msg.data))
        self.frames.append((msg.arbitration_id, decoded))
        return msg.arbitration_id, decoded


def exchange(link, rover, on_frame):
    """Answer can-link's frames until it exits; then read what it sent last.
    Returns its stderr."""
    while link.poll() is None:
        got = rover.recv()
        if got is None:
            break
        on_frame(*got)
    _, err = link.communicate(timeout=10)
    while rover.recv(timeout=0.5) is not None:
        pass
    return err


def start(exe, path, *args):
    return subprocess.Popen(
        [str(exe), f"slcan:{path}", "--dbc", str(DBC_PATH), "--ranges", RANGES, *args],
        stderr=subprocess.PIPE,
        text=True,
    )


def test_agilex_frames_decode_with_cantools_and_an_e_stop_stops_the_link(can_exe, db):
    nm = NullModem()
    rover = Rover(db, nm.paths[1], 500)
    link = start(can_exe, nm.paths[0], "--profile", "agilex", "wander", "--learn", "off", "--period", "20ms")
    motions = 0

    def on_frame(fid, d):
        nonlocal motions
        if fid == 0x421 and d["control_mode"] == 1:
            rover.ranges()
        elif fid == 0x111:
            motions += 1
            rover.send("AGILEX_MOTION_STATE", linear_speed=d["linear_speed"], angular_speed=d["angular_speed"])
            # An e-stop after 10 motion commands.
            rover.send("AGILEX_SYSTEM_STATE", vehicle_state=1 if motions >= 10 else 0, control_mode=1, battery_voltage=25.0)
            rover.ranges()

    try:
        err = exchange(link, rover, on_frame)
    finally:
        rover.bus.shutdown()
        nm.close()
    assert link.returncode == 1, err
    assert "AgileX e-stop" in err, err
    ids = [f for f, _ in rover.frames]
    assert ids[0] == 0x421 and rover.frames[0][1]["control_mode"] == 1, "CAN control mode first"
    moves = [d for f, d in rover.frames if f == 0x111]
    # Untrained, nothing within 3 m: straight on at the cruise speed.
    assert moves[0]["linear_speed"] == pytest.approx(0.2) and moves[0]["angular_speed"] == 0.0
    # The stop: a zero motion command, then standby.
    assert rover.frames[-2] == (0x111, {"linear_speed": 0.0, "angular_speed": 0.0, "lateral_speed": 0.0, "steering_angle": 0.0})
    assert rover.frames[-1] == (0x421, {"control_mode": 0})


def test_odrive_frames_decode_with_cantools_and_an_axis_error_stops_the_link(can_exe, db):
    nm = NullModem()
    rover = Rover(db, nm.paths[1], 250)
    link = start(
        can_exe, nm.paths[0], "--profile", "odrive", "--nodes", "0,1", "--wheel-radius", "0.1",
        "wander", "--learn", "off", "--period", "20ms",
    )
    vels = 0

    def on_frame(fid, d):
        nonlocal vels
        if fid in (0x07, 0x27) and d["axis_requested_state"] == 8:
            rover.ranges()
        elif fid in (0x0D, 0x2D):
            vels += 1
            if fid == 0x2D:
                rover.send("ODRIVE1_HEARTBEAT", axis_error=0x800 if vels >= 20 else 0, axis_state=8)
                rover.ranges()

    try:
        err = exchange(link, rover, on_frame)
    finally:
        rover.bus.shutdown()
        nm.close()
    assert link.returncode == 1, err
    assert "ODrive node 1: axis error 0x00000800" in err, err
    by_id = {}
    for f, d in rover.frames:
        by_id.setdefault(f, []).append(d)
    for mode in (0x0B, 0x2B):
        assert by_id[mode][0] == {"control_mode": 2, "input_mode": 1}, "velocity control, passthrough"
    for state in (0x07, 0x27):
        assert by_id[state][0] == {"axis_requested_state": 8}, "closed loop"
        assert by_id[state][-1] == {"axis_requested_state": 1}, "idle at the end"
    turns = 0.2 / (2 * math.pi * 0.1)
    assert by_id[0x0D][0]["input_vel"] == pytest.approx(turns, rel=1e-6), "0.2 m/s on a 0.1 m wheel, rev/s"
    assert by_id[0x2D][0]["input_vel"] == pytest.approx(turns, rel=1e-6)
    assert by_id[0x0D][-1]["input_vel"] == 0.0 and by_id[0x2D][-1]["input_vel"] == 0.0


def test_ranges_from_a_zenoh_sense_key_and_their_loss_stops_the_link(can_exe, db):
    # A CAN rover whose range sensors live on another computer: a Python
    # zenoh peer publishes sense frames (metres) for robot "r1"; can-link
    # drives on them and stops with a message once they stop coming.
    import json
    import time

    import zenoh

    port = free_port()
    conf = zenoh.Config()
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    z = zenoh.open(conf)
    publishing = threading.Event()
    publishing.set()

    def publish():
        seq = 0
        while publishing.is_set():
            seq += 1
            frame = {"seq": seq, "proximity": [3.0] * 7}
            z.put("operant/r1/sense", json.dumps(frame), encoding=zenoh.Encoding.APPLICATION_JSON)
            time.sleep(0.02)

    pub = threading.Thread(target=publish, daemon=True)
    pub.start()
    nm = NullModem()
    rover = Rover(db, nm.paths[1], 500)
    link = subprocess.Popen(
        [str(can_exe), f"slcan:{nm.paths[0]}", "--profile", "agilex", "--zenoh-sense", "r1",
         "--zenoh-connect", f"tcp/127.0.0.1:{port}", "wander", "--learn", "off", "--period", "20ms"],
        stderr=subprocess.PIPE,
        text=True,
    )
    motions = 0

    def on_frame(fid, d):
        nonlocal motions
        if fid == 0x111:
            motions += 1
            if motions == 30:
                publishing.clear()  # the sensor node goes away

    try:
        err = exchange(link, rover, on_frame)
    finally:
        publishing.clear()
        rover.bus.shutdown()
        nm.close()
        z.close()
    assert link.returncode == 1, err
    assert "7 range CSs from operant/r1/sense" in err, err
    assert "sensor loss: no frame on operant/r1/sense" in err, err
    moves = [d for f, d in rover.frames if f == 0x111]
    assert len(moves) >= 30 and moves[0]["linear_speed"] == pytest.approx(0.2)
    assert rover.frames[-1] == (0x421, {"control_mode": 0}), "standby after the loss"
