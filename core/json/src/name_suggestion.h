// "Did you mean" for misspelt field and enum names: unknown fields are usually typos.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace shearcell::json {

/// Optimal-string-alignment distance (insertions, deletions, substitutions and adjacent
/// transpositions each cost 1), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The known name closest to `given` when it is within edit distance 2, or when `given`
/// is a prefix of it (at least two characters); nullopt when nothing is that close.
std::optional<std::string> suggest_name(std::string_view given, std::span<const std::string> known);

/// "; did you mean 'x'?" or "" when there is no suggestion: appended to error details.
std::string did_you_mean(std::string_view given, std::span<const std::string> known);

}  // namespace shearcell::json
