# MuJoCo engine plugins of monorail-sim, built by `pip install` (scikit-build-core).
# Headers and libmujoco come from the installed `mujoco` wheel (pinned in pyproject.toml):
# a plugin's struct layout is that of the headers it was built with.
cmake_minimum_required(VERSION 3.26)
project(monorail_plugins LANGUAGES NONE)

include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(FATAL_ERROR
    "monorail-sim builds its MuJoCo engine plugins from C++17 sources and found no C++ "
    "compiler. Install one (Debian/Ubuntu: apt-get install g++; Fedora: dnf install "
    "gcc-c++), then run pip install again.")
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python COMPONENTS Interpreter REQUIRED)
# find the wheel without importing it (no GL, no plugin loading at build time)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import importlib.util, pathlib; p = pathlib.Path(importlib.util.find_spec('mujoco').origin).parent; print(p); print(p / 'include')"
  OUTPUT_VARIABLE _mujoco_paths OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _mujoco_found)
if(NOT _mujoco_found EQUAL 0)
  message(FATAL_ERROR "the mujoco wheel is not installed in the build environment")
endif()
string(REPLACE "\n" ";" _mujoco_paths "${_mujoco_paths}")
list(GET _mujoco_paths 0 MUJOCO_DIR)
list(GET _mujoco_paths 1 MUJOCO_INCLUDE_DIR)
file(GLOB MUJOCO_LIBRARY "${MUJOCO_DIR}/libmujoco.so.*")
if(NOT MUJOCO_LIBRARY OR NOT EXISTS "${MUJOCO_INCLUDE_DIR}/mujoco/mjplugin.h")
  message(FATAL_ERROR "no libmujoco.so.* and mujoco/mjplugin.h in ${MUJOCO_DIR}")
endif()
list(GET MUJOCO_LIBRARY 0 MUJOCO_LIBRARY)
message(STATUS "MuJoCo headers: ${MUJOCO_INCLUDE_DIR}, library: ${MUJOCO_LIBRARY}")

file(GLOB PLUGIN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc"
     "${CMAKE_CURRENT_SOURCE_DIR}/src/tires/*.cc")
add_library(monorail_plugins SHARED ${PLUGIN_SOURCES})
target_include_directories(monorail_plugins PRIVATE "${MUJOCO_INCLUDE_DIR}"
                           "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(monorail_plugins PRIVATE -Wall -Wextra -O3 -fno-math-errno)
# libmujoco is already loaded by `import mujoco` when the plugins load; the soname matches
# it, and the rpath finds it beside the installed package otherwise.
target_link_libraries(monorail_plugins PRIVATE "${MUJOCO_LIBRARY}")
set_target_properties(monorail_plugins PROPERTIES
  INSTALL_RPATH "$ORIGIN/../mujoco" BUILD_WITH_INSTALL_RPATH ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
install(TARGETS monorail_plugins LIBRARY DESTINATION monorail_plugins)
