# sera_models: pure models (aerial manipulator dynamics, mazes, block stacking).
file(GLOB sera_models_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_models ${sera_models_sources})
target_include_directories(sera_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sera_models PUBLIC Eigen3::Eigen)
