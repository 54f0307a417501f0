# Per-target build settings: warnings, optional sanitizers. Never set through global flags.
add_library(beltnav_build_options INTERFACE)
add_library(beltnav::build_options ALIAS beltnav_build_options)
target_compile_options(beltnav_build_options INTERFACE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion
        -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual>)
if(BELTNAV_WERROR)
    target_compile_options(beltnav_build_options INTERFACE -Werror)
endif()
if(BELTNAV_SANITIZE)
    target_compile_options(beltnav_build_options INTERFACE
        -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(beltnav_build_options INTERFACE -fsanitize=address,undefined)
elseif(BELTNAV_HARDENING AND NOT BELTNAV_FUZZ)
    # Debian's hardening flags (dpkg-buildflags with hardening=+all): stack protector, fortified
    # libc calls where the optimiser can see buffer sizes (not at -O0, where glibc warns),
    # read-only relocations resolved at start-up. Not with sanitizers, which replace these checks.
    target_compile_options(beltnav_build_options INTERFACE
        -fstack-protector-strong -Wformat -Werror=format-security
        $<$<NOT:$<CONFIG:Debug>>:-U_FORTIFY_SOURCE -D_FORTIFY_SOURCE=2>)
    target_link_options(beltnav_build_options INTERFACE LINKER:-z,relro LINKER:-z,now)
endif()

# beltnav_target_defaults(<target>): the settings every beltnav target carries.
function(beltnav_target_defaults target)
    target_link_libraries(${target} PRIVATE beltnav::build_options)
endfunction()

# beltnav_add_qtest(<name> SOURCES ... LIBS ...): one Qt Test executable registered with CTest,
# run on the offscreen platform with test-mode settings.
function(beltnav_add_qtest name)
    cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    set_target_properties(${name} PROPERTIES AUTOMOC ON)
    target_link_libraries(${name} PRIVATE Qt6::Test beltnav::test_support ${ARG_LIBS})
    beltnav_target_defaults(${name})
    add_test(NAME ${name} COMMAND ${name})
    if(NOT ARG_TIMEOUT)
        set(ARG_TIMEOUT 300)
    endif()
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
        ENVIRONMENT "QT_QPA_PLATFORM=offscreen;BELTNAV_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output"
        LABELS "${ARG_LABELS}")
endfunction()
