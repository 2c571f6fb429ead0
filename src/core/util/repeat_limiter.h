// Collapses repeated diagnostics: the first few of each message are
// printed, the rest counted and summed up in one line
// ("... and 199,997 more like it"), so that a scene with 200,000 bad
// shapes does not bury everything else in identical lines.
#pragma once
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace lsc {

class RepeatLimiter {
 public:
  static constexpr int kShown = 3;  // occurrences printed in full

  // True when this occurrence of `key` is to be printed.
  bool Admit(const std::string &key) {
    auto [it, fresh] = counts_.try_emplace(key, Count{});
    if (fresh) order_.push_back(key);
    ++it->second.seen;
    return it->second.seen <= kShown;
  }
  // For each key with occurrences not printed and not yet summed up:
  // (key, how many). Marks them summed up.
  std::vector<std::pair<std::string, int64_t>> TakeSuppressed() {
    std::vector<std::pair<std::string, int64_t>> out;
    for (const std::string &k : order_) {
      Count &c = counts_[k];
      const int64_t hidden = c.seen - kShown - c.reported;
      if (hidden > 0) {
        out.emplace_back(k, hidden);
        c.reported += hidden;
      }
    }
    return out;
  }

 private:
  struct Count {
    int64_t seen = 0, reported = 0;
  };
  std::unordered_map<std::string, Count> counts_;
  std::vector<std::string> order_;
};

// 199997 -> "199,997".
inline std::string WithThousands(int64_t n) {
  std::string d = std::to_string(n < 0 ? -n : n), out;
  for (size_t i = 0; i < d.size(); ++i) {
    if (i > 0 && (d.size() - i) % 3 == 0) out += ',';
    out += d[i];
  }
  return n < 0 ? "-" + out : out;
}

}  // namespace lsc
