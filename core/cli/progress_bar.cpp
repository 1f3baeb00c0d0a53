#include "progress_bar.h"

#include <algorithm>
#include <cmath>

namespace shearcell::cli {
namespace {

constexpr double kTtyInterval = 0.25;   // at most 4 redraws a second
constexpr double kPlainInterval = 5.0;  // a line every ~5 s in logs

std::string rate_text(double steps_per_second) {
  char buf[32];
  if (steps_per_second >= 1e4) {
    std::snprintf(buf, sizeof buf, "%.1fk steps/s", steps_per_second / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f steps/s", steps_per_second);
  }
  return buf;
}

}  // namespace

ProgressBar::ProgressBar(std::FILE* out, bool tty) : out_(out), tty_(tty) {}

std::string ProgressBar::format_duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  const auto t = static_cast<long long>(std::llround(s));
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
  } else if (t >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", t);
  }
  return buf;
}

std::string ProgressBar::bar_line(const Progress& p) const {
  constexpr int width = 24;
  const double f = std::clamp(p.fraction, 0.0, 1.0);
  const int filled = static_cast<int>(f * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\r%s %d/%d [%s] %3.0f%%  step %lld  strain %.4f/%.4g  %s  ETA %s\x1b[K",
                p.stage.c_str(), p.stage_index + 1, p.stage_count, bar.c_str(), 100 * f,
                static_cast<long long>(p.step), p.strain, p.target_strain,
                rate_text(p.steps_per_second).c_str(), format_duration(p.eta_s).c_str());
  return buf;
}

std::string ProgressBar::plain_line(const Progress& p) const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "progress: stage %d/%d %s, step %lld of ~%lld (%.0f%%), strain %.4f, %s, "
                "elapsed %s, ETA %s\n",
                p.stage_index + 1, p.stage_count, p.stage.c_str(), static_cast<long long>(p.step),
                static_cast<long long>(p.total_steps), 100 * std::clamp(p.fraction, 0.0, 1.0),
                p.strain, rate_text(p.steps_per_second).c_str(),
                format_duration(p.wall_elapsed_s).c_str(), format_duration(p.eta_s).c_str());
  return buf;
}

void ProgressBar::update(const Progress& p) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (!first_ && since < (tty_ ? kTtyInterval : kPlainInterval)) return;
  first_ = false;
  last_ = now;
  const std::string line = tty_ ? bar_line(p) : plain_line(p);
  std::fputs(line.c_str(), out_);
  std::fflush(out_);
  drawn_ = tty_;
}

void ProgressBar::finish() {
  if (drawn_) std::fputs("\n", out_);
  drawn_ = false;
  std::fflush(out_);
}

}  // namespace shearcell::cli
