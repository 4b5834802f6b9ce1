# tolgrasp_sim: physics-engine validation of the model (MuJoCo 2.2.2, Debian libmujoco-dev).
# Depends on core only. Debian's mujocoConfig.cmake exports mujoco::mujoco with
# /usr/include/libqhull_r/ in its include path, which exists only with libqhull-dev (not a
# dependency of libmujoco-dev; CMake then refuses the target), so we find the header and the
# library directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
file(GLOB TOLGRASP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tolgrasp_sim STATIC ${TOLGRASP_SIM_SOURCES})
target_include_directories(tolgrasp_sim SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
target_link_libraries(tolgrasp_sim PUBLIC tolgrasp_core ${MUJOCO_LIBRARY})
tolgrasp_warnings(tolgrasp_sim)
