"""Shared fixtures: the FMUs built by `cargo xtask fmu`, and the Rust CLI."""

import functools
import json
import os
import pathlib
import signal
import socket
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"
MODELS = [
    "OperantControllerKhepera",
    "OperantControllerPioneer",
    "OperantControllerEpuck",
    "OperantArenaKhepera",
    "OperantArenaPioneer",
    "OperantArenaEpuck",
]


@pytest.fixture(scope="session")
def dist():
    """dist/ with every FMU; built here unless the test command already did."""
    if not all((DIST / f"{m}.fmu").exists() for m in MODELS):
        subprocess.run(["cargo", "xtask", "fmu"], cwd=ROOT, check=True)
    return DIST


# cargo's environment: the test command's (CARGO_INCREMENTAL=0) unless set.
CARGO_ENV = {"CARGO_INCREMENTAL": "0", **os.environ}


@functools.cache
def _test_build():
    """`cargo test --workspace --no-run`: the build `cargo test` made (a no-op
    after it), so the binaries here have its features and no second copy of
    zenoh and its dependencies is built (`cargo build -p X` unifies features
    per package and would build one for each). Without incremental caches,
    as the test command builds (tests/run_all.sh): a pytest run after it
    would otherwise build the whole workspace again."""
    subprocess.run(["cargo", "test", "--workspace", "--no-run", "-q"], cwd=ROOT, check=True, env=CARGO_ENV)


def cargo_bin(package):
    """The debug binary of `package`, as `cargo test --workspace` builds it."""
    _test_build()
    exe = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "debug" / package
    if not exe.exists():
        # cargo test builds a package's binary only for its integration tests.
        subprocess.run(["cargo", "build", "-q", "-p", package], cwd=ROOT, check=True, env=CARGO_ENV)
    return exe


def cargo_example(name):
    """The debug build of example `name`, as `cargo test --workspace` builds
    every example."""
    _test_build()
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "debug" / "examples" / name


def zenoh_router(port):
    """A zenoh router (as zenohd or rmw_zenohd runs one) of eclipse-zenoh's
    Python binding, listening on loopback `port`; close it when done."""
    import zenoh

    c = zenoh.Config()
    c.insert_json5("mode", '"router"')
    c.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    c.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(c)


def free_port(kind=socket.SOCK_STREAM):
    """A loopback port free now (TCP by default, `socket.SOCK_DGRAM` for UDP)."""
    s = socket.socket(socket.AF_INET, kind)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.fixture(scope="session")
def operant_cli():
    """Run the `operant` CLI (the debug build `cargo test` already made; the
    model and simulator are optimised in it) and return its JSON on stdout."""
    exe = cargo_bin("operant")

    def run(*args):
        out = subprocess.run(
            [str(exe), *args, "--json", "-", "--out", str(ROOT / "target" / "pytest-out")],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        return json.loads(out.stdout)

    return run


def wait_listening(port, within=10.0):
    """Until something accepts TCP connections on loopback `port` (a router
    just started: its clients give up at once when it is not there yet)."""
    deadline = time.monotonic() + within
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return
        except OSError:
            assert time.monotonic() < deadline, f"nothing listening on {port} within {within} s"
            time.sleep(0.05)


def zenoh_spawner(procs, tmp_path, cwd=None):
    """`spawn(name, args)`: start `operant-zenoh ARGS` as `procs[name]`,
    its output in `tmp_path/NAME.log` (for the fleet tests; stop_all ends them)."""
    exe = str(cargo_bin("operant-zenoh"))

    def spawn(name, args):
        log = open(tmp_path / f"{name}.log", "w")
        procs[name] = subprocess.Popen([exe, *args], cwd=cwd, stderr=log, stdout=log)

    return spawn


def stop_all(procs):
    """SIGTERM every process still running (each saves or lets go of what
    it holds), then wait for each, killing one that takes over 15 s."""
    for p in procs.values():
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in procs.values():
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
