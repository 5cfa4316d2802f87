# The bottom layer and the HAL backends.
#
# lwr::interfaces (header-only, portable, Eigen only): hal/include is its include root,
#   lwr/common/{types,status}.hpp    fixed-size types and status codes of every layer
#   lwr/hal/{messages,interfaces}.hpp the messages and the hardware interfaces
# It links nothing of the project (checked by lwr_check_layering in the top-level file).
add_library(lwr_interfaces INTERFACE)
add_library(lwr::interfaces ALIAS lwr_interfaces)
target_include_directories(lwr_interfaces INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(lwr_interfaces SYSTEM INTERFACE ${LWR_EIGEN_INCLUDE_DIR})
# Only Eigen's MPL2-licensed parts in the firmware image.
target_compile_definitions(lwr_interfaces INTERFACE EIGEN_MPL2_ONLY)

# One backend per platform, on lwr::interfaces (not on the firmware).
if(LWR_PLATFORM STREQUAL "cortex_m7")
  add_subdirectory(cortex_m7)  # lwr::board_cortex_m7
else()
  add_subdirectory(linux)      # lwr::hal_linux (host and aarch64_linux)
endif()
