# beltnav: pedestrian dead reckoning workstation for a belt-worn IMU.
# One target per folder; dependencies point one way: app -> widgets -> device -> core.
cmake_minimum_required(VERSION 3.25)
project(beltnav VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Pedestrian dead reckoning workstation for a belt-worn IMU")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(BELTNAV_BUILD_TESTS "Build the Qt Test suites and register them with CTest" ON)
option(BELTNAV_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(BELTNAV_BUILD_GUI "Build the Qt Widgets application (widgets/, app/)" ON)
option(BELTNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BELTNAV_WERROR "Treat compiler warnings as errors" OFF)
option(BELTNAV_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(BELTNAV_HARDENING "Debian's hardening flags (ignored with sanitizers or fuzzing)" ON)

# One reverse-DNS application id, used for the desktop file, AppStream metainfo, icons and
# QGuiApplication::setDesktopFileName.
set(BELTNAV_APP_ID "io.github.beltnav.Beltnav")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(BeltnavOptions)

# Real recordings shipped beside the repository (../shared/data), used by tests and benches.
set(BELTNAV_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder holding the shared real walking recordings")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(core)

find_package(Qt6 6.4 REQUIRED COMPONENTS Core SerialPort)
add_subdirectory(device)

if(BELTNAV_BUILD_GUI)
    find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Widgets PrintSupport Svg)
    find_package(QCustomPlotQt6 REQUIRED)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/widgets/CMakeLists.txt")
        add_subdirectory(widgets)
    endif()
endif()
add_subdirectory(app)

if(BELTNAV_BUILD_TESTS)
    enable_testing()
    find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
    add_subdirectory(tests)
endif()

if(BELTNAV_BUILD_BENCH)
    find_package(benchmark REQUIRED)
    add_subdirectory(bench)
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/packaging/CMakeLists.txt")
    add_subdirectory(packaging)
endif()
