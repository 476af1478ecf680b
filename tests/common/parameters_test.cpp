// Declared parameters (common/include/phm/common/parameters.hpp): the file and the command line through one
// typed read, unknown keys refused with the nearest known one, the key table.
#include "phm/common/parameters.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace phm::service {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;

struct Sample {
  std::string feature = "fv";
  int32_t max_queued = 1024;
  std::size_t batch = 32;
  uint64_t seed = 1;
  double period_s = 1.0;
  bool once = false;
  std::vector<std::string> actuators{"ema_l1", "ema_l2"};
  std::string mode = "paper";
  json detector = json::object();

  void declare(Parameters& p) {
    p.add("feature", feature, "the feature");
    p.add("max_queued_samples", max_queued, "queue bound").range(0, 1 << 20);
    p.add("batch", batch, "batch").range(1, 1024);
    p.add("seed", seed, "seed");
    p.add("period_s", period_s, "period").range(0.05, 60.0).flag("--period");
    p.add("once", once, "once");
    p.add("actuators", actuators, "two ids").values(2);
    p.add("model", mode, "model").choices({"paper", "exposure"});
    p.add_object("detector",
                 [this](const json& j) -> std::string {
                   if (j.contains("kind") && j.at("kind") != "data" && j.at("kind") != "pf")
                     return "kind must be data or pf";
                   detector = j;
                   return "";
                 },
                 "the detector", {"kind", "window_size"});
    p.alias("--detector", "detector.kind", "the detector's kind");
  }
};

// Declares Sample, parses `args` as a command line and applies `file`.
struct Harness {
  Sample s;
  Parameters p{"phm-sample"};
  CLI::App app{"sample"};
  explicit Harness(std::vector<std::string> args = {}) {
    s.declare(p);
    p.add_to(app);
    std::vector<const char*> argv{"phm-sample"};
    for (const auto& a : args) argv.push_back(a.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  }
  std::string error_of(const json& file) {
    try {
      p.apply(file);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
};

TEST(Parameters, DefaultsStandWhenNothingIsGiven) {
  Harness h;
  h.p.apply(json::object());
  EXPECT_EQ(h.s.feature, "fv");
  EXPECT_EQ(h.s.max_queued, 1024);
  EXPECT_FALSE(h.s.once);
  EXPECT_FALSE(h.p.given("feature"));
}

TEST(Parameters, TheFileSetsItsKeys) {
  Harness h;
  h.p.apply(json::parse(R"({"feature": "f2", "max_queued_samples": 5, "period_s": 0.5, "once": true,
                            "actuators": ["a", "b"], "model": "exposure", "detector": {"kind": "pf"}})"));
  EXPECT_EQ(h.s.feature, "f2");
  EXPECT_EQ(h.s.max_queued, 5);
  EXPECT_DOUBLE_EQ(h.s.period_s, 0.5);
  EXPECT_TRUE(h.s.once);
  EXPECT_EQ(h.s.actuators, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(h.s.mode, "exposure");
  EXPECT_EQ(h.s.detector.at("kind"), "pf");
  EXPECT_TRUE(h.p.given("feature"));
  EXPECT_FALSE(h.p.given("batch"));
}

// The issue's new user: two typos, each named with the key meant, and nothing read.
TEST(Parameters, UnknownKeysAreRefusedWithTheNearestKnownOne) {
  Harness h;
  const std::string err = h.error_of(
      json::parse(R"({"feature": "f2", "max_queued_sampels": 5, "detectr": {"kind": "pf"}})"));
  EXPECT_THAT(err, HasSubstr("'max_queued_sampels' (did you mean 'max_queued_samples'?)"));
  EXPECT_THAT(err, HasSubstr("'detectr' (did you mean 'detector'?)"));
  EXPECT_THAT(err, HasSubstr("phm-sample --config-keys"));
  EXPECT_EQ(h.s.feature, "fv") << "nothing is read from a file with an unknown key";
}

TEST(Parameters, AKeyFarFromEveryKnownOneGetsNoSuggestion) {
  Harness h;
  const std::string err = h.error_of(json::parse(R"({"completely_different": 1})"));
  EXPECT_THAT(err, HasSubstr("unknown configuration key 'completely_different'"));
  EXPECT_THAT(err, ::testing::Not(HasSubstr("did you mean")));
}

TEST(Parameters, AnObjectsUnknownMemberIsNamedWithItsNearest) {
  Harness h;
  EXPECT_THAT(h.error_of(json::parse(R"({"detector": {"kindd": "pf"}})")),
              HasSubstr("'detector.kindd' (did you mean 'detector.kind'?)"));
}

TEST(Parameters, TypesAreStrict) {
  EXPECT_THAT(Harness().error_of(json::parse(R"({"batch": 1.5})")), HasSubstr("'batch' must be an integer"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"batch": -3})")), HasSubstr("'batch' must not be negative"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"period_s": "1"})")), HasSubstr("'period_s' must be a number"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"once": 1})")), HasSubstr("'once' must be true or false"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"actuators": ["a", 2]})")), HasSubstr("must be a list of strings"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"max_queued_samples": 3000000000})")), HasSubstr("is too large"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"detector": 3})")), HasSubstr("'detector' must be an object"));
  EXPECT_THAT(Harness().error_of(json::parse(R"([1, 2])")), HasSubstr("must be a JSON object"));
}

TEST(Parameters, RangesChoicesAndTheObjectsReaderAreChecked) {
  EXPECT_THAT(Harness().error_of(json::parse(R"({"batch": 0})")), HasSubstr("'batch' must be in 1 … 1024, not 0"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"period_s": 61})")), HasSubstr("'period_s' must be in"));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"model": "paperr"})")),
              HasSubstr("'model' must be one of `paper`, `exposure`, not \"paperr\""));
  EXPECT_THAT(Harness().error_of(json::parse(R"({"detector": {"kind": "x"}})")),
              HasSubstr("'detector': kind must be data or pf"));
}

// Precedence: default, then the file, then the flags, then --set; all through the same read and check.
TEST(Parameters, TheCommandLineOverridesTheFile) {
  Harness h({"--feature", "f1", "--max-queued-samples", "7", "--period", "2.5", "--once", "--actuators", "x", "y",
             "--set", "batch=9", "--set", "model=exposure"});
  h.p.apply(json::parse(R"({"feature": "f2", "max_queued_samples": 5, "batch": 3})"));
  EXPECT_EQ(h.s.feature, "f1");
  EXPECT_EQ(h.s.max_queued, 7);
  EXPECT_DOUBLE_EQ(h.s.period_s, 2.5);
  EXPECT_TRUE(h.s.once);
  EXPECT_EQ(h.s.actuators, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(h.s.batch, 9u);
  EXPECT_EQ(h.s.mode, "exposure");
  EXPECT_TRUE(h.p.given("batch"));
}

// An installed file must be valid on its own: a bad value in it is refused also where a flag overrides it,
// and named with the file.
TEST(Parameters, TheFileIsCheckedOnItsOwnBeforeTheCommandLine) {
  Harness h({"--batch", "4"});
  std::string err;
  try {
    h.p.apply(json::parse(R"({"batch": 0})"), "sample.json");
  } catch (const ConfigError& e) {
    err = e.what();
  }
  EXPECT_THAT(err, HasSubstr("sample.json: configuration key 'batch' must be in 1 … 1024, not 0"));
  Harness g({"--batch", "0"});
  try {
    g.p.apply(json::parse(R"({"batch": 4})"), "sample.json");
    ADD_FAILURE() << "a bad command-line value was taken";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("configuration key 'batch' must be in")) << "not the file's fault";
  }
}

TEST(Parameters, SetWinsOverAFlagOfTheSameKey) {
  Harness h({"--feature", "f1", "--set", "feature=f3"});
  h.p.apply(json::object());
  EXPECT_EQ(h.s.feature, "f3");
}

TEST(Parameters, SetAndAliasesReachIntoAnObjectKeepingTheFilesOtherMembers) {
  Harness h({"--detector", "pf"});
  h.p.apply(json::parse(R"({"detector": {"kind": "data", "window_size": 10}})"));
  EXPECT_EQ(h.s.detector, json::parse(R"({"kind": "pf", "window_size": 10})"));
  Harness g({"--set", "detector.window_size=20"});
  g.p.apply(json::object());
  EXPECT_EQ(g.s.detector, json::parse(R"({"window_size": 20})"));
}

TEST(Parameters, CommandLineValuesAreCheckedAsTheFilesAre) {
  EXPECT_THAT(Harness({"--batch", "abc"}).error_of(json::object()), HasSubstr("'batch' must be an integer"));
  EXPECT_THAT(Harness({"--batch", "5000"}).error_of(json::object()), HasSubstr("'batch' must be in 1 … 1024"));
  EXPECT_THAT(Harness({"--set", "bacth=3"}).error_of(json::object()),
              HasSubstr("unknown command-line key 'bacth' (did you mean 'batch'?)"));
  EXPECT_THAT(Harness({"--set", "batch"}).error_of(json::object()), HasSubstr("--set takes KEY=VALUE"));
  EXPECT_THAT(Harness({"--set", "feature.x=1"}).error_of(json::object()), HasSubstr("'feature' is not an object"));
}

TEST(Parameters, AStringKeyTakesItsCommandLineTextVerbatim) {
  Harness h({"--set", "feature=123"});
  h.p.apply(json::object());
  EXPECT_EQ(h.s.feature, "123");
}

TEST(Parameters, AListFlagTakesItsDeclaredNumberOfValues) {
  Sample s;
  Parameters p("phm-sample");
  CLI::App app;
  s.declare(p);
  p.add_to(app);
  const char* argv[] = {"phm-sample", "--actuators", "only_one"};
  EXPECT_THROW(app.parse(3, argv), CLI::ParseError);
}

TEST(Parameters, TheKeyTableHasARowPerDeclarationAndAlias) {
  Harness h;
  const std::string t = h.p.key_table();
  EXPECT_THAT(t, HasSubstr("| key | flag | type | default | allowed | meaning |"));
  EXPECT_THAT(t, HasSubstr("| `batch` | `--batch` | integer | `32` | 1 … 1024 | batch |"));
  EXPECT_THAT(t, HasSubstr("| `period_s` | `--period` | number | `1.0` | 0.05 … 60.0 | period |"));
  EXPECT_THAT(t, HasSubstr("| `model` | `--model` | string | `\"paper\"` | `paper`, `exposure` | model |"));
  EXPECT_THAT(t, HasSubstr("| `detector` |  | object | `{}` |  | the detector |"));
  EXPECT_THAT(t, HasSubstr("| `detector.kind` | `--detector` |"));
  EXPECT_EQ(h.p.infos().size(), 10u);
}

TEST(Parameters, ADeclarationTwiceIsAProgrammingError) {
  Parameters p("phm-sample");
  int32_t a = 0, b = 0;
  p.add("a", a, "a");
  EXPECT_THROW(p.add("a", b, "again"), std::logic_error);
}

TEST(NearestKey, FindsTyposNotStrangers) {
  const std::vector<std::string> known{"max_queued_samples", "max_uncommitted", "feature", "state_dir"};
  EXPECT_EQ(nearest_key("max_queued_sampels", known), "max_queued_samples");  // a transposition
  EXPECT_EQ(nearest_key("featur", known), "feature");
  EXPECT_EQ(nearest_key("statedir", known), "state_dir");
  EXPECT_EQ(nearest_key("zzz", known), std::nullopt);
}

}  // namespace
}  // namespace phm::service
