// Numbers and names in the messages of a run (run_messages.h).
#include "engine/sim/run_messages.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace pneumo::sim {
namespace {

// Edit distance between two names (for suggestions).
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closestNames(const std::vector<std::string>& names, const std::string& wanted) {
  std::vector<std::pair<std::size_t, std::string>> ranked;
  for (const std::string& n : names) ranked.push_back({editDistance(n, wanted), n});
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::string out;
  std::size_t limit = std::max<std::size_t>(3, wanted.size() / 2);
  for (std::size_t k = 0; k < ranked.size() && k < 8; ++k) {
    if (ranked[k].first > limit) break;
    out += (out.empty() ? "" : ", ") + ranked[k].second;
  }
  return out;
}

}  // namespace pneumo::sim
