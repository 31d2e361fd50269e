// The StarGazer protocol, records and emulator against STARGAZER_SERIAL.md: the spec's own
// example frames byte for byte, every framing rule, the pose mapping worked by hand, and
// the emulator's command table and timing with the clock driven by the test.
#include <gtest/gtest.h>

#include <cmath>

#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/stargazer/emulator.hpp"
#include "zenith/stargazer/parameters_file.hpp"
#include "zenith/stargazer/protocol.hpp"
#include "zenith/stargazer/records.hpp"

namespace zenith::stargazer {
namespace {

constexpr double kPi = 3.14159265358979323846;
using std::chrono::milliseconds;

TEST(StarGazerNumbers, TruncatedTowardZeroWithExplicitSign) {
  EXPECT_EQ(FormatSigned(35.07), "+35.07");  // 35.0699999... in binary
  EXPECT_EQ(FormatSigned(-4.999), "-4.99");
  EXPECT_EQ(FormatSigned(-12.4), "-12.40");
  EXPECT_EQ(FormatSigned(0.0), "+0.00");
  EXPECT_EQ(FormatSigned(-0.0049), "+0.00");  // truncates to zero: no minus
  EXPECT_EQ(FormatSigned(-0.01), "-0.01");
  EXPECT_EQ(FormatSigned(1234.5678), "+1234.56");
  EXPECT_EQ(FormatSigned(180.0), "+180.00");
  EXPECT_EQ(FormatUnsigned(221.3), "221.30");
  EXPECT_EQ(FormatUnsigned(219.999), "219.99");
  EXPECT_EQ(FormatSigned(std::nan("")), "+0.00");
}

TEST(StarGazerFrames, TheSpecExamplesByteForByte) {
  EXPECT_EQ(ResultFrame('1', {{530, -12.40, 35.07, -4.99, 221.30}}),
            "~^1530|-12.40|+35.07|-4.99|221.30`");
  EXPECT_EQ(ResultFrame(
                '2', {{530, -12.40, 35.07, -4.99, 221.30}, {1094, -102.38, -79.41, 12.60, 220.95}}),
            "~^2530|-12.40|+35.07|-4.99|221.30|1094|-102.38|-79.41|+12.60|220.95`");
  EXPECT_EQ(ResultFrame('I', {{1094, 97.11, -60.20, 142.88, 219.40}}),
            "~^I1094|+97.11|-60.20|+142.88|219.40`");
  EXPECT_EQ(MapIdFrame(2), "~*MAPID|2`");
}

TEST(StarGazerFrames, ReaderCutsFramesByTheRules) {
  FrameReader reader;
  const auto t = Clock::now();
  // One byte at a time.
  std::vector<Frame> frames;
  for (char c : std::string("~#CalcStop`"))
    for (auto& f : reader.Feed(std::string(1, c), t)) frames.push_back(f);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].type, '#');
  EXPECT_EQ(frames[0].body, "CalcStop");
  // Many at once, with noise between them and a restart.
  frames = reader.Feed("xx~@Version`\r\n~#Mark~#SetEnd`~!ok`", t);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].Text(), "~@Version`");
  EXPECT_EQ(frames[1].Text(), "~#SetEnd`");
  EXPECT_EQ(frames[2].Text(), "~!ok`");
  EXPECT_EQ(reader.counters().restarted, 1u);
  EXPECT_EQ(reader.counters().ignored_bytes, 4u);
  // Over 64 bytes: discarded up to its ETX, the next frame is read.
  frames = reader.Feed("~#" + std::string(70, 'A') + "`~#CalcStart`", t);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].body, "CalcStart");
  EXPECT_EQ(reader.counters().too_long, 1u);
  // Exactly 64 bytes is fine.
  frames = reader.Feed("~#" + std::string(61, 'B') + "`", t);
  ASSERT_EQ(frames.size(), 1u);
  // A control or non-ASCII byte inside: discarded.
  frames = reader.Feed("~#Calc\nStop`~#Set\xC3\xA9nd`~#Reset`", t);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].body, "Reset");
  EXPECT_EQ(reader.counters().bad_bytes, 2u);
  // A space too: bodies are printable ASCII without spaces (found by fuzz_stargazer: the
  // acknowledgement echoed it).
  frames = reader.Feed("~#IDNum|2 `~#SetEnd`", t);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].body, "SetEnd");
  // Idle for more than 2 s before its ETX: discarded; a fresh frame after it is read.
  EXPECT_TRUE(reader.Feed("~#CalcSt", t).empty());
  EXPECT_TRUE(reader.Feed("op`", t + milliseconds(2100)).empty());
  EXPECT_EQ(reader.counters().idle, 1u);
  EXPECT_TRUE(reader.Feed("~#CalcSt", t + milliseconds(3000)).empty());
  reader.Expire(t + milliseconds(5100));
  EXPECT_EQ(reader.counters().idle, 2u);
  EXPECT_EQ(reader.Feed("~#CalcStop`", t + milliseconds(5200)).size(), 1u);
}

LandmarkMap TwoLandmarks() {
  LandmarkMap map;
  map.reference_id = 2;
  map.landmarks.push_back({});
  map.landmarks.back().id = 2;
  map.landmarks.back().z_m = 2.5;
  map.landmarks.push_back({});
  map.landmarks.back().id = 530;
  map.landmarks.back().x_m = 1.0;
  map.landmarks.back().z_m = 2.6;
  map.landmarks.back().yaw_rad = kPi / 2;
  return map;
}

Eigen::Isometry3d LevelCamera(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

TEST(StarGazerRecords, WorkedByHand) {
  const LandmarkMap map = TwoLandmarks();
  // Sensor at (1, 1), 0.3 m up, facing +y (yaw 90 deg), under landmark 530 (yaw 90 deg):
  // offset (0, 1) in W is (1, 0) in the landmark's frame; theta 0.
  RecordOptions options;
  auto records = MakeRecords(map, LevelCamera(1, 1, 0.3, kPi / 2), {530}, options);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_NEAR(records[0].x_cm, 100.0, 1e-9);
  EXPECT_NEAR(records[0].y_cm, 0.0, 1e-9);
  EXPECT_NEAR(records[0].angle_deg, 0.0, 1e-9);
  EXPECT_NEAR(records[0].z_cm, 230.0, 1e-9);
  // Yaw 120 deg: theta +30 deg, reported -30 with the default sign, +30 with +1.
  records = MakeRecords(map, LevelCamera(1, 1, 0.3, 2 * kPi / 3), {530}, options);
  EXPECT_NEAR(records[0].angle_deg, -30.0, 1e-9);
  options.angle_sign = +1;
  records = MakeRecords(map, LevelCamera(1, 1, 0.3, 2 * kPi / 3), {530}, options);
  EXPECT_NEAR(records[0].angle_deg, 30.0, 1e-9);
  // Near +-180: wrapped into (-180, 180].
  records = MakeRecords(map, LevelCamera(1, 1, 0.3, -kPi / 2), {530}, options);
  EXPECT_NEAR(records[0].angle_deg, 180.0, 1e-9);
  // Both seen: nearest the optical axis first (530 is straight above at x=1).
  options = {};
  records = MakeRecords(map, LevelCamera(0.9, 0, 0.3, 0), {2, 530, 999}, options);
  ASSERT_EQ(records.size(), 2u);  // 999 is not in the map
  EXPECT_EQ(records[0].id, 530);
  EXPECT_EQ(records[1].id, 2);
  EXPECT_NEAR(records[1].x_cm, 90.0, 1e-9);
  // Map mode: both relative to RefID 2 (at the origin, yaw 0).
  options.reference_id = 2;
  records = MakeRecords(map, LevelCamera(0.9, 0, 0.3, 0), {530}, options);
  EXPECT_NEAR(records[0].x_cm, 90.0, 1e-9);
  EXPECT_EQ(records[0].id, 530);
  // HeightFix: Z is the configured height.
  options.fixed_height_cm = 240.0;
  records = MakeRecords(map, LevelCamera(0.9, 0, 0.3, 0), {530}, options);
  EXPECT_DOUBLE_EQ(records[0].z_cm, 240.0);
  // The sensor yaw is that of the camera's +x axis, whatever the tilt.
  Eigen::Isometry3d tilted = LevelCamera(0, 0, 0, 0.4);
  tilted.linear() = tilted.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY());
  EXPECT_NEAR(SensorPoseOf(tilted).yaw_rad, 0.4, 1e-12);
}

TEST(StarGazerRecords, MapBuildingOrderFollowsNearestNeighbours) {
  LandmarkMap map = TwoLandmarks();
  map.landmarks.push_back({});
  map.landmarks.back().id = 77;
  map.landmarks.back().x_m = 0.4;
  EXPECT_EQ(MapBuildingOrder(map, 2), (std::vector<int>{2, 77, 530}));
  EXPECT_EQ(MapBuildingOrder(map, 530), (std::vector<int>{530, 77, 2}));
  EXPECT_EQ(MapBuildingOrder(map, 9999), (std::vector<int>{2, 77, 530}));  // the reference
}

// The emulator with a clock the test moves.
class EmulatorTest : public ::testing::Test {
 protected:
  Clock::time_point t_ = Clock::now();
  std::shared_ptr<const LandmarkMap> map_ = std::make_shared<LandmarkMap>(TwoLandmarks());

  std::unique_ptr<Emulator> Make(EmulatorOptions options = {}) {
    auto e = std::make_unique<Emulator>(options, t_);
    e->SetMap(map_);
    return e;
  }
  SensorFix Fix(bool located = true) {
    SensorFix f;
    f.received = t_;
    f.frame_time_ns = 1;
    f.located = located;
    f.T_world_camera = LevelCamera(1, 1, 0.3, kPi / 2);
    f.landmark_ids = {530};
    return f;
  }
  // Sends `text`, returns what comes out at once.
  std::vector<std::string> Send(Emulator& e, const std::string& text) {
    e.Receive(text, t_);
    return Texts(e.Poll(t_));
  }
  static std::vector<std::string> Texts(const std::vector<Outgoing>& out) {
    std::vector<std::string> texts;
    for (const auto& o : out) texts.push_back(o.bytes);
    return texts;
  }
  // Runs the clock in steps of `step`, offering a fix every step, for `duration`.
  std::vector<std::string> Run(Emulator& e, milliseconds duration, milliseconds step,
                               bool with_fixes = true) {
    std::vector<std::string> all;
    for (auto end = t_ + duration; t_ < end;) {
      t_ += step;
      if (with_fixes) e.Offer(Fix());
      for (auto& s : Texts(e.Poll(t_))) all.push_back(s);
    }
    return all;
  }
  static int Count(const std::vector<std::string>& texts, const std::string& prefix) {
    int n = 0;
    for (const auto& s : texts) n += s.rfind(prefix, 0) == 0;
    return n;
  }
};

TEST_F(EmulatorTest, ResultsAtTheRateFromFixesAndDeadZoneWithout) {
  auto e = Make();
  // 30 Hz camera for 3 s: 10 Hz of results, every one the fix's record.
  const auto out = Run(*e, milliseconds(3000), milliseconds(33));
  EXPECT_NEAR(Count(out, "~^1530|+0.00|+100.00|+0.00|230.00`"), 30, 1);
  EXPECT_EQ(Count(out, "~*DeadZone`"), 0);
  // No fixes: DeadZone at the rate once the last fix is older than 1.5 periods.
  const auto dead = Run(*e, milliseconds(2000), milliseconds(10), false);
  EXPECT_NEAR(Count(dead, "~*DeadZone`"), 20, 2);
  EXPECT_LE(Count(dead, "~^"), 2);
  // A fix that does not locate: DeadZone too.
  e->Offer(Fix(false));
  t_ += milliseconds(100);
  EXPECT_EQ(Texts(e->Poll(t_)), (std::vector<std::string>{"~*DeadZone`"}));
}

TEST_F(EmulatorTest, AcknowledgementsReadsAndWritesByTheTable) {
  auto e = Make();
  EXPECT_EQ(Send(*e, "~#CalcStop`"), (std::vector<std::string>{"~!CalcStop`"}));
  EXPECT_EQ(Send(*e, "~#CalcStop`"), (std::vector<std::string>{"~!CalcStop`"}));  // any number
  EXPECT_EQ(Send(*e, "~@Version`"),
            (std::vector<std::string>{"~!Version`", "~$Version|03.1008.11`"}));
  EXPECT_EQ(Send(*e, "~#MarkHeight|2750`"), (std::vector<std::string>{"~!MarkHeight|2750`"}));
  // Pending until SetEnd: a read answers the committed value.
  EXPECT_EQ(Send(*e, "~@MarkHeight`"),
            (std::vector<std::string>{"~!MarkHeight`", "~$MarkHeight|2400`"}));
  EXPECT_EQ(Send(*e, "~#SetEnd`"), (std::vector<std::string>{"~!SetEnd`"}));
  const auto flash = Run(*e, milliseconds(600), milliseconds(10));
  EXPECT_EQ(flash, (std::vector<std::string>{"~!ParameterUpdate`"}));  // calculation was off
  EXPECT_EQ(Send(*e, "~@MarkHeight`"),
            (std::vector<std::string>{"~!MarkHeight`", "~$MarkHeight|2750`"}));
  // Invalid values: acknowledged, not stored.
  EXPECT_EQ(Send(*e, "~#MarkHeight|12`"), (std::vector<std::string>{"~!MarkHeight|12`"}));
  EXPECT_EQ(Send(*e, "~#MarkMode|Sometimes`"), (std::vector<std::string>{"~!MarkMode|Sometimes`"}));
  EXPECT_EQ(e->counters().invalid_values, 2u);
  // No answer at all: unknown names, a write without a value, a value on a command, a
  // read of a command, a write of Version, another type.
  for (const char* silent : {"~#Explode`", "~@Explode`", "~#MarkHeight`", "~#CalcStop|1`",
                             "~@SetEnd`", "~#Version|9`", "~&CalcStop`", "~@MarkHeight|1`"})
    EXPECT_TRUE(Send(*e, silent).empty()) << silent;
  EXPECT_EQ(e->counters().ignored, 8u);
  EXPECT_EQ(e->TakeLog().size(), 10u);  // each ignored frame and invalid value, named
  // Reset: defaults, ParameterUpdate after the flash delay.
  EXPECT_EQ(Send(*e, "~#Reset`"), (std::vector<std::string>{"~!Reset`"}));
  EXPECT_EQ(Run(*e, milliseconds(600), milliseconds(10)),
            (std::vector<std::string>{"~!ParameterUpdate`"}));
  EXPECT_EQ(e->Committed("MarkHeight"), "2400");
}

TEST_F(EmulatorTest, NoResultBetweenSetEndAndParameterUpdateThenOutputResumes) {
  auto e = Make();
  Run(*e, milliseconds(500), milliseconds(33));
  e->Offer(Fix());
  EXPECT_EQ(Send(*e, "~#SetEnd`"), (std::vector<std::string>{"~!SetEnd`"}));
  std::vector<std::string> during;
  for (int i = 0; i < 49; ++i) {  // 490 ms: inside the 0.5 s flash delay
    t_ += milliseconds(10);
    e->Offer(Fix());
    for (auto& s : Texts(e->Poll(t_))) during.push_back(s);
  }
  EXPECT_TRUE(during.empty());
  const auto after = Run(*e, milliseconds(300), milliseconds(10));
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after.front(), "~!ParameterUpdate`");
  EXPECT_GE(Count(after, "~^1530|"), 2);  // it was running: it resumes
}

TEST_F(EmulatorTest, CalcStopAndStartAndTheFirstFrameWithin200ms) {
  auto e = Make();
  Send(*e, "~#CalcStop`");
  EXPECT_TRUE(Run(*e, milliseconds(1000), milliseconds(33)).empty());
  auto first = Send(*e, "~#CalcStart`");
  EXPECT_EQ(first.front(), "~!CalcStart`");
  for (auto& s : Run(*e, milliseconds(200), milliseconds(33))) first.push_back(s);
  EXPECT_GE(Count(first, "~^1530|"), 1);
  // A fix older than 1.5 periods is never reported, even as the first after a start.
  Send(*e, "~#CalcStop`");
  e->Offer(Fix());
  t_ += milliseconds(500);
  EXPECT_EQ(Send(*e, "~#CalcStart`"), (std::vector<std::string>{"~!CalcStart`"}));
  t_ += milliseconds(60);
  EXPECT_EQ(Texts(e->Poll(t_)), (std::vector<std::string>{"~*DeadZone`"}));
}

TEST_F(EmulatorTest, BaudRateAppliesRightAfterTheSetEndAcknowledgement) {
  auto e = Make();
  Send(*e, "~#BaudRate|38400`");
  e->Receive("~#SetEnd`", t_);
  const auto out = e->Poll(t_);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].bytes, "~!SetEnd`");
  EXPECT_EQ(out[0].baud_after, 38400);
  EXPECT_EQ(e->baud_rate(), 38400);
  Send(*e, "~#BaudRate|9600`");  // not a valid rate: acknowledged, not stored
  e->Receive("~#SetEnd`", t_);
  EXPECT_EQ(e->Poll(t_)[0].baud_after, 0);
}

TEST_F(EmulatorTest, HeightCalcMeasuresIntoMarkHeightAndStops) {
  auto e = Make();
  EXPECT_EQ(Send(*e, "~#HeightCalc`"), (std::vector<std::string>{"~!HeightCalc`"}));
  const auto out = Run(*e, milliseconds(2200), milliseconds(33));
  EXPECT_NEAR(Count(out, "~^Z530|+0.00|+100.00|+0.00|230.00`"), 20, 1);
  EXPECT_EQ(Count(out, "~!ParameterUpdate`"), 1);
  EXPECT_EQ(e->Committed("MarkHeight"), "2300");
  EXPECT_FALSE(e->calculating());
  EXPECT_TRUE(Run(*e, milliseconds(500), milliseconds(33)).empty());
}

TEST_F(EmulatorTest, MapBuildingInTheSingleIdDialect) {
  EmulatorOptions options;
  options.dialect = Dialect::kSingleId;
  auto e = Make(options);
  EXPECT_EQ(Send(*e, "~@Version`"),
            (std::vector<std::string>{"~!Version`", "~$Version|2.1601.08`"}));
  // Alone: relative to the landmark seen, mode I.
  EXPECT_GE(Count(Run(*e, milliseconds(300), milliseconds(33)), "~^I530|+0.00|+100.00|+0.00|"), 2);
  Send(*e, "~#IDNum|2`");
  Send(*e, "~#SetEnd`");
  Run(*e, milliseconds(600), milliseconds(33));
  EXPECT_EQ(Send(*e, "~#MapMode|Start`"), (std::vector<std::string>{"~!MapMode|Start`"}));
  const auto out = Run(*e, milliseconds(1000), milliseconds(33));
  // F frames relative to RefID 2 (origin, yaw 0): the sensor at (1, 1), yaw 90 deg.
  EXPECT_GE(Count(out, "~^F530|-90.00|+100.00|+100.00|230.00`"), 3);
  std::vector<std::string> notes;
  for (const auto& s : out)
    if (s[1] == '*' || s[1] == '!') notes.push_back(s);
  EXPECT_EQ(notes, (std::vector<std::string>{"~*MAPID|2`", "~*MAPID|530`", "~!MapDataSave`",
                                             "~!ParameterUpdate`"}));
  EXPECT_EQ(e->Committed("MarkMode"), "Map");
  // Then I frames, still relative to RefID.
  EXPECT_GE(Count(Run(*e, milliseconds(300), milliseconds(33)), "~^I530|-90.00|+100.00|+100.00|"),
            2);
}

TEST_F(EmulatorTest, StoredParametersSurviveARestart) {
  auto e = Make();
  const auto commits = e->commits();
  Send(*e, "~#MarkHeight|2750`");
  EXPECT_EQ(e->commits(), commits);  // pending: nothing to store yet
  Send(*e, "~#SetEnd`");
  EXPECT_EQ(e->commits(), commits + 1);
  const std::string path = ::testing::TempDir() + "/stargazer_parameters.yaml";
  SaveParameters(path, e->Stored());
  auto restarted = Make();
  const auto loaded = LoadParameters(path);
  EXPECT_EQ(loaded.count("Version"), 0u);  // read only: never stored
  EXPECT_TRUE(restarted->Restore(loaded).empty());
  EXPECT_EQ(restarted->Committed("MarkHeight"), "2750");
  // Invalid or unknown entries keep their defaults, each named.
  const auto refused = restarted->Restore({{"MarkHeight", "12"}, {"Colour", "red"}});
  EXPECT_EQ(refused.size(), 2u);
  EXPECT_EQ(restarted->Committed("MarkHeight"), "2750");
  WriteFileAtomic(path, "format: zenith-stargazer-parameters/1\nparameters: [1, 2]\n");
  EXPECT_THROW(LoadParameters(path), InputError);
  WriteFileAtomic(path, "format: something-else\nparameters: {}\n");
  EXPECT_THROW(LoadParameters(path), InputError);
}

TEST_F(EmulatorTest, OptionsAreChecked) {
  EmulatorOptions options;
  options.flash_delay_s = 2.0;
  EXPECT_THROW(Emulator(options, t_), InputError);
  options = {};
  options.version = "1 2";
  EXPECT_THROW(Emulator(options, t_), InputError);
  options = {};
  options.angle_sign = 0.5;
  EXPECT_THROW(Emulator(options, t_), InputError);
}

}  // namespace
}  // namespace zenith::stargazer
