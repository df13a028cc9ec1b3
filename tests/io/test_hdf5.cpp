// The checkpoint checksum: it must not depend on how the rows are split among ranks (a
// checkpoint written on 2 ranks is checked on 1), and it must change when any byte does.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "tidesph/io/hdf5.hpp"

namespace tidesph::io::h5 {
namespace {

TEST(RowChecksum, SameForAnySplitOfTheRows) {
  std::vector<double> rows(3 * 1000);
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = 0.001 * static_cast<double>(k * k) - 7.0;
  const std::size_t row_bytes = 3 * sizeof(double);
  const std::uint64_t whole = row_checksum(0, 1000, row_bytes, rows.data());
  for (std::uint64_t cut : {0u, 1u, 333u, 999u, 1000u}) {
    const std::uint64_t parts = row_checksum(0, cut, row_bytes, rows.data()) +
                                row_checksum(cut, 1000 - cut, row_bytes, rows.data() + 3 * cut);
    EXPECT_EQ(parts, whole) << "split at " << cut;
  }
}

TEST(RowChecksum, ChangesWithAnyBitOrRowOrder) {
  std::vector<double> rows(3 * 64, 1.5);
  const std::size_t row_bytes = 3 * sizeof(double);
  const std::uint64_t base = row_checksum(0, 64, row_bytes, rows.data());
  auto* bytes = reinterpret_cast<unsigned char*>(rows.data());
  for (std::size_t b = 0; b < rows.size() * sizeof(double); b += 37) {
    for (int bit = 0; bit < 8; bit += 3) {
      bytes[b] ^= static_cast<unsigned char>(1u << bit);
      EXPECT_NE(row_checksum(0, 64, row_bytes, rows.data()), base) << "byte " << b;
      bytes[b] ^= static_cast<unsigned char>(1u << bit);
    }
  }
  // Two different rows swapped: the same bytes in another order is another file.
  rows[0] = 2.5;
  const std::uint64_t before = row_checksum(0, 64, row_bytes, rows.data());
  std::swap_ranges(rows.begin(), rows.begin() + 3, rows.begin() + 3);
  EXPECT_NE(row_checksum(0, 64, row_bytes, rows.data()), before);
}

}  // namespace
}  // namespace tidesph::io::h5
