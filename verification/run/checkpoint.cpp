#include "verification/run/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "verification/run/errors.hpp"

namespace ibdem {

Archive checkpoint_start(const CaseSpec& c, const char* section, int version, long step) {
  Archive ar;
  ar.section(section, version);
  ar.put(checkpointed_case(c).dump());
  ar.put(static_cast<std::int64_t>(step));
  return ar;
}

void put_rows(Archive& ar, const TimeSeries& series) {
  ar.put(static_cast<std::uint64_t>(series.rows.size()));
  for (const auto& row : series.rows) ar.put(row);
}

void get_rows(Reader& in, long steps, TimeSeries& series) {
  const std::uint64_t rows = in.get_uint64();
  if (rows > static_cast<std::uint64_t>(steps) + 1) in.fail(std::to_string(rows) + " time-series rows");
  series.rows.resize(static_cast<std::size_t>(rows));
  for (auto& row : series.rows) row = in.get_doubles(series.columns.size());
}

namespace {

std::string short_dump(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// Dotted path of the first place where two case documents differ ("" if equal).
std::string first_difference(const json& a, const json& b, const std::string& path) {
  const auto join = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const auto& k : keys) {
      if (!a.contains(k) || !b.contains(k)) return join(k);
      const std::string d = first_difference(a[k], b[k], join(k));
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.is_array() && b.is_array()) {
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      const std::string d = first_difference(a[i], b[i], join(std::to_string(i)));
      if (!d.empty()) return d;
    }
    return a.size() == b.size() ? "" : join(std::to_string(std::min(a.size(), b.size())));
  }
  return a == b ? "" : (path.empty() ? "case" : path);
}

// The value at a dotted path, or null.
json at_path(const json& doc, const std::string& path) {
  const json* v = &doc;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (v->is_object() && v->contains(k)) v = &(*v)[k];
    else if (v->is_array() && !k.empty() && k.find_first_not_of("0123456789") == std::string::npos &&
             std::stoul(k) < v->size())
      v = &(*v)[std::stoul(k)];
    else return json("(absent)");
  }
  return *v;
}

std::string read_checkpoint_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    const std::string dir = file.parent_path().empty() ? std::string(".") : file.parent_path().string();
    throw InputError("--resume", "no checkpoint in " + dir + " (expected " + file.string() +
                                     "; run with run.checkpoint_interval > 0 first)");
  }
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file.string(), "cannot be read");
  return ss.str();
}

}  // namespace

json checkpointed_case(const CaseSpec& c) {
  json doc = c.raw;
  if (doc.contains("run") && doc["run"].is_object()) doc["run"].erase("checkpoint_interval");
  return doc;
}

InputError archive_failure(const Checkpointing& ckpt, const ArchiveError& e) {
  return InputError(ckpt.file.string(), e.what());
}

void open_checkpoint(const CaseSpec& c, const Checkpointing& ckpt, long steps, const char* section, int version,
                     ResumePoint& r) {
  r.bytes = read_checkpoint_file(ckpt.file);
  try {
    r.in.emplace(r.bytes);
    r.in->section(section, version);
    const std::string doc = r.in->get_string();
    json saved;
    try {
      saved = json::parse(doc);
    } catch (const json::exception&) {
      r.in->fail("the stored case document is not JSON");
    }
    const json now = checkpointed_case(c);
    if (const std::string key = first_difference(saved, now, ""); !key.empty())
      throw InputError(key, "the case differs from the checkpointed one in " + ckpt.file.string() +
                                " (checkpoint: " + short_dump(at_path(saved, key)) + ", now: " +
                                short_dump(at_path(now, key)) + "); resume with the same case and --set overrides");
    r.step = static_cast<long>(r.in->get_int64());
    if (r.step < 0 || r.step > steps)
      r.in->fail("step " + std::to_string(r.step) + " outside the run's [0, " + std::to_string(steps) + "]");
  } catch (const ArchiveError& e) {
    throw archive_failure(ckpt, e);
  }
}

// Steps between checkpoints (0: none).
long checkpoint_every(const Checkpointing& ckpt, const LatticeUnits& u) {
  return ckpt.interval > 0 && !ckpt.file.empty() ? std::max(1L, static_cast<long>(std::llround(ckpt.interval / u.dt())))
                                                 : 0;
}

StopAtStep::StopAtStep() {
  if (const char* e = std::getenv("IBDEM_STOP_AT_STEP")) step_ = std::atol(e);
}

void StopAtStep::after_step(long step, long) {
  if (step == step_) request_stop(SIGTERM);
}

void Checkpointer::after_step(long step, long last) {
  // A checkpoint holds the state after this step and everything recorded up to it.
  saved_ = every_ > 0 && step % every_ == 0 && step < last;
  if (saved_) {
    save_(step);
    note_checkpoint(step);
  }
}

void Checkpointer::interrupted(long step) {
  if (every_ <= 0) return;
  if (!saved_) save_(step);
  std::cerr << "ibdem: checkpoint of step " << step << " (t = " << u_.time_to_phys(static_cast<double>(step))
            << ") written to " << file_.string() << "; continue with ibdem run ... --resume\n";
}

}  // namespace ibdem
