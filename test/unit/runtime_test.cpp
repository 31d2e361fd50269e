// The component model: lifecycle transitions as ROS 2 defines them, declared parameters
// from YAML with errors naming the parameter, refused activation, the registry.
#include <gtest/gtest.h>

#include <cmath>

#include "zenith/io/error.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/status.hpp"

namespace zenith::runtime {
namespace {

class Probe : public Component {
 public:
  explicit Probe(std::string name) : Component(std::move(name)) {
    parameters().Declare({"rate_hz", 30.0, "frames per second", 1.0, 200.0});
    parameters().Declare({"camera", std::string("sim"), "frame source"});
    parameters().Declare({"queue", std::int64_t{4}, "frames buffered", 1.0, 64.0});
    parameters().Declare({"publish_images", false, "also publish frames over DDS"});
    parameters().Declare(ParameterSpec("pattern", std::string("chessboard"), "target")
                             .OneOf({"chessboard", "circles"}));
    parameters().Declare(
        ParameterSpec("baud", std::int64_t{9600}, "line rate").OneOf({9600, 115200}));
  }
  Result configure_result = Result::kSuccess;
  bool throw_on_activate = false;
  int activations = 0;

 protected:
  Result OnConfigure(std::string* why) override {
    if (configure_result != Result::kSuccess) *why = "camera not found";
    return configure_result;
  }
  Result OnActivate(std::string*) override {
    if (throw_on_activate) throw std::runtime_error("device gone");
    ++activations;
    return Result::kSuccess;
  }
  bool ValidateParameters(std::string* why) const override {
    if (parameters().Get<bool>("publish_images") && parameters().Get<double>("rate_hz") > 60) {
      *why = "parameter 'rate_hz': at most 60 when publish_images is true";
      return false;
    }
    return true;
  }
};

TEST(Lifecycle, FullCycleAndInvalidTransitions) {
  Probe p("camera");
  std::string why;
  EXPECT_EQ(p.state(), State::kUnconfigured);
  EXPECT_EQ(p.Apply(Transition::kActivate, &why), Result::kFailure);
  EXPECT_EQ(why, "cannot activate from unconfigured");
  EXPECT_EQ(p.Apply(Transition::kConfigure, &why), Result::kSuccess);
  EXPECT_EQ(p.state(), State::kInactive);
  EXPECT_EQ(p.Apply(Transition::kActivate, &why), Result::kSuccess);
  EXPECT_EQ(p.state(), State::kActive);
  EXPECT_EQ(p.Apply(Transition::kCleanup, &why), Result::kFailure);  // must deactivate first
  EXPECT_EQ(p.Apply(Transition::kDeactivate, &why), Result::kSuccess);
  EXPECT_EQ(p.Apply(Transition::kCleanup, &why), Result::kSuccess);
  EXPECT_EQ(p.state(), State::kUnconfigured);
  EXPECT_EQ(p.Apply(Transition::kShutdown, &why), Result::kSuccess);
  EXPECT_EQ(p.state(), State::kFinalized);
  EXPECT_EQ(p.Apply(Transition::kConfigure, &why), Result::kFailure);
  EXPECT_EQ(p.activations, 1);
}

TEST(Lifecycle, FailureKeepsTheStateErrorFinalizes) {
  Probe p("camera");
  std::string why;
  p.configure_result = Result::kFailure;
  EXPECT_EQ(p.Apply(Transition::kConfigure, &why), Result::kFailure);
  EXPECT_EQ(why, "camera not found");
  EXPECT_EQ(p.state(), State::kUnconfigured);
  p.configure_result = Result::kSuccess;
  ASSERT_EQ(p.Apply(Transition::kConfigure, &why), Result::kSuccess);
  p.throw_on_activate = true;
  EXPECT_EQ(p.Apply(Transition::kActivate, &why), Result::kError);
  EXPECT_EQ(why, "activate threw: device gone");
  EXPECT_EQ(p.state(), State::kFinalized);
}

TEST(Lifecycle, BadParameterRefusesActivation) {
  Probe p("camera");
  std::string why;
  p.parameters().LoadYaml("rate_hz: 100\npublish_images: true\n", "launch.yaml");
  ASSERT_EQ(p.Apply(Transition::kConfigure, &why), Result::kSuccess);
  EXPECT_EQ(p.Apply(Transition::kActivate, &why), Result::kFailure);
  EXPECT_NE(why.find("rate_hz"), std::string::npos) << why;
  EXPECT_EQ(p.state(), State::kInactive);
  p.parameters().Set("rate_hz", 30.0);
  EXPECT_EQ(p.Apply(Transition::kActivate, &why), Result::kSuccess);
}

TEST(Parameters, TypesRangesAndYamlErrorsNameTheParameter) {
  Probe p("camera");
  Parameters& params = p.parameters();
  params.LoadYaml("rate_hz: 25\ncamera: gige-1\nqueue: 8\npublish_images: yes\n", "launch.yaml");
  EXPECT_EQ(params.Get<double>("rate_hz"), 25.0);  // an integer for a number
  EXPECT_EQ(params.Get<std::string>("camera"), "gige-1");
  EXPECT_EQ(params.Get<std::int64_t>("queue"), 8);
  EXPECT_TRUE(params.Get<bool>("publish_images"));
  const auto rejected = [&](const std::string& yaml, const std::string& words) {
    try {
      params.LoadYaml(yaml, "launch.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  rejected("rate_hz: 500\n", "launch.yaml:1: parameter 'rate_hz': 500 is outside [1, 200]");
  rejected("queue: 2.5\n", "parameter 'queue': expected an integer, got a number (2.5)");
  rejected("camera_name: x\n", "unknown parameter 'camera_name'");
  rejected("publish_images: maybe\n", "parameter 'publish_images': expected a bool");
  rejected("rate_hz: [1, 2]\n", "parameter 'rate_hz': expected a single value");
  rejected("- not a mapping\n", "must be a mapping");
  rejected("[a, b]: 1\n", "a parameter's name must be a name");  // found by fuzz_yaml
  rejected("pattern: stars\n", "parameter 'pattern': expected chessboard or circles, got 'stars'");
  rejected("baud: 9601\n", "parameter 'baud': expected 9600 or 115200, got 9601");
  rejected("baud: fast\n", "parameter 'baud': expected an integer, got a string (fast)");
  // A file with one bad entry changes nothing, not even the entries before it.
  rejected("rate_hz: 50\nqueue: 9\npattern: stars\n", "launch.yaml:3: parameter 'pattern'");
  EXPECT_EQ(params.Get<double>("rate_hz"), 25.0);  // nothing changed by the rejected files
  EXPECT_EQ(params.Get<std::int64_t>("queue"), 8);
  params.LoadYaml("pattern: circles\nbaud: 115200\ncamera: 0012\n", "launch.yaml");
  EXPECT_EQ(params.Get<std::string>("pattern"), "circles");
  EXPECT_EQ(params.Get<std::int64_t>("baud"), 115200);
  EXPECT_EQ(params.Get<std::string>("camera"), "0012");  // a string as written
  EXPECT_THROW(params.Set("pattern", std::string("")), InputError);
  EXPECT_THROW(params.Declare(ParameterSpec("mode", std::string("fast"), "").OneOf({"slow"})),
               InputError);  // a default that is not allowed
  EXPECT_NE(
      params.Describe().find("rate_hz (number, default 30, range [1, 200]): frames per second"),
      std::string::npos);
  EXPECT_NE(
      params.Describe().find("baud (integer, default 9600, one of 9600 or 115200): line rate"),
      std::string::npos)
      << params.Describe();
}

}  // namespace
}  // namespace zenith::runtime

ZENITH_REGISTER_COMPONENT(zenith::runtime::Probe, "zenith::test::Probe")

namespace zenith::runtime {
namespace {

TEST(Registry, CreatesRegisteredComponentsByName) {
  auto component = Registry::Instance().Create("zenith::test::Probe", "probe1");
  ASSERT_NE(component, nullptr);
  EXPECT_EQ(component->name(), "probe1");
  EXPECT_EQ(Registry::Instance().Create("zenith::NoSuchComponent", "x"), nullptr);
  EXPECT_FALSE(Registry::Instance().Register("zenith::test::Probe", nullptr));  // names are unique
  EXPECT_EQ(ParseTransition("activate"), Transition::kActivate);
  EXPECT_FALSE(ParseTransition("explode").has_value());
}

TEST(StatusReport, NamedValuesReadBackByTypeAndTheLevelOnlyRises) {
  StatusReport s("localizing");
  s.Set("frames", 120).Set("latency_p50_ms", 1.23456).Set("map_id", "site").Set("ok", true);
  s.Set("frames", 121);  // replaced, not repeated
  s.SetIfAny("last_error", "");
  EXPECT_EQ(s.values().size(), 4u);
  EXPECT_EQ(s.Integer("frames"), 121);
  EXPECT_EQ(s.Get("latency_p50_ms"), "1.235");  // 4 significant digits
  EXPECT_NEAR(s.Number("latency_p50_ms").value_or(0), 1.235, 1e-12);
  EXPECT_FALSE(s.Integer("map_id").has_value());          // not a number
  EXPECT_FALSE(s.Integer("latency_p50_ms").has_value());  // not a whole one
  EXPECT_FALSE(s.Get("last_error").has_value());
  EXPECT_EQ(s.Get("ok"), "true");
  EXPECT_EQ(s.level(), StatusReport::Level::kOk);
  EXPECT_EQ(s.ToText(), "localizing: frames=121, latency_p50_ms=1.235, map_id=site, ok=true");
  s.Raise(StatusReport::Level::kError, "stopped: std::bad_alloc");
  s.Raise(StatusReport::Level::kWarn, "busy");  // never lowers the level
  EXPECT_EQ(s.level(), StatusReport::Level::kError);
  EXPECT_EQ(s.summary(), "localizing; stopped: std::bad_alloc; busy");
  EXPECT_EQ(s.ToText().rfind("ERROR: localizing; stopped", 0), 0u) << s.ToText();
  StatusReport nan;
  nan.Set("x", std::nan(""));
  EXPECT_EQ(nan.Get("x"), "nan");
}

}  // namespace
}  // namespace zenith::runtime

#include <thread>

#include "zenith/runtime/channel.hpp"

namespace zenith::runtime {
namespace {

struct Frame {
  std::vector<std::uint8_t> pixels;
  int sequence = 0;
};

TEST(Channel, SharesOneMessageWithEverySubscriberWithoutCopies) {
  Channel<Frame> channel;
  auto a = channel.Subscribe(), b = channel.Subscribe();
  auto frame = std::make_shared<Frame>();
  frame->pixels.resize(640 * 480);
  const std::uint8_t* data = frame->pixels.data();
  EXPECT_EQ(channel.Publish(std::move(frame)), 2);
  const auto got_a = a->Pop(std::chrono::seconds(1)), got_b = b->Pop(std::chrono::seconds(1));
  ASSERT_TRUE(got_a && got_b);
  EXPECT_EQ((*got_a)->pixels.data(), data);  // the same buffer, not a copy
  EXPECT_EQ(got_a->get(), got_b->get());
  EXPECT_FALSE(a->Pop(std::chrono::milliseconds(1)).has_value());
}

TEST(Channel, SlowSubscribersDropTheOldestAndReleasedOnesAreForgotten) {
  Channel<Frame> channel;
  auto slow = channel.Subscribe(2);
  { auto gone = channel.Subscribe(); }
  for (int i = 0; i < 5; ++i) {
    auto f = std::make_shared<Frame>();
    f->sequence = i;
    EXPECT_EQ(channel.Publish(std::move(f)), 1);
  }
  EXPECT_EQ(slow->dropped(), 3u);
  EXPECT_EQ((*slow->Pop(std::chrono::seconds(1)))->sequence, 3);
  EXPECT_EQ((*slow->Pop(std::chrono::seconds(1)))->sequence, 4);
}

TEST(Channel, HandsFramesAcrossThreads) {
  Channel<Frame> channel;
  auto sub = channel.Subscribe(64);
  std::thread producer([&] {
    for (int i = 0; i < 50; ++i) {
      auto f = std::make_shared<Frame>();
      f->sequence = i;
      channel.Publish(std::move(f));
    }
  });
  int received = 0, last = -1;
  while (received < 50) {
    const auto f = sub->Pop(std::chrono::seconds(5));
    ASSERT_TRUE(f.has_value()) << "after " << received;
    EXPECT_GT((*f)->sequence, last);
    last = (*f)->sequence;
    ++received;
  }
  producer.join();
  EXPECT_EQ(sub->dropped(), 0u);
}

}  // namespace
}  // namespace zenith::runtime
