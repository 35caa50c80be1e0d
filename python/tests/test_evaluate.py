"""A planner written in Python on the command line's worlds and statistics (issue 27, item 6)."""

import csv
import json

import numpy as np
import pytest

import swarmsearch


def expert(obs, env):
    """The built-in planner's own moves: flies what the `mtpm` method flies."""
    return env.expert_actions()


def test_the_expert_as_a_policy_ties_its_planner_and_the_rest_is_the_cli_batch(cli, tmp_path):
    out = tmp_path / "b"
    cli("batch", "small", "--runs", 3, "--seed", "5,9", "--methods", "mtpm,mtpm+tour",
        "--set", "max_steps=300", "--baseline", "mtpm", "--out", out, "--no-report", "--jobs", 2)
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    cli_summary = json.loads((out / "summary.json").read_text())
    ev = swarmsearch.evaluate(expert, "small", runs=3, seeds=[5, 9], against=["mtpm", "mtpm+tour"],
                              set={"max_steps": 300}, jobs=2)
    cols = ev.columns
    assert ev.methods == ["expert", "mtpm", "mtpm+tour"]
    mine = cols.method("expert")
    # The same worlds, in the same order, as the command line's batch.
    assert mine["world_seed"].tolist() == [int(r["world_seed"]) for r in rows if r["method"] == "mtpm"]
    assert mine["world"].tolist() == list(range(6))
    # The policy is named as the planner; it flew the expert's moves, so it ties mtpm world by world.
    base = cols.method("mtpm")
    for key in ("captured", "coverage", "steps", "tpm_search_rate"):
        assert mine[key].tolist() == base[key].tolist(), key
    assert (mine["custom_share"] > 0).all() and (base["custom_share"] == 0.0).all()
    c = ev.comparisons["mtpm"]["captured"]
    assert c["mean_diff"] == 0.0 and c["p_value"] == 1.0 and list(c["wins_ties_losses"]) == [0, 6, 0]
    # The built-in methods' statistics are the command line's, number for number.
    assert ev.summary["baseline"] == cli_summary["baseline"] == "mtpm"
    for metric, want in cli_summary["comparisons"]["mtpm+tour"].items():
        got = ev.summary["comparisons"]["mtpm+tour"][metric]
        assert list(got["wins_ties_losses"]) == want["wins_ties_losses"], metric
        for key in ("mean_diff", "p_value", "improvement_pct", "test"):
            assert got[key] == want[key] or (got[key] != got[key] and want[key] is None), (metric, key)
        assert [x if x == x else None for x in got["ci95"]] == want["ci95"], metric
    # The policy against the tour equals the command line's mtpm against it, sign flipped.
    flip = ev.comparisons["mtpm+tour"]["coverage"]
    assert flip["mean_diff"] == pytest.approx(-cli_summary["comparisons"]["mtpm+tour"]["coverage"]["mean_diff"])
    assert flip["p_value"] == pytest.approx(cli_summary["comparisons"]["mtpm+tour"]["coverage"]["p_value"])
    assert "expert" in ev.table("captured")


def test_a_policy_of_its_own_is_compared_on_paired_worlds():
    def straight(obs, env):
        # Fly straight on where allowed: the first allowed move, the same every step.
        return {a: int(np.argmax(o["action_mask"])) for a, o in obs.items()}

    ev = swarmsearch.evaluate(straight, "small", runs=4, seeds=3, against=["mtpm"],
                              set={"max_steps": 200}, name="straight")
    mine = ev.columns.method("straight")
    assert mine["world_seed"].tolist() == [swarmsearch.world_seed(3, i) for i in range(4)]
    c = ev.comparisons["mtpm"]["coverage"]
    d = mine["coverage"] - ev.columns.method("mtpm")["coverage"]
    assert c["mean_diff"] == pytest.approx(d.mean())
    assert c["ci95"][0] <= c["mean_diff"] <= c["ci95"][1]
    assert sum(c["wins_ties_losses"]) == 4
    runs = ev.runs
    try:
        import pandas  # noqa: F401
        assert list(runs["method"]).count("straight") == 4
    except ImportError:
        assert [r["method"] for r in runs].count("straight") == 4
    with pytest.raises(ValueError, match="built-in method"):
        swarmsearch.evaluate(straight, "small", runs=1, against=["mtpm"], name="mtpm")
    with pytest.raises(ValueError, match="runs: -1"):
        swarmsearch.evaluate(straight, "small", runs=-1)


def test_bench_gives_the_cli_leaderboard_with_the_policy_in_it(cli, tmp_path):
    out = tmp_path / "suite"
    cli("bench", "--scenarios", "short", "--seeds", "101,202", "--runs", 2,
        "--methods", "mtpm,mtpm+tour", "--set", "max_steps=150", "--out", out, "--jobs", 2)
    want = json.loads((out / "bench.json").read_text())
    suite = swarmsearch.bench(expert, scenarios=["bench/short"], seeds=[101, 202], runs=2,
                              against=["mtpm", "mtpm+tour"], set={"max_steps": 150}, jobs=2)
    assert list(suite) == ["bench/short"]
    got = {e["method"]: e for e in suite.leaderboard["entries"]}
    assert set(got) == {"expert", "mtpm", "mtpm+tour"}
    for e in want["entries"]:
        mine = {k: v for k, v in got[e["method"]].items() if k != "rank"}
        assert mine == {k: v for k, v in e.items() if k != "rank"}, e["method"]
    # The expert's moves are mtpm's: the same entry under the policy's name.
    tie = {k: v for k, v in got["expert"].items() if k not in ("rank", "method")}
    assert tie == {k: v for k, v in got["mtpm"].items() if k not in ("rank", "method")}
    assert suite.leaderboard["seeds"] == want["seeds"] == [101, 202]
    assert "expert" in suite.markdown and "short" in suite.markdown
