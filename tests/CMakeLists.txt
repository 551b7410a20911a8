# Tests: unit and rule tests link the library's objects (internal headers in
# src/), the image tests compare against the scalar reference renderer here.
get_filename_component(DSP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

function(dsp_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DSP_SHARED_DATA="${DSP_SHARED_DATA}")
  target_link_libraries(${name} PRIVATE displace_static)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

dsp_test(test_raster)
# The same rules on the raster loop compiled as the library's AVX2 kernels are.
add_executable(test_raster_avx2 test_raster.c)
target_include_directories(test_raster_avx2 PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_raster_avx2 PRIVATE displace_static)
add_test(NAME test_raster_avx2 COMMAND test_raster_avx2)
set_tests_properties(test_raster_avx2 PROPERTIES SKIP_RETURN_CODE 77)
target_compile_options(test_raster_avx2 PRIVATE -mavx2 -mfma -ffp-contract=fast)
target_compile_definitions(test_raster_avx2 PRIVATE DSP__BUILD_AVX2)
# ... and as the AVX-512 ones (skipped on a CPU without them).
add_executable(test_raster_avx512 test_raster.c)
target_include_directories(test_raster_avx512 PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_raster_avx512 PRIVATE displace_static)
add_test(NAME test_raster_avx512 COMMAND test_raster_avx512)
set_tests_properties(test_raster_avx512 PROPERTIES SKIP_RETURN_CODE 77)
target_compile_options(test_raster_avx512 PRIVATE ${DSP_AVX512_FLAGS} -ffp-contract=fast)
target_compile_definitions(test_raster_avx512 PRIVATE DSP__BUILD_AVX512)
dsp_test(test_units scenes.c)
dsp_test(test_analytic scenes.c)
dsp_test(test_images scenes.c)
# Both read what the library wrote through assimp, linked here (the library
# opens it on first use).
dsp_test(test_mesh scenes.c)
target_include_directories(test_mesh PRIVATE ${TIFF_INCLUDE_DIRS})
target_link_libraries(test_mesh PRIVATE PkgConfig::ASSIMP PkgConfig::TIFF)
dsp_test(test_terrain scenes.c)
target_link_libraries(test_terrain PRIVATE PkgConfig::ASSIMP PkgConfig::GDAL)
target_link_libraries(test_images PRIVATE ZLIB::ZLIB)
dsp_test(test_reference reference.c scenes.c)
dsp_test(test_outputs)
dsp_test(test_spec9)
dsp_test(test_gl reference.c scenes.c)
# The embedder's view: the public header only; EGL for a context of its own.
add_executable(test_embed test_embed.c)
target_include_directories(test_embed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_embed PRIVATE displace_static)
if(EPOXY_FOUND)
  target_link_libraries(test_embed PRIVATE PkgConfig::EPOXY)
  target_compile_definitions(test_embed PRIVATE DSP_TEST_EGL)
endif()
add_test(NAME test_embed COMMAND test_embed)
add_test(NAME test_diskfull COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_diskfull.sh $<TARGET_FILE:displace>)
set_tests_properties(test_diskfull PROPERTIES SKIP_RETURN_CODE 77)
add_executable(make_png make_png.c)
target_link_libraries(make_png PRIVATE ZLIB::ZLIB)
add_test(NAME test_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:displace> ${DSP_SHARED_DATA}
         $<TARGET_FILE:make_png> $<TARGET_FILE:peak_rss> "$<BOOL:${DSP_SANITIZE}>")

# The audio loading lives in the CLI (cli/anim.c), the animation in the library.
add_executable(test_anim test_anim.c ${CMAKE_SOURCE_DIR}/cli/anim.c ${CMAKE_SOURCE_DIR}/cli/lazy_lib.c)
target_include_directories(test_anim PRIVATE ${CMAKE_SOURCE_DIR}/cli ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                           ${SNDFILE_INCLUDE_DIRS})
target_compile_definitions(test_anim PRIVATE ${DSP_SONAMES})
target_link_libraries(test_anim PRIVATE displace_static)
add_test(NAME test_anim COMMAND test_anim)
add_executable(make_wav make_wav.c)
target_link_libraries(make_wav PRIVATE m)
add_test(NAME test_animate COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_animate.sh $<TARGET_FILE:displace>
         $<TARGET_FILE:make_wav>)
add_executable(listen listen.c)
add_test(NAME test_hostile COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.sh $<TARGET_FILE:displace>
         $<TARGET_FILE:make_wav> $<TARGET_FILE:listen>)
add_test(NAME test_install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR}
         ${CMAKE_SOURCE_DIR} ${DSP_SHARED_DATA} "$<$<BOOL:${DSP_SANITIZE}>:-fsanitize=address,undefined>")
add_executable(peak_rss peak_rss.c)
add_test(NAME test_bake COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_bake.sh $<TARGET_FILE:displace>
         $<TARGET_FILE:peak_rss> ${DSP_SHARED_DATA})
add_executable(compare_png compare_png.c reference.c)
target_include_directories(compare_png PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(compare_png PRIVATE displace_static)
add_test(NAME test_view COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_view.sh $<TARGET_FILE:displace>
         $<TARGET_FILE:compare_png>)
set_tests_properties(test_view PROPERTIES SKIP_RETURN_CODE 77)
# The portable kernels too (AVX2 is chosen on this CPU otherwise).
# Every kernel set the CPU has: the default (the widest), AVX2, the portable one.
add_test(NAME test_reference_avx2 COMMAND test_reference)
set_tests_properties(test_reference_avx2 PROPERTIES ENVIRONMENT DISPLACE_CPU=avx2 SKIP_RETURN_CODE 77)
add_test(NAME test_reference_generic COMMAND test_reference)
set_tests_properties(test_reference_generic PROPERTIES ENVIRONMENT DISPLACE_CPU=generic SKIP_RETURN_CODE 77)
add_test(NAME test_terrain_generic COMMAND test_terrain)
set_tests_properties(test_terrain_generic PROPERTIES ENVIRONMENT DISPLACE_CPU=generic)
add_test(NAME test_images_generic COMMAND test_images)
set_tests_properties(test_images_generic PROPERTIES ENVIRONMENT DISPLACE_CPU=generic SKIP_RETURN_CODE 77)
# Mesa's driver (unloaded before LeakSanitizer looks: "unknown module") and
# SDL's dbus leak on their own at exit; our code is leak-checked by every
# other test, these two are checked for memory errors only.
set_tests_properties(test_gl test_view test_embed PROPERTIES ENVIRONMENT
                     "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
