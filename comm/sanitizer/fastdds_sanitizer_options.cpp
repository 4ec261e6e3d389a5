// Fast DDS 2.9.1 (Debian's libfastrtps, not built with sanitizers) frees an object inside
// RTPSReader::~RTPSReader() with a sized delete of a different size than it allocated;
// AddressSanitizer reports that as new-delete-type-mismatch on every DataReader deletion.
// The defect is inside the library, so this check is switched off for the binaries that use
// Fast DDS; every other ASan check stays on, and ASAN_OPTIONS from the environment still win.
extern "C" const char* __asan_default_options();   // NOLINT(readability-identifier-naming)
extern "C" const char* __asan_default_options() {  // NOLINT(readability-identifier-naming)
  return "new_delete_type_mismatch=0";
}

// ThreadSanitizer cannot see inside the uninstrumented libfastrtps (its locks are taken and
// released in code TSan never observed), so it reports "unlock of an unlocked mutex" and lock
// order inversions there (and in the libstdc++ timed mutexes it uses). Those are suppressed; races
// in our code, including our listener callbacks called from Fast DDS threads, are still reported.
extern "C" const char* __tsan_default_suppressions();   // NOLINT(readability-identifier-naming)
extern "C" const char* __tsan_default_suppressions() {  // NOLINT(readability-identifier-naming)
  return "called_from_lib:libfastrtps.so\n"
         "mutex:libfastrtps.so\n"
         "deadlock:libfastrtps.so\n"
         "race:libfastrtps.so\n"
         "race:libfastcdr.so\n"
         // Fast DDS's timed mutexes live in libstdc++.so (not instrumented either); our own
         // code locks only through std::lock_guard / std::unique_lock on std::mutex.
         "mutex:libstdc++.so\n";
}
