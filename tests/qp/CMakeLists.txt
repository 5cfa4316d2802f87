# QP / SOCP solver tests. See docs/qp_file_format.md for the replay format.
set(_qp_inc ${CMAKE_CURRENT_SOURCE_DIR} ${LWR_ROOT}/tools/qp_solve)

if(LWR_PLATFORM STREQUAL "cortex_m7")
  return()  # the solver is compiled for the M7 through firmware/src/qp (explicit instantiation)
endif()

# Portable unit tests (host and aarch64): cone equivalence, degeneracy, invalid input,
# warm-start iteration bounds, zero allocation.
lwr_add_gtest(NAME qp_unit SOURCES test_qp_unit.cpp LIBS lwr::firmware LABELS qp)
target_include_directories(qp_unit PRIVATE ${_qp_inc})
# Module tests: each solver module reached directly (factorisation, working set and core,
# cone linearisation and multiplier search, result extraction, the work meter).
foreach(_qp_module factorization working_set cone_linearisation result work_meter)
  lwr_add_gtest(NAME qp_${_qp_module} SOURCES test_${_qp_module}.cpp LIBS lwr::firmware
                LABELS qp)
endforeach()

if(LWR_PLATFORM STREQUAL "host")
  # Oracle test: generator (C++, LWR4 model) -> cvxopt (python) -> compare (gtest).
  set(_qp_problems ${CMAKE_CURRENT_BINARY_DIR}/qp_oracle_problems.txt)
  set(_qp_answers ${CMAKE_CURRENT_BINARY_DIR}/qp_oracle_cvxopt.txt)
  add_executable(qp_gen qp_gen_main.cpp)
  target_link_libraries(qp_gen PRIVATE lwr::firmware)
  target_include_directories(qp_gen PRIVATE ${_qp_inc})
  add_test(NAME qp_oracle_generate COMMAND qp_gen ${_qp_problems} 10000)
  set_tests_properties(qp_oracle_generate PROPERTIES FIXTURES_SETUP qp_problems LABELS qp)
  add_test(NAME qp_oracle_cvxopt
           COMMAND ${LWR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cvxopt_oracle.py ${_qp_problems} ${_qp_answers})
  set_tests_properties(qp_oracle_cvxopt PROPERTIES FIXTURES_REQUIRED qp_problems
                       FIXTURES_SETUP qp_answers LABELS qp TIMEOUT 600)
  lwr_add_gtest(NAME qp_oracle_compare SOURCES test_qp_oracle.cpp LIBS lwr::firmware
                LABELS qp ARGS ${_qp_problems} ${_qp_answers})
  target_include_directories(qp_oracle_compare PRIVATE ${_qp_inc})
  set_tests_properties(qp_oracle_compare PROPERTIES FIXTURES_REQUIRED "qp_problems;qp_answers")

  # Status truth: the same comparison on problems where a status used to lie (ill-
  # conditioned with an active cone, c != 0 cone optimal at its apex): optimal required.
  set(_qp_truth ${CMAKE_CURRENT_BINARY_DIR}/qp_status_truth_problems.txt)
  set(_qp_truth_answers ${CMAKE_CURRENT_BINARY_DIR}/qp_status_truth_cvxopt.txt)
  add_test(NAME qp_status_truth_generate COMMAND qp_gen ${_qp_truth} 1000 7 status_truth)
  set_tests_properties(qp_status_truth_generate PROPERTIES FIXTURES_SETUP qp_truth LABELS qp)
  add_test(NAME qp_status_truth_cvxopt
           COMMAND ${LWR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cvxopt_oracle.py ${_qp_truth} ${_qp_truth_answers})
  set_tests_properties(qp_status_truth_cvxopt PROPERTIES FIXTURES_REQUIRED qp_truth
                       FIXTURES_SETUP qp_truth_answers LABELS qp TIMEOUT 600)
  add_test(NAME qp_status_truth_compare COMMAND qp_oracle_compare ${_qp_truth} ${_qp_truth_answers})
  set_tests_properties(qp_status_truth_compare PROPERTIES FIXTURES_REQUIRED "qp_truth;qp_truth_answers"
                       ENVIRONMENT QP_ORACLE_MIN=1000 LABELS qp)

  # Benchmark vs Ipopt (not a test).
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(LWR_IPOPT QUIET IMPORTED_TARGET ipopt)
  endif()
  if(LWR_IPOPT_FOUND)
    lwr_add_benchmark(NAME bench_qp SOURCES bench_qp.cpp LIBS lwr::firmware PkgConfig::LWR_IPOPT)
    if(TARGET bench_qp)
      target_include_directories(bench_qp PRIVATE ${_qp_inc})
    endif()
  endif()
endif()
