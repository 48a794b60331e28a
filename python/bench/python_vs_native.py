"""Per-report time of syngrasp.analyze from Python against the native batch on one core.

Usage: python python/bench/python_vs_native.py [N] (the CLI at $SYNGRASP_CLI or
target/release/syngrasp). Both figures are CPU seconds per report (process time, so a
busy machine slows them less than wall time), medians of 5 rounds of N reports of the
default scene (paradigmatic hand, five fingertip contacts, wrench space included).
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import syngrasp

N = int(sys.argv[1]) if len(sys.argv) > 1 else 200
CLI = os.environ.get("SYNGRASP_CLI", "target/release/syngrasp")
SCENE = {"version": 1, "hand": {"model": "paradigmatic"}, "contacts": [{"finger": f, "tip": True} for f in range(5)]}


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def native_round(path):
    t0 = children_cpu()
    subprocess.run([CLI, "batch", path, "--jobs", "1"], stdout=subprocess.DEVNULL, check=True)
    return (children_cpu() - t0) / N


def python_round(arg):
    t0 = time.process_time()
    for _ in range(N):
        syngrasp.analyze(arg)
    return (time.process_time() - t0) / N


with tempfile.NamedTemporaryFile("w", suffix=".jsonl", delete=False) as f:
    f.write((json.dumps(SCENE) + "\n") * N)
    path = f.name
syngrasp.analyze(SCENE)
native = statistics.median(native_round(path) for _ in range(5))
py_dict = statistics.median(python_round(SCENE) for _ in range(5))
py_text = statistics.median(python_round(json.dumps(SCENE)) for _ in range(5))
os.unlink(path)
print(json.dumps({
    "reports": N,
    "native_batch_ms": round(native * 1e3, 3),
    "python_analyze_dict_ms": round(py_dict * 1e3, 3),
    "python_analyze_text_ms": round(py_text * 1e3, 3),
    "python_over_native": round(py_dict / native, 3),
}))
