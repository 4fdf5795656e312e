#!/usr/bin/env bash
# Runs furi's coverage-guided fuzz targets (cargo fuzz, libFuzzer) on stable Rust.
#
#   fuzz/run.sh                 every target for 10 minutes, one after the other
#   fuzz/run.sh 60 c3d trc      the named targets for 60 seconds each
#   FUZZ_JOBS=2 fuzz/run.sh     two targets at a time
#
# Needs `cargo install cargo-fuzz`. libFuzzer's instrumentation needs unstable
# compiler flags: RUSTC_BOOTSTRAP=1 lets the stable compiler take them. No sanitizer
# (the code is safe Rust; a panic, an overflow or a run past the time limit is the
# bug), debug assertions on so that integer overflow panics.
#
# Corpora grow in fuzz/corpus/<target>/ (seeded from samples/ and
# tests/data/real/ by seeds.py), crashes land in fuzz/artifacts/<target>/, and
# each run's log in fuzz/logs/<target>.log with its last status line printed here.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(native_csv trc c3d motive_csv vicon_csv qualisys_tsv bvh config prepare kernel)
fi
export RUSTC_BOOTSTRAP=1
flags=(-O --debug-assertions --sanitizer none)
cargo fuzz build "${flags[@]}"
mkdir -p corpus logs
python3 seeds.py corpus
run_one() {
    local t=$1
    local log=logs/$t.log
    # -rss_limit_mb: a reader that allocates from a header count shows up here.
    mkdir -p artifacts/"$t"
    # The binary built above, run directly: sources edited meanwhile do not rebuild it.
    nice -n 10 target/x86_64-unknown-linux-gnu/release/"$t" corpus/"$t" \
        -artifact_prefix=artifacts/"$t"/ -max_total_time="$seconds" -dict=markers.dict \
        -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 >"$log" 2>&1 || true
    local status
    status=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
    local crashes
    crashes=$(find artifacts/"$t" -type f 2>/dev/null | wc -l)
    echo "$t: $status; artifacts: $crashes"
}
jobs=${FUZZ_JOBS:-1}
for t in "${targets[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 5; done
    run_one "$t" &
done
wait
