"""The Python side of the peer comparison (see README.md beside this file).

    peer.py make DIR M N DIMS SEED   write DIR/reference.f32 and DIR/session.f32
    peer.py time DIR DIMS REPEATS    time dtaidistance's subsequence alignment

Both series are random walks (uniform steps in [-0.5, 0.5) per dimension), stored
as little-endian f32 rows so that furi and the peer read the same numbers.
"""

import resource
import sys
import time

import numpy as np


def make(directory, m, n, dims, seed):
    rng = np.random.default_rng(seed)
    for name, frames in (("reference", m), ("session", n)):
        walk = rng.uniform(-0.5, 0.5, size=(frames, dims)).cumsum(axis=0)
        walk.astype("<f4").tofile(f"{directory}/{name}.f32")


def load(directory, name, dims):
    # dtaidistance computes in double precision; the values are the f32 ones.
    return np.fromfile(f"{directory}/{name}.f32", dtype="<f4").reshape(-1, dims).astype(np.float64)


def time_peer(directory, dims, repeats):
    from dtaidistance.subsequence.dtw import subsequence_alignment

    query, series = load(directory, "reference", dims), load(directory, "session", dims)
    if dims == 1:
        query, series = query[:, 0].copy(), series[:, 0].copy()
    best = float("inf")
    match = None
    for _ in range(repeats):
        start = time.perf_counter()
        sa = subsequence_alignment(query, series, use_c=True)
        match = sa.best_match()
        segment = match.segment
        best = min(best, time.perf_counter() - start)
        del sa
    m, n = len(query), len(series)
    print("peer=dtaidistance " + __import__("dtaidistance").__version__)
    print(f"m={m}\nn={n}\ndims={dims}")
    print(f"seconds={best:.6f}")
    print(f"cells_per_second={m * n / best:.4e}")
    print(f"best_start={segment[0]}\nbest_end={segment[1]}\nbest_value={match.value}")
    print(f"peak_mib={resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.1f}")


if __name__ == "__main__":
    if sys.argv[1] == "make":
        make(sys.argv[2], *map(int, sys.argv[3:7]))
    elif sys.argv[1] == "time":
        time_peer(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        sys.exit(__doc__)
