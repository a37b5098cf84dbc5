"""The Section VI closed loop (``sim::run_with`` of the crate) in plain
Python around ``adaptive_los_step.AdaptiveLos``: the kinematic vessel of
eqs. (1)-(3) in a constant current, either ``ideal`` (Remark 1: psi = psi_d,
ur = u_rd, with the algebraic loop solved as in Rust: ``IdealSurgeLoop``) or
``autopilot`` (heading and surge lags with limits, RK4 at <= 0.01 s).

    samples = run("ideal")          # 250 s at dt = 0.01 s, 25 001 steps
"""

import math

from adaptive_los_step import AdaptiveLos, Params, clamp, wrap_to_pi

SECTION_VI = dict(
    waypoints=[(0.0, 0.0), (60.0, 200.0)],
    start=(-20.0, 10.0, 0.0, None),  # north, east, heading deg, surge (None: Ut)
    current=(1.0, -40.0),  # speed, direction deg (toward)
    duration_s=250.0,
    dt_s=0.01,
)

AUTOPILOT = dict(
    heading_natural_freq_rad_s=0.5,
    heading_damping=1.0,
    yaw_rate_max_rad_s=math.radians(10.0),
    surge_time_constant_s=2.0,
    surge_accel_max_m_s2=0.5,
)


class Vessel:
    def __init__(self, north, east, heading, ur, current_ned, mode, autopilot):
        self.x, self.y, self.psi, self.r, self.ur, self.vr = north, east, heading, 0.0, ur, 0.0
        self.cx, self.cy = current_ned
        self.mode = mode
        self.ap = autopilot

    def advance(self, psi_d, u_rd, dt):
        if self.mode == "ideal":
            self.psi = wrap_to_pi(psi_d)
            self.ur, self.vr, self.r = u_rd, 0.0, 0.0
            s, c = math.sin(self.psi), math.cos(self.psi)
            self.x += dt * (self.ur * c - self.vr * s + self.cx)
            self.y += dt * (self.ur * s + self.vr * c + self.cy)
            return
        ap = self.ap
        wn = ap["heading_natural_freq_rad_s"]
        zeta = ap["heading_damping"]
        r_max = ap["yaw_rate_max_rad_s"]
        T = ap["surge_time_constant_s"]
        a_max = ap["surge_accel_max_m_s2"]
        vr, cx, cy = self.vr, self.cx, self.cy

        def rates(x):
            _, _, psi, r, ur = x
            s, c = math.sin(psi), math.cos(psi)
            r_dot = wn * wn * wrap_to_pi(psi_d - psi) - 2.0 * zeta * wn * r
            if abs(r) >= r_max and r * r_dot > 0.0:
                r_dot = 0.0
            ur_dot = clamp((u_rd - ur) / T, -a_max, a_max)
            return (ur * c - vr * s + cx, ur * s + vr * c + cy, clamp(r, -r_max, r_max), r_dot, ur_dot)

        x = (self.x, self.y, self.psi, self.r, self.ur)
        n = max(math.ceil(dt / 0.01), 1)
        h = dt / n
        for _ in range(n):
            k1 = rates(x)
            k2 = rates(tuple(a + 0.5 * h * b for a, b in zip(x, k1)))
            k3 = rates(tuple(a + 0.5 * h * b for a, b in zip(x, k2)))
            k4 = rates(tuple(a + h * b for a, b in zip(x, k3)))
            x = [a + (p + 2.0 * q + 2.0 * r + s) * (h / 6.0) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]
            x[3] = clamp(x[3], -r_max, r_max)
        self.x, self.y, self.psi, self.r, self.ur = x[0], x[1], wrap_to_pi(x[2]), x[3], x[4]


class IdealSurgeLoop:
    """Remark 1: solve ur = u_rd(ur) to 1e-12 m/s each step, as
    ``law::IdealSurgeLoop`` in Rust: start from the quadratic extrapolation
    of the last three solutions, first step with the last slope (Newton),
    then secant; the last trial is the step taken."""

    TOL = 1e-12
    SLOPE_MIN_SPAN = 1e-9
    MAX_TRIALS = 50

    def __init__(self, start):
        self.recent = []
        self.start = start
        self.slope = None

    def solve(self, trial):
        r = self.recent
        if len(r) >= 3:
            x0 = 3.0 * (r[-1] - r[-2]) + r[-3]
        elif len(r) == 2:
            x0 = 2.0 * r[-1] - r[-2]
        elif r:
            x0 = r[-1]
        else:
            x0 = self.start
        g0, last = trial(x0)
        tried = 1
        x = x0
        if abs(g0 - x0) >= self.TOL:
            s = self.slope
            x = x0 + (g0 - x0) / (1.0 - s) if s is not None and abs(1.0 - s) > 1e-3 else g0
            while tried < self.MAX_TRIALS:
                g, last = trial(x)
                tried += 1
                try:
                    slope = (g - g0) / (x - x0)
                except ZeroDivisionError:
                    slope = math.nan
                if math.isfinite(slope) and abs(x - x0) > self.SLOPE_MIN_SPAN:
                    self.slope = slope
                if abs(g - x) < self.TOL:
                    break
                try:
                    nxt = x + (g - x) / (1.0 - slope)
                except ZeroDivisionError:
                    nxt = math.nan
                x0, g0 = x, g
                x = nxt if math.isfinite(nxt) else g
        self.recent = (r + [x])[-3:]
        return x, last


def step_ideal(law, v, dt, surge):
    """One step of the ideal vessel; keeps the law's last trial."""

    def trial(ur):
        state, out = law._advance(v.x, v.y, v.psi, ur, 0.0, dt)
        return out.u_rd, (state, out)

    _, (state, out) = surge.solve(trial)
    law.state = state
    return out


def run(mode, scenario=SECTION_VI, params=None, autopilot=AUTOPILOT, on_sample=None):
    """Runs the closed loop; returns the last (t, vessel, output)."""
    law = AdaptiveLos(params or Params(), scenario["waypoints"])
    n0, e0, hdg, surge = scenario["start"]
    speed, direction = scenario["current"]
    b = math.radians(direction)
    v = Vessel(n0, e0, wrap_to_pi(math.radians(hdg)),
               law.p.virtual_speed_m_s if surge is None else surge,
               (speed * math.cos(b), speed * math.sin(b)), mode, autopilot)
    dt = scenario["dt_s"]
    steps = int(math.floor(scenario["duration_s"] / dt + 0.5))
    out = None
    surge = IdealSurgeLoop(v.ur)
    for k in range(steps + 1):
        if mode == "ideal":
            out = step_ideal(law, v, dt, surge)
        else:
            out = law.step(v.x, v.y, v.psi, v.ur, v.vr, dt)
        if mode == "ideal":
            v.psi, v.ur, v.vr = out.psi_d, out.u_rd, 0.0
        if on_sample is not None:
            on_sample(k, k * dt, v, out)
        if k < steps:
            v.advance(out.psi_d, out.u_rd, dt)
    return steps * dt, v, out


if __name__ == "__main__":
    for mode in ("ideal", "autopilot"):
        t, v, out = run(mode)
        print(f"{mode}: t={t:.2f} u_rd={out.u_rd:.4f} psi={math.degrees(v.psi):.3f} deg "
              f"Uc_hat={out.current_speed:.5f} beta_c_hat={math.degrees(out.current_direction):.3f} deg")
