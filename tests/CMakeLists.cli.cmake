# beltnav-cli end-to-end test: runs the built program on small simulated and real inputs.
if(TARGET beltnav-cli)
    beltnav_add_qtest(cli SOURCES "${CMAKE_CURRENT_LIST_DIR}/cli/test_cli.cpp"
                      LIBS beltnav::device LABELS cli TIMEOUT 120)
    add_dependencies(cli beltnav-cli)
    target_compile_definitions(cli PRIVATE BELTNAV_CLI="$<TARGET_FILE:beltnav-cli>"
        BELTNAV_TEST_VERSION="${PROJECT_VERSION}")
endif()

# beltnav-accuracy's arguments: each mistake is named, and nothing runs (it used to abort on a
# bad seed, and `--steps` alone wrote the tables to a file named --steps).
if(TARGET beltnav-accuracy)
    function(beltnav_accuracy_args_test name expect)
        add_test(NAME accuracy_args_${name} COMMAND beltnav-accuracy ${ARGN})
        set_tests_properties(accuracy_args_${name} PROPERTIES
            PASS_REGULAR_EXPRESSION "${expect}" LABELS cli TIMEOUT 60
            WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    endfunction()
    beltnav_accuracy_args_test(steps_bad_seed "'12x' is not a seed" --steps line 12x)
    beltnav_accuracy_args_test(steps_no_walk "--steps needs line or rectangle" --steps)
    beltnav_accuracy_args_test(steps_extra "--steps takes at most a SEED" --steps line 1 2)
    beltnav_accuracy_args_test(unknown_option "unknown option --fast" --fast)
    beltnav_accuracy_args_test(two_outputs "one OUT.md at most" a.md b.md)
    beltnav_accuracy_args_test(replay_no_file "replay-scale needs a RECORDING" replay-scale)
    beltnav_accuracy_args_test(steps_runs "K 0\\.[0-9]+" --steps line 7)
endif()
