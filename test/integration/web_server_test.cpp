// The web monitor's model (FleetView) and its HTTP server over loopback, with
// cpp-httplib's client: what pages get, bounds, the event stream, commands and refusals.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "zenith/io/error.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/web/fleet_view.hpp"
#include "zenith/web/web_server.hpp"

// Last: through <resolv.h> it defines _res, a parameter name in Eigen's headers.
#include <httplib.h>

namespace zenith::web {
namespace {

using Json = nlohmann::json;
constexpr std::int64_t kMs = 1'000'000;

RobotPose PoseAt(std::int64_t stamp_ns, double x_m, double y_m) {
  RobotPose p;
  p.stamp_ns = stamp_ns;
  p.x_m = x_m;
  p.y_m = y_m;
  p.covariance = {1e-6, 0, 0, 0, 4e-6, 0, 0, 0, 1e-4};
  p.map_version = 3;
  p.landmarks_used = 2;
  return p;
}

Json RobotIn(const Json& snapshot, const std::string& ns) {
  for (const Json& r : snapshot["robots"])
    if (r["ns"] == ns) return r;
  return nullptr;
}

TEST(FleetView, TrailRateAndErrorAgainstTheTruthInBoundedMemory) {
  FleetViewOptions options;
  options.trail_points = 50;
  options.trail_period_s = 0.05;
  FleetView view(options);
  const std::int64_t t0 = 1'700'000'000'000'000'000;
  // 10 s at 30 Hz; the truth 2 mm beside every pose, arriving first for half of them.
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = t0 + i * 1'000'000'000LL / 30;
    const RobotPose pose = PoseAt(t, 0.01 * i, 0.0), truth = PoseAt(t, 0.01 * i, 0.002);
    if (i % 2) view.AddTruth("robot1", truth);
    view.AddPose("robot1", pose, t + 5 * kMs);
    if (!(i % 2)) view.AddTruth("robot1", truth);
  }
  const Json r = RobotIn(Json::parse(view.SnapshotJson(t0 + 10'000 * kMs)), "robot1");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["trail"].size(), 50u);
  EXPECT_NEAR(r["x_m"].get<double>(), 2.99, 1e-9);
  EXPECT_NEAR(r["rate_hz"].get<double>(), 30.0, 0.5);
  EXPECT_NEAR(r["error_m"].get<double>(), 0.002, 1e-9);
  EXPECT_DOUBLE_EQ(r["cov_xy"][2].get<double>(), 4e-6);
  EXPECT_EQ(r["map_version"], 3);
  EXPECT_FALSE(r["stale"].get<bool>());
  EXPECT_TRUE(RobotIn(Json::parse(view.SnapshotJson(t0 + 20'000 * kMs)), "robot1")["stale"]);

  // Truths without poses (another robot's simulator, a localizer that stopped) are given
  // up: the snapshot does not grow with them.
  const std::size_t before = view.SnapshotJson(t0).size();
  for (int i = 0; i < 100000; ++i) view.AddTruth("robot1", PoseAt(t0 + 1'000'000LL * i, 0, 0));
  EXPECT_EQ(view.SnapshotJson(t0).size(), before);
  EXPECT_EQ(view.counters().truths, 100300u);
}

TEST(FleetView, ChangesAreEventsOncePerChangeAndRobotsBeyondTheBoundAreRefused) {
  FleetViewOptions options;
  options.max_robots = 2;
  FleetView view(options);
  const std::int64_t now = 1'700'000'000'000'000'000;
  EXPECT_TRUE(view.TakeChanges(now).empty());
  view.AddPose("a", PoseAt(now, 1, 2), now);
  view.AddPose("b", PoseAt(now, 3, 4), now);
  view.AddPose("c", PoseAt(now, 5, 6), now);  // the third: refused
  LandmarkMap map;
  MapLandmark l;
  l.id = 530;
  l.x_m = 1.5;
  l.std_xy_m = 0.002;
  map.landmarks.push_back(l);
  view.SetMap(map, "site", 7);
  ComponentStatus s;
  s.node = "/a/localizer";
  s.hardware_id = "robot_a";
  s.summary = "localizing";
  s.values = {{"state", "active"}, {"poses", "10"}};
  view.SetComponent(s);
  const std::vector<std::string> events = view.TakeChanges(now);
  ASSERT_EQ(events.size(), 3u);
  const Json poses = Json::parse(events[0]), map_event = Json::parse(events[1]),
             components = Json::parse(events[2]);
  EXPECT_EQ(poses["type"], "poses");
  EXPECT_EQ(poses["robots"].size(), 2u);
  EXPECT_EQ(map_event["map"]["version"], 7);
  EXPECT_EQ(map_event["map"]["landmarks"][0]["id"], 530);
  EXPECT_DOUBLE_EQ(map_event["map"]["landmarks"][0]["std_xy_m"].get<double>(), 0.002);
  EXPECT_EQ(components["components"][0]["ns"], "a");
  EXPECT_EQ(components["components"][0]["component"], "localizer");
  EXPECT_EQ(components["components"][0]["values"]["state"], "active");
  EXPECT_EQ(view.counters().robots_refused, 1u);
  // Nothing new: no events; the same status again: none either.
  view.SetComponent(s);
  EXPECT_TRUE(view.TakeChanges(now).empty());
  s.values[1].second = "11";
  view.SetComponent(s);
  EXPECT_EQ(view.TakeChanges(now).size(), 1u);
}

class WebServerTest : public testing::Test {
 protected:
  void Start(bool allow_commands, int max_pages = 4) {
    WebServerOptions options;
    options.port = 0;
    options.allow_commands = allow_commands;
    options.max_pages = max_pages;
    server_ = std::make_unique<WebServer>(
        view_, options,
        [this](const std::string& ns, const std::string& component,
               const std::string& transition) -> CommandResult {
          last_command_ = ns + "/" + component + " " + transition;
          if (component == "nobody") throw InputError("component 'nobody': no answer");
          return {transition == "deactivate", "inactive", transition == "deactivate" ? "" : "no"};
        });
    server_->Start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(5, 0);
  }
  FleetView view_;
  std::unique_ptr<WebServer> server_;
  std::unique_ptr<httplib::Client> client_;
  std::string last_command_;
};

TEST_F(WebServerTest, ServesThePageItsAssetsAndJsonErrors) {
  Start(false);
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<canvas id=\"map\""), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  auto script = client_->Get("/app.js");
  ASSERT_TRUE(script);
  EXPECT_NE(script->body.find("new EventSource('/events')"), std::string::npos);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  auto missing = client_->Get("/secret.js");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(Json::parse(missing->body)["error"].get<std::string>().find("/secret.js"),
            std::string::npos);
  auto traversal = client_->Get("/../CMakeLists.txt");
  ASSERT_TRUE(traversal);
  EXPECT_EQ(traversal->status, 404);

  auto no_ns = client_->Get("/api/image");
  ASSERT_TRUE(no_ns);
  EXPECT_EQ(no_ns->status, 400);
  auto unknown = client_->Get("/api/image?ns=robot9");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_NE(unknown->body.find("debug_image_rate_hz"), std::string::npos);
  view_.AddPose("robot9", PoseAt(1, 0, 0), 1);
  // The JPEG as the localizer sent it, byte for byte.
  const messages::RosCompressedImageMessage sent(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 255)),
                                                 85, 1, "camera");
  view_.SetImageJpeg("robot9", messages::RosCompressedJpeg(sent.get()), 1);
  auto jpeg = client_->Get("/api/image?ns=robot9");
  ASSERT_TRUE(jpeg);
  EXPECT_EQ(jpeg->status, 200);
  EXPECT_EQ(jpeg->get_header_value("Content-Type"), "image/jpeg");
  ASSERT_EQ(jpeg->body.size(), sent.get().data._length);
  EXPECT_EQ(jpeg->body, std::string(reinterpret_cast<const char*>(sent.get().data._buffer),
                                    sent.get().data._length));
  const cv::Mat decoded = cv::imdecode(
      std::vector<unsigned char>(jpeg->body.begin(), jpeg->body.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.size(), cv::Size(64, 48));
  EXPECT_GT(decoded.at<cv::Vec3b>(24, 32)[2], 200);

  auto state = client_->Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(Json::parse(state->body)["robots"][0]["ns"], "robot9");
}

TEST_F(WebServerTest, CommandsAreRefusedUnlessAllowedAndMalformedOnesAreNamed) {
  Start(false);
  const std::string body =
      R"({"ns": "robot1", "component": "localizer", "transition": "deactivate"})";
  auto refused = client_->Post("/api/lifecycle", body, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
  EXPECT_NE(refused->body.find("--allow-commands"), std::string::npos);
  EXPECT_TRUE(last_command_.empty());
  server_->Stop();

  Start(true);
  auto form = client_->Post("/api/lifecycle", "component=localizer&transition=deactivate",
                            "application/x-www-form-urlencoded");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 415);
  for (const char* bad : {"not json", "[1, 2]", R"({"component": 5, "transition": "activate"})",
                          R"({"component": "localizer"})"}) {
    auto r = client_->Post("/api/lifecycle", bad, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad;
    EXPECT_NE(r->body.find("expected a JSON object"), std::string::npos) << bad;
  }
  EXPECT_TRUE(last_command_.empty());
  auto done = client_->Post("/api/lifecycle", body, "application/json");
  ASSERT_TRUE(done);
  EXPECT_EQ(done->status, 200);
  EXPECT_EQ(Json::parse(done->body)["state"], "inactive");
  EXPECT_EQ(last_command_, "robot1/localizer deactivate");
  auto no = client_->Post("/api/lifecycle",
                          R"({"ns": "robot1", "component": "localizer", "transition": "activate"})",
                          "application/json");
  ASSERT_TRUE(no);
  EXPECT_EQ(no->status, 409);
  auto nobody = client_->Post(
      "/api/lifecycle", R"({"ns": "robot1", "component": "nobody", "transition": "activate"})",
      "application/json");
  ASSERT_TRUE(nobody);
  EXPECT_EQ(nobody->status, 504);
  EXPECT_NE(nobody->body.find("no answer"), std::string::npos);
  EXPECT_EQ(server_->counters().commands_refused, 6u);  // this server's: 415, 400 x 4, 504
}

// Reads an event stream on a thread of its own until `stop`, keeping what arrived.
class StreamReader {
 public:
  StreamReader(int port) {
    thread_ = std::thread([this, port] {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(30, 0);
      auto r = client.Get("/events", [&](const char* data, std::size_t n) {
        std::lock_guard<std::mutex> lock(mutex_);
        text_.append(data, n);
        return !stop_;
      });
      std::lock_guard<std::mutex> lock(mutex_);
      status_ = r ? r->status : -1;
      ended_ = true;
    });
  }
  ~StreamReader() {
    stop_ = true;
    thread_.join();
  }
  bool WaitFor(const std::string& needle, std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (text_.find(needle) != std::string::npos) return true;
        if (ended_) return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  bool WaitEnded(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (ended_) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  int status() {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  std::thread thread_;
  std::mutex mutex_;
  std::string text_;
  std::atomic<bool> stop_{false};
  bool ended_ = false;
  int status_ = 0;
};

TEST_F(WebServerTest, TheStreamStartsWithASnapshotThenCarriesChangesAndEndsWithTheServer) {
  Start(false, 1);
  view_.AddPose("robot1", PoseAt(1, 0.5, 0.25), 1);
  StreamReader page(server_->port());
  ASSERT_TRUE(page.WaitFor("retry: 1000", std::chrono::seconds(5)));
  ASSERT_TRUE(page.WaitFor("\"type\":\"snapshot\"", std::chrono::seconds(5)));
  view_.AddPose("robot1", PoseAt(2, 0.75, 0.25), 2);
  EXPECT_TRUE(page.WaitFor("\"x_m\":0.75", std::chrono::seconds(5)));
  // max_pages 1: a second page is told why.
  auto second = client_->Get("/events");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 503);
  EXPECT_NE(second->body.find("too many pages"), std::string::npos);
  EXPECT_EQ(server_->counters().pages_open, 1);
  server_->Stop();
  EXPECT_TRUE(page.WaitEnded(std::chrono::seconds(5)));
}

TEST_F(WebServerTest, APortInUseIsAnErrorNamingTheAddress) {
  Start(false);
  WebServerOptions options;
  options.port = server_->port();
  WebServer second(view_, options, {});
  try {
    second.Start();
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(server_->port())),
              std::string::npos)
        << e.what();
  }
  WebServerOptions bad;
  bad.update_rate_hz = 0;
  EXPECT_THROW(WebServer(view_, bad, {}), InputError);
}

}  // namespace
}  // namespace zenith::web
