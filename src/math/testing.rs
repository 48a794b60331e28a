//! Test matrices shared by the kernels' unit tests.

use super::{Mat, Real};

pub fn sample(m: usize, n: usize, seed: u64) -> Mat {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    Mat::from_fn(m, n, |_, _| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        // Some exact zeros, as in a hand Jacobian.
        if u.abs() < 0.1 {
            0.0
        } else {
            u
        }
    })
}

pub fn close(a: &Mat, b: &Mat, tol: Real) -> bool {
    a.shape() == b.shape() && (a - b).amax() <= tol * (1.0 + b.amax())
}
