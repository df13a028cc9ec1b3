// The checkpoint checksum: it must not depend on how the rows are split among ranks (a
// checkpoint written on 2 ranks is checked on 1), and it must change when any byte does. The
// whole-file seal: intact only while every byte after it is as written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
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

// A file of a seal's room and 3001 bytes (not a whole number of 8-byte words) after it.
std::string sealed_test_file(const std::string& name) {
  const std::string path = "/tmp/tidesph_seal_" + std::to_string(getpid()) + "_" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const std::string room(seal_bytes, '\0');
  out.write(room.data(), static_cast<std::streamsize>(room.size()));
  for (int k = 0; k < 3001; ++k) out.put(static_cast<char>((k * 131 + 7) % 251));
  out.close();
  EXPECT_EQ(seal_file(path, "test"), "");
  return path;
}

void flip_byte(const std::string& path, long at, int bits = 0x10) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  std::fseek(f, at, SEEK_SET);
  const int c = std::fgetc(f);
  std::fseek(f, at, SEEK_SET);
  std::fputc(c ^ bits, f);
  std::fclose(f);
}

TEST(Seal, IntactAsWrittenAndOfItsKindOnly) {
  const std::string path = sealed_test_file("intact");
  const SealCheck ok = check_seal(path, "test");
  EXPECT_TRUE(ok.sealed);
  EXPECT_EQ(ok.problem, "");
  const SealCheck other = check_seal(path, "checkpoint");
  EXPECT_FALSE(other.sealed);
  EXPECT_NE(other.problem, "");
  std::remove(path.c_str());
}

TEST(Seal, FindsEveryDamagedByteTruncationAndEditedSeal) {
  const std::string path = sealed_test_file("damaged");
  const long end = static_cast<long>(seal_bytes) + 3001;
  // Every 97th byte after the seal, and the last one (in the zero-padded tail word).
  std::vector<long> places;
  for (long at = static_cast<long>(seal_bytes); at < end; at += 97) places.push_back(at);
  places.push_back(end - 1);
  for (long at : places) {
    flip_byte(path, at);
    const SealCheck c = check_seal(path, "test");
    EXPECT_TRUE(c.sealed);
    EXPECT_NE(c.problem.find("do not match its seal's digest"), std::string::npos) << "byte " << at;
    flip_byte(path, at);
  }
  EXPECT_EQ(check_seal(path, "test").problem, "");
  // Two flips of a byte's top bit 8 bytes apart (the sign bits of two doubles): in a digest
  // without its fold of the high bits they cancel.
  flip_byte(path, static_cast<long>(seal_bytes) + 7, 0x80);
  flip_byte(path, static_cast<long>(seal_bytes) + 15, 0x80);
  EXPECT_NE(check_seal(path, "test").problem, "");
  flip_byte(path, static_cast<long>(seal_bytes) + 7, 0x80);
  flip_byte(path, static_cast<long>(seal_bytes) + 15, 0x80);
  // 2000 random pairs of single-bit flips: every one found (a weak digest would let some pass).
  std::mt19937 draw(11);
  std::uniform_int_distribution<long> place(static_cast<long>(seal_bytes), end - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  int missed = 0;
  for (int k = 0; k < 2000; ++k) {
    const long a = place(draw), b = place(draw);
    const int ba = 1 << bit(draw), bb = 1 << bit(draw);
    if (a == b) continue;
    flip_byte(path, a, ba);
    flip_byte(path, b, bb);
    missed += check_seal(path, "test").problem.empty() ? 1 : 0;
    flip_byte(path, a, ba);
    flip_byte(path, b, bb);
  }
  EXPECT_EQ(missed, 0);
  // The first digit of the seal's length changed ("tidesph test seal 1: 3001 bytes ...").
  flip_byte(path, 21);
  EXPECT_EQ(check_seal(path, "test").problem, "its seal is damaged");
  flip_byte(path, 21);
  EXPECT_EQ(check_seal(path, "test").problem, "");
  // A byte cut off the end, and a byte added.
  ASSERT_EQ(truncate(path.c_str(), end - 1), 0);
  EXPECT_NE(check_seal(path, "test").problem.find("truncated"), std::string::npos);
  ASSERT_EQ(truncate(path.c_str(), end + 1), 0);
  EXPECT_NE(check_seal(path, "test").problem.find("truncated"), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace tidesph::io::h5
