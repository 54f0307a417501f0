# beltnav_widgets: Qt Widgets and QCustomPlot views. No algorithm lives here: views observe
# device/ and core/ objects and draw what they expose.
file(GLOB BELTNAV_WIDGETS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB BELTNAV_WIDGETS_HEADERS CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/include/beltnav/widgets/*.h")
add_library(beltnav_widgets STATIC ${BELTNAV_WIDGETS_SOURCES} ${BELTNAV_WIDGETS_HEADERS}
            "${PROJECT_SOURCE_DIR}/resources/beltnav.qrc")
set_target_properties(beltnav_widgets PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(beltnav_widgets PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(beltnav_widgets PUBLIC beltnav::device Qt6::Widgets Qt6::PrintSupport
                      Qt6::Svg QCustomPlotQt6::QCustomPlotQt6)
target_compile_definitions(beltnav_widgets PUBLIC
    BELTNAV_VERSION="${PROJECT_VERSION}" BELTNAV_APP_ID="${BELTNAV_APP_ID}")
add_library(beltnav::widgets ALIAS beltnav_widgets)
beltnav_target_defaults(beltnav_widgets)
