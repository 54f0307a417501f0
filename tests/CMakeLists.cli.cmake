# beltnav-cli end-to-end test: runs the built program on small simulated and real inputs.
if(TARGET beltnav-cli)
    beltnav_add_qtest(cli SOURCES "${CMAKE_CURRENT_LIST_DIR}/cli/test_cli.cpp"
                      LIBS beltnav::device LABELS cli TIMEOUT 120)
    add_dependencies(cli beltnav-cli)
    target_compile_definitions(cli PRIVATE BELTNAV_CLI="$<TARGET_FILE:beltnav-cli>"
        BELTNAV_TEST_VERSION="${PROJECT_VERSION}")
endif()
