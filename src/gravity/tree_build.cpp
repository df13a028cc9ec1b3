#include "tidesph/gravity/tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tidesph::gravity {

namespace {

// The distance from a target inside which a cell must be opened: l / theta + delta, with l the
// longest side of the cell's box and delta the offset of its centre of mass from the box's
// centre (Barnes & Hut 1989; GADGET-2's form), so an off-centre mass is opened sooner.
double opening_distance(const tree::Box& box, const double (&com)[3], double opening_angle) {
  double side = 0.0, offset2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    side = std::max(side, box.hi[d] - box.lo[d]);
    const double off = com[d] - 0.5 * (box.lo[d] + box.hi[d]);
    offset2 += off * off;
  }
  return side / opening_angle + std::sqrt(offset2);
}

}  // namespace

GravityTree::GravityTree(std::span<const ParticleId> id, std::span<const Vec3> position,
                         std::span<const double> mass, std::span<const double> smoothing_length,
                         std::span<const PointRecord> remote_points,
                         std::span<const MultipoleRecord> remote_multipoles, const tree::Cube& cube,
                         const TreeSettings& settings)
    : settings_(settings),
      n_local_(position.size()),
      n_points_(position.size() + remote_points.size()) {
  // Items: local points, remote points, remote multipoles (placed at their centres of mass).
  const std::size_t n_items = n_points_ + remote_multipoles.size();
  std::vector<Vec3> where(n_items);
  std::vector<double> reach(n_items), item_mass(n_items);
  std::vector<ParticleId> key_id(n_items);
  for (std::size_t i = 0; i < n_local_; ++i) {
    where[i] = position[i];
    reach[i] = smoothing_length[i];
    item_mass[i] = mass[i];
    key_id[i] = id[i];
  }
  for (std::size_t k = 0; k < remote_points.size(); ++k) {
    const PointRecord& r = remote_points[k];
    const std::size_t i = n_local_ + k;
    where[i] = Vec3(r.position[0], r.position[1], r.position[2]);
    reach[i] = r.smoothing_length;
    item_mass[i] = r.mass;
    key_id[i] = r.id;
  }
  multipoles_.resize(remote_multipoles.size());
  for (std::size_t k = 0; k < remote_multipoles.size(); ++k) {
    const MultipoleRecord& r = remote_multipoles[k];
    Moments& m = multipoles_[k];
    std::copy(r.com, r.com + 3, m.com);
    std::copy(r.quadrupole, r.quadrupole + 6, m.quadrupole);
    m.mass = r.mass;
    std::copy(r.lo, r.lo + 3, m.box.lo);
    std::copy(r.hi, r.hi + 3, m.box.hi);
    m.h_max = r.h_max;
    const std::size_t i = n_points_ + k;
    where[i] = Vec3(r.com[0], r.com[1], r.com[2]);
    reach[i] = r.h_max;
    item_mass[i] = r.mass;
    key_id[i] = std::numeric_limits<ParticleId>::max() - k;  // after any particle at that key
  }
  octree_ = tree::Octree(where, reach, key_id, cube, settings.leaf_size);
  const auto& order = octree_.order();
  slot_mass_.resize(n_items);
  slot_id_.resize(n_items);
  for (std::size_t s = 0; s < n_items; ++s) {
    slot_mass_[s] = item_mass[order[s]];
    slot_id_[s] = key_id[order[s]];
  }
  sum_moments();
  fill_opening_tables();
}

// Moments, children before parents: mass and centre first, then the quadrupole about it by
// the parallel-axis theorem, Q = sum_k [Q_k + m_k (3 d d^T - |d|^2 I)], d = c_k - com.
void GravityTree::sum_moments() {
  const auto& order = octree_.order();
  const auto& tree_nodes = octree_.nodes();
  nodes_.resize(tree_nodes.size());
  std::vector<const Moments*> parts;
  Moments point{};
  std::vector<Moments> leaf_points;
  for (std::size_t k = tree_nodes.size(); k-- > 0;) {
    const tree::Node& node = tree_nodes[k];
    leaf_points.clear();
    parts.clear();
    if (node.leaf()) {
      leaf_points.reserve(node.count());
      for (std::uint32_t s = node.begin; s < node.end; ++s) {
        const std::uint32_t item = order[s];
        if (item >= n_points_) {
          leaf_points.push_back(multipoles_[item - n_points_]);
          continue;
        }
        point = Moments{};
        point.com[0] = octree_.x[s];
        point.com[1] = octree_.y[s];
        point.com[2] = octree_.z[s];
        point.mass = slot_mass_[s];
        point.box.add(point.com[0], point.com[1], point.com[2]);
        point.h_max = octree_.h[s];
        leaf_points.push_back(point);
      }
      for (const Moments& m : leaf_points) parts.push_back(&m);
    } else {
      for (int c = 0; c < node.n_children; ++c)
        parts.push_back(&nodes_[static_cast<std::size_t>(node.first_child + c)]);
    }
    Moments& out = nodes_[k];
    out = Moments{};
    double weighted[3] = {0, 0, 0};
    for (const Moments* p : parts) {
      out.mass += p->mass;
      for (int d = 0; d < 3; ++d) weighted[d] += p->mass * p->com[d];
      out.box.add(p->box);
      out.h_max = std::max(out.h_max, p->h_max);
    }
    for (int d = 0; d < 3; ++d) out.com[d] = weighted[d] / out.mass;
    for (const Moments* p : parts) {
      const double d[3] = {p->com[0] - out.com[0], p->com[1] - out.com[1], p->com[2] - out.com[2]};
      const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      out.quadrupole[0] += p->quadrupole[0] + p->mass * (3.0 * d[0] * d[0] - d2);
      out.quadrupole[1] += p->quadrupole[1] + p->mass * (3.0 * d[1] * d[1] - d2);
      out.quadrupole[2] += p->quadrupole[2] + p->mass * (3.0 * d[2] * d[2] - d2);
      out.quadrupole[3] += p->quadrupole[3] + p->mass * 3.0 * d[0] * d[1];
      out.quadrupole[4] += p->quadrupole[4] + p->mass * 3.0 * d[0] * d[2];
      out.quadrupole[5] += p->quadrupole[5] + p->mass * 3.0 * d[1] * d[2];
    }
  }
}

// What the walk tests of node k, read back from its lanes.
GravityTree::Opening GravityTree::opening(std::size_t k) const {
  const OpeningLanes& w = lanes_;
  Opening o;
  o.com[0] = w.cx[k];
  o.com[1] = w.cy[k];
  o.com[2] = w.cz[k];
  o.open2 = w.open2[k];
  o.box.lo[0] = w.lox[k];
  o.box.lo[1] = w.loy[k];
  o.box.lo[2] = w.loz[k];
  o.box.hi[0] = w.hix[k];
  o.box.hi[1] = w.hiy[k];
  o.box.hi[2] = w.hiz[k];
  o.clear2 = w.clear2[k];
  return o;
}

// What the walk tests of each node (its opening distance, box and clearance) and the moments it
// packs, as lanes, and the per-slot softening figures.
void GravityTree::fill_opening_tables() {
  const TreeSettings& settings = settings_;
  const auto& order = octree_.order();
  const auto& tree_nodes = octree_.nodes();
  const std::size_t n_items = slot_mass_.size();
  OpeningLanes& w = lanes_;
  for (auto* v : {&w.cx, &w.cy, &w.cz, &w.open2, &w.lox, &w.loy, &w.loz, &w.hix, &w.hiy, &w.hiz,
                  &w.clear2, &w.mass, &w.qxx, &w.qyy, &w.qzz, &w.qxy, &w.qxz, &w.qyz})
    v->resize(nodes_.size());
  points_only_.assign(nodes_.size(), 1);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Moments& m = nodes_[k];
    Opening o;
    std::copy(m.com, m.com + 3, o.com);
    const double open_within = opening_distance(m.box, m.com, settings.opening_angle);
    o.open2 = open_within * open_within;
    o.box = m.box;
    const double clear = settings.softening_clearance * m.h_max;
    o.clear2 = clear * clear;
    w.cx[k] = o.com[0];
    w.cy[k] = o.com[1];
    w.cz[k] = o.com[2];
    w.open2[k] = o.open2;
    w.lox[k] = o.box.lo[0];
    w.loy[k] = o.box.lo[1];
    w.loz[k] = o.box.lo[2];
    w.hix[k] = o.box.hi[0];
    w.hiy[k] = o.box.hi[1];
    w.hiz[k] = o.box.hi[2];
    w.clear2[k] = o.clear2;
    w.mass[k] = m.mass;
    w.qxx[k] = m.quadrupole[0];
    w.qyy[k] = m.quadrupole[1];
    w.qzz[k] = m.quadrupole[2];
    w.qxy[k] = m.quadrupole[3];
    w.qxz[k] = m.quadrupole[4];
    w.qyz[k] = m.quadrupole[5];
    const tree::Node& node = tree_nodes[k];
    if (node.leaf())
      for (std::uint32_t s = node.begin; s < node.end; ++s)
        if (order[s] >= n_points_) points_only_[k] = 0;
  }
  slot_inv_h_.resize(n_items);
  slot_h2_.resize(n_items);
  slot_clear2_.resize(n_items);
  for (std::size_t s = 0; s < n_items; ++s) {
    const double h = octree_.h[s], clear = settings.softening_clearance * h;
    slot_inv_h_[s] = 1.0 / h;
    slot_h2_[s] = h * h;
    slot_clear2_[s] = clear * clear;
  }
}

void GravityTree::export_essentials(const TargetRegion& region, std::vector<PointRecord>& points,
                                    std::vector<MultipoleRecord>& multipoles) const {
  points.clear();
  multipoles.clear();
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes.empty() || region.boxes.empty()) return;
  const auto acceptable = [&](const Opening& cell) {
    const double clear_targets = settings_.softening_clearance * region.h_max;
    const double target_clear2 = clear_targets * clear_targets;
    if (accepts(cell, region.extent, target_clear2)) return true;
    return std::all_of(region.boxes.begin(), region.boxes.end(),
                       [&](const tree::Box& b) { return accepts(cell, b, target_clear2); });
  };
  const auto send_point = [&](std::uint32_t s) {
    PointRecord r{};
    r.id = slot_id_[s];
    r.position[0] = octree_.x[s];
    r.position[1] = octree_.y[s];
    r.position[2] = octree_.z[s];
    r.mass = slot_mass_[s];
    r.smoothing_length = octree_.h[s];
    points.push_back(r);
  };
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const auto k = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    const Moments& cell = nodes_[k];
    const tree::Node& node = tree_nodes[k];
    if (node.count() > 1 && acceptable(opening(k))) {
      MultipoleRecord r{};
      std::copy(cell.com, cell.com + 3, r.com);
      r.mass = cell.mass;
      std::copy(cell.quadrupole, cell.quadrupole + 6, r.quadrupole);
      std::copy(cell.box.lo, cell.box.lo + 3, r.lo);
      std::copy(cell.box.hi, cell.box.hi + 3, r.hi);
      r.h_max = cell.h_max;
      multipoles.push_back(r);
    } else if (node.leaf()) {
      for (std::uint32_t s = node.begin; s < node.end; ++s) send_point(s);
    } else {
      for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
    }
  }
}

}  // namespace tidesph::gravity
