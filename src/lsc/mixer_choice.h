// The light mixer's choice file (the page's "Save"), and what it means for
// the scene and for the image:
//
//   {"format": "lsc-mixer-choice-1", "scene": "demo.pbrt", "width": 320, "height": 240,
//    "groups": [{"name": "key", "gain": 1.5},
//               {"name": "fill", "gain": 0.8, "kelvin": 3200, "tint": [1, 0.52, 0.21]},
//               {"name": "rim", "gain": 1, "tint": [0.9, 0.95, 1]},
//               {"name": "light7_demo_L40", "gain": 0, "on": false}]}
//
// gain >= 0 (0 removes the group's lights, as the LSC does); tint is linear
// RGB >= 0 multiplying the lights' spectra; with "kelvin" the tint is
// BlackbodyNormalized(kelvin) (pbrt-v3's "blackbody" [K 1] through the
// renderer's RGB conversion) and "tint" is informational. "on" and "solo"
// are the page's switches, already folded into "gain". Groups not listed
// keep gain 1 and no tint. A group's RGB scale is gain * tint, in float.
#pragma once
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "lsc/scene_rewriter.h"
#include "spectrum/spectrum.h"

namespace lsc {

struct MixerGroupChoice {
  std::string name;
  float gain = 1.f;
  Spectrum tint{1.f};
  float kelvin = 0.f;  // > 0: tint = BlackbodyNormalized(kelvin)
  int line = 0, column = 0;
  Spectrum Scale() const { return tint * gain; }
};

struct MixerChoice {
  std::string path;   // where it was read from (for messages)
  std::string scene;  // informational
  int width = 0, height = 0;  // 0 when absent
  std::vector<MixerGroupChoice> groups;
};

// Parses a choice file's text. Throws LscError "<name>:line:col: error: ...".
MixerChoice ParseMixerChoice(const std::string &text, const std::string &name);
MixerChoice ReadMixerChoice(const std::string &path);

// One RGB scale per buffer group (index order). Throws LscError naming the
// choice's file:line:col for a group the buffers do not have.
std::vector<Spectrum> ChoiceGroupScales(const MixerChoice &choice, const std::vector<LightGroup> &groups);
// One LightChange per scene light from the groups' scales (groupLights as
// CheckBuffersMatchScene returns them).
std::vector<LightChange> ChoiceLightChanges(const MixerChoice &choice, const std::vector<LightGroup> &groups,
                                            const std::vector<std::vector<int>> &groupLights, size_t numLights);

// sum_g scale_g * group_g (normalised RGB, width*height*3) in float, groups
// in index order; half = -1 merges the halves.
std::vector<float> RecompositeRgb(const LightGroupImage &buffers, const std::vector<Spectrum> &scales, int half = -1);

}  // namespace lsc
