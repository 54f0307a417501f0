# Packaging tests (packaging/): the desktop entry and AppStream metainfo validate, and the
# Debian package builds, installs, runs from /usr/bin and removes cleanly.
# packaging/ is added after tests/, so the files are named by the paths packaging/CMakeLists.txt
# writes them to and its tools through generator expressions (resolved once every target exists).
if(TARGET beltnav AND EXISTS "${PROJECT_SOURCE_DIR}/packaging/CMakeLists.txt")
    set(_pkg_gen "${PROJECT_BINARY_DIR}/packaging")

    find_program(BELTNAV_DESKTOP_FILE_VALIDATE desktop-file-validate)
    if(BELTNAV_DESKTOP_FILE_VALIDATE)
        add_test(NAME packaging_desktop_file
                 COMMAND "${BELTNAV_DESKTOP_FILE_VALIDATE}"
                         "${_pkg_gen}/${BELTNAV_APP_ID}.desktop")
        # desktop-file-validate exits 0 on hints too; a hint is a failure here.
        set_tests_properties(packaging_desktop_file PROPERTIES FAIL_REGULAR_EXPRESSION
                             "error:;warning:;hint:")
    else()
        add_test(NAME packaging_desktop_file COMMAND "${CMAKE_COMMAND}" -E echo
                 "SKIP: desktop-file-validate not found (Debian package desktop-file-utils)")
        set_tests_properties(packaging_desktop_file PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
    endif()

    find_program(BELTNAV_APPSTREAMCLI appstreamcli)
    if(BELTNAV_APPSTREAMCLI)
        # --strict: infos fail too; --pedantic only shows the pedantic hints (the one expected
        # is the upper-case letter in the reverse-DNS id, which main.cpp and the files share).
        add_test(NAME packaging_metainfo
                 COMMAND "${BELTNAV_APPSTREAMCLI}" validate --no-net --strict --pedantic --explain
                         "${_pkg_gen}/${BELTNAV_APP_ID}.metainfo.xml")
    else()
        add_test(NAME packaging_metainfo COMMAND "${CMAKE_COMMAND}" -E echo
                 "SKIP: appstreamcli not found (Debian package appstream)")
        set_tests_properties(packaging_metainfo PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
    endif()
    find_program(BELTNAV_GROFF groff)
    if(BELTNAV_GROFF)
        add_test(NAME packaging_manpages
                 COMMAND bash "${PROJECT_SOURCE_DIR}/packaging/man_check.sh" "${PROJECT_VERSION}"
                         "${_pkg_gen}/man/beltnav.1.gz" "${_pkg_gen}/man/beltnav-cli.1.gz"
                         "${_pkg_gen}/man/beltnav-sim.1.gz")
    else()
        add_test(NAME packaging_manpages COMMAND "${CMAKE_COMMAND}" -E echo
                 "SKIP: groff not found (Debian package groff-base)")
        set_tests_properties(packaging_manpages PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
    endif()
    set_tests_properties(packaging_desktop_file packaging_metainfo packaging_manpages
                         PROPERTIES LABELS packaging)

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
