#pragma once
// Reading and writing case files (docs/case-format.md).
//
// A case file is JSON with comments (// and /* */). read_case() checks every key against the
// tables of engine/case_schema.hpp and engine/fluid_parameters.hpp: an unknown key (with the
// nearest valid one suggested), a wrong type, a missing required value or a value that breaks
// its rule is a ParameterError naming the key's path ("bodies[0].shape.radius_m"), the value and
// the rule; then check_case() (engine/case_checks.hpp) checks how the parts fit together.
// write_case() gives the resolved case: every key, every default filled in; reading it again
// gives the same CaseDescription, bit for bit.
#include <filesystem>
#include <string>
#include <string_view>

#include "engine/case_description.hpp"
#include "engine/parameter_table.hpp"

namespace ibsph {

// A case file that is not JSON: the message gives the file, line and column.
struct CaseSyntaxError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Parses case-file text (comments allowed). `source` names it in messages.
json parse_case_text(std::string_view text, const std::string& source);
// Reads and parses a file; a run.json stands for the case it holds under "case".
json load_case_file(const std::filesystem::path& path);

// Applies one override "PATH=VALUE" (the path syntax of the messages: "numerics.dx0_m",
// "bodies[0].density_kg_m3", "bodies[0].position_m[1]"). VALUE is JSON, or else taken as a
// string (so solid.method=ib works without quotes). Objects on the way are created; an array
// index must exist. Throws ParameterError naming the path.
void apply_override(json& root, std::string_view assignment);
// The same with the value given: sets `value` at `path`.
void set_path(json& root, const std::string& path, json value);
// The value at `path` (the same syntax), or nullptr when some part of it is absent.
const json* find_path(const json& root, const std::string& path);

// The case a JSON document describes; `default_name` names it when the document does not.
// Throws ParameterError for the first bad key or value.
CaseDescription read_case(const json& root, const std::string& default_name);
// The resolved case: every key, in the order of the format.
json write_case(const CaseDescription& c);

}  // namespace ibsph
