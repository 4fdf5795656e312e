#!/usr/bin/env bash
# Peer comparison: furi's subsequence kernel against dtaidistance 2.5.1 (C) on the
# same workload in the same run: a story's references matched in one session, each
# one over one marker's three coordinates. Needs python3 with venv and network
# access to PyPI the first time (the virtual environment is kept in target/peers/
# afterwards).
#
#   benches/peers/run.sh [M N DIMS REFS]   default: 2400 21600 3 3
#                                          (three 20 s furi in 3 min at 120 Hz)
set -euo pipefail
cd "$(dirname "$0")/../.."
M=${1:-2400}
N=${2:-21600}
DIMS=${3:-3}
REFS=${4:-3}
REPEATS=${REPEATS:-3}
WORK=target/peers
mkdir -p "$WORK"

if [ ! -x "$WORK/venv/bin/python" ]; then
    python3 -m venv "$WORK/venv"
fi
"$WORK/venv/bin/pip" install --quiet --disable-pip-version-check dtaidistance==2.5.1 numpy

rm -f "$WORK"/reference*.f32
"$WORK/venv/bin/python" benches/peers/peer.py make "$WORK" "$M" "$N" "$DIMS" 20260101 "$REFS"
cargo build --quiet --release --example kernel_peer

furi=$(target/release/examples/kernel_peer "$WORK/session.f32" "$DIMS" "$REPEATS" "$WORK"/reference_*.f32)
peer=$("$WORK/venv/bin/python" benches/peers/peer.py time "$WORK" "$DIMS" "$REPEATS" "$REFS" 2>/dev/null)

value() { sed -n "s/^$1=//p" <<<"$2"; }
echo "machine: $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(nproc) cores"
echo "workload: $REFS references of M=$M frames, a session of N=$N frames, D=$DIMS, random walks (f32)"
echo "best of $REPEATS runs each, all $REFS matches:"
printf '  furi (%s), %s cores: %8.4f s  (one core %.4f s, %s cells/s)  best matches %s  peak %s MiB\n' \
    "$(value path "$furi")" "$(value cores "$furi")" "$(value seconds "$furi")" \
    "$(value seconds_one_core "$furi")" "$(value cells_per_second_one_core "$furi")" \
    "$(value best_matches "$furi")" "$(value peak_mib "$furi")"
printf '  %s, one core:   %8.4f s  (%s cells/s)  best matches %s  peak %s MiB\n' \
    "$(value peer "$peer")" "$(value seconds "$peer")" "$(value cells_per_second "$peer")" \
    "$(value best_matches "$peer")" "$(value peak_mib "$peer")"
awk -v f="$(value seconds "$furi")" -v f1="$(value seconds_one_core "$furi")" -v p="$(value seconds "$peer")" \
    'BEGIN { printf "  ratio: dtaidistance / furi = %.1f (core for core: %.1f)\n", p / f, p / f1 }'
