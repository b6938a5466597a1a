# liggghts-pcdd: Debian's LIGGGHTS (libliggghts) plus the toolkit's styles.
cmake_minimum_required(VERSION 3.18)
project(liggfoam_liggghts_plugin LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
find_path(LIGGGHTS_INCLUDE_DIR lammps.h PATH_SUFFIXES liggghts REQUIRED
          DOC "LIGGGHTS headers (Debian: libliggghts-dev)")
find_library(LIGGGHTS_LIBRARY NAMES liggghts REQUIRED
             DOC "LIGGGHTS library (Debian: libliggghts-dev)")

# The drag family (physics.md 3.2a): one file per law and per correction.
set(DRAG_SOURCES
  src/drag_laws.cpp src/drag_law_study.cpp src/drag_law_wen_yu.cpp src/drag_law_gidaspow.cpp
  src/drag_law_di_felice.cpp src/drag_law_beetstra.cpp
  src/drag_corrections.cpp src/drag_correction_emms.cpp src/drag_correction_filtered.cpp
  src/drag_choice.cpp)

set(LIGGFOAM_BIN_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../build/bin"
    CACHE PATH "where liggghts-pcdd is written")

add_executable(liggghts-pcdd
  src/main.cpp
  src/style_registry.cpp
  src/pair_vdw_hamaker.cpp
  src/near_pair_list.cpp
  src/fix_wall_vdw.cpp
  src/fix_pcdd_drag.cpp
  src/fix_pcdd_drag_neighbourhood.cpp
  src/fix_pcdd_drag_forces.cpp
  src/fix_riser_feed.cpp
  src/fix_couple_socket.cpp
  ${DRAG_SOURCES}
  src/gas_field.cpp
)
target_include_directories(liggghts-pcdd SYSTEM PRIVATE ${LIGGGHTS_INCLUDE_DIR})
# The parts shared with pcddFoam (grid geometry, interpolation, protocol).
target_include_directories(liggghts-pcdd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../coupling/include)
# -fno-math-errno: sqrt in the neighbourhood and drag loops is one
# instruction, without a check and call for errno (nothing reads it).
# -ffp-contract=off: no fused multiply-adds, which the AVX-512 versions of
# the batch loops could otherwise use, so that every version of a loop
# rounds as the SSE2 baseline does (the same bits on every processor).
set(LIGGFOAM_PLUGIN_FLAGS -Wall -Wextra -Wno-unused-parameter -fno-math-errno -ffp-contract=off)
target_compile_options(liggghts-pcdd PRIVATE ${LIGGFOAM_PLUGIN_FLAGS})
target_link_libraries(liggghts-pcdd PRIVATE ${LIGGGHTS_LIBRARY} MPI::MPI_CXX)
set_target_properties(liggghts-pcdd PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${LIGGFOAM_BIN_DIR}")

# Test harness: the drag family alone, checked against the reference kernels by pytest.
add_executable(drag_law_check tests/drag_law_check.cpp ${DRAG_SOURCES})
target_include_directories(drag_law_check PRIVATE src)
target_compile_options(drag_law_check PRIVATE ${LIGGFOAM_PLUGIN_FLAGS})
set_target_properties(drag_law_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/../build/tests")

# Test harness: the C++ protocol code, checked against the Python one by pytest.
add_executable(frame_check tests/frame_check.cpp)
target_include_directories(frame_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../coupling/include)
set_target_properties(frame_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/../build/tests")

# Fuzz harness: the C++ protocol end under AddressSanitizer and UBSan
# (tests/test_protocol_fuzz.py feeds it malformed frames).
add_executable(frame_fuzz tests/frame_fuzz.cpp)
target_include_directories(frame_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../coupling/include)
target_compile_options(frame_fuzz PRIVATE -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
target_link_options(frame_fuzz PRIVATE -fsanitize=address,undefined)
target_link_libraries(frame_fuzz PRIVATE pthread)
set_target_properties(frame_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/../build/tests")
