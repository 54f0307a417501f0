# Google Benchmark programs, one per bench/bench_*.cpp. Figures are printed, never asserted.
file(GLOB _benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(_src IN LISTS _benches)
    get_filename_component(_stem "${_src}" NAME_WE)
    add_executable(${_stem} "${_src}")
    target_link_libraries(${_stem} PRIVATE benchmark::benchmark beltnav::core)
    if(_stem MATCHES "^bench_device" AND TARGET beltnav::device)
        target_link_libraries(${_stem} PRIVATE beltnav::device)
    endif()
    target_compile_definitions(${_stem} PRIVATE
        BELTNAV_SHARED_DATA_DIR="${BELTNAV_SHARED_DATA_DIR}")
    beltnav_target_defaults(${_stem})
endforeach()
