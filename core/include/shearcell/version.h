#pragma once
// The version of this build ("0.2.0+<git describe>", the root VERSION file and git), compiled into
// one generated file so that a new commit recompiles that file only.

namespace shearcell {
const char* version_string();
}  // namespace shearcell
