// zenith calibration start|capture|finish|cancel: talks to a running CalibrationComponent
// over its request and result topics, and prints the result as JSON.
#include <chrono>
#include <iostream>
#include <random>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "zenith/io/error.hpp"
#include "zenith/messages/topics.hpp"

namespace zenith::cli {

namespace {

using Clock = std::chrono::steady_clock;

int RunCalibrationRequest(const ParsedArgs& args) {
  if (args.positionals().size() != 1)
    throw UsageError("expected one command: start, capture, finish or cancel");
  const std::string command = args.positionals()[0];
  const std::string ns = args.GetOr("namespace", "robot1");
  const double timeout_s = args.GetDouble("timeout-s", 60);
  const bool wait_result = args.Has("wait-result");
  const std::string pattern = args.GetOr("pattern", "chessboard");
  const long long rows = args.GetInt("rows", 6), cols = args.GetInt("cols", 9),
                  views = args.GetInt("views", 0);

  const auto participant = ParticipantFromArgs(args);
  dds::Publisher<zenith_msgs_msg_dds__CalibrationRequest_> requests(
      *participant, dds::RosTopicName(ns, messages::topics::kCalibrationRequest),
      dds::QosProfile::kCommand);
  dds::Subscriber<zenith_msgs_msg_dds__CalibrationResult_> results(
      *participant, dds::RosTopicName(ns, messages::topics::kCalibrationResult),
      dds::QosProfile::kCommand);

  std::mt19937_64 random(std::random_device{}());
  zenith_msgs_msg_dds__CalibrationRequest_ request{};
  request.header.frame_id = const_cast<char*>("");
  request.request_id = random() | 1;
  request.command = const_cast<char*>(command.c_str());
  request.pattern = const_cast<char*>(pattern.c_str());
  request.rows = static_cast<std::uint16_t>(rows);
  request.cols = static_cast<std::uint16_t>(cols);
  request.square_m = args.GetDouble("square-m", 0.025);
  request.views = static_cast<std::uint16_t>(views);
  request.fix_aspect = args.Has("fix-aspect");
  request.k3 = args.Has("k3");

  const auto deadline =
      Clock::now() + std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  // Both directions matched before the request goes out, or the answer could be lost.
  while (requests.Matched() == 0 || results.Matched() == 0) {
    if (Clock::now() > deadline)
      throw InputError("no calibration component on " +
                       dds::RosTopicName(ns, messages::topics::kCalibrationRequest));
    results.Wait(std::chrono::milliseconds(50));
  }
  requests.Write(request);
  // `start` with views > 0 answers twice: the acknowledgement, then the calibration.
  int answers_wanted = wait_result && command == "start" && views > 0 ? 2 : 1;
  bool ok = false;
  while (answers_wanted > 0 && Clock::now() < deadline) {
    results.Wait(std::chrono::milliseconds(100));
    results.TakeEach(
        [&](const zenith_msgs_msg_dds__CalibrationResult_& r, const dds_sample_info_t&) {
          if (r.request_id != request.request_id) return;
          std::cout << ToJson(r) << "\n" << std::flush;
          ok = r.ok;
          --answers_wanted;
          if (!ok) answers_wanted = 0;
        });
  }
  if (answers_wanted > 0) throw InputError("no calibration result within the timeout");
  return ok ? 0 : 1;
}

}  // namespace

std::vector<CommandSpec> CalibrationRequestCommands() {
  std::vector<OptionSpec> options = {
      {"namespace", "NS", "the robot's namespace (default robot1)"},
      {"pattern", "P", "start: chessboard (default), circles or acircles"},
      {"rows", "R", "start: inner corners or circles per column (default 6)", false, 2, 1000},
      {"cols", "C", "start: per row (default 9)", false, 2, 1000},
      {"square-m", "S", "start: spacing in metres (default 0.025)"},
      {"views", "N", "start: collect N views automatically and finish (0: capture on request)",
       false, 0, 60000},
      {"fix-aspect", "", "start: keep fx = fy"},
      {"k3", "", "start: estimate k3"},
      {"wait-result", "", "start with --views: wait for the calibration itself"},
      {"timeout-s", "S", "give up after S seconds (default 60)", false, 0.001,
       std::numeric_limits<double>::infinity()}};
  for (auto& o : DdsOptions()) options.push_back(o);
  return {{"calibration", "send a request to a running calibration component",
           "start|capture|finish|cancel", true, options,
           "Prints each CalibrationResult for the request as JSON; exits 1 when the component\n"
           "refuses the request (the result's error says why).",
           RunCalibrationRequest}};
}

}  // namespace zenith::cli
