cmake_minimum_required(VERSION 3.18)
project(displace VERSION 0.2.0 LANGUAGES C)
include(GNUInstallDirs)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(DSP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DSP_FUZZ "Build the libFuzzer harnesses (clang; implies ASan + UBSan)" OFF)
option(DSP_TSAN "Build with ThreadSanitizer (the thread tests: make test-tsan)" OFF)

# -Wno-psabi: core/simd.h passes 32-byte vectors between static functions,
# which never cross an ABI boundary, in the portable build too.
add_compile_options(-Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wno-psabi
                    -fno-math-errno -fno-trapping-math)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(DSP_SANITIZE OR DSP_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DSP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(DSP_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(EPOXY IMPORTED_TARGET epoxy)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SDL2 IMPORTED_TARGET sdl2)

# assimp, libtiff, libsndfile and SDL2 are opened on first use
# (src/core/dynlib.h): compiled against their headers, loaded by the soname
# of the library found here, never linked.
function(dsp_soname define module)
  find_library(lib_${module} NAMES ${${module}_LIBRARIES} HINTS ${${module}_LIBRARY_DIRS} NO_CACHE)
  execute_process(COMMAND objdump -p ${lib_${module}} OUTPUT_VARIABLE dump ERROR_QUIET)
  string(REGEX MATCH "SONAME +([^ \n]+)" found "${dump}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "no soname found for ${module} (${lib_${module}})")
  endif()
  set(DSP_SONAMES ${DSP_SONAMES} ${define}="${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
dsp_soname(DSP_SONAME_ASSIMP ASSIMP)
dsp_soname(DSP_SONAME_TIFF TIFF)
dsp_soname(DSP_SONAME_SNDFILE SNDFILE)
pkg_check_modules(GDAL REQUIRED IMPORTED_TARGET gdal)
dsp_soname(DSP_SONAME_GDAL GDAL)
pkg_check_modules(SDL2_TTF IMPORTED_TARGET SDL2_ttf)
if(SDL2_FOUND)
  dsp_soname(DSP_SONAME_SDL2 SDL2)
endif()
if(SDL2_TTF_FOUND)
  dsp_soname(DSP_SONAME_SDL2_TTF SDL2_TTF)
endif()
# The viewer's on-screen display draws with this font (fonts-dejavu-core).
set(DSP_FONT /usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf CACHE FILEPATH "the font of displace view's overlay")

# The library, folder by pipeline stage: load -> displace -> vertex -> bin ->
# raster -> shade -> output; core/ holds maths, errors and the thread pool.
set(DSP_SOURCES
  src/core/content_key.c src/core/dynlib.c src/core/error.c src/core/file.c src/core/limits.c src/core/mathx.c src/core/pool.c
  src/load/image.c src/load/image_buffer.c src/load/png.c src/load/jpeg.c src/load/hdr.c src/load/tiff.c src/load/gdal.c src/load/exr.c
  src/assets/builtin.c
  src/displace/grid.c src/displace/surface.c
  src/vertex/vertex.c src/vertex/vertex_stage.c
  src/bin/bin.c
  src/raster/raster.c src/raster/mask.c
  src/sample/sample.c src/shade/shade.c src/shade/shade_row.c
  src/output/atomic.c src/output/png_write.c src/output/jpeg_write.c src/output/exr_write.c src/output/image_write.c src/output/mesh_write.c
  src/mesh/mesh_load.c src/mesh/mesh_io.c src/mesh/gltf_check.c src/mesh/ply_check.c src/mesh/subdiv.c src/terrain/terrain.c src/terrain/tin.c src/bake/bake.c
  src/scene.c src/kernels.c src/frame.c src/render.c src/cpu/cpu_backend.c src/anim/animation.c
  src/gl/shader_source.c)

# The OpenGL backend needs libepoxy (EGL + GL loading); without it a stub refuses.
if(EPOXY_FOUND)
  list(APPEND DSP_SOURCES src/gl/gl_backend.c src/gl/gl_context_egl.c)
else()
  list(APPEND DSP_SOURCES src/gl/gl_none.c)
  message(STATUS "libepoxy not found: the OpenGL backend is left out")
endif()
add_library(displace_objects OBJECT ${DSP_SOURCES})
# The kernels again, for AVX2 + FMA and for AVX-512; chosen at run time
# (src/kernels.c).
set(DSP_KERNEL_SOURCES src/vertex/vertex_stage.c src/raster/raster.c src/shade/shade_row.c src/terrain/tin.c)
add_library(displace_avx2 OBJECT ${DSP_KERNEL_SOURCES})
add_library(displace_avx512 OBJECT ${DSP_KERNEL_SOURCES})
# -ffp-contract=fast: a * b + c as one FMA, which C11 mode leaves off; the
# portable build keeps separate roundings (all are checked to the SPEC).
target_compile_options(displace_avx2 PRIVATE -mavx2 -mfma -ffp-contract=fast)
target_compile_definitions(displace_avx2 PRIVATE DSP__BUILD_AVX2)
set(DSP_AVX512_FLAGS -mavx2 -mfma -mavx512f -mavx512vl -mavx512bw -mavx512dq)
target_compile_options(displace_avx512 PRIVATE ${DSP_AVX512_FLAGS} -ffp-contract=fast)
target_compile_definitions(displace_avx512 PRIVATE DSP__BUILD_AVX512)
# The triangulator keeps separate roundings in both builds: its candidate
# search compares errors computed twice bit for bit, and both builds give the
# same mesh.
set_source_files_properties(src/terrain/tin.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
foreach(obj displace_objects displace_avx2 displace_avx512)
  set_target_properties(${obj} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_definitions(${obj} PRIVATE ${DSP_SONAMES})
  target_include_directories(${obj} PUBLIC include PRIVATE src ${PNG_INCLUDE_DIRS} ${JPEG_INCLUDE_DIRS}
                             ${ASSIMP_INCLUDE_DIRS} ${TIFF_INCLUDE_DIRS} ${OPENEXR_INCLUDE_DIRS} ${EPOXY_INCLUDE_DIRS}
                             ${GDAL_INCLUDE_DIRS})
endforeach()

set(DSP_OBJECTS $<TARGET_OBJECTS:displace_objects> $<TARGET_OBJECTS:displace_avx2> $<TARGET_OBJECTS:displace_avx512>)
add_library(displace_static STATIC ${DSP_OBJECTS})
add_library(displace_shared SHARED ${DSP_OBJECTS})
# The static library passes its dependencies on (who links it needs them);
# the shared one keeps them private and exports only the public dsp_ names.
set(DSP_DEPS PNG::PNG JPEG::JPEG PkgConfig::OPENEXR PkgConfig::CJSON meshoptimizer::meshoptimizer Threads::Threads
    m ${CMAKE_DL_LIBS})
if(EPOXY_FOUND)
  list(APPEND DSP_DEPS PkgConfig::EPOXY)
endif()
foreach(lib displace_static displace_shared)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME displace)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(displace_static PUBLIC ${DSP_DEPS})
target_link_libraries(displace_shared PRIVATE ${DSP_DEPS})
set_target_properties(displace_shared PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME displace
                      LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/displace.map)
target_link_options(displace_shared PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/displace.map)

add_executable(displace cli/main.c cli/options.c cli/scene_file.c cli/anim.c cli/render.c cli/animate.c cli/bake.c
               cli/bench.c cli/lazy_lib.c)
# The program is built on the public API alone: no include path into src/
# (test_install.sh builds it against the installed library too).
target_link_libraries(displace PRIVATE displace_static PkgConfig::CJSON)
target_include_directories(displace PRIVATE ${SNDFILE_INCLUDE_DIRS})
target_compile_definitions(displace PRIVATE ${DSP_SONAMES})
if(SDL2_FOUND AND SDL2_TTF_FOUND)
  target_sources(displace PRIVATE cli/view.c cli/view_panel.c cli/overlay.c)
  target_include_directories(displace PRIVATE ${SDL2_INCLUDE_DIRS} ${SDL2_TTF_INCLUDE_DIRS})
  target_compile_definitions(displace PRIVATE DSP_FONT="${DSP_FONT}")
else()
  target_sources(displace PRIVATE cli/view_none.c)
  message(STATUS "SDL2 or SDL2_ttf not found: displace view is left out")
endif()
# The stubs this build does not link are compiled all the same (an object
# library nothing uses), so that they keep up with what they stand in for.
set(DSP_STUBS)
if(EPOXY_FOUND)
  list(APPEND DSP_STUBS src/gl/gl_none.c)
endif()
if(SDL2_FOUND AND SDL2_TTF_FOUND)
  list(APPEND DSP_STUBS cli/view_none.c)
endif()
if(DSP_STUBS)
  add_library(displace_stubs OBJECT ${DSP_STUBS})
  target_include_directories(displace_stubs PRIVATE include src cli)
endif()

# Install: the program, both libraries, the header, pkg-config files
# (displace: the shared library, with an rpath to it so a program runs from
# any prefix; displace-static: libdisplace.a and what it needs) and a CMake
# package (find_package(displace CONFIG) gives displace::displace and
# displace::displace_static).
set(DSP_PC_REQUIRES "libpng libjpeg OpenEXR libcjson zlib")
set(DSP_PC_EPOXY_NOTE "")
if(EPOXY_FOUND)
  string(APPEND DSP_PC_REQUIRES " epoxy")
  set(DSP_PC_EPOXY_NOTE ", epoxy")
endif()
file(RELATIVE_PATH DSP_PC_UP "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
file(RELATIVE_PATH DSP_LIB_TO_INCLUDE "${CMAKE_INSTALL_FULL_LIBDIR}" "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
configure_file(cmake/displace.pc.in displace.pc @ONLY)
configure_file(cmake/displace-static.pc.in displace-static.pc @ONLY)
configure_file(cmake/displaceConfig.cmake.in displaceConfig.cmake @ONLY)
include(CMakePackageConfigHelpers)
write_basic_package_version_file(displaceConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(TARGETS displace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS displace_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS displace_shared EXPORT displaceTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/displace.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/displace.pc ${CMAKE_CURRENT_BINARY_DIR}/displace-static.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(EXPORT displaceTargets NAMESPACE displace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/displace)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/displaceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/displaceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/displace)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/displace)
# Man pages from the program's own --help; bash completion from its flag table.
set(DSP_MAN displace displace-render displace-animate displace-view displace-bake displace-bench)
list(TRANSFORM DSP_MAN PREPEND ${CMAKE_CURRENT_BINARY_DIR}/man/ OUTPUT_VARIABLE DSP_MAN_FILES)
list(TRANSFORM DSP_MAN_FILES APPEND .1)
add_custom_command(OUTPUT ${DSP_MAN_FILES}
                   COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/man.sh $<TARGET_FILE:displace> ${CMAKE_CURRENT_BINARY_DIR}/man
                   DEPENDS displace ${CMAKE_CURRENT_SOURCE_DIR}/scripts/man.sh VERBATIM)
add_custom_target(man ALL DEPENDS ${DSP_MAN_FILES})
install(FILES ${DSP_MAN_FILES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES scripts/displace.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME displace)

# The examples are built with everything else, so they keep compiling.
foreach(ex render_frame bake_terrain own_buffers animate_loop)
  add_executable(example_${ex} examples/${ex}.c)
  target_link_libraries(example_${ex} PRIVATE displace_shared m)
endforeach()

enable_testing()
if(NOT DSP_FUZZ)
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
