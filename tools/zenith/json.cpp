#include "json.hpp"

namespace zenith::cli::json {

namespace {

void Write(const Value& value, std::string& out) {
  if (value.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& [key, item] : value.items()) {
      if (!first) out += ", ";
      first = false;
      out += Value(key).dump(-1, ' ', false, Value::error_handler_t::replace);
      out += ": ";
      Write(item, out);
    }
    out += '}';
  } else if (value.is_array()) {
    out += '[';
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i) out += ", ";
      Write(value[i], out);
    }
    out += ']';
  } else {
    // Strings escaped, numbers and literals as the library writes them; invalid UTF-8
    // replaced rather than thrown (a file name is whatever bytes the file system holds).
    out += value.dump(-1, ' ', false, Value::error_handler_t::replace);
  }
}

}  // namespace

std::string Line(const Value& value) {
  std::string out;
  Write(value, out);
  return out;
}

}  // namespace zenith::cli::json
