# Example recordings, generated at build time by the simulator (beltnav-cli simulate), so they
# are deterministic (fixed seed, fixed header time) and never go stale. Output:
# ${PROJECT_BINARY_DIR}/examples/ (installed with resources/examples/* by packaging/).
# Included from app/CMakeLists.txt once beltnav-cli exists.
if(NOT TARGET beltnav-cli)
    return()
endif()

set(BELTNAV_EXAMPLES_BUILD_DIR "${PROJECT_BINARY_DIR}/examples")
set(_scenarios "${PROJECT_BINARY_DIR}/example-scenarios")
file(MAKE_DIRECTORY "${BELTNAV_EXAMPLES_BUILD_DIR}" "${_scenarios}")

# The rate-table half of a calibration session: the z axis turned on a vertical table.
file(CONFIGURE OUTPUT "${_scenarios}/calibration-rate-table-z.json" CONTENT [[{
  "name": "rate table, z axis", "kind": "rate_table", "rate_hz": 100, "seed": "1",
  "errors": "typical",
  "rate_table": {"axis": [0, 0, 1], "accel_dps2": 200, "rest_s": 5,
                 "steps": [{"rate_dps": 100, "duration_s": 10}, {"rate_dps": -100, "duration_s": 10},
                           {"rate_dps": 300, "duration_s": 10}, {"rate_dps": -300, "duration_s": 10}]}
}
]])

# beltnav_example(<name> <scenario> [extra simulate args...]): NAME.bnrec and NAME.truth.json.
set(_outputs)
function(beltnav_example name scenario)
    set(_rec "${BELTNAV_EXAMPLES_BUILD_DIR}/${name}.bnrec")
    set(_truth "${BELTNAV_EXAMPLES_BUILD_DIR}/${name}.truth.json")
    set(_extra_out)
    set(_args ${ARGN})
    list(FIND _args --calibration-out _i)
    if(NOT _i EQUAL -1)
        math(EXPR _j "${_i} + 1")
        list(GET _args ${_j} _cal)
        list(APPEND _extra_out "${_cal}")
    endif()
    set(_deps beltnav-cli)
    if(EXISTS "${scenario}")
        list(APPEND _deps "${scenario}")
    endif()
    add_custom_command(
        OUTPUT "${_rec}" "${_truth}" ${_extra_out}
        COMMAND beltnav-cli simulate "${scenario}" --seed 1 --out "${_rec}" --truth "${_truth}"
                ${ARGN}
        DEPENDS ${_deps}
        COMMENT "Simulating example ${name}"
        VERBATIM)
    set(_outputs ${_outputs} "${_rec}" "${_truth}" ${_extra_out} PARENT_SCOPE)
endfunction()

# A calibration session (six still poses, then the rate table) on the unit of seed 1, whose
# true calibration goes beside it; the walks use the same unit, so that calibration fits them.
beltnav_example(calibration-six-poses six-poses
                --calibration-out "${BELTNAV_EXAMPLES_BUILD_DIR}/example-calibration.json")
beltnav_example(calibration-rate-table-z "${_scenarios}/calibration-rate-table-z.json")
# The paper's walks: the 25.2 m x 7 m rectangle (the example floor plan's corridor) and the
# 14.7 m straight line.
beltnav_example(walk-rectangle rectangle)
beltnav_example(walk-line line)

# The simulated walker's K, fitted the paper's way on the 14.7 m line walk (calibrated with the
# unit's calibration), so the example rectangle replays with a walker calibrated once instead of
# the population default K.
set(_walker "${BELTNAV_EXAMPLES_BUILD_DIR}/example-walker.json")
add_custom_command(
    OUTPUT "${_walker}" "${BELTNAV_EXAMPLES_BUILD_DIR}/example-walker-fit.json"
    COMMAND beltnav-cli fit-k --distance 14.7 "${BELTNAV_EXAMPLES_BUILD_DIR}/walk-line.bnrec"
            --calibration "${BELTNAV_EXAMPLES_BUILD_DIR}/example-calibration.json" --fixed
            --name "Example walker (simulated)" --profile-out "${_walker}" --json
            "${BELTNAV_EXAMPLES_BUILD_DIR}/example-walker-fit.json"
    DEPENDS beltnav-cli "${BELTNAV_EXAMPLES_BUILD_DIR}/walk-line.bnrec"
            "${BELTNAV_EXAMPLES_BUILD_DIR}/example-calibration.json"
    COMMENT "Fitting the example walker's K on the line walk"
    VERBATIM)
list(APPEND _outputs "${_walker}")

# The bundled real walk as a recording, so File > Open Example replays it (the replay reads
# beltnav recordings): quantised with the belt's datasheet scales, identity calibration in the
# header. Its truth stays beside the CSV in resources/examples.
set(_real_csv "${PROJECT_SOURCE_DIR}/resources/examples/real-walk-ha001-test5.csv")
set(_real_rec "${BELTNAV_EXAMPLES_BUILD_DIR}/real-walk-ha001-test5.bnrec")
add_custom_command(
    OUTPUT "${_real_rec}"
    COMMAND beltnav-cli import "${_real_csv}" --out "${_real_rec}"
    DEPENDS beltnav-cli "${_real_csv}"
    COMMENT "Importing the bundled real walk as a recording"
    VERBATIM)
list(APPEND _outputs "${_real_rec}")

add_custom_target(beltnav_examples ALL DEPENDS ${_outputs})

# Where the programs look for examples in the build tree (device/example_files.h).
set_property(SOURCE "${PROJECT_SOURCE_DIR}/device/src/example_files.cpp"
             DIRECTORY "${PROJECT_SOURCE_DIR}/device" APPEND PROPERTY COMPILE_DEFINITIONS
             "BELTNAV_BUILD_EXAMPLES_DIR=\"${BELTNAV_EXAMPLES_BUILD_DIR}\""
             "BELTNAV_SOURCE_EXAMPLES_DIR=\"${PROJECT_SOURCE_DIR}/resources/examples\""
             "BELTNAV_SOURCE_USER_GUIDE=\"${PROJECT_SOURCE_DIR}/docs/user-guide.md\"")

# Tests that read the examples build them first (tests/ is added after app/).
function(beltnav_wire_example_tests)
    foreach(_t device_example_files widgets_user_guide widgets_welcome)
        if(TARGET ${_t})
            add_dependencies(${_t} beltnav_examples)
        endif()
    endforeach()
    if(TARGET widgets_user_guide)
        target_compile_definitions(widgets_user_guide PRIVATE
            BELTNAV_USER_GUIDE_MD="${PROJECT_SOURCE_DIR}/docs/user-guide.md")
    endif()
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL beltnav_wire_example_tests)
