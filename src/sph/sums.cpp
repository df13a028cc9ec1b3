#include "tidesph/sph/sums.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/tree/neighbours.hpp"

#include "../core/avx512.hpp"

namespace tidesph::sph {

// Named, not anonymous: GCC 12 does not vectorise multi-versioned functions of internal
// linkage (and a function taking a type of internal linkage has internal linkage).
namespace pass_kernels {

// Slot-ordered source fields, for gathered vector loads, and one more: a massless dummy far away
// that pads every neighbour list to a multiple of the vector width, so no loop has a scalar
// remainder. Its terms are exactly zero and the bounds it gives infinite, so sums are unchanged.
struct Slots {
  std::vector<double> x, y, z, h;
  std::vector<double> vx, vy, vz;
  std::vector<double> inv_h2;  // 1 / h_j^2
  std::vector<double> norm;    // m_j / (pi^(3/2) h_j^3): W's prefactor times the mass
  std::vector<double> m;       // m_j (the symmetrised kernel only)
};

// Per-neighbour terms of one target, in neighbour order.
struct Scratch {
  std::vector<std::uint32_t> slot;
  // Per neighbour: x_j - x_i, r^2, 1/h_j^2, v_i - v_j (gathered once, read by every pass).
  std::vector<double> dx, dy, dz, r2, ih2, ux, uy, uz;
  // gf: the factor with m_j grad_i W_ij = (x_j - x_i) gf (of W(h_j), or of the symmetrised W).
  std::vector<double> w, gf, gx, gy, gz, rate, ax, ay, az, floored, approach;
  void fit(std::size_t n) {
    if (slot.size() >= n) return;
    const std::size_t m = n + n / 2 + 64;
    slot.resize(m);
    for (auto* v : {&dx, &dy, &dz, &r2, &ih2, &ux, &uy, &uz, &w, &gf, &gx, &gy, &gz, &rate, &ax,
                    &ay, &az, &floored, &approach})
      v->resize(m);
  }
};

struct Target {
  double x, y, z, vx, vy, vz, h;
};

struct DensityResult {
  double density;
  std::size_t pairs;  // inside the density cut
};

// rho_i = sum_j m_j W(x_ij, h_j) (SPEC 2), keeping what the passes after read of each neighbour
// (its velocity only `with_velocity`).
TIDESPH_VECTOR_CLONES
DensityResult density_terms(const Slots& s, const Target& t, std::size_t n, double q2,
                            bool with_velocity, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict z = s.z.data();
  const double* __restrict inv_h2 = s.inv_h2.data();
  const double* __restrict norm = s.norm.data();
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict r2 = b.r2.data();
  double* __restrict ih2 = b.ih2.data();
  double* __restrict w = b.w.data();
  std::size_t pairs = 0;
  const ArgumentBounds bounds;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double ex = x[j] - t.x, ey = y[j] - t.y, ez = z[j] - t.z;
    const double rr = ex * ex + ey * ey + ez * ez;
    // exp of every pair, its argument kept inside exp's range (libmvec hands |x| > ~700 lane
    // by lane to the scalar exp, 10x slower), stored before the cut is applied: a select right
    // after the call lets GCC sink the call under the select, and libmvec has no masked exp.
    const double ihh = inv_h2[j];
    w[k] = exp(std::max(-rr * ihh, bounds.exp_floor));
    dx[k] = ex;
    dy[k] = ey;
    dz[k] = ez;
    r2[k] = rr;
    ih2[k] = ihh;
  }
  double* __restrict gf = b.gf.data();
#pragma omp simd reduction(+ : pairs)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const bool inside = r2[k] * ih2[k] < q2;
    // Gathered before the select: a gather under it makes control flow that GCC 12 leaves
    // scalar (this was every clone's loop, AVX-512's too, until session 10).
    const double nj = norm[j];
    w[k] = inside ? nj * w[k] : 0.0;
    gf[k] = 2.0 * w[k] * ih2[k];
    pairs += inside ? 1 : 0;
  }
  if (with_velocity) {
    const double* __restrict vx = s.vx.data();
    const double* __restrict vy = s.vy.data();
    const double* __restrict vz = s.vz.data();
    double* __restrict ux = b.ux.data();
    double* __restrict uy = b.uy.data();
    double* __restrict uz = b.uz.data();
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t j = slot[k];
      ux[k] = t.vx - vx[j];
      uy[k] = t.vy - vy[j];
      uz[k] = t.vz - vz[j];
    }
  }
  return {lane_sum(w, n), pairs};
}

// The conservative formulation's symmetrised kernel (Hernquist & Katz 1989; Monaghan 1992,
// section 3): W_ij = (W(x_ij, h_i) + W(x_ij, h_j)) / 2, each half cut at q_max of its own h, so
// rho_i = sum_j m_j W_ij and m_j grad_i W_ij = (x_j - x_i) m_j (W(h_i) / h_i^2 + W(h_j) / h_j^2).
// Replaces the w and gf that density_terms left (its exp of h_j is reused) and returns rho_i.
TIDESPH_VECTOR_CLONES
double symmetrise_terms(const Slots& s, const Target& t, std::size_t n, double q2, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict m = s.m.data();
  const double* __restrict r2 = b.r2.data();
  const double* __restrict ih2 = b.ih2.data();
  double* __restrict w = b.w.data();
  double* __restrict gf = b.gf.data();
  const double inv_hi2 = 1.0 / (t.h * t.h);
  const double norm_i = 1.0 / (pi_to_1_5 * t.h * t.h * t.h);
  const double cut_i2 = q2 * t.h * t.h;
  // exp stored before the cut, as in density_terms (GCC would sink it under the select).
  double* __restrict e = b.floored.data();
  const ArgumentBounds bounds;
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) e[k] = exp(std::max(-r2[k] * inv_hi2, bounds.exp_floor));
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double mj = m[j];  // gathered before the select (see density_terms)
    const double wi = r2[k] < cut_i2 ? mj * norm_i * e[k] : 0.0;
    const double wj = w[k];  // m_j W(x_ij, h_j), cut
    w[k] = 0.5 * (wi + wj);
    gf[k] = wi * inv_hi2 + wj * ih2[k];
  }
  return lane_sum(w, n);
}

struct GradientResult {
  Vec3 gradient;
  double rate;
  Vec3 curl;  // sum_j v_ij x m_j grad_i W_ij = rho_i curl v_i (Monaghan 1992), when asked
};

// grad rho_i = sum_j grad_i (m_j W) = sum_j 2 (x_j - x_i) m_j W / h_j^2 (3.3.18 with its sign
// erratum) and rho-dot_i = sum_j v_ij . grad_i (m_j W), v_ij = v_i - v_j (3.3.3).
TIDESPH_VECTOR_CLONES
GradientResult gradient_terms(std::size_t n, bool with_curl, Scratch& b) {
  const double* __restrict gf = b.gf.data();
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict dx = b.dx.data();
  const double* __restrict dy = b.dy.data();
  const double* __restrict dz = b.dz.data();
  double* __restrict gx_out = b.gx.data();
  double* __restrict gy_out = b.gy.data();
  double* __restrict gz_out = b.gz.data();
  double* __restrict rate = b.rate.data();
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double g = gf[k];
    const double gx = g * dx[k], gy = g * dy[k], gz = g * dz[k];
    gx_out[k] = gx;
    gy_out[k] = gy;
    gz_out[k] = gz;
    rate[k] = ux[k] * gx + uy[k] * gy + uz[k] * gz;
  }
  GradientResult out{Vec3(lane_sum(gx_out, n), lane_sum(gy_out, n), lane_sum(gz_out, n)),
                     lane_sum(rate, n), Vec3::Zero()};
  if (with_curl) {
    // The gradient's terms are read back before they are overwritten by the curl's.
    double* __restrict cx = b.ax.data();
    double* __restrict cy = b.ay.data();
    double* __restrict cz = b.az.data();
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const double gx = gx_out[k], gy = gy_out[k], gz = gz_out[k];
      cx[k] = uy[k] * gz - uz[k] * gy;
      cy[k] = uz[k] * gx - ux[k] * gz;
      cz[k] = ux[k] * gy - uy[k] * gx;
    }
    out.curl = Vec3(lane_sum(cx, n), lane_sum(cy, n), lane_sum(cz, n));
  }
  return out;
}

struct ViscosityResult {
  Vec3 q_sum;         // sum_j (x_j - x_i) q_ji
  std::size_t pairs;  // inside q_max h_i
};

// The seed's viscosity (SPEC 4).
TIDESPH_VECTOR_CLONES
ViscosityResult viscosity_terms(const Target& t, std::size_t n, double q2, double softening,
                                double compression, Scratch& b) {
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict r2 = b.r2.data();
  const double* __restrict dx = b.dx.data();
  const double* __restrict dy = b.dy.data();
  const double* __restrict dz = b.dz.data();
  double* __restrict ax = b.ax.data();
  double* __restrict ay = b.ay.data();
  double* __restrict az = b.az.data();
  const double inv_h2 = 1.0 / (t.h * t.h);
  const double cut2 = q2 * t.h * t.h;
  const double soft2 = softening * softening * t.h * t.h;
  const double third = compression / 3.0;
  const ArgumentBounds bounds;
  std::size_t pairs = 0;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd reduction(+ : pairs)
  for (std::size_t k = 0; k < n; ++k) {
    const double rr = r2[k];
    // x_ji . v_ji, with v_ji = v_j - v_i = -u
    const double approach = -(dx[k] * ux[k] + dy[k] * uy[k] + dz[k] * uz[k]);
    const double rate = approach / (rr + soft2);
    // Clamped (ArgumentBounds): libmvec's exp is slow beyond |x| ~ 700; only pairs inside
    // q_max h_i act.
    const double q = (rate * rate - third) * exp(std::max(-rr * inv_h2, bounds.exp_floor));
    // r = 0: self, or a force along no direction
    const bool inside = rr < cut2 && rr > 0.0;
    const bool acts = inside && approach <= 0.0 && q > 0.0;
    ax[k] = acts ? q * dx[k] : 0.0;
    ay[k] = acts ? q * dy[k] : 0.0;
    az[k] = acts ? q * dz[k] : 0.0;
    pairs += inside ? 1 : 0;
  }
  return {Vec3(lane_sum(ax, n), lane_sum(ay, n), lane_sum(az, n)), pairs};
}

struct BoundResult {
  double separation;
  double approach_time;
};

// Floored separations and approach times of the ordered pairs (i, j) and (j, i) (SPEC 6).
TIDESPH_VECTOR_CLONES
BoundResult bound_terms(const Slots& s, const Target& t, std::size_t n, double q2, double floor,
                        std::size_t self, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict h = s.h.data();
  const double* __restrict ih2 = b.ih2.data();
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict r2 = b.r2.data();
  double* __restrict floored = b.floored.data();
  double* __restrict approach = b.approach.data();
  const double cut2 = q2 * t.h * t.h;
  const double floor_i = floor * t.h;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double rr = r2[k];
    const double r = std::sqrt(rr);
    const double from_i = rr < cut2 ? std::max(r, floor_i) : no_bound;
    const double hj = h[j];  // gathered before the select (see density_terms)
    const double from_j = rr * ih2[k] < q2 ? std::max(r, floor * hj) : no_bound;
    const double f = k == self ? no_bound : std::min(from_i, from_j);
    const double speed2 = ux[k] * ux[k] + uy[k] * uy[k] + uz[k] * uz[k];
    floored[k] = f;
    approach[k] = speed2 > 0.0 ? f / std::sqrt(speed2) : no_bound;
  }
  return {lane_min(floored, n), lane_min(approach, n)};
}

// What the second pass reads of each source beyond Slots, in slot order with the dummy last.
struct PairSlots {
  std::vector<double> rho, a, c, f;
};

struct PairTarget {
  double x, y, z, vx, vy, vz, h, rho, a, c, f;
};

struct PairResult {
  Vec3 acceleration;
  double energy_rate;
  std::size_t pairs;
};

// The terms of sum_pair_forces for one target (sums.hpp gives the equations).
TIDESPH_VECTOR_CLONES
PairResult pair_terms(const Slots& s, const PairSlots& p, const PairTarget& t, std::size_t n,
                      double q2, bool viscosity, double alpha, double beta, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict z = s.z.data();
  const double* __restrict h = s.h.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict vz = s.vz.data();
  const double* __restrict inv_h2 = s.inv_h2.data();
  const double* __restrict norm = s.norm.data();
  const double* __restrict m = s.m.data();
  const double* __restrict rho = p.rho.data();
  const double* __restrict a = p.a.data();
  const double* __restrict c = p.c.data();
  const double* __restrict f = p.f.data();
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict r2 = b.r2.data();
  double* __restrict ei = b.w.data();
  double* __restrict ej = b.gf.data();
  double* __restrict ax = b.ax.data();
  double* __restrict ay = b.ay.data();
  double* __restrict az = b.az.data();
  double* __restrict du = b.rate.data();
  const double inv_hi2 = 1.0 / (t.h * t.h);
  const double norm_i = 1.0 / (pi_to_1_5 * t.h * t.h * t.h);
  const double cut_i2 = q2 * t.h * t.h;
  // Both exps stored before any cut (GCC would sink a call under the select; libmvec has no
  // masked exp).
  const ArgumentBounds bounds;
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double ex = x[j] - t.x, ey = y[j] - t.y, ez = z[j] - t.z;
    const double rr = ex * ex + ey * ey + ez * ez;
    dx[k] = ex;
    dy[k] = ey;
    dz[k] = ez;
    r2[k] = rr;
    ei[k] = exp(std::max(-rr * inv_hi2, bounds.exp_floor));
    ej[k] = exp(std::max(-rr * inv_h2[j], bounds.exp_floor));
  }
  std::size_t pairs = 0;
#pragma omp simd reduction(+ : pairs)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double rr = r2[k];
    const bool in_i = rr < cut_i2;
    const double mj = m[j], nj = norm[j], ihj = inv_h2[j];  // gathered before the selects
    const bool in_j = rr * ihj < q2;
    // m_j grad_i W_ij = (x_j - x_i) g
    const double g = (in_i ? mj * norm_i * ei[k] * inv_hi2 : 0.0) + (in_j ? nj * ej[k] * ihj : 0.0);
    const double ux = t.vx - vx[j], uy = t.vy - vy[j], uz = t.vz - vz[j];
    const double closing = ux * dx[k] + uy * dy[k] + uz * dz[k];  // v_ij . (x_j - x_i)
    double pi_ij = 0.0;
    if (viscosity) {
      // v_ij . x_ij = -closing < 0: the pair approaches
      const double hm = 0.5 * (t.h + h[j]);
      const double mu = closing > 0.0 ? -hm * closing / (rr + 0.01 * hm * hm) : 0.0;
      pi_ij = (-alpha * 0.5 * (t.c + c[j]) * mu + beta * mu * mu) / (0.5 * (t.rho + rho[j])) *
              (0.5 * (t.f + f[j]));
    }
    const double force = (t.a + a[j] + pi_ij) * g;
    ax[k] = -force * dx[k];
    ay[k] = -force * dy[k];
    az[k] = -force * dz[k];
    du[k] = (t.a + 0.5 * pi_ij) * g * closing;
    pairs += (in_i || in_j) ? 1 : 0;
  }
  return {Vec3(lane_sum(ax, n), lane_sum(ay, n), lane_sum(az, n)), lane_sum(du, n), pairs};
}

#if defined(TIDESPH_AVX512) && defined(TIDESPH_LIBMVEC)
#define TIDESPH_AVX512_PASS 1

// Per slot, records of four doubles for the hand-written passes below (the far dummy last):
// x, y, z, 1/h^2 and vx, vy, vz, m / (pi^(3/2) h^3); for the pair pass also m, h, rho, a and
// c, f (and two zeros).
struct Records {
  std::vector<double> position, velocity, pair, sound;
};

Records make_records(const Slots& s) {
  const std::size_t n = s.x.size();
  Records r;
  r.position.resize(4 * n);
  r.velocity.resize(4 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const double p[4] = {s.x[k], s.y[k], s.z[k], s.inv_h2[k]};
    const double v[4] = {s.vx[k], s.vy[k], s.vz[k], s.norm[k]};
    std::copy(p, p + 4, r.position.begin() + static_cast<std::ptrdiff_t>(4 * k));
    std::copy(v, v + 4, r.velocity.begin() + static_cast<std::ptrdiff_t>(4 * k));
  }
  return r;
}

Records make_pair_records(const Slots& s, const PairSlots& p, bool viscosity) {
  Records r = make_records(s);
  const std::size_t n = s.x.size();
  r.pair.resize(4 * n);
  if (viscosity) r.sound.assign(4 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double q[4] = {s.m[k], s.h[k], p.rho[k], p.a[k]};
    std::copy(q, q + 4, r.pair.begin() + static_cast<std::ptrdiff_t>(4 * k));
    if (viscosity) {
      r.sound[4 * k] = p.c[k];
      r.sound[4 * k + 1] = p.f[k];
    }
  }
  return r;
}

struct FirstPass {
  DensityResult density;
  GradientResult gradient;
};

}  // namespace pass_kernels
}  // namespace tidesph::sph

// Everything in this region is compiled for AVX-512 and called only where the CPU has it.
#pragma GCC push_options
#pragma GCC target("avx512f")

namespace tidesph::sph {
namespace pass_kernels {

// Four fields of the records r[j[0..8)] (4 doubles each) as four vectors: two records to a
// register, then unpacks and two-source permutes. GCC 12's generic tuning turns a gather into
// 8 scalar loads and inserts (vgatherdpd measured no faster on this project's Intel machine),
// so one 32-byte load per record and 8 shuffles for four fields are ~3 times less work.
struct Fields4 {
  __m512d a, b, c, d;
};

inline Fields4 load_records(const double* r, const std::uint32_t* j) {
  const auto rec = [&](int l) { return _mm256_loadu_pd(r + 4 * static_cast<std::size_t>(j[l])); };
  const __m512d a0 = _mm512_maskz_insertf64x4(0xff, _mm512_castpd256_pd512(rec(0)), rec(4), 1);
  const __m512d a1 = _mm512_maskz_insertf64x4(0xff, _mm512_castpd256_pd512(rec(1)), rec(5), 1);
  const __m512d a2 = _mm512_maskz_insertf64x4(0xff, _mm512_castpd256_pd512(rec(2)), rec(6), 1);
  const __m512d a3 = _mm512_maskz_insertf64x4(0xff, _mm512_castpd256_pd512(rec(3)), rec(7), 1);
  const __m512d t0 = _mm512_maskz_unpacklo_pd(0xff, a0, a1);  // a0 a1 c0 c1 | a4 a5 c4 c5
  const __m512d t1 = _mm512_maskz_unpackhi_pd(0xff, a0, a1);  // b0 b1 d0 d1 | b4 b5 d4 d5
  const __m512d t2 = _mm512_maskz_unpacklo_pd(0xff, a2, a3);
  const __m512d t3 = _mm512_maskz_unpackhi_pd(0xff, a2, a3);
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  return {_mm512_permutex2var_pd(t0, first, t2), _mm512_permutex2var_pd(t1, first, t3),
          _mm512_permutex2var_pd(t0, second, t2), _mm512_permutex2var_pd(t1, second, t3)};
}

// density_terms (with velocities) and gradient_terms (without the curl) in one pass: the same
// terms, the sums kept in registers instead of stored and read back, the per-neighbour
// offsets, r^2, 1/h_j^2 and v_i - v_j stored for viscosity_terms and bound_terms as there.
FirstPass density_gradient_avx512(const Records& r, const Target& t, std::size_t n, double q2,
                                  Scratch& b) {
  const __m512d tx = _mm512_set1_pd(t.x), ty = _mm512_set1_pd(t.y), tz = _mm512_set1_pd(t.z);
  const __m512d tvx = _mm512_set1_pd(t.vx), tvy = _mm512_set1_pd(t.vy);
  const __m512d tvz = _mm512_set1_pd(t.vz);
  const ArgumentBounds bounds;
  const __m512d exp_floor = _mm512_set1_pd(bounds.exp_floor), cut = _mm512_set1_pd(q2);
  const __m512d two = _mm512_set1_pd(2.0);
  __m512d rho = _mm512_setzero_pd(), gx = _mm512_setzero_pd(), gy = _mm512_setzero_pd();
  __m512d gz = _mm512_setzero_pd(), rate = _mm512_setzero_pd();
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < n; k += 8) {  // n: a multiple of 16
    const Fields4 p = load_records(r.position.data(), b.slot.data() + k);
    const Fields4 v = load_records(r.velocity.data(), b.slot.data() + k);
    const __m512d ex = _mm512_sub_pd(p.a, tx), ey = _mm512_sub_pd(p.b, ty);
    const __m512d ez = _mm512_sub_pd(p.c, tz);
    const __m512d rr = _mm512_fmadd_pd(ez, ez, _mm512_fmadd_pd(ey, ey, _mm512_mul_pd(ex, ex)));
    const __m512d u2 = _mm512_mul_pd(rr, p.d);
    // exp of every pair, its argument clamped (ArgumentBounds), then cut at q_max h_j.
    const __m512d e =
        _ZGVeN8v_exp(_mm512_maskz_max_pd(0xff, _mm512_sub_pd(_mm512_setzero_pd(), u2), exp_floor));
    const __mmask8 inside = _mm512_cmp_pd_mask(u2, cut, _CMP_LT_OQ);
    const __m512d w = _mm512_maskz_mul_pd(inside, v.d, e);
    const __m512d gf = _mm512_mul_pd(_mm512_mul_pd(two, w), p.d);
    const __m512d ux = _mm512_sub_pd(tvx, v.a), uy = _mm512_sub_pd(tvy, v.b);
    const __m512d uz = _mm512_sub_pd(tvz, v.c);
    const __m512d kx = _mm512_mul_pd(gf, ex), ky = _mm512_mul_pd(gf, ey);
    const __m512d kz = _mm512_mul_pd(gf, ez);
    rho = _mm512_add_pd(rho, w);
    gx = _mm512_add_pd(gx, kx);
    gy = _mm512_add_pd(gy, ky);
    gz = _mm512_add_pd(gz, kz);
    rate = _mm512_add_pd(rate,
                         _mm512_fmadd_pd(uz, kz, _mm512_fmadd_pd(uy, ky, _mm512_mul_pd(ux, kx))));
    pairs += static_cast<std::size_t>(__builtin_popcount(inside));
    _mm512_storeu_pd(b.dx.data() + k, ex);
    _mm512_storeu_pd(b.dy.data() + k, ey);
    _mm512_storeu_pd(b.dz.data() + k, ez);
    _mm512_storeu_pd(b.r2.data() + k, rr);
    _mm512_storeu_pd(b.ih2.data() + k, p.d);
    _mm512_storeu_pd(b.ux.data() + k, ux);
    _mm512_storeu_pd(b.uy.data() + k, uy);
    _mm512_storeu_pd(b.uz.data() + k, uz);
  }
  return {{avx512::total(rho), pairs},
          {Vec3(avx512::total(gx), avx512::total(gy), avx512::total(gz)), avx512::total(rate),
           Vec3::Zero()}};
}

// viscosity_terms from the stored offsets, the sums in registers instead of stored and read back.
ViscosityResult viscosity_terms_avx512(const Target& t, std::size_t n, double q2, double softening,
                                       double compression, const Scratch& b) {
  const double inv_h2 = 1.0 / (t.h * t.h);
  const __m512d v_inv_h2 = _mm512_set1_pd(inv_h2), cut2 = _mm512_set1_pd(q2 * t.h * t.h);
  const __m512d soft2 = _mm512_set1_pd(softening * softening * t.h * t.h);
  const __m512d third = _mm512_set1_pd(compression / 3.0), zero = _mm512_setzero_pd();
  const ArgumentBounds bounds;
  const __m512d exp_floor = _mm512_set1_pd(bounds.exp_floor);
  __m512d ax = zero, ay = zero, az = zero;
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < n; k += 8) {  // n: a multiple of 16
    const __m512d rr = _mm512_loadu_pd(b.r2.data() + k);
    const __m512d dx = _mm512_loadu_pd(b.dx.data() + k), dy = _mm512_loadu_pd(b.dy.data() + k);
    const __m512d dz = _mm512_loadu_pd(b.dz.data() + k);
    const __m512d ux = _mm512_loadu_pd(b.ux.data() + k), uy = _mm512_loadu_pd(b.uy.data() + k);
    const __m512d uz = _mm512_loadu_pd(b.uz.data() + k);
    // x_ji . v_ji, with v_ji = v_j - v_i = -u
    const __m512d approach = _mm512_sub_pd(
        zero, _mm512_fmadd_pd(dz, uz, _mm512_fmadd_pd(dy, uy, _mm512_mul_pd(dx, ux))));
    const __m512d rate = _mm512_div_pd(approach, _mm512_add_pd(rr, soft2));
    const __m512d e = _ZGVeN8v_exp(
        _mm512_maskz_max_pd(0xff, _mm512_sub_pd(zero, _mm512_mul_pd(rr, v_inv_h2)), exp_floor));
    const __m512d q = _mm512_mul_pd(_mm512_fmsub_pd(rate, rate, third), e);
    // r = 0: self, or a force along no direction
    const __mmask8 inside =
        _mm512_cmp_pd_mask(rr, cut2, _CMP_LT_OQ) & _mm512_cmp_pd_mask(rr, zero, _CMP_GT_OQ);
    const __mmask8 acts = inside & _mm512_cmp_pd_mask(approach, zero, _CMP_LE_OQ) &
                          _mm512_cmp_pd_mask(q, zero, _CMP_GT_OQ);
    ax = _mm512_mask3_fmadd_pd(q, dx, ax, acts);
    ay = _mm512_mask3_fmadd_pd(q, dy, ay, acts);
    az = _mm512_mask3_fmadd_pd(q, dz, az, acts);
    pairs += static_cast<std::size_t>(__builtin_popcount(inside));
  }
  return {Vec3(avx512::total(ax), avx512::total(ay), avx512::total(az)), pairs};
}

// pair_terms: the same terms from the records, the sums in registers.
PairResult pair_terms_avx512(const Records& r, const PairTarget& t, std::size_t n, double q2,
                             bool viscosity, double alpha, double beta, Scratch& b) {
  const __m512d tx = _mm512_set1_pd(t.x), ty = _mm512_set1_pd(t.y), tz = _mm512_set1_pd(t.z);
  const __m512d tvx = _mm512_set1_pd(t.vx), tvy = _mm512_set1_pd(t.vy);
  const __m512d tvz = _mm512_set1_pd(t.vz);
  const double inv_hi2 = 1.0 / (t.h * t.h);
  const __m512d v_inv_hi2 = _mm512_set1_pd(inv_hi2);
  const __m512d norm_i = _mm512_set1_pd(1.0 / (pi_to_1_5 * t.h * t.h * t.h));
  const __m512d cut_i2 = _mm512_set1_pd(q2 * t.h * t.h), cut = _mm512_set1_pd(q2);
  const ArgumentBounds bounds;
  const __m512d exp_floor = _mm512_set1_pd(bounds.exp_floor), zero = _mm512_setzero_pd();
  const __m512d half = _mm512_set1_pd(0.5), ta = _mm512_set1_pd(t.a);
  const __m512d th = _mm512_set1_pd(t.h), tc = _mm512_set1_pd(t.c);
  const __m512d trho = _mm512_set1_pd(t.rho), tf = _mm512_set1_pd(t.f);
  const __m512d va = _mm512_set1_pd(-alpha), vb = _mm512_set1_pd(beta);
  const __m512d soft = _mm512_set1_pd(0.01);
  __m512d ax = zero, ay = zero, az = zero, du = zero;
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < n; k += 8) {  // n: a multiple of 16
    const std::uint32_t* j = b.slot.data() + k;
    const Fields4 p = load_records(r.position.data(), j);  // x, y, z, 1/h_j^2
    const Fields4 v = load_records(r.velocity.data(), j);  // vx, vy, vz, norm_j
    const Fields4 q = load_records(r.pair.data(), j);      // m, h, rho, a
    const __m512d ex = _mm512_sub_pd(p.a, tx), ey = _mm512_sub_pd(p.b, ty);
    const __m512d ez = _mm512_sub_pd(p.c, tz);
    const __m512d rr = _mm512_fmadd_pd(ez, ez, _mm512_fmadd_pd(ey, ey, _mm512_mul_pd(ex, ex)));
    const __m512d ei = _ZGVeN8v_exp(
        _mm512_maskz_max_pd(0xff, _mm512_sub_pd(zero, _mm512_mul_pd(rr, v_inv_hi2)), exp_floor));
    const __m512d uj = _mm512_mul_pd(rr, p.d);
    const __m512d ej = _ZGVeN8v_exp(_mm512_maskz_max_pd(0xff, _mm512_sub_pd(zero, uj), exp_floor));
    const __mmask8 in_i = _mm512_cmp_pd_mask(rr, cut_i2, _CMP_LT_OQ);
    const __mmask8 in_j = _mm512_cmp_pd_mask(uj, cut, _CMP_LT_OQ);
    // m_j grad_i W_ij = (x_j - x_i) g
    const __m512d gi =
        _mm512_maskz_mul_pd(in_i, _mm512_mul_pd(_mm512_mul_pd(q.a, norm_i), ei), v_inv_hi2);
    const __m512d gj = _mm512_maskz_mul_pd(in_j, _mm512_mul_pd(v.d, ej), p.d);
    const __m512d g = _mm512_add_pd(gi, gj);
    const __m512d ux = _mm512_sub_pd(tvx, v.a), uy = _mm512_sub_pd(tvy, v.b);
    const __m512d uz = _mm512_sub_pd(tvz, v.c);
    // v_ij . (x_j - x_i)
    const __m512d closing = _mm512_fmadd_pd(uz, ez, _mm512_fmadd_pd(uy, ey, _mm512_mul_pd(ux, ex)));
    __m512d pi_ij = zero;
    if (viscosity) {
      const Fields4 c = load_records(r.sound.data(), j);  // c, f
      const __m512d hm = _mm512_mul_pd(half, _mm512_add_pd(th, q.b));
      // v_ij . x_ij = -closing < 0: the pair approaches
      const __mmask8 approaching = _mm512_cmp_pd_mask(closing, zero, _CMP_GT_OQ);
      const __m512d mu =
          _mm512_maskz_div_pd(approaching, _mm512_mul_pd(_mm512_sub_pd(zero, hm), closing),
                              _mm512_fmadd_pd(_mm512_mul_pd(soft, hm), hm, rr));
      const __m512d cbar = _mm512_mul_pd(half, _mm512_add_pd(tc, c.a));
      const __m512d rhobar = _mm512_mul_pd(half, _mm512_add_pd(trho, q.c));
      const __m512d fbar = _mm512_mul_pd(half, _mm512_add_pd(tf, c.b));
      const __m512d top =
          _mm512_fmadd_pd(_mm512_mul_pd(vb, mu), mu, _mm512_mul_pd(_mm512_mul_pd(va, cbar), mu));
      pi_ij = _mm512_mul_pd(_mm512_div_pd(top, rhobar), fbar);
    }
    const __m512d force = _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(ta, q.d), pi_ij), g);
    ax = _mm512_fnmadd_pd(force, ex, ax);
    ay = _mm512_fnmadd_pd(force, ey, ay);
    az = _mm512_fnmadd_pd(force, ez, az);
    du = _mm512_fmadd_pd(_mm512_mul_pd(_mm512_fmadd_pd(half, pi_ij, ta), g), closing, du);
    pairs += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in_i | in_j)));
  }
  return {Vec3(avx512::total(ax), avx512::total(ay), avx512::total(az)), avx512::total(du), pairs};
}

}  // namespace pass_kernels
}  // namespace tidesph::sph

#pragma GCC pop_options

namespace tidesph::sph {
namespace pass_kernels {
#endif

// Slot-ordered copies of what the passes read, with the far massless dummy at index n_slots.
Slots make_slots(const tree::Octree& octree, const SourceView& src, bool velocities, bool masses) {
  const std::size_t n_slots = octree.size();
  const auto& order = octree.order();
  const double far = 1e150;  // r^2 ~ 3e300 stays finite; the dummy's mass is 0
  Slots s;
  s.x.assign(n_slots + 1, far);
  s.y.assign(n_slots + 1, far);
  s.z.assign(n_slots + 1, far);
  s.h.assign(n_slots + 1, 1.0);
  std::copy(octree.x.begin(), octree.x.end(), s.x.begin());
  std::copy(octree.y.begin(), octree.y.end(), s.y.begin());
  std::copy(octree.z.begin(), octree.z.end(), s.z.begin());
  std::copy(octree.h.begin(), octree.h.end(), s.h.begin());
  s.inv_h2.assign(n_slots + 1, 1.0);
  s.norm.assign(n_slots + 1, 0.0);
  if (masses) s.m.assign(n_slots + 1, 0.0);
  if (velocities) {
    s.vx.assign(n_slots + 1, 0.0);
    s.vy.assign(n_slots + 1, 0.0);
    s.vz.assign(n_slots + 1, 0.0);
  }
  for (std::size_t k = 0; k < n_slots; ++k) {
    const std::uint32_t i = order[k];
    const double h = octree.h[k];
    s.inv_h2[k] = 1.0 / (h * h);
    s.norm[k] = src.mass[i] / (pi_to_1_5 * h * h * h);
    if (masses) s.m[k] = src.mass[i];
    if (velocities) {
      s.vx[k] = src.velocity[i][0];
      s.vy[k] = src.velocity[i][1];
      s.vz[k] = src.velocity[i][2];
    }
  }
  return s;
}

// Calls visit(slot, index, found, n) for every local target (with `active` not empty, every
// local target with active[index] != 0), in slot order, once its
// neighbours (found of them, ascending slot order) fill b.slot[0, found) and the far dummy pads
// them to n, a multiple of 16 (the loops run 16 wide on 32-bit slot indices: no remainder).
template <class Visit>
void for_each_target(const tree::Octree& octree, const Slots& s, std::size_t n_local,
                     std::span<const std::uint8_t> active, double q_max, Scratch& b, Visit visit) {
  const auto& order = octree.order();
  const auto is_target = [&](std::uint32_t i) {
    return i < n_local && (active.empty() || active[i]);
  };
  const auto dummy = static_cast<std::uint32_t>(octree.size());
  tree::NeighbourFinder finder(octree, q_max);
  // Targets that share one candidate gather (the neighbour lists themselves do not depend on
  // it): 16 / 32 / 64 / 96 / 128 gave 2.9 / 2.8 / 2.65 / 2.8 / 2.75 us for the SPH sums alone
  // at 10^5 (force bench, one core).
  constexpr std::uint32_t bucket_size = 64;
  for (const tree::SlotRange& bucket : tree::target_groups(octree, bucket_size)) {
    tree::Box targets;
    double h_targets = 0.0;
    for (std::uint32_t t = bucket.begin; t < bucket.end; ++t) {
      if (!is_target(order[t])) continue;
      targets.add(s.x[t], s.y[t], s.z[t]);
      h_targets = std::max(h_targets, s.h[t]);
    }
    if (targets.empty()) continue;  // only ghosts (or inactive targets) here
    b.fit(finder.gather_candidates(targets, h_targets) + tree::NeighbourFinder::out_spare);
    for (std::uint32_t ts = bucket.begin; ts < bucket.end; ++ts) {
      const std::uint32_t i = order[ts];
      if (!is_target(i)) continue;
      const std::size_t found = finder.find(ts, b.slot.data());
      const std::size_t n = (found + 15) / 16 * 16;
      std::fill(b.slot.begin() + static_cast<std::ptrdiff_t>(found),
                b.slot.begin() + static_cast<std::ptrdiff_t>(n), dummy);
      visit(ts, i, found, n);
    }
  }
}

}  // namespace pass_kernels

using namespace pass_kernels;

tree::Octree neighbour_octree(const SourceView& src, const tree::Cube& cube) {
  constexpr std::uint32_t leaf_size = 32;
  return tree::Octree(src.position, src.smoothing_length, src.id, cube, leaf_size);
}

void sum_neighbours(const SourceView& src, const tree::Cube& cube,
                    const NeighbourSettings& settings, const NeighbourSums& out) {
  sum_neighbours(src, neighbour_octree(src, cube), settings, out);
}

void sum_pair_forces(const SourceView& src, const PairFields& fields, const tree::Cube& cube,
                     const PairSettings& settings, const PairSums& out) {
  sum_pair_forces(src, fields, neighbour_octree(src, cube), settings, out);
}

void sum_neighbours(const SourceView& src, const tree::Octree& octree,
                    const NeighbourSettings& settings, const NeighbourSums& out) {
  if (octree.size() == 0) return;
  const bool velocities = settings.hydro || settings.step_bounds;
  const Slots s = make_slots(octree, src, velocities, settings.symmetric);
  const double q2 = settings.q_max * settings.q_max;
  const bool viscosity = settings.hydro && settings.viscosity;
  // The seed formulation's first pass and its viscosity by hand where the CPU has AVX-512.
  bool hand_vectorised = false;
#ifdef TIDESPH_AVX512_PASS
  hand_vectorised = settings.hydro && !settings.symmetric && !settings.vorticity &&
                    !settings.portable_kernels && avx512::available();
  const Records records = hand_vectorised ? make_records(s) : Records{};
#endif
  Scratch b;
  for_each_target(
      octree, s, src.n_local, settings.active, settings.q_max, b,
      [&](std::uint32_t ts, std::uint32_t i, std::size_t found, std::size_t n) {
        Target t{s.x[ts], s.y[ts], s.z[ts], 0, 0, 0, s.h[ts]};
        if (velocities) {
          t.vx = s.vx[ts];
          t.vy = s.vy[ts];
          t.vz = s.vz[ts];
        }
        DensityResult density;
        GradientResult gradient;
        if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PASS
          const FirstPass first = density_gradient_avx512(records, t, n, q2, b);
          density = first.density;
          gradient = first.gradient;
#endif
        } else {
          density = density_terms(s, t, n, q2, velocities, b);
          if (settings.symmetric) density.density = symmetrise_terms(s, t, n, q2, b);
          if (settings.hydro) gradient = gradient_terms(n, settings.vorticity, b);
        }
        out.density[i] = density.density;
        double pairs = static_cast<double>(density.pairs);
        if (settings.hydro) {
          out.density_gradient[i] = gradient.gradient;
          out.density_rate[i] = gradient.rate;
          if (settings.vorticity) out.vorticity[i] = gradient.curl.norm() / density.density;
          // q_ij = 0 where rho-dot_i / rho_i < 0 (SPEC 4): expanding flow feels no viscosity.
          const double compression = gradient.rate / density.density;
          if (viscosity && compression >= 0.0) {
            ViscosityResult v;
            if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PASS
              v = viscosity_terms_avx512(t, n, q2, settings.viscosity_softening, compression, b);
#endif
            } else {
              v = viscosity_terms(t, n, q2, settings.viscosity_softening, compression, b);
            }
            pairs += static_cast<double>(v.pairs);
            out.acceleration[i] -= v.q_sum;
          }
        }
        if (settings.step_bounds) {
          const auto self = static_cast<std::size_t>(
              std::lower_bound(b.slot.begin(), b.slot.begin() + static_cast<std::ptrdiff_t>(found),
                               ts) -
              b.slot.begin());
          const BoundResult bounds =
              bound_terms(s, t, n, q2, settings.pair_separation_floor, self, b);
          out.separation[i] = bounds.separation;
          out.approach_time[i] = bounds.approach_time;
        }
        out.interactions[i] = pairs;
      });
}

void sum_pair_forces(const SourceView& src, const PairFields& fields, const tree::Octree& octree,
                     const PairSettings& settings, const PairSums& out) {
  const auto& order = octree.order();
  const std::size_t n_slots = octree.size();
  if (n_slots == 0) return;
  const Slots s = make_slots(octree, src, true, true);
  PairSlots p;
  p.rho.assign(n_slots + 1, 1.0);
  p.a.assign(n_slots + 1, 0.0);
  p.c.assign(n_slots + 1, 0.0);
  p.f.assign(n_slots + 1, 0.0);
  for (std::size_t k = 0; k < n_slots; ++k) {
    const std::uint32_t i = order[k];
    p.rho[k] = fields.density[i];
    p.a[k] = fields.pressure_term.empty() ? 0.0 : fields.pressure_term[i];
    p.c[k] = fields.sound_speed[i];
    p.f[k] = fields.balsara.empty() ? 1.0 : fields.balsara[i];
  }

  const double q2 = settings.q_max * settings.q_max;
  // By hand where the CPU has AVX-512.
  bool hand_vectorised = false;
#ifdef TIDESPH_AVX512_PASS
  hand_vectorised = !settings.portable_kernels && avx512::available();
  const Records records = hand_vectorised ? make_pair_records(s, p, settings.viscosity) : Records{};
#endif
  Scratch b;
  for_each_target(octree, s, src.n_local, settings.active, settings.q_max, b,
                  [&](std::uint32_t ts, std::uint32_t i, std::size_t, std::size_t n) {
                    const PairTarget t{s.x[ts], s.y[ts],   s.z[ts], s.vx[ts], s.vy[ts], s.vz[ts],
                                       s.h[ts], p.rho[ts], p.a[ts], p.c[ts],  p.f[ts]};
                    PairResult r;
                    if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PASS
                      r = pair_terms_avx512(records, t, n, q2, settings.viscosity, settings.alpha,
                                            settings.beta, b);
#endif
                    } else {
                      r = pair_terms(s, p, t, n, q2, settings.viscosity, settings.alpha,
                                     settings.beta, b);
                    }
                    out.acceleration[i] += r.acceleration;
                    if (settings.energy) out.energy_rate[i] = r.energy_rate;
                    out.interactions[i] += static_cast<double>(r.pairs);
                  });
}

}  // namespace tidesph::sph
