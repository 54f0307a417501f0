# Debian packaging: desktop entry, AppStream metainfo, hicolor icons rendered from the SVG at
# build time, man pages, documentation and examples, and the CPack DEB settings.
#   cpack -G DEB --config <build>/CPackConfig.cmake   ->  beltnav_<version>_<arch>.deb
include(GNUInstallDirs)

set(BELTNAV_LICENSE "MIT" CACHE STRING "SPDX licence id of beltnav (package and AppStream metadata)")
set(BELTNAV_HOMEPAGE "https://github.com/beltnav/beltnav" CACHE STRING "Project home page")
set(BELTNAV_PACKAGE_MAINTAINER
    "beltnav maintainers <maintainers@users.noreply.beltnav.example>"
    CACHE STRING "Maintainer field of the Debian package")
# Date of PROJECT_VERSION's release, for the metainfo <release> and the Debian changelog.
set(BELTNAV_RELEASE_DATE "2026-12-12")
set(BELTNAV_RELEASE_DATE_RFC2822 "Sat, 12 Dec 2026 12:00:00 +0000")

set(_gen "${CMAKE_CURRENT_BINARY_DIR}")
set(_doc "${CMAKE_INSTALL_DATADIR}/doc/beltnav")

# Everything the desktop needs exists only with the workstation.
if(TARGET beltnav)
    configure_file(beltnav.desktop.in "${_gen}/${BELTNAV_APP_ID}.desktop" @ONLY)
    configure_file(beltnav.metainfo.xml.in "${_gen}/${BELTNAV_APP_ID}.metainfo.xml" @ONLY)
    install(FILES "${_gen}/${BELTNAV_APP_ID}.desktop"
            DESTINATION "${CMAKE_INSTALL_DATADIR}/applications")
    install(FILES "${_gen}/${BELTNAV_APP_ID}.metainfo.xml"
            DESTINATION "${CMAKE_INSTALL_DATADIR}/metainfo")

    set(_svg "${PROJECT_SOURCE_DIR}/resources/icons/beltnav.svg")
    install(FILES "${_svg}" DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps"
            RENAME "${BELTNAV_APP_ID}.svg")

    add_executable(beltnav-render-icons render_icons.cpp)
    target_link_libraries(beltnav-render-icons PRIVATE Qt6::Gui Qt6::Svg)
    beltnav_target_defaults(beltnav-render-icons)

    set(_sizes 16 22 24 32 48 64 128 256 512)
    set(_pngs "")
    foreach(_size IN LISTS _sizes)
        list(APPEND _pngs "${_gen}/icons/${_size}x${_size}/apps/${BELTNAV_APP_ID}.png")
    endforeach()
    add_custom_command(OUTPUT ${_pngs}
        COMMAND beltnav-render-icons "${_svg}" "${_gen}/icons" "${BELTNAV_APP_ID}" ${_sizes}
        DEPENDS beltnav-render-icons "${_svg}"
        COMMENT "Rendering the hicolor PNG icons from beltnav.svg" VERBATIM)
    add_custom_target(beltnav_icons ALL DEPENDS ${_pngs})
    install(DIRECTORY "${_gen}/icons/" DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor"
            FILES_MATCHING PATTERN "*.png")

    # The packaging test's screenshot check (not installed).
    add_executable(beltnav-png-check png_check.cpp)
    target_link_libraries(beltnav-png-check PRIVATE Qt6::Gui)
    beltnav_target_defaults(beltnav-png-check)
endif()

# Man pages and the Debian changelog go in compressed, as Debian policy wants (gzip -n: no
# time stamp, so the package is reproducible).
find_program(BELTNAV_GZIP gzip REQUIRED)
set(_manpages "")
foreach(_prog beltnav beltnav-cli beltnav-sim)
    if(TARGET ${_prog})
        # The page's version and date come from the project and the release date above.
        set(_in "${_gen}/man/${_prog}.1")
        configure_file("${CMAKE_CURRENT_SOURCE_DIR}/${_prog}.1" "${_in}" @ONLY)
        set(_out "${_gen}/man/${_prog}.1.gz")
        add_custom_command(OUTPUT "${_out}"
            COMMAND "${CMAKE_COMMAND}" -E make_directory "${_gen}/man"
            COMMAND "${BELTNAV_GZIP}" -9 -n -c "${_in}" > "${_out}"
            DEPENDS "${_in}" COMMENT "Compressing ${_prog}.1")
        list(APPEND _manpages "${_out}")
    endif()
endforeach()
# beltnav is a native package (its version has no Debian revision), so its Debian-format
# changelog is doc/beltnav/changelog.gz, not changelog.Debian.gz (Debian policy 12.7).
configure_file(changelog.Debian.in "${_gen}/changelog" @ONLY)
add_custom_command(OUTPUT "${_gen}/changelog.gz"
    COMMAND "${BELTNAV_GZIP}" -9 -n -c "${_gen}/changelog" > "${_gen}/changelog.gz"
    DEPENDS "${_gen}/changelog")
add_custom_target(beltnav_package_docs ALL DEPENDS ${_manpages} "${_gen}/changelog.gz")
install(FILES ${_manpages} DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")
install(FILES "${_gen}/changelog.gz" README.Debian copyright DESTINATION "${_doc}")
# The user guide with its screenshots (Help > User guide opens <exe>/../share/doc/beltnav/
# user-guide.md); images/ beside it keeps the guide's relative links working.
install(FILES "${PROJECT_SOURCE_DIR}/docs/user-guide.md" DESTINATION "${_doc}" OPTIONAL)
# Globbed at install time, so the images the test run regenerates are the ones packaged and an
# empty folder never lands in the package.
install(CODE "
    file(GLOB _images \"${PROJECT_SOURCE_DIR}/docs/images/*.png\")
    if(_images)
        file(INSTALL \${_images} DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${_doc}/images\")
    endif()")

# A stripped install (CPack's, or cmake --install --strip) also drops the .comment sections
# (compiler version strings), as Debian's dh_strip does. packaging/ is the last directory
# added, so the programs are installed by the time this runs.
find_program(BELTNAV_OBJCOPY NAMES objcopy)
if(BELTNAV_OBJCOPY)
    install(CODE "
        if(CMAKE_INSTALL_DO_STRIP)
            foreach(_prog beltnav beltnav-cli beltnav-sim)
                set(_file \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/\${_prog}\")
                if(EXISTS \"\${_file}\")
                    execute_process(COMMAND \"${BELTNAV_OBJCOPY}\" --remove-section=.comment
                                            \"\${_file}\" COMMAND_ERROR_IS_FATAL ANY)
                endif()
            endforeach()
        endif()")
endif()

# Examples: the committed ones, plus the recordings resources/CMakeLists.examples.cmake
# generates into ${PROJECT_BINARY_DIR}/examples at build time (when that file exists).
# Their README (what each is, where the real walk comes from, its licence) is documentation,
# so it goes under doc/ (Debian policy 12.3), beside the package's copyright file.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/resources/examples/"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/beltnav/examples" PATTERN "README.md" EXCLUDE)
install(FILES "${PROJECT_SOURCE_DIR}/resources/examples/README.md"
        DESTINATION "${_doc}/examples")
install(DIRECTORY "${PROJECT_BINARY_DIR}/examples/"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/beltnav/examples" OPTIONAL)

# CPack: one Debian package; dependencies come from the binaries (dpkg-shlibdeps).
set(CPACK_PACKAGE_NAME "beltnav")
set(CPACK_PACKAGE_VENDOR "beltnav")
set(CPACK_PACKAGE_CONTACT "${BELTNAV_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "pedestrian dead reckoning workstation for a belt-worn IMU")
set(CPACK_PACKAGE_HOMEPAGE_URL "${BELTNAV_HOMEPAGE}")
set(CPACK_PACKAGE_INSTALL_DIRECTORY "beltnav")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
set(CPACK_GENERATOR "DEB")
set(CPACK_SOURCE_GENERATOR "")
set(CPACK_DEBIAN_FILE_NAME "DEB-DEFAULT")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${BELTNAV_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${BELTNAV_HOMEPAGE}")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "bluez")
# Extended description; CPack puts the summary first, indents the lines and turns the empty
# line into the " ." paragraph separator.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "beltnav connects to a belt-worn ADXL345/ITG3200 module over a Bluetooth serial
link, guides the operator through calibration (temperature bias, six-pose
accelerometer, gyro rate table), detects steps, estimates step length and
heading, and draws the dead-reckoned path on a floor plan. A virtual belt
module with ground truth makes every view work without hardware.

The package holds the workstation (beltnav), the headless tools for batch
tracking, step-length fitting and evaluation (beltnav-cli) and the virtual
module on a pseudo-terminal (beltnav-sim).")
include(CPack)
