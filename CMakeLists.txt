cmake_minimum_required(VERSION 3.0.2)
project(drl_nav)

find_package(catkin REQUIRED COMPONENTS
  geometry_msgs
  message_generation
  std_msgs
)

# Installs src/drl_nav (setup.py) and, in the devel space, makes the generated drl_nav.msg and
# drl_nav.srv importable next to it.
catkin_python_setup()

add_message_files(
  FILES
  Contact.msg
  EpisodeResult.msg
  Mover.msg
  MoverArray.msg
  NavState.msg
)

add_service_files(
  FILES
  ResetWorld.srv
)

generate_messages(
  DEPENDENCIES
  geometry_msgs
  std_msgs
)

catkin_package(
  CATKIN_DEPENDS geometry_msgs message_runtime std_msgs
)

# The compiled fast paths of the ray caster, the movers and the grid planner's distance field, loaded
# with ctypes (src/drl_nav/sim/_raycast_c.py) from the devel or install space's lib/; without it the
# numpy paths run. No fused multiply-add: the results must round as the numpy paths' do.
add_library(drl_nav_raycast SHARED src/drl_nav/sim/raycast.c src/drl_nav/sim/shortest_path.c)
set_target_properties(drl_nav_raycast PROPERTIES
  C_STANDARD 99
  C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION}
)
target_compile_options(drl_nav_raycast PRIVATE -O2 -ffp-contract=off)
install(TARGETS drl_nav_raycast LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

catkin_install_python(
  PROGRAMS
  nodes/world_node
  nodes/gazebo_env
  nodes/agent_node
  nodes/bag_recorder
  nodes/rviz_view
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

foreach(share_dir config launch rviz urdf worlds models data)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${share_dir}")
    install(DIRECTORY ${share_dir} DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  endif()
endforeach()

# The test suite is pytest (unit, smoke and live-node tests) and runs through `make test`.
# rostest launch files under test/, if any, are registered here too; Debian packages rostest's
# CMake module separately (librostest-dev), so it is optional.
if(CATKIN_ENABLE_TESTING)
  find_package(rostest QUIET)
  if(rostest_FOUND)
    file(GLOB rostest_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
    foreach(rostest_file ${rostest_files})
      add_rostest(${rostest_file})
    endforeach()
  endif()
endif()
