#include "tidesph/core/threads.hpp"

#include "tree_kernels.hpp"

namespace tidesph::gravity {

using namespace walk_kernels;

double GravityTree::clearance2(double source_clear2, double target_clear2) const {
  return settings_.symmetric_softening ? 0.5 * (source_clear2 + target_clear2) : source_clear2;
}

bool GravityTree::accepts(const Opening& cell, const tree::Box& targets,
                          double target_clear2) const {
  if (tree::distance_squared(targets, cell.com) <= cell.open2) return false;
  return tree::distance_squared(targets, cell.box) > clearance2(cell.clear2, target_clear2);
}

void GravityTree::add_forces(double gravitational_constant, std::span<Vec3> acceleration,
                             std::span<double> potential, std::span<double> interactions,
                             std::span<const std::uint8_t> active) const {
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes.empty()) return;
  const auto& order = octree_.order();
  const auto is_target = [&](std::uint32_t i) {
    return i < n_local_ && (active.empty() || active[i]);
  };
  const bool want_potential = !potential.empty();
#ifdef TIDESPH_AVX512_PAIRS
  const bool hand_vectorised = avx512::available() && !settings_.portable_kernels;
#else
  const bool hand_vectorised = false;
#endif
  // Each thread walks for its own buckets with its own lists (core/threads.hpp); a target's
  // pull does not depend on which thread computed it.
  struct Worker {
    Lists l;
#ifdef TIDESPH_AVX512_PAIRS
    SingleFar far_single;
#endif
    std::vector<std::int32_t> stack;
  };
  // Targets that share one walk and one set of lists. Larger buckets walk less and pay more
  // per target (their lists are longer): at 10^5 (force bench, one core, AMD EPYC with
  // AVX-512) 16 / 32 / 48 / 64 / 80 / 96 / 128 gave 6.9 / 6.1 / 5.5 / 5.45 / 5.3 / 5.4 / 5.4 us,
  // flat from 64 on, where the interactions grow (2529 a particle at 64, 2309 at 32).
  constexpr std::uint32_t bucket_size = 64;
  const std::vector<tree::SlotRange> buckets = tree::target_groups(octree_, bucket_size);
  core::parallel_for(
      buckets.size(), [] { return Worker{}; },
      [&](Worker& w, std::size_t k) {
        const tree::SlotRange& bucket = buckets[k];
        Lists& l = w.l;
        tree::Box targets;
        double h_targets = 0.0;
        for (std::uint32_t s = bucket.begin; s < bucket.end; ++s)
          if (is_target(order[s])) {
            targets.add(octree_.x[s], octree_.y[s], octree_.z[s]);
            h_targets = std::max(h_targets, octree_.h[s]);
          }
        if (targets.empty()) return;
        const double clear_targets = settings_.softening_clearance * h_targets;
        const double target_clear2 = clear_targets * clear_targets;

        l.clear();
        if (hand_vectorised)
          walk_avx512(targets, target_clear2, l, w.stack);
        else
          walk(targets, target_clear2, l, w.stack);
        const std::size_t real_points = l.n_points + l.n_far, real_cells = l.n_cells;
#ifdef TIDESPH_AVX512_PAIRS
        const bool single_far = hand_vectorised && settings_.single_precision_far_field &&
                                prepare_single_far(l, l.n_cells, l.n_far, targets, w.far_single);
#endif
        l.fit_results();

        for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
          const std::uint32_t i = order[s];
          if (!is_target(i)) continue;
          const double x = octree_.x[s], y = octree_.y[s], z = octree_.z[s];
          const double h2 = octree_.h[s] * octree_.h[s];
          const double clear = settings_.softening_clearance * octree_.h[s];
          const bool symmetric = settings_.symmetric_softening;
          const Clearance clearance(symmetric, clear * clear);
          Pull near, beyond, far, cells;
          if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PAIRS
            beyond = split_and_beyond_avx512(l, x, y, z, clearance, want_potential);
            TIDESPH_CLONE_OF(near_softening)(l, symmetric, h2);
            near = near_terms_avx512(l, x, y, z, s, want_potential);
            if (single_far) {
              far = single_far_terms_avx512(w.far_single, x, y, z, want_potential);
              cells = {Vec3::Zero(), 0.0};
            } else {
              far = far_terms_avx512(l, x, y, z, want_potential);
              cells = cell_terms_avx512(l, x, y, z, want_potential);
            }
#endif
          } else {
            split_points(l, x, y, z, clearance);
            TIDESPH_CLONE_OF(near_softening)(l, symmetric, h2);
            near = TIDESPH_CLONE_OF(near_terms)(l, x, y, z, s, want_potential);
            beyond = TIDESPH_CLONE_OF(beyond_terms)(l, x, y, z, want_potential);
            far = TIDESPH_CLONE_OF(far_terms)(l, x, y, z, want_potential);
            cells = TIDESPH_CLONE_OF(cell_terms)(l, x, y, z, want_potential);
          }
          acceleration[i] += gravitational_constant * (near.acceleration + beyond.acceleration +
                                                       far.acceleration + cells.acceleration);
          if (want_potential)
            potential[i] = gravitational_constant *
                           (near.potential + beyond.potential + far.potential + cells.potential);
          interactions[i] += static_cast<double>(real_points + real_cells);
        }
      });
}

void GravityTree::walk(const tree::Box& targets, double target_clear2, Lists& l,
                       std::vector<std::int32_t>& stack) const {
  const auto& tree_nodes = octree_.nodes();
  stack.assign(1, 0);
  while (!stack.empty()) {
    const auto k = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    const tree::Node& node = tree_nodes[k];
    if (accepts(opening(k), targets, target_clear2)) {
      const Moments& cell = nodes_[k];
      l.add_cell(cell.com, cell.mass, cell.quadrupole);
    } else if (node.leaf()) {
      add_leaf_items(node, targets, target_clear2, l);
    } else {
      for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
    }
  }
}

void GravityTree::add_leaf_items(const tree::Node& leaf, const tree::Box& targets,
                                 double target_clear2, Lists& l) const {
  const auto& order = octree_.order();
  for (std::uint32_t s = leaf.begin; s < leaf.end; ++s) {
    const std::uint32_t item = order[s];
    if (item < n_points_) {
      // A point beyond the clearance of every target acts as a point mass, by the test that
      // accepts cells (a cell of one point): its pull is the monopole's, without the erf and
      // exp that the near points cost.
      const double position[3] = {octree_.x[s], octree_.y[s], octree_.z[s]};
      if (tree::distance_squared(targets, position) > clearance2(slot_clear2_[s], target_clear2))
        l.add_far(position, slot_mass_[s]);
      else
        l.add_point(position[0], position[1], position[2], slot_mass_[s], slot_inv_h_[s],
                    slot_h2_[s], slot_clear2_[s], s);
    } else {  // a remote cell: accepted for all of this rank's domain when it was sent
      const Moments& m = multipoles_[item - n_points_];
      l.add_cell(m.com, m.mass, m.quadrupole);
    }
  }
}

#ifdef TIDESPH_AVX512_PAIRS

__attribute__((target("avx512f"))) void GravityTree::walk_avx512(
    const tree::Box& targets, double target_clear2, Lists& l,
    std::vector<std::int32_t>& stack) const {
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes[0].leaf() || accepts(opening(0), targets, target_clear2)) {
    walk(targets, target_clear2, l, stack);  // a tree of one leaf, or a far bucket
    return;
  }
  const TargetLanes t{
      _mm512_set1_pd(targets.lo[0]), _mm512_set1_pd(targets.lo[1]), _mm512_set1_pd(targets.lo[2]),
      _mm512_set1_pd(targets.hi[0]), _mm512_set1_pd(targets.hi[1]), _mm512_set1_pd(targets.hi[2]),
      _mm512_set1_pd(0.5),           _mm512_set1_pd(target_clear2), settings_.symmetric_softening};
  const OpeningLanes& w = lanes_;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const tree::Node& node = tree_nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    const auto first = static_cast<std::size_t>(node.first_child);
    const auto lanes = static_cast<__mmask8>((1u << node.n_children) - 1);
    // accepts() for the children: d(com) > open distance, and d(box) > clearance.
    const __m512d cx = load_lanes(w.cx, first, lanes), cy = load_lanes(w.cy, first, lanes);
    const __m512d cz = load_lanes(w.cz, first, lanes);
    const __mmask8 open_ok = _mm512_cmp_pd_mask(box_gap2(t, cx, cy, cz, cx, cy, cz),
                                                load_lanes(w.open2, first, lanes), _CMP_GT_OQ);
    const __mmask8 clear_ok = _mm512_cmp_pd_mask(
        box_gap2(t, load_lanes(w.lox, first, lanes), load_lanes(w.loy, first, lanes),
                 load_lanes(w.loz, first, lanes), load_lanes(w.hix, first, lanes),
                 load_lanes(w.hiy, first, lanes), load_lanes(w.hiz, first, lanes)),
        clearance2_lanes(t, load_lanes(w.clear2, first, lanes)), _CMP_GT_OQ);
    const auto accepted = static_cast<__mmask8>(open_ok & clear_ok & lanes);
    const auto opened = static_cast<unsigned>(lanes) & ~static_cast<unsigned>(accepted);
    if (accepted != 0) {  // their moments packed from the structures of arrays, in order
      l.reserve_cells(8);
      const std::size_t at = l.n_cells;
      pack_lanes(l.cx, at, accepted, cx);
      pack_lanes(l.cy, at, accepted, cy);
      pack_lanes(l.cz, at, accepted, cz);
      pack_lanes(l.cm, at, accepted, load_lanes(w.mass, first, lanes));
      pack_lanes(l.qxx, at, accepted, load_lanes(w.qxx, first, lanes));
      pack_lanes(l.qyy, at, accepted, load_lanes(w.qyy, first, lanes));
      pack_lanes(l.qzz, at, accepted, load_lanes(w.qzz, first, lanes));
      pack_lanes(l.qxy, at, accepted, load_lanes(w.qxy, first, lanes));
      pack_lanes(l.qxz, at, accepted, load_lanes(w.qxz, first, lanes));
      pack_lanes(l.qyz, at, accepted, load_lanes(w.qyz, first, lanes));
      l.n_cells += static_cast<std::size_t>(__builtin_popcount(accepted));
    }
    for (unsigned bits = opened; bits != 0; bits &= bits - 1) {
      const std::size_t child = first + static_cast<std::size_t>(__builtin_ctz(bits));
      const tree::Node& leaf = tree_nodes[child];
      if (!leaf.leaf()) continue;
      if (!points_only_[child]) {  // remote multipoles among them: item by item, as walk()
        add_leaf_items(leaf, targets, target_clear2, l);
        continue;
      }
      // The leaf's points 8 at a time: far ones (beyond their clearance of every target)
      // packed into the point masses, the others into the near points, in slot order.
      for (std::uint32_t s = leaf.begin; s < leaf.end; s += 8) {
        const std::uint32_t count = std::min<std::uint32_t>(8, leaf.end - s);
        const auto in = static_cast<__mmask8>((1u << count) - 1);
        l.reserve_points(8);
        const __m512d x = load_lanes(octree_.x, s, in), y = load_lanes(octree_.y, s, in);
        const __m512d z = load_lanes(octree_.z, s, in), m = load_lanes(slot_mass_, s, in);
        const __m512d c2 = load_lanes(slot_clear2_, s, in);
        const auto far = static_cast<__mmask8>(
            _mm512_cmp_pd_mask(box_gap2(t, x, y, z, x, y, z), clearance2_lanes(t, c2), _CMP_GT_OQ) &
            in);
        const auto near = static_cast<__mmask8>(in & ~far);
        pack_lanes(l.fx, l.n_far, far, x);
        pack_lanes(l.fy, l.n_far, far, y);
        pack_lanes(l.fz, l.n_far, far, z);
        pack_lanes(l.fm, l.n_far, far, m);
        l.n_far += static_cast<std::size_t>(__builtin_popcount(far));
        pack_lanes(l.px, l.n_points, near, x);
        pack_lanes(l.py, l.n_points, near, y);
        pack_lanes(l.pz, l.n_points, near, z);
        pack_lanes(l.pm, l.n_points, near, m);
        pack_lanes(l.pinv_h, l.n_points, near, load_lanes(slot_inv_h_, s, in));
        pack_lanes(l.ph2, l.n_points, near, load_lanes(slot_h2_, s, in));
        pack_lanes(l.pclear2, l.n_points, near, c2);
        for (std::uint32_t lane = 0; lane < count; ++lane)  // the near ones' slots, in order
          if ((near >> lane & 1u) != 0) l.pslot[l.n_points++] = s + lane;
      }
    }
    for (int c = node.n_children - 1; c >= 0; --c)
      if ((opened >> c & 1u) != 0 && !tree_nodes[first + static_cast<std::size_t>(c)].leaf())
        stack.push_back(static_cast<std::int32_t>(first) + c);
  }
}
#endif

}  // namespace tidesph::gravity
