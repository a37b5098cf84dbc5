//! What one guidance step produces, common to every law, with the law's
//! own states in `detail`.

use crate::frames::PointNed;
use crate::path::PathErrors;

/// The references and path bookkeeping of one step. `D` is the law's own
/// detail (its learned states and flags); a law without any uses `()`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceOutput<D> {
    /// Heading reference psi_d, radians in (-pi, pi] (eq. 15 for the
    /// paper's law, the law's own heading law for the others).
    pub psi_d_rad: f64,
    /// Relative surge speed reference u_rd, m/s (eq. 37 after the optional
    /// limits for the paper's law; the constant Ut for the path-following
    /// laws).
    pub u_rd_m_s: f64,
    /// Measured along/cross-track errors, eqs. (8)-(10).
    pub errors: PathErrors,
    /// gamma_p of the active segment, radians.
    pub gamma_p_rad: f64,
    /// Index of the active segment (0-based).
    pub segment: usize,
    /// Position of the virtual particle, NED, metres.
    pub particle_ned: PointNed,
    /// Time since the particle left the first waypoint, s.
    pub time_s: f64,
    /// The law's own states after this step.
    pub detail: D,
}

impl<D> GuidanceOutput<D> {
    /// The same output with its detail converted (into a registry's enum
    /// of all laws, for instance).
    #[inline]
    pub fn map_detail<E>(self, f: impl FnOnce(D) -> E) -> GuidanceOutput<E> {
        GuidanceOutput {
            psi_d_rad: self.psi_d_rad,
            u_rd_m_s: self.u_rd_m_s,
            errors: self.errors,
            gamma_p_rad: self.gamma_p_rad,
            segment: self.segment,
            particle_ned: self.particle_ned,
            time_s: self.time_s,
            detail: f(self.detail),
        }
    }
}
