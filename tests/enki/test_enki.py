"""Avoid and wander on a simulator we did not write: an e-puck in Enki
(Debian's python3-enki2), trained with section 5's protocol behind two doors
(the controller FMU through fmpy, the zenoh service through eclipse-zenoh),
then left to wander for 500 steps (learning off) from new starts.

Judged as a degenerate robot cannot game it: contact steps AND cells of one
body diameter visited, beside a hand-wired Braitenberg avoider from the same
starts. Enki's sensor noise is not repeatable from run to run even with a
fixed seed, so every bar is a median over `SEEDS`, never one run."""

import subprocess
import time

import pytest

import arena
import trials
from conftest import ROOT, cargo_bin, free_port

SEEDS = range(1, 21)  # Fig 13's 20 trials, seeds 1-20 (issue 18)
# Fig 13's bars (issue 18): a median of at most 10 contact steps per 500 and
# at least 75% of the Braitenberg avoider's cells. With the default Params
# (A learned from collisions, `a_adapt`) the e-puck's medians over runs of 20
# seeds were 1-1.5 contact steps and 0.79-0.94 of the avoider's cells through
# the FMU, 1 and 1.01 through zenoh (docs/findings.md): the bars are held as
# they are. The untrained robot sticks at about 500; turning in place covers
# 1-2 cells, under a tenth of the avoider's.
MAX_CONTACT_STEPS = 10
MIN_COVERAGE = 0.75
OUT = ROOT / "target" / "enki"


def judge(door, where):
    """Train and wander one brain per seed, two at a time; per seed
    (contacts, cells, Braitenberg contacts, Braitenberg cells) and trial 1's
    two paths."""
    res = trials.spread(trials.trained, [(door, where, seed) for seed in SEEDS])
    return [r[:4] for r in res], (res[0][4], res[0][5])


def bars(results):
    contacts = arena.median([r[0] for r in results])
    coverage = arena.median([r[1] / max(r[3], 1) for r in results])
    return contacts, coverage


def draw(name, paths):
    """Trial 1's wander and the Braitenberg avoider's from the same start, as SVG."""
    OUT.mkdir(parents=True, exist_ok=True)
    s = 6.0  # px per cm
    w, h = arena.WIDTH_CM * s, arena.HEIGHT_CM * s
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h + 30}" viewBox="0 0 {w} {h + 30}">']
    parts.append(f'<rect x="0" y="0" width="{w}" height="{h}" fill="white" stroke="black" stroke-width="3"/>')
    for x0, y0, x1, y1 in arena.BOXES:
        parts.append(f'<rect x="{x0 * s}" y="{h - y1 * s}" width="{(x1 - x0) * s}" height="{(y1 - y0) * s}" fill="#555"/>')
    for path, colour, label, dy in ((paths[0], "#1f77b4", "trained e-puck (60 collisions)", 18), (paths[1], "#d62728", "Braitenberg avoider", 28)):
        pts = " ".join(f"{x * s:.1f},{h - y * s:.1f}" for x, y in path)
        parts.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2"/>')
        parts.append(f'<text x="6" y="{h + dy}" font-family="sans-serif" font-size="11" fill="{colour}">{label}</text>')
    x, y = paths[0][0]
    parts.append(f'<circle cx="{x * s}" cy="{h - y * s}" r="5" fill="none" stroke="black"/>')
    parts.append("</svg>")
    (OUT / f"{name}.svg").write_text("\n".join(parts))


def test_the_braitenberg_baseline_is_near_collision_free_and_covers_the_arena():
    res = trials.spread(trials.braitenberg, list(SEEDS))
    contacts = arena.median([r[0] for r in res])
    cells = arena.median([r[1] for r in res])
    assert contacts <= 2, [r[0] for r in res]
    # About 14 cells of 7.4 cm is one side of the arena; the avoider goes round it.
    assert cells >= 20, [r[1] for r in res]


def test_the_untrained_network_sticks_at_its_first_obstacle(dist):
    """The reference for learning: an untrained controller (no get-free
    manoeuvre: `train` off) pushes against what it meets."""
    res = trials.spread(trials.untrained, [("fmu", dist, seed) for seed in SEEDS])
    assert arena.median(res) >= 150, res


def check(door, where):
    """Judge a door, draw trial 1's paths, and hold the bars."""
    results, paths = judge(door, where)
    draw(f"paths_epuck_{door}", paths)
    contacts, coverage = bars(results)
    print(f"{door}: median contact steps {contacts}, coverage {coverage:.2f} of the Braitenberg avoider's; {results}")
    assert contacts <= MAX_CONTACT_STEPS, results
    assert coverage >= MIN_COVERAGE, results


def test_the_epuck_trained_through_the_controller_fmu_wanders_without_touching(dist):
    check("fmu", dist)


@pytest.fixture
def service(tmp_path):
    port = free_port()
    p = subprocess.Popen(
        [str(cargo_bin("operant-zenoh")), "--listen", f"tcp/127.0.0.1:{port}", "serve", "--state-dir", str(tmp_path)],
        stderr=subprocess.PIPE,
    )
    time.sleep(0.5)
    yield port
    p.terminate()
    p.wait(timeout=10)


def test_the_epuck_trained_through_the_zenoh_service_wanders_without_touching(service):
    check("zenoh", service)
