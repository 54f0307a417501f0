# The workstation's command line on a machine with no display (ssh into a field laptop, a
# headless box): --help and --version answer, and starting the window says what is missing
# instead of Qt aborting. Run with every display variable unset.
if(TARGET beltnav)
    function(beltnav_no_display_test name expect)
        add_test(NAME app_no_display_${name}
                 COMMAND "${CMAKE_COMMAND}" -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                         --unset=QT_QPA_PLATFORM $<TARGET_FILE:beltnav> ${ARGN})
        set_tests_properties(app_no_display_${name} PROPERTIES
            PASS_REGULAR_EXPRESSION "${expect}" LABELS app TIMEOUT 60)
    endfunction()
    beltnav_no_display_test(help "Usage: .*--port <PATH>" --help)
    beltnav_no_display_test(version "beltnav ${PROJECT_VERSION}" --version)
    beltnav_no_display_test(start "beltnav: no display to open the window on.*QT_QPA_PLATFORM=offscreen")
endif()

# A mistyped page in a launcher script says so and exits 2 instead of opening on another page.
if(TARGET beltnav)
    add_test(NAME app_bad_page
             COMMAND "${CMAKE_COMMAND}" -E env QT_QPA_PLATFORM=offscreen
                     $<TARGET_FILE:beltnav> --page bogus --quit-after 0)
    set_tests_properties(app_bad_page PROPERTIES
        PASS_REGULAR_EXPRESSION "beltnav: --page is calibrate or walk, not \"bogus\"" LABELS app
        TIMEOUT 60)
endif()

# Every option of `beltnav --help` is documented in its manual page and the user guide.
if(TARGET beltnav)
    add_test(NAME app_options_documented
             COMMAND "${CMAKE_COMMAND}" -DBELTNAV=$<TARGET_FILE:beltnav>
                     "-DMAN=${PROJECT_SOURCE_DIR}/packaging/beltnav.1"
                     "-DGUIDE=${PROJECT_SOURCE_DIR}/docs/user-guide.md"
                     -P "${CMAKE_CURRENT_LIST_DIR}/app_options_documented.cmake")
    set_tests_properties(app_options_documented PROPERTIES LABELS app TIMEOUT 60)
endif()
