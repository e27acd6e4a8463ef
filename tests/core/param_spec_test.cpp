// The ParamSpec builders every stage declares its schema with set exactly the fields they name.
#include <gtest/gtest.h>

#include "engine/core/param_spec.hpp"

using namespace dpiflow;

TEST(ParamBuilders, NumberIntegerText) {
  const auto n = param::num("carrier.diameter", "m", "um", 100e-6, 1e-6, std::nullopt, "carrier diameter");
  EXPECT_EQ(n.path, "carrier.diameter");
  EXPECT_EQ(n.type, ParamType::Number);
  EXPECT_EQ(n.unit, "m");
  EXPECT_EQ(n.display_unit, "um");
  EXPECT_EQ(n.default_value, Json(100e-6));
  EXPECT_EQ(n.min, 1e-6);
  EXPECT_FALSE(n.max.has_value());
  EXPECT_TRUE(n.choices.empty());
  EXPECT_EQ(n.doc, "carrier diameter");

  const auto i = param::integer("seed", 1, 0.0, 10.0, "seed");
  EXPECT_EQ(i.type, ParamType::Integer);
  EXPECT_TRUE(i.default_value.is_number_integer());
  EXPECT_EQ(i.min, 0.0);
  EXPECT_EQ(i.max, 10.0);
  EXPECT_TRUE(i.unit.empty());

  const auto t = param::text("loss", "none", {"none", "huber"}, "robust loss");
  EXPECT_EQ(t.type, ParamType::String);
  EXPECT_EQ(t.default_value, Json("none"));
  EXPECT_EQ(t.choices, (std::vector<std::string>{"none", "huber"}));
  EXPECT_FALSE(t.min.has_value());
}

TEST(ParamBuilders, BoolListsObject) {
  const auto b = param::boolean("fail", false, "fail");
  EXPECT_EQ(b.type, ParamType::Bool);
  EXPECT_EQ(b.default_value, Json(false));

  const auto tl = param::text_list("command", nullptr, {}, "argv");
  EXPECT_EQ(tl.type, ParamType::StringList);
  EXPECT_TRUE(tl.default_value.is_null());  // required

  const auto nl = param::number_list("gravity", "m/s^2", "", Json::array({0.0, 0.0, -9.81}), "g");
  EXPECT_EQ(nl.type, ParamType::NumberList);
  EXPECT_EQ(nl.unit, "m/s^2");
  EXPECT_EQ(nl.default_value.size(), 3u);

  const auto o = param::object("walls", Json::array(), "plane walls");
  EXPECT_EQ(o.type, ParamType::Object);
  EXPECT_TRUE(o.default_value.is_array());
}
