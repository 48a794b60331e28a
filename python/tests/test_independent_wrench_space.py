"""The wrench space against an independent convex-hull code: Qhull (scipy.spatial).

The engine's hull, its epsilon search and its L-infinity search are its own code; Qhull is
not. From each report's contacts (points and inward normals), object centre, friction,
cone edges and torque scale, the primitive wrenches are built here from the model the
README and `analysis::wrench_space` document (cone edges `n + mu (cos t_j t1 + sin t_j t2)`,
`t_j = 2 pi j / k`, `t1` the unit projection on the tangent plane of the world axis least
aligned with `n`, first of x, y, z on ties, `t2 = n x t1`; wrench `(f, (c - o) x f / rho)`),
and Qhull's hull of them gives the volume of the L1 grasp wrench space, force closure and
the L1 epsilon (the smallest facet offset); the hull of the Minkowski sum of
`conv({0} U contact's edges)` gives the L-infinity epsilon. Scenes: the six built-in hands
at random postures within their limits, 2 to 6 hard-finger contacts on random links and
tips, the default object centre (the contacts' centroid) or one 30-150 mm from it.
"""

import numpy as np
import pytest

import syngrasp

scipy_spatial = pytest.importorskip("scipy.spatial")

HANDS = ["paradigmatic", "human24", "three_fingered", "dlr_hit2", "modular", "underactuated1"]
RTOL = 1e-9


def random_scene(rng, hand):
    info = syngrasp.analyze({"version": 1, "hand": {"model": hand}})["hand"]
    limits = np.clip(np.array(info["limits"], dtype=float), -np.pi, np.pi)
    # Some tables give a joint's limits high first.
    q = rng.uniform(limits.min(axis=1), limits.max(axis=1)).round(6).tolist()
    fingers = info["fingers"]
    contacts = []
    for _ in range(int(rng.integers(2, 7))):
        f = int(rng.integers(len(fingers)))
        if rng.random() < 0.4:
            contacts.append({"finger": f, "tip": True})
        else:
            link = int(rng.integers(fingers[f]["n_joints"]))
            contacts.append({"finger": f, "link": link, "alpha": round(float(rng.uniform(0.2, 1.0)), 4)})
    scene = {"version": 1, "hand": {"model": hand}, "q": q, "contacts": contacts}
    if rng.random() < 0.4:
        # An explicit centre away from the contacts' centroid: the inward normals all lean
        # one way, and many such grasps are not force closure.
        centroid = np.asarray(syngrasp.analyze(scene)["object_center"], dtype=float)
        offset = rng.normal(size=3)
        offset *= rng.uniform(30.0, 150.0) / np.linalg.norm(offset)
        scene["object"] = {"center": (centroid + offset).round(4).tolist()}
    return scene


def tangent_basis(n):
    axis = int(np.argmin(np.abs(n)))  # argmin returns the first of equal values
    e = np.zeros(3)
    e[axis] = 1.0
    t1 = e - n * (n @ e)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def primitive_wrenches(report):
    ws = report["wrench_space"]
    mu, k, rho = ws["mu"], ws["cone_edges"], ws["torque_scale"]
    center = np.asarray(report["object_center"], dtype=float)
    per_contact = []
    for c in report["contacts"]:
        n = np.asarray(c["normal"], dtype=float)
        n /= np.linalg.norm(n)
        t1, t2 = tangent_basis(n)
        r = np.asarray(c["point"], dtype=float) - center
        edges = []
        for j in range(k):
            th = 2.0 * np.pi * j / k
            f = n + mu * (np.cos(th) * t1 + np.sin(th) * t2)
            edges.append(np.concatenate([f, np.cross(r, f) / rho]))
        per_contact.append(np.array(edges))
    return per_contact


def qhull_depth_and_volume(points):
    """(smallest facet offset, volume) of the hull, or None when the points are flat."""
    centred = points - points.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    if s[-1] <= 1e-9 * s[0]:
        return None
    hull = scipy_spatial.ConvexHull(points)
    # equations: unit outward normal a and b with a.x + b = 0 on the facet, <= 0 inside.
    return float(np.min(-hull.equations[:, -1])), float(hull.volume)


def minkowski_points(per_contact):
    sets = [np.vstack([np.zeros(6), edges]) for edges in per_contact]
    points = sets[0]
    for s in sets[1:]:
        points = (points[:, None, :] + s[None, :, :]).reshape(-1, 6)
    return points


def test_volume_force_closure_and_epsilons_agree_with_qhull():
    rng = np.random.default_rng(20261218)
    scenes = [random_scene(rng, HANDS[i % len(HANDS)]) for i in range(80)]
    keys = "contacts,object_center,wrench_space"
    records = list(syngrasp.batch(scenes, keys=keys + ",wrench_space.epsilon_linf_exact"))
    compared = {"volume": 0, "force_closure": 0, "not_force_closure": 0, "linf": 0}
    for scene, record in zip(scenes, records):
        assert "report" in record, record
        report = record["report"]
        ws = report["wrench_space"]
        if ws is None:
            continue
        per_contact = primitive_wrenches(report)
        points = np.vstack(per_contact)
        # The torque scale: the largest contact distance from the centre (no solid here).
        centre = np.asarray(report["object_center"], dtype=float)
        far = max(np.linalg.norm(np.asarray(c["point"], dtype=float) - centre) for c in report["contacts"])
        assert ws["torque_scale_source"] == "max_contact_distance"
        assert abs(ws["torque_scale"] - far) <= 1e-12 * far
        found = qhull_depth_and_volume(points)
        if found is None:
            assert ws["affine_dim"] < 6 and not ws["force_closure"], scene
            continue
        depth, volume = found
        assert ws["affine_dim"] == 6, scene
        assert abs(ws["volume_l1"] - volume) <= RTOL * volume, (scene, ws["volume_l1"], volume)
        compared["volume"] += 1
        scale = np.max(np.abs(points))
        if abs(depth) <= 1e-7 * scale:
            continue  # at the force-closure boundary the decision is the tolerance's
        assert ws["force_closure"] == (depth > 0), (scene, depth)
        if not ws["force_closure"]:
            assert ws["epsilon_l1"] == 0.0
            compared["not_force_closure"] += 1
            continue
        assert abs(ws["epsilon_l1"] - depth) <= RTOL * depth, (scene, ws["epsilon_l1"], depth)
        compared["force_closure"] += 1
        # The L-infinity epsilon, where the Minkowski sum is small enough for Qhull here.
        if len(per_contact) <= 3:
            linf, _ = qhull_depth_and_volume(minkowski_points(per_contact))
            exact = ws["epsilon_linf_exact"]
            assert exact["value"] is not None, scene
            assert abs(exact["value"] - linf) <= RTOL * linf, (scene, exact, linf)
            bracket = ws["epsilon_linf"]
            assert bracket["lower"] * (1 - RTOL) <= linf <= bracket["upper"] * (1 + RTOL), (scene, bracket, linf)
            if bracket["value"] is not None:
                assert abs(bracket["value"] - linf) <= RTOL * linf
            compared["linf"] += 1
    assert compared["volume"] >= 40, compared
    assert compared["force_closure"] >= 15 and compared["not_force_closure"] >= 5, compared
    assert compared["linf"] >= 5, compared
