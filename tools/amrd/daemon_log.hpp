#pragma once

#include <cstdarg>
#include <cstdio>

namespace amr::tools {

/// One line on stdout, flushed at once (journald and tests read it as it happens). Not for
/// the control thread: it does I/O.
[[gnu::format(printf, 1, 2)]] inline void daemon_log(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::fputs("amrd: ", stdout);
  std::vfprintf(stdout, format, args);
  std::fputc('\n', stdout);
  std::fflush(stdout);
  va_end(args);
}

}  // namespace amr::tools
