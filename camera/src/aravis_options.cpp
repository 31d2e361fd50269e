#include "zenith/camera/aravis_options.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <type_traits>

#include "zenith/io/error.hpp"

namespace zenith::camera {

namespace {

template <typename T>
struct Unwrapped {
  using type = T;
};
template <typename T>
struct Unwrapped<std::optional<T>> {
  using type = T;
};

// Reads one key's value into the options; `where` names the file, line and key.
using Reader = void (*)(const YAML::Node& value, const std::string& where, AravisOptions* options);

// A plain field (or an optional one) read as its type.
template <auto Member>
void Field(const YAML::Node& v, const std::string&, AravisOptions* o) {
  using Stored = std::remove_reference_t<decltype(o->*Member)>;
  o->*Member = v.as<typename Unwrapped<Stored>::type>();
}

void Region(const YAML::Node& v, const std::string& where, AravisOptions* o) {
  const auto r = v.as<std::vector<int>>();
  if (r.size() != 4) throw InputError(where + ": expected [x, y, width, height]");
  o->region = std::array<int, 4>{r[0], r[1], r[2], r[3]};
}

void Strobe(const YAML::Node& v, const std::string& where, AravisOptions* o) {
  if (!v.IsMap()) throw InputError(where + ": expected {line, mode, source}");
  AravisOptions::Strobe s;
  s.line = v["line"] ? v["line"].as<std::string>() : "";
  if (v["mode"]) s.mode = v["mode"].as<std::string>();
  if (v["source"]) s.source = v["source"].as<std::string>();
  o->strobe = s;
}

void Features(const YAML::Node& v, const std::string& where, AravisOptions* o) {
  if (!v.IsSequence())
    throw InputError(where + ": expected a list of {name: value}, applied in order");
  for (const auto& f : v) {
    if (!f.IsMap() || f.size() != 1)
      throw InputError(where + ": each entry is one {FeatureName: value}");
    o->features.emplace_back(f.begin()->first.as<std::string>(),
                             f.begin()->second.as<std::string>());
  }
}

struct Key {
  const char* name;
  Reader read;
};

// In the order of AravisOptions (and of the message listing them).
constexpr Key kKeys[] = {
    {"camera", Field<&AravisOptions::camera>},
    {"pixel_format", Field<&AravisOptions::pixel_format>},
    {"region", Region},
    {"binning", Field<&AravisOptions::binning>},
    {"exposure_us", Field<&AravisOptions::exposure_us>},
    {"gain", Field<&AravisOptions::gain>},
    {"frame_rate_hz", Field<&AravisOptions::frame_rate_hz>},
    {"trigger_mode", Field<&AravisOptions::trigger_mode>},
    {"trigger_source", Field<&AravisOptions::trigger_source>},
    {"strobe", Strobe},
    {"features", Features},
    {"buffers", Field<&AravisOptions::buffers>},
    {"packet_size", Field<&AravisOptions::packet_size>},
    {"socket_buffer_bytes", Field<&AravisOptions::socket_buffer_bytes>},
    {"packet_resend", Field<&AravisOptions::packet_resend>},
    {"packet_timeout_ms", Field<&AravisOptions::packet_timeout_ms>},
    {"frame_retention_ms", Field<&AravisOptions::frame_retention_ms>},
    {"packet_socket", Field<&AravisOptions::packet_socket>},
    {"frame_timeout_s", Field<&AravisOptions::frame_timeout_s>},
    {"reconnect_min_s", Field<&AravisOptions::reconnect_min_s>},
    {"reconnect_max_s", Field<&AravisOptions::reconnect_max_s>},
};

std::string KeyNames() {
  std::string names;
  for (const Key& k : kKeys) names += std::string(names.empty() ? "" : ", ") + k.name;
  return names;
}

}  // namespace

bool AravisOptions::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& text) {
    *why = text;
    return false;
  };
  static const char* kFormats[] = {"Mono8", "Mono10", "Mono12", "Mono14", "Mono16"};
  if (std::find(std::begin(kFormats), std::end(kFormats), pixel_format) == std::end(kFormats))
    return fail("pixel_format: expected Mono8, Mono10, Mono12, Mono14 or Mono16, got '" +
                pixel_format + "'");
  if (region && ((*region)[2] <= 0 || (*region)[3] <= 0 || (*region)[0] < 0 || (*region)[1] < 0))
    return fail("region: expected x, y >= 0 and width, height > 0");
  if (binning && (*binning < 1 || *binning > 16)) return fail("binning: expected 1 to 16");
  if (exposure_us && !(*exposure_us > 0)) return fail("exposure_us: expected a positive time");
  if (frame_rate_hz && !(*frame_rate_hz > 0))
    return fail("frame_rate_hz: expected a positive rate");
  if (!trigger_mode.empty() && trigger_mode != "On" && trigger_mode != "Off")
    return fail("trigger_mode: expected On or Off, got '" + trigger_mode + "'");
  if (trigger_mode == "On" && trigger_source.empty())
    return fail("trigger_source: needed with trigger_mode On (Software, Line0, ...)");
  if (strobe && strobe->line.empty()) return fail("strobe.line: expected a line name (Line1, ...)");
  if (buffers < 2 || buffers > 256) return fail("buffers: expected 2 to 256");
  if (packet_size < 0 || packet_size > 65000) return fail("packet_size: expected 0 to 65000");
  if (socket_buffer_bytes < 0) return fail("socket_buffer_bytes: expected 0 or more");
  if (packet_timeout_ms < 1 || frame_retention_ms < 1)
    return fail("packet_timeout_ms and frame_retention_ms: expected 1 or more");
  if (packet_socket != "auto" && packet_socket != "on" && packet_socket != "off")
    return fail("packet_socket: expected auto, on or off");
  if (!(frame_timeout_s > 0) || !(reconnect_min_s > 0) || reconnect_max_s < reconnect_min_s)
    return fail("frame_timeout_s, reconnect_min_s > 0 and reconnect_max_s >= reconnect_min_s");
  return true;
}

AravisOptions ParseAravisOptions(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                     ")");
  }
  if (root.IsMap() && root["aravis"]) root = root["aravis"];
  if (!root.IsMap()) throw InputError(source + ": expected a mapping (the 'aravis' section)");
  AravisOptions o;
  for (const auto& entry : root) {
    if (!entry.first.IsScalar())
      throw InputError(source + ":" + std::to_string(entry.first.Mark().line + 1) +
                       ": a key must be a name");
    const std::string name = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    const std::string where = source + ":" + std::to_string(value.Mark().line + 1) + ": " + name;
    const auto key = std::find_if(std::begin(kKeys), std::end(kKeys),
                                  [&](const Key& k) { return name == k.name; });
    if (key == std::end(kKeys)) throw InputError(where + ": unknown key (" + KeyNames() + ")");
    try {
      key->read(value, where, &o);
    } catch (const YAML::Exception& e) {
      throw InputError(where + ": wrong type of value (" + e.msg + ")");
    }
  }
  std::string why;
  if (!o.IsValid(&why)) throw InputError(source + ": " + why);
  return o;
}

}  // namespace zenith::camera
