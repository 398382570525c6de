#pragma once
// A small binary archive for checkpoints: the solver classes write their state into an Archive
// and read it back from a Reader, bit for bit (doubles travel as their raw bytes, NaN payloads
// and signed zeros included), so that a run stopped and resumed repeats one that ran straight
// through.
//
// Layout of finish() (all integers little-endian, the byte order of every supported target):
//   bytes  0-7   magic "IBDEMCKP"
//   bytes  8-11  format version (uint32, archive_format_version)
//   bytes 12-19  payload length n (uint64)
//   bytes 20-    payload (n bytes)
//   last 8       FNV-1a 64 of the payload (uint64)
// The payload is a sequence of items, each a one-byte type tag followed by its value: 'd' double,
// 'i' int64, 'u' uint64, 'b' bool (one byte 0/1), 's' string, 'D' / 'I' / 'B' vectors of
// double / int64 / uint8; strings and vectors carry their element count (uint64) first.  The
// tags make a reader that expects a different item (an object read from another object's
// archive, a version skew the version number missed) fail at once with the byte offset.
// Objects open their part with section(name, version), so that one archive can hold several.
//
// Every failure (truncation, wrong magic, wrong version, checksum, unexpected item, a size or
// configuration mismatch found by a load()) throws ArchiveError, a std::runtime_error whose
// message starts with "checkpoint: ".

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ibdem {

static_assert(std::endian::native == std::endian::little,
              "checkpoints store raw little-endian bytes");
static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559,
              "checkpoints store IEEE-754 binary64 doubles");

inline constexpr char archive_magic[8] = {'I', 'B', 'D', 'E', 'M', 'C', 'K', 'P'};
inline constexpr std::uint32_t archive_format_version = 1;
inline constexpr std::size_t archive_header_bytes = 8 + 4 + 8;
inline constexpr std::size_t archive_trailer_bytes = 8;

class ArchiveError : public std::runtime_error {
 public:
  explicit ArchiveError(const std::string& what) : std::runtime_error("checkpoint: " + what) {}
};

// FNV-1a, 64-bit (offset basis 14695981039346656037, prime 1099511628211).
inline std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// A double in a message, with all the digits that tell two doubles apart.
inline std::string exact_digits(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

class Archive {
 public:
  void put(double v) {
    tag('d');
    raw(v);
  }
  void put(std::int64_t v) {
    tag('i');
    raw(v);
  }
  void put(int v) { put(static_cast<std::int64_t>(v)); }
  void put(std::uint64_t v) {
    tag('u');
    raw(v);
  }
  void put(bool v) {
    tag('b');
    raw(static_cast<std::uint8_t>(v ? 1 : 0));
  }
  void put(std::string_view s) {
    tag('s');
    count(s.size());
    bytes(s.data(), s.size());
  }
  void put(const char* s) { put(std::string_view(s)); }
  void put(const std::string& s) { put(std::string_view(s)); }
  void put(const double* v, std::size_t n) {
    tag('D');
    count(n);
    bytes(v, n * sizeof(double));
  }
  void put(const std::vector<double>& v) { put(v.data(), v.size()); }
  void put(const std::vector<int>& v) {
    tag('I');
    count(v.size());
    for (int x : v) raw(static_cast<std::int64_t>(x));
  }
  void put(const std::vector<std::uint8_t>& v) {
    tag('B');
    count(v.size());
    bytes(v.data(), v.size());
  }
  // Opens an object's part of the archive; Reader::section() checks both.
  void section(std::string_view name, int version) {
    put(name);
    put(version);
  }

  const std::string& payload() const { return payload_; }
  // Header, payload and checksum: the bytes to store.
  std::string finish() const {
    std::string out(archive_magic, sizeof archive_magic);
    append_raw(out, archive_format_version);
    append_raw(out, static_cast<std::uint64_t>(payload_.size()));
    out += payload_;
    append_raw(out, fnv1a64(payload_));
    return out;
  }

 private:
  template <class T>
  static void append_raw(std::string& s, const T& v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));
  }
  template <class T>
  void raw(const T& v) { append_raw(payload_, v); }
  void bytes(const void* p, std::size_t n) { payload_.append(static_cast<const char*>(p), n); }
  void tag(char t) { payload_.push_back(t); }
  void count(std::size_t n) { raw(static_cast<std::uint64_t>(n)); }

  std::string payload_;
};

class Reader {
 public:
  // Checks magic, version, length and checksum; keeps a view of `data`, which must outlive the
  // reader.
  explicit Reader(std::string_view data) {
    if (data.size() < archive_header_bytes)
      throw ArchiveError("truncated: " + std::to_string(data.size()) + " bytes, less than the " +
                         std::to_string(archive_header_bytes) + "-byte header");
    if (std::memcmp(data.data(), archive_magic, sizeof archive_magic) != 0)
      throw ArchiveError("not a checkpoint (wrong magic; expected \"IBDEMCKP\")");
    std::uint32_t version;
    std::memcpy(&version, data.data() + 8, 4);
    if (version != archive_format_version)
      throw ArchiveError("format version " + std::to_string(version) + ", this build reads version " +
                         std::to_string(archive_format_version));
    std::uint64_t n;
    std::memcpy(&n, data.data() + 12, 8);
    const std::size_t body = data.size() - archive_header_bytes;
    if (body < archive_trailer_bytes || n > body - archive_trailer_bytes)
      throw ArchiveError("truncated: the header announces " + std::to_string(n) +
                         " payload bytes and a checksum, the file holds " + std::to_string(body) +
                         " bytes after the header");
    if (n != body - archive_trailer_bytes)
      throw ArchiveError(std::to_string(body - archive_trailer_bytes - n) +
                         " bytes after the checksum (size mismatch)");
    payload_ = data.substr(archive_header_bytes, n);
    std::uint64_t stored;
    std::memcpy(&stored, data.data() + archive_header_bytes + n, 8);
    if (stored != fnv1a64(payload_)) throw ArchiveError("checksum mismatch (corrupted file)");
  }

  double get_double() {
    tag('d');
    return raw<double>();
  }
  std::int64_t get_int64() {
    tag('i');
    return raw<std::int64_t>();
  }
  int get_int() {
    const std::int64_t v = get_int64();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) fail("integer " + std::to_string(v) + " out of int range");
    return static_cast<int>(v);
  }
  std::uint64_t get_uint64() {
    tag('u');
    return raw<std::uint64_t>();
  }
  bool get_bool() {
    tag('b');
    const auto v = raw<std::uint8_t>();
    if (v > 1) fail("bool byte " + std::to_string(v));
    return v == 1;
  }
  std::string get_string() {
    tag('s');
    const std::size_t n = count(1);
    std::string s(payload_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  // Vectors; `expected` (unless `any`) is the element count the caller needs.
  static constexpr std::size_t any = static_cast<std::size_t>(-1);
  std::vector<double> get_doubles(std::size_t expected = any) {
    tag('D');
    std::vector<double> v(count(sizeof(double), expected));
    copy_out(v.data(), v.size() * sizeof(double));
    return v;
  }
  // Into caller memory of exactly n doubles (a population buffer).
  void get_doubles(double* out, std::size_t n) {
    tag('D');
    copy_out(out, count(sizeof(double), n) * sizeof(double));
  }
  std::vector<int> get_ints(std::size_t expected = any) {
    tag('I');
    std::vector<int> v(count(sizeof(std::int64_t), expected));
    for (int& x : v) {
      const auto y = raw<std::int64_t>();
      if (y < std::numeric_limits<int>::min() || y > std::numeric_limits<int>::max()) fail("integer " + std::to_string(y) + " out of int range");
      x = static_cast<int>(y);
    }
    return v;
  }
  std::vector<std::uint8_t> get_bytes(std::size_t expected = any) {
    tag('B');
    std::vector<std::uint8_t> v(count(1, expected));
    copy_out(v.data(), v.size());
    return v;
  }
  // Throws unless the next item opens section `name` written with version `version`.
  void section(std::string_view name, int version) {
    const std::size_t at = pos_;
    const std::string found = get_string();
    if (found != name) {
      pos_ = at;
      fail("expected section \"" + std::string(name) + "\", found \"" + found + "\"");
    }
    const int v = get_int();
    if (v != version)
      fail("section \"" + found + "\" has version " + std::to_string(v) + ", this build reads " +
           std::to_string(version));
  }

  // Fails unless a configuration value read from the checkpoint equals this object's (doubles:
  // or both are NaN), naming both: any other value gives another trajectory.
  void expect_equal(double saved, double here, const std::string& what) const {
    if (!(saved == here || (std::isnan(saved) && std::isnan(here))))
      fail(what + " " + exact_digits(saved) + " in the checkpoint, " + exact_digits(here) + " here");
  }
  void expect_equal(int saved, int here, const std::string& what) const {
    if (saved != here)
      fail(what + " " + std::to_string(saved) + " in the checkpoint, " + std::to_string(here) + " here");
  }

  bool at_end() const { return pos_ == payload_.size(); }
  void expect_end() const {
    if (!at_end()) fail(std::to_string(payload_.size() - pos_) + " unread payload bytes");
  }
  std::size_t position() const { return pos_; }
  std::size_t bytes_left() const { return payload_.size() - pos_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw ArchiveError(what + " (payload byte " + std::to_string(pos_) + ")");
  }

 private:
  void need(std::size_t n) const {
    if (n > payload_.size() - pos_)
      fail("item needs " + std::to_string(n) + " bytes, " + std::to_string(payload_.size() - pos_) +
           " left (size mismatch)");
  }
  template <class T>
  T raw() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, payload_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void tag(char t) {
    need(1);
    const char found = payload_[pos_];
    if (found != t)
      fail(std::string("expected item '") + t + "', found '" +
           (found >= 32 && found < 127 ? std::string(1, found) : std::string("?")) + "'");
    ++pos_;
  }
  // Element count of a string or vector, checked against the bytes left and `expected`.
  std::size_t count(std::size_t element_bytes, std::size_t expected = any) {
    const std::uint64_t n = raw<std::uint64_t>();
    if (expected != any && n != expected)
      fail(std::to_string(n) + " elements where " + std::to_string(expected) +
           " are needed (size mismatch)");
    if (n > (payload_.size() - pos_) / element_bytes)
      fail(std::to_string(n) + " elements announced, only " + std::to_string(payload_.size() - pos_) +
           " bytes left (size mismatch)");
    return static_cast<std::size_t>(n);
  }
  void copy_out(void* out, std::size_t n) {
    if (n > 0) std::memcpy(out, payload_.data() + pos_, n);
    pos_ += n;
  }

  std::string_view payload_;
  std::size_t pos_ = 0;
};

}  // namespace ibdem
