#!/usr/bin/env bash
# Peer comparison: furi's subsequence kernel against dtaidistance 2.5.1 (C) on the
# same workload in the same run. Needs python3 with venv and network access to PyPI
# the first time (the virtual environment is kept in target/peers/ afterwards).
#
#   benches/peers/run.sh [M N DIMS]     default: 2400 21600 3 (20 s in 3 min at 120 Hz)
set -euo pipefail
cd "$(dirname "$0")/../.."
M=${1:-2400}
N=${2:-21600}
DIMS=${3:-3}
REPEATS=${REPEATS:-3}
WORK=target/peers
mkdir -p "$WORK"

if [ ! -x "$WORK/venv/bin/python" ]; then
    python3 -m venv "$WORK/venv"
fi
"$WORK/venv/bin/pip" install --quiet --disable-pip-version-check dtaidistance==2.5.1 numpy

"$WORK/venv/bin/python" benches/peers/peer.py make "$WORK" "$M" "$N" "$DIMS" 20260101
cargo build --quiet --release --example kernel_peer

furi=$(target/release/examples/kernel_peer "$WORK/reference.f32" "$WORK/session.f32" "$DIMS" "$REPEATS")
peer=$("$WORK/venv/bin/python" benches/peers/peer.py time "$WORK" "$DIMS" "$REPEATS" 2>/dev/null)

value() { sed -n "s/^$1=//p" <<<"$2"; }
echo "machine: $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(nproc) cores"
echo "workload: M=$M reference frames, N=$N session frames, D=$DIMS, random walks (f32)"
echo "best of $REPEATS runs each:"
printf '  furi (%s):        %8.4f s  %s cells/s  best match %s..%s  peak %s MiB\n' \
    "$(value path "$furi")" "$(value seconds "$furi")" "$(value cells_per_second "$furi")" \
    "$(value best_start "$furi")" "$(value best_end "$furi")" "$(value peak_mib "$furi")"
printf '  %s: %8.4f s  %s cells/s  best match %s..%s  peak %s MiB\n' \
    "$(value peer "$peer")" "$(value seconds "$peer")" "$(value cells_per_second "$peer")" \
    "$(value best_start "$peer")" "$(value best_end "$peer")" "$(value peak_mib "$peer")"
awk -v f="$(value seconds "$furi")" -v p="$(value seconds "$peer")" \
    'BEGIN { printf "  ratio: dtaidistance / furi = %.1f\n", p / f }'
