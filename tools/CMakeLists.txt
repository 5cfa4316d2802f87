# Host tools, one folder each (tools/<name>/CMakeLists.txt): a new tool is a new folder,
# nothing to edit here. Added from the top level for LWR_PLATFORM=host with LWR_BUILD_TOOLS;
# a tool's own tests are registered only with LWR_BUILD_TESTS. Folders without a
# CMakeLists.txt hold scripts (report, fuzz).
file(GLOB _lwr_tools CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(_tool_cmakelists IN LISTS _lwr_tools)
  cmake_path(GET _tool_cmakelists PARENT_PATH _tool_dir)
  add_subdirectory(${_tool_dir})
endforeach()
