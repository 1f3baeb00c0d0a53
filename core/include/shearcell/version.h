#pragma once
// The version of this build ("0.1.0+<git describe>"), compiled into one generated file so
// that a new commit recompiles that file only.

namespace shearcell {
const char* version_string();
}  // namespace shearcell
