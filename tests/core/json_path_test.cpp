// json_at / number_at: dotted paths over nested and flat keys.
#include <gtest/gtest.h>

#include "engine/core/json_path.hpp"

using namespace dpiflow;

TEST(JsonPath, NestedFlatAndMixed) {
  const Json doc = Json::parse(R"({"carrier": {"diameter": 1e-4, "material": "lactose", "shape": {"a.b": 3}},
                                   "drug.diameter": 2e-6, "velocity": 15, "x": {"y": 1}})");
  ASSERT_NE(json_at(doc, "carrier.diameter"), nullptr);
  EXPECT_EQ(json_at(doc, "carrier.diameter")->get<double>(), 1e-4);
  EXPECT_EQ(json_at(doc, "carrier.material")->get<std::string>(), "lactose");
  EXPECT_EQ(json_at(doc, "drug.diameter")->get<double>(), 2e-6);  // a flat key
  EXPECT_EQ(json_at(doc, "carrier.shape.a.b")->get<int>(), 3);    // a flat key one level down
  EXPECT_EQ(json_at(doc, "velocity")->get<int>(), 15);
  EXPECT_TRUE(json_at(doc, "carrier")->is_object());
  EXPECT_EQ(json_at(doc, "carrier.density"), nullptr);
  EXPECT_EQ(json_at(doc, "wall.diameter"), nullptr);
  EXPECT_EQ(json_at(doc, "velocity.x"), nullptr);  // below a number
  EXPECT_EQ(json_at(doc, "x.y.z"), nullptr);
  EXPECT_EQ(json_at(doc, ""), nullptr);
  EXPECT_EQ(json_at(Json::array({1, 2}), "0"), nullptr);
  EXPECT_EQ(json_at(Json(), "a"), nullptr);
}

TEST(JsonPath, FlatKeyWinsOverNested) {
  const Json doc = Json::parse(R"({"a": {"b": 1}, "a.b": 2})");
  EXPECT_EQ(json_at(doc, "a.b")->get<int>(), 2);
}

TEST(JsonPath, NumberAt) {
  const Json doc = Json::parse(R"({"a": {"n": 2.5, "s": "2.5", "t": true, "z": null}, "i": 7})");
  EXPECT_EQ(number_at(doc, "a.n"), 2.5);
  EXPECT_EQ(number_at(doc, "i"), 7.0);
  EXPECT_EQ(number_at(doc, "a.s"), std::nullopt);  // text is not a number
  EXPECT_EQ(number_at(doc, "a.t"), std::nullopt);  // nor is a boolean
  EXPECT_EQ(number_at(doc, "a.z"), std::nullopt);
  EXPECT_EQ(number_at(doc, "a.missing"), std::nullopt);
  EXPECT_EQ(number_at(doc, "a.n", -1.0), 2.5);
  EXPECT_EQ(number_at(doc, "a.s", -1.0), -1.0);
  EXPECT_EQ(number_at(doc, "nope.nope", 4.0), 4.0);
}
