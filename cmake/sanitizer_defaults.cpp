// Default runtime options of the sanitizer build (LWR_SANITIZE=ON, preset host-asan),
// compiled into every executable of that build by cmake/Sanitizers.cmake so that a test
// fails on any report however it is started (ctest, ctest --preset, by hand). The
// environment (ASAN_OPTIONS, UBSAN_OPTIONS, LSAN_OPTIONS) still overrides them.
//
// Why each option:
//  - halt_on_error=1 / exitcode: the first report ends the process with a non-zero status
//    (ASan does this by default for the non-recoverable build; stated so it cannot drift).
//    UBSan is compiled -fno-sanitize-recover=all, so every UBSan check aborts as well;
//    halt_on_error=1 for UBSan covers the checks that are recoverable at run time only.
//  - detect_leaks=1: LeakSanitizer at exit (works in this container and under CTest;
//    measured: a leaking probe exits 1 with "LeakSanitizer: detected memory leaks").
//  - check_initialization_order=1, strict_init_order=1: static initialisation order
//    fiasco between translation units is reported instead of silently depending on link order.
//  - print_stacktrace=1 (UBSan): the report names the call chain, not only the line.
extern "C" {
__attribute__((visibility("default"), used)) const char* __asan_default_options() {
  return "halt_on_error=1:exitcode=1:detect_leaks=1:check_initialization_order=1:"
         "strict_init_order=1";
}
__attribute__((visibility("default"), used)) const char* __ubsan_default_options() {
  return "halt_on_error=1:print_stacktrace=1";
}
}
