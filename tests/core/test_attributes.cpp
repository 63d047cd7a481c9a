#include <gtest/gtest.h>

#include "cloudforge/core/attributes.hpp"

using namespace cloudforge;

TEST(Attributes, AddFindSelectKeepsTypedValues) {
  AttributeMap map;
  Attribute& a = map.add("label", ScalarType::UInt16, 2, 4);
  for (std::size_t i = 0; i < 4; ++i) {
    a.set(i, 0, static_cast<double>(i * 10));
    a.set(i, 1, static_cast<double>(i * 10 + 1));
  }
  ASSERT_TRUE(map.contains("label"));
  EXPECT_EQ(map.find("label")->element_count(), 4u);
  const std::size_t keep[] = {3, 1};
  map.select(keep);
  const Attribute* s = map.find("label");
  ASSERT_EQ(s->element_count(), 2u);
  EXPECT_EQ(s->get(0, 0), 30.0);
  EXPECT_EQ(s->get(0, 1), 31.0);
  EXPECT_EQ(s->get(1, 1), 11.0);
  EXPECT_TRUE(map.remove("label"));
  EXPECT_FALSE(map.contains("label"));
}

TEST(Attributes, StoreSaturatesIntegers) {
  AttributeMap map;
  Attribute& a = map.add("v", ScalarType::UInt8, 1, 3);
  a.set(0, 0, 300.0);
  a.set(1, 0, -5.0);
  a.set(2, 0, 7.6);
  EXPECT_EQ(a.get(0), 255.0);
  EXPECT_EQ(a.get(1), 0.0);
  EXPECT_EQ(a.get(2), 8.0);
}
