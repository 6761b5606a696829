//! Hand-computed cases of the denoising metrics.

use evtrack_eval::{EvalError, RocPoint, denoise_rates, roc_auc};

fn p(fpr: f64, tpr: f64) -> RocPoint {
    RocPoint { fpr, tpr }
}

#[test]
fn rates() {
    let signal = [true, true, true, true, false, false, false, false, false];
    let kept = [true, true, true, false, true, false, false, false, false];
    let r = denoise_rates(&signal, &kept).unwrap();
    assert_eq!((r.signal, r.noise, r.signal_kept, r.noise_kept), (4, 5, 3, 1));
    assert_eq!((r.tpr, r.fpr), (Some(0.75), Some(0.2)));
    let r = denoise_rates(&[true, true], &[false, true]).unwrap();
    assert_eq!((r.tpr, r.fpr), (Some(0.5), None));
    assert_eq!(
        denoise_rates(&[true], &[]),
        Err(EvalError::LengthMismatch { what: "kept mask", expected: 1, found: 0 })
    );
}

#[test]
fn auc_of_known_points() {
    // No points: the diagonal.
    assert_eq!(roc_auc(&[]).unwrap(), 0.5);
    // A perfect filter.
    assert_eq!(roc_auc(&[p(0.0, 1.0)]).unwrap(), 1.0);
    // Points on the diagonal.
    assert_eq!(roc_auc(&[p(0.25, 0.25), p(0.5, 0.5)]).unwrap(), 0.5);
    // (0,0) (0.1,0.5) (0.5,0.9) (1,1): 0.1*0.25 + 0.4*0.7 + 0.5*0.95 = 0.78, in any input order.
    let a = roc_auc(&[p(0.5, 0.9), p(0.1, 0.5)]).unwrap();
    assert!((a - 0.78).abs() < 1e-12, "{a}");
    // A single point (0.2, 0.6): 0.2*0.3 + 0.8*0.8 = 0.7.
    let a = roc_auc(&[p(0.2, 0.6)]).unwrap();
    assert!((a - 0.7).abs() < 1e-12, "{a}");
    // Worse than chance.
    let a = roc_auc(&[p(1.0, 0.0)]).unwrap();
    assert_eq!(a, 0.0);
}

#[test]
fn auc_rejects_points_outside_the_unit_square() {
    assert!(matches!(roc_auc(&[p(0.1, 0.2), p(1.5, 0.2)]), Err(EvalError::InvalidRocPoint { index: 1, .. })));
    assert!(matches!(roc_auc(&[p(f64::NAN, 0.2)]), Err(EvalError::InvalidRocPoint { index: 0, .. })));
}
