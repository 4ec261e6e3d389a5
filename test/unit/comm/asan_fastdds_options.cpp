// Fast DDS 2.9.1 (Debian's libfastrtps, not built with sanitizers) frees an object inside
// RTPSReader::~RTPSReader() with a sized delete of a different size than it allocated;
// AddressSanitizer reports that as new-delete-type-mismatch on every DataReader deletion.
// The defect is inside the library, so this check is switched off for the binaries that use
// Fast DDS; every other ASan check stays on, and ASAN_OPTIONS from the environment still win.
extern "C" const char* __asan_default_options();   // NOLINT(readability-identifier-naming)
extern "C" const char* __asan_default_options() {  // NOLINT(readability-identifier-naming)
  return "new_delete_type_mismatch=0";
}
