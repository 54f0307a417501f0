# Packaging tests (packaging/): the desktop entry and AppStream metainfo validate, and the
# Debian package builds, installs, runs from /usr/bin and removes cleanly.
# packaging/ is added after tests/, so the files are named by the paths packaging/CMakeLists.txt
# writes them to and its tools through generator expressions (resolved once every target exists).
if(TARGET beltnav AND EXISTS "${PROJECT_SOURCE_DIR}/packaging/CMakeLists.txt")
    set(_pkg_gen "${PROJECT_BINARY_DIR}/packaging")

    # beltnav_tool_test(NAME TOOL PACKAGE ARGS...): NAME runs the program TOOL with ARGS when
    # it is on PATH, else NAME is a skipped placeholder that names the Debian PACKAGE.
    function(beltnav_tool_test name tool package)
        string(MAKE_C_IDENTIFIER "BELTNAV_TOOL_${tool}" _var)
        string(TOUPPER "${_var}" _var)
        find_program(${_var} "${tool}")
        if(${_var})
            add_test(NAME ${name} COMMAND "${${_var}}" ${ARGN})
        else()
            add_test(NAME ${name} COMMAND "${CMAKE_COMMAND}" -E echo
                     "SKIP: ${tool} not found (Debian package ${package})")
            set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
        endif()
        set_tests_properties(${name} PROPERTIES LABELS packaging)
    endfunction()

    beltnav_tool_test(packaging_desktop_file desktop-file-validate desktop-file-utils
                      "${_pkg_gen}/${BELTNAV_APP_ID}.desktop")
    # desktop-file-validate exits 0 on hints too; a hint is a failure here.
    set_tests_properties(packaging_desktop_file PROPERTIES FAIL_REGULAR_EXPRESSION
                         "error:;warning:;hint:")
    # --strict: infos fail too; --pedantic only shows the pedantic hints (the one expected is
    # the upper-case letter in the reverse-DNS id, which main.cpp and the files share).
    beltnav_tool_test(packaging_metainfo appstreamcli appstream
                      validate --no-net --strict --pedantic --explain
                      "${_pkg_gen}/${BELTNAV_APP_ID}.metainfo.xml")
    # groff renders each page with every warning on (packaging/man_check.sh).
    find_program(BELTNAV_TOOL_GROFF groff)
    if(BELTNAV_TOOL_GROFF)
        beltnav_tool_test(packaging_manpages bash bash
                          "${PROJECT_SOURCE_DIR}/packaging/man_check.sh" "${PROJECT_VERSION}"
                          "${_pkg_gen}/man/beltnav.1.gz" "${_pkg_gen}/man/beltnav-cli.1.gz"
                          "${_pkg_gen}/man/beltnav-sim.1.gz")
    else()
        beltnav_tool_test(packaging_manpages groff groff-base)
    endif()

    # Installs into /usr: never with sanitizers (the binaries would need the ASan runtime set
    # up), alone (RUN_SERIAL), and skipped (77) when not root or a beltnav is installed already.
    if(NOT BELTNAV_SANITIZE)
        add_test(NAME packaging_install
                 COMMAND bash "${PROJECT_SOURCE_DIR}/packaging/install_test.sh"
                         "${PROJECT_BINARY_DIR}" "${PROJECT_BINARY_DIR}/test-output/packaging"
                         "${PROJECT_VERSION}" "${BELTNAV_APP_ID}"
                         "$<TARGET_FILE:beltnav-png-check>")
        set_tests_properties(packaging_install PROPERTIES
            RUN_SERIAL TRUE TIMEOUT 900 SKIP_RETURN_CODE 77 LABELS packaging)
    endif()
endif()
