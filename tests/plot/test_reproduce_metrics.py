"""The measures run/reproduce tests the thesis's claims with, checked against shapes whose answer
is known analytically."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "run", "lib"))
import reproduce  # noqa: E402

rng = np.random.default_rng(7)

# Debris spread evenly in time along one Kepler ellipse of eccentricity 0.6 (sampled in mean
# anomaly, so dense near apocentre as real debris is): (r95 - r5) / (r95 + r5) is close to e,
# under it because the percentiles stop short of peri- and apocentre. Solved from Kepler's
# equation by Newton's method; the tolerance, 0.05, is what the 5 % tails cost at e = 0.6
# (computed: 0.585).
e_true, a = 0.6, 5.0
mean = rng.uniform(0, 2 * math.pi, 4000)
E = mean.copy()
for _ in range(50):
    E -= (E - e_true * np.sin(E) - mean) / (1 - e_true * np.cos(E))
x = np.stack([a * (np.cos(E) - e_true), a * math.sqrt(1 - e_true**2) * np.sin(E), np.zeros_like(E)], axis=1)
measured = reproduce.ring_eccentricity(x, np.ones(len(x), bool))
assert abs(measured - e_true) < 0.05, measured
# A circle of radius 3 with a 2 % spread in r: e ~ 0.
ring = rng.uniform(0, 2 * math.pi, 2000)
r = 3 * (1 + 0.02 * rng.standard_normal(2000))
circle = np.stack([r * np.cos(ring), r * np.sin(ring), np.zeros_like(r)], axis=1)
assert reproduce.ring_eccentricity(circle, np.ones(2000, bool)) < 0.05

# Axis ratio: a uniform ball is round (sampling noise ~ 1/sqrt(N)). A uniform 1 : 1 : 0.3
# ellipsoid reads a little rounder than 0.3, since keeping the 80 % nearest the centre trims
# the long axes more than the short one: 0.372 measured with these 10^4 points (seed 7); the
# band 0.33-0.41 is wide enough for another seed's noise and excludes both 0.3 and round.
ball = rng.uniform(-1, 1, (20000, 3))
ball = ball[np.linalg.norm(ball, axis=1) < 1]
assert reproduce.axis_ratio(ball) > 0.95, reproduce.axis_ratio(ball)
flat = reproduce.axis_ratio(ball * [1, 1, 0.3])
assert 0.33 < flat < 0.41, flat

# Bound fraction: two particles of mass 1 and 3, only the heavier with v^2/2 + phi < 0.
s = {"v": np.array([[1.0, 0, 0], [0.1, 0, 0]]), "phi": np.array([-0.4, -0.4]), "m": np.array([1.0, 3.0])}
assert reproduce.bound_fraction(s) == 0.75
print("reproduction measures agree with their analytic cases")
