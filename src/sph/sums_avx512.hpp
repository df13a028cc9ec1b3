#pragma once
// The same sums with AVX-512 intrinsics, over records of the sources' fields, where the
// build has AVX-512 and libmvec (TIDESPH_AVX512_PASS). Included by sums.cpp alone, after
// sums_kernels.hpp.

#include "sums_kernels.hpp"

namespace tidesph::sph {
namespace pass_kernels {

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

}  // namespace pass_kernels
}  // namespace tidesph::sph
