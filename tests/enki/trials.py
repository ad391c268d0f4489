"""One Enki trial per call, importable by the worker processes the tests
spread seeds over (spawned, so no zenoh session or Enki world is shared
across a fork)."""

import multiprocessing

import arena
from doors import FmuBrain, ZenohBrain

STEPS = 500
TRAIN_GUARD = 60_000  # control periods: a trial that has not trained by then fails
COLLISIONS = 60
WORKERS = 2  # the CI machine's cores


def start(seed):
    """The evaluation start of trial `seed` (not its training start)."""
    return 1000 * seed + 60


def brain(door, where, seed, train=True):
    """The door's brain for `seed`: `where` is dist/ (fmu) or the service's port (zenoh)."""
    if door == "fmu":
        return FmuBrain(where, f"{'fmu' if train else 'untrained'}{seed}", seed, train=train)
    return ZenohBrain(where, f"epuck{seed}", seed, train=train)


def train(b, seed):
    """Run the door's protocol in an arena from `seed`'s start until it says
    training is over; the count of control periods it took."""
    a = arena.Arena(seed)
    for step in range(TRAIN_GUARD):
        if b.trained():
            return step
        readings, contact = a.sense()
        left, right = b(readings, contact)
        a.drive(left, right)
    raise AssertionError(f"seed {seed}: not trained after {TRAIN_GUARD} periods ({b.training_collisions()} collisions)")


def trained(args):
    """Train and wander one brain: (contacts, cells, Braitenberg contacts,
    Braitenberg cells, path, Braitenberg path)."""
    door, where, seed = args
    b = brain(door, where, seed)
    try:
        train(b, seed)
        assert b.training_collisions() == COLLISIONS, b.training_collisions()
        b.learning(False)
        contacts, cells, path = arena.run(start(seed), b, STEPS)
    finally:
        b.close()
    b_contacts, b_cells, b_path = arena.run(start(seed), lambda r, c: arena.braitenberg(r), STEPS)
    return contacts, cells, b_contacts, b_cells, path, b_path


def untrained(args):
    """Contact steps of an untrained FMU controller with no get-free manoeuvre,
    evaluated as the trained one is (learning off): with learning on it
    would learn from its first collisions as it went."""
    door, where, seed = args
    b = brain(door, where, seed, train=False)
    try:
        b.learning(False)
        return arena.run(start(seed), b, STEPS)[0]
    finally:
        b.close()


def braitenberg(seed):
    """(contacts, cells, path) of the hand-wired avoider from `seed`'s start."""
    return arena.run(start(seed), lambda r, c: arena.braitenberg(r), STEPS)


def spread(fn, args):
    """`fn` over `args` in WORKERS spawned processes, results in order."""
    with multiprocessing.get_context("spawn").Pool(WORKERS) as pool:
        return pool.map(fn, args)
