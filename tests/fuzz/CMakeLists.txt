# libFuzzer targets (-DBELTNAV_FUZZ=ON with clang). The codec sources are compiled in directly
# so only they carry the fuzzer instrumentation, and no Qt is involved.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BELTNAV_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(_codec "${PROJECT_SOURCE_DIR}/device/src")
add_executable(fuzz_frame_decoder fuzz_frame_decoder.cpp
    "${_codec}/frame_decoder.cpp" "${_codec}/frame_encoder.cpp" "${_codec}/protocol.cpp")
target_include_directories(fuzz_frame_decoder PRIVATE "${PROJECT_SOURCE_DIR}/device/include")
target_compile_options(fuzz_frame_decoder PRIVATE
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
beltnav_target_defaults(fuzz_frame_decoder)
