# beltnav_device: wire protocol codec, transports (serial, replay, virtual module), recordings
# and the virtual belt module. The codec and simulator models are plain C++; transports use
# QtCore and QtSerialPort.
file(GLOB BELTNAV_DEVICE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB BELTNAV_DEVICE_HEADERS CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/include/beltnav/device/*.h")
if(BELTNAV_DEVICE_SOURCES)
    add_library(beltnav_device STATIC ${BELTNAV_DEVICE_SOURCES} ${BELTNAV_DEVICE_HEADERS})
    set_target_properties(beltnav_device PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)
    target_include_directories(beltnav_device PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
    target_link_libraries(beltnav_device PUBLIC beltnav::core Qt6::Core Qt6::SerialPort)
    add_library(beltnav::device ALIAS beltnav_device)
    beltnav_target_defaults(beltnav_device)
endif()
