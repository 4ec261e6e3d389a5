#!/usr/bin/env bash
# Builds the raw-payload fuzz target with clang (libFuzzer + ASan + UBSan) from the module
# sources (core, config, traffic, comm, the traffic server node) and the wire types generated
# here by fastddsgen, then runs it on RUNS inputs (default 200000): a fixed count, so the test
# does the same work on a slow machine as on a fast one.
# Usage: run_fuzz.sh SOURCE_DIR OUT_DIR [RUNS]
set -euo pipefail
src="$1"
out="$2"
runs="${3:-200000}"
cxx="${AMR_FUZZ_CXX:-clang++}"
command -v "$cxx" >/dev/null ||
  { echo "fuzz: FAILED: $cxx not found (scripts/setup installs clang and libclang-rt-14-dev)" >&2; exit 1; }
command -v fastddsgen >/dev/null ||
  { echo "fuzz: FAILED: fastddsgen not found (scripts/setup installs it)" >&2; exit 1; }
mkdir -p "$out/corpus" "$out/gen/amr/msg" "$out/obj"
# The wire types, generated as the comm module's build does (never committed).
for idl in amr_msgs ros2_msgs; do
  if [[ ! -f "$out/gen/amr/msg/$idl.cxx" || "$src/comm/idl/$idl.idl" -nt "$out/gen/amr/msg/$idl.cxx" ]]; then
    case_flag=()
    [[ $idl == ros2_msgs ]] && case_flag=(-cs)  # as comm/CMakeLists.txt: the ROS 2 IDL is case-sensitive
    fastddsgen "${case_flag[@]}" -replace -d "$out/gen/amr/msg" "$src/comm/idl/$idl.idl" >/dev/null
  fi
done
bin="$out/fuzz_raw_payloads"
mapfile -t sources < <(ls "$src"/core/src/*.cpp "$src"/config/src/*.cpp "$src"/traffic/src/*.cpp \
                          "$src"/comm/src/*.cpp)
sources+=("$src/tools/amr-traffic-server/server_node.cpp" "$src/tools/amr-traffic-server/ticket_log.cpp"
          "$out/gen/amr/msg/amr_msgs.cxx"
          "$out/gen/amr/msg/amr_msgsPubSubTypes.cxx"
          "$out/gen/amr/msg/ros2_msgs.cxx"
          "$out/gen/amr/msg/ros2_msgsPubSubTypes.cxx"
          "$src/test/fuzz/comm_wire/fuzz_raw_payloads.cpp")
launcher=()
command -v ccache >/dev/null && launcher=(ccache)
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -DFOONATHAN_MEMORY=1 -DTINYXML2_IMPORT
       -I"$src/core/include" -I"$src/config/include" -I"$src/config/src" -I"$src/traffic/include"
       -I"$src/comm/include" -I"$src/comm/src" -I"$src/tools/amr-traffic-server" -isystem "$out/gen"
       -isystem /usr/include/foonathan_memory -isystem /usr/include/x86_64-linux-gnu/foonathan_memory)
echo "fuzz: compiling ${#sources[@]} sources with $cxx -fsanitize=fuzzer,address,undefined"
objects=()
for s in "${sources[@]}"; do
  rel="${s#"$src"/}"
  rel="${rel#"$out"/}"
  o="$out/obj/$(echo "$rel" | tr / _).o"
  "${launcher[@]}" "$cxx" "${flags[@]}" -c "$s" -o "$o"
  objects+=("$o")
done
"$cxx" -fsanitize=fuzzer,address,undefined "${objects[@]}" -o "$bin" \
  -lfastrtps -lfastcdr -lyaml-cpp -lpthread
# Seeds: one input per topic and construction (see the target's header comment).
for topic in 0 1 2 3 4 5 6 7 8 9 10 11; do
  for mode in 0 1 2 3; do
    printf "\\x$(printf %02x "$topic")\\x$(printf %02x "$mode")\\x00\\x01\\x05\\x10\\xff\\xff\\xff\\x7f" \
      >"$out/corpus/seed_${topic}_${mode}"
  done
done
echo "fuzz: running ${runs} inputs"
set +e
"$bin" -runs="$runs" -seed=1 -artifact_prefix="$out/" -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 \
  "$out/corpus" >"$out/fuzz.log" 2>&1
rc=$?
set -e
tail -n 25 "$out/fuzz.log"
exit $rc
