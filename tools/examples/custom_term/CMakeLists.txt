# An application outside the wavefit tree: its own residual term, fitted with the installed
# library. Configure against an installed wavefit:
#   cmake -S tools/examples/custom_term -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
cmake_minimum_required(VERSION 3.16)
project(wavefit_custom_term LANGUAGES CXX)
find_package(wavefit REQUIRED)
add_executable(custom_term custom_term.cc)
target_compile_features(custom_term PRIVATE cxx_std_17)
target_compile_options(custom_term PRIVATE -Wall -Wextra)
target_link_libraries(custom_term PRIVATE wavefit::fit)
