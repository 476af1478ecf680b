// The feature table (phm/feature/features.hpp) and its phm_FeatureSample members (feature_sample.hpp): every
// row reads and writes the member it names, and the default thresholds are the table's.
#include "phm/common/json_io.hpp"
#include "phm/feature/feature_sample.hpp"
#include "phm/prognostics/prognostics_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace phm::feature {
namespace {

// Features with a distinct value in each row's member.
Features distinct() {
  Features f;
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) f.*kFeatureTable[i].member = 1.0 + static_cast<double>(i);
  return f;
}

TEST(FeatureTable, NamesMembersAndKeysAreDistinct) {
  std::set<std::string_view> names, keys;
  for (const FeatureInfo& i : kFeatureTable) {
    names.insert(i.name);
    keys.insert(i.json_key);
  }
  EXPECT_EQ(names.size(), kFeatureTable.size());
  EXPECT_EQ(keys.size(), kFeatureTable.size());
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) {
    for (std::size_t k = i + 1; k < kFeatureTable.size(); ++k)
      EXPECT_NE(kFeatureTable[i].member, kFeatureTable[k].member);
  }
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) EXPECT_EQ(kFeatureNames[i], kFeatureTable[i].name);
}

TEST(FeatureTable, EachNameReadsItsMember) {
  const Features f = distinct();
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) {
    EXPECT_EQ(feature_value(f, kFeatureTable[i].name), 1.0 + static_cast<double>(i)) << kFeatureTable[i].name;
    EXPECT_EQ(feature_info(kFeatureTable[i].name), &kFeatureTable[i]);
  }
  EXPECT_EQ(feature_value(f, "f4"), std::nullopt);
  EXPECT_FALSE(check_feature_name("fv"));
  EXPECT_TRUE(check_feature_name("f4"));
}

// The sample's members are those the IDL names json_key: checked against the IDL's own JSON form.
TEST(FeatureSample, MembersAreTheTablesJsonKeys) {
  phm_FeatureSample s{};
  set_features(s, distinct());
  const nlohmann::json j = json_io::to_json(s);
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) {
    const FeatureInfo& row = kFeatureTable[i];
    ASSERT_TRUE(j.contains(std::string(row.json_key))) << row.json_key;
    EXPECT_EQ(j.at(std::string(row.json_key)).get<double>(), 1.0 + static_cast<double>(i)) << row.name;
    EXPECT_EQ(sample_feature(s, row.name), 1.0 + static_cast<double>(i)) << row.name;
  }
  EXPECT_EQ(sample_feature(s, "f4"), std::nullopt);
}

// phm-prognostics takes its default failure threshold from the table; a feature without one needs the key.
TEST(FeatureTable, ThePrognosisDefaultThresholdIsTheTables) {
  for (const FeatureInfo& row : kFeatureTable) {
    const nlohmann::json config{{"feature", std::string(row.name)}};
    prognostics::PrognosticsConfig c;
    service::Parameters p("phm-prognostics");
    c.declare(p);
    p.apply(config);
    if (std::isnan(row.failure_threshold)) {
      EXPECT_THROW(c.finish(p), service::ConfigError) << row.name;
    } else {
      c.finish(p);
      EXPECT_EQ(c.prognoser.hazard.lower, row.failure_threshold) << row.name;
      EXPECT_EQ(c.prognoser.hazard.upper, row.failure_threshold) << row.name;
    }
  }
}

}  // namespace
}  // namespace phm::feature
