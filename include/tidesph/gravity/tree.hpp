#pragma once
// Barnes-Hut self-gravity with the seed's Gaussian softening (docs/physics.md §3). Pure: no MPI.
//
// A tree's items are points (particles, exact erf-softened pair terms when near) and, on more
// than one rank, multipoles received from other ranks: cells of their trees that passed the
// opening test for every part of this rank's domain. Far cells act by monopole and traceless
// quadrupole about their centre of mass. A cell is accepted for a group of targets (a few
// neighbouring octree nodes, "bucket": tree::target_groups) when, with d the distance from
// the bucket's box,
//   d(com) > l / opening_angle + delta   (l: the cell box's longest side; delta: the offset of
//                                     its centre of mass from the box's centre, which opens
//                                     off-centre masses sooner: Barnes & Hut 1989), and
//   d(cell box) > softening_clearance * h_max   (every Gaussian in it acts as a point: the
//                                     pull of a Gaussian at u = r/h differs from a point's by
//                                     erfc(u) + (2/sqrt(pi)) u e^-u^2, 2e-5 at the default 3.5,
//                                     4.4e-4 at 3, 8e-9 at 4.5).
// A single point that fails the second test for the bucket is tested again for each target:
// beyond softening_clearance * its h from that target (with symmetric softening, beyond the
// clearance of h_ij), it acts on it as a point mass too.

#include <cstdint>
#include <span>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/tree/octree.hpp"

namespace tidesph::gravity {

namespace walk_kernels {
struct Lists;  // one bucket's interaction lists (tree_kernels.hpp)
}

struct TreeSettings {
  double opening_angle = 0.5;
  double softening_clearance = 3.5;
  std::uint32_t leaf_size = 16;
  // The conservative formulation: near pairs softened by h_ij = sqrt((h_i^2 + h_j^2) / 2)
  // (gravity/direct.hpp), and cells act as points only beyond softening_clearance times the
  // largest such h_ij (the cell's h_max with the targets' largest h).
  bool symmetric_softening = false;
  // The portable loops even where the CPU has AVX-512 (where the per-target split of the near
  // points, the point masses and the cells are hand-vectorised): the tests compare the two.
  bool portable_kernels = false;
  // On the hand-vectorised path, a bucket's far cells and far point masses in single precision
  // (scaled about the bucket: each term within ~2e-6, measured ~2e-7 of the rms pull, against
  // the tree's ~1e-3; tree_kernels.hpp, SingleFar), twice as many lanes a vector. False: in double,
  // as the portable loops.
  bool single_precision_far_field = true;
};

// A point source as another rank sends it.
struct PointRecord {
  ParticleId id;
  double position[3];
  double mass;
  double smoothing_length;
};

// A cell as another rank sends it. quadrupole = sum m (3 d d^T - |d|^2 I) about the centre of
// mass, as xx, yy, zz, xy, xz, yz.
struct MultipoleRecord {
  double com[3];
  double mass;
  double quadrupole[6];
  double lo[3];
  double hi[3];
  double h_max;
};

// Where another rank's targets are: boxes holding them all, and the box around those.
struct TargetRegion {
  tree::Box extent;
  std::vector<tree::Box> boxes;
  double h_max = 0.0;  // the targets' largest h (read with symmetric softening)
};

class GravityTree {
 public:
  // Local particles (the targets), then points and multipoles from other ranks.
  GravityTree(std::span<const ParticleId> id, std::span<const Vec3> position,
              std::span<const double> mass, std::span<const double> smoothing_length,
              std::span<const PointRecord> remote_points,
              std::span<const MultipoleRecord> remote_multipoles, const tree::Cube& cube,
              const TreeSettings& settings);

  // Adds to acceleration[i] the pull on local particle i; fills potential[i] (without its own
  // self-energy) when not empty; adds the pairs and cells it took to interactions[i]. With
  // `active` not empty, only for the local particles with active[i] != 0 (individual time
  // steps): the others' entries are left as they are.
  void add_forces(double gravitational_constant, std::span<Vec3> acceleration,
                  std::span<double> potential, std::span<double> interactions,
                  std::span<const std::uint8_t> active = {}) const;

  // What a rank with targets in `region` needs of this tree: cells acceptable for all of its
  // boxes, and the points of leaves that are not.
  void export_essentials(const TargetRegion& region, std::vector<PointRecord>& points,
                         std::vector<MultipoleRecord>& multipoles) const;

  std::size_t node_count() const { return nodes_.size(); }

 private:
  struct Moments {
    double com[3];
    double mass;
    double quadrupole[6];
    tree::Box box;  // around every item's extent
    double h_max;
  };
  // What the walk tests of a node (opening(k) reads it from the node's lanes).
  struct Opening {
    double com[3];
    double open2;  // (l / opening_angle + delta)^2
    tree::Box box;
    double clear2;  // (softening_clearance h_max)^2
  };
  // The constructor's steps after the octree (tree_build.cpp): each node's moments from its
  // children's, then what the walk tests of each node and slot.
  void sum_moments();
  void fill_opening_tables();
  Opening opening(std::size_t node) const;
  // The squared distance beyond which a source of squared clearance `source_clear2` acts as a
  // point on every target (with symmetric softening, h_ij^2 averages the two h^2).
  double clearance2(double source_clear2, double target_clear2) const;
  // target_clear2: (softening_clearance * the targets' largest h)^2, read with symmetric softening.
  bool accepts(const Opening& cell, const tree::Box& targets, double target_clear2) const;
  // The bucket's walk, filling l: the portable form, node by node, and the AVX-512 form, which
  // tests a node's children 8 at once and splits a leaf's points 8 at once. Same tests and
  // roundings, so the same lists, in another order.
  void walk(const tree::Box& targets, double target_clear2, walk_kernels::Lists& l,
            std::vector<std::int32_t>& stack) const;
  void walk_avx512(const tree::Box& targets, double target_clear2, walk_kernels::Lists& l,
                   std::vector<std::int32_t>& stack) const;
  // An opened leaf's items, one by one: points split into far (point masses) and near, remote
  // multipoles as cells.
  void add_leaf_items(const tree::Node& leaf, const tree::Box& targets, double target_clear2,
                      walk_kernels::Lists& l) const;

  TreeSettings settings_;
  std::size_t n_local_ = 0;
  std::size_t n_points_ = 0;  // local and remote points; items beyond are multipoles
  tree::Octree octree_;
  std::vector<Moments> nodes_;  // per octree node
  // Per node, what the walk tests and the moments it packs, as structures of arrays (children are
  // consecutive nodes: their tests load as one vector, and the accepted ones' moments are packed
  // into the lists from it), and per leaf whether it holds points only (no remote multipole).
  struct OpeningLanes {
    std::vector<double> cx, cy, cz, open2, lox, loy, loz, hix, hiy, hiz, clear2;
    std::vector<double> mass, qxx, qyy, qzz, qxy, qxz, qyz;
  } lanes_;
  std::vector<std::uint8_t> points_only_;
  // Per slot: 1/h, h^2 and (softening_clearance h)^2, as the walk lists them.
  std::vector<double> slot_inv_h_, slot_h2_, slot_clear2_;
  std::vector<double> slot_mass_;    // per slot: the point's mass (multipoles: theirs)
  std::vector<ParticleId> slot_id_;  // per slot: the particle's id (the sort's tie-break)
  std::vector<Moments> multipoles_;  // the remote multipoles, by item index - n_points_
};

}  // namespace tidesph::gravity
