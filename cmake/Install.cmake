# `cmake --install build --prefix P`: the libraries, the public headers (include/rtwave/), the rtwave
# tool, the built-in programs' WGSL (share/rtwave/programs/), the pinned Dawn build it runs on (lib/rtwave/), and a CMake package exporting rtwave::rtwave
# (find_package(rtwave)) plus a pkg-config file (rtwave.pc).
include(CMakePackageConfigHelpers)

set(RTWAVE_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/rtwave")
get_filename_component(RTWAVE_WEBGPU_NAME "${RTWAVE_WEBGPU_LIBRARY}" NAME)

install(TARGETS rtwave rtwave_core EXPORT rtwaveTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS rtwave_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/rtwave DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES "${RTWAVE_WEBGPU_LIBRARY}" DESTINATION ${CMAKE_INSTALL_LIBDIR}/rtwave)
# The built-in programs' sources (also embedded in the library: rtwave/programs.h), to read and copy.
install(FILES examples/triangle/triangle.wgsl examples/stress/stress.wgsl examples/sponza/sponza.wgsl
              examples/pathtracer/pathtracer.wgsl DESTINATION ${CMAKE_INSTALL_DATADIR}/rtwave/programs)
install(EXPORT rtwaveTargets NAMESPACE rtwave:: DESTINATION ${RTWAVE_CMAKE_DIR})
# rtwave_core and rtwave are the names inside the build; users write rtwave::rtwave.
set_target_properties(rtwave_core PROPERTIES EXPORT_NAME core)

configure_package_config_file(cmake/rtwaveConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/rtwaveConfig.cmake"
                              INSTALL_DESTINATION ${RTWAVE_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/rtwaveConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/rtwaveConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/rtwaveConfigVersion.cmake"
        DESTINATION ${RTWAVE_CMAKE_DIR})

file(RELATIVE_PATH RTWAVE_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
configure_file(cmake/rtwave.pc.in "${CMAKE_CURRENT_BINARY_DIR}/rtwave.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/rtwave.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
