//! Errors of the convex hull.

use std::fmt;

/// Why a [`super::ConvexHull`] could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HullError {
    /// The dimension is outside `2..=MAX_HULL_DIM`.
    Dimension { dim: usize },
    /// Point `point` has `got` coordinates instead of `expected`.
    PointLength { point: usize, expected: usize, got: usize },
    /// Point `point` has a NaN or infinite coordinate.
    NotFinite { point: usize },
    /// A facet came out numerically degenerate or the facet graph did not close (`why`);
    /// after the joggled retries, the reason of the last one.
    Degenerate { why: &'static str },
    /// The construction created more than `limit` facets (its storage bound; a joggle
    /// would not make fewer).
    TooManyFacets { limit: usize },
    /// The facets' storage could not grow past `facets` facets (the allocator refused).
    OutOfMemory { facets: usize },
}

impl fmt::Display for HullError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        crate::Error::from(self.clone()).fmt(f)
    }
}

impl std::error::Error for HullError {}

/// Input errors name the field (`dim`, `points[i]`); a degenerate hull is a numerical
/// failure of the "convex hull".
impl From<HullError> for crate::Error {
    fn from(e: HullError) -> Self {
        use crate::Error;
        match e {
            HullError::Dimension { dim } => {
                Error::field("dim", format!("must be in 2..={}, got {dim}", super::MAX_HULL_DIM))
            }
            HullError::PointLength { point, expected, got } => {
                Error::field(format!("points[{point}]"), format!("expected {expected} coordinates, got {got}"))
            }
            HullError::NotFinite { point } => Error::field(format!("points[{point}]"), "must be finite"),
            HullError::Degenerate { why } => {
                Error::numerical("convex hull", format!("failed even on joggled input: {why}"))
            }
            HullError::TooManyFacets { limit } => {
                Error::numerical("convex hull", format!("more than {limit} facets created, the most allowed"))
            }
            HullError::OutOfMemory { facets } => {
                Error::numerical("convex hull", format!("out of memory after {facets} facets"))
            }
        }
    }
}
