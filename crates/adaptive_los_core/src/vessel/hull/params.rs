//! The description of a 3-DOF hull (surge, sway, yaw): rigid-body mass and
//! inertia, added mass, damping and thrusters, with the sign convention of
//! Fossen's hydrodynamic derivatives (X_udot, X_u, ... are <= 0). What a
//! hull file (`msg_config/vessels/*.yaml`) holds; checked by
//! [`HullParams::validate`].

use thiserror::Error;

/// Most thrusters a hull may have (the integrator state is fixed-size, so
/// a step allocates nothing).
pub const MAX_THRUSTERS: usize = 4;

/// What a hull description can get wrong; each names the field, so a tool
/// can print one clear line.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum HullError {
    /// A number outside its range (or not finite).
    #[error("invalid hull field `{field}` = {value}: {reason}")]
    InvalidField {
        /// Field path, such as `thrusters[1].max_forward_n`.
        field: String,
        /// Offending value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// A hull needs at least one thruster, and at most [`MAX_THRUSTERS`].
    #[error("a hull needs 1 to {max} thrusters, got {count}")]
    ThrusterCount {
        /// Thrusters given.
        count: usize,
        /// [`MAX_THRUSTERS`].
        max: usize,
    },
    /// The thrusters cannot produce both a surge force and a yaw moment,
    /// so no surge-and-heading autopilot can steer the hull.
    #[error("the thrusters cannot produce both surge force and yaw moment (allocation matrix is singular)")]
    NotSteerable,
}

pub(crate) fn field_check(
    field: &str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), HullError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(HullError::InvalidField {
            field: field.to_string(),
            value,
            reason,
        })
    }
}

/// Added-mass derivatives (Fossen 2021), diagonal: M_A =
/// -diag(X_udot, Y_vdot, N_rdot). The off-diagonal terms of a slender
/// hull are small and left out.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AddedMass {
    /// X_udot, kg (<= 0).
    pub x_udot_kg: f64,
    /// Y_vdot, kg (<= 0).
    pub y_vdot_kg: f64,
    /// N_rdot, kg m^2 (<= 0).
    pub n_rdot_kg_m2: f64,
}

/// Linear damping derivatives: D_L = -diag(X_u, Y_v, N_r).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LinearDamping {
    /// X_u, kg/s (<= 0).
    pub x_u_kg_s: f64,
    /// Y_v, kg/s (<= 0).
    pub y_v_kg_s: f64,
    /// N_r, kg m^2/s (<= 0).
    pub n_r_kg_m2_s: f64,
}

/// Quadratic (square-law) damping derivatives: the force is
/// (X_|u|u |u| u, Y_|v|v |v| v, N_|r|r |r| r).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct QuadraticDamping {
    /// X_|u|u, kg/m (<= 0).
    pub x_uu_kg_m: f64,
    /// Y_|v|v, kg/m (<= 0).
    pub y_vv_kg_m: f64,
    /// N_|r|r, kg m^2 (<= 0).
    pub n_rr_kg_m2: f64,
}

/// Cross-flow drag (Fossen 2021, strip theory): each strip at x
/// along the hull feels -1/2 rho T Cd_2D |v + x r| (v + x r) per metre, in
/// sway and, times x, in yaw. Zero `drag_coefficient` switches it off.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CrossFlow {
    /// 2-D drag coefficient Cd_2D of a hull section (Hoerner's curve against
    /// B / 2T), dimensionless (>= 0).
    pub drag_coefficient: f64,
    /// Draft T of the wetted section, m (>= 0).
    pub draft_m: f64,
}

/// One fixed thruster (propeller): where it sits, which way it pushes, how
/// hard it can push, and how fast it responds.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ThrusterParams {
    /// Position (x forward, y starboard) from the body origin CO, m.
    pub position_m: [f64; 2],
    /// Direction of positive thrust from body x toward body y (starboard), rad;
    /// 0 pushes forward.
    pub direction_rad: f64,
    /// Forward bollard thrust limit, N (>= 0).
    pub max_forward_n: f64,
    /// Astern bollard thrust limit, N (>= 0): thrust is in [-max_astern_n, max_forward_n].
    pub max_astern_n: f64,
    /// Time constant of the first-order lag from commanded to delivered thrust, s (> 0).
    pub time_constant_s: f64,
}

impl ThrusterParams {
    /// Body force and moment (X, Y, N) of a thrust `f_n`: (f cos a, f sin a,
    /// x f sin a - y f cos a), N and N m.
    pub fn tau(&self, f_n: f64) -> [f64; 3] {
        let (s, c) = self.direction_rad.sin_cos();
        let [x, y] = self.position_m;
        [f_n * c, f_n * s, f_n * (x * s - y * c)]
    }

    /// `f_n` limited to [-max_astern_n, max_forward_n].
    pub fn saturate(&self, f_n: f64) -> f64 {
        f_n.clamp(-self.max_astern_n, self.max_forward_n)
    }
}

/// A 3-DOF hull, SI units, body axes x forward / y starboard (FRD seen from
/// above) about the origin CO. `serde` reads it from a hull file.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct HullParams {
    /// Label.
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// Length L, m (> 0): the extent of the cross-flow strips, -L/2..L/2.
    pub length_m: f64,
    /// Beam B, m (> 0); descriptive.
    pub beam_m: f64,
    /// Total mass m (hull and payload), kg (> 0).
    pub mass_kg: f64,
    /// Centre of gravity (x_g, y_g) from CO, m.
    pub cg_m: [f64; 2],
    /// Yaw moment of inertia about the CG, I_g, kg m^2 (> 0); about CO it
    /// is I_z = I_g + m (x_g^2 + y_g^2).
    pub inertia_z_kg_m2: f64,
    /// Water density rho, kg/m^3 (> 0), for the cross-flow drag.
    pub water_density_kg_m3: f64,
    /// Added mass.
    pub added_mass: AddedMass,
    /// Linear damping.
    pub linear_damping: LinearDamping,
    /// Quadratic damping.
    pub quadratic_damping: QuadraticDamping,
    /// Cross-flow drag.
    pub cross_flow: CrossFlow,
    /// The thrusters, 1 to [`MAX_THRUSTERS`].
    pub thrusters: Vec<ThrusterParams>,
}

impl HullParams {
    /// Yaw moment of inertia about CO, I_z = I_g + m (x_g^2 + y_g^2), kg m^2.
    pub fn inertia_z_co_kg_m2(&self) -> f64 {
        let [xg, yg] = self.cg_m;
        self.inertia_z_kg_m2 + self.mass_kg * (xg * xg + yg * yg)
    }

    /// # Errors
    /// A non-finite number, a non-positive mass, inertia, length, beam or
    /// density, a positive added-mass or damping derivative (which would
    /// feed energy in), a negative thrust limit or drag coefficient, a
    /// non-positive thruster time constant, or no thruster / too many.
    pub fn validate(&self) -> Result<(), HullError> {
        let positive = "must be > 0";
        let non_positive = "must be <= 0 (Fossen's sign: a positive derivative feeds energy in)";
        let non_negative = "must be >= 0";
        let any = "must be finite";
        for (f, v, ok, why) in [
            ("length_m", self.length_m, self.length_m > 0.0, positive),
            ("beam_m", self.beam_m, self.beam_m > 0.0, positive),
            ("mass_kg", self.mass_kg, self.mass_kg > 0.0, positive),
            ("cg_m[0]", self.cg_m[0], true, any),
            ("cg_m[1]", self.cg_m[1], true, any),
            (
                "inertia_z_kg_m2",
                self.inertia_z_kg_m2,
                self.inertia_z_kg_m2 > 0.0,
                positive,
            ),
            (
                "water_density_kg_m3",
                self.water_density_kg_m3,
                self.water_density_kg_m3 > 0.0,
                positive,
            ),
        ] {
            field_check(f, v, ok, why)?;
        }
        let a = &self.added_mass;
        let l = &self.linear_damping;
        let q = &self.quadratic_damping;
        for (f, v) in [
            ("added_mass.x_udot_kg", a.x_udot_kg),
            ("added_mass.y_vdot_kg", a.y_vdot_kg),
            ("added_mass.n_rdot_kg_m2", a.n_rdot_kg_m2),
            ("linear_damping.x_u_kg_s", l.x_u_kg_s),
            ("linear_damping.y_v_kg_s", l.y_v_kg_s),
            ("linear_damping.n_r_kg_m2_s", l.n_r_kg_m2_s),
            ("quadratic_damping.x_uu_kg_m", q.x_uu_kg_m),
            ("quadratic_damping.y_vv_kg_m", q.y_vv_kg_m),
            ("quadratic_damping.n_rr_kg_m2", q.n_rr_kg_m2),
        ] {
            field_check(f, v, v <= 0.0, non_positive)?;
        }
        let c = &self.cross_flow;
        field_check(
            "cross_flow.drag_coefficient",
            c.drag_coefficient,
            c.drag_coefficient >= 0.0,
            non_negative,
        )?;
        field_check(
            "cross_flow.draft_m",
            c.draft_m,
            c.draft_m >= 0.0,
            non_negative,
        )?;
        let n = self.thrusters.len();
        if n == 0 || n > MAX_THRUSTERS {
            return Err(HullError::ThrusterCount {
                count: n,
                max: MAX_THRUSTERS,
            });
        }
        for (i, t) in self.thrusters.iter().enumerate() {
            let f = |name: &str| format!("thrusters[{i}].{name}");
            field_check(&f("position_m[0]"), t.position_m[0], true, any)?;
            field_check(&f("position_m[1]"), t.position_m[1], true, any)?;
            field_check(&f("direction_rad"), t.direction_rad, true, any)?;
            field_check(
                &f("max_forward_n"),
                t.max_forward_n,
                t.max_forward_n >= 0.0,
                non_negative,
            )?;
            field_check(
                &f("max_astern_n"),
                t.max_astern_n,
                t.max_astern_n >= 0.0,
                non_negative,
            )?;
            field_check(
                &f("time_constant_s"),
                t.time_constant_s,
                t.time_constant_s > 0.0,
                positive,
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel::hull::otter;

    #[test]
    fn the_otter_is_valid_and_each_bad_field_is_named() {
        assert_eq!(otter::otter().validate(), Ok(()));
        let mut h = otter::otter();
        h.mass_kg = 0.0;
        assert!(
            matches!(h.validate(), Err(HullError::InvalidField { field, .. }) if field == "mass_kg")
        );
        let mut h = otter::otter();
        h.linear_damping.x_u_kg_s = 1.0;
        assert!(h
            .validate()
            .unwrap_err()
            .to_string()
            .contains("linear_damping.x_u_kg_s"));
        let mut h = otter::otter();
        h.thrusters[1].time_constant_s = f64::NAN;
        assert!(h
            .validate()
            .unwrap_err()
            .to_string()
            .contains("thrusters[1].time_constant_s"));
        let mut h = otter::otter();
        h.thrusters.clear();
        assert_eq!(
            h.validate(),
            Err(HullError::ThrusterCount { count: 0, max: 4 })
        );
    }
}
