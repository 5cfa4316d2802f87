# Controller area: the step itself is compiled into lwr_firmware with the firmware flags.
list(APPEND LWR_FIRMWARE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller_inputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller_qp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/controller_select.cpp
  ${CMAKE_CURRENT_LIST_DIR}/obstacle_tracker.cpp)
