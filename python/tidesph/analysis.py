"""Measures of a snapshot: the sizes, energies and shapes the studies test claims with.

Every function takes numpy arrays or a tidesph.io.Snapshot and knows nothing of files.

- r80: the radius about the centre of mass holding 80 % of the particles, as timeseries.csv's
  r80 column (the C++ diagnostics compute the same number).
- virial_of_forces: sum m (x - x_cm) . a, zero for a gas at rest whose forces start neither a
  collapse nor an expansion (what virial_sound_speed aims at, for the code's own particles).
- specific_energy, bound_fraction: v^2 / 2 + phi of each particle (phi: self-gravity and point
  mass, the snapshot's Potential), and the mass with a negative one.
- self_bound: the self-bound remnant, by the iterative energy criterion. Start from the 10 %
  densest particles; the remnant's centre of mass and velocity are those of its members; a
  particle belongs if 1/2 |v - v_c|^2 + phi_c < 0, phi_c the members' own gravity (internal
  energy left out, as in Guillochon & Ramirez-Ruiz 2013); repeat until the membership no longer
  changes (past 2 x 10^4 members, the first passes pulled by a random sample of them, which
  reaches the same fixed point sooner). phi_c is Plummer-softened with each member's h (the
  code's erf softening has the same reach; only the sign of the energy is used).
- orbital_energy, return_period, dmde, fallback_rate, disruption: the debris of a tidal
  disruption. Specific orbital energy about the point mass eps = v^2 / 2 - G M / r (r - a for a
  Paczynski-Wiita point mass); dM/deps in units of the frozen-in spread G M R / r_t^2; the
  fall-back rate, each bound particle returning one Kepler period 2 pi G M / (-2 eps)^(3/2)
  after the star's pericentre.
- kepler_ring, circle_offset_noise, axis_ratio: the shape of debris rings about the point mass
  and of a distorted star.
"""
import math

import numpy as np


def r80(x, m, fraction=0.8):
    """The smallest distance from the centre of mass (weighted by m) within which `fraction` of
    the particles lie: the ceil(fraction N)-th smallest distance (a count, not a mass)."""
    if len(x) == 0:
        return 0.0
    centre = (m[:, None] * x).sum(0) / m.sum()
    d = np.sort(np.linalg.norm(x - centre, axis=1))
    return float(d[math.ceil(fraction * len(d)) - 1])


def virial_sound_speed(gamma, G, mass, radius):
    """The c_s0 (at rho0 = 1) that puts a uniform sphere of `mass` and `radius` of a polytropic
    gas, c_s^2 = c_s0^2 rho^(gamma - 1), in virial equilibrium: 3 M P / rho = 3 M c_s^2 / gamma
    (the thermal term, 2 U for gamma = 5/3) equal to |W| = 3/5 G M^2 / R at its own density
    rho = 3 M / (4 pi R^3): c_s0^2 = gamma G M / (5 R rho^(gamma - 1)). The principle by which the
    seed scenes' hydro.sound_speed is chosen (docs/reproduction.md)."""
    rho = 3.0 * mass / (4.0 * math.pi * radius**3)
    return math.sqrt(gamma * G * mass / (5.0 * radius * rho ** (gamma - 1.0)))


def virial_of_forces(snap):
    """sum_i m_i (x_i - x_cm) . a_i: half the second time derivative of the moment of inertia
    about the centre of mass of a gas at rest (plus sum m v^2 where it moves). Zero where the
    forces, as the code evaluates them on these particles, neither start a collapse nor an
    expansion: the discrete form of 3 (integral of P dV) + W = 0."""
    m = snap["m"]
    d = snap["x"] - (m[:, None] * snap["x"]).sum(axis=0) / m.sum()
    return float(np.sum(m * np.einsum("ij,ij->i", d, snap["a"])))


def specific_energy(snap):
    """v^2 / 2 + phi of each gas particle (phi: the snapshot's potential, self-gravity and
    point mass)."""
    return 0.5 * np.sum(snap["v"] ** 2, axis=1) + snap["phi"]


def point_mass_potential(snap):
    """The point mass's share of each gas particle's phi, -G M / (r - a_PW) (docs/physics.md §7:
    a_PW the Schwarzschild radius under paczynski_wiita, 0 under the other potentials); zeros
    without a point mass."""
    if snap.get("hole_mass", 0.0) <= 0:
        return np.zeros(len(snap["m"]))
    r = np.linalg.norm(snap["x"] - snap["hole_x"], axis=1)
    return -(snap["G"] * snap["hole_mass"]) / (r - snap["hole_pw_radius"])


def gas_energy(snap):
    """(K, U, W) of the gas about its own centre of mass: K = sum m |v - v_cm|^2 / 2, U = sum m u,
    W = (1/2) sum m phi_self, phi_self the snapshot's potential less the point mass's
    (point_mass_potential). K + U + W is the gas's own energy, which the point
    mass's tides change: a self-gravitating gas with K + U + W > 0 has no equilibrium that holds
    all of it together. Not for a generalized_newtonian point mass, whose share of phi depends on
    each particle's velocity (ValueError)."""
    if snap.get("hole_potential") == "generalized_newtonian":
        raise ValueError("gas_energy: the generalized_newtonian potential's share of phi is velocity-dependent")
    m = snap["m"]
    v = snap["v"] - (m[:, None] * snap["v"]).sum(axis=0) / m.sum()
    phi = snap["phi"] - point_mass_potential(snap)
    return float(0.5 * np.sum(m * np.sum(v ** 2, axis=1))), float(np.sum(m * snap["u"])), float(0.5 * np.sum(m * phi))


def bound_fraction(snap):
    """The fraction of the gas mass with negative specific energy (nan without gas; needs the
    potential, which a snapshot has and a star file of run/stars does not)."""
    if len(snap["m"]) == 0:
        return float("nan")
    return float(np.sum(snap["m"][specific_energy(snap) < 0]) / np.sum(snap["m"]))


def distances_by_id(ids_a, x_a, ids_b, x_b):
    """The distance between two runs' positions of each particle both still have (each run's ids
    sorted ascending), and how many those are: how runs whose point mass absorbed different
    particles are compared."""
    common = np.intersect1d(ids_a, ids_b)
    d = np.linalg.norm(x_a[np.searchsorted(ids_a, common)] - x_b[np.searchsorted(ids_b, common)], axis=1)
    return d, len(common)


def member_potential(x, members, m, h, G, weight=1.0):
    """phi_i = -G weight sum_{j in members, j != i} m_j / sqrt(r_ij^2 + h_j^2), for every particle
    i. r_ij^2 + h_j^2 is |y_i|^2 + (|y_j|^2 + h_j^2) - 2 y_i . y_j with y the positions about the
    members' mean, so that a block of pairs costs one matrix product and a square root (the
    rounding, ~1e-16 |y|^2, stays far under h_j^2)."""
    y = x - x[members].mean(axis=0)
    ys, ms = y[members], m[members]
    y2 = np.einsum("ij,ij->i", y, y)
    ys2 = y2[members] + h[members] ** 2
    phi = np.zeros(len(x))
    chunk = max(1, 4_000_000 // max(1, len(members)))  # ~32 MB of pairs at a time
    for start in range(0, len(x), chunk):
        block = y[start:start + chunk] @ ys.T
        block *= -2.0
        block += y2[start:start + chunk, None]
        block += ys2[None, :]
        np.sqrt(block, out=block)
        phi[start:start + chunk] = -G * weight * (ms / block).sum(axis=1)
    # each member's own term, -G m_i / h_i, is not a pull on itself
    phi[members] += G * weight * ms / h[members]
    return phi


def self_bound(snap, max_iterations=100, sample=20000, seed=1):
    """(mask of the remnant's members, its centre of mass, its velocity); an empty mask where
    nothing holds together. Where the members number more than `sample`, the iteration first
    runs on the pull of `sample` of them drawn at random (each weighted by members / sample),
    until the membership changes by under 0.5 % from one pass to the next: near the fixed point
    at a fraction of the cost (at 10^5 particles a pass over every member takes a minute). From
    there every member pulls, until the membership no longer changes (or flips between the same
    two sets, where the last is kept): the same fixed point as without the sampling."""
    x, v, m, h, G = snap["x"], snap["v"], snap["m"], snap["h"], snap["G"]
    members = np.argsort(-snap["rho"])[: max(1, len(m) // 10)]
    rng = np.random.default_rng(seed)
    sampling = len(m) // 2 > sample
    before = None
    for _ in range(max_iterations):
        mass = m[members].sum()
        centre = (m[members, None] * x[members]).sum(0) / mass
        velocity = (m[members, None] * v[members]).sum(0) / mass
        if sampling and len(members) > sample:
            pulling = np.sort(rng.choice(members, sample, replace=False))
            phi = member_potential(x, pulling, m, h, G, weight=mass / m[pulling].sum())
        else:
            pulling, phi = members, member_potential(x, members, m, h, G)
        energy = 0.5 * ((v - velocity) ** 2).sum(1) + phi
        new = np.flatnonzero(energy < 0.0)
        if len(new) < 2:  # nothing holds together: a full disruption
            return np.zeros(len(m), bool), centre, velocity
        if pulling is not members:  # sampled: go on to every member once it has settled
            sampling = len(np.setxor1d(new, members, assume_unique=True)) > 0.005 * len(members)
            before, members = None, new
            continue
        if np.array_equal(new, members) or (before is not None and np.array_equal(new, before)):
            members = new
            break
        before, members = members, new
    mask = np.zeros(len(m), bool)
    mask[members] = True
    return mask, centre, velocity


def orbit_constants(snap):
    """Each particle's specific orbital energy and angular momentum (magnitude) about the point
    mass, the star's self-gravity left out: the constants of motion of a test particle in the
    snapshot's potential (docs/physics.md §7; for generalized_newtonian E = (1/2) f^2 r-dot^2 +
    (1/2) f v_t^2 - G M / r and h = f |x x v|, f = r / (r - a))."""
    x = snap["x"] - snap["hole_x"]
    w = snap["v"] - snap["hole_v"]
    r = np.linalg.norm(x, axis=1)
    h = np.linalg.norm(np.cross(x, w), axis=1)
    if snap.get("hole_potential") == "generalized_newtonian":
        f = r / (r - snap["hole_radius"])
        r_dot = (x * w).sum(1) / r
        tangential2 = (w ** 2).sum(1) - r_dot ** 2
        return 0.5 * f * f * r_dot ** 2 + 0.5 * f * tangential2 + point_mass_potential(snap), f * h
    return 0.5 * (w ** 2).sum(1) + point_mass_potential(snap), h


def orbital_energy(snap):
    """Each particle's specific orbital energy about the point mass, the star's self-gravity
    left out (orbit_constants)."""
    return orbit_constants(snap)[0]


def _radial_term(potential, gm, a, energy, h, r):
    """A quantity of the sign of r-dot^2 on the orbit (energy, h) at r: zero at the apsides."""
    if potential == "generalized_newtonian":
        f = r / (r - a)
        return energy + gm / r - h * h / (2.0 * f * r * r)
    well = gm / (r - a) if potential == "paczynski_wiita" else gm / r
    return energy + well - h * h / (2.0 * r * r)


def apsides(potential, gm, a, energy, h):
    """(pericentre, apocentre) of a bound orbit (energy < 0, h) in the point mass's potential
    (`newtonian`, `paczynski_wiita` or `generalized_newtonian`, a the Schwarzschild radius): the
    outermost pair of radii where r-dot vanishes, found by bisection. None for a plunging
    orbit."""
    radii = np.geomspace(1.001 * max(a, 1e-12), 4.0 * gm / -energy, 20000)
    term = _radial_term(potential, gm, a, energy, h, radii)
    allowed = np.nonzero(term > 0)[0]
    if len(allowed) == 0:
        return None
    hi = allowed[-1]
    forbidden = np.nonzero(term[:hi] <= 0)[0]
    if len(forbidden) == 0:
        return None  # no barrier between the orbit and the horizon
    lo = forbidden[-1] + 1

    def root(inside, outside):
        for _ in range(200):
            mid = 0.5 * (inside + outside)
            if _radial_term(potential, gm, a, energy, h, mid) > 0:
                inside = mid
            else:
                outside = mid
        return 0.5 * (inside + outside)

    return root(radii[lo], radii[lo - 1]), root(radii[hi], radii[hi + 1])


def apsidal_advance(potential, gm, a, energy, h, samples=20000):
    """The angle (radians) by which a bound orbit's pericentre advances per radial period:
    2 integral of d phi / dr from pericentre to apocentre, less 2 pi; r = mean - half cos(chi)
    takes the inverse square roots at the apsides away (midpoint rule in chi)."""
    r_p, r_a = apsides(potential, gm, a, energy, h)
    chi = (np.arange(samples) + 0.5) * math.pi / samples
    r = 0.5 * (r_a + r_p) - 0.5 * (r_a - r_p) * np.cos(chi)
    dr = 0.5 * (r_a - r_p) * np.sin(chi) * (math.pi / samples)
    term = np.maximum(_radial_term(potential, gm, a, energy, h, r), 0.0)
    if potential == "generalized_newtonian":
        f = r / (r - a)
        dphi = (h / (f * r * r)) / np.sqrt(2.0 * term / (f * f))
    else:
        dphi = (h / (r * r)) / np.sqrt(2.0 * term)
    return 2.0 * float(np.sum(dphi * dr)) - 2.0 * math.pi


def self_intersection_radius(r_p, r_a, advance):
    """Where a returning stream on an orbit of apsides r_p, r_a meets its outgoing part when its
    pericentre has advanced by `advance` (radians): the two ellipses of the same shape rotated by
    the advance cross at true anomaly pi + advance / 2, r = (1 + e) r_p / (1 - e cos(advance / 2)),
    e = (r_a - r_p) / (r_a + r_p). Without an advance the ellipses coincide, and this is the
    apocentre (the callers report no crossing there)."""
    e = (r_a - r_p) / (r_a + r_p)
    denominator = 1.0 - e * math.cos(0.5 * advance)
    return (1.0 + e) * r_p / denominator if denominator > 0 else math.inf


def return_period(gm, eps):
    """The Kepler period of specific orbital energy eps < 0 about G M = gm: a bound debris
    particle, at pericentre with the star, is back one period later."""
    return 2 * math.pi * gm / (-2 * np.asarray(eps)) ** 1.5


def dmde(eps, m, spread, bins=60, extent=3.0):
    """dM/deps per unit of total mass over eps / spread in [-extent, extent]: (bin edges in
    units of the spread, values)."""
    counts, edges = np.histogram(np.asarray(eps) / spread, bins=bins, range=(-extent, extent), weights=m)
    return edges, counts / (edges[1] - edges[0])


def fallback_rate(t_return, m, bins=39, span=300.0):
    """The rate at which mass returns to pericentre: (the edges of `bins` log-spaced bins from
    just before the first return to `span` times later, mass per unit time in each bin)."""
    first = float(np.min(t_return))
    edges = np.logspace(np.log10(first * 0.99), np.log10(first * span), bins + 1)
    counts, _ = np.histogram(t_return, bins=edges, weights=m)
    return edges, counts / np.diff(edges)


def fallback_summary(edges, rate, particle_mass, late=3.0, least=10):
    """The fall-back rate's peak (rate and time, at the bin centres' geometric means) and the
    power-law slope of its late decline: a least-squares line through log rate against log t over
    the bins from `late` times the peak's time on that hold at least `least` particles (fewer
    make the rate's noise, sqrt(count) / count, larger than a third of it), with the slope's standard
    error from the scatter about the line. Returns a dict (slope and error NaN with fewer than
    four such bins). A full disruption's debris gives -5/3 (a flat dM/de); a surviving core's
    pull steepens it towards -9/4 (Coughlin & Nixon 2019)."""
    edges = np.asarray(edges, float)
    rate = np.asarray(rate, float)
    centres = np.sqrt(edges[1:] * edges[:-1])
    peak = int(np.argmax(rate))
    out = dict(peak_rate=float(rate[peak]), peak_time=float(centres[peak]), slope=math.nan,
               slope_error=math.nan, fitted_bins=0)
    counts = rate * np.diff(edges) / particle_mass
    use = (centres >= late * centres[peak]) & (counts >= least)
    if use.sum() >= 4:
        x, y = np.log10(centres[use]), np.log10(rate[use])
        slope, intercept = np.polyfit(x, y, 1)
        residual = y - (slope * x + intercept)
        error = math.sqrt(float(np.sum(residual ** 2)) / (len(x) - 2) / float(np.sum((x - x.mean()) ** 2)))
        out.update(slope=float(slope), slope_error=error, fitted_bins=int(use.sum()))
    return out


def disruption(snap, star_mass=1.0, star_radius=1.0, pericentre_time=None, bins=60):
    """A tidal disruption's outcome in one snapshot, as fractions of the gas mass: remnant
    (self-bound), stripped (1 - remnant), and of the debris bound to the point mass and unbound;
    peak_density and core_mass (the mass within one stellar radius of the densest particle,
    which tells a compact surviving core from a diffuse self-bound piece of the stream); with a
    point mass, tidal_radius, spread, dM/deps (dmde_edges, dmde) and, given the pericentre time,
    the fall-back rate (fallback_edges, fallback)."""
    remnant, _, _ = self_bound(snap)
    eps = orbital_energy(snap)
    m = snap["m"]
    debris = ~remnant
    total = m.sum()
    out = dict(time=snap["time"], n=int(len(m)), remnant=float(m[remnant].sum() / total),
               bound=float(m[debris & (eps < 0)].sum() / total),
               unbound=float(m[debris & (eps >= 0)].sum() / total))
    out["stripped"] = 1.0 - out["remnant"]
    peak = int(np.argmax(snap["rho"]))
    out["peak_density"] = float(snap["rho"][peak])
    near = np.linalg.norm(snap["x"] - snap["x"][peak], axis=1) < star_radius
    out["core_mass"] = float(m[near].sum() / total)
    hole = snap["hole_mass"]
    if hole > 0:
        tidal = star_radius * (hole / star_mass) ** (1.0 / 3.0)
        spread = snap["G"] * hole * star_radius / tidal ** 2
        if debris.any():
            edges, values = dmde(eps[debris], m[debris] / total, spread, bins)
            out["dmde_edges"], out["dmde"] = edges.tolist(), values.tolist()
        bound = debris & (eps < 0)
        if bound.any() and pericentre_time is not None:
            t = pericentre_time + return_period(snap["G"] * hole, eps[bound])
            edges, values = fallback_rate(t, m[bound])
            out["fallback_edges"], out["fallback"] = edges.tolist(), values.tolist()
            out.update(fallback_summary(edges, values / total, float(np.min(m)) / total))
        out["spread"] = spread
        out["tidal_radius"] = tidal
    return out


def kepler_ring(x, v, bound, gm, sectors=36):
    """The debris ring about the point mass at the origin (at rest), read as Kepler ellipses
    with their focus there:
    - offset: the distance of the bound particles' centroid (x, y) from the point mass over their
      mean distance. A circular ring gives 0; a Kepler ellipse of eccentricity e filled evenly in
      time gives 3 e / (2 + e^2) (its time averages are r = a (1 + e^2 / 2) and, from the focus,
      -(3/2) a e along the major axis), whatever the spread of the semi-major axes. Second moments
      about the centroid see only e^2 / 2 of the variance, where the centroid moves by 3 e / 2.
    - floor: what the same particles would read as offset at random azimuths, 95th percentile
      (circle_offset_noise of their radii): an offset under it cannot be told from a circle.
    - eccentricity: the ring's e from its offset (the root in [0, 1] of offset e^2 - 3 e +
      2 offset = 0).
    - orbit_eccentricity, coverage: the debris' mean orbit, from the mean of the particles'
      eccentricity vectors (v x L / (G M) - x / r, which do not depend on where along its orbit
      a particle is; Newtonian, so under another potential an osculating orbit), and the
      fraction of `sectors` equal sectors of that orbit's mean anomaly (each particle's from its
      azimuth) holding at least a quarter of the mean count: 1 for a closed ring (debris
      phase-mixed round its orbit, however eccentric), the stream's share of the orbit before
      it has wrapped round. For a circular orbit the mean anomaly is the azimuth; an azimuthal
      count would read an eccentric ring's crowding at apocentre as gaps.
    Particles with a non-finite position or velocity, or at the point mass itself, are left out.
    Returns a dict; NaN values with fewer particles than sectors."""
    xy, w = np.asarray(x)[bound][:, :2], np.asarray(v)[bound][:, :2]
    r = np.linalg.norm(xy, axis=1)
    usable = np.isfinite(xy).all(axis=1) & np.isfinite(w).all(axis=1) & (r > 0)
    xy, w, r = xy[usable], w[usable], r[usable]
    if len(xy) < sectors:
        return dict(offset=math.nan, floor=math.nan, eccentricity=math.nan, orbit_eccentricity=math.nan,
                    coverage=math.nan)
    offset = float(np.linalg.norm(xy.mean(axis=0)) / r.mean())
    # The root of offset e^2 - 3 e + 2 offset = 0 in [0, 1], in the form without cancellation;
    # an offset of 1 (a radial line) or more reads as the most eccentric ellipse.
    o = min(offset, 1.0)
    e_ring = 4.0 * o / (3.0 + math.sqrt(9.0 - 8.0 * o * o))
    lz = xy[:, 0] * w[:, 1] - xy[:, 1] * w[:, 0]
    e_vector = (np.stack([w[:, 1] * lz, -w[:, 0] * lz], axis=1) / gm - xy / r[:, None]).mean(axis=0)
    e = min(float(np.linalg.norm(e_vector)), 0.999)
    nu = np.arctan2(xy[:, 1], xy[:, 0]) - math.atan2(e_vector[1], e_vector[0])
    anomaly = 2.0 * np.arctan2(math.sqrt(1.0 - e) * np.sin(nu / 2), math.sqrt(1.0 + e) * np.cos(nu / 2))
    mean_anomaly = np.mod(anomaly - e * np.sin(anomaly) + math.pi, 2 * math.pi) - math.pi
    counts, _ = np.histogram(mean_anomaly, bins=sectors, range=(-math.pi, math.pi))
    return dict(offset=offset, floor=circle_offset_noise(r), eccentricity=float(e_ring), orbit_eccentricity=e,
                coverage=float(np.mean(counts >= 0.25 * len(xy) / sectors)))


def circle_offset_noise(radii, draws=1000):
    """What particles at these distances from the point mass (or n of them on one circle, for an
    integer n) read as kepler_ring's offset at random azimuths: the 95th percentile over `draws`
    draws of |sum r_k exp(i phi_k)| / sum r_k. For one circle that is the Rayleigh distribution's,
    sqrt(-ln(0.05) / n) = 1.73 / sqrt(n) (0.11 for 257 particles, 0.039 for 2000); a spread in
    radius raises it by sqrt(<r^2>) / <r>."""
    radii = np.ones(radii) if np.ndim(radii) == 0 else np.asarray(radii, float)
    rng = np.random.default_rng(12345)
    offsets = []
    for start in range(0, draws, 100):  # 100 draws at a time: 100 n numbers
        phi = rng.uniform(0, 2 * math.pi, (min(100, draws - start), len(radii)))
        offsets.append(np.hypot(np.cos(phi) @ radii, np.sin(phi) @ radii) / radii.sum())
    return float(np.percentile(np.concatenate(offsets), 95))


def axis_ratio(x):
    """Shortest over longest axis of a star's core: the half of the particles nearest their
    median position (without the halo and tails a passage throws out), from its second
    moments. The spherical selection reads a flattened core rounder than it is (a 1 : 1 : 0.3
    ellipsoid reads 0.5), so compare it with itself over time, not with a number."""
    c = np.median(x, axis=0)
    d = np.linalg.norm(x - c, axis=1)
    inner = x[d <= np.percentile(d, 50)] - c
    w = np.linalg.eigvalsh(inner.T @ inner / len(inner))
    if w[-1] <= 0:  # one particle, or all at one point: no shape
        return float("nan")
    return float(math.sqrt(max(w[0], 0) / w[-1]))
