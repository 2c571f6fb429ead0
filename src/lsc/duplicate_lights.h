// DuplicateLights: lights that are the same emitter up to a power factor,
// so that one of them at the others' summed power gives the same image in
// expectation (exactly, not within noise): two point lights at one place,
// two identical spots, one environment map given twice.
//
// The statistical search cannot see this. Each light's buffer carries its
// own light-selection noise, so the change of "a at 2, a' at 0" is the
// difference of two independent noisy images, about the size of the bounds
// at a few hundred samples per pixel (the truth suite's twins kept all 12
// lights). Known from the scene text, the merge costs no samples and
// changes nothing but the light count.
//
// Two lights are duplicates when they have the same type, transform (start
// and end, times included), outside medium and parameters, except their
// power: the spectrum "I" (point, spot, goniometric, projection) or "L"
// (distant, infinite) times the spectrum "scale", as RGB by the renderer's
// own conversion, which may differ by one positive factor for all three
// channels (the renderer is RGB, so the light's image scales by it
// exactly), to the rounding of scene text with five significant digits
// (1e-4 relative: duplicate_lights.cpp). A parameter written out at its default value differs from one
// left out: such twins are missed, never merged wrongly.
//
// Area lights are not merged. Two coincident emitting shapes do not add up
// where the shapes are seen: a ray hits one of the two, so the camera and
// BSDF-sampled rays see one light's radiance while both illuminate the
// scene, and no single light reproduces that. Lights with a "string
// lightgroup" are not merged either: the user composites that group.
#pragma once
#include <vector>

#include "parser/scene_description.h"

namespace lsc {

struct DuplicateLights {
  // Per SceneDescription light: the first light of its class (itself when
  // it has no duplicate) and its power as a multiple of that light's.
  std::vector<int> representative;
  std::vector<double> factor;
  int duplicates = 0;  // lights that are some earlier light's duplicate
};

// `candidates[l]`: whether light l may be merged at all (e.g. the cleaner's
// editable lights alone in their groups); empty = every light.
DuplicateLights FindDuplicateLights(const SceneDescription &scene, const std::vector<bool> &candidates = {});

// The same image with the fewest lights: each class's scales (per light)
// moved onto its representative, weighted by power (s_rep = sum of
// factor x s over the class), the others 0.
std::vector<float> MergeDuplicateScales(const DuplicateLights &d, const std::vector<float> &lightScales);

}  // namespace lsc
