#!/usr/bin/env bash
# Builds the message-handler fuzz target with clang (libFuzzer + ASan + UBSan) from the module
# sources (core, config, traffic, the comm converters, the traffic server node) and the wire
# types generated here by fastddsgen, then fuzzes for SECONDS (default 20).
# Usage: run_fuzz.sh SOURCE_DIR OUT_DIR [SECONDS]
set -euo pipefail
src="$1"
out="$2"
seconds="${3:-20}"
cxx="${AMR_FUZZ_CXX:-clang++}"
command -v "$cxx" >/dev/null ||
  { echo "fuzz: FAILED: $cxx not found (scripts/setup installs clang and libclang-rt-14-dev)" >&2; exit 1; }
command -v fastddsgen >/dev/null ||
  { echo "fuzz: FAILED: fastddsgen not found (scripts/setup installs it)" >&2; exit 1; }
mkdir -p "$out/corpus" "$out/gen/amr/msg" "$out/obj"
# The wire types, generated as the comm module's build does (never committed).
if [[ ! -f "$out/gen/amr/msg/amr_msgs.cxx" || "$src/comm/idl/amr_msgs.idl" -nt "$out/gen/amr/msg/amr_msgs.cxx" ]]; then
  fastddsgen -replace -d "$out/gen/amr/msg" "$src/comm/idl/amr_msgs.idl" >/dev/null
fi
bin="$out/fuzz_message_handlers"
mapfile -t sources < <(ls "$src"/core/src/*.cpp "$src"/config/src/*.cpp "$src"/traffic/src/*.cpp)
sources+=("$src/comm/src/converters.cpp" "$src/comm/src/topics.cpp" "$src/comm/src/wire_health.cpp"
          "$src/tools/amr-traffic-server/server_node.cpp" "$src/tools/amr-traffic-server/ticket_log.cpp"
          "$out/gen/amr/msg/amr_msgs.cxx"
          "$src/test/fuzz/comm_traffic/fuzz_message_handlers.cpp")
launcher=()
command -v ccache >/dev/null && launcher=(ccache)
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$src/core/include" -I"$src/config/include" -I"$src/config/src" -I"$src/traffic/include"
       -I"$src/comm/include" -I"$src/tools/amr-traffic-server" -isystem "$out/gen")
echo "fuzz: compiling ${#sources[@]} sources with $cxx -fsanitize=fuzzer,address,undefined"
objects=()
for s in "${sources[@]}"; do
  rel="${s#"$src"/}"
  rel="${rel#"$out"/}"
  o="$out/obj/$(echo "$rel" | tr / _).o"
  "${launcher[@]}" "$cxx" "${flags[@]}" -c "$s" -o "$o"
  objects+=("$o")
done
"$cxx" -fsanitize=fuzzer,address,undefined "${objects[@]}" -o "$bin" -lfastcdr -lyaml-cpp -lpthread
# Seeds: a few byte strings that decode into tickets, poses and grids.
printf '\x00\x00\x01\x00\x02\x00\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00' >"$out/corpus/ticket"
printf '\x03\x07\x01\x05\x05\x05\x05\x05\x05\x05\x05\x05\x05\x05\x05\x05\x05' >"$out/corpus/pose"
printf '\x07\x01\x02\x10\x10\x03\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00' >"$out/corpus/grid"
echo "fuzz: running for ${seconds} s"
set +e
"$bin" -max_total_time="$seconds" -seed=1 -rss_limit_mb=2048 -print_final_stats=1 "$out/corpus" >"$out/fuzz.log" 2>&1
rc=$?
set -e
tail -n 25 "$out/fuzz.log"
exit $rc
