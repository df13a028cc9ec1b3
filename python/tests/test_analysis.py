"""The measures run/reproduce tests the thesis's claims with, checked against shapes whose answer
is known analytically."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "run", "lib"))
import reproduce  # noqa: E402

rng = np.random.default_rng(7)

# Points spread evenly in eccentric anomaly along an ellipse of eccentricity 0.6 about its
# focus: var x = a^2 / 2 and var y = b^2 / 2, so the second-moment ellipticity is e exactly;
# 4000 random points leave a sampling error of ~1/sqrt(4000) of the variances, so 0.02.
e_true, a = 0.6, 5.0
E = rng.uniform(0, 2 * math.pi, 4000)
x = np.stack([a * (np.cos(E) - e_true), a * math.sqrt(1 - e_true**2) * np.sin(E), np.zeros_like(E)], axis=1)
measured = reproduce.ring_eccentricity(x, np.ones(len(x), bool))
assert abs(measured - e_true) < 0.02, measured
# An arc (a quarter of the circle) covers a quarter of the azimuths; the whole circle all.
arc = np.stack([3 * np.cos(E / 4), 3 * np.sin(E / 4), np.zeros_like(E)], axis=1)
assert abs(reproduce.ring_coverage(arc, np.ones(len(E), bool)) - 0.25) < 0.03
assert reproduce.ring_coverage(x, np.ones(len(E), bool)) == 1.0
# Points evenly spaced round a circle: equal variances, ellipticity 0 (to round-off).
ring = np.linspace(0, 2 * math.pi, 360, endpoint=False)
circle = np.stack([3 * np.cos(ring), 3 * np.sin(ring), np.zeros_like(ring)], axis=1)
assert reproduce.ring_eccentricity(circle, np.ones(360, bool)) < 1e-6
# Random points on a circle read above 0 (sampling): the noise floor the report quotes is the
# 95th percentile of that, which must lie above the median of fresh draws.
floor = reproduce.circle_noise(257)
draws = [reproduce.ring_eccentricity(np.stack([np.cos(p), np.sin(p), 0 * p], axis=1), np.ones(257, bool))
         for p in (rng.uniform(0, 2 * math.pi, 257) for _ in range(50))]
assert np.median(draws) < floor < 1, (np.median(draws), floor)

# Axis ratio: a uniform ball is round (sampling noise ~ 1/sqrt(N)). A uniform 1 : 1 : 0.3
# ellipsoid reads rounder than 0.3, since keeping the half nearest the centre trims the long
# axes and not the short one: 0.513 measured with these 10^4 points (seed 7); the band
# 0.47-0.55 allows another seed's noise and excludes both 0.3 and round.
ball = rng.uniform(-1, 1, (20000, 3))
ball = ball[np.linalg.norm(ball, axis=1) < 1]
assert reproduce.axis_ratio(ball) > 0.95, reproduce.axis_ratio(ball)
flat = reproduce.axis_ratio(ball * [1, 1, 0.3])
assert 0.47 < flat < 0.55, flat

# Bound fraction: two particles of mass 1 and 3, only the heavier with v^2/2 + phi < 0.
s = {"v": np.array([[1.0, 0, 0], [0.1, 0, 0]]), "phi": np.array([-0.4, -0.4]), "m": np.array([1.0, 3.0])}
assert reproduce.bound_fraction(s) == 0.75
print("reproduction measures agree with their analytic cases")
