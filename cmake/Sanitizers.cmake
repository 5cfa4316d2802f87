# ASan + UBSan build (LWR_SANITIZE=ON, preset host-asan).
#
# include() this before the targets are defined: every translation unit of the project
# (firmware, HAL, simulator, tools, tests) is compiled and linked with the sanitizers.
# -fno-sanitize-recover=all turns every UBSan finding into an abort, so a report cannot
# scroll past in a green test. Call lwr_sanitizer_defaults() at the end of the top-level
# CMakeLists.txt: it compiles cmake/sanitizer_defaults.cpp (the runtime options) into
# every executable.
if(NOT LWR_SANITIZE)
  function(lwr_sanitizer_defaults)
  endfunction()
  return()
endif()
if(NOT LWR_PLATFORM STREQUAL "host")
  message(FATAL_ERROR "LWR_SANITIZE=ON is for the host platform only")
endif()

# float-cast-overflow is not part of GCC's "undefined" group but is the UB this firmware is
# most exposed to: a NaN/Inf/1e300 input converted to an integer (tick counts, indices).
add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                    -fno-sanitize-recover=all)
add_link_options(-fsanitize=address,undefined,float-cast-overflow)

function(_lwr_collect_executables dir out)
  get_property(_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  set(_exes)
  foreach(_t IN LISTS _targets)
    get_target_property(_type ${_t} TYPE)
    if(_type STREQUAL "EXECUTABLE")
      list(APPEND _exes ${_t})
    endif()
  endforeach()
  get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(_d IN LISTS _subdirs)
    _lwr_collect_executables(${_d} _sub)
    list(APPEND _exes ${_sub})
  endforeach()
  set(${out} ${_exes} PARENT_SCOPE)
endfunction()

function(lwr_sanitizer_defaults)
  _lwr_collect_executables(${CMAKE_SOURCE_DIR} _exes)
  foreach(_t IN LISTS _exes)
    target_sources(${_t} PRIVATE ${CMAKE_SOURCE_DIR}/cmake/sanitizer_defaults.cpp)
  endforeach()
  list(LENGTH _exes _n)
  message(STATUS "LWR_SANITIZE: ASan+UBSan, runtime defaults compiled into ${_n} executables")
endfunction()
