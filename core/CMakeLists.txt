# beltnav_core: the PDR algorithms. No Qt dependency: this target links only Eigen and the
# standard library, and the check below fails the build if that ever changes.
file(GLOB BELTNAV_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB BELTNAV_CORE_HEADERS CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/include/beltnav/core/*.h")
add_library(beltnav_core STATIC ${BELTNAV_CORE_SOURCES} ${BELTNAV_CORE_HEADERS})
add_library(beltnav::core ALIAS beltnav_core)
target_include_directories(beltnav_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(beltnav_core PUBLIC Eigen3::Eigen)
target_compile_features(beltnav_core PUBLIC cxx_std_20)
set_target_properties(beltnav_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
beltnav_target_defaults(beltnav_core)

# Proof that core stays Qt-free: no Qt target may appear among its link libraries, and no
# source may include a Qt header.
get_target_property(_core_libs beltnav_core LINK_LIBRARIES)
foreach(_lib IN LISTS _core_libs)
    if(_lib MATCHES "Qt")
        message(FATAL_ERROR "beltnav_core must not link Qt (found ${_lib})")
    endif()
endforeach()
foreach(_src IN LISTS BELTNAV_CORE_SOURCES BELTNAV_CORE_HEADERS)
    file(STRINGS "${_src}" _qt_includes REGEX "#include[ \t]*[<\"]Q")
    if(_qt_includes)
        message(FATAL_ERROR "beltnav_core must not include Qt headers: ${_src}")
    endif()
endforeach()
