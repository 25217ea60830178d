"""The machine a bench run measures on: CPU, memory, OS, the versions of eomgen and its peers,
the C compiler and its flags, the git commit and the load average (the report's header).
"""

from __future__ import annotations

import os
import platform
import re
import subprocess
import time
from pathlib import Path

from benchmarks import ctiming
from benchmarks.config import ROOT, Json


def _read(path: str) -> str:
    try:
        return Path(path).read_text()
    except OSError:
        return ""


def environment() -> Json:
    from importlib import metadata

    cpu = None
    for line in _read("/proc/cpuinfo").splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    mem = re.search(r"^MemTotal:\s+(\d+) kB", _read("/proc/meminfo"), re.M)
    os_name = re.search(r'^PRETTY_NAME="?([^"\n]*)"?', _read("/etc/os-release"), re.M)
    versions: Json = {"python": platform.python_version()}
    for dist in ("sympy", "symengine", "numpy", "scipy", "pydy", "casadi", "Cython", "jinja2"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    try:
        import eomgen

        versions["eomgen"] = eomgen.__version__
    except Exception:
        versions["eomgen"] = None
    cc = ctiming.DEFAULT_CC
    try:
        first = subprocess.run([cc, "--version"], capture_output=True, text=True, check=False)
        cc_version = first.stdout.splitlines()[0] if first.stdout else None
    except OSError:
        cc_version = None
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
        ).stdout.strip()
        dirty = bool(
            subprocess.run(
                ["git", "status", "--porcelain", "--", "eomgen", "templates"],
                capture_output=True,
                text=True,
                cwd=ROOT,
            ).stdout.strip()
        )
    except OSError:
        commit, dirty = "", False
    return {
        "date": time.strftime("%Y-%m-%d %H:%M:%S %z"),
        "cpu": cpu or platform.processor() or None,
        "cores": os.cpu_count(),
        "memory_gib": int(mem.group(1)) / 2**20 if mem else None,
        "os": os_name.group(1) if os_name else platform.system(),
        "kernel": platform.release(),
        "machine": platform.machine(),
        "versions": versions,
        "cc": cc,
        "cc_version": cc_version,
        "cflags": [*ctiming.DEFAULT_CFLAGS, "-lm"],
        "git_commit": commit,
        "git_dirty_sources": dirty,
        "loadavg_start": os.getloadavg(),
    }
