# sera_learning (sera::learning): Q-learning, recovery strategies, value of learning.
file(GLOB sera_learning_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_learning ${sera_learning_sources})
sera_library(sera_learning learning)
# Ceres fits the environment-change model (.cc files only).
target_link_libraries(sera_learning PUBLIC sera_models sera_solvers
  PRIVATE Ceres::ceres OpenMP::OpenMP_CXX)
