// Radiance of one camera sample, split by light group: a short list of
// (group, Spectrum) pairs. Integrators Add() each contribution with the
// group of the light that emitted it; the film splats every entry into its
// group's buffer. No allocation after the first few samples (the vector
// keeps its capacity across Clear()).
#pragma once
#include <vector>

#include "spectrum/spectrum.h"

namespace lsc {

struct GroupRadiance {
  struct Entry {
    int group;
    Spectrum L;
  };
  std::vector<Entry> entries;

  void Clear() { entries.clear(); }
  void Add(int group, const Spectrum &L) {
    if (L.IsBlack()) return;
    for (auto &e : entries)
      if (e.group == group) {
        e.L += L;
        return;
      }
    entries.push_back({group, L});
  }
  Spectrum Total() const {
    Spectrum s(0.f);
    for (auto &e : entries) s += e.L;
    return s;
  }
  void Scale(float s) {
    for (auto &e : entries) e.L *= s;
  }
};

}  // namespace lsc
