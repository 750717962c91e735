# wavefit::basis: endpoint-interpolating B-splines and semiorthogonal B-spline wavelets (Eigen only).
file(GLOB WAVEFIT_BASIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
wavefit_add_library(basis SOURCES ${WAVEFIT_BASIS_SOURCES} DEPS Eigen3::Eigen)
