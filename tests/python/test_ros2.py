"""ros2-link against independent ROS 2-over-zenoh peers, no ROS installed:
zenoh-ros2-sdk (publishers and subscribers in rmw_zenoh's format) and
rosbags (per-distribution typestores: CDR and RIHS01 hashes), through a
zenoh router of eclipse-zenoh's Python binding; the GID against Python's
xxhash. Then zenoh-bridge-ros2dds' key mapping, and Range topics of
Humble and Jazzy."""

import json
import math
import struct
import subprocess
import time

import pytest
import xxhash
import zenoh
from rosbags.typesys import Stores, get_typestore

from conftest import ROOT, cargo_bin, free_port, zenoh_router

MSG_DIR = ROOT / "crates" / "ros2_link" / "msg"
JAZZY = get_typestore(Stores.ROS2_JAZZY)
HUMBLE = get_typestore(Stores.ROS2_HUMBLE)
TWIST = "geometry_msgs/msg/Twist"
TWIST_HASH = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"


@pytest.fixture(scope="module")
def exe():
    return cargo_bin("ros2-link")


@pytest.fixture
def router():
    """A zenoh router (rmw_zenohd's part) on a free loopback port."""
    port = free_port()
    s = zenoh_router(port)
    yield port
    s.close()


def peer(port):
    c = zenoh.Config()
    c.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    c.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(c)


def link(exe, port, *args):
    return subprocess.Popen(
        [str(exe), "--connect", f"tcp/127.0.0.1:{port}", "--listen", "tcp/127.0.0.1:0", *args],
        stderr=subprocess.PIPE,
        text=True,
    )


class Tap:
    """Raw samples on a key expression: key, payload, attachment, arrival."""

    def __init__(self, session, key):
        self.samples = []
        self.sub = session.declare_subscriber(key, self.take)

    def take(self, s):
        a = s.attachment
        self.samples.append(
            (str(s.key_expr), bytes(s.payload.to_bytes()), None if a is None else bytes(a.to_bytes()), time.time_ns())
        )


def scan_msg(store, stamp_ns, near_left):
    """A 360-ray LaserScan: 3 m all round, 0.3 m on the left when `near_left`."""
    LaserScan = store.types["sensor_msgs/msg/LaserScan"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    import numpy as np

    ranges = np.full(360, 3.0, dtype=np.float32)
    if near_left:
        ranges[240:300] = 0.3  # +60 to +120 degrees
    return LaserScan(
        header=Header(stamp=Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id="laser"),
        angle_min=-math.pi,
        angle_max=math.pi,
        angle_increment=2 * math.pi / 360,
        time_increment=0.0,
        scan_time=0.05,
        range_min=0.05,
        range_max=8.0,
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def odom_msg(store, stamp_ns):
    """Odometry at the origin, heading along x, standing still."""
    import numpy as np

    T = store.types
    v3 = T["geometry_msgs/msg/Vector3"]
    return T["nav_msgs/msg/Odometry"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id="odom"),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0), orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)),
            covariance=np.zeros(36, dtype=np.float64),
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=v3(x=0.0, y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=0.0)),
            covariance=np.zeros(36, dtype=np.float64),
        ),
    )


def test_hashes_and_keys_match_rosbags_for_every_distribution(exe):
    for distro, store in [("iron", Stores.ROS2_IRON), ("jazzy", Stores.ROS2_JAZZY), ("kilted", Stores.ROS2_KILTED)]:
        out = json.loads(subprocess.run([str(exe), "keys", "--ros-distro", distro], check=True, capture_output=True).stdout)
        ts = get_typestore(store)
        assert len(out) == 5
        for ty, v in out.items():
            assert v["hash"] == ts.hash_rihs01(ty), (distro, ty)
            pkg, _, name = ty.split("/")
            assert v["key"].endswith(f"/{pkg}::msg::dds_::{name}_/{v['hash']}"), v
    assert out[TWIST]["hash"] == TWIST_HASH
    assert out["sensor_msgs/msg/LaserScan"]["hash"] == get_typestore(Stores.ROS2_KILTED).hash_rihs01("sensor_msgs/msg/LaserScan")
    out = json.loads(subprocess.run([str(exe), "keys", "--ros-distro", "humble", "--domain-id", "3"], check=True, capture_output=True).stdout)
    assert out[TWIST]["key"] == "3/cmd_vel/geometry_msgs::msg::dds_::Twist_/TypeHashNotSupported"
    # Range gained `variance` after Humble: its hash moved.
    assert get_typestore(Stores.ROS2_HUMBLE).hash_rihs01("sensor_msgs/msg/Range") != out["sensor_msgs/msg/Range"]["hash"]


def test_a_python_robot_on_rmw_zenoh_keys_drives_with_the_link(exe, router):
    """zenoh-ros2-sdk publishes LaserScan and Odometry (with attachments and
    tokens) and subscribes to cmd_vel; the link steers for a goal by that
    odometry; every Twist decodes in the sdk and in rosbags, on the expected
    key, with rmw_zenoh's attachment; the graph shows the link's node."""
    from zenoh_ros2_sdk import ROS2Publisher, ROS2Subscriber, get_registry, get_topic_names_and_types

    # The sdk looks for .msg files here before trying git (no network here).
    get_registry(str(MSG_DIR))
    port = router
    scan_pub = ROS2Publisher("/scan", "sensor_msgs/msg/LaserScan", node_name="py_robot", router_port=port)
    odom_pub = ROS2Publisher("/odom", "nav_msgs/msg/Odometry", node_name="py_robot", router_port=port)
    assert scan_pub.type_hash == JAZZY.hash_rihs01("sensor_msgs/msg/LaserScan")
    decoded = []
    sub = ROS2Subscriber("/cmd_vel", TWIST, callback=decoded.append, node_name="py_robot", router_port=port)
    assert sub.type_hash == TWIST_HASH
    s = peer(port)
    tap = Tap(s, "0/cmd_vel/**")
    t0 = time.time_ns()
    # Goal 0,1 m: to the robot's left (odometry: at the origin, heading 0).
    p = link(exe, port, "--odom", "odom", "--steps", "40", "goal", "0,1")
    tokens, topics = [], []
    k = 0
    while p.poll() is None and time.time_ns() - t0 < 30e9:
        now = time.time_ns()
        o = odom_msg(JAZZY, now)
        odom_pub.publish(header=o.header, child_frame_id=o.child_frame_id, pose=o.pose, twist=o.twist)
        m = scan_msg(JAZZY, now, near_left=False)
        scan_pub.publish(**{f: getattr(m, f) for f in ("header", "angle_min", "angle_max", "angle_increment", "time_increment", "scan_time", "range_min", "range_max", "ranges", "intensities")})
        k += 1
        if k == 20:
            tokens = [str(r.ok.key_expr) for r in s.liveliness().get("@ros2_lv/0/**", timeout=2.0) if r.ok]
            topics = get_topic_names_and_types(router_port=port)
        time.sleep(0.05)
    _, err = p.communicate(timeout=10)
    t1 = time.time_ns()
    assert p.returncode == 0, err
    assert "0 malformed" in err, err
    time.sleep(0.3)
    # Keys, payloads, attachments.
    assert len(tap.samples) >= 40, len(tap.samples)
    keys = {k for k, *_ in tap.samples}
    assert keys == {f"0/cmd_vel/geometry_msgs::msg::dds_::Twist_/{TWIST_HASH}"}
    twists = [JAZZY.deserialize_cdr(b, TWIST) for _, b, _, _ in tap.samples]
    assert all(len(b) == 52 and b[:4] == b"\x00\x01\x00\x00" for _, b, _, _ in tap.samples)
    last = twists[-1]
    assert (last.linear.x, last.angular.z) == (0.0, 0.0), "a zero Twist last"
    turning = [t.angular.z for t in twists if t.angular.z != 0.0]
    assert turning and sum(w > 0 for w in turning) > 0.8 * len(turning), "the goal is to the left"
    assert len(decoded) >= len(twists) - 1
    assert [(d.linear.x, d.angular.z) for d in decoded[-5:]] == [(t.linear.x, t.angular.z) for t in twists[-5:]]
    seqs, gids = [], set()
    for _, _, a, arrived in tap.samples:
        assert a is not None and len(a) == 33 and a[16] == 0x10
        seq, ts = struct.unpack_from("<qq", a)
        assert t0 - 1e9 <= ts <= arrived <= t1, "source timestamps are now"
        seqs.append(seq)
        gids.add(a[17:])
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "sequence numbers increase by one"
    assert len(gids) == 1, "one publisher GID"
    # The graph: the node, its publisher (GID = XXH3-128 of the token, as
    # rmw_zenoh derives it) and its subscriptions.
    nn = [t for t in tokens if t.split("/")[5] == "NN" and t.endswith("/operant")]
    mp = [t for t in tokens if "/MP/" in t and "/%cmd_vel/geometry_msgs::msg::dds_::Twist_/" + TWIST_HASH in t]
    ms = [t for t in tokens if "/MS/" in t and "/operant/" in t]
    assert len(nn) == 1 and len(mp) == 1, tokens
    assert {t.split("/")[9] for t in ms} >= {"%scan", "%odom"}, tokens
    h = xxhash.xxh3_128_intdigest(mp[0].encode())
    assert struct.pack("<QQ", h & (2**64 - 1), h >> 64) == gids.pop(), "GID = XXH3-128 of the MP token"
    assert ("/cmd_vel", [TWIST]) in topics, topics
    for x in (scan_pub, odom_pub, sub):
        x.close()
    s.close()


def test_the_bridge_mapping_speaks_bare_topic_keys_without_attachments(exe, router):
    """zenoh-bridge-ros2dds: `<namespace>/<topic>`, plain CDR, no attachment,
    no graph tokens; the scan is rosbags' CDR, the Twists decode in rosbags."""
    s = peer(router)
    tap = Tap(s, "bot/cmd_vel")
    tokens = Tap(s, "@ros2_lv/**")
    pub = s.declare_publisher("bot/scan")
    p = link(exe, router, "--mapping", "bridge", "--bridge-namespace", "bot", "--steps", "20", "wander")
    t0 = time.time()
    while p.poll() is None and time.time() - t0 < 30:
        pub.put(bytes(JAZZY.serialize_cdr(scan_msg(JAZZY, time.time_ns(), near_left=True), "sensor_msgs/msg/LaserScan")))
        time.sleep(0.05)
    _, err = p.communicate(timeout=10)
    assert p.returncode == 0, err
    time.sleep(0.3)
    assert len(tap.samples) >= 20
    assert all(a is None for _, _, a, _ in tap.samples), "no attachment in the bridge mapping"
    twists = [JAZZY.deserialize_cdr(b, TWIST) for _, b, _, _ in tap.samples]
    assert (twists[-1].linear.x, twists[-1].angular.z) == (0.0, 0.0)
    assert any(t.linear.x > 0 for t in twists), "it drove"
    assert tokens.samples == [], "no rmw_zenoh graph tokens"
    s.close()


def range_msg(store, d, with_variance):
    Range = store.types["sensor_msgs/msg/Range"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    kw = dict(header=Header(stamp=Time(sec=1, nanosec=0), frame_id="ir"), radiation_type=1, field_of_view=0.3, min_range=0.02, max_range=0.8, range=d)
    if with_variance:
        kw["variance"] = 0.0
    return store.serialize_cdr(Range(**kw), "sensor_msgs/msg/Range")


def att(seq):
    return struct.pack("<qq", seq, time.time_ns()) + b"\x10" + bytes(range(16))


@pytest.mark.parametrize("distro,store,variance", [("humble", HUMBLE, False), ("jazzy", JAZZY, True)])
def test_range_topics_in_each_distribution_and_a_mismatch_is_a_clear_error(exe, router, distro, store, variance):
    s = peer(router)
    h = "TypeHashNotSupported" if distro == "humble" else store.hash_rihs01("sensor_msgs/msg/Range")
    pubs = [s.declare_publisher(f"0/ir{i}/sensor_msgs::msg::dds_::Range_/{h}") for i in range(2)]

    def drive(*args):
        p = link(exe, router, "--range", "ir0", "--range", "ir1", "--sensor-timeout", "1", "--steps", "10", *args, "wander")
        t0, seq = time.time(), 0
        while p.poll() is None and time.time() - t0 < 20:
            seq += 1
            for i, pub in enumerate(pubs):
                pub.put(bytes(range_msg(store, 0.2 + 0.3 * i, variance)), attachment=att(seq))
            time.sleep(0.05)
        _, err = p.communicate(timeout=10)
        return p.returncode, err

    code, err = drive("--ros-distro", distro)
    assert code == 0, err
    assert "0 malformed" in err, err
    # The other distribution's layout: every message refused and named.
    code, err = drive("--ros-distro", "jazzy" if distro == "humble" else "humble")
    assert code == 1, err
    assert "sensor loss" in err and "malformed" in err and "/ir0" in err, err
    s.close()
