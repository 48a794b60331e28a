//! Computational geometry used by the analyses: the convex hull in `d` dimensions
//! ([`hull`]), on which the wrench-space quality is built.

pub mod hull;
pub(crate) mod kept;
pub(crate) mod ridges;
