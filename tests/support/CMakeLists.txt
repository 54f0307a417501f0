# Shared test helpers: data locations, fuzzy compares, readers for the shared real walks.
add_library(beltnav_test_support STATIC test_support.cpp test_support.h)
add_library(beltnav::test_support ALIAS beltnav_test_support)
target_include_directories(beltnav_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(beltnav_test_support PUBLIC Qt6::Core Qt6::Test beltnav::core)
target_compile_definitions(beltnav_test_support PUBLIC
    BELTNAV_SHARED_DATA_DIR="${BELTNAV_SHARED_DATA_DIR}"
    BELTNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
beltnav_target_defaults(beltnav_test_support)
