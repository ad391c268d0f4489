"""Hosts of a test's own in Linux network namespaces: one namespace per
host, each with one veth link to a bridge in a switch namespace of its own,
so nothing touches the machine's own network. Needs root and iproute2."""

import os
import subprocess

SUBNET = "10.77.0"


def unavailable():
    """Why namespaces cannot be made here, or None."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"opprobe{os.getpid()}"
    r = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if r.returncode != 0:
        return f"ip netns add failed: {r.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], check=True)
    return None


def ip(*args):
    subprocess.run(["ip", *args], check=True, capture_output=True)


class Net:
    """`hosts` (name -> last octet of 10.77.0.X) on one switch."""

    def __init__(self, hosts):
        self.prefix = f"op{os.getpid()}"
        self.switch = f"{self.prefix}sw"
        self.addr = {h: f"{SUBNET}.{n}" for h, n in hosts.items()}
        self.made = []
        try:
            self._make()
        except BaseException:
            self.close()
            raise

    def ns(self, host):
        return f"{self.prefix}{host}"

    def _add(self, name):
        ip("netns", "add", name)
        self.made.append(name)
        ip("-n", name, "link", "set", "dev", "lo", "up")

    def _make(self):
        self._add(self.switch)
        ip("-n", self.switch, "link", "add", "br0", "type", "bridge")
        ip("-n", self.switch, "link", "set", "dev", "br0", "up")
        for h, a in self.addr.items():
            ns = self.ns(h)
            self._add(ns)
            port = self.port(h)
            ip("link", "add", "eth0", "netns", ns, "type", "veth", "peer", "name", port, "netns", self.switch)
            ip("-n", self.switch, "link", "set", "dev", port, "master", "br0")
            ip("-n", self.switch, "link", "set", "dev", port, "up")
            ip("-n", ns, "addr", "add", f"{a}/24", "dev", "eth0")
            ip("-n", ns, "link", "set", "dev", "eth0", "up")

    def port(self, host):
        """The switch's end of `host`'s link."""
        return f"p-{host}"

    def popen(self, host, argv, **kw):
        """`argv` on `host` (ip netns exec execs it: the pid is argv's)."""
        return subprocess.Popen(["ip", "netns", "exec", self.ns(host), *argv], **kw)

    def link(self, host, up):
        """Pull (or put back) `host`'s cable at the switch."""
        ip("-n", self.switch, "link", "set", "dev", self.port(host), "up" if up else "down")

    def close(self):
        for name in reversed(self.made):
            subprocess.run(["ip", "netns", "del", name], capture_output=True)
        self.made = []
