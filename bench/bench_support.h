// What the benchmark programs share: loading a scene, preparing its packing once (the
// stages before its shear stage), and medians.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "shearcell/json/scene_codec.h"
#include "shearcell/simulation.h"

namespace shearcell::bench {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    std::exit(2);
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The scene of a file; exits with every error and its pointer when it is invalid.
inline Scene load_scene(const std::string& path, const std::string& text) {
  auto parsed = json::parse_scene(text);
  if (!parsed.scene) {
    for (const auto& e : parsed.errors)
      std::fprintf(stderr, "%s: %s %s\n", path.c_str(), e.pointer.c_str(), e.detail.c_str());
    std::exit(2);
  }
  return *parsed.scene;
}

struct PreparedPacking {
  Snapshot packing;        ///< final state of the preparation
  Stage shear;             ///< the scene's first shear stage
  std::int64_t steps = 0;  ///< steps the preparation took
  double seconds = 0;
};

/// Runs the stages before the scene's first shear stage, without outputs; exits on failure.
inline PreparedPacking prepare_packing(const Scene& scene, const EngineOptions& engine) {
  class KeepLast : public RunObserver {
   public:
    void on_checkpoint(const Snapshot& s) override { last = s; }
    Snapshot last;
  } keep;
  PreparedPacking out;
  Scene prep = scene;
  prep.protocol.clear();
  for (const auto& st : scene.protocol) {
    if (st.kind == StageKind::shear) {
      out.shear = st;
      break;
    }
    prep.protocol.push_back(st);
  }
  prep.output = {};
  CancelToken cancel;
  const auto t0 = std::chrono::steady_clock::now();
  Simulation preparation(prep, engine);
  const RunResult result = preparation.run(keep, cancel);
  if (result.status != RunStatus::succeeded) {
    std::fprintf(stderr, "preparation failed: %s\n",
                 result.failure ? result.failure->message.c_str() : "");
    std::exit(1);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.steps = result.cursor.step;
  out.packing = keep.last;
  return out;
}

/// The flags of a benchmark's command line, each with a value:
///   for (FlagReader f(argc, argv, usage); f.next();)
///     if (f.is("--steps")) o.steps = f.count(); else ... else f.unknown();
/// Every problem (a missing or malformed value, an unknown flag) exits 2 with a message.
class FlagReader {
 public:
  FlagReader(int argc, char** argv, const char* usage) : argc_(argc), argv_(argv), usage_(usage) {}

  bool next() { return ++k_ < argc_; }
  bool is(const char* flag) const { return flag_() == flag; }
  std::string text() {
    if (k_ + 1 >= argc_) fail(flag_() + " needs a value");
    return argv_[++k_];
  }
  /// An integer value in [1, max].
  std::int64_t count(long long max = 1'000'000'000'000LL) {
    const std::string flag = flag_(), value = text();
    char* end = nullptr;
    const long long v = std::strtoll(value.c_str(), &end, 10);
    if (end == value.c_str() || *end != '\0' || v < 1 || v > max)
      fail(flag + " needs an integer in [1, " + std::to_string(max) + "], got '" + value + "'");
    return v;
  }
  /// Threads, repeats, replicas.
  int small_count() { return static_cast<int>(count(4096)); }
  [[noreturn]] void unknown() const { fail("unknown option " + flag_()); }
  [[noreturn]] void fail(const std::string& why) const {
    std::fprintf(stderr, "%s\n%s\n", why.c_str(), usage_);
    std::exit(2);
  }

 private:
  std::string flag_() const { return argv_[k_]; }

  int argc_;
  char** argv_;
  const char* usage_;
  int k_ = 0;
};

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace shearcell::bench
