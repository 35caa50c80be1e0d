"""swarmsearch.run and swarmsearch.batch against the command line, and their errors."""

import csv
import json
import sys
import types
import threading
import time

import numpy as np
import pytest

import swarmsearch


def test_run_matches_the_cli_run(cli, tmp_path):
    out = tmp_path / "p7"
    cli("run", "paper", "--seed", 7, "--out", out, "--no-report")
    want = json.loads((out / "summary.json").read_text())
    got = swarmsearch.run("paper", seed=7)
    for key in ["captured", "steps", "coverage", "tpm_search_rate", "landed", "lost", "seed"]:
        assert got[key] == want[key], key
    with open(out / "tracks.csv") as f:
        rows = list(csv.DictReader(f))
    t = got["tracks"]
    assert len(rows) == len(t["k"])
    assert [float(r["x"]) for r in rows] == t["x"].tolist()
    assert [r["mode"] for r in rows] == t["mode"].tolist()
    with open(out / "steps.csv") as f:
        steps = list(csv.DictReader(f))
    assert [float(r["coverage"]) for r in steps] == got["series"]["coverage"].tolist()
    assert got["events"]["captures"]["k"].size == want["captured"]


def test_method_planner_and_sets_reach_the_scenario():
    a = swarmsearch.run("small", method="uniform+random", seed=3, set={"uavs.count": 2})
    assert (a["method"], a["prior"], a["planner"], a["uavs"], a["seed"]) == (
        "uniform+random", "uniform", "random", 2, 3)
    b = swarmsearch.run("small", method="uniform", planner="random", seed=3,
                        set=["uavs.count=2"])
    assert b["tracks"]["x"].tolist() == a["tracks"]["x"].tolist()
    assert b["planned_share"] > 0.5


def test_a_scenario_from_a_dict_is_the_same_as_its_file(tmp_path):
    d = {
        "name": "tiny",
        "seed": 4,
        "max_steps": 400,
        "map": {"width": 120, "height": 100},
        "uavs": {"count": 3, "resource": 500.0},
        "sensing": {"r_uav": 10.0},
        "world": {"generated": {"targets": 3, "obstacles": 2, "target_radius": [5.0, 10.0],
                                "obstacle_radius": [5.0, 8.0]}},
    }
    a = swarmsearch.run(d)
    ron = tmp_path / "tiny.ron"
    ron.write_text(
        '(name: "tiny", seed: 4, max_steps: 400, map: (width: 120, height: 100),'
        " uavs: (count: 3, resource: 500.0), sensing: (r_uav: 10.0),"
        " world: generated(targets: 3, obstacles: 2, target_radius: (5.0, 10.0),"
        " obstacle_radius: (5.0, 8.0)))"
    )
    b = swarmsearch.run(ron)
    assert a["tracks"]["x"].tolist() == b["tracks"]["x"].tolist()
    assert a["uavs"] == 3 and a["targets"] == 3


@pytest.mark.parametrize(
    "args",
    [
        ["paper", "--set", "uavs.count=-1"],
        ["paper", "--set", "uavs.phi_max=0"],
        ["paper", "--set", "sensing.radius=3"],
        ["no-such-scenario"],
        ["paper", "--method", "mtpx"],
        ["paper", "--planner", "lawnmover"],
    ],
)
def test_bad_input_raises_value_error_with_the_cli_message(cli, args, tmp_path):
    p = cli("run", *args, "--out", tmp_path / "x", "--no-report", check=False)
    assert p.returncode == 2
    message = p.stderr.strip()
    assert message.startswith("error: ")
    scenario, rest = args[0], args[1:]
    kwargs = {"set": []}
    for flag, value in zip(rest[::2], rest[1::2]):
        if flag == "--set":
            kwargs["set"].append(value)
        else:
            kwargs[flag[2:]] = value
    with pytest.raises(ValueError) as e:
        swarmsearch.run(scenario, **kwargs)
    assert str(e.value) == message[len("error: "):]


def test_other_bad_arguments_raise_clean_exceptions():
    with pytest.raises(ValueError, match="unknown field `hieght`"):
        swarmsearch.run({"map": {"hieght": 3}})
    with pytest.raises(TypeError, match="scenario"):
        swarmsearch.run(42)
    with pytest.raises(TypeError, match="set"):
        swarmsearch.run("small", set=[3])
    with pytest.raises(ValueError, match="external"):
        swarmsearch.run("small", planner="external")
    with pytest.raises(ValueError, match="methods"):
        swarmsearch.batch("small", methods=["mtpm", "nope"], runs=2)
    with pytest.raises(ValueError, match="baseline"):
        swarmsearch.batch("small", methods=["mtpm"], runs=2, baseline="tpm")
    with pytest.raises(ValueError, match="runs"):
        swarmsearch.batch("small", runs=0)


def test_batch_is_the_cli_batch(cli, tmp_path):
    out = tmp_path / "b"
    cli("batch", "small", "--runs", 3, "--seed", 5, "--methods", "mtpm,tpm,uniform+random",
        "--out", out, "--no-report", "--jobs", 2)
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    runs = swarmsearch.batch("small", methods="mtpm,tpm,uniform+random", runs=3, seed=5)
    assert runs.rows == len(rows) == 9
    assert runs["method"].tolist() == [r["method"] for r in rows]
    assert runs["world_seed"].tolist() == [int(r["world_seed"]) for r in rows]
    assert runs["captured"].tolist() == [int(r["captured"]) for r in rows]
    assert runs["coverage"].tolist() == [float(r["coverage"]) for r in rows]
    steps = runs["capture_steps"]
    assert [" ".join(map(str, s)) for s in steps] == [r["capture_steps"] for r in rows]
    assert [s.size for s in steps] == runs["captured"].tolist()
    assert runs["world_seed"][0] == swarmsearch.world_seed(5, 0)
    summary = json.loads((out / "summary.json").read_text())
    got = runs.summary
    assert got["baseline"] == summary["baseline"] == "tpm"
    for m in ["mtpm", "tpm", "uniform+random"]:
        assert got["methods"][m]["captured"]["mean"] == summary["methods"][m]["captured"]["mean"]
    assert runs.method("tpm")["world"].tolist() == [0, 1, 2]


def test_batch_pools_base_seeds_as_the_cli_does(cli, tmp_path):
    out = tmp_path / "b"
    cli("batch", "small", "--runs", 2, "--seed", "5,9", "--methods", "mtpm,tpm",
        "--set", "max_steps=200", "--out", out, "--no-report", "--jobs", 2)
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    runs = swarmsearch.batch("small", methods="mtpm,tpm", runs=2, seed=[5, 9],
                             set={"max_steps": 200})
    assert runs.rows == len(rows) == 8
    assert runs["world_seed"].tolist() == [int(r["world_seed"]) for r in rows]
    assert runs["coverage"].tolist() == [float(r["coverage"]) for r in rows]
    assert runs["world_seed"][4] == swarmsearch.world_seed(9, 0)
    summary = json.loads((out / "summary.json").read_text())
    assert runs.summary["seeds"] == summary["seeds"] == [5, 9]
    assert runs.summary["methods"]["mtpm"]["coverage"]["mean"] == \
        summary["methods"]["mtpm"]["coverage"]["mean"]
    with pytest.raises(ValueError, match="given twice"):
        swarmsearch.batch("small", runs=1, seed=[5, 5])


def test_runs_as_data_frames(monkeypatch):
    runs = swarmsearch.batch("small", methods=["mtpm", "tpm"], runs=2, seed=1)
    # The frame libraries are not dependencies: what each is handed, through a stand-in module.
    for name in ["pandas", "polars"]:
        stub = types.ModuleType(name)
        stub.DataFrame = lambda columns: columns
        monkeypatch.setitem(sys.modules, name, stub)
        frame = runs.to_pandas() if name == "pandas" else runs.to_polars()
        assert list(frame) == runs.columns
        assert frame["method"] == ["mtpm", "tpm", "mtpm", "tpm"]
        assert frame["captured"].tolist() == runs["captured"].tolist()
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        runs.to_pandas()


def test_batch_releases_the_gil():
    # While the batch runs in another thread, this thread keeps running Python code: with the
    # GIL held by the batch it could not run at all until the batch returned.
    done = threading.Event()
    result = {}

    def work():
        result["runs"] = swarmsearch.batch("paper", methods=["mtpm"], runs=2, seed=3, jobs=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    start = time.perf_counter()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    assert result["runs"].rows == 2
    assert elapsed > 0.1, "the batch was too short to tell"
    # About one tick per millisecond; with the GIL held by the batch, one or two at most.
    assert ticks > 20, (ticks, elapsed)
