# beltnav-sim: the virtual belt module (device/virtual_module.h) behind a pseudo-terminal.
add_executable(beltnav-sim sim_main.cpp)
target_link_libraries(beltnav-sim PRIVATE beltnav::device)
target_compile_definitions(beltnav-sim PRIVATE BELTNAV_VERSION="${PROJECT_VERSION}")
beltnav_target_defaults(beltnav-sim)
install(TARGETS beltnav-sim RUNTIME DESTINATION bin)

# tests/ is added after app/, so device_sim_pty does not exist yet here: the test learns the
# program's path (and depends on it) at the end of the top-level directory instead.
function(beltnav_wire_sim_pty_test)
    if(TARGET device_sim_pty)
        target_compile_definitions(device_sim_pty PRIVATE
            BELTNAV_SIM_PATH="$<TARGET_FILE:beltnav-sim>")
        add_dependencies(device_sim_pty beltnav-sim)
    endif()
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL beltnav_wire_sim_pty_test)
