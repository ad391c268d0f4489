"""A kinematic rover with range sensors in an arena, speaking MAVLink through
pymavlink as an ArduPilot Rover would: the independent vehicle the
mavlink-link tests drive. Lockstep: each SET_POSITION_TARGET_LOCAL_NED moves
the rover one 100 ms period, then LOCAL_POSITION_NED, ATTITUDE and one
DISTANCE_SENSOR per rangefinder go out; with no setpoint for 0.5 s of wall
time they are streamed every 0.5 s, as a vehicle does. With `realtime` it
moves in wall time instead (50 Hz, the latest setpoint, ArduPilot's 3 s
GUIDED timeout) and streams at 10 Hz.

What it imitates of ArduPilot Rover (SITL, 4.7): it starts in MANUAL and
disarmed and (`strict`) obeys setpoints only in GUIDED and armed; it answers
DO_SET_MODE and arming with COMMAND_ACK, refusing to arm with result 4 and a
STATUSTEXT until `ready_after` seconds; its heartbeat carries the mode and
the armed flag (and goes out at once when either changes); its speed follows
the setpoint through a first-order response (`tau`, 0.3 s); over TCP it
stops reading a client's input once the client has closed, as SITL's TCP
serial does, so what a link sends just before it closes is lost.

The arena frame is x, y with theta counter-clockwise; MAVLink's is NED:
north = x, east = -y, yaw = -theta."""

import math
import os
import random
import select
import threading
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink

# (id, MAV_SENSOR_ROTATION, heading deg): a Pioneer-like ring of seven.
SENSORS = [(0, 6, 90), (1, 7, 30), (2, 0, 15), (3, 0, 0), (4, 0, -15), (5, 1, -30), (6, 2, -90)]
RANGES = ",".join(f"{i}:{o}" for i, o, _ in SENSORS)


class Arena:
    """Walls round W x H metres and round pillars."""

    def __init__(self, w=6.0, h=6.0, pillars=10, seed=7):
        rng = random.Random(seed)
        self.w, self.h = w, h
        self.circles = []
        while len(self.circles) < pillars:
            c = (rng.uniform(0.8, w - 0.8), rng.uniform(0.8, h - 0.8), rng.uniform(0.2, 0.4))
            if all(math.hypot(c[0] - o[0], c[1] - o[1]) > c[2] + o[2] + 0.9 for o in self.circles):
                self.circles.append(c)

    def clear(self, x, y, r):
        if not (r <= x <= self.w - r and r <= y <= self.h - r):
            return False
        return all(math.hypot(x - cx, y - cy) > r + cr for cx, cy, cr in self.circles)

    def ray(self, ox, oy, dx, dy, far):
        best = far
        for t in (
            (0 - ox) / dx if dx < 0 else None,
            (self.w - ox) / dx if dx > 0 else None,
            (0 - oy) / dy if dy < 0 else None,
            (self.h - oy) / dy if dy > 0 else None,
        ):
            if t is not None and 0 <= t < best:
                best = t
        for cx, cy, cr in self.circles:
            fx, fy = ox - cx, oy - cy
            b = fx * dx + fy * dy
            c = fx * fx + fy * fy - cr * cr
            disc = b * b - c
            if disc >= 0:
                t = -b - math.sqrt(disc)
                if 0 <= t < best:
                    best = t
        return best


class TcpIn(mavutil.mavtcpin):
    """pymavlink's TCP server, reading as ArduPilot's SITL TCP serial does:
    once the client has closed, what it sent and was not yet read is dropped
    (poll's POLLRDHUP: the peer shut its side)."""

    dropped = 0

    def recv(self, n=None):
        if self.port is not None:
            p = select.poll()
            p.register(self.port, select.POLLIN | select.POLLRDHUP)
            if any(ev & (select.POLLRDHUP | select.POLLHUP) for _, ev in p.poll(0)):
                try:
                    while chunk := self.port.recv(65536):
                        self.dropped += len(chunk)
                except OSError:
                    pass
                return ""
        return super().recv(n)


class Rover(threading.Thread):
    """The vehicle: on udpout to the link's udpin, or (`transport="tcp"`) a
    TCP server on `port` that the link's tcpout connects to."""

    def __init__(
        self,
        port,
        seed,
        radius=0.22,
        heartbeat_for=None,
        garbage_every=None,
        signing_key=None,
        transport="udp",
        strict=True,
        ready_after=0.0,
        tau=0.3,
        sensors=None,
        sensors_for=None,
        silent_after=None,
        realtime=False,
        arena=None,
        blocked=False,
        trace=False,
    ):
        super().__init__(daemon=True)
        if transport == "tcp":
            self.link = TcpIn(f"127.0.0.1:{port}", source_system=1, source_component=1)
        else:
            self.link = mavutil.mavlink_connection(
                f"udpout:127.0.0.1:{port}", source_system=1, source_component=1
            )
        if signing_key is not None:
            # Sign what we send; accept only signed messages.
            self.link.setup_signing(signing_key, sign_outgoing=True, allow_unsigned_callback=None)
        self.arena = arena or Arena()
        self.strict = strict
        self.ready_after = ready_after
        self.tau = tau
        self.sensors = SENSORS if sensors is None else sensors
        self.sensors_for = sensors_for
        self.silent_after = silent_after
        self.realtime = realtime
        self.blocked = blocked
        self.mode = 0  # MANUAL
        self.armed = False
        self.modes = []  # (wall time, custom mode) on every change
        self.acks = []  # (command, result)
        self.ignored = 0  # setpoints outside GUIDED or disarmed
        self.cmd = (0.0, 0.0, 0.0)  # (vx, yaw rate, wall time) for realtime
        self.armed_at = None
        self.stream_period = 0.1
        self.visited = set() if trace else None
        self.r = radius
        rng = random.Random(seed)
        while True:
            x, y = rng.uniform(radius, self.arena.w - radius), rng.uniform(radius, self.arena.h - radius)
            if self.arena.clear(x, y, radius + 0.05):
                break
        self.x, self.y, self.th = x, y, rng.uniform(-math.pi, math.pi)
        self.v = 0.0
        self.t0 = time.monotonic()
        self.heartbeat_for = heartbeat_for
        self.garbage_every = garbage_every
        self.steps = 0
        self.contact_steps = 0
        self.setpoints = []  # (frame, type_mask, vx, vy, yaw_rate, target_system, target_component)
        self.companion_heartbeats = []  # (wall time, type, autopilot, component)
        self.commands = []  # (command, param1, param2)
        self.done = threading.Event()
        self.last_message = 0.0

    def ms(self):
        """The vehicle's clock: wall time, or in lockstep its simulated time."""
        if not self.realtime:
            return (self.steps * 100) & 0xFFFFFFFF
        return int((time.monotonic() - self.t0) * 1000) & 0xFFFFFFFF

    def step(self, v, w, dt=0.1):
        # The speed follows the setpoint with time constant tau.
        if self.tau > 0:
            v = v + (self.v - v) * math.exp(-dt / self.tau)
        th = self.th
        if abs(w) > 1e-9:
            nx = self.x + v / w * (math.sin(th + w * dt) - math.sin(th))
            ny = self.y - v / w * (math.cos(th + w * dt) - math.cos(th))
        else:
            nx, ny = self.x + v * dt * math.cos(th), self.y + v * dt * math.sin(th)
        self.th = math.atan2(math.sin(th + w * dt), math.cos(th + w * dt))
        self.steps += 1
        if self.blocked:
            self.v = 0.0  # held: the wheels turn, the rover does not move
        elif self.arena.clear(nx, ny, self.r):
            self.x, self.y, self.v = nx, ny, v
            if self.visited is not None:
                self.visited.add((int(self.x / 0.25), int(self.y / 0.25)))
        else:
            self.v = 0.0  # pushing into it: stuck, the wheels stall
            self.contact_steps += 1

    def cells(self):
        """Cells of 25 cm the rover has been in (with `trace`)."""
        return len(self.visited | {(int(self.x / 0.25), int(self.y / 0.25))})

    def send_sensors(self):
        m, t = self.link.mav, self.ms()
        if self.silent_after is not None and self.since_armed() >= self.silent_after:
            return  # frozen: nothing goes out (it still reads)
        vn, ve = self.v * math.cos(self.th), -self.v * math.sin(self.th)
        m.local_position_ned_send(t, self.x, -self.y, 0.0, vn, ve, 0.0)
        m.attitude_send(t, 0.0, 0.0, -self.th, 0.0, 0.0, 0.0)
        if self.sensors_for is not None and self.since_armed() >= self.sensors_for:
            return  # the rangefinders went silent
        for sid, orient, heading in self.sensors:
            a = self.th + math.radians(heading)
            ox, oy = self.x + self.r * math.cos(a), self.y + self.r * math.sin(a)
            d = min(
                self.arena.ray(ox, oy, math.cos(a + da), math.sin(a + da), 5.0)
                for da in (-0.26, 0.0, 0.26)
            )
            cm = int(round(min(max(d, 0.1), 5.0) * 100))
            m.distance_sensor_send(t, 10, 500, cm, mav.MAV_DISTANCE_SENSOR_ULTRASOUND, sid, orient, 255)

    def garbage(self):
        self.link.write(bytes(random.getrandbits(8) for _ in range(40)))
        hb = self.link.mav.heartbeat_encode(mav.MAV_TYPE_GROUND_ROVER, mav.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 15, 4)
        frame = bytearray(hb.pack(self.link.mav))
        frame[-1] ^= 0xFF  # a CRC failure
        self.link.write(bytes(frame))

    def heartbeat(self):
        now = time.monotonic()
        if self.heartbeat_for is not None and now - self.t0 >= self.heartbeat_for:
            return
        if self.silent_after is not None and self.since_armed() >= self.silent_after:
            return
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mav.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
        self.link.mav.heartbeat_send(
            mav.MAV_TYPE_GROUND_ROVER, mav.MAV_AUTOPILOT_ARDUPILOTMEGA, base, self.mode, mav.MAV_STATE_ACTIVE
        )

    def since_armed(self):
        """Seconds since the link took control (armed the vehicle; 0 before)."""
        return 0.0 if self.armed_at is None else time.monotonic() - self.armed_at

    def ack(self, command, result):
        self.acks.append((command, result))
        self.link.mav.command_ack_send(command, result)

    def on_command(self, msg):
        self.commands.append((msg.command, msg.param1, msg.param2))
        if msg.command == mav.MAV_CMD_DO_SET_MODE:
            if int(msg.param2) in (0, 1, 3, 4, 5, 10, 11, 12, 15):
                self.set_mode(int(msg.param2))
                self.ack(msg.command, mav.MAV_RESULT_ACCEPTED)
            else:
                self.ack(msg.command, mav.MAV_RESULT_FAILED)
        elif msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            if msg.param1 == 0:
                self.armed = False
                self.ack(msg.command, mav.MAV_RESULT_ACCEPTED)
                self.heartbeat()
            elif time.monotonic() - self.t0 < self.ready_after:
                self.ack(msg.command, mav.MAV_RESULT_FAILED)
                self.link.mav.statustext_send(mav.MAV_SEVERITY_CRITICAL, b"Arm: AHRS: not using configured AHRS type")
            else:
                self.armed = True
                if self.armed_at is None:
                    self.armed_at = time.monotonic()
                self.ack(msg.command, mav.MAV_RESULT_ACCEPTED)
                self.heartbeat()
        else:
            if msg.command == mav.MAV_CMD_SET_MESSAGE_INTERVAL and int(msg.param1) == 32 and msg.param2 > 0:
                self.stream_period = min(1.0, max(0.01, msg.param2 / 1e6))  # the streams' rate, as asked
            self.ack(msg.command, mav.MAV_RESULT_ACCEPTED)

    def set_mode(self, mode):
        if mode != self.mode:
            self.mode = mode
            self.modes.append((time.monotonic(), mode))
            self.heartbeat()

    def obeys(self):
        return not self.strict or (self.mode == 15 and self.armed)

    def run(self):
        last_hb = last_sensors = last_tick = 0.0
        heard = False
        while not self.done.is_set():
            now = time.monotonic()
            if now - last_hb >= (1.0 if heard else 0.2):
                last_hb = now
                self.heartbeat()
            if self.realtime:
                if not last_tick:
                    last_tick = now
                dt = now - last_tick
                if dt >= 0.02:
                    last_tick = now
                    v, w, t = self.cmd
                    if now - t > 3.0 or not self.obeys():
                        v = w = 0.0  # GUIDED's timeout: no setpoint for 3 s
                    self.step(v, w, dt)
                if now - last_sensors >= self.stream_period:
                    last_sensors = now
                    self.send_sensors()
            # Streamed while no setpoints come (discovery, a stopped link);
            # in lockstep every set follows a setpoint, so runs repeat exactly.
            elif now - last_sensors >= 0.5:
                last_sensors = now
                self.send_sensors()
            msg = self.link.recv_match(blocking=True, timeout=0.01 if self.realtime else 0.05)
            if msg is None:
                continue
            self.last_message = time.monotonic()
            if not heard:
                last_hb = 0.0  # a heartbeat at once to a link just heard (a TCP client just accepted)
            heard = True
            kind = msg.get_type()
            if kind == "HEARTBEAT" and msg.get_srcComponent() == 191:
                self.companion_heartbeats.append((time.monotonic(), msg.type, msg.autopilot, msg.get_srcComponent()))
            elif kind == "COMMAND_LONG":
                self.on_command(msg)
            elif kind == "SET_POSITION_TARGET_LOCAL_NED":
                self.setpoints.append(
                    (msg.coordinate_frame, msg.type_mask, msg.vx, msg.vy, msg.yaw_rate, msg.target_system, msg.target_component)
                )
                if not self.obeys():
                    self.ignored += 1
                    continue
                v = max(-1.0, min(1.0, msg.vx))
                if self.realtime:
                    self.cmd = (v, -msg.yaw_rate, time.monotonic())
                    continue
                self.step(v, -msg.yaw_rate)
                if self.garbage_every and self.steps % self.garbage_every == 0:
                    self.garbage()
                self.send_sensors()
                last_sensors = time.monotonic()

    def stop(self):
        # Let the last datagrams (the link's final stop) be read first.
        deadline = time.monotonic() + 2.0
        while time.monotonic() - self.last_message < 0.3 and time.monotonic() < deadline:
            time.sleep(0.05)
        self.done.set()
        self.join(timeout=2)
        self.link.close()
