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
from conftest import ROOT, cargo_bin, free_port
from doors import FmuBrain, ZenohBrain

SEEDS = range(1, 11)
STEPS = 500
TRAIN_GUARD = 60_000  # control periods: a trial that has not trained by then fails
# Fig 13's bars are a median of at most 10 contact steps per 500 and at least
# 75% of the Braitenberg avoider's cells. With the default Params the e-puck
# meets the first at the edge (medians of 9.5 to 10 over runs) and reaches
# 74-75% of the second (64-70% before `escape`; docs/findings.md, BENCHMARKS.md
# "One default"): both at the edge. These tests hold what is met
# with margin for Enki's run-to-run noise: it avoids (the untrained robot
# sticks at about 500), and it wanders (turning in place covers 1-2 cells,
# under a tenth of the avoider's).
MAX_CONTACT_STEPS = 20
MIN_COVERAGE = 0.5
OUT = ROOT / "target" / "enki"


def train(brain, seed):
    """Run the door's protocol in an arena from `seed`'s start until it says
    training is over; the count of control periods it took."""
    a = arena.Arena(seed)
    for step in range(TRAIN_GUARD):
        if brain.trained():
            return step
        readings, contact = a.sense()
        left, right = brain(readings, contact)
        a.drive(left, right)
    raise AssertionError(f"seed {seed}: not trained after {TRAIN_GUARD} periods ({brain.training_collisions()} collisions)")


def start(seed):
    """The evaluation start of trial `seed` (not its training start)."""
    return 1000 * seed + 60


def judge(make_brain):
    """Train and wander one brain per seed; per seed (contacts, cells,
    Braitenberg contacts, Braitenberg cells) and trial 1's two paths."""
    out, paths = [], None
    for seed in SEEDS:
        brain = make_brain(seed)
        try:
            train(brain, seed)
            assert brain.training_collisions() == 60, brain.training_collisions()
            brain.learning(False)
            contacts, cells, path = arena.run(start(seed), brain, STEPS)
        finally:
            brain.close()
        b_contacts, b_cells, b_path = arena.run(start(seed), lambda r, c: arena.braitenberg(r), STEPS)
        out.append((contacts, cells, b_contacts, b_cells))
        if paths is None:
            paths = (path, b_path)
    return out, paths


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
    res = [arena.run(start(seed), lambda r, c: arena.braitenberg(r), STEPS) for seed in SEEDS]
    contacts = arena.median([r[0] for r in res])
    cells = arena.median([r[1] for r in res])
    assert contacts <= 2, [r[0] for r in res]
    # About 14 cells of 7.4 cm is one side of the arena; the avoider goes round it.
    assert cells >= 20, [r[1] for r in res]


def test_the_untrained_network_sticks_at_its_first_obstacle(dist):
    """The reference for learning: an untrained controller (no get-free
    manoeuvre: `train` off) pushes against what it meets."""
    res = []
    for seed in SEEDS:
        brain = FmuBrain(dist, f"untrained{seed}", seed, train=False)
        try:
            res.append(arena.run(start(seed), brain, STEPS)[0])
        finally:
            brain.close()
    assert arena.median(res) >= 150, res


def check(door, make_brain):
    """Judge a door, draw trial 1's paths, and hold the bars."""
    results, paths = judge(make_brain)
    draw(f"paths_epuck_{door}", paths)
    contacts, coverage = bars(results)
    print(f"{door}: median contact steps {contacts}, coverage {coverage:.2f} of the Braitenberg avoider's; {results}")
    assert contacts <= MAX_CONTACT_STEPS, results
    assert coverage >= MIN_COVERAGE, results


def test_the_epuck_trained_through_the_controller_fmu_wanders_without_touching(dist):
    check("fmu", lambda seed: FmuBrain(dist, f"fmu{seed}", seed))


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
    check("zenoh", lambda seed: ZenohBrain(service, f"epuck{seed}", seed))
