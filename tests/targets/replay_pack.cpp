// Host tool: packs a simulator replay trace and its scenario's controller configuration
// into the binary replay pack of replay_format.hpp.
//   replay_pack SCENARIO.toml replay.txt out.pack
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lwr/sim/controller_adapter.hpp"
#include "replay_format.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SCENARIO.toml replay.txt out.pack\n", argv[0]);
    return 2;
  }
  try {
    lwr::sim::LoadedScenario sc = lwr::sim::loadFullScenario(argv[1]);
    double config[lwr::targets::kMaxConfigDoubles];
    lwr::targets::ConfigWriter w{config};
    lwr::targets::visitConfig(w, sc.setup.config, sc.setup.trajectory);
    if (w.n > lwr::targets::kMaxConfigDoubles) {
      std::fprintf(stderr, "replay_pack: config larger than kMaxConfigDoubles\n");
      return 1;
    }
    std::ifstream in(argv[2]);
    if (!in) {
      std::fprintf(stderr, "replay_pack: cannot read %s\n", argv[2]);
      return 1;
    }
    std::vector<double> records;
    std::string line;
    std::uint32_t ticks = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const char* p = line.c_str();
      for (int i = 0; i < lwr::targets::kReplayFields; ++i) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);  // %.17g: exact round trip
        if (end == p) {
          std::fprintf(stderr, "replay_pack: %s: line %u has fewer than %d fields\n", argv[2],
                       ticks + 1, lwr::targets::kReplayFields);
          return 1;
        }
        records.push_back(v);
        p = end;
      }
      ++ticks;
    }
    std::FILE* out = std::fopen(argv[3], "wb");
    if (out == nullptr) return 1;
    const std::uint32_t head[4] = {lwr::targets::kReplayMagic, lwr::targets::kReplayVersion,
                                   static_cast<std::uint32_t>(w.n), ticks};
    std::fwrite(head, sizeof head, 1, out);  // x86-64 and both Arm targets are little-endian
    std::fwrite(config, sizeof(double), static_cast<std::size_t>(w.n), out);
    std::fwrite(records.data(), sizeof(double), records.size(), out);
    std::fclose(out);
    std::printf("replay_pack: %u ticks, %d config values -> %s\n", ticks, w.n, argv[3]);
    return ticks > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "replay_pack: %s\n", e.what());
    return 1;
  }
}
