#pragma once
// Spatial domain decomposition by weighted recursive coordinate bisection (ORB). The tree of
// cuts is the same on every rank and is built from positions and counted work only (never from
// timings), so the same particles on the same rank count always give the same domains.

#include <span>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"

namespace tidesph::domain {

struct Cut {
  int axis = 0;
  double position = 0.0;  // x[axis] < position goes to `lower`
  int lower = -1;         // node index; -1 with rank >= 0 marks a leaf
  int upper = -1;
  int rank = -1;
};

class Decomposition {
 public:
  // One domain, owned by rank 0: what a single rank (or no decomposition yet) means.
  Decomposition() : nodes_{Cut{0, 0.0, -1, -1, 0}} {}
  explicit Decomposition(std::vector<Cut> nodes) : nodes_(std::move(nodes)) {}

  // The rank whose domain holds x; every point of space has exactly one.
  int owner(const Vec3& x) const;
  const std::vector<Cut>& nodes() const { return nodes_; }

 private:
  std::vector<Cut> nodes_;
};

// Builds the cuts collectively. A node spanning ranks [a, b) splits its particles along the
// longest side of their bounding box so that the lower part holds (floor((b-a)/2) / (b-a)) of
// their weight, found by bisection on the coordinate.
Decomposition build_decomposition(const Communicator& comm, std::span<const Vec3> positions,
                                  std::span<const double> weights);

// max over ranks of a rank's summed weight, divided by the mean: 1 is perfect balance.
double load_imbalance(const Communicator& comm, std::span<const double> weights);

}  // namespace tidesph::domain
