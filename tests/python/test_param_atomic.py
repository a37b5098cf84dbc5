"""Atomic parameter sets and bounded replies (issue 13, defects 4, 5, 9),
from rclpy: `set_parameters_atomically` is checked on the combined
configuration and applied all or nothing; sets valid only together are
taken; gains the integrator cannot follow are refused; the longest path
`max_waypoints` allows still comes back whole from get_parameters, and a
longer one is refused instead of hanging the service.
"""

import pytest

from node_harness import RosSession, make_parameter, start_guidance

DOMAIN = 61
NODE = "/vessel/los_guidance"


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_param_atomic")
    yield s
    s.close()


@pytest.fixture(scope="module")
def guidance():
    g = start_guidance(DOMAIN)
    yield g
    g.stop()


def set_atomically(session, values):
    from rcl_interfaces.srv import SetParametersAtomically

    req = SetParametersAtomically.Request(parameters=[make_parameter(n, v) for n, v in values.items()])
    return session.call(SetParametersAtomically, f"{NODE}/set_parameters_atomically", req).result


@pytest.mark.parametrize(
    "values, why",
    [
        ({"kx": 0.1, "k3": -0.4}, "Hurwitz"),
        ({"u_rd_min_m_s": 15.0, "u_rd_max_m_s": 10.0}, "u_rd_min_m_s"),
        ({"waypoints": [0.0, 0.0, 5000.0, 0.0], "max_position_m": 1000.0}, "max_position_m"),
        ({"k1": 1000.0, "max_step_s": 60.0}, "fastest observer rate"),
        ({"k3": 1e308}, "k3"),
    ],
)
def test_an_invalid_combination_changes_nothing(session, guidance, values, why):
    before = session.get_parameters(NODE, list(values))
    r = set_atomically(session, values)
    assert not r.successful and why in r.reason, r.reason
    assert session.get_parameters(NODE, list(values)) == before


def test_a_set_valid_only_together_is_taken(session, guidance):
    # max_step_s 3 alone is refused (reset_after_s 5 > 3); with reset_after_s 2 it is fine.
    r = set_atomically(session, {"max_step_s": 3.0})
    assert not r.successful and "reset_after_s" in r.reason, r.reason
    r = set_atomically(session, {"reset_after_s": 2.0, "max_step_s": 3.0})
    assert r.successful, r.reason
    assert session.get_parameters(NODE, ["reset_after_s", "max_step_s"]) == {"reset_after_s": 2.0, "max_step_s": 3.0}
    assert set_atomically(session, {"max_step_s": 5.0, "reset_after_s": 5.0}).successful


def test_the_longest_path_comes_back_whole_and_a_longer_one_is_refused(session, guidance):
    longest = [float(x) for k in range(3500) for x in (k * 5.0, 0.0)]
    r = set_atomically(session, {"max_waypoints": 3500, "waypoints": longest})
    assert r.successful, r.reason
    got = session.get_parameters(NODE, ["waypoints"])["waypoints"]
    assert got == longest, f"{len(got)} values back"
    r = set_atomically(session, {"waypoints": longest + [17505.0, 0.0]})
    assert not r.successful and "max_waypoints" in r.reason, r.reason
    # The service still answers.
    assert len(session.get_parameters(NODE, ["waypoints"])["waypoints"]) == 7000
    r = set_atomically(session, {"max_waypoints": 3501})
    assert not r.successful
    assert set_atomically(session, {"waypoints": [0.0, 0.0, 60.0, 200.0], "max_waypoints": 2000}).successful
