# sera_tuning: controllers, the closed-loop simulator, tuning problems.
file(GLOB sera_tuning_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_tuning ${sera_tuning_sources})
target_include_directories(sera_tuning PUBLIC ${PROJECT_SOURCE_DIR})
# Ceres for its automatic-differentiation Jet (exact linearisation for MPC).
target_link_libraries(sera_tuning PUBLIC sera_models sera_solvers Ceres::ceres)
