#include "zenith/stargazer/emulator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <set>
#include <utility>

#include "zenith/io/error.hpp"

namespace zenith::stargazer {

namespace {

// Commands run by '#' without a value; MapMode takes one and acts at once.
const std::set<std::string> kCommands = {"CalcStop", "CalcStart", "SetEnd", "Reset", "HeightCalc"};

bool IsInteger(const std::string& v, long lowest, long highest) {
  if (v.empty() || v.size() > 9 || !std::all_of(v.begin(), v.end(), ::isdigit)) return false;
  const long n = std::stol(v);
  return n >= lowest && n <= highest;
}

bool OneOf(const std::string& v, std::initializer_list<const char*> values) {
  return std::any_of(values.begin(), values.end(), [&](const char* x) { return v == x; });
}

// The valid values of each writable parameter (STARGAZER_SERIAL.md, "Parameters").
const std::map<std::string, std::function<bool(const std::string&)>>& Validators() {
  static const std::map<std::string, std::function<bool(const std::string&)>> validators = {
      {"BaudRate",
       [](const std::string& v) {
         return OneOf(v, {"14400", "19200", "38400", "57600", "115200"});
       }},
      {"MarkType",
       [](const std::string& v) {
         return OneOf(v, {"HLD1S", "HLD1L", "HLD2S", "HLD2L", "HLD3S", "HLD3L", "Home", "Office"});
       }},
      {"MarkHeight", [](const std::string& v) { return IsInteger(v, 500, 20000); }},
      {"HeightFix",
       [](const std::string& v) {
         return OneOf(v, {"Yes", "No"});
       }},
      {"MarkMode",
       [](const std::string& v) {
         return OneOf(v, {"Alone", "Map"});
       }},
      {"IDNum", [](const std::string& v) { return IsInteger(v, 1, 4095); }},
      {"RefID", [](const std::string& v) { return IsInteger(v, 2, 28662); }},
      {"ThrVal", [](const std::string& v) { return IsInteger(v, 0, 255); }},
      {"ThrAlg",
       [](const std::string& v) {
         return OneOf(v, {"Auto", "Manual"});
       }},
      {"MarkDim", [](const std::string& v) { return IsInteger(v, 1, 3); }},
  };
  return validators;
}

}  // namespace

bool EmulatorOptions::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (angle_sign != 1.0 && angle_sign != -1.0) return fail("angle_sign must be +1 or -1");
  if (!(rate_hz >= 1.0 && rate_hz <= 100.0)) return fail("rate_hz must be in [1, 100]");
  if (!(flash_delay_s >= 0.0 && flash_delay_s <= 1.5))
    return fail("flash_delay_s must be in [0, 1.5] (clients wait 2 to 3 s for ParameterUpdate)");
  if (!(height_calc_s > 0.0 && height_calc_s <= 60.0))
    return fail("height_calc_s must be in (0, 60]");
  if (!(map_id_period_s > 0.0 && map_id_period_s <= 10.0))
    return fail("map_id_period_s must be in (0, 10]");
  if (version.size() > 20 || version.find_first_of("~`| ") != std::string::npos ||
      !std::all_of(version.begin(), version.end(), [](char c) { return c > 0x20 && c < 0x7f; }))
    return fail("version must be at most 20 printable characters without ~ ` | or spaces");
  return true;
}

Emulator::Emulator(EmulatorOptions options, Clock::time_point now)
    : options_(std::move(options)),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / options_.rate_hz))),
      next_cycle_(now) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("StarGazer emulator: " + why);
  if (options_.version.empty())
    options_.version = options_.dialect == Dialect::kTwoId ? "03.1008.11" : "2.1601.08";
  committed_ = Defaults();
}

std::map<std::string, std::string> Emulator::Defaults() const {
  return {{"Version", options_.version},
          {"BaudRate", "115200"},
          {"MarkType", "HLD1S"},
          {"MarkHeight", "2400"},
          {"HeightFix", "No"},
          {"MarkMode", "Alone"},
          {"IDNum", "4"},
          {"RefID", "2"},
          {"MapMode", "Stop"},
          {"ThrVal", "210"},
          {"ThrAlg", "Manual"},
          {"MarkDim", "1"}};
}

std::string Emulator::Committed(const std::string& name) const {
  const auto it = committed_.find(name);
  return it == committed_.end() ? "" : it->second;
}

std::map<std::string, std::string> Emulator::Stored() const {
  std::map<std::string, std::string> stored = committed_;
  stored.erase("Version");
  stored.erase("MapMode");
  return stored;
}

std::vector<std::string> Emulator::Restore(const std::map<std::string, std::string>& stored) {
  std::vector<std::string> refused;
  for (const auto& [name, value] : stored) {
    const auto check = Validators().find(name);
    if (check == Validators().end()) {
      refused.push_back("'" + name + "' is not a stored parameter");
    } else if (!check->second(value)) {
      refused.push_back(name + ": '" + value + "' is not a valid value; the default stays");
    } else {
      committed_[name] = value;
    }
  }
  return refused;
}

int Emulator::baud_rate() const { return std::stoi(committed_.at("BaudRate")); }

std::vector<std::string> Emulator::TakeLog() { return std::exchange(log_, {}); }

void Emulator::Receive(std::string_view bytes, Clock::time_point now) {
  for (const Frame& frame : reader_.Feed(bytes, now)) Handle(frame, now);
}

void Emulator::Offer(SensorFix fix) {
  newest_ = std::move(fix);
  fresh_ = true;
}

void Emulator::Ignore(const Frame& frame, const std::string& why) {
  ++counters_.ignored;
  log_.push_back("ignored " + frame.Text() + ": " + why);
}

void Emulator::Acknowledge(const Frame& frame, int baud_after) {
  ++counters_.accepted;
  out_.push_back({"~!" + frame.body + kEtx, false, 0, baud_after});
}

void Emulator::Handle(const Frame& frame, Clock::time_point now) {
  const std::size_t bar = frame.body.find('|');
  const std::string name = frame.body.substr(0, bar);
  const bool has_value = bar != std::string::npos;
  const std::string value = has_value ? frame.body.substr(bar + 1) : "";
  if (frame.type == '@') {
    if (has_value) return Ignore(frame, "a read takes no value");
    if (kCommands.count(name)) return Ignore(frame, "'" + name + "' is a command, not a parameter");
    const auto it = committed_.find(name);
    if (it == committed_.end()) return Ignore(frame, "unknown parameter '" + name + "'");
    Acknowledge(frame);
    out_.push_back({"~$" + name + "|" + it->second + kEtx, false, 0, 0});
    return;
  }
  if (frame.type != '#')
    return Ignore(frame, std::string("unknown frame type '") + frame.type + "'");
  if (kCommands.count(name)) {
    if (has_value) return Ignore(frame, "the command '" + name + "' takes no value");
    return RunCommand(name, frame, now);
  }
  if (!committed_.count(name)) return Ignore(frame, "unknown parameter or command '" + name + "'");
  if (!has_value) return Ignore(frame, "a write of '" + name + "' without '|value'");
  if (name == "Version") return Ignore(frame, "Version is read only");
  if (name == "MapMode") {
    if (value != "Start" && value != "Stop") {
      Acknowledge(frame);
      ++counters_.invalid_values;
      log_.push_back("MapMode: '" + value + "' is not Start or Stop; nothing done");
      return;
    }
    return RunCommand(name, frame, now);
  }
  Acknowledge(frame);
  if (!Validators().at(name)(value)) {
    ++counters_.invalid_values;
    log_.push_back(name + ": '" + value + "' is not a valid value; not stored");
    return;
  }
  pending_[name] = value;  // committed by SetEnd
}

void Emulator::RunCommand(const std::string& name, const Frame& frame, Clock::time_point now) {
  if (name == "CalcStop") {
    Acknowledge(frame);
    calculating_ = false;
    if (mode_ == Mode::kHeightCalc) mode_ = Mode::kNormal;  // abandoned, nothing stored
    if (mode_ == Mode::kFlashWrite) resume_calculating_ = false;
  } else if (name == "CalcStart") {
    Acknowledge(frame);
    if (mode_ == Mode::kFlashWrite) {
      resume_calculating_ = true;  // after ParameterUpdate
    } else if (!calculating_) {
      calculating_ = true;
      next_cycle_ = now;  // the first frame at once
    }
  } else if (name == "SetEnd") {
    const int baud_before = baud_rate();
    for (const auto& [key, value] : pending_) committed_[key] = value;
    pending_.clear();
    ++commits_;
    const int baud = baud_rate();
    // A new baud rate applies right after the acknowledgement (ParameterUpdate at the new
    // rate, as the vendor documents).
    Acknowledge(frame, baud != baud_before ? baud : 0);
    StartFlashWrite(now);
  } else if (name == "Reset") {
    const int baud_before = baud_rate();
    committed_ = Defaults();
    pending_.clear();
    ++commits_;
    const int baud = baud_rate();
    Acknowledge(frame, baud != baud_before ? baud : 0);
    if (mode_ == Mode::kMapBuilding || mode_ == Mode::kHeightCalc) mode_ = Mode::kNormal;
    StartFlashWrite(now);
  } else if (name == "HeightCalc") {
    Acknowledge(frame);
    if (mode_ == Mode::kFlashWrite) {
      log_.push_back("HeightCalc during a parameter write: nothing done");
      return;
    }
    mode_ = Mode::kHeightCalc;
    mode_until_ = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(options_.height_calc_s));
    heights_cm_.clear();
    next_cycle_ = now;
  } else if (name == "MapMode") {
    Acknowledge(frame);
    const bool start = frame.body == "MapMode|Start";
    if (options_.dialect != Dialect::kSingleId) {
      if (start) log_.push_back("MapMode|Start: map building is a single_id feature; nothing done");
      return;
    }
    if (!start) {
      if (mode_ == Mode::kMapBuilding) {
        mode_ = Mode::kNormal;
        log_.push_back("map building stopped after " + std::to_string(map_named_) + " landmarks");
      }
      committed_["MapMode"] = "Stop";
      return;
    }
    if (mode_ == Mode::kFlashWrite || mode_ == Mode::kHeightCalc) {
      log_.push_back("MapMode|Start while busy (parameter write or HeightCalc): nothing done");
      return;
    }
    map_order_ =
        map_ ? MapBuildingOrder(*map_, std::stoi(committed_.at("RefID"))) : std::vector<int>{};
    if (map_order_.empty()) {
      log_.push_back("MapMode|Start: no map to name landmarks from; nothing done");
      return;
    }
    map_order_.resize(std::min<std::size_t>(
        map_order_.size(), static_cast<std::size_t>(std::stoi(committed_.at("IDNum")))));
    mode_ = Mode::kMapBuilding;
    committed_["MapMode"] = "Start";
    map_named_ = 0;
    next_map_id_ = now + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(options_.map_id_period_s));
  }
}

void Emulator::StartFlashWrite(Clock::time_point now) {
  if (mode_ != Mode::kFlashWrite) resume_calculating_ = calculating_;
  mode_ = Mode::kFlashWrite;
  calculating_ = false;
  mode_until_ = now + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(options_.flash_delay_s));
}

std::vector<Outgoing> Emulator::Poll(Clock::time_point now) {
  reader_.Expire(now);
  if (mode_ == Mode::kFlashWrite && now >= mode_until_) {
    out_.push_back({kParameterUpdateFrame, false, 0, 0});
    mode_ = Mode::kNormal;
    calculating_ = resume_calculating_;
    next_cycle_ = now;
  }
  if (mode_ == Mode::kHeightCalc && now >= mode_until_) {
    mode_ = Mode::kNormal;
    calculating_ = false;  // stopped afterwards, as the sensor is
    if (heights_cm_.empty()) {
      log_.push_back("HeightCalc: no landmark seen; MarkHeight unchanged");
    } else {
      const double mean_cm = std::accumulate(heights_cm_.begin(), heights_cm_.end(), 0.0) /
                             static_cast<double>(heights_cm_.size());
      const std::string mm = std::to_string(static_cast<long>(std::lround(10.0 * mean_cm)));
      if (Validators().at("MarkHeight")(mm)) {
        committed_["MarkHeight"] = mm;
        ++commits_;
      } else {
        log_.push_back("HeightCalc: measured " + mm + " mm, outside 500-20000; not stored");
      }
    }
    out_.push_back({kParameterUpdateFrame, false, 0, 0});
  }
  if (mode_ == Mode::kMapBuilding && now >= next_map_id_) {
    out_.push_back({MapIdFrame(map_order_[map_named_++]), false, 0, 0});
    next_map_id_ += std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options_.map_id_period_s));
    if (map_named_ == map_order_.size()) {
      out_.push_back({kMapDataSaveFrame, false, 0, 0});
      out_.push_back({kParameterUpdateFrame, false, 0, 0});
      committed_["MarkMode"] = "Map";
      committed_["MapMode"] = "Stop";
      ++commits_;
      mode_ = Mode::kNormal;
    }
  }
  const bool measuring = calculating_ || mode_ == Mode::kHeightCalc;
  if (measuring) {
    if (fresh_ && newest_->received >= next_cycle_ - period_ / 4 &&
        now - newest_->received <= period_ * 3 / 2) {
      fresh_ = false;
      Cycle(&*newest_);
      AdvanceCycle(now);
    } else if (now >= next_cycle_ + period_ / 2) {
      const bool recent = newest_ && now - newest_->received <= period_ * 3 / 2;
      Cycle(recent ? &*newest_ : nullptr);
      fresh_ = false;
      AdvanceCycle(now);
    }
  }
  return std::exchange(out_, {});
}

void Emulator::AdvanceCycle(Clock::time_point now) {
  next_cycle_ += period_;
  if (next_cycle_ + period_ < now) next_cycle_ = now + period_;  // after a long gap
}

void Emulator::Cycle(const SensorFix* fix) {
  RecordOptions records;
  records.angle_sign = options_.angle_sign;
  char lead = 'I';
  if (mode_ == Mode::kHeightCalc) {
    records.max_records = 1;
    lead = 'Z';
  } else if (options_.dialect == Dialect::kTwoId) {
    records.max_records = 2;
  } else {
    records.max_records = 1;
    if (mode_ == Mode::kMapBuilding || committed_.at("MarkMode") == "Map")
      records.reference_id = std::stoi(committed_.at("RefID"));
    if (mode_ == Mode::kMapBuilding) lead = 'F';
  }
  if (mode_ != Mode::kHeightCalc && committed_.at("HeightFix") == "Yes")
    records.fixed_height_cm = std::stod(committed_.at("MarkHeight")) / 10.0;
  std::vector<Record> found;
  if (fix && fix->located && map_)
    found = MakeRecords(*map_, fix->T_world_camera, fix->landmark_ids, records);
  if (found.empty()) {
    ++counters_.dead_zones;
    out_.push_back({kDeadZoneFrame, true, 0, 0});
    return;
  }
  if (mode_ == Mode::kHeightCalc) heights_cm_.push_back(found.front().z_cm);
  if (options_.dialect == Dialect::kTwoId && mode_ != Mode::kHeightCalc)
    lead = static_cast<char>('0' + found.size());
  ++counters_.results;
  out_.push_back({ResultFrame(lead, found), true, fix->frame_time_ns, 0});
}

}  // namespace zenith::stargazer
