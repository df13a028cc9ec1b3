"""tidesph.analysis on shapes and stars whose answers are known analytically."""
import copy
import math
import os

import numpy as np
import pytest

from tidesph import analysis, io
from tidesph import run as launch

STAR = os.path.join(launch.repository(), "run", "stars", "polytrope-g5_3-n10000.h5")


@pytest.fixture
def rng():
    """A generator of its own for each test, so that a test's draws do not depend on which
    tests ran before it."""
    return np.random.default_rng(7)


@pytest.fixture(scope="module")
def star():
    return io.read_snapshot(STAR)


def test_r80_counts_particles_about_the_centre_of_mass():
    # 10 particles at distances 1..10 from a centre of mass at the origin (mirror pairs in x,
    # unequal masses balanced): 80 % of 10 is the 8th distance, 8 exactly. A mass-weighted or
    # interpolated r80 would read otherwise; a centre taken as the mean, not the mass-weighted
    # one, moves it.
    d = np.arange(1.0, 11.0)
    x = np.zeros((10, 3))
    x[:, 0] = d * np.where(np.arange(10) % 2 == 0, 1.0, -1.0)
    x[:, 1] = 0.0
    # masses chosen so that sum m x = 0: each particle's mass inversely proportional to its
    # distance, with the sign alternating, balances pairwise (1/d * d = 1, five up, five down)
    m = 1.0 / d
    centre = (m[:, None] * x).sum(0) / m.sum()
    assert abs(centre[0]) < 1e-15
    assert analysis.r80(x, m) == 8.0
    # ceil(0.8 * 11) = 9: with an eleventh particle at the centre, the 9th smallest is 8
    x11, m11 = np.vstack([x, np.zeros(3)]), np.append(m, 1.0)
    assert analysis.r80(x11, m11) == 8.0


GM = 123.37  # the seed's point mass (docs/physics.md §7)


def kepler_ellipse(rng, e, n, anomalies=(-math.pi, math.pi)):
    """(x, v) of n particles on Kepler orbits of eccentricity e about G M = GM at the origin,
    pericentre along +x, semi-major axes spread over a factor 4, filled evenly in time (uniform
    mean anomaly within `anomalies`)."""
    mean_anomaly = rng.uniform(*anomalies, n)
    E = mean_anomaly.copy()
    for _ in range(60):  # Kepler's equation by fixed-point iteration: converges for e < 1
        E = mean_anomaly + e * np.sin(E)
    a = rng.uniform(2.0, 8.0, n)
    b = a * math.sqrt(1 - e * e)
    E_dot = np.sqrt(GM / a**3) / (1 - e * np.cos(E))
    x = np.stack([a * (np.cos(E) - e), b * np.sin(E), np.zeros(n)], axis=1)
    v = np.stack([-a * np.sin(E) * E_dot, b * np.cos(E) * E_dot, np.zeros(n)], axis=1)
    return x, v


@pytest.mark.parametrize("e_true", [0.17, 0.6, 0.9])
def test_kepler_ring_reads_the_eccentricity_of_a_filled_ellipse(rng, e_true):
    # A time-filled Kepler ellipse has its centroid at -(3/2) a e from the focus and mean r
    # a (1 + e^2 / 2): offset 3 e / (2 + e^2) however the semi-major axes spread. With 4000
    # points the e read from it scatters by 0.009 at e = 0.17 and less at larger e (20 draws:
    # at most 0.022 off), so 0.03; the wrong root of the quadratic, or the centroid measured
    # from the ellipse's centre, would be off by far more.
    x, v = kepler_ellipse(rng, e_true, 4000)
    ring = analysis.kepler_ring(x, v, np.ones(4000, bool), GM)
    assert abs(ring["offset"] - 3 * e_true / (2 + e_true**2)) < 0.03
    assert abs(ring["eccentricity"] - e_true) < 0.03
    # Every particle's eccentricity vector is the orbit's (to round-off and Kepler's equation's
    # convergence), wherever it is along it.
    assert abs(ring["orbit_eccentricity"] - e_true) < 1e-9
    # Filled round its orbit: every sector of mean anomaly holds its share (~111 points each,
    # a quarter of that, 28, is eight standard deviations below it).
    assert ring["coverage"] == 1.0


def test_kepler_ring_coverage_of_a_stream_is_its_share_of_the_orbit(rng):
    # The same e = 0.9 orbits filled over a quarter of the mean anomaly only (a stream not yet
    # wrapped round, about pericentre): mean anomaly -45 to 45 degrees fills the 8 sectors
    # between -40 and 40 and half of the two at its ends (~220 points each, far above a quarter
    # of the mean, 28): 10 of 36. Counted by azimuth the same stream covers 16 of 36 sectors,
    # more than the closed ring of this orbit would (about 12, its time crowded at apocentre).
    x, v = kepler_ellipse(rng, 0.9, 4000, anomalies=(-math.pi / 4, math.pi / 4))
    ring = analysis.kepler_ring(x, v, np.ones(4000, bool), GM)
    assert abs(ring["coverage"] - 10 / 36) < 1e-12


def test_a_circle_reads_circular_and_random_azimuths_stay_under_the_noise_floor(rng):
    # Evenly spaced round a circle: centroid at the centre (to round-off), e = 0, all sectors.
    # Circular velocities: every eccentricity vector 0, and the mean anomaly is the azimuth.
    phi = np.linspace(0, 2 * math.pi, 360, endpoint=False)
    circle = np.stack([3 * np.cos(phi), 3 * np.sin(phi), np.zeros_like(phi)], axis=1)
    speed = math.sqrt(GM / 3)
    circling = np.stack([-speed * np.sin(phi), speed * np.cos(phi), np.zeros_like(phi)], axis=1)
    ring = analysis.kepler_ring(circle, circling, np.ones(360, bool), GM)
    assert ring["offset"] < 1e-12 and ring["eccentricity"] < 1e-12 and ring["coverage"] == 1.0
    assert ring["orbit_eccentricity"] < 1e-12
    # Random azimuths: |mean of exp(i phi)| is Rayleigh distributed with sigma^2 = 1 / (2 n), so
    # the 95th percentile is sqrt(-ln(0.05) / n) = 1.731 / sqrt(n); 2000 draws leave ~3 % error.
    for n in (257, 2000):
        floor = analysis.circle_offset_noise(n)
        assert abs(floor * math.sqrt(n) / math.sqrt(-math.log(0.05)) - 1) < 0.05
    floor = analysis.circle_offset_noise(257)
    draws = []
    for _ in range(50):
        p = rng.uniform(0, 2 * math.pi, 257)
        on_circle = np.stack([np.cos(p), np.sin(p), 0 * p], axis=1)
        draws.append(analysis.kepler_ring(on_circle, 0 * on_circle, np.ones(257, bool), GM)["offset"])
    assert np.median(draws) < floor < 1
    # Random azimuths at spread radii: the centroid's spread grows by sqrt(<r^2>) / <r>, 1.0408
    # for r uniform in [1, 3] (the floor of a thin ring would call such a circle elliptical 6 %
    # of the time instead of 5 %). The same phases are drawn for both: 1 % is sampling's share.
    radii = rng.uniform(1.0, 3.0, 500)
    spread = math.sqrt(np.mean(radii**2)) / np.mean(radii)
    assert abs(analysis.circle_offset_noise(radii) / analysis.circle_offset_noise(500) / spread - 1) < 0.01
    # Too few particles to judge, or particles without a finite state: NaN, not a verdict.
    assert math.isnan(analysis.kepler_ring(circle[:20], circling[:20], np.ones(20, bool), GM)["coverage"])
    broken = circle.copy()
    broken[:340] = np.nan
    assert math.isnan(analysis.kepler_ring(broken, circling, np.ones(360, bool), GM)["coverage"])


def test_axis_ratio(rng):
    # A uniform ball is round (sampling noise ~ 1/sqrt(N)). A uniform 1 : 1 : 0.3 ellipsoid
    # reads rounder than 0.3, since keeping the half nearest the centre trims the long axes and
    # not the short one: 0.513 with these 10^4 points (seed 7); the band 0.47-0.55 allows another
    # seed's noise and excludes both 0.3 and round.
    ball = rng.uniform(-1, 1, (20000, 3))
    ball = ball[np.linalg.norm(ball, axis=1) < 1]
    assert analysis.axis_ratio(ball) > 0.95
    assert 0.47 < analysis.axis_ratio(ball * [1, 1, 0.3]) < 0.55


def test_bound_fraction():
    # Two particles of mass 1 and 3, only the heavier with v^2/2 + phi < 0.
    s = {"v": np.array([[1.0, 0, 0], [0.1, 0, 0]]), "phi": np.array([-0.4, -0.4]), "m": np.array([1.0, 3.0])}
    assert analysis.bound_fraction(s) == 0.75


def test_a_relaxed_star_is_self_bound_whole(star):
    # Its kinetic energy is ~1e-6 of its binding.
    mask, _, _ = analysis.self_bound(star)
    assert mask.all()


def test_flung_envelope_leaves_the_remnant(star):
    # The outer 30 % of the mass (by radius) flung outwards at 3 times the escape speed from the
    # surface (sqrt(2 G M / R) = 1.41) leaves; the inner 70 % stays bound: exactly 0.7 of the
    # particles (equal masses), as their own potential binds them (|phi| ~ 1 against the 1e-3
    # kinetic energy).
    kicked = copy.deepcopy(star)
    _, centre, _ = analysis.self_bound(star)
    r = np.linalg.norm(kicked["x"] - centre, axis=1)
    outer = r > np.quantile(r, 0.7)
    kicked["v"][outer] += 3 * math.sqrt(2.0) * (kicked["x"][outer] - centre) / r[outer, None]
    mask, _, _ = analysis.self_bound(kicked)
    assert abs(mask.mean() - 0.7) < 1e-3
    assert not (mask & outer).any()


def test_member_potential_is_the_softened_pairwise_sum(rng):
    # Against the sum written out pair by pair: the matrix form's rounding (~1e-16 |y|^2 against
    # h^2 ~ 1e-2 here, with the cloud 30 from the origin) leaves ~1e-13 of phi.
    x = 30.0 + rng.normal(size=(300, 3))
    m, h = rng.uniform(0.5, 1.5, 300), rng.uniform(0.05, 0.2, 300)
    members = np.sort(rng.choice(300, 120, replace=False))
    phi = analysis.member_potential(x, members, m, h, 0.7)
    by_hand = np.array([-0.7 * sum(m[j] / math.sqrt(np.sum((x[i] - x[j]) ** 2) + h[j] ** 2)
                                   for j in members if j != i) for i in range(300)])
    assert np.max(np.abs(phi / by_hand - 1)) < 1e-12


def test_sampling_the_members_reaches_the_same_remnant(star, rng):
    # The outer half of the star kicked outwards at 0.5 to 1.5 times sqrt(2 G M / R), each its
    # own: some stay, some leave (0.78 of the star stays, an edge among the particles). With its
    # first passes pulled by 1000 of the members drawn at random, the remnant is the exact pull's
    # fixed point all the same, the same particles to the last; a sampling that decided the
    # answer would leave its noise, ~3 % of phi, on the edge.
    kicked = copy.deepcopy(star)
    _, centre, _ = analysis.self_bound(star)
    r = np.linalg.norm(kicked["x"] - centre, axis=1)
    outer = r > np.quantile(r, 0.5)
    speed = math.sqrt(2.0) * rng.uniform(0.5, 1.5, outer.sum())
    kicked["v"][outer] += speed[:, None] * (kicked["x"][outer] - centre) / r[outer, None]
    exact, _, _ = analysis.self_bound(kicked)
    sampled, _, _ = analysis.self_bound(kicked, sample=1000)
    assert 0.6 < exact.mean() < 0.95
    assert np.array_equal(exact, sampled)


def test_orbital_energy_and_return_period(star):
    # The star's particles at rest at r ~ 100 from a hole of G M = 1e4 (G = 1 here): each has
    # eps = -G M / r_i exactly, and returns one Kepler period 2 pi sqrt(a^3 / G M) with
    # a = -G M / (2 eps) later.
    far = copy.deepcopy(star)
    far["G"] = 1.0
    far["hole_mass"] = 1e4
    far["hole_x"] = np.array([-100.0, 0.0, 0.0])
    far["v"][:] = 0.0
    eps = analysis.orbital_energy(far)
    np.testing.assert_allclose(eps, -1e4 / np.linalg.norm(far["x"] - far["hole_x"], axis=1), rtol=1e-14)
    a = 1e4 / (-2 * eps)
    np.testing.assert_allclose(analysis.return_period(1e4, eps), 2 * math.pi * np.sqrt(a**3 / 1e4), rtol=1e-12)
    # The Paczynski-Wiita potential -G M / (r - a): the same particles, r less a.
    far["hole_pw_radius"] = 2.0
    np.testing.assert_allclose(analysis.orbital_energy(far),
                               -1e4 / (np.linalg.norm(far["x"] - far["hole_x"], axis=1) - 2.0), rtol=1e-14)


def test_dmde_integrates_to_the_mass_inside_its_range(rng):
    # 10^5 particles of equal mass 1e-5 with eps uniform over [-2, 2] spreads: dM/deps is 0.25 per
    # unit spread where the particles are and 0 beyond; its integral is the total mass, 1. A
    # histogram not divided by its bin width, or eps not divided by the spread, fails.
    eps = rng.uniform(-2.0, 2.0, 100000) * 0.3
    edges, values = analysis.dmde(eps, np.full(len(eps), 1e-5), spread=0.3, bins=60)
    width = edges[1] - edges[0]
    assert abs(values.sum() * width - 1.0) < 1e-12
    inside = (edges[:-1] >= -2.0) & (edges[1:] <= 2.0)
    assert np.all(np.abs(values[inside] - 0.25) < 0.25 * 0.1)  # ~2500 particles a bin: 2 % noise, 5 sigma
    assert np.all(values[(edges[1:] <= -2.0) | (edges[:-1] >= 2.0)] == 0.0)


def test_fallback_of_a_flat_energy_distribution_falls_as_t_to_the_minus_five_thirds(rng):
    # With dM/deps constant, dM/dt = dM/deps |deps/dt|, and t = 2 pi G M (-2 eps)^(-3/2) gives
    # |deps/dt| proportional to t^(-5/3): the rate's log-log slope is -5/3 (Rees 1988, Phinney
    # 1989). The mass in each log-spaced bin, not divided by the bin's width, would read -2/3.
    eps = -rng.uniform(1e-3, 1.0, 400000)
    t = analysis.return_period(1.0, eps)
    edges, rate = analysis.fallback_rate(t, np.full(len(t), 1.0 / len(t)), bins=30, span=100.0)
    centres = np.sqrt(edges[1:] * edges[:-1])
    keep = rate > 0
    slope = np.polyfit(np.log(centres[keep][2:]), np.log(rate[keep][2:]), 1)[0]
    assert abs(slope + 5.0 / 3.0) < 0.05
    assert len(edges) == 31  # 30 bins


def test_disruption_splits_the_debris_into_bound_and_unbound(star):
    # The relaxed star (G M = 1, R = 1) at rest 10^5 from a point mass of 10^6 (G M_bh / r = 10):
    # its outer 30 % (by radius) flung out at 3 escape speeds on the +x side (v^2 / 2 = 9: eps =
    # -1 about the hole, bound to it) and at 5 on the -x side (v^2 / 2 = 25: eps = +15, unbound).
    # The remnant is the inner 70 %; the debris splits exactly by side; dM/deps integrates to
    # the stripped mass and the fall-back rate to the bound mass.
    s = copy.deepcopy(star)
    _, centre, _ = analysis.self_bound(star)
    d = s["x"] - centre
    r = np.linalg.norm(d, axis=1)
    outer = r > np.quantile(r, 0.7)
    plus = outer & (d[:, 0] > 0)
    minus = outer & ~plus
    escape = math.sqrt(2.0)
    s["v"][plus] += 3 * escape * d[plus] / r[plus, None]
    s["v"][minus] += 5 * escape * d[minus] / r[minus, None]
    s["hole_mass"], s["hole_x"] = 1e6, np.array([-1e5, 0.0, 0.0])
    total = s["m"].sum()
    result = analysis.disruption(s, star_mass=float(total), pericentre_time=0.0)
    assert abs(result["remnant"] - s["m"][~outer].sum() / total) < 1e-12
    assert abs(result["bound"] - s["m"][plus].sum() / total) < 1e-12
    assert abs(result["unbound"] - s["m"][minus].sum() / total) < 1e-12
    width = result["dmde_edges"][1] - result["dmde_edges"][0]
    assert abs(sum(result["dmde"]) * width - result["stripped"]) < 1e-12
    returned = np.array(result["fallback"]) * np.diff(result["fallback_edges"])
    assert abs(returned.sum() - s["m"][plus].sum()) < 1e-12


def test_disruption_of_an_untouched_star_strips_nothing(star):
    # The relaxed star far from a heavy point mass (10^6 times, 1000 tidal radii away) and at
    # rest: the remnant is the whole star; stripped, bound and unbound debris are 0.
    s = copy.deepcopy(star)
    s["hole_mass"], s["hole_x"] = 1e6 * s["m"].sum(), np.array([-1e5, 0.0, 0.0])
    result = analysis.disruption(s, star_mass=float(s["m"].sum()))
    assert result["remnant"] == 1.0 and result["stripped"] == 0.0
    assert result["bound"] == 0.0 and result["unbound"] == 0.0
    assert abs(result["tidal_radius"] - 100.0) < 1e-9  # R (M_bh / M)^(1/3) = 1 x 10^2


@pytest.mark.parametrize("gamma, expected", [(1.0, 0.35124), (4.0 / 3.0, 0.45525), (5.0 / 3.0, 0.57131), (2.0, 0.70248)])
def test_virial_sound_speed_by_hand(gamma, expected):
    # A collision star: M = 2.0944 (density 1/2, R = 1), G = 3 pi / 32. By hand: c_s0^2 =
    # gamma G M / (5 R rho^(gamma - 1)); G M / 5 = 0.123370, rho^(gamma - 1) = 1, 0.79370,
    # 0.62996, 0.5 for gamma = 1, 4/3, 5/3, 2. A formula without the density term would give
    # 0.4056 at gamma 4/3, one with 3/5 in place of 1/5 three times these values squared.
    G = 3 * math.pi / 32
    mass = 4.0 / 3.0 * math.pi * 0.5
    assert abs(analysis.virial_sound_speed(gamma, G, mass, 1.0) - expected) < 1e-5
    # The tidal scenes' star, density 1 (M = 4 pi / 3), gamma 4/3: 0.57358.
    assert abs(analysis.virial_sound_speed(4.0 / 3.0, G, 2 * mass, 1.0) - 0.57358) < 1e-5


def test_virial_of_forces_is_the_potential_energy_for_pair_gravity():
    # For forces between pairs that fall as 1/r^2, sum_i m_i x_i . a_i equals the potential
    # energy W = -sum_(i<j) G m_i m_j / r_ij (Clausius), about any centre, since the forces sum
    # to zero. The masses are unequal, so a sum not weighted by them misses W by their spread
    # (it reads 0.78 W here, one weighted by m^2 1.40 W).
    rng = np.random.default_rng(3)
    x = rng.normal(size=(60, 3)) + np.array([5.0, -2.0, 1.0])
    m = rng.uniform(0.5, 2.0, 60)
    G = 0.7
    d = x[:, None, :] - x[None, :, :]
    r = np.linalg.norm(d, axis=2)
    np.fill_diagonal(r, np.inf)
    a = -G * np.einsum("j,ijk->ik", m, d / r[:, :, None] ** 3)
    W = -0.5 * G * np.sum(m[:, None] * m[None, :] / r)
    assert abs(analysis.virial_of_forces({"m": m, "x": x, "a": a}) / W - 1) < 1e-12
    # A uniform pull on every particle moves the centre of mass but does not deform the cloud:
    # about the centre of mass it adds nothing. About the origin it would add sum m x . g,
    # 1.2 |W| here (the cloud sits 5.5 from the origin).
    g = np.array([3.0, -1.0, 0.5])
    assert abs(analysis.virial_of_forces({"m": m, "x": x, "a": a + g}) / W - 1) < 1e-12


@pytest.mark.parametrize("pw_radius", [0.0, 0.3])
def test_gas_energy_by_hand(pw_radius):
    # Two particles of masses 1 and 3 moving at (2, 0, 0) and (2, 1, 0), beside a point mass of
    # G M = 5 at (1, 1, 0) (Newtonian, or Paczynski-Wiita of a = 0.3). Their own pair energy is
    # -0.8 (so phi_self_i = -0.8 / m_i), their u 0.5 and 0.25. By hand: the centre of mass moves
    # at (2, 0.75, 0), so K = (1/2)(1 (0.75)^2 + 3 (0.25)^2) = 0.375; U = 0.5 + 0.75 = 1.25;
    # W = (1/2)(1 (-0.8) + 3 (-0.8 / 3)) = -0.8, the pair counted once. K in the frame of the
    # point mass reads 9.5, about the unweighted mean velocity 0.5; a point mass left in W adds
    # -(1/2)(5 / r1 + 15 / r2), -5.1 or more; one taken as at the origin gives W = -2.2 (a = 0).
    m = np.array([1.0, 3.0])
    x = np.array([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    hole = np.array([1.0, 1.0, 0.0])
    r = np.linalg.norm(x - hole, axis=1)
    self_phi = np.array([-0.8 / 1.0, -0.8 / 3.0])
    snap = {"m": m, "x": x, "v": np.array([[2.0, 0.0, 0.0], [2.0, 1.0, 0.0]]), "u": np.array([0.5, 0.25]),
            "phi": self_phi - 5.0 / (r - pw_radius), "G": 1.0, "hole_mass": 5.0,
            "hole_x": hole, "hole_pw_radius": pw_radius, "hole_potential": "newtonian"}
    K, U, W = analysis.gas_energy(snap)
    assert abs(K - 0.375) < 1e-12 and abs(U - 1.25) < 1e-12 and abs(W + 0.8) < 1e-12
    with pytest.raises(ValueError, match="generalized_newtonian"):
        analysis.gas_energy(dict(snap, hole_potential="generalized_newtonian"))


def test_apsidal_advance_near_parabolic_is_the_parabolic_shift():
    # A barely bound orbit of pericentre 10 a advances as the parabolic one: 30.729 degrees
    # under the generalized Newtonian potential (Schwarzschild's geodesic integral), 20.622
    # under Paczynski-Wiita, none under Newtonian gravity; a wrong radial term (a factor f
    # missing) is off by degrees. E = -1e-5 G M / a shifts it by ~1e-4 degrees.
    gm, a = 1.0, 0.3
    rp = 10 * a
    h_pw = math.sqrt(2 * gm * rp * rp / (rp - a))
    for potential, h, expected in (("generalized_newtonian", h_pw, 30.729), ("paczynski_wiita", h_pw, 20.622),
                                   ("newtonian", math.sqrt(2 * gm * rp), 0.0)):
        r_p, r_a = analysis.apsides(potential, gm, a, -1e-5, h)
        assert abs(r_p - rp) < 1e-3 * rp  # E = -1e-5 moves it by ~1e-4
        advance = math.degrees(analysis.apsidal_advance(potential, gm, a, -1e-5, h))
        assert abs(advance - expected) < 0.005, (potential, advance)


def test_self_intersection_of_a_precessed_ellipse():
    # Two ellipses of r_p = 1, r_a = 9 (e = 0.8) rotated by 60 degrees cross at true anomaly
    # pi + 30 degrees: r = 1.8 / (1 - 0.8 cos 30 deg) = 5.85; with no advance they coincide
    # and the formula gives the apocentre.
    assert abs(analysis.self_intersection_radius(1.0, 9.0, math.radians(60)) - 1.8 / (1 - 0.8 * math.cos(math.radians(30)))) < 1e-12
    assert abs(analysis.self_intersection_radius(1.0, 9.0, 0.0) - 9.0) < 1e-12


def test_fallback_summary_finds_the_peak_and_the_late_slope():
    # A rate rising to its peak at t = 10 and falling as t^(-5/3) after, in 39 log bins from 1 to
    # 300: the fit beyond 3 t_peak recovers -5/3 to round-off and its error is ~0; with every
    # second bin's rate scattered by +-10 % the slope stays within 0.1 of it and the error grows
    # to a few hundredths. A fit that took in the rise (from 0.3 t_peak) would give -1.0.
    edges = np.logspace(0, np.log10(300), 40)
    t = np.sqrt(edges[1:] * edges[:-1])
    rate = np.where(t < 10, (t / 10) ** 2, (t / 10) ** (-5.0 / 3.0))
    s = analysis.fallback_summary(edges, rate, particle_mass=1e-9)
    assert abs(s["peak_time"] - t[np.argmax(rate)]) < 1e-12 and s["peak_rate"] == rate.max()
    assert abs(s["slope"] + 5.0 / 3.0) < 1e-9 and s["slope_error"] < 1e-9
    noisy = rate * np.where(np.arange(len(rate)) % 2 == 0, 1.1, 0.9)
    s = analysis.fallback_summary(edges, noisy, particle_mass=1e-9)
    assert abs(s["slope"] + 5.0 / 3.0) < 0.1 and 0.005 < s["slope_error"] < 0.1
    # Bins of fewer than 10 particles are left out: with particles of mass 10 (rates under 1 in
    # bins of width under 10) no bin counts, and with too few bins there is no slope.
    assert math.isnan(analysis.fallback_summary(edges, rate, particle_mass=10.0)["slope"])
