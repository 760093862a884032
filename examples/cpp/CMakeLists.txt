# Controller-side programs built against the *installed* genlfd (find_package), as a robot
# controller project would.
cmake_minimum_required(VERSION 3.18)
project(genlfd_controller_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(genlfd REQUIRED)

# A bare TP-GMM and frame poses given on the command line: Eigen only.
add_executable(reproduce_path reproduce_path.cpp)
target_link_libraries(reproduce_path PRIVATE genlfd::genlfd)

# From a camera image to a path with what `genlfd train` wrote: needs genlfd::vision (OpenCV).
if(TARGET genlfd::vision)
  add_executable(reproduce_from_image reproduce_from_image.cpp)
  target_link_libraries(reproduce_from_image PRIVATE genlfd::vision)
endif()
