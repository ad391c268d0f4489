"""A flood of new robot ids against operant-zenoh (issue #20): 12,000 ids
send one frame each, then new ids send one frame each and the time to their
error replies is printed (the first is queued behind the whole flood).

    .venv/bin/python benches/zenoh_flood/flood.py target/release/operant-zenoh [serve options...]

Run it once as is and once with `--max-robots 3` (the baseline: every
frame refused, nothing made)."""

import json
import pathlib
import subprocess
import sys
import time

import zenoh

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests" / "python"))
from conftest import free_port  # noqa: E402

exe, extra = sys.argv[1], sys.argv[2:]
port = free_port()
p = subprocess.Popen([exe, "--listen", f"tcp/127.0.0.1:{port}", "serve", "--forget-after", "3", "--save-every", "0", *extra])
time.sleep(0.5)
c = zenoh.Config()
c.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
c.insert_json5("scouting/multicast/enabled", "false")
s = zenoh.open(c)
frame = json.dumps({"seq": 1, "time": 0.0, "proximity": [0.0] * 8, "light": [480.0] * 8})
probes = [s.declare_subscriber(f"operant/probe{j}/error") for j in range(8)]
time.sleep(0.3)
t0 = time.perf_counter()
for i in range(12_000):
    s.put(f"operant/flood{i:05d}/sense", frame, encoding=zenoh.Encoding.APPLICATION_JSON)
print(f"flood sent in {time.perf_counter() - t0:.3f} s")
for j, sub in enumerate(probes):
    t = time.perf_counter()
    s.put(f"operant/probe{j}/sense", frame, encoding=zenoh.Encoding.APPLICATION_JSON)
    r = None
    while r is None and time.perf_counter() - t < 5:
        r = sub.try_recv()
        if r is None:
            time.sleep(0.0005)
    late = "none in 5 s" if r is None else f"{(time.perf_counter() - t) * 1e3:.1f} ms"
    print(f"probe {j} at {t - t0:.3f} s: refused after {late}", flush=True)
    time.sleep(0.05)
s.close()
p.terminate()
p.wait()
