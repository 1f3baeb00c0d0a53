// How fast one core reads memory when a loop walks many arrays at once: the force pass reads
// about 17 (seven disc inputs, four sums, six of the pair list and its springs), and at a
// million discs none of them fits in a cache. Prints GB/s for 2 to 18 arrays of 16 MB each,
// read in step as the pass reads them (docs/performance.md, "the cost at a million discs").
//   memory_streams [--mb M]      (M: megabytes per array, default 16)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
  std::size_t mb = 16;
  if (argc == 3 && std::strcmp(argv[1], "--mb") == 0) {
    mb = std::strtoul(argv[2], nullptr, 10);
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: memory_streams [--mb M]\n");
    return 2;
  }
  if (mb == 0 || mb > 1024) {
    std::fprintf(stderr, "memory_streams: --mb takes 1 to 1024\n");
    return 2;
  }
  constexpr int kMostArrays = 18;
  const std::size_t n = mb * (std::size_t{1} << 20) / sizeof(double);
  std::vector<std::vector<double>> arrays(kMostArrays, std::vector<double>(n, 1.0));
  std::vector<const double*> at(kMostArrays);
  for (int s = 0; s < kMostArrays; ++s)
    at[static_cast<std::size_t>(s)] = arrays[static_cast<std::size_t>(s)].data();
  double checksum[4] = {0, 0, 0, 0};  // four chains of additions: the reads, not the adds, bind
  std::printf("arrays  GB/s (one core, %zu MB each, best of 3)\n", mb);
  for (int streams = 2; streams <= kMostArrays; streams += 4) {
    double best = 0;
    for (int round = 0; round < 3; ++round) {
      const auto start = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < n; ++i) {
        double sum = 0;
        for (int s = 0; s < streams; ++s) sum += at[static_cast<std::size_t>(s)][i];
        checksum[i % 4] += sum;
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double bytes = static_cast<double>(n) * sizeof(double) * streams;
      if (bytes / seconds > best) best = bytes / seconds;
    }
    std::printf("%6d  %5.1f\n", streams, best / 1e9);
  }
  std::printf("(checksum %.0f)\n", checksum[0] + checksum[1] + checksum[2] + checksum[3]);
  return 0;
}
