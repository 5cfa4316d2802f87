# The lint step and the layering check, shown to fail on bad input (host only):
#   lint_rejects_long_function      a 100-line function    -> readability-function-size
#   lint_rejects_complex_function   cognitive complexity 44 -> readability-function-cognitive-complexity
#   lint_rejects_misformatted_file  not clang-formatted     -> clang-format --dry-run -Werror
#   lint_accepts_clean_file         both steps pass on a clean file
#   layering_rejects_backend_in_firmware / layering_accepts_clean_layers
#                                   cmake/Layering.cmake on a fixture project
# The lint of the whole repository is scripts/lint.sh itself (run by scripts/run_tests.sh).
if(NOT LWR_PLATFORM STREQUAL "host")
  return()
endif()
set(_lint ${LWR_ROOT}/scripts/lint.sh)
set(_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

function(_lwr_lint_test name expect match)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXPECT=${expect} "-DMATCH=${match}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake -- ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS lint TIMEOUT 120)
endfunction()

_lwr_lint_test(lint_rejects_long_function fail "longFunction.*readability-function-size"
  bash ${_lint} --tidy ${_fixtures}/long_function.cpp)
_lwr_lint_test(lint_rejects_complex_function fail
  "complexFunction.*cognitive complexity of 44 \\(threshold 40\\)"
  bash ${_lint} --tidy ${_fixtures}/complex_function.cpp)
_lwr_lint_test(lint_rejects_misformatted_file fail "misformatted.cpp is not clang-formatted"
  bash ${_lint} --format ${_fixtures}/misformatted.cpp)
_lwr_lint_test(lint_accepts_clean_file_format pass "format: 0 of 1 files"
  bash ${_lint} --format ${_fixtures}/clean.cpp)
_lwr_lint_test(lint_accepts_clean_file_tidy pass "tidy: 0 violations"
  bash ${_lint} --tidy ${_fixtures}/clean.cpp)

set(_layering_build ${CMAKE_CURRENT_BINARY_DIR}/layering_fixture)
_lwr_lint_test(layering_rejects_backend_in_firmware fail
  "layering violated: lwr_firmware may link only lwr_interfaces.*lwr_firmware -> lwr_helper -> lwr_hal_linux"
  ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture -B ${_layering_build}/bad
  -DLWR_SOURCE_ROOT=${LWR_ROOT})
_lwr_lint_test(layering_accepts_clean_layers pass "lwr_firmware links only allowed layers"
  ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture -B ${_layering_build}/clean
  -DLWR_SOURCE_ROOT=${LWR_ROOT} -DLWR_FIXTURE_CLEAN=ON)
