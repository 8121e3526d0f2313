//! Reference epsilon from the full convex hull (qhull, a dev-dependency), for tests and benches.
#![allow(
    dead_code,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::Vector6;

/// Q1 from every qhull facet: the smallest distance from the origin to a facet plane, 0 when
/// the origin is not strictly inside or the points span fewer than 6 dimensions.
pub fn epsilon_qhull(w: &[Vector6<f64>]) -> f64 {
    let Ok(qh) = qhull::Qh::builder()
        .compute(true)
        .build_from_iter(w.iter().map(|v| v.iter().copied().collect::<Vec<f64>>()))
    else {
        return 0.0;
    };
    let mut eps = f64::INFINITY;
    for f in qh.facets() {
        if f.normal().is_none() {
            continue;
        }
        // qhull: n · x + offset = 0 on the facet, negative inside.
        eps = eps.min(-f.offset());
    }
    if eps > semgrasp_core::grasp::analysis::quality::EPSILON_ZERO { eps } else { 0.0 }
}
