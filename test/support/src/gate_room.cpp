#include "amr/test_support/gate_room.hpp"

#include <string>

namespace amr::test_support {

void write_gate_room(const TempDir& dir) {
  constexpr int kWidth = 200;
  constexpr int kHeight = 60;
  std::string pgm = "P5\n" + std::to_string(kWidth);
  pgm.append(" ").append(std::to_string(kHeight)).append("\n255\n");
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool wall = x == 0 || y == 0 || x == kWidth - 1 || y == kHeight - 1;
      pgm.push_back(static_cast<char>(wall ? 0 : 254));
    }
  }
  dir.write("room.pgm", pgm);
  dir.write("room.yaml",
            "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n");
  dir.write("regions.yaml",
            "- {id: gate, polygon: [[4, 0.3], [6, 0.3], [6, 2.7], [4, 2.7]], margin: 0.4}\n");
}

}  // namespace amr::test_support
