# Host replay tool for QPs dumped with lwr::qp::formatProblem (docs/qp_file_format.md).
add_executable(qp_solve qp_solve.cpp)
target_link_libraries(qp_solve PRIVATE lwr::firmware lwr::cli)
if(LWR_BUILD_TESTS)
  add_test(NAME qp_solve_replay COMMAND qp_solve ${CMAKE_CURRENT_SOURCE_DIR}/example.qp)
  set_tests_properties(qp_solve_replay PROPERTIES LABELS qp PASS_REGULAR_EXPRESSION "status optimal")
endif()
