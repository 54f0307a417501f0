# The recording crash test runs a writer in a child process and kills it with SIGKILL.
if(TARGET device_recording)
    add_executable(recording_writer_child "${CMAKE_CURRENT_LIST_DIR}/device/recording_writer_child.cpp")
    target_link_libraries(recording_writer_child PRIVATE beltnav::device)
    beltnav_target_defaults(recording_writer_child)
    add_dependencies(device_recording recording_writer_child)
    target_compile_definitions(device_recording PRIVATE
        BELTNAV_RECORDING_WRITER_CHILD="$<TARGET_FILE:recording_writer_child>")
endif()
