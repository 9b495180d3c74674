# Every .cpp here belongs to the one library; globbing keeps parallel work from colliding on this file.
file(GLOB EDGEP4_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(edgep4lib STATIC ${EDGEP4_LIB_SOURCES})
target_include_directories(edgep4lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(edgep4lib PUBLIC EDGEP4_VERSION="${PROJECT_VERSION}")
target_link_libraries(edgep4lib PUBLIC nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen PkgConfig::PCAP)
include(${PROJECT_SOURCE_DIR}/cmake/EmbedTemplates.cmake)
