// Test helper: writes a trajectory of hand-built frames and reports each completed frame
// on stdout ("frame K"), so that a test can kill it at a known point, or check the layout.
//   io_frame_writer_helper OUT.h5 [walls|lees_edwards|periodic] [FRAMES] [DISCS]
// FRAMES = 0 writes until killed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "io_fixtures.h"

int main(int argc, char** argv) {
  using namespace shearcell;
  using namespace shearcell::io::testing;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.h5 [boundary] [frames] [discs]\n", argv[0]);
    return 2;
  }
  const std::string boundary_name = argc > 2 ? argv[2] : "walls";
  const long frames = argc > 3 ? std::atol(argv[3]) : 3;
  const auto n = static_cast<std::size_t>(argc > 4 ? std::atol(argv[4]) : 16);
  const BoundaryType boundary = boundary_name == "walls"          ? BoundaryType::walls
                                : boundary_name == "lees_edwards" ? BoundaryType::lees_edwards
                                                                  : BoundaryType::periodic;
  try {
    io::TrajectoryWriter writer(argv[1],
                                make_header(static_cast<std::int64_t>(n), boundary, all_fields()));
    for (long f = 0; frames == 0 || f < frames; ++f) {
      const DiscState d = make_discs(n, static_cast<int>(f % 1000));
      const CellState c = make_cell(static_cast<int>(f));
      std::vector<ContactForce> contacts(n / 2);
      for (std::size_t k = 0; k < contacts.size(); ++k) {
        contacts[k] = ContactForce{static_cast<std::int32_t>(k),
                                   static_cast<std::int32_t>(k + 1),
                                   1.0 + static_cast<double>(f),
                                   -0.5,
                                   0.25,
                                   1};
      }
      for (int r = 0; r < 3; ++r) writer.write_observables(make_record(3 * f + r));
      writer.write_frame(Frame{f, 100 * f, 0.5 * static_cast<double>(f), d, c, &contacts});
      std::printf("frame %ld\n", f);
      std::fflush(stdout);
      if (frames == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    writer.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
  return 0;
}
