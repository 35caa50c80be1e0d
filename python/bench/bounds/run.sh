#!/usr/bin/env bash
# Bounds on the vectorised env's ratio to the single env (docs/PERFORMANCE.md, "The Python
# environments"): builds of the extension with parts of a world-step removed, compared with the
# build as it is by alternating them (alternate_builds.py). The removed parts' values are
# wrong, so these builds are for timing only; the patches wrap the code in never-true tests:
#
#   no_disc          the sensor disc update (MODEL.md section 3) and its rows' prefetch
#   no_crop          every map read of the observation crop (built with no_disc, as
#                    no_disc_no_crop)
#   no_crop_steps    the crop's reads of the search steps and pheromone (discs kept)
#
# Usage, with a Python that has numpy and gymnasium (the bench's; the arguments go to
# alternate_builds.py):
#   python/bench/bounds/run.sh --grid 200 --rounds 3 --seconds 4
# Each build is made in a temporary worktree of HEAD into target/bounds. The patches were made
# against the commit that added them; should one stop applying, its edit is small enough to
# redo by hand (each wraps a block in a test that is never true).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(git -C "$here" rev-parse --show-toplevel)
tmp=$(mktemp -d)
cleanup() {
    git -C "$root" worktree remove --force "$tmp/wt" >/dev/null 2>&1 || true
    rm -rf "$tmp"
}
trap cleanup EXIT
git -C "$root" worktree add --detach "$tmp/wt" HEAD >/dev/null 2>&1
build() {
    (cd "$tmp/wt" && CARGO_TARGET_DIR="$root/target/bounds" \
        cargo build --release --locked -q -p swarmsearch-python)
    cp "$root/target/bounds/release/lib_native.so" "$tmp/$1.so"
}
build as_is
# Each build: its name, then the patches it applies.
for spec in "no_disc no_disc" "no_disc_no_crop no_disc no_crop" "no_crop_steps no_crop_steps"; do
    read -r name patches <<<"$spec"
    for p in $patches; do
        git -C "$tmp/wt" apply "$here/$p.patch"
    done
    build "$name"
    git -C "$tmp/wt" checkout -q -- .
done
python "$root/python/bench/alternate_builds.py" \
    "$tmp/as_is.so" "$tmp/no_disc.so" "$tmp/no_disc_no_crop.so" "$tmp/no_crop_steps.so" "$@"
