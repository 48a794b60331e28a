"""Distributed: syngrasp.analyze mapped over 2,000 scenes with dask.bag on a local cluster
of two single-threaded worker processes gives the single-process batch's reports.

On a real cluster only the client line changes: Client("tcp://SCHEDULER:8786") (every
worker with the syngrasp wheel installed); see README, "Python"."""

import hashlib
import json

import pytest

import syngrasp
from conftest import plain, scenes

dask = pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")


def digest(report):
    """A report's canonical JSON text, hashed: every key and number compared, little sent."""
    text = json.dumps(plain(report), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def analyze_digest(scene):
    r = syngrasp.analyze(scene)
    return {"digest": digest(r), "nq": r["nq"], "gii": r["quality"]["gii"]}


def test_dask_bag_on_a_local_cluster_equals_the_batch_output():
    import dask.bag as db
    from distributed import Client, LocalCluster

    items = scenes(2000, seed=7)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            bag = db.from_sequence(items, npartitions=20)
            got = bag.map(analyze_digest).compute()
    expected = []
    for rec in syngrasp.batch(items):
        r = rec["report"]
        expected.append({"digest": digest(r), "nq": r["nq"], "gii": r["quality"]["gii"]})
    assert len(got) == len(expected) == 2000
    assert got == expected
    # The scenes differ, so equal digests are not a constant.
    assert len({g["digest"] for g in got}) > 1000
