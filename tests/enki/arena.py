"""The Enki test bed: an arena of our own making in Enki (Debian's
python3-enki2), an e-puck in it, and the measures every door is judged by.

The arena is `scenarios/epuck_boxes.toml` (read here, so the simulator and
Enki share one description): a 100 x 100 cm walled square and 9 static boxes.
Boxes, not cylinders: Enki pushes a small robot through a static cylinder in
one step, and a touching robot can read nothing on one. Contact comes from the
geometry (the robot's disc within `CONTACT_CM` of a box or a wall), not from a
distance reading. Enki works in cm and cm/s; the doors speak m and m/s.
"""

import math
import pathlib
import random
import tomllib

import pyenki

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = tomllib.loads((ROOT / "scenarios" / "epuck_boxes.toml").read_text())
BODY = tomllib.loads((ROOT / "bodies" / "epuck.toml").read_text())
WIDTH_CM = SCENARIO["width"] * 100.0
HEIGHT_CM = SCENARIO["height"] * 100.0
# (x0, y0, x1, y1) of each box, cm.
BOXES = [
    (
        min(p[0] for p in b["points"]) * 100.0,
        min(p[1] for p in b["points"]) * 100.0,
        max(p[0] for p in b["points"]) * 100.0,
        max(p[1] for p in b["points"]) * 100.0,
    )
    for b in SCENARIO["polygon"]
]
RADIUS_CM = 3.7  # Enki's e-puck
CONTACT_CM = 0.15  # gap at which the disc counts as touching
PERIOD = BODY["dt"]  # s, the control period (10 Hz)
SUBSTEPS = 5  # Enki's physics steps per control period
HEADINGS = [p["heading_deg"] for p in BODY["proximity"]]
FULL_SCALE = max(r[1] for r in BODY["range"]["table"])
CRUISE = BODY["cruise_speed"]  # m/s
CELL_CM = 2.0 * RADIUS_CM  # the coverage cell: one body diameter
# The avoider's cross gain, hand-tuned for Enki's e-puck (whose IR reads a
# twentieth of full scale 3 cm from a wall): see test_enki.py.
BRAITENBERG_GAIN = 8.0


def box_distance(x, y, box):
    """Distance from (x, y) to the box's boundary region (0 inside), cm."""
    x0, y0, x1, y1 = box
    dx = max(x0 - x, 0.0, x - x1)
    dy = max(y0 - y, 0.0, y - y1)
    return math.hypot(dx, dy)


def clearance(x, y):
    """Distance from (x, y) to the nearest box or wall, cm."""
    walls = min(x, y, WIDTH_CM - x, HEIGHT_CM - y)
    return min([walls] + [box_distance(x, y, b) for b in BOXES])


class Arena:
    """One Enki world with one e-puck at a start drawn from `seed`."""

    def __init__(self, seed, robot="epuck"):
        self.world = pyenki.World(WIDTH_CM, HEIGHT_CM, pyenki.Color(0.9, 0.9, 0.9))
        self.world.setRandomSeed(seed)
        for x0, y0, x1, y1 in BOXES:
            b = pyenki.RectangularObject(x1 - x0, y1 - y0, 5.0, -1, pyenki.Color(0.2, 0.2, 0.2))
            b.pos = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
            self.world.addObject(b)
        self.robot = pyenki.EPuck() if robot == "epuck" else pyenki.Thymio2()
        rng = random.Random(seed)
        for _ in range(10_000):
            x = rng.uniform(RADIUS_CM, WIDTH_CM - RADIUS_CM)
            y = rng.uniform(RADIUS_CM, HEIGHT_CM - RADIUS_CM)
            if clearance(x, y) > RADIUS_CM + 3.0:
                break
        self.robot.pos = (x, y)
        self.robot.angle = rng.uniform(-math.pi, math.pi)
        self.world.addObject(self.robot)
        self.cells = set()

    def sense(self):
        """(8 raw IR readings, contact) now."""
        x, y = self.robot.pos
        return list(self.robot.proximitySensorValues), clearance(x, y) <= RADIUS_CM + CONTACT_CM

    def drive(self, left, right):
        """Wheel speeds in m/s for one control period; the cell reached is counted."""
        self.robot.leftSpeed = left * 100.0
        self.robot.rightSpeed = right * 100.0
        for _ in range(SUBSTEPS):
            self.world.step(PERIOD / SUBSTEPS, 1)
        x, y = self.robot.pos
        self.cells.add((math.floor(x / CELL_CM), math.floor(y / CELL_CM)))


def braitenberg(readings, gain=BRAITENBERG_GAIN, cruise=CRUISE):
    """The hand-wired avoider, as `operant_sim::braitenberg::wheels` with its
    cross gain (2 there) as a parameter: each wheel slows with the readings on
    the opposite side (m/s)."""
    left = right = 0.0
    for r, h in zip(readings, HEADINGS):
        p = min(max(r / FULL_SCALE, 0.0), 1.0)
        w = max(1.0 - abs(h) / 180.0, 0.0)
        if h > 0:
            left += w * p
        elif h < 0:
            right += w * p
        else:
            left += 0.5 * w * p
    return (
        cruise * (1.0 + gain * (left - right)),
        cruise * (1.0 + gain * (right - left) - 0.75 * gain * min(left, right)),
    )


def run(seed, pilot, steps=500):
    """`steps` control periods from `seed`'s start with `pilot(readings,
    contact) -> (left, right)`: (contact steps, cells visited, path)."""
    a = Arena(seed)
    contacts, path = 0, []
    for _ in range(steps):
        readings, contact = a.sense()
        left, right = pilot(readings, contact)
        a.drive(left, right)
        contacts += a.sense()[1]
        path.append(tuple(a.robot.pos))
    return contacts, len(a.cells), path


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])
