#include "name_suggestion.h"

#include <algorithm>
#include <cctype>
#include <vector>

namespace shearcell::json {
namespace {

char lower(char c) {
  return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
}

bool starts_with_ignoring_case(std::string_view text, std::string_view prefix) {
  if (prefix.size() > text.size()) return false;
  for (std::size_t k = 0; k < prefix.size(); ++k) {
    if (lower(text[k]) != lower(prefix[k])) return false;
  }
  return true;
}

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rolling rows are enough for the transposition term.
  const std::size_t n = b.size();
  std::vector<std::size_t> before(n + 1), previous(n + 1), current(n + 1);
  for (std::size_t j = 0; j <= n; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= n; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1])) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[n];
}

std::optional<std::string> suggest_name(std::string_view given,
                                        std::span<const std::string> known) {
  constexpr std::size_t max_distance = 2;
  std::optional<std::string> best;
  std::size_t best_distance = max_distance + 1;
  for (const std::string& name : known) {
    const std::size_t distance = edit_distance(given, name);
    // A distance of 2 between two-letter names ("dt" vs "id") says nothing.
    if (distance < best_distance && distance < std::max<std::size_t>(given.size(), 2)) {
      best = name;
      best_distance = distance;
    }
  }
  if (best) return best;
  if (given.size() >= 2) {
    for (const std::string& name : known) {
      if (starts_with_ignoring_case(name, given)) return name;
    }
  }
  return std::nullopt;
}

std::string did_you_mean(std::string_view given, std::span<const std::string> known) {
  const auto suggestion = suggest_name(given, known);
  return suggestion ? "; did you mean '" + *suggestion + "'?" : std::string{};
}

}  // namespace shearcell::json
