"""The e-puck's two doors to the controller, as a new user would open them:
the controller FMU (fmpy) and the zenoh service (eclipse-zenoh), each trained
with section 5's protocol run behind the door (the robot only feeds its
sensors and the contact flag, and obeys the wheel commands)."""

import json
import time

import zenoh

from arena import BODY, PERIOD
from fmu_util import Slave, names

EPUCK_CTL = "OperantControllerEpuck.fmu"
COLLISIONS = 60  # training collisions before the controller drives alone
DONE = 3  # training_phase: training over, the controller drives (get-free on contact)


class FmuBrain:
    """The controller FMU: `train` on with `training.collisions` = 60, so the
    protocol ends by itself and the FMU then wanders with the get-free
    manoeuvre on contact."""

    def __init__(self, dist, name, seed, train=True, params=None):
        start = {"training.seed": seed, "training.collisions": COLLISIONS, **(params or {})}
        self.s = Slave(dist / EPUCK_CTL, name=name, start=start).init()
        self.prox = names("proximity", 8)
        self.s.set("train", train)

    def __call__(self, readings, contact):
        self.s.set_reals(self.prox, readings)
        self.s.set("collision", contact)
        self.s.step(PERIOD)
        left, right = self.s.get_reals(["wheel_left", "wheel_right"])
        return left, right

    def trained(self):
        return self.s.get("training_phase") == DONE

    def training_collisions(self):
        return self.s.get("training_collisions")

    def learning(self, on):
        self.s.set("learning", on)

    def close(self):
        self.s.close()


def layout_decl():
    """The e-puck's own layout and wheels, declared in its first frame."""
    full = max(r[1] for r in BODY["range"]["table"])
    return {
        "layout": {"proximity": [{"polarity": "proximity", "full_scale": full}] * 8, "light": []},
        "wheels": {
            "base": BODY["wheel_base"],
            "cruise_speed": BODY["cruise_speed"],
            "max_speed": BODY["max_wheel_speed"],
        },
    }


def train_request(seed, rear):
    """Section 5's protocol as the service runs it, with the FMU's settings."""
    return {"period": PERIOD, "config": {"collisions": COLLISIONS, "seed": seed, "rear": rear, "turn_speed": 2.0}}


class ZenohBrain:
    """One robot on the zenoh service: frames on `operant/<id>/sense`,
    commands matched by `seq` on `operant/<id>/cmd`."""

    def __init__(self, port, robot, seed, train=True, rear=(3, 4)):
        conf = zenoh.Config()
        conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.z = zenoh.open(conf)
        self.robot = robot
        self.sub = self.z.declare_subscriber(f"operant/{robot}/cmd")
        self.pub = self.z.declare_publisher(f"operant/{robot}/sense", encoding=zenoh.Encoding.APPLICATION_JSON)
        self.seq = 0
        self.train = train_request(seed, list(rear)) if train else None
        self.phase = None
        self.collisions = 0

    def __call__(self, readings, contact):
        self.seq += 1
        frame = {"seq": self.seq, "time": self.seq * PERIOD, "proximity": readings, "collision": contact}
        if self.seq == 1:
            frame["layout"] = layout_decl()
        if self.train is not None:
            frame["train"] = self.train
        self.pub.put(json.dumps(frame))
        deadline = time.time() + 5.0
        while time.time() < deadline:
            sample = self.sub.try_recv()
            if sample is None:
                time.sleep(0.0002)
                continue
            cmd = json.loads(sample.payload.to_bytes())
            if "error" in cmd:
                raise AssertionError(cmd)
            if cmd.get("seq") == self.seq:
                t = cmd.get("training") or {}
                self.phase = t.get("phase")
                self.collisions = t.get("training_collisions", self.collisions)
                return cmd["wheel_left"], cmd["wheel_right"]
        raise AssertionError(f"no command for seq {self.seq}")

    def trained(self):
        return self.phase == "done"

    def training_collisions(self):
        return self.collisions

    def learning(self, on):
        op = "learn_on" if on else "learn_off"
        for r in self.z.get(f"operant/{self.robot}/control?op={op}", timeout=5.0):
            if r.ok is None:
                raise AssertionError(r.err.payload.to_bytes())
            return
        raise AssertionError("no reply from control")

    def close(self):
        self.z.close()
