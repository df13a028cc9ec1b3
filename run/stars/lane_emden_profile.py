"""Writes the n = 3 polytrope of one solar mass and radius as MESA writes a profile (its header
block, then named columns from the surface in: zone, mass in M_sun, radius in R_sun, logRho and
logP in cgs), for run/scenes/relax-profile.yaml and as an example of the format that
`layout: profile` reads.

  /usr/bin/python3 run/stars/lane_emden_profile.py OUT [ZONES]

Lane-Emden's theta'' + (2 / xi) theta' + theta^3 = 0 by classic RK4 (20 steps a zone), the
enclosed mass by the trapezoid rule between its nodes, the star rho = rho_c theta^3,
P = K rho^(4/3) with G = 6.67430e-8 (cgs); the last zone sits just inside the surface
(xi_1 (1 - 1e-6)), where a MESA model's photosphere would be.
"""
import math
import sys

import numpy as np

G_CGS = 6.67430e-8  # CODATA 2018
M_SUN, R_SUN = 1.9884e33, 6.957e10  # MESA's


def lane_emden(n, end=None, steps=None, step=1e-4):
    """xi and theta on RK4's nodes from the centre: to the first zero of theta (at `step`), or,
    given `end`, to it in `steps` equal steps. Returns the nodes and, without `end`, xi_1."""
    def rhs(xi, y):
        theta, slope = y
        return np.array([slope, -max(theta, 0.0) ** n - 2.0 * slope / xi])

    if end is not None:
        step = end / steps
    # The first step by the series theta = 1 - xi^2 / 6 + n xi^4 / 120 (its error ~xi^6), then
    # RK4: node j at j * step.
    xi = step
    y = np.array([1.0 - xi ** 2 / 6.0 + n * xi ** 4 / 120.0, -xi / 3.0 + n * xi ** 3 / 30.0])
    xs, thetas = [0.0, xi], [1.0, y[0]]
    h = step
    while (end is None and y[0] > 0) or (end is not None and len(xs) < steps + 1):
        k1 = rhs(xi, y)
        k2 = rhs(xi + h / 2, y + h / 2 * k1)
        k3 = rhs(xi + h / 2, y + h / 2 * k2)
        k4 = rhs(xi + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xi = (len(xs)) * step
        xs.append(xi)
        thetas.append(y[0])
    if end is not None:
        return np.array(xs), np.array(thetas)
    t0, t1 = thetas[-2], thetas[-1]
    return xs[-2] + (xs[-1] - xs[-2]) * t0 / (t0 - t1)


def main():
    out = sys.argv[1]
    zones = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    n = 3.0
    xi1 = lane_emden(n)
    # Every zone on a node (20 steps a zone); the enclosed mass by the trapezoid rule on
    # xi^2 theta^n between nodes, which rises by construction, normalised at the outermost zone.
    sub = 20
    xs, theta = lane_emden(n, end=xi1 * (1 - 1e-6), steps=zones * sub)
    density = np.maximum(theta, 0.0) ** n
    mass = np.concatenate([[0.0], np.cumsum(0.5 * (xs[1:] ** 2 * density[1:] + xs[:-1] ** 2 * density[:-1])
                                            * np.diff(xs))])
    omega = mass[-1]  # -xi_1^2 theta'(xi_1), to the trapezoid's error and the last 1e-6 of xi
    alpha = R_SUN / xi1
    rho_c = M_SUN / (4 * math.pi * alpha ** 3 * omega)
    # alpha^2 = (n + 1) K rho_c^(1/n - 1) / (4 pi G)
    k = alpha ** 2 * 4 * math.pi * G_CGS / ((n + 1) * rho_c ** (1 / n - 1))
    with open(out, "w") as f:
        f.write("  1  2  3\n  model_number  num_zones  star_age\n  1  %d  0.0\n\n" % zones)
        f.write("  1  2  3  4  5\n  zone  mass  radius  logRho  logP\n")
        for z in range(zones):
            node = (zones - z) * sub
            rho = rho_c * density[node]
            f.write("%d %.16e %.16e %.16e %.16e\n" % (z + 1, mass[node] / omega, xs[node] * alpha / R_SUN,
                                                      math.log10(rho), math.log10(k * rho ** (1 + 1 / n))))


if __name__ == "__main__":
    main()
