#include "zenith/runtime/diagnostics.hpp"

#include "zenith/io/error.hpp"

namespace zenith::runtime {

std::string DiagnosticsTopic() { return dds::RosTopicName("", "diagnostics"); }

DiagnosticsWriter::DiagnosticsWriter(const dds::Participant& participant)
    : writer_(participant, DiagnosticsTopic(), dds::QosProfile::kState) {}

void DiagnosticsWriter::Write(const std::vector<ComponentReport>& reports) {
  // The sample points into these; they live until Write returns.
  std::vector<std::vector<diagnostic_msgs_msg_dds__KeyValue_>> values(reports.size());
  std::vector<diagnostic_msgs_msg_dds__DiagnosticStatus_> status(reports.size());
  const auto chars = [](const std::string& s) { return const_cast<char*>(s.c_str()); };
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const StatusReport& r = reports[i].report;
    for (const StatusReport::Value& v : r.values())
      values[i].push_back({chars(v.key), chars(v.value)});
    auto& s = status[i];
    s.level = static_cast<std::uint8_t>(r.level());
    s.name = chars(reports[i].name);
    s.message = chars(r.summary());
    s.hardware_id = chars(reports[i].hardware_id);
    s.values._buffer = values[i].data();
    s.values._length = s.values._maximum = static_cast<std::uint32_t>(values[i].size());
    s.values._release = false;
  }
  diagnostic_msgs_msg_dds__DiagnosticArray_ sample{};
  sample.header.stamp = dds::StampNow();
  sample.header.frame_id = const_cast<char*>("");
  sample.status._buffer = status.data();
  sample.status._length = sample.status._maximum = static_cast<std::uint32_t>(status.size());
  sample.status._release = false;
  writer_.Write(sample);
}

std::vector<ComponentReport> ParseDiagnostics(
    const diagnostic_msgs_msg_dds__DiagnosticArray_& msg) {
  std::vector<ComponentReport> out;
  for (std::uint32_t i = 0; i < msg.status._length; ++i) {
    const auto& s = msg.status._buffer[i];
    const std::string where = "diagnostics: status " + std::to_string(i);
    if (!s.name || !s.message || !s.hardware_id)
      throw InputError(where + ": a null string (name, message or hardware_id)");
    if (s.level > static_cast<std::uint8_t>(StatusReport::Level::kStale))
      throw InputError(where + " (" + s.name + "): level " + std::to_string(s.level) +
                       ", expected 0-3 (OK, WARN, ERROR, STALE)");
    StatusReport report(s.message, static_cast<StatusReport::Level>(s.level));
    for (std::uint32_t k = 0; k < s.values._length; ++k) {
      const auto& v = s.values._buffer[k];
      if (!v.key || !v.value)
        throw InputError(where + " (" + s.name + "): value " + std::to_string(k) +
                         " has a null key or value");
      report.Set(v.key, v.value);
    }
    out.push_back({s.name, s.hardware_id, std::move(report)});
  }
  return out;
}

}  // namespace zenith::runtime
