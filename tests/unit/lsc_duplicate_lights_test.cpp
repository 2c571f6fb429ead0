#include <doctest/doctest.h>

#include <string>

#include "lsc/duplicate_lights.h"
#include "parser/parser.h"

using namespace lsc;

namespace {

DuplicateLights Find(const std::string &world, const std::vector<bool> &candidates = {}) {
  auto scene = ParseString("LookAt 0 0 5 0 0 0 0 1 0\nCamera \"perspective\"\nWorldBegin\n" + world + "WorldEnd\n",
                           "dup.pbrt", ".");
  REQUIRE(scene);
  return FindDuplicateLights(*scene, candidates);
}

}  // namespace

TEST_CASE("lsc duplicate lights: the same emitter up to a power factor, found from the scene text") {
  SUBCASE("identical point lights; parameter order does not matter") {
    DuplicateLights d = Find("LightSource \"point\" \"point from\" [1 2 3] \"rgb I\" [1 0.8 0.6]\n"
                             "LightSource \"point\" \"rgb I\" [1 0.8 0.6] \"point from\" [1 2 3]\n"
                             "LightSource \"point\" \"point from\" [1 2 4] \"rgb I\" [1 0.8 0.6]\n");  // elsewhere
    CHECK(d.duplicates == 1);
    CHECK(d.representative == std::vector<int>{0, 0, 2});
    CHECK(d.factor[1] == doctest::Approx(1));
  }
  SUBCASE("power given as I, as scale, or both: one factor for all channels") {
    DuplicateLights d = Find("LightSource \"spot\" \"point from\" [0 1 0] \"point to\" [0 0 0] \"rgb I\" [1 0.8 0.6]\n"
                             "LightSource \"spot\" \"point from\" [0 1 0] \"point to\" [0 0 0] \"rgb I\" [2 1.6 1.2]\n"
                             "LightSource \"spot\" \"point from\" [0 1 0] \"point to\" [0 0 0] \"rgb I\" [1 0.8 0.6] "
                             "\"rgb scale\" [0.5 0.5 0.5]\n"
                             "LightSource \"spot\" \"point from\" [0 1 0] \"point to\" [0 0 0] \"rgb I\" [1 0.8 0.6] "
                             "\"rgb scale\" [1 2 1]\n");  // another colour: not a duplicate
    CHECK(d.duplicates == 2);
    CHECK(d.representative == std::vector<int>{0, 0, 0, 3});
    CHECK(d.factor[1] == doctest::Approx(2));
    CHECK(d.factor[2] == doctest::Approx(0.5));
  }
  SUBCASE("twins at another power written with six or five significant digits; 1e-3 apart is another colour") {
    DuplicateLights d = Find("LightSource \"point\" \"rgb I\" [3.22805 3.6032 2.72762]\n"
                             "LightSource \"point\" \"rgb I\" [6.4561 7.20641 5.45524]\n"    // x2, %.6g
                             "LightSource \"point\" \"rgb I\" [0.80701 0.9008 0.68191]\n"    // x0.25, %.5g
                             "LightSource \"point\" \"rgb I\" [3.22805 3.6068 2.72762]\n");  // green +1e-3
    CHECK(d.duplicates == 2);
    CHECK(d.representative == std::vector<int>{0, 0, 0, 3});
    CHECK(d.factor[1] == doctest::Approx(2).epsilon(1e-4));
    CHECK(d.factor[2] == doctest::Approx(0.25).epsilon(1e-4));
  }
  SUBCASE("blackbody and transforms: compared as the renderer converts them") {
    DuplicateLights d = Find(
        "AttributeBegin\nTranslate 1 0 0\nLightSource \"point\" \"blackbody I\" [3000 1]\nAttributeEnd\n"
        "AttributeBegin\nTranslate 1 0 0\nLightSource \"point\" \"blackbody I\" [3000 1] \"float scale\" [7]\n"
        "AttributeEnd\n"  // a float "scale" is no spectrum: pbrt-v3 ignores it, but it is compared
        "AttributeBegin\nTranslate 1 0 0\nLightSource \"point\" \"blackbody I\" [3000 4]\nAttributeEnd\n"
        "AttributeBegin\nTranslate 2 0 0\nLightSource \"point\" \"blackbody I\" [3000 1]\nAttributeEnd\n"
        "AttributeBegin\nTranslate 1 0 0\nLightSource \"point\" \"blackbody I\" [5000 1]\nAttributeEnd\n");
    CHECK(d.duplicates == 1);
    CHECK(d.representative == std::vector<int>{0, 1, 0, 3, 4});
    CHECK(d.factor[2] == doctest::Approx(4));
  }
  SUBCASE("other parameters, types and lights that are never merged") {
    DuplicateLights d = Find(
        "LightSource \"spot\" \"point from\" [0 1 0] \"float coneangle\" [20]\n"
        "LightSource \"spot\" \"point from\" [0 1 0] \"float coneangle\" [25]\n"
        "LightSource \"distant\" \"point to\" [0 -1 0] \"rgb L\" [1 1 1]\n"
        "LightSource \"distant\" \"point to\" [0 -1 0] \"rgb L\" [3 3 3]\n"
        "LightSource \"point\" \"string lightgroup\" \"keys\"\n"
        "LightSource \"point\" \"string lightgroup\" \"keys\"\n"
        "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\nAttributeEnd\n"
        "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\nAttributeEnd\n"
        "LightSource \"point\" \"rgb I\" [0 0 0]\n"
        "LightSource \"point\" \"rgb I\" [0 0 0]\n");
    // The distant pair only. Coincident area lights do not add up where
    // their shapes are seen; a named group is the user's to composite; dark
    // lights have no power to compare (the search removes them).
    CHECK(d.duplicates == 1);
    CHECK(d.representative[3] == 2);
    CHECK(d.factor[3] == doctest::Approx(3));
    for (int l : {1, 5, 7, 9}) CHECK(d.representative[size_t(l)] == l);
  }
  SUBCASE("environment maps given twice; a light that is not a candidate is left alone") {
    const std::string world = "LightSource \"infinite\" \"rgb L\" [0.2 0.3 0.4]\n"
                              "LightSource \"infinite\" \"rgb L\" [0.2 0.3 0.4]\n"
                              "LightSource \"infinite\" \"rgb L\" [0.2 0.3 0.4]\n";
    DuplicateLights all = Find(world);
    CHECK(all.duplicates == 2);
    CHECK(all.representative == std::vector<int>{0, 0, 0});
    DuplicateLights some = Find(world, {false, true, true});
    CHECK(some.duplicates == 1);
    CHECK(some.representative == std::vector<int>{0, 1, 1});
  }
}

TEST_CASE("lsc duplicate lights: merged scales keep each class's power on its first light") {
  DuplicateLights d;
  d.representative = {0, 0, 2, 0};
  d.factor = {1, 1, 1, 2};
  d.duplicates = 2;
  // 1 x 1 + 1 x 0.5 + 2 x 0.25 on light 0; light 2 has no twin.
  std::vector<float> merged = MergeDuplicateScales(d, {1.f, 0.5f, 3.f, 0.25f});
  CHECK(merged == std::vector<float>{2.f, 0.f, 3.f, 0.f});
  // A class whose lights are all off stays off.
  merged = MergeDuplicateScales(d, {0.f, 0.f, 1.f, 0.f});
  CHECK(merged == std::vector<float>{0.f, 0.f, 1.f, 0.f});
  // No duplicates: unchanged, bit for bit.
  DuplicateLights none;
  none.representative = {0, 1};
  none.factor = {1, 1};
  CHECK(MergeDuplicateScales(none, {0.3f, 0.7f}) == std::vector<float>{0.3f, 0.7f});
}
