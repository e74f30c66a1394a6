"""The benchmark chain: parameters, joint axes and the test state (shared by every peer script).

An N-link spatial chain on a fixed base. Joint i rotates by q_i about its parent frame's z axis for odd i and
its x axis for even i; body i's centre of mass sits at (0, -l_i, 0) in its own frame and joint i+1 at
(0, -2 l_i, 0). Gravity is (0, -g, 0) in the world frame.
"""

import math

G = 9.81


def axis(i):
    """Joint axis of joint i (1-based): 'z' for odd i, 'x' for even i."""
    return "z" if i % 2 == 1 else "x"


def params(i):
    """(m, l, ixx, iyy, izz) of body i (1-based)."""
    return (1.0 + 0.1 * i, 0.2 + 0.01 * i, 0.02 + 0.002 * i, 0.01 + 0.001 * i, 0.025 + 0.002 * i)


def test_state(n):
    """(q, qd) at the test state, as lists of floats."""
    q = [math.sin(0.7 * i + 0.3) for i in range(1, n + 1)]
    qd = [math.cos(1.1 * i) for i in range(1, n + 1)]
    return q, qd
