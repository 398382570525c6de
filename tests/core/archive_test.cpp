// The checkpoint archive (solver/core/archive.hpp): every item type round-trips bit for bit
// (NaN payloads, signed zeros, infinities, subnormals included), and every damaged file is
// rejected with an ArchiveError saying why: each truncation, a wrong magic or version, each
// single-bit flip anywhere in the file, trailing bytes, and a reader that asks for another item
// than the one stored.

#include "solver/core/archive.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace ibdem {
namespace {

using u64 = std::uint64_t;

double from_bits(u64 b) { return std::bit_cast<double>(b); }

// Doubles whose bits a careless encoding (text, a == comparison) would lose.
std::vector<double> awkward_doubles() {
  return {0.0,
          -0.0,
          std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::quiet_NaN(),
          from_bits(0x7ff0000000000001ull),  // a NaN with a payload
          from_bits(0xfff8dead0000beefull),  // a negative NaN with a payload
          std::numeric_limits<double>::denorm_min(),
          std::numeric_limits<double>::max(),
          0.1,
          1.0 / 3.0};
}

std::string sample() {
  Archive ar;
  ar.section("test.Sample", 3);
  for (double d : awkward_doubles()) ar.put(d);
  ar.put(std::int64_t{-5});
  ar.put(42);
  ar.put(u64{0xfedcba9876543210ull});
  ar.put(true);
  ar.put(false);
  ar.put(std::string("with\0nul", 8));
  ar.put(std::string());
  ar.put(awkward_doubles());
  ar.put(std::vector<double>{});
  ar.put(std::vector<int>{-3, 0, std::numeric_limits<int>::max()});
  ar.put(std::vector<std::uint8_t>{0, 1, 255});
  return ar.finish();
}

TEST(Archive, EveryItemRoundTripsBitForBit) {
  const std::string bytes = sample();
  Reader in(bytes);
  in.section("test.Sample", 3);
  for (double d : awkward_doubles()) EXPECT_EQ(std::bit_cast<u64>(in.get_double()), std::bit_cast<u64>(d));
  EXPECT_EQ(in.get_int64(), -5);
  EXPECT_EQ(in.get_int(), 42);
  EXPECT_EQ(in.get_uint64(), 0xfedcba9876543210ull);
  EXPECT_TRUE(in.get_bool());
  EXPECT_FALSE(in.get_bool());
  EXPECT_EQ(in.get_string(), std::string("with\0nul", 8));
  EXPECT_EQ(in.get_string(), "");
  const std::vector<double> v = in.get_doubles(awkward_doubles().size());
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_EQ(std::bit_cast<u64>(v[i]), std::bit_cast<u64>(awkward_doubles()[i]));
  EXPECT_TRUE(in.get_doubles().empty());
  EXPECT_EQ(in.get_ints(), (std::vector<int>{-3, 0, std::numeric_limits<int>::max()}));
  EXPECT_EQ(in.get_bytes(3), (std::vector<std::uint8_t>{0, 1, 255}));
  EXPECT_TRUE(in.at_end());
  EXPECT_NO_THROW(in.expect_end());
}

TEST(Archive, LayoutIsMagicVersionLengthPayloadChecksum) {
  Archive ar;
  ar.put(1.5);
  const std::string bytes = ar.finish();
  ASSERT_EQ(bytes.size(), archive_header_bytes + ar.payload().size() + archive_trailer_bytes);
  EXPECT_EQ(bytes.substr(0, 8), "IBDEMCKP");
  std::uint32_t version;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, archive_format_version);
  u64 n, sum;
  std::memcpy(&n, bytes.data() + 12, 8);
  EXPECT_EQ(n, 9u);  // tag + 8 bytes
  EXPECT_EQ(bytes.substr(archive_header_bytes, n), ar.payload());
  std::memcpy(&sum, bytes.data() + archive_header_bytes + n, 8);
  EXPECT_EQ(sum, fnv1a64(ar.payload()));
}

// Message of the ArchiveError that reading `bytes` (header checks and all of sample()) throws,
// or "" if none.
std::string error_of(const std::string& bytes) {
  try {
    Reader in(bytes);
    in.section("test.Sample", 3);
    for (std::size_t i = 0; i < awkward_doubles().size(); ++i) in.get_double();
    in.get_int64();
    in.get_int();
    in.get_uint64();
    in.get_bool();
    in.get_bool();
    in.get_string();
    in.get_string();
    in.get_doubles();
    in.get_doubles();
    in.get_ints();
    in.get_bytes();
    in.expect_end();
  } catch (const ArchiveError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Archive, EveryTruncationIsRejected) {
  const std::string bytes = sample();
  ASSERT_EQ(error_of(bytes), "");
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::string e = error_of(bytes.substr(0, n));
    // The length is checked before anything else: even a cut inside the magic is a truncation.
    EXPECT_TRUE(contains(e, "truncated")) << n << ": " << e;
    EXPECT_EQ(e.rfind("checkpoint: ", 0), 0u) << n;
  }
}

TEST(Archive, WrongMagicAndWrongVersionAreNamed) {
  std::string bytes = sample();
  bytes[3] = 'X';
  EXPECT_TRUE(contains(error_of(bytes), "wrong magic")) << error_of(bytes);
  EXPECT_TRUE(contains(error_of(std::string(100, 'a')), "wrong magic"));

  bytes = sample();
  const std::uint32_t future = archive_format_version + 1;
  std::memcpy(bytes.data() + 8, &future, 4);
  EXPECT_TRUE(contains(error_of(bytes), "format version " + std::to_string(future))) << error_of(bytes);
}

TEST(Archive, EverySingleBitFlipIsRejected) {
  // FNV-1a maps each byte through an invertible step (xor, then multiplication by an odd prime
  // modulo 2^64), so a change in one payload byte always changes the sum: single-bit damage is
  // detected with certainty, not just with probability 1 - 2^-64.
  const std::string good = sample();
  for (std::size_t i = 0; i < good.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::string bytes = good;
      bytes[i] = static_cast<char>(bytes[i] ^ (1 << b));
      const std::string e = error_of(bytes);
      ASSERT_NE(e, "") << "byte " << i << " bit " << b;
      if (i < 8) {
        EXPECT_TRUE(contains(e, "wrong magic")) << i << ": " << e;
      } else if (i < 12) {
        EXPECT_TRUE(contains(e, "format version")) << i << ": " << e;
      } else if (i < archive_header_bytes) {  // the payload length
        EXPECT_TRUE(contains(e, "truncated") || contains(e, "size mismatch")) << i << ": " << e;
      } else {
        EXPECT_TRUE(contains(e, "checksum mismatch")) << i << ": " << e;
      }
    }
}

TEST(Archive, TrailingBytesAreASizeMismatch) {
  EXPECT_TRUE(contains(error_of(sample() + "x"), "size mismatch")) << error_of(sample() + "x");
}

TEST(Archive, ReaderAskingForAnotherItemOrSizeThrows) {
  Archive ar;
  ar.section("one", 1);
  ar.put(2.0);
  ar.put(std::vector<double>{1.0, 2.0});
  const std::string bytes = ar.finish();
  {
    Reader in(bytes);
    EXPECT_THROW(in.section("two", 1), ArchiveError);
  }
  {
    Reader in(bytes);
    try {
      in.section("one", 2);
      ADD_FAILURE();
    } catch (const ArchiveError& e) {
      EXPECT_TRUE(contains(e.what(), "has version 1, this build reads 2")) << e.what();
    }
  }
  {
    Reader in(bytes);
    in.section("one", 1);
    try {
      in.get_int();
      ADD_FAILURE();
    } catch (const ArchiveError& e) {
      EXPECT_TRUE(contains(e.what(), "expected item 'i', found 'd'")) << e.what();
    }
  }
  {
    Reader in(bytes);
    in.section("one", 1);
    in.get_double();
    try {
      in.get_doubles(3);
      ADD_FAILURE();
    } catch (const ArchiveError& e) {
      EXPECT_TRUE(contains(e.what(), "2 elements where 3 are needed")) << e.what();
    }
  }
  {
    Reader in(bytes);
    in.section("one", 1);
    in.get_double();
    in.get_doubles(2);
    EXPECT_THROW(in.get_double(), ArchiveError);  // past the end
  }
  {
    Reader in(bytes);
    in.section("one", 1);
    EXPECT_THROW(in.expect_end(), ArchiveError);
  }
}

TEST(Archive, ForgedCountsCannotOverrunThePayload) {
  // A count larger than what is left (a checksum recomputed over a forged payload) is refused
  // before any allocation of that size.
  Archive ar;
  ar.put(std::vector<double>{1.0});
  std::string payload = ar.payload();
  const u64 huge = u64{1} << 60;
  std::memcpy(payload.data() + 1, &huge, 8);
  std::string bytes(archive_magic, 8);
  const std::uint32_t v = archive_format_version;
  const u64 n = payload.size(), sum = fnv1a64(payload);
  bytes.append(reinterpret_cast<const char*>(&v), 4);
  bytes.append(reinterpret_cast<const char*>(&n), 8);
  bytes += payload;
  bytes.append(reinterpret_cast<const char*>(&sum), 8);
  Reader in(bytes);
  try {
    in.get_doubles();
    ADD_FAILURE();
  } catch (const ArchiveError& e) {
    EXPECT_TRUE(contains(e.what(), "size mismatch")) << e.what();
  }
}

}  // namespace
}  // namespace ibdem
