# Command-line entry points and, once the GUI lands, the beltnav workstation.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/demo_main.cpp")
    add_executable(beltnav-demo demo_main.cpp)
    target_link_libraries(beltnav-demo PRIVATE beltnav::core)
    target_compile_definitions(beltnav-demo PRIVATE
        BELTNAV_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/resources/examples")
    beltnav_target_defaults(beltnav-demo)
endif()
