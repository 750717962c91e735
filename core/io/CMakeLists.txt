# wavefit::io: file formats and plain-text helpers (Eigen, common's file reading, and zlib's crc32
# for .npz): CSV tables,
# atomic output files, marker data, C3D and TRC, NumPy arrays.
find_package(ZLIB REQUIRED)
file(GLOB WAVEFIT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.h)
wavefit_add_library(io SOURCES ${WAVEFIT_IO_SOURCES} DEPS Eigen3::Eigen)
target_link_libraries(wavefit_io PRIVATE ZLIB::ZLIB)
