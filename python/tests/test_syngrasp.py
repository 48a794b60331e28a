"""The Python package: results equal the command-line tool's, errors name the field,
matrices are numpy arrays, batch keeps order, and the GIL is released during the work."""

import glob
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import syngrasp
from conftest import SYNGRASP_CLI, plain, scenes, tips


def cli(*args, stdin=None):
    out = subprocess.run([SYNGRASP_CLI, *args], input=stdin, capture_output=True, text=True, check=True)
    return out.stdout


def test_analyze_equals_the_cli_report_and_gives_matrices_as_arrays():
    scene = tips("paradigmatic", 5)
    r = syngrasp.analyze(scene)
    assert plain(r) == json.loads(cli("analyze", "-", stdin=json.dumps(scene)))
    assert isinstance(r["G"], np.ndarray) and r["G"].shape == (6, 15) and r["G"].dtype == np.float64
    assert r["J"].shape == (15, 20)
    assert r["G"].flags.writeable
    assert isinstance(r["q"], list) and r["nq"] == 20


REFERENCE_CASES = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "..", "..", "tests", "reference", "cases", "*.json")))


@pytest.mark.parametrize("path", REFERENCE_CASES, ids=lambda p: os.path.basename(p)[:-5])
def test_analyze_equals_the_cli_report_on_every_reference_case(path):
    # Soft and complete contacts, rank-deficient grasps (None entries), custom hands: the
    # typed report goes straight into Python objects and must equal the CLI's JSON.
    with open(path) as f:
        scene = json.load(f)["scene"]
    assert plain(syngrasp.analyze(scene)) == json.loads(cli("analyze", "-", stdin=json.dumps(scene)))


def test_analyze_takes_json_text_and_numpy_input():
    scene = tips("paradigmatic", 3, q=np.linspace(-0.2, 0.4, 20))
    from_dict = syngrasp.analyze(scene)
    as_list = dict(scene, q=scene["q"].tolist())
    from_text = syngrasp.analyze(json.dumps(as_list))
    assert plain(from_dict) == plain(from_text)
    assert from_dict["q"] == pytest.approx(scene["q"].tolist())


@pytest.mark.parametrize(
    "scene, field",
    [
        ({"version": 1, "hand": {"model": "paradigmatic"}, "q": [0.0, 1.0]}, "q"),
        ({"version": 1, "hand": {"model": "paradigmatic"}, "contacts": [{"finger": 9, "tip": True}]}, "contacts[0]"),
        ({"version": 1, "hnad": {}}, "hnad"),
        ({"version": 1, "hand": {"model": "paradigmatic"}, "q": [float("nan")] * 20}, "q[0]"),
    ],
)
def test_errors_are_scene_errors_naming_the_field(scene, field):
    with pytest.raises(syngrasp.SceneError) as e:
        syngrasp.analyze(scene)
    assert isinstance(e.value, ValueError)
    assert e.value.field.startswith(field), e.value.field
    assert str(e.value).startswith(e.value.field)


def test_bad_json_text_is_a_scene_error_without_field():
    with pytest.raises(syngrasp.SceneError) as e:
        syngrasp.analyze("{not json")
    assert e.value.field is None and "JSON" in str(e.value)


def test_plan_and_close_equal_the_cli():
    scene = tips("three_fingered", 0)
    scene["object"] = {"shape": "sphere", "center": [0, 0, -60], "size": 60}
    text = json.dumps(scene)
    p = syngrasp.plan(scene, pregrasps=3, seed=4, quality="mev")
    assert plain(p) == json.loads(cli("plan", "-", "--pregrasps", "3", "--seed", "4", "--quality", "mev", stdin=text))
    c = syngrasp.close(scene, step=0.05)
    assert plain(c) == json.loads(cli("close", "-", "--step", "0.05", stdin=text))
    assert syngrasp.analyze(plain(c))["nc"] == len(c["contacts"]) > 0
    with pytest.raises(syngrasp.SceneError) as e:
        syngrasp.plan(scene, quality="best")
    assert e.value.field == "quality"
    with pytest.raises(syngrasp.SceneError) as e:
        syngrasp.close(tips("three_fingered", 0))
    assert e.value.field == "object"


def test_batch_yields_records_in_order_equal_to_the_cli_batch():
    items = scenes(24)
    items[5] = {"id": "bad", "scene": {"version": 1, "hand": {"model": "paradigmatic"}, "q": [1]}}
    items[9] = json.dumps({"id": "text", "scene": items[9]})
    lines = "".join((i if isinstance(i, str) else json.dumps(i)) + "\n" for i in items)
    expected = [json.loads(l) for l in cli("batch", "--jobs", "2", stdin=lines).splitlines()]
    got = [plain(r) for r in syngrasp.batch(iter(items), jobs=2, window=5)]
    assert got == expected
    assert [r["id"] for r in got][:10] == [1, 2, 3, 4, 5, "bad", 7, 8, 9, "text"]
    assert got[5]["error"]["field"] == "scene.q" and got[5]["error"]["line"] == 6


def test_batch_keys_and_unconvertible_items():
    items = [tips("paradigmatic", 5), {"version": 1, "hand": {"model": "paradigmatic"}, "q": {1, 2}}]
    out = list(syngrasp.batch(items, keys=["nq", "quality.gii"]))
    assert set(out[0]["report"]) == {"nq", "quality"} and set(out[0]["report"]["quality"]) == {"gii"}
    assert out[1]["id"] == 2 and out[1]["error"]["field"] == "q"
    assert list(syngrasp.batch(items[:1], keys="nq")) == [{"id": 1, "report": {"nq": 20}}]
    with pytest.raises(syngrasp.SceneError):
        syngrasp.batch(items, keys="")


def test_analyze_keys_equal_the_cli_batch_keys_and_add_the_exact_epsilons():
    scene = tips("paradigmatic", 5)
    keys = "nq,quality.gii,G,wrench_space.epsilon_linf_exact,wrench_space.epsilon_l1"
    got = syngrasp.analyze(scene, keys=keys)
    want = json.loads(cli("batch", "--keys", keys, stdin=json.dumps(scene) + "\n"))["report"]
    assert plain(got) == want
    assert isinstance(got["G"], np.ndarray) and got["G"].shape == (6, 15)
    exact = got["wrench_space"]["epsilon_linf_exact"]
    assert exact["method"] == "SupportSearch" and exact["value"] > got["wrench_space"]["epsilon_l1"]
    assert syngrasp.analyze(scene, keys=["nq"]) == {"nq": 20}
    assert plain(syngrasp.analyze(scene, keys=None)) == plain(syngrasp.analyze(scene))
    with pytest.raises(syngrasp.SceneError):
        syngrasp.analyze(scene, keys="")


def test_batch_reads_a_generator_lazily():
    pulled = []

    def gen():
        for i in range(10_000):
            pulled.append(i)
            yield tips("paradigmatic", 2)

    it = syngrasp.batch(gen(), keys="nq", jobs=1, window=4)
    first = [next(it) for _ in range(3)]
    assert [r["id"] for r in first] == [1, 2, 3]
    assert len(pulled) == 4, "one window read, not the whole input"


def test_the_gil_is_released_during_the_analysis():
    scene = tips("paradigmatic", 5)
    syngrasp.analyze(scene)
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        t0 = time.perf_counter()
        for _ in range(20):
            syngrasp.analyze(scene)
        t1 = time.perf_counter()
    finally:
        stop.set()
        t.join()
    during = [x for x in ticks if t0 <= x <= t1]
    # The ticker ran while the analyses did: with the GIL held it could only tick between
    # calls (at most about one tick per call).
    assert len(during) > 40, f"{len(during)} ticks during 20 analyses"
