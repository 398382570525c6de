#pragma once
// JSON and file helpers of the harness: strict reading (duplicate keys refused), dotted-path
// access for --set and for checks, and writes that never leave a half-written file behind.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ibdem {

using json = nlohmann::json;

// Parses a JSON document; throws InputError naming `what` on a syntax error or a duplicate key.
json parse_json_strict(const std::string& text, const std::string& what);
// Reads and parses a file; a missing or unreadable file is an InputError.
json read_json_file(const std::filesystem::path& path);

// "particles.0.density" -> {"particles", "0", "density"}; an empty component stays one.
std::vector<std::string> split_path(const std::string& dotted);
// A component that indexes an array: decimal digits only, fewer than 10 of them.
bool is_array_index(const std::string& s);
// "particles.0.density" -> pointer into j, or nullptr if any component is missing.
const json* find_path(const json& j, const std::string& dotted);
// Overwrites an existing value at a dotted path; InputError if the path does not exist.
void set_path(json& j, const std::string& dotted, const json& value);
// Parses "KEY=VALUE" (VALUE as JSON, or as a bare string if it is not JSON) and applies it.
void apply_override(json& j, const std::string& assignment);

// Writes to DIR/.NAME.tmp-PID and renames into place, so readers see the old file or the new one.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

}  // namespace ibdem
