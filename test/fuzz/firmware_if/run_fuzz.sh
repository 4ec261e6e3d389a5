#!/usr/bin/env bash
# Builds the frame-decoder fuzz target with clang (libFuzzer + ASan + UBSan) from the module
# sources and runs it for SECONDS (default 20). Our main builds use GCC; this is the one place
# clang compiles them. Usage: run_fuzz.sh SOURCE_DIR OUT_DIR [SECONDS]
set -euo pipefail
src="$1"
out="$2"
seconds="${3:-20}"
cxx="${AMR_FUZZ_CXX:-clang++}"
command -v "$cxx" >/dev/null ||
  { echo "fuzz: FAILED: $cxx not found (scripts/setup installs clang and libclang-rt-14-dev)" >&2; exit 1; }
mkdir -p "$out/corpus"
bin="$out/fuzz_frame_decoders"
mapfile -t sources < <(ls "$src"/core/src/*.cpp "$src"/hal/src/*.cpp; find "$src/firmware_if/src" -name '*.cpp' | sort)
sources+=("$src/test/fuzz/firmware_if/fuzz_frame_decoders.cpp")
launcher=()
command -v ccache >/dev/null && launcher=(ccache)
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$src/core/include" -I"$src/config/include" -I"$src/hal/include" -I"$src/firmware_if/include")
echo "fuzz: compiling ${#sources[@]} sources with $cxx -fsanitize=fuzzer,address,undefined"
objects=()
mkdir -p "$out/obj"
for s in "${sources[@]}"; do
  o="$out/obj/$(echo "${s#"$src"/}" | tr / _).o"
  "${launcher[@]}" "$cxx" "${flags[@]}" -c "$s" -o "$o"
  objects+=("$o")
done
"$cxx" -fsanitize=fuzzer,address,undefined "${objects[@]}" -o "$bin" -lpthread
# Seeds: real frames of the protocol (SDO download 0x1017, NMT start, TPDO1, EMCY).
printf '\x02\x06\x08\x00\x2b\x17\x10\x00\x64\x00\x00\x00' >"$out/corpus/sdo_1017"
printf '\x00\x00\x02\x00\x01\x01' >"$out/corpus/nmt_start"
printf '\x81\x01\x06\x00\x37\x06\x10\x00\x00\x00' >"$out/corpus/tpdo1"
printf '\x81\x00\x08\x00\x10\x23\x03\x00\x00\x00\x00\x00' >"$out/corpus/emcy"
echo "fuzz: running for ${seconds} s"
"$bin" -max_total_time="$seconds" -seed=1 -rss_limit_mb=2048 -print_final_stats=1 "$out/corpus" 2>&1 |
  tail -n 25
