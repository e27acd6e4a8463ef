// JsonText: a task's parameters kept as text, whole or as the differences from a shared base text.
#include <gtest/gtest.h>

#include "engine/workflow.hpp"

using namespace dpiflow;

TEST(JsonText, HoldsTheDumpOfAJson) {
  JsonText t;
  EXPECT_TRUE(t.is_null());
  EXPECT_EQ(t.dump(), "null");
  t = Json{{"b", 2}, {"a", {{"x", 1.5}}}};
  EXPECT_EQ(t.text(), R"({"a":{"x":1.5},"b":2})");
  EXPECT_EQ(t["a"]["x"], 1.5);
  EXPECT_TRUE(t.contains("b"));
  EXPECT_FALSE(t.contains("c"));
  const Json j = t;
  EXPECT_EQ(j, (Json{{"a", {{"x", 1.5}}}, {"b", 2}}));
}

TEST(JsonText, DifferencesFromABaseGiveTheExactTextBack) {
  const Json base_doc = {{"carrier", {{"density", 1590}, {"diameter", 1e-4}}},
                         {"name", "a, b"},
                         {"series", {1, 2, 3}},
                         {"velocity", 5.0}};
  auto base = JsonText::make_base(base_doc.dump());
  std::vector<Json> docs = {
      base_doc,
      {{"carrier", {{"density", 1590}, {"diameter", 2.5e-4}}},
       {"name", "a, b"},
       {"series", {1, 2, 3}},
       {"velocity", 17.25}},  // two values differ
      {{"carrier", {{"density", 1}, {"diameter", 1e-4}}},
       {"name", "a, bcd"},
       {"series", {1, 2, 3}},
       {"velocity", 5.0}},                                                     // a string with a comma
      {{"carrier", {{"density", 1590}}}, {"series", {1}}, {"velocity", 5.0}},  // fewer segments
      {{"carrier", {{"density", 1590}, {"diameter", 1e-4}}},
       {"name", "a, b, c"},
       {"series", {1, 2, 3, 4}},
       {"velocity", 5.0},
       {"z", true}},                   // more segments
      {{"x", std::string(300, 'y')}},  // nothing in common
  };
  for (const auto& d : docs) {
    const JsonText t = JsonText::against(base, d.dump());
    EXPECT_EQ(t.text(), d.dump());
    EXPECT_EQ(t.json(), d);
  }
  // A document like the base costs only its differing segments.
  const JsonText similar = JsonText::against(base, docs[1].dump());
  EXPECT_LT(similar.stored_bytes(), docs[1].dump().size() / 2);
  EXPECT_EQ(similar, JsonText(docs[1]));
  EXPECT_FALSE(similar == JsonText(docs[0]));
}
