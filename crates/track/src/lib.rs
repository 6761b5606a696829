//! evtrack-track: the hybrid method of Ghorab et al. end to end — warm-started
//! clustering, convex hulls, velocities, and velocity-based tracking while
//! objects overlap, with ids that persist through the overlaps.
//!
//! # Per window
//!
//! 1. **Points.** The window's events are binarised: the points are the
//!    distinct active pixels `(x, y)` (the reference code's rule); each event
//!    later inherits the label of its pixel. Weights (events per pixel) are kept
//!    for optional weighted centroids.
//! 2. **Noise removal** (optional): DBSCAN with the elbow eps (evtrack-denoise);
//!    removed pixels get label 0.
//! 3. **Tracker step** ([`Tracker::step`]), below.
//!
//! # Geometry ([`geometry`])
//!
//! - Centroid: mean of the object's points (optionally weighted by events).
//! - Hull: convex hull of the points' pixel footprints (each point buffered by a
//!   square of half-side [`TrackerParams::hull_buffer`], 0.5 px by default), so a
//!   1-2 point or collinear cluster is a small square or a thin rectangle, never a
//!   zero-area polygon. With buffer 0, degenerate hulls are kept as a point or a
//!   segment of zero area (rules in [`overlap_ratio`]).
//! - Overlap ratio `r(A, B) = area(A ∩ B) / min(area A, area B)` in `[0, 1]`:
//!   disjoint or touching hulls give 0, a nested hull 1.
//!
//! # Velocity ([`velocity`])
//!
//! Centroid displacement between successive windows divided by the time between
//! the window centres (so windows of unequal length are handled), in px/s,
//! exponentially smoothed with `alpha` ([`TrackerParams::velocity_alpha`], 0.5).
//! It is updated when the object is clustered, and while tracked on the
//! axes where the edge measurement (step 2b below) moved it and from the
//! local flow of its points (below); otherwise it is held constant.
//!
//! A track clustered again after windows without points
//! (`missed > 0`: it coasted on its prediction) restarts its velocity from
//! zero samples: its coasted position is no measurement, and the displacement
//! from it to the new cluster (often a different place, when the slot's
//! cluster moved to another object or to noise) would be a spurious jump that
//! later predictions, warm starts and overlap tests inherit. Except at the
//! sensor's border: a track re-acquired there (its new hull at the border) is an
//! object leaving or entering whose part in view came back, and that part's
//! centroid lags its motion, so its velocity stands (restarted, a car's last
//! sliver coasted at the border and took the next car to enter: `cars`, 24
//! seeds, MOTA up on 4 of 72 runs (k = 4 seed 18 0.928 -> 0.948, automatic k
//! seeds 13 and 22 +0.016), accuracy and every other run unchanged, `crowd`,
//! `hands` unchanged; in the repro only CURE's rows and three of the regular
//! approach's moved: CURE on `hands` regular 70.19 -> 73.75 %, on `crowd`
//! hybrid with noise 20.27 -> 18.89; `cars` regular minibatch 48.16 -> 47.79,
//! GMM 52.52 -> 53.86).
//!
//! *The local flow while tracking* (when [`WindowInput::arrival`] is given,
//! as the pipeline does: each point's first event time in the window): the
//! velocity that best explains the arrival-time gradients of a tracked
//! object's body points (step 3's plane fit over the 5 x 5 pixels around each;
//! an edge moving at `v` has `g . v = 1`, solved in least squares with each
//! point as its edge's unit normal and normal speed, then again on the points
//! it explains within 0.5) is blended in with `alpha`, when there are at least
//! 50 such points, edges of more than one direction (the aperture problem:
//! one straight edge tells only the speed across it) and at least 70 % of
//! them explained. Points whose first event came in the window's first
//! eighth are left out: the window cut their events, so that time is the
//! window's start, not the edge's arrival (with them, or with the mean
//! times of step 3, the fitted speeds came out 1.2-1.5 times too fast; with
//! the cut the disc's within 15 %). So a tracked object that speeds up or
//! turns is followed while clustering is paused (on `crowd` the disc on its
//! circle, the box turning inside a hand's outline). Measured (with every
//! other rule): `crowd` (16 seeds, k = 5) label id switches 61 -> 53,
//! accuracy 0.920 -> 0.923, MOTA 0.942 -> 0.950; 190 frames 73 -> 65, 0.925 ->
//! 0.927, MOTA 0.948 -> 0.954; automatic k (seeds 1-8) 52 -> 42, 0.890 ->
//! 0.893; without noise removal `crowd` 0.488 -> 0.544, MOTA 0.60 -> 0.76;
//! `hands` and `cars` unchanged. Measured with the arrival times in step 3
//! as well (plain least squares): half the points explained instead of 70 %
//! let a car's spurious vertical gradients through (`cars` MOTA 0.963 ->
//! 0.950 on seeds 1-4, automatic k `crowd` 0.868 -> 0.818); both directions
//! required to carry a fifth of the normal equations (instead of a
//! twentieth): the gains on `crowd` gone (accuracy 0.917).
//!
//! *The windows next to an overlap* (hybrid) measure no motion either. In the
//! first window a track is clustered after being tracked (with points), its
//! velocity stands: the displacement from its tracked prediction to its first
//! cluster is the prediction's drift plus the cut k-means makes between
//! objects that still touch. And with fixed k, in the window an overlap
//! starts (step 2), each member that was clustered in the window before takes
//! back the velocity it had before that window's update and is predicted
//! again from it (with automatic k only a member whose velocity that update
//! reversed, a negative dot product with the one before: see Limitations,
//! automatic k and the clustering seed): in that window the two clusters touched (their predicted
//! hulls meet now) and k-means' cut between them moved both centroids towards
//! each other, so that tracking began on a velocity pointing at the other
//! object (on `crowd` a hand tracked with the box, or the disc with a hand,
//! drifted 20-25 px onto the other within a few windows, and the two ids
//! changed places). Measured (16 seeds of `crowd`, k = 5; label id switches,
//! accuracy, MOTA): before 159, 0.883, 0.869 (min 0.74); both 143, 0.893,
//! 0.894 (min 0.78); the overlap's start alone 139, 0.890, 0.866 (min 0.72,
//! its velocities from before the start are themselves the jumps after the
//! previous overlap); the end alone 175, 0.869, 0.832; taking back two windows
//! at the start 163, 0.864, 0.825. `hands` seeds 1-4: switches 2 -> 0 (seed
//! 1, see `tests/track_sim.rs`), MOTA 0.970 either way; `cars` k = 4 / 5: 0
//! switches, MOTA 0.955 / 0.961 -> 0.956 / 0.962. Without noise removal
//! (`crowd` seeds 1-6, `cars` 1-4, k = 5): accuracy 0.447 -> 0.457 and 0.702
//! -> 0.715, switches 135 -> 111 and 42 -> 28, MOTA 0.579 -> 0.575 and -0.51
//! -> -0.62. Automatic k has the end's rule only (`crowd` seeds 1-8: accuracy
//! 0.757 -> 0.784, MOTA 0.611 -> 0.615, switches 139 -> 122; `hands`, `cars`
//! unchanged); the start's on top took `crowd` to 0.756 and MOTA 0.586, and a
//! `cars` seed to one switch.
//!
//! # The state machine ([`Tracker`])
//!
//! Each live object (track) is, in each window, in mode `Clustering` or
//! `Tracking` ([`evtrack_core::TrackMode`]). With `dt` the time between this
//! window's centre and the previous one's:
//!
//! 1. **Prediction.** Every track's centroid is predicted as `c + v dt` and its
//!    hull as the last hull translated by `v dt`.
//! 2. **Overlap (hybrid only).** For every pair of tracks, `r` of their
//!    *predicted* hulls. A pair that was not overlapping starts overlapping when
//!    `r >= overlap_enter` (0.05); an overlapping pair stays so while
//!    `r > overlap_exit` (0.0, i.e. until the predicted hulls are disjoint or only
//!    touch) — hysteresis. Overlapping pairs are joined into groups (connected
//!    components). Safety valve: when a pair has overlapped for
//!    `max_tracking_windows` (30) windows in a row, it is forced back to
//!    clustering and may not re-enter tracking until its ratio has first
//!    dropped to `overlap_exit`. The count is the pair's own: counted as the
//!    windows a member had been tracked in a row, a hand tracked with the
//!    other hand from window 38 met the box at 58 and that pair was forced
//!    out at 68, mid-crossing, with automatic k (no three-object rule below):
//!    the box's track slid onto the hand, which then carried two ids to the
//!    end (`crowd` automatic k, 120 frames, 16 seeds: accuracy 0.926 -> 0.936,
//!    minimum 0.887 -> 0.932, MOTA 0.957 -> 0.975, CLEAR-MOT id switches 22 ->
//!    16, 5 ids on 12 -> 16 seeds; 190 frames 0.918 -> 0.942, MOTA 0.948 ->
//!    0.976, switches 37 -> 19; fixed k = 5 0.9364 -> 0.9369, 190 frames label
//!    switches 51 -> 49; `cars`, `hands` unchanged). Applying the
//!    three-object rule to automatic k instead: seeds 8 and 9 mended, but the
//!    silhouette's k for the clustered tangle of the two hands, the disc and
//!    the ellipse broke seeds 3 and 14 (0.69, 0.83). With fixed k, the members of a pair that
//!    starts overlapping take back their last clustered window's velocity
//!    update and are predicted again ("Velocity" above); with automatic k
//!    those whose update reversed their velocity.
//!
//!    *Seen apart* (after noise removal): a tracked group whose points (those
//!    step 3 gave it) held two or more linked components (step 4) of at least
//!    50 body points each was two objects apart in the image, whatever its
//!    predictions say: in the next window its pairs end, and may not start
//!    again before their predicted hulls have separated or their clusters lie
//!    mostly in one linked component again (the objects touch); clustering,
//!    warm from the predictions, finds each object where it is meanwhile. A
//!    constant-velocity prediction lags an object on a curved path: on
//!    `crowd` the disc (on a circle) tracked with a hand was predicted 24 px
//!    behind itself after 15 windows, ran into the ellipse's predicted hull,
//!    and the ids of the two changed places or went for good. `crowd` (16
//!    seeds, k = 5): accuracy 0.893 -> 0.911 (min 0.838 -> 0.901), MOTA 0.894
//!    -> 0.937 (min 0.78 -> 0.86), label id switches 143 -> 120, 5 ids on
//!    every seed (14 before); 190 frames (seeds 1-8) accuracy 0.793 -> 0.911,
//!    MOTA 0.820 -> 0.939, switches 137 -> 82; automatic k (seeds 1-8)
//!    accuracy 0.784 -> 0.834, MOTA 0.615 -> 0.839, 6-10 ids instead of 7-14;
//!    `cars` and `hands` unchanged. Ending the pairs without holding them
//!    back: 111 switches, but accuracy 0.908 (min 0.855) and MOTA 0.928 (min
//!    0.79); holding them back until the predicted hulls separate only (as
//!    after the valve), as first made: the disc and the ellipse, seen apart
//!    just before they met, were clustered through their whole overlap
//!    (frames 91-97) and k-means mixed them; releasing the hold once they
//!    touch: 120 -> 110 switches, accuracy 0.911 -> 0.912, MOTA 0.937 either
//!    way; 190 frames 160 -> 150 switches, accuracy 0.921 either way;
//!    automatic k accuracy 0.834 -> 0.874, MOTA 0.839 -> 0.852, 6-9 ids.
//!    Without noise removal `crowd` went 0.457 -> 0.414, not kept.
//!
//!    *Touch test* ([`TrackerParams::entry_touch_px`], default 0: off): when
//!    set to `n > 0`, a pair that was not overlapping may start only if, in
//!    the previous window's labels, at least `n` pixels of one of the two had
//!    an 8-neighbour labelled with the other (their clusters touched; k-means
//!    splits two merging objects along a cut, whose two sides touch). It was
//!    made for hulls that included the scattered noise near an object (on
//!    `crowd` 2-3 times the true hulls, before the body points of step 4),
//!    whose predictions met while the objects were still apart. When no
//!    label grid was kept for the previous window (no pair was close), the
//!    test does not apply. It applies to entering only, not to staying.
//!
//!    With fixed k, only tracks seen in the previous window (`missed == 0`)
//!    take part (a track that got no point cannot occlude), and a group of
//!    three or more objects is not tracked but clustered (velocity prediction is for a
//!    crossing pair; in tangles it drifts and pauses clustering for most of
//!    the scene). A tracked object that receives no point counts as missed.
//!
//!    Predicted (not observed) hulls are used because partitioning algorithms
//!    such as k-means never produce overlapping hulls: two objects that merge
//!    are split along a line, so the overlap can only be seen coming.
//!
//!    2b. **Edge measurement** (while tracking, [`TrackerParams::edge_margin_px`],
//!    3 px; 0 turns it off). Constant-velocity predictions drift on curved
//!    paths (the hands' vertical bob) and lag accelerating objects, and near
//!    the crossing the drift is as large as the objects' true separation.
//!    Every clustered object keeps an edge template: its robust extent (on
//!    each of x and y, where the 100th point is reached counting in from
//!    either side, so a few stray pixels move it by a pixel or two, not out to
//!    them) relative to its centroid.
//!    While a group is tracked, the robust extent of the points within the
//!    margin of the members' predicted boxes is the union of their
//!    silhouettes, which contains every member even when one hides the other:
//!    a member whose predicted edge (predicted centroid + template) sticks out
//!    of it on a side is moved back onto it (at most the margin per window),
//!    and its velocity is updated on that axis from the corrected position.
//!    Members inside the union are not moved (which object makes an edge is
//!    ambiguous at a crossing; pulling the outermost out to the edge turns
//!    crossings into bounces). A member is measured only while its predicted
//!    box holds at least half the points its template's box held (an object
//!    that left the view is not pulled into the others), not on a side where
//!    its prediction reaches within the margin of the sensor's border (the
//!    object may be partly out of view), and a group only
//!    while every member's predicted step per window is at most a quarter of its
//!    template's width and height after noise removal, a tenth without (faster
//!    "objects" are clusters jumping between objects, as in tangles, whose
//!    prediction is left alone; without noise removal the extents hold the
//!    noise around the objects, and a quarter there took `crowd` k-means
//!    "with noise" from 47.4 to 32.1 % in the repro). With a
//!    tenth, as first set, the low-contrast disc of `crowd` (0.17 of its size
//!    per window, on a circle) was never measured: tracked in a pair with a
//!    hand it coasted straight on while it turned, lost its points and came
//!    back under new ids (`crowd`, 16 seeds, k = 5: accuracy 0.829 -> 0.883,
//!    MOTA 0.832 -> 0.868, 6 -> 5 ids on 15 seeds; automatic k, seeds 1-8:
//!    MOTA 0.51 -> 0.58; a fifth measured alike, a third the same as a
//!    quarter; `cars` MOTA 0.944 -> 0.955 with k = 4, `hands` unchanged).
//!    The corrected centroid and the hull translated
//!    with it are the track's state and the next prediction starts from them,
//!    so the overlap ends when the corrected predictions separate.
//!    A member without a template (its last clustered window held fewer than
//!    400 of its points) is not measured, but the others of its group are (its
//!    predicted hull box stands in for its size in the plausibility test).
//!    Measured: with the whole group left unmeasured, as first set, `crowd`
//!    seed 12's box, clustered for one window inside a hand just after it
//!    turned (too few points for a template), was tracked with the hand for
//!    20 windows with neither measured: both coasted on stale velocities (the
//!    box 64 px from where it was), and when they came apart the box, the
//!    ellipse and the disc took each other's ids for good. With the hand
//!    measured: seed 12 accuracy 0.870 -> 0.920, MOTA 0.76 -> 0.90, 6 -> 5 ids
//!    (`crowd` 16 seeds: accuracy 0.9227 -> 0.9261, MOTA 0.950 -> 0.960,
//!    switches 53 -> 51; 190 frames: 0.9274 -> 0.9348, MOTA 0.954 -> 0.960;
//!    the other seeds, `cars`, `hands` and automatic k unchanged).
//!
//!    *Lead.* One forward pull: when at least 100 points (outside the other
//!    tracks' predicted boxes) lie beyond every member's predicted hull box on
//!    a side, within two margins of it, something of the group moved out
//!    farther than predicted there, and the member whose predicted box is
//!    outermost on that side and that advances towards it faster than every
//!    other member (by 1 px per window or more) is moved forward by the
//!    margin (and its velocity updated on that axis). A constant-velocity
//!    prediction lags an object that accelerates on a curve: on `crowd` the
//!    disc, tracked with a hand while speeding up on its circle from 45 to
//!    168 px/s, fell 24 px behind its prediction, and its leading half went
//!    to the ellipse's cluster ahead of it (frames 88-90, 15 of 16 seeds).
//!    The 100 points beyond every predicted box keep the robust extent's
//!    bias out of it (two overlapping objects' union reaches its 100th point
//!    farther out than either's template, so the outermost would always be
//!    pulled); the relative advance keeps objects that move together out of
//!    it (with any positive advance `crowd` seed 10's two hands, both going
//!    down, 0.2 px per window apart, took each other's ids for good); the
//!    other tracks' boxes keep a third object's edge out of it (counted, a
//!    hand was pulled into the box beside it, seed 9). `crowd` (16 seeds,
//!    k = 5): label id switches 110 -> 89 (the disc meeting the ellipse: 15
//!    seeds -> 0), accuracy 0.9116 -> 0.9119, MOTA 0.937 -> 0.942; but seed
//!    12 0.903 -> 0.866 (MOTA 0.86 -> 0.75, 6 ids): four pulls in its whole
//!    run, two at the hands' crossing (window 48), sent the box on another
//!    path into a turn at window 63 that the pair's restart took back, and
//!    it coasted inside a hand's silhouette. 190 frames (16 seeds): accuracy
//!    0.921 -> 0.917 (seed 12 0.80), MOTA 0.941 -> 0.948, switches 150 ->
//!    129; automatic k (seeds 1-8): accuracy 0.874 -> 0.882, MOTA 0.852 ->
//!    0.868, switches 87 -> 74; without noise removal (seeds 1-6) 0.480 ->
//!    0.496, MOTA 0.596 -> 0.587; `cars` and `hands` unchanged (0
//!    switches). A strip of one margin found no lead (a ring's leading arc is
//!    sparse); three margins: 83 switches, but automatic k MOTA 0.853.
//! 3. **Attribution.** If any group exists, every point goes to the track whose
//!    predicted hull is nearest (distance 0 inside the hull); among hulls at
//!    equal distance (e.g. a point inside two hulls) the nearest predicted
//!    centroid wins. A point so given to a grouped track is then checked
//!    against the previous window's labels moved with each member of its group
//!    (motion compensation): a member votes when the point minus that member's
//!    displacement this window (predicted, edge-corrected) falls on a pixel it
//!    labelled in the previous window; exactly one vote gives the point to that
//!    member, otherwise the nearest-hull choice stands. Each object's labelled
//!    region thus moves with its own velocity through the overlap instead of
//!    being re-split by the line between two predicted centroids every window.
//!    *Local flow* (when [`WindowInput::times`] are given, as the pipeline
//!    does: each point's mean event time in the window): where no single vote
//!    decides, the plane fitted to the event times of the points in the 5 x 5
//!    pixels around the point (at least 6) gives the time gradient `g` (s/px);
//!    an edge moving at velocity `v` sweeps pixels at `t0 + n . x / (n . v)`
//!    (`n` its normal), so `g . v = 1` for its own object's velocity whatever
//!    the edge's direction. The member whose velocity gives `|g . v - 1|` at
//!    most 0.5, and 0.5 below every other member's, takes the point (an edge
//!    along the motion, or members moving alike, decide nothing). Objects
//!    that cross while moving differently are then told apart by their edges'
//!    motion where they coincide (on `crowd` the two hands' full coincidence,
//!    a hand and the box, the disc and the ellipse). Measured (each with every
//!    rule above): `crowd` (16 seeds, k = 5) label id switches 89 -> 61,
//!    accuracy 0.912 -> 0.920, MOTA 0.942 either way; 190 frames 129 -> 73,
//!    0.917 -> 0.925; automatic k (seeds 1-8) 74 -> 52, 0.882 -> 0.890;
//!    `hands` 0.9437 -> 0.9446; `cars` 0.981 either way, 0 switches; without
//!    noise removal `crowd` 0.496 -> 0.488 but 98 -> 93 switches, `cars` 0.715
//!    -> 0.719. Asking the flow first and the vote only where the flow does not
//!    decide: `crowd` 63 switches with a tolerance of 0.4 (51 with no
//!    tolerance, but `hands` 0.930), and the tracker's time 60 % above the
//!    vote-first order's (15 %, every grouped point fitted); tolerance 0.4:
//!    `crowd` 71 switches; 0.6: 57, `hands` 0.9433. Measured and not kept:
//!    the flow also moving points between the clusters k-means cut (of tracks
//!    whose predicted hulls both hold the point): `crowd` 62 switches,
//!    accuracy 0.920 -> 0.920, MOTA 0.942 -> 0.939 (seeds traded: 12 mended,
//!    9 lost), and only for tracks tracked the window before: 0.914. The
//!    mean times' gradients are flattened (the window cuts each pixel's
//!    events at its ends, so the mean times crowd towards its middle): a
//!    velocity fitted to them comes out 1.2-1.5 times too fast, which the
//!    tolerance absorbs here; the velocity of a tracked object is fitted to
//!    the first event times instead ("Velocity").
//!    Points that land on a grouped track get its id (mode `Tracking`:
//!    clustering is paused for the group; the track's centroid and hull are
//!    the predicted, edge-corrected ones). The other points form the
//!    clustering pool. After noise removal (the stray-point rule on), a
//!    point farther than half of `gate_px` (30 px) from the predicted hull of
//!    the grouped track it is nearest to is no tracked object's: label 0, not
//!    counted as the track's point (so a tracked pair coasting off the sensor
//!    gets none and ends, step 5), and not the pool's either (clustered, such
//!    points became tracks). `cars` (8 seeds, k = 4 and 5): id switches 3 and
//!    3 -> 0 and 0 (the first events of a car entering where a tracked pair
//!    had just left took the pair's id), accuracy 0.980 / 0.981 -> 0.981 /
//!    0.981; `crowd` (16 seeds) switches 187 -> 178, accuracy 0.823 -> 0.824,
//!    MOTA 0.828 either way; `hands` (repro, 3 seeds) 94.28 -> 94.30 % with
//!    k-means, but 92.74 -> 91.87 % with CURE, whose predictions drift
//!    farther; a reach of 15, 45 or 60 px measured alike (`cars`
//!    0 switches, `crowd` accuracy 0.820-0.824); giving those points to the
//!    pool instead: `crowd` accuracy 0.76, MOTA 0.80. Without noise removal
//!    every point stays some object's, as in the paper's "with noise"
//!    scenario.
//!    *A grouped object's strip* (after noise removal): a point whose nearest
//!    predicted hull is a free track's, but which exactly one grouped track's
//!    previous pixels, moved by its displacement, hold (and that free track's
//!    do not), within the reach above of the grouped track's predicted hull,
//!    is the grouped track's. A tracked object's predicted hull lags it on
//!    one side when its velocity is off: on `crowd` a strip of hand A, tracked
//!    with the box, lay nearer the ellipse's hull, went to the ellipse's
//!    cluster, and the three objects' ids mixed (seed 11: 5 label switches).
//!    With step 5's *parts of a tracked object* (its linked components), measured
//!    (k = 5, 32 seeds, 120 frames): accuracy 0.9367 -> 0.9381 (min 0.925 ->
//!    0.934; 30 seeds up), label switches 46 -> 38, MOTA 0.985 -> 0.984 (one
//!    seed 0.970 -> 0.911: the runs part at window 36 by a velocity's third
//!    decimal, and the tangle of windows 65-82 went otherwise); 190 frames
//!    0.9429 -> 0.9439, switches 48 -> 40, MOTA 0.990 -> 0.989; automatic k
//!    0.9357 -> 0.9378 (min 0.897 -> 0.930), MOTA 0.978 -> 0.979; 190 frames
//!    0.9416 -> 0.9430 (min 0.917 -> 0.938); `cars`, `hands` unchanged.
//!    Each alone: this rule 0.9374 (automatic k: two seeds 6 ids, the strip
//!    left in the ellipse's cluster split off as a sixth track, until step 5's
//!    motion split waited for the cluster to part from tracked objects), step 5's
//!    0.9373 (automatic k 0.931, one seed 0.77). Without noise removal
//!    neither applies (`crowd` MOTA 0.946 -> 0.938 with them). Other
//!    algorithms (`crowd` 190 frames, k = 5, 6 seeds): BIRCH 0.9413 ->
//!    0.9416, minibatch 0.9353 -> 0.9362; GMM, whose runs vary 0.72-0.94 from
//!    seed to seed either way, 0.854 -> 0.831 (seeds 2 and 3 down, 4 up; the
//!    repro's seed 93.05 -> 92.80 %).
//! 4. **Clustering the pool.** `k` = (fixed k) minus the grouped tracks, or the
//!    silhouette choice over the automatic range, made on the pool's body
//!    points (below) as the fit is; in hybrid mode the range starts at no
//!    fewer than the tracks seen last window whose predicted hulls hold at
//!    least 50 of the pool's body points (two objects that meet are still
//!    two: the silhouette chose one cluster for the two hands as they met,
//!    its centroid jumped 42 px, was taken as a velocity of 580 px/s and
//!    tracked off the sensor; `hands` with automatic k went from 0.54 to
//!    0.94 accuracy, the same as with k = 2). Such a k can still be one
//!    short when an object enters: if two of those tracks each hold 50
//!    body points of one fitted cluster that the other's predicted hull does
//!    not hold, the fit merged their objects and is made again, cold, with
//!    one cluster more (up to the range's top). On `crowd` an ellipse
//!    entering while the silhouette kept k at the tracks' number took, from
//!    the warm seeds, the cluster of the disc, whose object went to a hand's
//!    cluster: the disc lost its id and a hand carried two. Measured,
//!    automatic k (32 seeds, 120 frames): accuracy 0.932 -> 0.936 (min
//!    0.838 -> 0.897), MOTA 0.972 -> 0.978, label switches 52 -> 43; 190
//!    frames (24 seeds) 0.9421 -> 0.9425, switches 54 -> 43; `cars`, `hands`
//!    unchanged. Without the test on the points the other's hull does not
//!    hold, a track whose prediction had slid onto a hand "merged" with the
//!    hand's and the cold fit lost the box (`crowd` 190 frames seed 5: 6 ids).
//!    *Body points* ([`TrackerParams::body_neighbours`], 2; 0: every point
//!    is body): a point with at least 2 active pixels among its 8 neighbours
//!    (in the whole window) is in an object's body; the others are scattered
//!    noise that denoising kept (on the simulated `crowd`, 98 % of the
//!    object pixels are body and 86 % of the kept noise pixels are not;
//!    `cars` 99 % and 96 %, `hands` 99.9 % and 63 %). The fit
//!    sees the pool's body points only (when there are at least `k`), so
//!    that noise neither pulls centroids nor takes clusters; every other pool
//!    point then joins the cluster of the nearest fitted centroid. Every
//!    object's centroid, hull and edge template (step 2b) are those of its
//!    body points (of all its points when it has none), so hulls follow the
//!    objects instead of the noise around them (on `crowd` they were 2-3
//!    times the true hulls, and predicted hulls "overlapped" 50 px apart).
//!    *Parts* ([`TrackerParams::part_min_points`], 8; 0: off): of those body
//!    points, the ones in a linked component (the cells of the fragment rule
//!    below) holding fewer than 8 of the object's body points are left out
//!    of its centroid and hull, and the stray-point rule treats them as it
//!    treats non-body points. Some of the kept noise is body too (14 % on
//!    `crowd`, 37 % on `hands`, above: active neighbours by chance), in clumps
//!    of a few pixels spread over the sensor, and a cluster that took a few
//!    of them had a hull reaching across half the sensor on `crowd`.
//!    *Stray points* ([`TrackerParams::stray_px`], 3 px after noise removal,
//!    0 = off without it): a point that is not body and lies farther than
//!    that from its object's hull (clustered: the body hull; tracked, step
//!    3: the predicted hull) is noise, label 0; it still counts as the
//!    object's point for the scatter test and the counts.
//!    *Fragments* ([`TrackerParams::fragment_link_px`], 4 px; 0: off; hybrid
//!    only): a fixed k is an upper bound on the objects, and the
//!    clusters left over when fewer objects are in view split objects (a car
//!    in two halves whose majority flips, a hand in two); with automatic k
//!    the silhouette splits a car, vertical bands of events, into its bands
//!    (on `cars` 40-70 ids for five cars before the rule applied there, 5
//!    with it). The body points
//!    are chained into *linked components*: the sensor is cut into 4 x 4 px
//!    cells, and body points in the same or 8-adjacent cells are linked (so
//!    points at most 4 px apart on each axis always are, points 8 px or more
//!    apart only through others: it bridges the gaps between an object's
//!    edge and texture bands, 3-4 px on the cars, in one pass over the
//!    points and the cells). A component belongs to an object. Among the
//!    object clusters (not the scattered ones, below) of a window with two or
//!    more, each component that some cluster's body lies mostly in is
//!    *owned* by the largest of those clusters (ties: the first) or, when some
//!    of them are matched to tracks known *distinct* (below) from another of
//!    them, by each of those (objects that touch stay apart); a cluster whose
//!    body lies mostly in another component is an owner too where it holds at
//!    least 50 body points that were its track's in the previous window (most
//!    of them on its pixels then, moved by its displacement) and is known
//!    distinct from an owner: an object of separate parts (the box's edge
//!    bands, each its own component) keeps the part that touches another
//!    object (given to the hand whose component it joined, the box's centroid
//!    jumped to its far band and its track was lost: `crowd` 190 frames, 16
//!    seeds, k = 5, label id switches 49 -> 26, MOTA 0.989 -> 0.990; automatic
//!    k accuracy 0.9418 -> 0.9423, MOTA 0.976 -> 0.981, CLEAR-MOT switches 19
//!    -> 16, label switches 39 -> 26; 120 frames, `cars`, `hands` unchanged;
//!    without the previous window's pixels, any such part of 50 points:
//!    `crowd` k = 5 accuracy 0.937 -> 0.920). A body point in
//!    a component owned by its own cluster alone stays; in a component owned by
//!    others it goes to the owner, and among several owners (its own cluster
//!    among them or not) the
//!    motion-compensated vote of step 3 decides (the owner whose track's
//!    pixels of the previous window, moved by its displacement this window,
//!    hold the point, when exactly one does and the previous window's labels
//!    were kept), else the owner whose cluster centroid is nearest (k-means
//!    often halves two cars as they first touch, and the nearest
//!    half-centroid alone gave half of one car to the other: `cars` k = 5
//!    seed 5, 10 id switches, 1 with the vote; a point of one of the owners
//!    that no single vote claims stays with it). The vote for the owners' own
//!    points: k-means cuts a large object touching a small one halfway between
//!    their centroids, inside the large one, and those columns had kept the
//!    small one's id (a hand and the box after their overlap on `crowd`); with
//!    it, `crowd` (120 frames, 16 seeds, k = 5) accuracy 0.9261 -> 0.9310, MOTA
//!    0.960 -> 0.970, label id switches 51 -> 26; 190 frames 0.9347 -> 0.9388,
//!    MOTA 0.953 -> 0.963, 65 -> 43; automatic k 0.8954 -> 0.9051, MOTA 0.850
//!    -> 0.883, CLEAR-MOT id switches 52 -> 29; `cars` with automatic k (8
//!    seeds) 0.9713 -> 0.9765; `cars` with k = 4 and 5, `hands`, and the other
//!    algorithms on `crowd` unchanged; on the street recording with k = 3 the
//!    two cars that meet at the end pass each other (before it they bounced
//!    back, each leaving with the other's id). The other points (not body,
//!    or in a component nobody owns) stay with their cluster, unless it owns
//!    no component (a fragment): then they go, as above, to the owner of the
//!    component its body lies mostly in. The clusters are then matched to the
//!    tracks anew. So a car in two halves is one object again, and a spare
//!    cluster that straddles the rear of one car and the front of the next is
//!    cut between them (merged whole into one of them, as this rule first
//!    did, it made that car's cluster reach into the other car, the two cars'
//!    clusters then joined as the cars touched, and one track lost its car:
//!    the one id switch per seed on `cars`, k = 4). Tracks are known distinct
//!    when in some window both were established (at least 50 body points,
//!    clustered or tracked) and in different components, or were tracked as
//!    an overlapping pair, and both have stayed established in every window
//!    since. Two objects that meet (crossing or passing) were apart before,
//!    so they stay two; a spare cluster's piece of an object goes back to it
//!    before the spare track can become established. Not in
//!    regular mode: it clusters each window alone (measured with it there
//!    too: `tests/track_sim.rs` `crowd_heavy`).
//!    *Entering objects* (with the fragment rule): after it, a linked
//!    component of a cluster other than the one its body lies mostly in, of
//!    at least 16 body points, that touches the sensor's border (within 2 px)
//!    and lies farther than half of `gate_px` from the predicted hull of the
//!    cluster's track is an object entering beside that one, and becomes a
//!    cluster of its own: a new object (step 5), or with fixed k and no slot
//!    to free, no object's (label 0) rather than the other's. k-means gave the
//!    first rows of `crowd`'s ellipse, entering at the top, to the nearest
//!    hand's cluster for one window (the hand's hull then reached the
//!    border), on 8 of 16 seeds: `crowd` k = 5 switches 168 -> 159, MOTA 0.868
//!    -> 0.869; automatic k (seeds 1-8) accuracy 0.724 -> 0.757, MOTA 0.584 ->
//!    0.611, switches 154 -> 139 (one more id on 6 seeds); `cars`, `hands` and
//!    every run without noise removal unchanged. Not touching the border is
//!    not enough: without that condition automatic k on `hands` split hands
//!    into 4-9 ids (accuracy 0.94 -> 0.82). First made only while fixed k had
//!    a slot (live tracks and unmatched clusters below k): on `crowd` (190
//!    frames) seed 3 a ghost track coasting on noise held the fifth slot, the
//!    ellipse grew inside a hand's cluster, took that hand's track and the
//!    hand a new id (accuracy 0.83); without the condition the ellipse's
//!    cluster ends the ghost (step 5) and takes its slot: 16 seeds of 190
//!    frames accuracy 0.915 -> 0.921 (every seed 0.91-0.92), MOTA 0.936 ->
//!    0.941; without noise removal (`crowd` seeds 1-6) 0.457 -> 0.480; the
//!    120-frame runs unchanged. Such a part within half of `gate_px` of the
//!    predicted hull of a track that no cluster continues this window is
//!    that track's object instead (the nearest such track's): with automatic
//!    k, as `crowd`'s ellipse left at the bottom, the silhouette's k had no
//!    cluster for its last few dozen points in view, the fit gave them to a
//!    hand's cluster, and they started a track, the sixth id on 10 of 16
//!    seeds. Measured, `crowd` automatic k (16 seeds): ids 6.4 -> 5.5 a seed
//!    (5 on 10 seeds), MOTA 0.951 -> 0.955, label id switches 71 -> 55,
//!    accuracy 0.9257 -> 0.9258; fixed k, `cars` and `hands` unchanged.
//!    *Scattered clusters are not objects* ([`TrackerParams::min_adjacent`],
//!    0.5; 0 turns it off): a cluster of at least 16 points in which fewer
//!    than half of the points (a deterministic sample of at most 64) have an
//!    active pixel among their 8 neighbours, and fewer than 50 body points
//!    (`ESTABLISHED_POINTS`; with `body_neighbours` above 0), is noise that
//!    denoising left, not an object: its points stay unattributed (label 0), it is not matched
//!    to a track and starts none (its slot's track gets no point this
//!    window). The edges of a moving object are contiguous (measured 0.8-1.0
//!    on the hands, cars and crowd objects), while uniform noise that makes a
//!    fraction `q` of the pixels active gives `1 - (1 - q)^8`, 0.5 only at
//!    `q` = 8.3 %, about twice the simulator's indoor default (1.2 Hz per
//!    pixel over a 40 ms window); the noise clusters of the simulated scenes
//!    measure 0.1-0.4. This matters with a fixed k above the number of
//!    objects in view: the spare clusters land on such noise, and before
//!    this rule they became tracks whose sensor-wide hulls "overlapped" real
//!    objects and paused their clustering. With automatic k the clusters of
//!    noise that pass it (their adjacency 0.47-0.57 where denoising left
//!    clumps) are most of its extra ids (`crowd` seed 1: 3 of the 4 extra,
//!    9 ids for 5 objects, each a few windows long). Measured and not kept: the
//!    threshold at 0.65 (automatic k `crowd` seeds 1-8 accuracy 0.882 ->
//!    0.821, `cars` 0.975 -> 0.961); requiring 30 % body points as well
//!    (those clumps hold 10-27 %, objects and their clusters with noise 40 %
//!    or more): 6-7 ids instead of 7-9 on seven of the eight seeds, MOTA
//!    0.868 -> 0.869, but accuracy 0.882 -> 0.870 (seed 2 0.889 -> 0.793:
//!    without the noise track one cluster fewer, and the box's cluster went
//!    to a hand); fixed k unchanged. The body points' clause: the fit sees
//!    only a window's body points, and the others take the nearest fitted
//!    centroid's cluster, so a cluster of an object's sparse part gathers many
//!    scattered points (`crowd` 120 frames, automatic k, clustering seed 0,
//!    seed 5, window 74: the disc's top, 271 body points of 592, 26 of a
//!    64-point sample adjacent, was dropped as noise; the disc's track took
//!    the palm of the hand it touched and drifted off, 6 ids). With it:
//!    `crowd` automatic k (32 seeds) 0.9349 -> 0.9374 with clustering seed 0
//!    (6 ids on seeds 2 and 5 -> seed 2 only), 0.9381 -> 0.9383 with the
//!    scene's seed (5 ids on all), 190 frames 0.9370 -> 0.9416 (18 seeds) and
//!    0.9433 -> 0.9434 (16); `cars` automatic k (24 seeds) 0.9796 -> 0.9845,
//!    MOTA 0.952 -> 0.958, held-out seeds 25-32 0.9807 -> 0.9845; fixed k
//!    `cars` k = 4 0.9812 -> 0.9841 and k = 5 0.9813 -> 0.9839 (their MOTA
//!    0.959 -> 0.957 and 0.961 -> 0.958: a few more predicted states at the
//!    border, cars entering or leaving; the reproduction's `cars` table,
//!    hybrid k-means, 98.21 -> 98.66 % per window, MOTA 96.20 -> 95.38 %),
//!    `crowd` k = 5 0.9382 -> 0.9384,
//!    `hands` 0.9447 -> 0.9449; the street and DVXplorer recordings keep
//!    their ids. *Hybrid:* when `k` equals the
//!    number of non-grouped tracks, the fit is warm-started from their predicted
//!    centroids (or previous centroids, [`TrackerParams::warm_from_predicted`])
//!    With fixed k, a warm centroid with no pool point within `gate_px` (its object left
//!    the view) is reseeded at the pool point farthest from the other seeds
//!    (the farthest-point step of k-means++), so it does not drag a cluster
//!    across the sensor. *With fixed k every fit* (warm or cold), *with
//!    automatic k the cold fits* (a warm fit keeps cluster `i` for track `i`,
//!    gated as below but for the leaving test)
//!    are matched to the non-grouped tracks by an optimal
//!    assignment (Hungarian, [`evtrack_core::hungarian`]) on the distance between
//!    cluster centroid and predicted track centroid (so a warm fit that
//!    swapped two objects does not swap their ids). *Gate* (with automatic k
//!    for every fit, and with fixed k in hybrid mode; regular mode with
//!    fixed k, the paper's baseline, carries ids by the assignment alone): a
//!    match whose cluster centroid lies farther than `gate_px` (60 px) from
//!    the track's predicted centroid, from its predicted hull and from its
//!    hull of the last window it had points is refused, and the cluster is a
//!    new object (step 5; on automatic k's warm fits, where it keeps an object
//!    that enters while a clump's track coasts far away from taking that id,
//!    no change on `hands`, `cars`, `crowd` or the street recording). So a slot's track whose object left or vanished
//!    does not hand its id to an object entering elsewhere, while a large or
//!    fast object's cluster may move by more than 60 px between windows
//!    (it stays on or near its predicted hull), and a track that coasted on a
//!    wrong velocity (one bad clustering window makes one: a cluster that
//!    jumped to noise and back) still finds its object where it was last
//!    seen. With automatic k the matching is a cascade: first the clusters
//!    against the tracks seen last window, then the clusters left against the
//!    tracks missing since earlier (a track coasting without points does not
//!    take an object from the track that followed it). A matched track takes the
//!    cluster's centroid and hull, updates its velocity (not while leaving,
//!    step 5), mode `Clustering`.
//!    After an overlap ends, this is exactly "clustering resumes, warm from the
//!    tracked centroids".
//! 5. **Entering and leaving.** *Both* (hybrid, and automatic k; not regular
//!    mode with fixed k, as for the gate): a track that gets no point and whose
//!    coasted centroid lies off the sensor has left the view and ends
//!    (reported in [`WindowOutput::ended`]); with fixed k so does one whose
//!    hull is at the sensor's border after more than `max_missed` windows
//!    without points (an object that stood at the border and vanished there
//!    coasts on the sensor and would take the next object to enter; found when
//!    a car leaving whose last sliver in view came back after a window without
//!    points restarted its velocity at 0, coasted at the border for 20 windows
//!    and took the next car to enter there: `cars` k = 4, 24 seeds, 4 ids on
//!    one seed -> 5 on all, accuracy 0.9764 -> 0.9772, min 0.959 -> 0.970;
//!    k = 5, `crowd`, `hands` unchanged; CURE, whose `crowd` runs are chaotic
//!    (accuracy about 0.41, 15-21 ids), 0.412 -> 0.425 on 6 seeds, the repro's
//!    seed 46.85 -> 41.97 %; that car's velocity now stands, see "Velocity";
//!    with automatic k such a track ends in step 6 anyway). A track in clustering mode that
//!    is predicted off the sensor is *leaving*: it is matched only to a
//!    cluster whose centroid lies on its predicted hull or, after noise
//!    removal, on the path that hull swept along its velocity over the last
//!    `gate_px` (without it, clusters of noise on that path kept leaving tracks:
//!    `cars` "with noise", k = 5, seeds 1-4, accuracy 0.70 -> 0.62; its object's last
//!    part in view, which lags behind the prediction as the object leaves;
//!    the gate's 60 px around its last-seen hull at the border took the next
//!    car to enter there, beside the path; not in a warm fit with automatic k,
//!    where cluster `i` continues track `i`: measured there, `crowd` MOTA 0.47
//!    -> 0.44), and when it is, its velocity stands (the centroid of the part
//!    still in view is no measurement of its motion: measured from the
//!    predicted centroid it turned a car leaving at 118 px/s into one coming
//!    back at 234 px/s). A grouped (tracked) pair predicted off the sensor
//!    takes the points within reach of its predicted hulls (step 3) and
//!    ends once it gets none. The swept path (measured against the predicted
//!    hull alone, 8 seeds each): `cars` with the edge measurement of step 2b
//!    at a quarter, 3 + 3 id switches (k = 4, 5) -> 0 (when a leaving pair's
//!    partner ended first, the other, clustered again, predicted 30 px past
//!    its car's last part in view, lost it to a new track); at a tenth 0 -> 0
//!    and `crowd` 178 -> 171 switches, MOTA 0.828 -> 0.832; automatic k (with
//!    both) `cars` 14 -> 0 switches.
//!    `cars` with k = 5 (the repro's k, five cars), seeds 1 and 2, every
//!    algorithm: BIRCH 0.83 / 0.82 -> 0.97 / 0.92 accuracy, minibatch 0.93 /
//!    0.83 -> 0.93 / 0.93, each with its fifth id back (the car that entered
//!    had taken the id of the one that left); k-means, GMM, CURE and the
//!    `crowd` and `hands` scenes unchanged. An unmatched cluster of fewer
//!    than 16 points starts no track, its points stay label 0 (with a fixed k
//!    above the objects in view the spare clusters land on a few isolated
//!    noise pixels, whose tracks would coast on for the rest of the run); nor
//!    does one whose largest linked component (the cells of step 4) holds less
//!    than 30 % of its body points: noise that the noise removal kept, spread
//!    over a region in clumps that each pass the scatter test (on `crowd`, while
//!    the objects were tracked, such a cluster with a hot pixel took an id).
//!    Measured: `crowd` with automatic k (16 seeds) 7.8 -> 6.6 ids a seed for 5
//!    objects, MOTA 0.883 -> 0.898, label id switches 80 -> 76, accuracy 0.9051
//!    -> 0.9054; without noise removal `crowd` k = 5 (8 seeds) accuracy 0.606 ->
//!    0.701, MOTA 0.763 -> 0.932, label id switches 69 -> 23, `cars` k = 5
//!    0.748 -> 0.748 with 45 -> 35 ids, `crowd` with automatic k 0.488 -> 0.463
//!    but MOTA -0.40 -> 0.39 (28-43 -> 9-25 ids); after noise removal fixed k,
//!    `hands`, `cars` and the street recording unchanged; shares 0.2 / 0.4 / 0.5
//!    on `crowd` with automatic k: MOTA 0.889 / 0.892 / 0.892, accuracy 0.9051 /
//!    0.8998 / 0.8998. In the repro's "with noise" rows (one seed each) most
//!    cells rose (`crowd` k-means 66.5 -> 71.4 %, GMM 42.2 -> 50.7, `cars` GMM
//!    69.8 -> 74.8), but `crowd` BIRCH fell 71.6 -> 56.8.
//!    Nor does a sparse one: fewer than 0.01 body points per square pixel of
//!    their hull (objects' clusters, first seen or entering, measured 0.029 and
//!    above on `hands`, `cars` and `crowd`; noise clumps over a region 0.004-0.005:
//!    on `crowd` over 190 frames, once the ellipse had left, the free fifth slot
//!    of k = 5 took such a clump from window 140 on 6 of 16 seeds, and the track
//!    coasted on to take others). Measured: `crowd` 190 frames (16 seeds) MOTA
//!    0.982 -> 0.989, 6 ids on 6 seeds -> on 2, accuracy 0.9422 -> 0.9427, label
//!    id switches 47 -> 51 (seed 6: without the clump's track, the box's events
//!    at the end, shared with a hand's in a tangle, flip between their ids);
//!    automatic k 5.5 -> 5.25 ids a seed, MOTA 0.955 -> 0.957; without noise
//!    removal `cars` k = 5 (8 seeds) 0.746 -> 0.756; 120 frames, `cars` and
//!    `hands` after noise removal unchanged.
//!    Nor does one with fewer than a quarter of its body points inside a
//!    surface: with at least 6 active pixels (its own included) in the 5 x 5
//!    around (the points step 3's local time gradient needs for its plane;
//!    with the body rule on, `body_neighbours` above 0).
//!    Objects' clusters, first seen or entering, measured 0.71 and above
//!    (`cars`, `crowd`, `hands`, the street recording); the noise clumps that
//!    the free slot of k = 5 or automatic k still took on `crowd` over 190
//!    frames, dense enough for the density above, 0.00-0.07 (a few active
//!    pixels each). Measured: `crowd` 190 frames (16 seeds) 6 ids on 2 seeds
//!    -> 5 on all, with automatic k 6-7 ids on 2 -> 5 on all (MOTA 0.981 ->
//!    0.982); without noise removal `cars` k = 4 (8 seeds) 19-31 ids -> 5 (6 on
//!    one seed), MOTA 0.258 -> 0.881, accuracy 0.760 -> 0.793, and `crowd` 6
//!    ids on one of 8 seeds -> 5; after noise removal 120 frames, `cars`,
//!    `hands` unchanged. The same share of body points with a local time
//!    gradient (the first events' times, after the window's first eighth)
//!    measured alike (`cars` without noise removal MOTA 0.887), but needs the
//!    times and refuses objects whose pixels all fired early in the window.
//!    In the repro's "with noise" rows `cars` rose 74.4-75.0 -> 79.3-80.3 %
//!    (CURE 48.0 -> 69.4); `crowd` and `hands` level, but after noise removal
//!    `crowd` CURE 47.9 -> 46.9.
//!    *Parts of a tracked object* (after noise removal, hybrid): a cluster's
//!    points in a linked component holding more of a grouped track's body
//!    points (step 3) than of the cluster's are that track's, except in the
//!    main component of a cluster that continues a track; an unmatched
//!    cluster lying mostly in such a component goes to that track whole
//!    (step 3's strip, measured there).
//!    Nor does an unmatched cluster with 90 % of its body points within 1 px of
//!    the predicted hull of a track that took another cluster: a part of that
//!    object, its points stay label 0 (on `cars`, k = 4 and 5, in the recording's
//!    last, half-length window the leading car's sparser events formed two
//!    unlinked edge bands; the rear one started a sixth track on 3 of 8 seeds).
//!    Measured: `cars` k = 4 and 5 (8 seeds) 6 ids on 3 seeds -> 5 on all,
//!    accuracy level (0.9770, 0.9774); `crowd` k = 5 (16 seeds) unchanged;
//!    automatic k 0.9196 -> 0.9257, MOTA 0.939 -> 0.951, CLEAR-MOT id switches
//!    26 -> 22; `hands`, `cars` with automatic k unchanged. Joining such a part to
//!    the track instead: `cars` 0.9777, but automatic k on `crowd` 0.9180; and
//!    before the motion split below it cost `crowd` k = 5 0.9310 -> 0.9302 (the
//!    disc, come apart from the box whose track it shared, lay inside that
//!    track's prediction for a few windows).
//!    *Fixed k:* at most k live tracks; a track
//!    without points coasts on its prediction (mode `Tracking`) until it leaves the view or
//!    its slot is taken;
//!    unmatched clusters start a track while fewer than k exist (first
//!    windows, or after a track left); should a cluster stay unmatched while k tracks live, the
//!    track without points that has been missing longest (ties: farthest
//!    from it; in hybrid mode only a track missing for at least 2 windows in
//!    a row, this one included, so that one window whose clustering gave an
//!    object's points to another cluster does not end its track) ends,
//!    freeing its slot for the cluster under a new id
//!    (reported in [`WindowOutput::ended`]; with no such track its points
//!    stay unattributed). *Automatic k:* an unmatched cluster starts a new track with the
//!    next unused id (ids are never reused); a track that gets no point for more
//!    than `max_missed` (5) windows in a row ends (reported in
//!    [`WindowOutput::ended`]); while missing it coasts on its prediction.
//!    *Tentative tracks* (`confirm_windows`, default 1: off): with
//!    `confirm_windows = n > 1` a track started after the first window with
//!    objects is tentative until it has had points in `n` windows in a row: its
//!    points are labelled 0, it is in no output (objects, overlaps, ended), it
//!    ends at its first window without points, and once confirmed it takes the
//!    next id (so ids stay dense). Measured with 2, `crowd` (120 frames, 16
//!    seeds, silhouette k): 6.0 ids a seed for 5 objects, against 6.6 (the
//!    one-window clumps a hand or the box sheds as they cross, each a track
//!    that coasted 5 windows; what is left are clumps seen in 2-4 windows),
//!    label id switches 76 -> 63, but MOTA 0.898 -> 0.892, CLEAR-MOT id
//!    switches 29 -> 34 and accuracy 0.9054 -> 0.8984 (every entering object's
//!    first window is lost, 0.14 % a seed; on seed 2 the run parts later, when
//!    a hand and the box cross, -11 %, on seed 8 +2 %); `cars` (8 seeds, each
//!    car entering once) accuracy 0.9765 -> 0.9721, MOTA 0.937
//!    -> 0.920; `hands` unchanged. Measured again once `crowd` had 5 ids on all
//!    32 seeds (120 frames, clustering seed 0): `crowd` 0.9384 -> 0.9383, MOTA
//!    0.982 -> 0.981, `cars` (24 seeds) 0.9845 -> 0.9824, MOTA 0.958 -> 0.951;
//!    it drops the held-out `crowd` seed 38's one-window clump (6 -> 5 ids),
//!    not BIRCH's seed 1 ghost (seen in two windows). So it is off by default (per-event accuracy,
//!    the paper's measure, decides the defaults) and there for a count of
//!    objects. With fixed k the slots bound the tracks, and it does not apply.
//!    *Born touching* (automatic k, whatever `confirm_windows`): a track started
//!    after the first window whose hull meets ([`Hull::meets`]: overlaps, touches
//!    or holds) the predicted hull of a confirmed track that lives on is tentative
//!    for at least two windows: such a cluster is more often a part the clustering
//!    cut off the object it touches than an object of its own, and as a track it
//!    was then carried through an "overlap" with that object. Measured: the real
//!    street recording 6 -> 4 ids (two parts cut off cars near its end, at windows
//!    50 and 53, each a standing track tracked with its car; gone), the DVXplorer
//!    sample 3 -> 2; simulated `crowd` (120 frames, 32 seeds: accuracy 0.9381, MOTA
//!    0.982; 190 frames, 16 seeds: 0.9433), `cars` (24 seeds: 0.9760, 0.934) and the
//!    held-out seeds unchanged, and fixed k (any scene) byte-identical.
//!    *Motion split* (hybrid, `motion_split`, default on): two objects that touch
//!    when first seen are one linked component, so one cluster (the fragment rule
//!    of step 4) and one track. Every clustered window (with fixed k, while fewer
//!    than k tracks live: with k tracked the halves cost nothing) cuts a track's
//!    body points in two by two-means (Lloyd's iterations, at most 12, until
//!    neither centroid moves by 0.1 px), warm from its last window's halves moved by the track's
//!    displacement (from the two ends of the principal axis at first; no history
//!    while its hull is within 2 px of the sensor's border, where the visible
//!    part of an entering or leaving object grows or shrinks). When over five
//!    clustered windows in a row each half held 50 body points or more, the
//!    halves' distance grew by 8 px or more (by the least-squares line through the
//!    windows, and from the first to the last), their spread (RMS distance from
//!    their centroids) by at most 0.35 of that (an object coming closer grows
//!    as a whole), and their separation vector kept within 7 px of its
//!    least-squares line on either axis (the two-means cut turning inside one
//!    object, or another object joining its cluster, makes it jump: on `crowd`
//!    190 frames, seed 7, a box's halves turned by 90 degrees, 9.6 px off the line;
//!    the touching disc and box are at most 5.9 px off it), the track splits:
//!    its points go to the nearer half, the half with more body points keeps
//!    the id, the other is a new track (with fixed k only while a slot is free),
//!    each with its half's velocity (the least-squares slope of its centroid),
//!    and the two are a distinct pair (step 4), so they stay apart while they
//!    touch. Measured, `crowd` (the disc and the box overlap from window 0):
//!    their ids part at window 5 (6 on one seed of 16) instead of 9-10, when they
//!    come apart; k = 5, 16 seeds, accuracy 0.9310 -> 0.9364, MOTA 0.970 ->
//!    0.985, CLEAR-MOT id switches 16 -> 15, label id switches 26 -> 26 (what is
//!    left of the structural switch: the disc's first windows carry the shared
//!    id); 190 frames (8 seeds) 0.9400 -> 0.9434, MOTA 0.973 -> 0.983; automatic
//!    k (16 seeds) 0.9054 -> 0.9196, MOTA 0.898 -> 0.939, id switches 29 -> 26.
//!    No split on `hands`, `cars` (fixed and automatic k, 8 seeds each), the
//!    street recording or the DVXplorer recording. Without the residual test
//!    (growth and spread alone) the box of seed 7 above split as a hand joined
//!    it, and with automatic k clusters that another object joined split on 5
//!    of 16 seeds: 190 frames MOTA 0.981, 9 CLEAR-MOT switches against 8.
//!    After noise removal no track splits while one of its linked components
//!    of 50 body points or more holds 50 of a grouped track's (step 3): a
//!    cluster touching a tracked object can hold a strip of it that moves
//!    apart from the cluster's own object (`crowd`, automatic k, seeds 8
//!    and 31: a hand's strip in the ellipse's cluster split off as a sixth
//!    track). Measured, automatic k (32 seeds): 120 frames 6 ids on 2 seeds
//!    -> on none, accuracy 0.9378 -> 0.9381, MOTA 0.979 -> 0.982; 190 frames
//!    6 ids on 3 -> 1, MOTA 0.983 -> 0.985; k = 5, `cars`, `hands` unchanged.
//!    Nor while such a component holds 50 body points of another clustered
//!    track: the halves of an object touching another are no evidence of two
//!    objects. On `crowd` 190 frames, automatic k, seed 18, the box's two-means
//!    cut turned as its motion did (its top and bottom edges, then its left and
//!    right ones: the separation grew 25 -> 37 px by the turn alone) while it
//!    touched a clustered hand; the box split, its old id went with a half onto
//!    the hand. Measured: that run (clustering seed 18) 0.9387 -> 0.9436, MOTA
//!    0.967 -> 0.987, 6 -> 5 ids, and with clustering seed 0 0.9379 -> 0.9427,
//!    0.953 -> 0.987, 7 -> 5 ids (automatic k 190 frames, 24 seeds, 0.9431 ->
//!    0.9433, no other run changed); crowd 120 frames automatic k (32 seeds, clustering
//!    seeds 1-32 and 0), k = 5 (32), 190 frames k = 5 (16), BIRCH automatic k
//!    (12), held-out seeds 33-40, `cars` automatic k, k = 4 and 5 (24 each),
//!    `hands` (8), the street and DVXplorer recordings: byte-identical labels.
//!    The cut turning with the motion away from other objects would still split.
//! 6. **The first window** with points (and any window after all tracks ended) is
//!    clustered cold.
//!
//! Regular mode runs steps 1, 4 and 5 only (no tracking, every fit cold).
//!
//! # Limitations (measured, `evtrack run` on the simulated scenes)
//!
//! - **Objects entering where another just left** were the last id switches
//!   on `cars` (one per seed on 3 of 8 seeds, k = 4 and 5, for one or two
//!   windows: car 4's first events, entering at the right border where cars
//!   1 and 3 had left side by side, went to their tracked pair, predicted off
//!   the sensor and still grouped), until the reach of step 3. Giving a
//!   leaving grouped track only the points on its predicted hull (the others
//!   to the pool or to none), and ending a group whose predicted hull lies
//!   wholly off the sensor, were measured before it: the pair's own last
//!   parts in view, off their predicted hulls, started ghost tracks (`cars`
//!   6-7 ids for 5), not kept.
//! - **Variants of the fragment rule measured and not kept.** Giving a
//!   touching pair's points to the owner whose predicted hull is nearest
//!   (ties by predicted centroid) instead of the vote, measured before the
//!   vote: `cars` 0 switches, but `crowd` (16 seeds, k = 5) MOTA 0.776
//!   against 0.817 with the nearest cluster centroid, and on seed 1 of
//!   `tests/track_sim.rs` 0.64 against 0.82 accuracy. A linked component of
//!   at least 50 body points that no cluster's body lies mostly in (on
//!   `crowd` seed 1 the ellipse entering at the top, clustered with a hand
//!   for four windows) split off as a cluster of its own, anywhere on the
//!   sensor: `crowd` MOTA 0.828 -> 0.796 and automatic k on `hands` 2 -> 4-7
//!   ids; only while fixed k has a free slot: `crowd` 0.803 (the kept rule,
//!   step 4's entering objects, asks for the border and for distance from the
//!   track's predicted hull). Ending coasting tracks after `max_missed`
//!   windows with fixed k ended a car's track (k = 5: 0.92 -> 0.85 on every
//!   seed, before the owners).
//! - **Long overlaps of objects moving the same way.** An overtaking on `cars`
//!   lasts about 30 windows, and the constant-velocity prediction of the
//!   tracked pair drifts (the edge measurement moves a member back only where it
//!   sticks out of the pair's union, forward only where its lead is seen
//!   beyond both, and one car hides the other's edges);
//!   with the component owners and the vote
//!   of step 4 each car finds its cluster again afterwards (no switch on
//!   seeds 1-3). Measuring a track's velocity after tracking from its last
//!   clustered centroid over the time since, instead of from the predicted
//!   centroid, was tried before those rules: `cars` k = 4 accuracy 0.947 ->
//!   0.953 (8 seeds), but `crowd` MOTA 0.78 -> 0.74 (16 seeds), not kept.
//! - **Drifting predictions in a tangle.** Before the edge measurement took
//!   steps up to a quarter of an object's size (step 2b), on `crowd` seeds 1
//!   and 3 a hand tracked in a pair with the low-contrast disc coasted on
//!   the velocity of the window in which their clusters first touched (k-means
//!   cut the two along a line and moved both centroids; its prediction
//!   ran 20 px above the hand), its hand's points went to the other hand's
//!   cluster, and the two hands' tracks swapped ids while approaching. Not
//!   kept: not updating a velocity from a clustered window whose step is
//!   above twice the smoothed speed plus 100 px/s (`crowd` MOTA 0.828 ->
//!   0.796, 16 seeds); restarting the prediction of a pair's member at the
//!   overlap's entry from its state in the last window its cluster was apart
//!   from the others' (its main parts in a linked component holding no other
//!   track's; up to 2, 3, 4 or 8 windows back): 171-183 switches against
//!   178 and MOTA 0.815-0.829 against 0.828 before the quarter, 182 against
//!   168 and MOTA 0.883 against 0.868 with it (it fixed those two seeds and
//!   broke others).
//! - **Many touching objects.** `crowd` (five objects, several in contact from
//!   the first window): ids move between objects 1-3 times per seed with
//!   k = 5 (18 on 16 seeds, 1 on 15 of them; 24 before step 3's grouped
//!   object's strip, seed 11 with 5; 51 before the owners' own points went by
//!   the vote, step 4), for one to a few windows, never for good:
//!   the disc and the box, overlapping in the first windows, are one linked
//!   component and one object until the motion split of step 5 parts them at
//!   window 5 (9 or 10 before it, when they came apart), so the disc's first
//!   windows carry the box's id (one switch on every seed); the hands' full coincidence (frame
//!   50: 10 seeds before step 3's local flow, 2 since); a hand and the box crossing (frames 67-82, 13 seeds
//!   before the owners' vote, 3 since:
//!   the hand's events take the box's id for two or three windows, as the
//!   ellipse comes near and the three-object rule of step 2 clusters them
//!   while they still overlap; keeping the pair tracked and clustering only
//!   the third, measured: accuracy 0.911 -> 0.906, MOTA 0.937 -> 0.921, and
//!   again with step 2b's lead: switches 89 -> 83, but accuracy 0.912 ->
//!   0.910, seed 3 0.917 -> 0.863; a pair whose established components'
//!   boxes nest (the box inside a hand's outline) not seen apart: no change,
//!   the seen-apart rule is not what ends these pairs; with step 3's local
//!   flow, no three-object rule at all (groups of three tracked): 61
//!   switches either way, accuracy 0.920 -> 0.918 (min 0.870 -> 0.829), MOTA
//!   0.942 -> 0.948; a tangle's members attributed as a tracked group (step
//!   3) but placed at the centroids and hulls of the points they got: 66
//!   switches, accuracy 0.902, MOTA 0.920); the
//!   disc meeting the ellipse (frames 83-98: 15 seeds before step 2b's lead,
//!   none since the local flow's velocity). 16 seeds:
//!   accuracy 0.938 (0.936-0.941; 0.937 and 0.925-0.941 before step 3's
//!   grouped object's strip, 0.931 before step 5's motion split), MOTA
//!   0.985 (0.970 before it; 0.926 and 0.960
//!   before the owners' vote), CLEAR-MOT id switches
//!   15, one a seed on 15 of 16, the disc and the box's first windows above (16 before
//!   the split; 19 and seed 12 at
//!   0.870 before step 2b measured the members beside one without a template:
//!   the box, tracked inside a hand, had left the three of them coasting; 34
//!   before session 21's rules, 18 before the lead), 5 ids on every seed;
//!   190 frames (16 seeds) accuracy 0.944 (0.943-0.945; 0.943 and 0.935-0.944
//!   before step 3's grouped object's strip, 0.939 before the motion
//!   split; 0.935 before the owners' vote, 0.927 with seed 12 at 0.81 before
//!   the template-less member), MOTA 0.990 (0.989 before step 4's separate parts, 0.982 before step 5's density, 0.972
//!   before the split), 5 ids on every seed (6 on 2 before step 5's local
//!   gradients),
//!   16 CLEAR-MOT and 20 label id switches (26 before step 3's grouped
//!   object's strip, 49 before the separate parts of step
//!   4's owners, 51 before step 2's per-pair limit, 47 before the density; 65 label
//!   switches before the vote); before the local flow's velocity 0.925 with 73; before
//!   the local flow 0.917 with 129; before the lead
//!   0.921 with 150; before the
//!   seen-apart rule of step 2 0.893 and 0.894 with 143 switches; before
//!   the windows next to an overlap stopped updating velocities
//!   ("Velocity") 0.883 and 0.869 with 159; before the quarter of step 2b
//!   0.824 and 0.828 with 6 ids on most; before the component owners 0.756
//!   and 0.777. Automatic k gives 5 ids for the five objects (120
//!   frames, 16 seeds: 5 on every seed; on 12, 5.25 a seed, before step 2's
//!   limit counted per pair; 5.5 before step 5's density, 6-8
//!   before a leaving object's last part went to its track, step 4; accuracy
//!   0.936, MOTA 0.975 (0.926 and 0.957 before the per-pair limit, 0.955 before
//!   the density, 0.951 before the last part);
//!   fewer ids with tentative
//!   tracks, step 5; 0.920 and 0.939 before the parts inside a prediction of
//!   step 5, 0.905 and 0.898 before its motion split; seeds 1-8: 0.907, 0.906
//!   before them; 0.907 and 0.894 before the
//!   linked share new tracks need, step 5; 0.896 and 0.865 before the
//!   owners' vote of step 4; 0.893 and 0.871 before step 2b's
//!   template-less member; before the local flow's
//!   velocity 0.890 and 0.868; before step 3's local
//!   flow 0.882 and 0.868; before the lead of
//!   step 2b 0.874 and 0.852; before the seen-apart
//!   rule 0.784 and 0.615; before the end of an overlap stopped updating
//!   velocities 0.757 and 0.611; before the entering objects of step 4 0.724
//!   and 0.584; before the quarter 0.650 and 0.513; before the owners 0.577
//!   and 0.40). Measured and not kept (before the windows next to an
//!   overlap, with 168 switches): a turn rate (the smoothed change of the
//!   velocity's direction) turning the prediction, for the disc's circle:
//!   194-216 switches used everywhere or while tracking, and `hands` MOTA
//!   0.970 -> 0.954; only for turn rates steady over 4 windows (above 2-3
//!   standard deviations of their own), 169-172 (seed 3 lost its ids), hands
//!   and cars unchanged; holding the velocity in the first clustered window
//!   after an overlap alone: 184. Measured with every rule above and not
//!   kept: where step 3's vote is not a single one, the member with the
//!   most of its own pixels among the 3 x 3 around p - d (for the hands'
//!   full coincidence): `cars` accuracy 0.981 -> 0.983, `crowd` 0.912 ->
//!   0.913 but 110 -> 117 switches, `hands` 0.943 -> 0.934 with 2 switches.
//! - **Young tracks' shorter coasting, measured and not kept** (before the owners' vote of
//!   step 4). With automatic k, a track
//!   seen in fewer windows than `max_missed` ending after as many windows without points
//!   as it had points in (the clumps a hand or the box sheds while they cross coast 5
//!   windows as false positives): `crowd` (16 seeds) MOTA 0.850 -> 0.876, CLEAR-MOT id
//!   switches 52 -> 45, accuracy 0.8954 -> 0.8945, `hands` and `cars` unchanged; but on
//!   the real street recording a clump's track that ended sooner changed the assignment
//!   two windows later: the two cars that come close at the end went to two clumps'
//!   ids (`tests/track_street.rs` `street_auto_k` fails).
//! - **Automatic k and the clustering seed.** The sweeps over seeds in these
//!   docs take the clustering seed (`--seed`) equal to the scene's, as
//!   `evtrack run --scene` does; `evtrack run FILE` and the tests take 0. With fixed k the seed changes little
//!   (`crowd` 120 frames, k = 5, 32 seeds: 0.9381, MOTA 0.984, 5 ids on all,
//!   with either), nor on `cars` with automatic k (24 seeds: 0.9845 either way);
//!   `crowd` with automatic k: 0.9384, MOTA 0.982, 5 ids on all 32 with
//!   either. Seed 2 with seed 0 (0.904 until the rule below): the box touched a hand at window 78, the cut between them moved
//!   its centroid onto the hand's fingers, its velocity turned from (-60, -26)
//!   to (49, 36) px/s, and tracked with the hand and the ellipse from window 79
//!   its track followed the fingers; the box took a new id at window 87.
//!   Fixed k's rule for that window (an overlap's members take back their
//!   velocity of before it, "Velocity" above) applied to every member with
//!   automatic k too: seed 2 mended (0.9403, 5 ids), but seed 7 0.9388 ->
//!   0.9306 (label id switches 1 -> 5), seed 16 0.9381 -> 0.9334, MOTA 0.980
//!   -> 0.978 over the 32 (0.982 -> 0.981 with the scene's seed): not kept.
//!   Kept: with automatic k only a member whose update in that window reversed
//!   its velocity takes it back; seed 2 0.9044 -> 0.9393, 5 ids (all 32
//!   seeds now, with either clustering seed: 0.9384, MOTA 0.982 both), the
//!   scene's seed changed on seed 7 only (0.9370 -> 0.9381); 190 frames seed 2
//!   0.9034 -> 0.9440 (18 seeds 0.9416 -> 0.9439, 5 ids on all; 16 with the
//!   scene's seed 0.9434 -> 0.9435); `cars` automatic k (32 seeds), `crowd`
//!   with BIRCH, the held-out `crowd` seeds, the street and DVXplorer
//!   recordings unchanged; fixed k unchanged by construction. (Seed 5 failed as well
//!   until the body points' clause of the scattered-cluster test, step 4: at
//!   window 74 the disc's top was dropped as noise and the disc's track took
//!   the palm of the hand it touched; not updating the velocity at such a
//!   jump, above 10 px from the prediction, alone had given 0.876 and still 6
//!   ids.)
//! - **Automatic k costs** a clustering per candidate k and window, on a
//!   seeded sample of 2000 of the window's body points (the sample the
//!   silhouette scores; evtrack-cluster's `select_k_on_sample`), then the
//!   chosen k on all of them: `hands` 1.3 s with k-means against 0.4 s with
//!   k = 2, 2.1 s with BIRCH, 2.0 s with GMM (fitting the candidates on all
//!   points: 4.1, 13.1 and 9.3 s, the same ids and accuracy on `hands` and
//!   `cars`).
//!
//! # Pipeline
//!
//! [`run`] cuts a recording into windows, denoises, tracks and builds per-event
//! labels (0 = noise/removed, ids from 1), per-window object states and
//! diagnostics (eps, counts, per-stage timings), from a [`PipelineConfig`]
//! that can be parsed from TOML ([`PipelineConfig::from_toml`]).

pub mod config;
mod error;
pub mod geometry;
pub mod pipeline;
#[cfg(test)]
pub(crate) mod test_rng;
pub mod tracker;
pub mod velocity;

pub use config::{ConfigFile, DenoiseChoice, DenoiseFile, PipelineConfig, TrackerFile};
pub use error::TrackError;
pub use geometry::{Hull, centroid, overlap_ratio};
pub use pipeline::{
    ClusterAdapter, Progress, RunOutput, StageTimings, WindowSummary, run, run_with_progress, run_with_sink,
};
pub use tracker::{
    Approach, ClusterCount, ClusterFit, Clusterer, MAX_CLUSTERS, OverlapPair, Tracker, TrackerParams, WindowInput,
    WindowOutput,
};
pub use velocity::Velocity;
