"""Two builds of the extension module compared by alternating them, one process a run: the
vectorised env (16 worlds, 2 threads) and the single env, as ``bench_envs.py`` steps them.
On a shared or virtual machine the same build's rates swing by a tenth or more from one run to
the next, so a change is judged by the ranges of alternating runs (docs/PERFORMANCE.md, "The
Python environments"), not by two runs an hour apart.

    cargo build --release -p swarmsearch-python && cp target/release/lib_native.so /tmp/new.so
    python python/bench/alternate_builds.py /tmp/old.so /tmp/new.so [--grid 200] [--rounds 4]

Each build runs from a copy of the package beside it (the Python files of this checkout and
the given ``.so``), first on ``PYTHONPATH``; the installed package is not touched.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(os.path.dirname(HERE), "swarmsearch")


def measure(grid: int, seconds: float) -> dict:
    sys.path.insert(0, HERE)
    import bench_envs as b

    single = b.ours_single(grid, seconds)[0]
    vec = b.ours_vector(grid, seconds, 16, 2)[0]
    return {"single": single, "vectorised": vec}


def package_with(build: str, root: str) -> str:
    """A copy of the package with `build` as its extension module, under `root`."""
    dst = os.path.join(root, "swarmsearch")
    os.makedirs(dst)
    for f in os.listdir(PACKAGE):
        if f.endswith(".py"):
            shutil.copy(os.path.join(PACKAGE, f), dst)
    shutil.copy(build, os.path.join(dst, "_native.abi3.so"))
    return root


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("builds", nargs="*", help="extension modules (.so) to compare")
    ap.add_argument("--grid", type=int, default=200, choices=(40, 200, 1000))
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=5.0, help="per env and run")
    ap.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.measure:
        print(json.dumps(measure(a.grid, a.seconds)))
        return
    if len(a.builds) < 2:
        ap.error("give at least two builds")
    for b in a.builds:
        if not os.path.isfile(b):
            ap.error(f"{b}: no such file")
    runs = {b: [] for b in a.builds}
    with tempfile.TemporaryDirectory() as tmp:
        roots = {b: package_with(b, os.path.join(tmp, str(i))) for i, b in enumerate(a.builds)}
        for r in range(a.rounds):
            for b in a.builds:
                env = dict(os.environ)
                env["PYTHONPATH"] = os.pathsep.join(
                    [roots[b]] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
                out = subprocess.run(
                    [sys.executable, os.path.abspath(__file__), "--measure", "--grid",
                     str(a.grid), "--seconds", str(a.seconds)],
                    env=env, cwd=tmp, check=True, capture_output=True, text=True)
                res = json.loads(out.stdout.strip().splitlines()[-1])
                res["ratio"] = res["vectorised"] / res["single"]
                runs[b].append(res)
                print(f"round {r + 1} {os.path.basename(b)}: vectorised {res['vectorised']:,.0f}"
                      f" single {res['single']:,.0f} env-steps/s, ratio {res['ratio']:.2f}",
                      flush=True)
    print(f"\n| {a.grid} x {a.grid} | vectorised env-steps/s | single env-steps/s | ratio |")
    print("| --- | --- | --- | --- |")
    for b, rs in runs.items():
        def span(k: str, fmt: str) -> str:
            v = [x[k] for x in rs]
            return f"{format(min(v), fmt)}-{format(max(v), fmt)}"
        print(f"| {os.path.basename(b)} ({len(rs)} runs) | {span('vectorised', ',.0f')} | "
              f"{span('single', ',.0f')} | {span('ratio', '.2f')} |")


if __name__ == "__main__":
    main()
