//! Table 1 of Ghorab et al. (hands sequence of DVSMOTION20), as printed.
//!
//! The printed table's column headers repeat "k-Means BIRCH" for the last two
//! columns; the text gives the order k-means, BIRCH, minibatch k-means, CURE,
//! GMM, which is used here.

/// Algorithms in the paper's column order (evtrack's names).
pub const ALGORITHMS: [&str; 5] = ["kmeans", "birch", "minibatch", "cure", "gmm"];

/// Scenarios in the paper's row order: (name, hybrid, denoised).
pub const SCENARIOS: [(&str, bool, bool); 4] = [
    ("Regular approach with noise", false, false),
    ("Regular approach without noise", false, true),
    ("Hybrid methodology with noise", true, false),
    ("Hybrid methodology without noise", true, true),
];

/// Metric names in the paper's row order.
pub const METRICS: [&str; 4] = ["Accuracy", "Precision", "Recall", "F1-score"];

/// `TABLE1[scenario][metric][algorithm]` in percent.
pub const TABLE1: [[[f64; 5]; 4]; 4] = [
    [
        [81.69, 81.01, 81.69, 78.71, 80.55],
        [79.04, 78.95, 79.10, 73.68, 78.29],
        [82.55, 82.05, 82.61, 78.35, 81.66],
        [78.88, 78.28, 78.90, 73.57, 78.01],
    ],
    [
        [91.04, 90.22, 91.08, 86.65, 89.85],
        [90.67, 90.28, 90.77, 82.28, 89.80],
        [90.83, 89.91, 90.94, 84.47, 89.68],
        [90.42, 89.48, 90.49, 81.82, 89.38],
    ],
    [
        [88.15, 88.31, 88.16, 85.30, 86.66],
        [85.88, 85.60, 85.88, 80.30, 84.50],
        [87.70, 87.96, 87.70, 83.59, 86.45],
        [85.63, 85.87, 85.63, 80.38, 84.16],
    ],
    [
        [95.20, 95.35, 95.20, 90.90, 93.45],
        [95.66, 95.16, 95.66, 86.94, 93.69],
        [95.09, 95.45, 95.09, 88.87, 93.35],
        [94.71, 95.01, 94.71, 86.14, 92.63],
    ],
];
