import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SYNGRASP_CLI = os.environ.get("SYNGRASP_CLI", os.path.join(ROOT, "target", "release", "syngrasp"))


def tips(hand, fingers, q=None):
    s = {"version": 1, "hand": {"model": hand}, "contacts": [{"finger": f, "tip": True} for f in range(fingers)]}
    if q is not None:
        s["q"] = q
    return s


def scenes(n, seed=1):
    """Reference-like scenes: built-in hands at varied postures with fingertip contacts."""
    rng = np.random.default_rng(seed)
    hands = [("paradigmatic", 20, 5), ("three_fingered", None, 3), ("paradigmatic", 20, 3)]
    out = []
    for i in range(n):
        hand, nq, nc = hands[i % len(hands)]
        q = None if nq is None else rng.uniform(-0.1, 0.6, nq).round(6).tolist()
        out.append(tips(hand, nc, q))
    return out


def plain(v):
    """Results with numpy arrays turned back into lists (as the JSON of the CLI)."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v
