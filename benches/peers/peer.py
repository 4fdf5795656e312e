"""The Python side of the peer comparison (see README.md beside this file).

    peer.py make DIR M N DIMS SEED REFS   write DIR/session.f32 and DIR/reference_K.f32
                                          for K = 1..REFS
    peer.py time DIR DIMS REPEATS REFS    time dtaidistance's subsequence alignment of
                                          each reference in the session

Every series is a random walk (uniform steps in [-0.5, 0.5) per dimension), stored
as little-endian f32 rows so that furi and the peer read the same numbers.
"""

import resource
import sys
import time

import numpy as np


def make(directory, m, n, dims, seed, refs):
    rng = np.random.default_rng(seed)
    series = [(f"reference_{k}", m) for k in range(1, refs + 1)] + [("session", n)]
    for name, frames in series:
        walk = rng.uniform(-0.5, 0.5, size=(frames, dims)).cumsum(axis=0)
        walk.astype("<f4").tofile(f"{directory}/{name}.f32")


def load(directory, name, dims):
    # dtaidistance computes in double precision; the values are the f32 ones.
    return np.fromfile(f"{directory}/{name}.f32", dtype="<f4").reshape(-1, dims).astype(np.float64)


def time_peer(directory, dims, repeats, refs):
    # One subsequence alignment at a time: dtaidistance runs each on one core and
    # has no parallel form of it.
    from dtaidistance.subsequence.dtw import subsequence_alignment

    queries = [load(directory, f"reference_{k}", dims) for k in range(1, refs + 1)]
    series = load(directory, "session", dims)
    if dims == 1:
        queries, series = [q[:, 0].copy() for q in queries], series[:, 0].copy()
    best = float("inf")
    segments = []
    for _ in range(repeats):
        start = time.perf_counter()
        segments = []
        for query in queries:
            sa = subsequence_alignment(query, series, use_c=True)
            segments.append(sa.best_match().segment)
            del sa
        best = min(best, time.perf_counter() - start)
    m, n = len(queries[0]), len(series)
    print("peer=dtaidistance " + __import__("dtaidistance").__version__)
    print(f"references={refs}\nm={m}\nn={n}\ndims={dims}")
    print(f"seconds={best:.6f}")
    print(f"cells_per_second={refs * m * n / best:.4e}")
    print("best_matches=" + ",".join(f"{s[0]}..{s[1]}" for s in segments))
    print(f"peak_mib={resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.1f}")


if __name__ == "__main__":
    if sys.argv[1] == "make":
        make(sys.argv[2], *map(int, sys.argv[3:8]))
    elif sys.argv[1] == "time":
        time_peer(sys.argv[2], *map(int, sys.argv[3:6]))
    else:
        sys.exit(__doc__)
