"""mavlink-link against an independent vehicle: pymavlink speaking for a
kinematic rover with seven rangefinders in an arena (mav_rover.py), which
starts in MANUAL and disarmed as ArduPilot Rover does. The heartbeat, the
setpoint's frame, type mask, units and sign, learning to avoid obstacles
through MAVLink (Fig 11's protocol) with a vehicle whose speed lags the
setpoint, the start's order and its refusals, the confirmed stop on every
way out over UDP and TCP, and the faults."""

import concurrent.futures
import json
import math
import multiprocessing
import pathlib
import signal
import socket
import subprocess
import time

import pytest

from conftest import ROOT, cargo_bin, free_port
from mav_rover import RANGES, Arena, Rover


def free_udp_port():
    return free_port(socket.SOCK_DGRAM)


@pytest.fixture(scope="module")
def link_exe():
    return cargo_bin("mavlink-link")


def run(exe, seed, *args, rover_kw=None, timeout=300, transport="udp", guided=True, ranges=RANGES, signal_after=None, sig=None):
    """One link run against a fresh rover: (rover, exit code, stderr). With
    `guided` the link sets GUIDED and arms (the rover obeys only then)."""
    kw = dict(rover_kw or {})
    control = ["--set-mode-guided", "--arm"] if guided else []
    sensors = ["--ranges", ranges] if ranges else []
    if transport == "tcp":
        port = free_port()
        rover = Rover(port, seed, transport="tcp", **kw)  # the server, listening first
        rover.start()
        address = f"tcpout:127.0.0.1:{port}"
    else:
        port = free_udp_port()
        address = f"udpin:127.0.0.1:{port}"
    p = subprocess.Popen([str(exe), address, *sensors, *control, *args], stderr=subprocess.PIPE, text=True)
    if transport != "tcp":
        time.sleep(0.2)
        rover = Rover(port, seed, **kw)
        rover.start()
    try:
        if signal_after is not None:
            time.sleep(signal_after)
            p.send_signal(sig)
        _, err = p.communicate(timeout=timeout)
    finally:
        rover.stop()
    return rover, p.returncode, err


def test_heartbeat_frame_type_mask_units_and_sign(link_exe):
    # A goal 1 m to the left: the first setpoints turn left (counter-clockwise,
    # a negative MAVLink yaw rate) at cruise speed.
    rover, code, err = run(
        link_exe, 3, "goal", "0,1", "--learn", "off", "--steps", "40", guided=False, rover_kw={"strict": False}
    )
    assert code == 0, err
    sp = rover.setpoints
    assert len(sp) >= 40
    assert all(s[0] == 8 and s[1] == 0x05E7 for s in sp), "MAV_FRAME_BODY_NED, vx and yaw rate only"
    assert all(s[5:] == (1, 1) for s in sp), "addressed to the vehicle's ids from its heartbeat"
    first = sp[0]
    assert 0.0 < first[2] <= 0.2 + 1e-6 and first[3] == 0.0, f"vx up to the cruise speed, m/s: {first}"
    assert -2.0 <= first[4] < -0.1, f"a left turn is a negative yaw rate, within --max-turn rad/s: {first}"
    assert sp[-1][2] == 0.0 and sp[-1][4] == 0.0, "the last setpoint is a stop"
    # 40 cycles at 100 ms: about 4 s of 1 Hz companion heartbeats.
    hb = rover.companion_heartbeats
    assert len(hb) >= 3, hb
    assert all(h[1:] == (18, 8, 191) for h in hb), "ONBOARD_CONTROLLER, autopilot INVALID, component 191"
    rate = (len(hb) - 1) / (hb[-1][0] - hb[0][0])
    assert 0.8 <= rate <= 1.25, f"{rate} Hz"
    # Sensor rates were asked for: SET_MESSAGE_INTERVAL for DISTANCE_SENSOR at 10 Hz.
    assert (511, 132.0, 100000.0) in rover.commands, rover.commands
    # Guided and arming are off by default, and so is HOLD when the link set
    # no mode and the vehicle was not in GUIDED.
    assert not any(c[0] in (176, 400) for c in rover.commands)


def fig11_trial(link_exe, tmp_path, params, trial):
    """One trial of Fig 11 through MAVLink: collision steps per 500 and cells
    visited, untrained and after every 10 training collisions to 60."""
    ev = ("wander", "--learn", "off", "--free-run", "--steps", "500", "--no-unstuck")
    kw = {"tau": 0.3, "trace": True}
    w = str(pathlib.Path(tmp_path) / f"w{trial}.json")
    r, code, err = run(link_exe, 100 + trial, *ev, "--params", params, rover_kw=kw)
    assert code == 0, err
    curve, cells = [r.contact_steps], [r.cells()]
    for k in range(1, 7):
        seed = 10 * trial + k
        _, code, err = run(
            link_exe, seed, "explore", "--free-run", "--collisions", "10", "--seed", str(seed), "--weights", w, "--params", params,
            rover_kw=kw,
        )
        assert code == 0, err
        r, code, err = run(link_exe, 1000 * trial + k, *ev, "--weights", w, rover_kw=kw)
        assert code == 0, err
        curve.append(r.contact_steps)
        cells.append(r.cells())
    return curve, cells


def test_the_rover_learns_to_avoid_obstacles_through_mavlink(link_exe, tmp_path):
    # Fig 11's protocol through MAVLink: 5 trials; a 500-step run with
    # learning off from a new start (stuck when stuck) before training and
    # after every 10 training collisions; the median over trials must have
    # fallen at least tenfold at 60 (section 5: "about 60 collisions were
    # required" for the Pioneer), and the trained rover must get about:
    # cells of 25 cm visited, at least three times the untrained rover's (a
    # rover that learned to stay put has no collisions either). On the way it
    # does not fall steadily: single trials relapse.
    # This rover's sonars range from its centre, so at contact a CS reads
    # 0.56 of full scale (the simulator's Pioneer: 0.8) and eq 9's default
    # conditioned gain (15) turns it too late: with the defaults the median
    # never falls tenfold by 60. Twice the gain, a Params file as a user gives
    # it, learns; the scale is the default's open problem (docs/findings.md).
    # The vehicle's speed lags the setpoint by 0.3 s, so the same file holds
    # each escape command for 5 steps (`escape_hold`): with one step the
    # trained rover stays beside the first obstacle it meets, 3 cells in 500
    # steps (docs/findings.md).
    params = tmp_path / "gain.toml"
    params.write_text("conditioned_gain = 30.0\nescape_hold = 5\n")
    # The trials are independent: each in a process of its own, all at once
    # (the vehicle is Python, one thread at a time per process; in lockstep
    # no trial depends on the wall clock).
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(5, mp_context=ctx) as pool:
        jobs = [pool.submit(fig11_trial, str(link_exe), str(tmp_path), str(params), t) for t in range(5)]
        curves, covered = zip(*(j.result() for j in jobs))
    medians = [sorted(c[k] for c in curves)[2] for k in range(7)]
    cells = [sorted(c[k] for c in covered)[2] for k in range(7)]
    print("median collision steps per 500 at 0, 10, ..., 60 training collisions:", medians, curves)
    print("median cells of 25 cm visited:", cells, covered)
    assert medians[0] >= 300, curves
    assert medians[6] * 10 <= medians[0], curves
    assert sum(c[6] * 10 <= medians[0] for c in curves) >= 3, curves
    assert cells[6] >= 3 * cells[0], covered


def test_wander_goes_straight_at_cruise_speed_and_escapes_turn_in_place(link_exe):
    # Untrained, nothing near: straight on at 0.2 m/s. In explore, after a
    # collision the rover backs off at 0.2 m/s and turns in place at
    # 2 x 0.2 / 0.33 = 1.21 rad/s: vx 0 and that yaw rate.
    rover, code, err = run(link_exe, 3, "wander", "--learn", "off", "--steps", "3")
    assert code == 0, err
    rover.setpoints = [s for s in rover.setpoints if s[2] or s[4]]  # after GUIDED's standing setpoints
    assert rover.setpoints[0][2] == pytest.approx(0.2, abs=1e-6) and rover.setpoints[0][4] == 0.0
    rover, code, err = run(link_exe, 3, "explore", "--free-run", "--collisions", "2")
    assert code == 0, err
    turns = [s for s in rover.setpoints if s[2] == 0.0 and s[4] != 0.0]
    assert turns and all(abs(s[4]) == pytest.approx(2 * 0.2 / 0.33, rel=1e-5) for s in turns), turns[:3]
    backs = [s for s in rover.setpoints if s[2] < 0]
    assert backs and all(s[2] == pytest.approx(-0.2, abs=1e-6) and s[4] == 0.0 for s in backs)


def test_a_vehicle_that_stops_heartbeating_gets_a_zero_setpoint_and_the_link_exits(link_exe):
    t = time.monotonic()
    rover, code, err = run(link_exe, 4, "wander", "--learn", "off", rover_kw={"heartbeat_for": 2.0}, timeout=30)
    assert code == 1, err
    assert "no heartbeat from the vehicle" in err and "link lost" in err, err
    last = rover.setpoints[-1]
    assert last[2] == 0.0 and last[4] == 0.0, f"last setpoint {last}"
    assert time.monotonic() - t < 12


def test_malformed_and_crc_failing_bytes_are_survived(link_exe, tmp_path):
    s = tmp_path / "s.json"
    rover, code, err = run(
        link_exe, 5, "wander", "--free-run", "--steps", "300", "--summary", str(s), rover_kw={"garbage_every": 5}
    )
    assert code == 0, err
    assert rover.steps >= 300
    import json

    summary = json.loads(s.read_text())
    assert summary["cycles"] == 300


def test_range_sensors_are_discovered_when_not_given(link_exe):
    port = free_udp_port()
    p = subprocess.Popen([str(link_exe), f"udpin:127.0.0.1:{port}", "--steps", "5"], stderr=subprocess.PIPE, text=True)
    time.sleep(0.2)
    rover = Rover(port, 6)
    rover.start()
    try:
        _, err = p.communicate(timeout=30)
    finally:
        rover.stop()
    assert p.returncode == 0, err
    assert f"range CSs (id:orientation): {RANGES}" in err, err


def test_signed_mavlink2_both_ways(link_exe, tmp_path):
    # The rover signs what it sends and drops anything unsigned; the link
    # (with the key) signs and accepts only signed messages. A run that
    # completes proves both directions; without the key the rover takes none
    # of the link's setpoints (and never moves).
    key = bytes(range(32))
    f = tmp_path / "key"
    f.write_text(key.hex())
    rover, code, err = run(link_exe, 7, "wander", "--steps", "20", "--signing-key", str(f), rover_kw={"signing_key": key})
    assert code == 0, err
    assert len(rover.setpoints) >= 20
    rover, code, err = run(link_exe, 7, "--steps", "5", rover_kw={"signing_key": key}, timeout=30)
    assert rover.setpoints == [] and rover.steps == 0, err
    # A vehicle signing with another key is not heard at all.
    other = bytes(reversed(range(32)))
    rover, code, err = run(link_exe, 7, "--steps", "5", "--wait", "2", "--signing-key", str(f), rover_kw={"signing_key": other}, timeout=30)
    assert code == 1 and "no vehicle heartbeat" in err, err


def test_guided_and_arming_when_asked_and_hold_on_exit(link_exe):
    rover, code, err = run(link_exe, 8, "--disarm-on-exit", "wander", "--learn", "off", "--steps", "5")
    assert code == 0, err
    cmds = rover.commands
    assert (176, 1.0, 15.0) in cmds, f"DO_SET_MODE GUIDED: {cmds}"
    assert (400, 1.0, 0.0) in cmds, f"arm: {cmds}"
    assert cmds.index((176, 1.0, 15.0)) < cmds.index((400, 1.0, 0.0)), "the mode, then arming"
    assert cmds[-1] == (400, 0.0, 0.0), f"disarmed last: {cmds}"
    assert rover.mode == 4 and not rover.armed, "HOLD and disarmed at the end"
    assert rover.setpoints[-1][2] == 0.0 and rover.setpoints[-1][4] == 0.0
    assert "stop confirmed: HOLD and the disarm seen" in err, err


# The ways out: the signals (the link's own exit), a vehicle that goes
# silent (heartbeat and all), and rangefinders that go silent. Over TCP the
# vehicle drops what arrives once the link has closed, so a stop written
# just before the close is lost unless the link waits to see it.
EXITS = [
    ("SIGINT", {}, signal.SIGINT, 130),
    ("SIGTERM", {}, signal.SIGTERM, 143),
    ("a frozen vehicle", {"silent_after": 1.0}, None, 1),  # seconds after arming
    ("lost sensors", {"sensors_for": 1.0}, None, 1),
]


@pytest.mark.parametrize("transport", ["udp", "tcp"])
def test_every_way_out_ends_in_hold_seen_by_the_vehicle(link_exe, transport):
    for name, kw, sig, want in EXITS:
        rover, code, err = run(
            link_exe, 9, "wander", "--learn", "off",
            transport=transport, rover_kw={"realtime": True, **kw},
            signal_after=1.5 if sig else None, sig=sig, timeout=30,
        )
        what = f"{name} over {transport}: {err}"
        assert code == want, what
        assert rover.mode == 4, f"the vehicle was left in mode {rover.mode}: {what}"
        assert rover.cmd[0] == 0.0 and rover.cmd[1] == 0.0, f"its last setpoint obeyed {rover.cmd}: {what}"
        if name == "a frozen vehicle":
            # The link cannot see it, and says so; the vehicle still got it.
            assert "the stop was not confirmed" in err and "no heartbeat since" in err, what
        else:
            assert "stop confirmed: HOLD seen" in err, what


def test_a_refused_arm_is_an_error_with_the_autopilots_words_or_waited_for(link_exe):
    rover, code, err = run(link_exe, 10, "wander", "--learn", "off", "--steps", "20", rover_kw={"ready_after": 30.0}, timeout=30)
    assert code == 1, err
    assert "MAV_CMD_COMPONENT_ARM_DISARM refused: MAV_RESULT_FAILED (4)" in err, err
    assert "the autopilot says: Arm: AHRS: not using configured AHRS type" in err, err
    assert rover.mode == 4 and not rover.armed and rover.steps == 0, "left in HOLD, never driven"
    assert "stop confirmed: HOLD seen" in err, err
    # --wait-arm asks again while the autopilot is not ready.
    rover, code, err = run(
        link_exe, 10, "--wait-arm", "10", "wander", "--learn", "off", "--free-run", "--steps", "20",
        rover_kw={"ready_after": 2.0}, timeout=30,
    )
    assert code == 0, err
    assert (400, 4) in rover.acks and rover.acks.count((400, 0)) == 1, rover.acks
    assert rover.steps >= 20


def test_a_vehicle_outside_guided_ignores_setpoints_and_the_link_says_so(link_exe):
    rover, code, err = run(link_exe, 11, "wander", "--learn", "off", "--steps", "10", guided=False, timeout=30)
    assert code == 0, err
    assert rover.steps == 0 and rover.ignored >= 10
    assert err.count("the vehicle is in MANUAL (0), not GUIDED: it ignores the setpoints") == 1, err
    assert "10 cycles driven while the vehicle was not in GUIDED or not armed" in err, err


def test_mode_and_arming_come_only_after_the_sensors_are_heard(link_exe):
    # No rangefinder at all: discovery finds none (exit 2), nothing set.
    rover, code, err = run(link_exe, 12, "--steps", "5", ranges=None, rover_kw={"sensors": []}, timeout=30)
    assert code == 2 and "no DISTANCE_SENSOR" in err, err
    assert not any(c[0] in (176, 400) for c in rover.commands), rover.commands
    assert rover.mode == 0 and not rover.armed
    # Given, and silent: exit 1, nothing set.
    rover, code, err = run(link_exe, 12, "--steps", "5", ranges="0:0", rover_kw={"sensors": []}, timeout=30)
    assert code == 1 and "range sensors not heard" in err, err
    assert not any(c[0] in (176, 400) for c in rover.commands), rover.commands
    assert rover.mode == 0 and not rover.armed


def test_a_start_is_not_a_collision_and_a_blocked_rover_is_within_a_second(link_exe, tmp_path):
    # The vehicle's speed lags the setpoint by 0.3 s. In an open room, 300
    # cycles of wander (with the get-free manoeuvre) are no collision at all.
    s = tmp_path / "s.json"
    room = Arena(w=60.0, h=60.0, pillars=0)
    rover, code, err = run(
        link_exe, 13, "wander", "--learn", "off", "--steps", "300", "--period", "50ms", "--rate", "20",
        "--summary", str(s), rover_kw={"arena": room, "realtime": True}, timeout=60,
    )
    assert code == 0, err
    summary = json.loads(s.read_text())
    assert summary["collision_events"] == 0, (summary, err)
    assert summary["wire"]["bytes_out"] > 300 * 50 and summary["wire"]["bytes_in"] > 300 * 100, summary["wire"]
    # Held in place with nothing in sight: the stall is the collision, within 1 s.
    rover, code, err = run(
        link_exe, 13, "wander", "--learn", "off", "--no-unstuck", "--free-run", "--steps", "10", "--summary", str(s),
        rover_kw={"arena": room, "blocked": True}, timeout=30,
    )
    assert code == 0, err
    summary = json.loads(s.read_text())
    assert summary["collision_events"] == 1 and summary["collision_cycles"] >= 6, summary
