//! Numerical building blocks shared by the laws and the vessel models: one
//! RK4 integrator, its sub-step rule, a fast hypot and scalar parameter
//! projection.

use std::ops::{Add, Mul};

/// Upper bound on RK4 sub-steps in one call. Inputs are bounded by
/// validation, so the count is too; this is a last guard.
pub const MAX_SUBSTEPS: usize = 100_000;

/// Sub-steps of RK4 over `dt_s` such that h times `rate_per_s` (a bound on
/// the fastest rate of the system, 1/s) stays at or below 0.2: accurate,
/// and far inside RK4's stability region. At least 1, at most
/// [`MAX_SUBSTEPS`].
pub fn substeps(dt_s: f64, rate_per_s: f64) -> usize {
    (dt_s * rate_per_s / 0.2)
        .ceil()
        .clamp(1.0, MAX_SUBSTEPS as f64) as usize
}

/// Classical fourth-order Runge-Kutta for x' = f(x, u) over `n` sub-steps
/// of `h` seconds, with the input u known at the sub-step boundaries
/// (`input(k)`, k = 0..=n) and formed at the midpoints by
/// `midpoint(u_k, u_k+1)` (the measured drive of an observer, interpolated
/// between samples). `after_step` maps the state after every sub-step: it
/// puts back a bound that a continuous projection keeps but a discrete
/// step can overshoot.
pub fn rk4_with_input<S, U>(
    x0: S,
    h: f64,
    n: usize,
    input: impl Fn(usize) -> U,
    midpoint: impl Fn(&U, &U) -> U,
    f: impl Fn(&S, &U) -> S,
    after_step: impl Fn(S) -> S,
) -> S
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
{
    let mut x = x0;
    let mut u_start = input(0);
    for k in 0..n {
        let u_end = input(k + 1);
        let u_mid = midpoint(&u_start, &u_end);
        let k1 = f(&x, &u_start);
        let k2 = f(&(x + k1 * (0.5 * h)), &u_mid);
        let k3 = f(&(x + k2 * (0.5 * h)), &u_mid);
        let k4 = f(&(x + k3 * h), &u_end);
        x = after_step(x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0));
        u_start = u_end;
    }
    x
}

/// [`rk4_with_input`] for an autonomous system x' = f(x).
pub fn rk4<S>(x0: S, h: f64, n: usize, f: impl Fn(&S) -> S, after_step: impl Fn(S) -> S) -> S
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
{
    rk4_with_input(x0, h, n, |_| (), |_, _| (), |x, _| f(x), after_step)
}

/// sqrt(x^2 + y^2) without libm's slow `hypot` where no overflow or
/// underflow can occur (the per-step hot path calls it a dozen times);
/// `hypot` otherwise.
#[inline]
pub fn fast_hypot(x: f64, y: f64) -> f64 {
    let m = x.abs().max(y.abs());
    if m > 1e-150 && m < 1e150 {
        (x * x + y * y).sqrt()
    } else {
        x.hypot(y)
    }
}

/// Scalar parameter projection (Krstic, Kanellakopoulos & Kokotovic 1995,
/// App. E) onto |theta| <= bound: the update passes unless theta is at the
/// bound and the update points outward.
pub fn project(theta: f64, update: f64, bound: f64) -> f64 {
    if theta.abs() >= bound && theta * update > 0.0 {
        0.0
    } else {
        update
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = -x from 1 over 1 s: RK4's error at h = 0.1 is about 3e-7.
    #[test]
    fn rk4_integrates_exponential_decay() {
        let x = rk4(1.0_f64, 0.1, 10, |x| -x, |x| x);
        assert!((x - (-1.0_f64).exp()).abs() < 1e-6, "{x}");
    }

    /// x' = u with u linear in time is integrated exactly.
    #[test]
    fn rk4_with_a_ramp_input_is_exact() {
        let n = 4;
        let x = rk4_with_input(
            0.0_f64,
            0.25,
            n,
            |k| k as f64 / n as f64,
            |a, b| 0.5 * (a + b),
            |_, u| *u,
            |x| x,
        );
        assert!((x - 0.5).abs() < 1e-15);
    }

    #[test]
    fn substeps_follow_the_rate() {
        assert_eq!(substeps(0.01, 10.0), 1);
        assert_eq!(substeps(1.0, 10.0), 50);
        assert_eq!(substeps(1e9, 1e9), MAX_SUBSTEPS);
    }

    #[test]
    fn projection_stops_only_outward_updates() {
        assert_eq!(project(2.5, 1.0, 2.5), 0.0);
        assert_eq!(project(2.5, -1.0, 2.5), -1.0);
        assert_eq!(project(-2.5, -1.0, 2.5), 0.0);
        assert_eq!(project(1.0, 1.0, 2.5), 1.0);
    }
}
