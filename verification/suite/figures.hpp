#pragma once
// The data of a benchmark's figures (the "figures" array of results.json), from the figure
// specs of its benchmark document, its runs and its check records.

#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"
#include "verification/suite/references.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem {

// The figure of `spec`, the index-th of benchmark `bench` (its file bench_index.png).
// `out_dir`: the report's directory; the field files a figure names are given relative to it, so
// that results.json does not depend on where the report was written (the figure script resolves
// them against the directory of results.json).
json figure_data(const json& spec, const std::string& bench, int index, const std::vector<BenchmarkRun>& runs,
                 const json& checks, ReferenceStore& refs, const std::filesystem::path& out_dir);

}  // namespace ibdem
