# Optional test folders, included by tests/CMakeLists.txt.
if(BELTNAV_FUZZ)
    add_subdirectory(fuzz)
endif()
