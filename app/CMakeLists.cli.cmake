# beltnav-cli: the headless front end (docs/cli.md), and beltnav-accuracy, the program that
# regenerates docs/accuracy.md (tools/accuracy.sh).
add_library(beltnav_cli_lib STATIC
    cli_common.cpp cli_common.h cli_commands.h
    cli_track.cpp cli_fit_k.cpp cli_calibrate.cpp cli_simulate.cpp cli_evaluate.cpp
    cli_import.cpp)
target_include_directories(beltnav_cli_lib PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(beltnav_cli_lib PUBLIC beltnav::device)
target_compile_definitions(beltnav_cli_lib PUBLIC BELTNAV_VERSION="${PROJECT_VERSION}")
beltnav_target_defaults(beltnav_cli_lib)

add_executable(beltnav-cli cli_main.cpp)
target_link_libraries(beltnav-cli PRIVATE beltnav_cli_lib)
beltnav_target_defaults(beltnav-cli)
install(TARGETS beltnav-cli RUNTIME DESTINATION bin)

if(EXISTS "${PROJECT_SOURCE_DIR}/bench/accuracy/accuracy_main.cpp")
    add_executable(beltnav-accuracy "${PROJECT_SOURCE_DIR}/bench/accuracy/accuracy_main.cpp")
    target_link_libraries(beltnav-accuracy PRIVATE beltnav_cli_lib)
    target_compile_definitions(beltnav-accuracy PRIVATE
        BELTNAV_SHARED_DATA_DIR="${BELTNAV_SHARED_DATA_DIR}")
    beltnav_target_defaults(beltnav-accuracy)
endif()
