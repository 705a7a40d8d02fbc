# sera_models (sera::models): pure models (aerial manipulator dynamics, mazes,
# block stacking). The dynamics are templated on the scalar; a user who
# instantiates them with ceres::Jet links Ceres there.
file(GLOB sera_models_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_models ${sera_models_sources})
sera_library(sera_models models)
target_link_libraries(sera_models PUBLIC Eigen3::Eigen)
# xsimd (header-only, default include path) is used in fixed_link_dynamics.cc
# only: not part of the installed interface.
