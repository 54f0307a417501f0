# Command-line entry points and the beltnav workstation.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/demo_main.cpp")
    add_executable(beltnav-demo demo_main.cpp)
    target_link_libraries(beltnav-demo PRIVATE beltnav::core)
    target_compile_definitions(beltnav-demo PRIVATE
        BELTNAV_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/resources/examples")
    beltnav_target_defaults(beltnav-demo)
endif()

if(TARGET beltnav::widgets)
    # The wiring is a library so GUI tests drive the same Workstation the program shows.
    add_library(beltnav_app STATIC workstation.cpp workstation.h)
    set_target_properties(beltnav_app PROPERTIES AUTOMOC ON)
    target_include_directories(beltnav_app PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
    target_link_libraries(beltnav_app PUBLIC beltnav::widgets)
    add_library(beltnav::app ALIAS beltnav_app)
    beltnav_target_defaults(beltnav_app)

    add_executable(beltnav main.cpp)
    target_link_libraries(beltnav PRIVATE beltnav::app)
    beltnav_target_defaults(beltnav)
    install(TARGETS beltnav RUNTIME DESTINATION bin)
endif()

include(CMakeLists.sim.cmake OPTIONAL)
include(CMakeLists.cli.cmake OPTIONAL)
include("${PROJECT_SOURCE_DIR}/resources/CMakeLists.examples.cmake" OPTIONAL)
