// JSON for the CLI: values built with nlohmann::json (fields in the order given), written
// as the one-line objects of FORMATS.md's JSON Lines, with ", " and ": " between items.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace zenith::cli::json {

using Value = nlohmann::ordered_json;

// `value` on one line: {"id": 530, "center_px": [312.5, 240.25]}. Numbers as nlohmann
// writes them (the shortest text that reads back the same), NaN and infinities as null.
std::string Line(const Value& value);

inline Value Point(const Eigen::Vector2d& p) { return Value::array({p.x(), p.y()}); }

// A C string field of a DDS sample (null when unset) as a JSON string.
inline Value String(const char* s) { return s ? s : ""; }

}  // namespace zenith::cli::json
