#!/usr/bin/env python3
"""The paper's reference pipeline (scikit-learn + kneed), timed per stage.

Re-implements what the authors' public main.py does per synthetic frame, so
that `cargo xtask bench` can measure it side by side with evtrack on the same
events:

  1. points = the frame's distinct active pixels (row, col);
  2. eps = knee of the sorted per-point mean distance to the 12 nearest
     neighbours (self included), kneed KneeLocator(S=1, convex, increasing,
     polynomial interpolation);
  3. DBSCAN(eps, min_samples=10); only core points are kept (the reference);
  4. k-means with k=2: fitted on the first frame with n_init=10,
     random_state=0, then `predict` on later frames (the reference's quirk).

Input: a label CSV with header t_us,x,y,p,frame,label (the `frame` column
gives the windows). Output: JSON on stdout with per-stage seconds.

Usage: reference_pipeline.py LABELS.csv [MAX_FRAMES] [--one-core] [--refit]
  --one-core  run on one CPU (the process pinned to one, and the thread pools
              of numpy and scikit-learn set to one thread before they load)
  --refit     fit k-means (n_init=10, random_state=0) on every frame, as the
              timing quoted in ../shared/docs/anchors.md did, instead of the
              reference's fit-once-then-predict
"""
import json
import os
import sys
import time

FLAGS = {a for a in sys.argv[1:] if a.startswith("--")}
if FLAGS - {"--one-core", "--refit"}:
    sys.exit(f"reference_pipeline.py: unknown option(s) {sorted(FLAGS - {'--one-core', '--refit'})}")
if "--one-core" in FLAGS:
    # before numpy and scikit-learn load: their thread pools are sized then
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
        os.environ[var] = "1"
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

import numpy as np  # noqa: E402
from kneed import KneeLocator  # noqa: E402
from sklearn.cluster import DBSCAN, KMeans  # noqa: E402
from sklearn.neighbors import NearestNeighbors  # noqa: E402


def main(path, max_frames=None, refit=False):
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.int64)
    frames = data[:, 4]
    x = data[:, 1]
    y = data[:, 2]
    order_change = np.flatnonzero(np.diff(frames)) + 1
    bounds = np.concatenate(([0], order_change, [len(frames)]))
    stages = {"elbow": 0.0, "dbscan": 0.0, "kmeans": 0.0}
    model = None
    windows = 0
    events = 0
    for i in range(len(bounds) - 1):
        if max_frames is not None and windows >= max_frames:
            break
        lo, hi = bounds[i], bounds[i + 1]
        pts = np.unique(np.stack([y[lo:hi], x[lo:hi]], axis=1), axis=0).astype(float)
        windows += 1
        events += hi - lo
        if len(pts) < 13:
            continue
        t0 = time.perf_counter()
        nn = NearestNeighbors(n_neighbors=12).fit(pts)
        dist, _ = nn.kneighbors(pts)
        curve = np.sort(dist.mean(axis=1))
        kl = KneeLocator(range(len(curve)), curve, S=1.0, curve="convex", direction="increasing",
                         interp_method="polynomial")
        eps = float(kl.knee_y) if kl.knee_y is not None else float(np.percentile(curve, 95))
        eps = max(eps, 1.0)
        t1 = time.perf_counter()
        db = DBSCAN(eps=eps, min_samples=10).fit(pts)
        core = pts[db.core_sample_indices_]
        t2 = time.perf_counter()
        if len(core) >= 2:
            if model is None or refit:
                model = KMeans(n_clusters=2, n_init=10, random_state=0).fit(core)
            else:
                model.predict(core)
        t3 = time.perf_counter()
        stages["elbow"] += t1 - t0
        stages["dbscan"] += t2 - t1
        stages["kmeans"] += t3 - t2
    total = sum(stages.values())
    print(json.dumps({"windows": windows, "events": int(events), "seconds": total, "stages": stages,
                      "ms_per_window": 1000.0 * total / max(windows, 1),
                      "events_per_second": events / total if total > 0 else None}))


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        sys.exit(__doc__)
    main(args[0], int(args[1]) if len(args) > 1 else None, refit="--refit" in FLAGS)
