"""The adaptive LOS guidance step of Lekkas & Fossen (2014), in plain Python.

This is what a ROS user would write inside an rclpy node: the same law as
``src/guidance.rs`` (``AdaptiveLos::step``), equation for equation from
``docs/EQUATIONS.md`` with its three sign corrections, using only
the ``math`` module: no numpy, no compiled extensions. It keeps the Rust
core's behaviour (RK4 with the drive interpolated between samples and
sub-steps sized to the fastest observer rate, parameter projection, segment
switching with the current re-expressed in the new path frame, u_rd limits
with anti-windup, input validation) so that ``compare_core.py`` can check
that it computes the same numbers before timing it.

    law = AdaptiveLos(Params(), [(0.0, 0.0), (60.0, 200.0)])
    out = law.step(north, east, heading, ur, vr, dt)
    out.psi_d, out.u_rd, out.current_speed, out.current_direction

Frames and units as in the crate: NED (x North, y East), radians clockwise
from North, SI.
"""

import math

ZETA_T_MAX = 85.0 * math.pi / 180.0
MAX_SUBSTEPS = 100_000


def wrap_to_pi(a):
    """Wrap to (-pi, pi]."""
    w = (a + math.pi) % (2.0 * math.pi) - math.pi
    return w + 2.0 * math.pi if w <= -math.pi else w


def clamp(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


class Params:
    """Section VI values; the design constants the paper leaves open are
    never active there. Same names as AdaptiveLosParams in Rust."""

    def __init__(self, **kw):
        self.lookahead_m = 50.0
        self.virtual_speed_m_s = 5.0
        self.kx = 0.5
        self.k1 = 10.0
        self.k2 = 0.8
        self.k3 = 10.0
        self.k4 = 1.0
        self.theta_y_bound_m_s = 2.5
        self.alpha_sat = 1.0
        self.s_max = 0.99
        self.epsilon_m_s = 1e-3
        self.u_rd_min_m_s = None
        self.u_rd_max_m_s = None
        self.max_relative_speed_m_s = 30.0
        self.max_step_s = 5.0
        for k, v in kw.items():
            if not hasattr(self, k):
                raise ValueError(f"unknown parameter {k}")
            setattr(self, k, v)


class Path:
    """Polyline in NED with arc lengths, gamma_p (eq. 5) and unit tangents."""

    def __init__(self, waypoints):
        if len(waypoints) < 2:
            raise ValueError("needs at least 2 waypoints")
        self.wp = [(float(n), float(e)) for n, e in waypoints]
        self.arc = [0.0]
        self.gamma = []
        self.tangent = []
        for (n0, e0), (n1, e1) in zip(self.wp, self.wp[1:]):
            dn, de = n1 - n0, e1 - e0
            length = math.sqrt(dn * dn + de * de)
            if length < 1e-3:
                raise ValueError("coincident waypoints")
            self.arc.append(self.arc[-1] + length)
            g = math.atan2(de, dn)
            self.gamma.append(g)
            self.tangent.append((math.cos(g), math.sin(g)))

    def segment_at(self, s, hint):
        last = len(self.gamma) - 1
        k = min(hint, last)
        while k > 0 and s < self.arc[k]:
            k -= 1
        while k < last and s >= self.arc[k + 1]:
            k += 1
        return k

    def point_at(self, s, k):
        n0, e0 = self.wp[k]
        c, sn = self.tangent[k]
        d = s - self.arc[k]
        return n0 + d * c, e0 + d * sn


def project(theta, update, bound):
    """Parameter projection onto |theta| <= bound."""
    if abs(theta) >= bound and theta * update > 0.0:
        return 0.0
    return update


class Output:
    __slots__ = (
        "psi_d", "u_rd", "xe", "ye", "xe_hat", "ye_hat", "theta_x_hat",
        "theta_y_hat", "alpha_x", "alpha_y", "current_speed",
        "current_direction", "vx", "vy", "gamma_p", "segment", "time",
        "u_rd_limited", "current_exceeds_speed",
    )

    def __init__(self, **kw):
        for k, v in kw.items():
            setattr(self, k, v)


class AdaptiveLos:
    """Adaptive LOS with ocean current estimation on a waypoint path."""

    def __init__(self, params, waypoints):
        self.p = params
        self.path = Path(waypoints)
        self.reset()

    def reset(self):
        # (xe_hat, ye_hat, theta_x_hat, theta_y_hat), time, segment,
        # previous drive (xe, ye, ur, vr) or None, u_rd limited.
        self.state = ((0.0, 0.0, 0.0, 0.0), 0.0, 0, None, False)

    def step(self, north, east, heading, ur, vr, dt):
        self.state, out = self._advance(north, east, heading, ur, vr, dt)
        return out

    def preview(self, north, east, heading, ur, vr, dt):
        return self._advance(north, east, heading, ur, vr, dt)[1]

    # ------------------------------------------------------------------
    def _alpha_y(self, theta_y_hat, ur_total):
        p = self.p
        sigma = p.epsilon_m_s if ur_total < p.epsilon_m_s else 0.0
        s = clamp(theta_y_hat / (ur_total + sigma), -p.s_max, p.s_max)  # (26), (28)
        return p.lookahead_m * clamp(s / math.sqrt(1.0 - s * s), -p.alpha_sat, p.alpha_sat)  # (27)

    def _rates(self, o, xe, ye, ur, vr, freeze):
        """Right-hand sides of (39), (17), (40), (18)."""
        p = self.p
        xe_hat, ye_hat, tx, ty = o
        ur_total = math.hypot(ur, vr)
        alpha_y = self._alpha_y(ty, ur_total)
        e = ye + alpha_y
        ye_t = ye - ye_hat
        xe_t = xe - xe_hat
        return (
            -p.kx * xe_hat + tx + (-tx) + p.k3 * xe_t,  # (39), alpha_x = -theta_x_hat
            -ur_total * (ye_hat + alpha_y) / math.hypot(p.lookahead_m, e) + ty + p.k1 * ye_t,  # (17)
            0.0 if freeze else p.k4 * xe_t,  # (40), frozen while u_rd is limited
            project(ty, p.k2 * ye_t, p.theta_y_bound_m_s),  # (18), corrected sign
        )

    def _integrate(self, o, d0, d1, dt, freeze):
        """RK4 over dt, drive linear between the two samples."""
        p = self.p
        ur_max = max(math.hypot(d0[2], d0[3]), math.hypot(d1[2], d1[3]))
        fastest = max(p.k1 + ur_max / p.lookahead_m, p.kx + p.k3,
                      math.sqrt(p.k2), math.sqrt(abs(p.k4)), 1.0)
        n = int(clamp(math.ceil(dt * fastest / 0.2), 1, MAX_SUBSTEPS))
        h = dt / n
        m = p.theta_y_bound_m_s

        def f(x, tau):
            d = [a + (b - a) * tau for a, b in zip(d0, d1)]
            return self._rates(x, d[0], d[1], d[2], d[3], freeze)

        x = o
        for i in range(n):
            t0, t1 = i / n, (i + 1.0) / n
            th = 0.5 * (t0 + t1)
            k1 = f(x, t0)
            k2 = f(tuple(xi + 0.5 * h * ki for xi, ki in zip(x, k1)), th)
            k3 = f(tuple(xi + 0.5 * h * ki for xi, ki in zip(x, k2)), th)
            k4 = f(tuple(xi + h * ki for xi, ki in zip(x, k3)), t1)
            x = [xi + (a + 2.0 * b + 2.0 * c + d) * (h / 6.0)
                 for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
            x[3] = clamp(x[3], -m, m)
            x = tuple(x)
        return x

    def _advance(self, north, east, heading, ur, vr, dt):
        p = self.p
        path = self.path
        for v in (north, east, heading, ur, vr):
            if not math.isfinite(v):
                raise ValueError(f"non-finite input {v}")
        if abs(ur) > p.max_relative_speed_m_s or abs(vr) > p.max_relative_speed_m_s:
            raise ValueError("relative speed out of range")
        if not (math.isfinite(dt) and 0.0 < dt <= p.max_step_s):
            raise ValueError(f"invalid time step {dt}")
        o, t, seg, prev, limited = self.state
        started = prev is not None
        if started:
            t += dt
        s = p.virtual_speed_m_s * t
        k = path.segment_at(s, seg)
        xt, yt = path.point_at(s, k)  # particle, (6)-(7)
        c, sn = path.tangent[k]
        dx, dy = north - xt, east - yt
        xe = dx * c + dy * sn  # (8)
        ye = -dx * sn + dy * c  # (9)
        drive = (xe, ye, ur, vr)
        if prev is None:
            prev = drive
        if k != seg:
            # Segment switch: keep the current, re-expressed in the new frame.
            g_old = path.gamma[seg]
            speed = math.hypot(o[2], o[3])
            direction = wrap_to_pi(g_old + math.atan2(o[3], o[2]))
            rel = direction - path.gamma[k]
            m = p.theta_y_bound_m_s
            o = (xe, ye, speed * math.cos(rel), clamp(speed * math.sin(rel), -m, m))
            seg = k
            prev = drive
        if started:
            o = self._integrate(o, prev, drive, dt, limited)
        out = self._evaluate(o, seg, t, xe, ye, ur, vr)
        return (o, t, seg, drive, out.u_rd_limited), out

    def _evaluate(self, o, seg, t, xe, ye, ur, vr):
        """(15), (26), (34)-(37), (44)-(45)."""
        p = self.p
        xe_hat, ye_hat, tx, ty = o
        gamma_p = self.path.gamma[seg]
        ur_total = math.hypot(ur, vr)
        beta_r = math.atan2(vr, ur)
        alpha_y = self._alpha_y(ty, ur_total)
        e = ye + alpha_y
        psi_d = wrap_to_pi(gamma_p - beta_r + math.atan(-e / p.lookahead_m))  # (15)
        zeta_t = clamp(wrap_to_pi(beta_r + math.atan(e / p.lookahead_m)), -ZETA_T_MAX, ZETA_T_MAX)
        xi_t = math.tan(zeta_t)  # (35)
        alpha_x = -tx
        u_rd_raw = -vr * xi_t + math.sqrt(1.0 + xi_t * xi_t) * (p.virtual_speed_m_s + alpha_x - p.kx * xe)  # (37)
        u_rd = u_rd_raw
        if p.u_rd_min_m_s is not None:
            u_rd = max(u_rd, p.u_rd_min_m_s)
        if p.u_rd_max_m_s is not None:
            u_rd = min(u_rd, p.u_rd_max_m_s)
        c, s = self.path.tangent[seg]
        return Output(
            psi_d=psi_d, u_rd=u_rd, xe=xe, ye=ye, xe_hat=xe_hat, ye_hat=ye_hat,
            theta_x_hat=tx, theta_y_hat=ty, alpha_x=alpha_x, alpha_y=alpha_y,
            current_speed=math.hypot(tx, ty),  # (44)
            current_direction=wrap_to_pi(gamma_p + math.atan2(ty, tx)),  # (45)
            vx=tx * c - ty * s, vy=tx * s + ty * c,
            gamma_p=gamma_p, segment=seg, time=t,
            u_rd_limited=u_rd != u_rd_raw,
            current_exceeds_speed=abs(ty) >= ur_total,
        )
