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

That is the paper's method done efficiently, the three stages only. With
--as-written the script instead does every step main.py does per frame, the
way it does them, so that the paper's implementation is timed as it runs:

  a. the frame image (350 x 270 bytes) set event by event in a Python loop,
     and the points read back with np.nonzero (row, col);
  b. the elbow as main.py computes it: the 12-NN distance matrix sorted
     column by column (np.sort(axis=0)), reversed, the mean of all columns
     but the first, kneed as above, eps = the curve at the knee;
  c. DBSCAN(eps, min_samples=10), core points kept;
  d. both of main.py's k-means models: one fitted (n_init=10,
     random_state=0) on every frame (fit_predict), the other fitted on the
     first frame and `predict` after;
  e. the per-event labels: for every labelled point, the frame's events at
     its pixel found with a boolean mask over all of them and labelled;
  f. scipy's ConvexHull of each cluster with more than 2 points;
  g. the frame's labelled events written with np.savetxt to a CSV file of
     its own (into a temporary directory, removed at the end), timed apart
     from a-f as "file_output_seconds": evtrack's pipeline figure does not
     hold its file writing either, and its labels.csv is timed apart.

Left out of --as-written: main.py's OpenCV drawing and display (the GUI). Where kneed finds no knee,
main.py would fail; both modes take the 95th percentile of the curve instead
(counted in the output's "no_knee"). --as-written also gives every window's
eps in "eps" (null where there is no knee or fewer than 13 points): evtrack
with `eps = "elbow-columns"`, `eps_floor = false` and `cap_percentile = 100`
computes the same values.

Input: a label CSV with header t_us,x,y,p,frame,label (the `frame` column
gives the windows). Output: JSON on stdout with per-stage seconds.

Usage: reference_pipeline.py LABELS.csv [MAX_FRAMES] [--one-core] [--refit]
                             [--as-written]
  --one-core    run on one CPU (the process pinned to one, and the thread
                pools of numpy and scikit-learn set to one thread before they
                load)
  --refit       fit k-means (n_init=10, random_state=0) on every frame, as the
                timing quoted in ../shared/docs/anchors.md did, instead of the
                reference's fit-once-then-predict
  --as-written  main.py's per-frame steps as it does them (above)
"""
import json
import os
import sys
import time

FLAGS = {a for a in sys.argv[1:] if a.startswith("--")}
KNOWN = {"--one-core", "--refit", "--as-written"}
if FLAGS - KNOWN:
    sys.exit(f"reference_pipeline.py: unknown option(s) {sorted(FLAGS - KNOWN)}")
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

# main.py's frame image: 270 rows, 350 columns
IMAGE_ROWS, IMAGE_COLS = 270, 350


def knee_eps(curve, as_main_py=False):
    """eps at kneed's knee of `curve` (kneed's knee_y, or as main.py reads it, the curve at the
    knee's index), or the 95th percentile without a knee; and whether the knee was missing."""
    kl = KneeLocator(range(len(curve)), curve, S=1.0, curve="convex", direction="increasing",
                     interp_method="polynomial")
    if kl.knee is None or kl.knee_y is None:
        return float(np.percentile(curve, 95)), True
    return float(curve[kl.knee] if as_main_py else kl.knee_y), False


def as_written(x, y, bounds, max_frames):
    """main.py's per-frame steps a-f (module docs), timed per step."""
    stages = {k: 0.0 for k in ("image", "elbow", "dbscan", "kmeans", "labels", "hulls")}
    import tempfile
    from scipy.spatial import ConvexHull
    out_dir = tempfile.TemporaryDirectory(prefix="reference_pipeline_")
    file_output = 0.0
    every_frame = KMeans(n_clusters=2, random_state=0, n_init=10)
    first_frame = KMeans(n_clusters=2, random_state=0, n_init=10)
    fitted = False
    windows = events = no_knee = 0
    eps_per_window = []
    for i in range(len(bounds) - 1):
        if max_frames is not None and windows >= max_frames:
            break
        lo, hi = bounds[i], bounds[i + 1]
        xs, ys = x[lo:hi], y[lo:hi]
        windows += 1
        events += hi - lo
        t0 = time.perf_counter()
        image = np.zeros((IMAGE_ROWS, IMAGE_COLS), dtype=np.uint8)
        for j in range(len(xs)):
            if 0 <= xs[j] < IMAGE_COLS and 0 <= ys[j] < IMAGE_ROWS:
                image[int(ys[j]), int(xs[j])] = 255
        rows, cols = np.nonzero(image)
        pts = np.array(list(zip(rows, cols)))
        t1 = time.perf_counter()
        stages["image"] += t1 - t0
        if len(pts) < 13:
            eps_per_window.append(None)
            continue
        dist, _ = NearestNeighbors(n_neighbors=12).fit(pts).kneighbors(pts)
        dist = np.sort(dist, axis=0)[:, ::-1]
        eps, missing = knee_eps(np.mean(dist[:, 1:], axis=1), as_main_py=True)
        no_knee += missing
        eps_per_window.append(None if missing else eps)
        t2 = time.perf_counter()
        db = DBSCAN(eps=max(eps, 1e-9), min_samples=10)
        db.fit_predict(pts)
        core = np.zeros(len(pts), dtype=bool)
        core[db.core_sample_indices_] = True
        pts = pts[core]
        t3 = time.perf_counter()
        stages["elbow"] += t2 - t1
        stages["dbscan"] += t3 - t2
        if len(pts) < 2:
            continue
        every_frame.fit_predict(pts)
        if fitted:
            labels = first_frame.predict(pts)
        else:
            labels = first_frame.fit_predict(pts)
            fitted = True
        t4 = time.perf_counter()
        indexed = np.concatenate((np.arange(hi - lo).reshape(-1, 1), xs.reshape(-1, 1), ys.reshape(-1, 1),
                                  np.full((hi - lo, 1), -1)), axis=1)
        per_cluster = np.zeros((2, IMAGE_ROWS, IMAGE_COLS), dtype=np.uint8)
        for idx, label in enumerate(labels):
            r, c = pts[idx]
            per_cluster[label, r, c] = 255
            at = (indexed[:, 1] == c) & (indexed[:, 2] == r)
            indexed[at, 3] = label
        t5 = time.perf_counter()
        for cluster in range(2):
            members = pts[labels == cluster]
            if len(members) > 2:
                ConvexHull(members)
        t6 = time.perf_counter()
        np.savetxt(os.path.join(out_dir.name, f"predicted_labeled_events_Frame_{i + 1}.csv"), indexed,
                   delimiter=",")
        file_output += time.perf_counter() - t6
        stages["kmeans"] += t4 - t3
        stages["labels"] += t5 - t4
        stages["hulls"] += t6 - t5
    out_dir.cleanup()
    return stages, windows, events, no_knee, file_output, eps_per_window


def main(path, max_frames=None, refit=False, written=False):
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.int64)
    frames = data[:, 4]
    x = data[:, 1]
    y = data[:, 2]
    order_change = np.flatnonzero(np.diff(frames)) + 1
    bounds = np.concatenate(([0], order_change, [len(frames)]))
    if written:
        stages, windows, events, no_knee, file_output, eps = as_written(x, y, bounds, max_frames)
        report(stages, windows, events, no_knee, file_output_seconds=file_output, eps=eps)
        return
    stages = {"elbow": 0.0, "dbscan": 0.0, "kmeans": 0.0}
    model = None
    windows = events = no_knee = 0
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
        eps, missing = knee_eps(np.sort(dist.mean(axis=1)))
        no_knee += missing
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
    report(stages, windows, events, no_knee)


def report(stages, windows, events, no_knee, **extra):
    """The JSON of a run on stdout ("seconds": the stages' sum; `extra` keys added as given)."""
    total = sum(stages.values())
    print(json.dumps({"windows": windows, "events": int(events), "seconds": total, "stages": stages,
                      "ms_per_window": 1000.0 * total / max(windows, 1), "no_knee": no_knee,
                      "events_per_second": events / total if total > 0 else None, **extra}))


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        sys.exit(__doc__)
    main(args[0], int(args[1]) if len(args) > 1 else None, refit="--refit" in FLAGS,
         written="--as-written" in FLAGS)
