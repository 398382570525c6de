#include "verification/run/json_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "verification/run/errors.hpp"

namespace ibdem {

namespace {

// nlohmann::json keeps the last of duplicate keys silently; a case with two "tau" is a mistake
// that must be named, so the parser callback tracks the keys of every open object. It also
// tracks where in the document the parser is, so that an error (a number too large for a
// double, a syntax error) can name the key it occurred in.
class DuplicateKeyGuard {
 public:
  explicit DuplicateKeyGuard(const std::string& what) : what_(what) {}

  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    (void)depth;
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        // Copying, printing and comparing a document recurse once per level: a file of ten
        // thousand nested brackets would overflow the stack. No input of the harness comes near.
        if (frames_.size() >= kMaxDepth) {
          const std::string at = path();
          throw InputError(at.empty() ? what_ : what_ + ": " + at,
                           "nested deeper than " + std::to_string(kMaxDepth) + " levels (allowed at most " +
                               std::to_string(kMaxDepth) + ")");
        }
        frames_.push_back({event == json::parse_event_t::array_start, 0, "", {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        element_done();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!frames_.empty()) {
          frames_.back().key = key;
          if (!frames_.back().seen.insert(key).second && duplicate.empty()) duplicate = path();
        }
        break;
      }
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

  // Dotted path of the value being parsed ("fluid.tau", "particles.1.position.0").
  std::string path() const {
    std::string p;
    for (const auto& f : frames_) {
      const std::string part = f.array ? std::to_string(f.index) : f.key;
      if (!f.array && part.empty()) break;
      p += (p.empty() ? "" : ".") + part;
    }
    return p;
  }

  std::string duplicate;
  static constexpr std::size_t kMaxDepth = 100;

 private:
  std::string what_;
  void element_done() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
    std::set<std::string> seen;
  };
  std::vector<Frame> frames_;
};

// nlohmann's messages start with "[json.exception.parse_error.101] "; the reader wants the rest.
std::string strip_exception_id(const std::string& msg) {
  const auto close = msg.find("] ");
  return msg.rfind("[json.exception.", 0) == 0 && close != std::string::npos ? msg.substr(close + 2) : msg;
}

}  // namespace

json parse_json_strict(const std::string& text, const std::string& what) {
  DuplicateKeyGuard guard(what);
  json j;
  try {
    j = json::parse(text, [&guard](int d, json::parse_event_t e, json& p) { return guard(d, e, p); });
  } catch (const json::parse_error& e) {
    const std::string at = guard.path();
    throw InputError(what, "malformed JSON (" + strip_exception_id(e.what()) +
                               (at.empty() ? "" : "; in \"" + at + "\"") + ")");
  } catch (const json::exception& e) {
    // out_of_range.406: a number such as 1e999 overflows a double; JSON has no NaN or infinity.
    const std::string at = guard.path();
    throw InputError(at.empty() ? what : what + ": " + at,
                     "not a finite number (" + strip_exception_id(e.what()) + "); numbers must be finite");
  }
  if (!guard.duplicate.empty())
    throw InputError(what, "duplicate key \"" + guard.duplicate + "\" (each key may appear once)");
  return j;
}

json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "no such file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "is not a regular file (a case is a JSON file)");
  // A case is a few kilobytes; a huge file is a mistake (a data file given as the case).
  const auto size = std::filesystem::file_size(path, ec);
  constexpr std::uintmax_t max_size = 64u << 20;
  if (!ec && size > max_size)
    throw InputError(path.string(), "is " + std::to_string(size) + " bytes, allowed at most " +
                                        std::to_string(max_size) + " (64 MiB) for a case file");
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_json_strict(ss.str(), path.string());
}

std::vector<std::string> split_path(const std::string& dotted) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : dotted) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

bool is_array_index(const std::string& s) {
  return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
}

const json* find_path(const json& j, const std::string& dotted) {
  const json* cur = &j;
  for (const auto& part : split_path(dotted)) {
    if (cur->is_object()) {
      auto it = cur->find(part);
      if (it == cur->end()) return nullptr;
      cur = &*it;
    } else if (cur->is_array() && is_array_index(part)) {
      const std::size_t i = std::stoul(part);
      if (i >= cur->size()) return nullptr;
      cur = &(*cur)[i];
    } else {
      return nullptr;
    }
  }
  return cur;
}

void set_path(json& j, const std::string& dotted, const json& value) {
  json* cur = &j;
  const auto parts = split_path(dotted);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const auto& part = parts[k];
    const bool last = k + 1 == parts.size();
    if (cur->is_object()) {
      auto it = cur->find(part);
      if (it == cur->end()) {
        // A missing leaf of an existing section may be one of the optional keys; the case
        // validator decides whether it is known. A missing section is always an error.
        if (!last) throw InputError(dotted, "no such key in the case (\"" + part + "\" is missing)");
        (*cur)[part] = value;
        return;
      }
      cur = &*it;
    } else if (cur->is_array() && is_array_index(part)) {
      const std::size_t i = std::stoul(part);
      if (i >= cur->size())
        throw InputError(dotted, "index " + part + " out of range (0 to " +
                                     std::to_string(cur->size()) + " exclusive)");
      cur = &(*cur)[i];
    } else {
      throw InputError(dotted, "no such key in the case (\"" + part + "\" is not inside an object or array)");
    }
  }
  *cur = value;
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", "expected KEY=VALUE, got \"" + assignment + "\"");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value;
  try {
    value = parse_json_strict(text, key);
  } catch (const InputError&) {
    // A bare word such as run.kernel=peskin4 is a string; text that starts like a JSON number,
    // array, object or string was meant as one and is an error (1e999, [0, 1, "abc).
    const char c0 = text.empty() ? ' ' : text[0];
    if (std::string("[{\"-+.0123456789").find(c0) != std::string::npos) throw;
    value = text;
  }
  set_path(j, key, value);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir);
  const fs::path tmp = dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
  // POSIX calls rather than a stream, so that the data can be flushed to disk (fsync) before the
  // rename makes it visible: a reader, or the file system after a crash, sees the old file or the
  // complete new one, never a prefix.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp.string() + ": " + err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write " + tmp.string() + ": " + err);
  }
  fs::rename(tmp, path);
}

}  // namespace ibdem
