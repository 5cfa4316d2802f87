# The report (tools/report/make_report.py, label "report"): inputs it cannot use are refused
# with the file named and a non-zero exit; a failed expectation exits 1.
if(NOT LWR_PLATFORM STREQUAL "host")
  return()
endif()

add_test(NAME report_refuses_bad_inputs
  COMMAND ${LWR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_report_inputs.py
          $<TARGET_FILE:lwr_sim_cli> ${LWR_ROOT}/tools/report/make_report.py
          ${LWR_ROOT}/scenarios ${CMAKE_CURRENT_BINARY_DIR}/report_inputs)
set_tests_properties(report_refuses_bad_inputs PROPERTIES LABELS report TIMEOUT 300)
