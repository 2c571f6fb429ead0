#include "parser/scene_hash.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace lsc {
namespace {

// FNV-1a, 64 bits, over a self-delimiting byte stream (every string and
// list is preceded by its length, so concatenations cannot collide).
class Hasher {
 public:
  void Bytes(const void *data, size_t n) {
    const auto *p = static_cast<const unsigned char *>(data);
    for (size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  void U64(uint64_t v) { Bytes(&v, sizeof v); }
  void Str(const std::string &s) {
    U64(s.size());
    Bytes(s.data(), s.size());
  }
  void Doubles(const std::vector<double> &v) {
    U64(v.size());
    for (double d : v) {
      if (d == 0) d = 0;  // -0 and 0 say the same
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      U64(bits);
    }
  }
  uint64_t Value() const { return h_; }

 private:
  uint64_t h_ = 0xcbf29ce484222325ULL;
};

void HashParams(const ParamSet &params, Hasher *h) {
  std::vector<const Param *> sorted;
  for (const Param &p : params.Items()) sorted.push_back(&p);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Param *a, const Param *b) {
    return a->name != b->name ? a->name < b->name : a->type < b->type;
  });
  h->U64(sorted.size());
  for (const Param *p : sorted) {
    h->Str(p->name);
    h->U64(uint64_t(p->type));
    h->Doubles(p->numbers);
    h->U64(p->strings.size());
    for (const std::string &s : p->strings) h->Str(s);
    h->U64(p->bools.size());
    for (bool b : p->bools) h->U64(b ? 1 : 0);
  }
}

}  // namespace

uint64_t SceneHash(const SceneDescription &scene) {
  Hasher h;
  h.Str("lsc-scene-1");
  for (const Directive &d : scene.directives) {
    if (d.kind == DirectiveKind::Include) continue;
    h.U64(uint64_t(d.kind));
    h.Doubles(d.numbers);
    h.U64(d.strings.size());
    for (const std::string &s : d.strings) h.Str(s);
    HashParams(d.params, &h);
  }
  return h.Value();
}

std::string SceneHashString(const SceneDescription &scene) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(SceneHash(scene)));
  return buf;
}

}  // namespace lsc
