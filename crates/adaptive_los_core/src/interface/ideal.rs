//! Remark 1's ideal vessel tracks its references exactly, so its relative
//! surge speed *is* the u_rd the law computes from it: an algebraic loop
//! ur = u_rd(ur), solved here step after step (docs/EQUATIONS.md,
//! "Remark 1").

/// Solves Remark 1's algebraic loop ur = u_rd(ur), one step after another,
/// to [`TOL_M_S`](Self::TOL_M_S) with the secant method.
///
/// u_rd changes smoothly from step to step, and so does the slope of the
/// map, so each solve starts from the quadratic extrapolation of the last
/// three solutions and takes its first step with the last slope (a Newton
/// step); near steady state the start is already a solution and one trial
/// is enough. The solution returned is the last point tried, so a law can
/// keep that trial as its step. Keep one loop per run: it remembers the
/// previous solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealSurgeLoop {
    /// The last three solutions, oldest first, m/s.
    recent_m_s: [Option<f64>; 3],
    /// Start of the first solve, m/s.
    start_m_s: f64,
    /// Last secant slope of u_rd(ur), dimensionless.
    slope: Option<f64>,
    /// Trials over all solves.
    trials: u64,
    /// Solves so far.
    solves: u64,
}

impl IdealSurgeLoop {
    /// |u_rd(ur) - ur| at a solution, m/s.
    pub const TOL_M_S: f64 = 1e-12;

    /// Two trials closer than this (m/s) do not update the slope.
    const SLOPE_MIN_SPAN_M_S: f64 = 1e-9;

    /// Trials per solve at most; the last is used if none met the tolerance.
    const MAX_TRIALS: u32 = 50;

    /// A loop whose first solve starts at `start_m_s` (the initial surge).
    pub fn new(start_m_s: f64) -> Self {
        Self {
            recent_m_s: [None; 3],
            start_m_s,
            slope: None,
            trials: 0,
            solves: 0,
        }
    }

    /// Mean number of trials (law evaluations) per solve.
    pub fn trials_per_solve(&self) -> f64 {
        self.trials as f64 / self.solves.max(1) as f64
    }

    /// Finds ur with |u_rd(ur) - ur| < `TOL_M_S`. `trial(ur)` returns u_rd
    /// and whatever the law computed on the way; the ur returned is the
    /// last one tried, with what its trial returned.
    ///
    /// # Errors
    /// The first error of `trial`.
    pub fn solve<T, E>(
        &mut self,
        mut trial: impl FnMut(f64) -> Result<(f64, T), E>,
    ) -> Result<(f64, T), E> {
        let mut x0 = match self.recent_m_s {
            [Some(a), Some(b), Some(c)] => 3.0 * (c - b) + a,
            [_, Some(b), Some(c)] => 2.0 * c - b,
            [_, _, Some(c)] => c,
            _ => self.start_m_s,
        };
        let (mut g0, mut last) = trial(x0)?;
        let mut tried = 1;
        let mut x = x0;
        if (g0 - x0).abs() >= Self::TOL_M_S {
            // Newton step on f(x) = u_rd(x) - x with the last slope, or a
            // fixed-point step without one.
            x = match self.slope {
                Some(s) if (1.0 - s).abs() > 1e-3 => x0 + (g0 - x0) / (1.0 - s),
                _ => g0,
            };
            while tried < Self::MAX_TRIALS {
                let (g, out) = trial(x)?;
                tried += 1;
                last = out;
                let slope = (g - g0) / (x - x0);
                // Keep the slope for the next solve unless the two points
                // are so close that rounding dominates it.
                if slope.is_finite() && (x - x0).abs() > Self::SLOPE_MIN_SPAN_M_S {
                    self.slope = Some(slope);
                }
                if (g - x).abs() < Self::TOL_M_S {
                    break;
                }
                let next = x + (g - x) / (1.0 - slope);
                (x0, g0) = (x, g);
                x = if next.is_finite() { next } else { g };
            }
        }
        self.recent_m_s = [self.recent_m_s[1], self.recent_m_s[2], Some(x)];
        self.trials += u64::from(tried);
        self.solves += 1;
        Ok((x, last))
    }
}
