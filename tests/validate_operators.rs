//! The operator accuracy study at coarse resolution (CI) and at full resolution (`--ignored`):
//! the observed convergence orders the foundation issue asks for, which follow from each
//! operator's polynomial exactness (NOTES §2.4, §2.7).

use ryushi::validate::operators::{OperatorResult, Study, StudyConfig, Support, run_study};

fn find<'a>(
    s: &'a Study,
    dim: usize,
    op: &str,
    disorder: f64,
    support: Support,
) -> &'a OperatorResult {
    s.results
        .iter()
        .find(|r| {
            r.dimension == dim && r.operator == op && r.disorder == disorder && r.support == support
        })
        .unwrap_or_else(|| panic!("no result for {dim}D {op} ε={disorder}"))
}

/// (dimension, operator, disorder, lower bound, upper bound) on the observed order with full
/// support: the 2nd-order Laplacian is 2nd order on a lattice and at least 1st under disorder;
/// the standard Laplacian does not converge under disorder; cubic exactness (Laplacian) and
/// quadratic exactness (gradient) keep 2nd order under disorder.
const EXPECTED: [(usize, &str, f64, f64, f64); 8] = [
    (2, "laplacian_2nd", 0.0, 1.8, f64::INFINITY),
    (2, "laplacian_2nd", 0.2, 0.9, f64::INFINITY),
    (2, "laplacian_standard", 0.2, f64::NEG_INFINITY, 0.2),
    (2, "laplacian_cubic", 0.2, 1.8, f64::INFINITY),
    (2, "gradient_2nd", 0.2, 1.8, f64::INFINITY),
    (2, "gradient_corrected", 0.0, 1.8, f64::INFINITY),
    (3, "laplacian_2nd", 0.0, 1.8, f64::INFINITY),
    (3, "laplacian_cubic", 0.2, 1.8, f64::INFINITY),
];

fn check_orders(s: &Study) {
    for (dim, op, disorder, lo, hi) in EXPECTED {
        let order = find(s, dim, op, disorder, Support::Full).order;
        assert!(
            (lo..=hi).contains(&order),
            "{dim}D {op} ε={disorder}: order {order}"
        );
    }
    // With full support no particle needs a fallback.
    for r in s.results.iter().filter(|r| r.support == Support::Full) {
        assert!(
            r.fallbacks.iter().all(|&f| f == 0),
            "{} ε={} fell back",
            r.operator,
            r.disorder
        );
    }
}

#[test]
fn coarse_operator_study_shows_the_expected_orders() {
    let cfg = StudyConfig {
        n_2d: vec![20, 40, 80],
        n_3d: vec![8, 16],
        supports_3d: vec![Support::Full],
        ..StudyConfig::default()
    };
    let s = run_study(&cfg, &mut |_| {}).unwrap();
    check_orders(&s);
    // Truncated support: the 2nd-order gradient stays 2nd order at the cloud's edge.
    let g = find(&s, 2, "gradient_2nd", 0.0, Support::Truncated);
    assert!(g.order >= 1.8, "{}", g.order);
}

#[test]
#[ignore = "full-resolution study, about 20 s in release; run with --ignored"]
fn full_operator_study_shows_the_expected_orders() {
    let s = run_study(&StudyConfig::default(), &mut |_| {}).unwrap();
    check_orders(&s);
}

#[test]
fn study_rejects_settings_that_cannot_give_an_order() {
    let bad = StudyConfig {
        n_2d: vec![40, 20],
        ..StudyConfig::default()
    };
    assert!(run_study(&bad, &mut |_| {}).is_err());
    let bad = StudyConfig {
        disorders_2d: vec![0.9],
        ..StudyConfig::default()
    };
    assert!(run_study(&bad, &mut |_| {}).is_err());
}
