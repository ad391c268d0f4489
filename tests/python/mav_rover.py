"""A kinematic rover with range sensors in an arena, speaking MAVLink through
pymavlink as an ArduPilot Rover would: the independent vehicle the
mavlink-link tests drive. Lockstep: each SET_POSITION_TARGET_LOCAL_NED moves
the rover one 100 ms period, then LOCAL_POSITION_NED, ATTITUDE and one
DISTANCE_SENSOR per rangefinder go out; with no setpoint for 0.5 s of wall
time they are streamed every 0.5 s, as a vehicle does.

The arena frame is x, y with theta counter-clockwise; MAVLink's is NED:
north = x, east = -y, yaw = -theta."""

import math
import os
import random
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


class Rover(threading.Thread):
    """The vehicle, on udpout to the link's udpin."""

    def __init__(self, port, seed, radius=0.22, heartbeat_for=None, garbage_every=None, signing_key=None):
        super().__init__(daemon=True)
        self.link = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=1, source_component=1
        )
        if signing_key is not None:
            # Sign what we send; accept only signed messages.
            self.link.setup_signing(signing_key, sign_outgoing=True, allow_unsigned_callback=None)
        self.arena = Arena()
        self.r = radius
        rng = random.Random(seed)
        while True:
            x, y = rng.uniform(radius, 6 - radius), rng.uniform(radius, 6 - radius)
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
        return int((time.monotonic() - self.t0) * 1000) & 0xFFFFFFFF

    def step(self, v, w, dt=0.1):
        th = self.th
        if abs(w) > 1e-9:
            nx = self.x + v / w * (math.sin(th + w * dt) - math.sin(th))
            ny = self.y - v / w * (math.cos(th + w * dt) - math.cos(th))
        else:
            nx, ny = self.x + v * dt * math.cos(th), self.y + v * dt * math.sin(th)
        self.th = math.atan2(math.sin(th + w * dt), math.cos(th + w * dt))
        self.steps += 1
        if self.arena.clear(nx, ny, self.r):
            self.x, self.y, self.v = nx, ny, v
        else:
            self.v = 0.0  # pushing into it: stuck, the wheels stall
            self.contact_steps += 1

    def send_sensors(self):
        m, t = self.link.mav, self.ms()
        vn, ve = self.v * math.cos(self.th), -self.v * math.sin(self.th)
        m.local_position_ned_send(t, self.x, -self.y, 0.0, vn, ve, 0.0)
        m.attitude_send(t, 0.0, 0.0, -self.th, 0.0, 0.0, 0.0)
        for sid, orient, heading in SENSORS:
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

    def run(self):
        last_hb = last_sensors = 0.0
        heard = False
        while not self.done.is_set():
            now = time.monotonic()
            beating = self.heartbeat_for is None or now - self.t0 < self.heartbeat_for
            if beating and now - last_hb >= (1.0 if heard else 0.2):
                last_hb = now
                self.link.mav.heartbeat_send(
                    mav.MAV_TYPE_GROUND_ROVER, mav.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 15, mav.MAV_STATE_ACTIVE
                )
            # Streamed while no setpoints come (discovery, a stopped link);
            # in lockstep every set follows a setpoint, so runs repeat exactly.
            if now - last_sensors >= 0.5:
                last_sensors = now
                self.send_sensors()
            msg = self.link.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            heard = True
            self.last_message = time.monotonic()
            kind = msg.get_type()
            if kind == "HEARTBEAT" and msg.get_srcComponent() == 191:
                self.companion_heartbeats.append((time.monotonic(), msg.type, msg.autopilot, msg.get_srcComponent()))
            elif kind == "COMMAND_LONG":
                self.commands.append((msg.command, msg.param1, msg.param2))
            elif kind == "SET_POSITION_TARGET_LOCAL_NED":
                self.setpoints.append(
                    (msg.coordinate_frame, msg.type_mask, msg.vx, msg.vy, msg.yaw_rate, msg.target_system, msg.target_component)
                )
                self.step(max(-1.0, min(1.0, msg.vx)), -msg.yaw_rate)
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
