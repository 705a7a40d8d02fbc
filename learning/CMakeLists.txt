# sera_learning: Q-learning, recovery strategies, value of learning.
file(GLOB sera_learning_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sera_learning_sources)
  add_library(sera_learning ${sera_learning_sources})
  target_include_directories(sera_learning PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sera_learning PUBLIC sera_models sera_solvers Ceres::ceres)
endif()
