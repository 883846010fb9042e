cmake_minimum_required(VERSION 3.18)
project(a2b VERSION 0.1.0 DESCRIPTION "Audio to body dynamics for animators" LANGUAGES CXX)

# One version for the CLI, the Python module, the add-on and model metadata.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(A2B_PYTHON "Build the _a2b Python module and stage the Blender add-on" ON)
option(A2B_TESTS "Build the GoogleTest suites" ON)
set(A2B_SANITIZE "" CACHE STRING "Sanitizers for a checking build, e.g. address,undefined")
option(A2B_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; see tests/fuzz/run.sh)" OFF)

if(A2B_SANITIZE)
  add_compile_options(-fsanitize=${A2B_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${A2B_SANITIZE})
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -fopenmp-simd)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: a shared library (README.Debian)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
pkg_check_modules(FLUIDSYNTH REQUIRED IMPORTED_TARGET fluidsynth)

configure_file(native/common/version.h.in ${CMAKE_BINARY_DIR}/generated/common/version.h @ONLY)

# The core: one static library per stage folder (DESIGN.md, "Layout and
# boundaries"), a2b_<stage> from native/<stage>/*.cpp, so a file added to a
# folder is picked up with no edit here. The boundary is enforced by the
# include path: a stage's sources see, as `#include "<folder>/…"`, only a tree
# of links (build/include/<stage>/) to its own folder and the folders it may
# use (the transitive closure of A2B_USES_<stage>, as a stage's public headers
# include those of the stages under it). A forbidden include is then "file not
# found" at compile time. The command-line program, the Python module, the
# tests and the benchmarks see every folder (a2b_core).
set(A2B_USES_common)
set(A2B_USES_audio common)
set(A2B_USES_features common)
set(A2B_USES_model common features)
set(A2B_USES_motion common)
set(A2B_USES_rig common)
set(A2B_USES_ik common motion rig)
set(A2B_USES_export common motion rig ik)
set(A2B_USES_pipeline common audio features model motion rig ik export)  # the main job: the stages in order
set(A2B_USES_synth common motion)
set(A2B_USES_draw common)  # one canvas for plots and video frames, if the folder exists: a leaf
set(A2B_USES_train common features model draw)
set(A2B_USES_dataset common audio features model train pipeline)  # ingest decodes through pipeline/
set(A2B_USES_eval common audio features model motion synth train draw)
set(A2B_STAGES common audio features model motion rig ik export pipeline synth draw train dataset eval)

# The folders a stage sees: itself and the closure of what it uses.
function(a2b_visible_folders stage out)
  set(seen ${stage})
  set(unvisited ${A2B_USES_${stage}})
  while(unvisited)
    list(POP_FRONT unvisited next)
    if(NOT next IN_LIST seen)
      list(APPEND seen ${next})
      list(APPEND unvisited ${A2B_USES_${next}})
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

set(A2B_CORE_LIBRARIES)
foreach(stage ${A2B_STAGES})
  file(GLOB sources CONFIGURE_DEPENDS native/${stage}/*.cpp)
  if(NOT sources)
    continue()  # a folder another branch adds (draw/) or none yet
  endif()
  a2b_visible_folders(${stage} folders)
  set(root ${CMAKE_BINARY_DIR}/include/${stage})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root})
  foreach(folder ${folders})
    if(EXISTS ${CMAKE_SOURCE_DIR}/native/${folder})
      file(CREATE_LINK ${CMAKE_SOURCE_DIR}/native/${folder} ${root}/${folder} SYMBOLIC)
    endif()
  endforeach()
  add_library(a2b_${stage} STATIC ${sources})
  target_include_directories(a2b_${stage} PRIVATE ${root} ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(a2b_${stage} PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
  foreach(dep ${A2B_USES_${stage}})
    if(TARGET a2b_${dep})
      target_link_libraries(a2b_${stage} PUBLIC a2b_${dep})
    endif()
  endforeach()
  list(APPEND A2B_CORE_LIBRARIES a2b_${stage})
endforeach()
# The LSTM's pointwise loops compare floats (the exponential's clamp, the
# overflow choice of the gate products). Without AVX-512's masks GCC turns
# those into blends, and so vectorises the loops, only where a comparison may
# not trap: without this flag the AVX2 and baseline clones ran scalar, slower
# than the GEMM beside them. No value changes (a2b never unmasks an FP trap).
set_source_files_properties(native/model/kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
target_link_libraries(a2b_audio PRIVATE PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
target_link_libraries(a2b_synth PRIVATE PkgConfig::FLUIDSYNTH)
target_link_libraries(a2b_export PRIVATE TinyGLTF::TinyGLTF)

# Every stage at once, every folder visible: for the CLI, _a2b, tests, benchmarks.
add_library(a2b_core INTERFACE)
target_include_directories(a2b_core INTERFACE native ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(a2b_core INTERFACE ${A2B_CORE_LIBRARIES})

file(GLOB A2B_CLI_SOURCES CONFIGURE_DEPENDS native/cli/*.cpp)
add_executable(a2b ${A2B_CLI_SOURCES})
target_link_libraries(a2b PRIVATE a2b_core)

if(A2B_PYTHON)
  # _a2b is built for Debian's /usr/bin/python3 (3.11), the Python that
  # Debian's Blender runs; the bpy 4.5/5.0 wheels are cp311 and load it too.
  if(NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 REQUIRED CONFIG)
  file(GLOB A2B_PYTHON_SOURCES CONFIGURE_DEPENDS native/python/*.cpp)
  pybind11_add_module(_a2b ${A2B_PYTHON_SOURCES})
  target_link_libraries(_a2b PRIVATE a2b_core)

  # Stage the add-on: its Python files plus the compiled module (DESIGN.md,
  # "The Blender add-on"), and zip it. Tests load the staged folder.
  set(A2B_ADDON_STAGE ${CMAKE_BINARY_DIR}/addon/a2b_blender)
  string(REPLACE "." "" A2B_PY_TAG "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
  set(A2B_ADDON_ZIP ${CMAKE_BINARY_DIR}/a2b_blender-${PROJECT_VERSION}-linux-x64-py${A2B_PY_TAG}.zip)
  file(GLOB_RECURSE A2B_ADDON_FILES CONFIGURE_DEPENDS
    ${CMAKE_SOURCE_DIR}/addon/a2b_blender/*.py ${CMAKE_SOURCE_DIR}/addon/a2b_blender/*.pyi
    ${CMAKE_SOURCE_DIR}/addon/a2b_blender/*.toml ${CMAKE_SOURCE_DIR}/rigs/*.json
    ${CMAKE_SOURCE_DIR}/models/*.safetensors)
  add_custom_command(OUTPUT ${A2B_ADDON_ZIP}
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_SOURCE_DIR}/addon/a2b_blender -DSTAGE=${A2B_ADDON_STAGE}
      -DMODULE=$<TARGET_FILE:_a2b> -DZIP=${A2B_ADDON_ZIP} -DVERSION=${PROJECT_VERSION}
      -DPYTHON=${Python_VERSION} "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
      -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/stage_addon.cmake
    DEPENDS _a2b ${A2B_ADDON_FILES} ${CMAKE_SOURCE_DIR}/cmake/stage_addon.cmake
    COMMENT "Staging the add-on in ${A2B_ADDON_STAGE} and zipping it")
  add_custom_target(stage_addon ALL DEPENDS ${A2B_ADDON_ZIP})
endif()

if(A2B_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB A2B_TEST_SOURCES CONFIGURE_DEPENDS tests/native/*.cpp)
  add_executable(a2b_tests ${A2B_TEST_SOURCES})
  target_link_libraries(a2b_tests PRIVATE a2b_core GTest::gtest_main PkgConfig::SNDFILE)
  target_compile_definitions(a2b_tests PRIVATE A2B_CLI="$<TARGET_FILE:a2b>")
  add_dependencies(a2b_tests a2b)
  include(GoogleTest)
  gtest_discover_tests(a2b_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(A2B_TESTS OR A2B_FUZZ)
  add_subdirectory(tests/fuzz)  # fuzzing harnesses; their corpora replayed as tests
endif()

file(GLOB A2B_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${A2B_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE a2b_core)
endforeach()
