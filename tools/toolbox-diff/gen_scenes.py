#!/usr/bin/env python3
"""Random scenes of the reference cases' kinds (scene-format.md, version 1), for the
original toolbox to run (run_cases.m) and the golden test to compare with.

    python3 gen_scenes.py OUT_DIR COUNT [SEED]

A quarter of the scenes have a random custom DH hand (2 to 4 fingers of 1 to 4 joints).
Hands, limits and the Santello synergies come from the workspace's hand tables
(`$SYNGRASP_HANDS`, default `../shared/hands` beside the checkout: the toolbox's
constructors as JSON; this tool runs where the toolbox does, outside `make test`). Each
scene: one of the six built-in hands, a posture uniform within its limits, identity,
Santello or a random synergy matrix, 1 to 6 contacts on fingertips and links (mostly hard
finger; soft and complete ones too), the default or an explicit object centre, scalar or
matrix stiffness, sometimes explicit normals, a wrist pose and a dzr.
"""
import json
import math
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
HANDS = os.environ.get("SYNGRASP_HANDS", os.path.join(HERE, "..", "..", "..", "shared", "hands"))
MODELS = ["paradigmatic", "three_fingered", "human24", "dlr_hit2", "modular", "underactuated1"]


def spd(rng, n, scale):
    a = [[rng.gauss(0, 1) for _ in range(n)] for _ in range(n)]
    m = [[sum(a[i][k] * a[j][k] for k in range(n)) / n for j in range(n)] for i in range(n)]
    for i in range(n):
        m[i][i] += 0.5
    return [[scale * x for x in row] for row in m]


def rotation(rng):
    q = [rng.gauss(0, 1) for _ in range(4)]
    n = math.sqrt(sum(x * x for x in q))
    w, x, y, z = (v / n for v in q)
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def custom_hand(rng):
    """A random DH hand: 2 to 4 fingers of 1 to 4 joints, bases around a palm."""
    fingers = []
    for f in range(rng.randint(2, 4)):
        dh = []
        for _ in range(rng.randint(1, 4)):
            alpha = rng.choice([0.0, 0.0, math.pi / 2, -math.pi / 2, round(rng.uniform(-1.5, 1.5), 3)])
            dh.append([alpha, round(rng.uniform(10, 50), 2), 0, round(rng.choice([0, 0, rng.uniform(-10, 10)]), 2)])
        r = rotation(rng)
        t = [round(rng.uniform(-40, 40), 2) for _ in range(3)]
        base = [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0, 0, 0, 1]]
        fingers.append({"dh": dh, "base": base, "n_joints": len(dh)})
    return fingers


def scene(rng, hands, santello):
    if rng.random() < 0.25:
        fingers = custom_hand(rng)
        model = "custom"
        h = {"joint_limits": [[0, math.pi / 2]] * sum(f["n_joints"] for f in fingers), "fingers": fingers}
        hand = {"name": "random_dh", "fingers": [{"dh": f["dh"], "base": f["base"]} for f in fingers]}
    else:
        model = rng.choice(MODELS)
        h = hands[model]
        hand = {"model": model}
    q = [rng.uniform(*sorted(lim)) for lim in h["joint_limits"]]
    nq = len(q)
    s = {"version": 1, "hand": hand}
    if rng.random() < 0.2:
        r = rotation(rng)
        t = [rng.uniform(-50, 50) for _ in range(3)]
        s["pose"] = [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0, 0, 0, 1]]
    s["q"] = q
    u = rng.random()
    nz = nq
    if model == "paradigmatic" and u < 0.3:
        if rng.random() < 0.5:
            s["synergies"] = "santello"
            nz = len(santello["S"][0])
        else:
            k = rng.randint(2, 8)
            s["synergies"] = [row[:k] for row in santello["S"]]
            nz = k
    elif u < 0.45:
        k = rng.randint(2, nq)
        s["synergies"] = [[rng.gauss(0, 1) for _ in range(k)] for _ in range(nq)]
        nz = k
    else:
        s["synergies"] = "identity"
    fingers = h["fingers"]
    nc = rng.randint(1, 6)
    contacts, seen = [], set()
    for _ in range(nc * 3):
        if len(contacts) == nc:
            break
        f = rng.randrange(len(fingers))
        t = rng.choices(["hard_finger", "soft_finger", "complete"], [0.85, 0.1, 0.05])[0]
        if rng.random() < 0.6:
            key = (f, "tip")
            c = {"finger": f, "tip": True, "type": t}
        else:
            link = rng.randrange(fingers[f]["n_joints"])
            alpha = round(rng.uniform(0, 1), 3)
            key = (f, link, alpha)
            c = {"finger": f, "link": link, "alpha": alpha, "type": t}
        if key in seen:
            continue
        seen.add(key)
        contacts.append(c)
    s["contacts"] = contacts
    obj = {"normals": None}
    if rng.random() < 0.25:
        base = [row[3] for row in fingers[0]["base"][:3]]
        obj["center"] = [round(b + rng.uniform(-40, 80), 3) for b in base]
        if rng.random() < 0.4:
            # Explicit normals (any length: the toolbox normalises them).
            obj["normals"] = [[round(rng.gauss(0, 1), 3) for _ in range(3)] for _ in contacts]
    s["object"] = obj
    nl = sum({"hard_finger": 3, "soft_finger": 4, "complete": 6}[c["type"]] for c in contacts)
    if rng.random() < 0.15 and all(c["type"] == "hard_finger" for c in contacts):
        stiff = {"contact": spd(rng, nl, 10.0), "joint": spd(rng, nq, 5.0), "synergy": spd(rng, nz, 2.0)}
    else:
        stiff = {
            "contact": rng.choice([1, 10, 100, 0.5]),
            "joint": rng.choice([1, 5, 20]),
            "synergy": rng.choice([1, 3]),
        }
    s["stiffness"] = stiff
    s["load"] = [0, 0, 0, 0, 0, 0]
    if rng.random() < 0.5:
        s["dzr"] = [round(rng.uniform(-1, 1), 3) for _ in range(nz)]
    return s


def main():
    out, count = sys.argv[1], int(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    rng = random.Random(seed)
    hands = {m: json.load(open(os.path.join(HANDS, m + ".json"))) for m in MODELS}
    santello = json.load(open(os.path.join(HANDS, "santello_synergies.json")))
    os.makedirs(out, exist_ok=True)
    for i in range(count):
        s = scene(rng, hands, santello)
        with open(os.path.join(out, f"R{seed}_{i:04d}.json"), "w") as fh:
            json.dump(s, fh)


if __name__ == "__main__":
    main()
