# sera_tuning (sera::tuning): controllers, the closed-loop simulator, tuning problems.
file(GLOB sera_tuning_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_tuning ${sera_tuning_sources})
sera_library(sera_tuning tuning)
# Ceres for its automatic-differentiation Jet (exact linearisation for MPC),
# used in .cc files only.
target_link_libraries(sera_tuning PUBLIC sera_models sera_solvers PRIVATE Ceres::ceres)
