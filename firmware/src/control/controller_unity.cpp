// The controller's stages compiled as one translation unit: the tick's stages are small
// functions that pass fixed-size Eigen quantities to each other; in one unit the compiler
// inlines them into the tick and keeps one copy of each Eigen kernel, where separate units
// kept out-of-line copies (+16 % flash on the Cortex-M7 image). The stage files stay the
// place to read and edit; they are listed here instead of in sources.cmake. Inlining does
// not change the arithmetic: the toolchains compile with -ffp-contract=off and without
// fast-math, so every operation rounds as in separate units.
#include "command.cpp"
#include "controller.cpp"
#include "controller_arm_rows.cpp"
#include "controller_config.cpp"
#include "controller_inputs.cpp"
#include "controller_qp.cpp"
#include "controller_report.cpp"
#include "controller_select.cpp"
#include "frozen_sensor.cpp"
#include "obstacle_tracker.cpp"
