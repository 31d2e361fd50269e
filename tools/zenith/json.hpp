// Minimal JSON text building for the CLI's JSON Lines output.
#pragma once

#include <Eigen/Core>
#include <string>

#include "zenith/io/files.hpp"

namespace zenith::cli::json {

inline std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

inline std::string Number(double v) { return std::isfinite(v) ? FormatDouble(v) : "null"; }

inline std::string Point(const Eigen::Vector2d& p) {
  return "[" + Number(p.x()) + ", " + Number(p.y()) + "]";
}

}  // namespace zenith::cli::json
