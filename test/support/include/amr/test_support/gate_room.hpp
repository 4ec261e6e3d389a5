#pragma once
// The small site several multi-process tests share: a 10 m x 3 m room at 5 cm (walls on the
// border cells) as map_server files, and region "gate" across it at x in [4, 6].
#include "amr/test_support/temp_dir.hpp"

namespace amr::test_support {

/// Writes room.pgm, room.yaml (the map) and regions.yaml (region "gate", margin 0.4 m) into
/// `dir`: a traffic.yaml there names them as `map: room.yaml` and `regions: regions.yaml`.
void write_gate_room(const TempDir& dir);

}  // namespace amr::test_support
