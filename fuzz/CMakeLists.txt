# The fuzz harnesses. Always: each harness with replay.c as a plain program,
# run by CTest over its seed corpus and its regressions (under ASan + UBSan
# in the sanitizer build). With DSP_FUZZ=ON (clang): libFuzzer binaries,
# run by `make fuzz` (see the top Makefile).
set(DSP_FUZZ_DECODERS png jpeg hdr tiff exr)
set(DSP_FUZZ_MESHES obj ply glb gltf)

function(dsp_harness name source)
  if(DSP_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} ${source} replay.c)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name} ${inputs})
    # without the fuzzers' suppression of assimp's leaks: a regression must
    # not leak at all, also where the leak would be assimp's; and no input
    # may take long (a fuzzer's out-of-memory case ran 70 s to 22 GB)
    set_tests_properties(fuzz_replay_${name} PROPERTIES ENVIRONMENT "LSAN_OPTIONS=" TIMEOUT 60)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/cli)
  target_link_libraries(fuzz_${name} PRIVATE displace_static)
  set(cdefs ${ARGN})
  target_compile_definitions(fuzz_${name} PRIVATE ${cdefs})
endfunction()

foreach(f ${DSP_FUZZ_DECODERS})
  dsp_harness(${f} fuzz_decode.c FUZZ_FORMAT=${f} $<$<STREQUAL:${f},png>:FUZZ_PNG>)
endforeach()
foreach(f ${DSP_FUZZ_MESHES})
  dsp_harness(${f} fuzz_mesh.c FUZZ_HINT=${f})
endforeach()
dsp_harness(path fuzz_path.c)
dsp_harness(dem fuzz_dem.c)
dsp_harness(cli fuzz_cli.c)
target_sources(fuzz_cli PRIVATE ${CMAKE_SOURCE_DIR}/cli/options.c ${CMAKE_SOURCE_DIR}/cli/scene_file.c
               ${CMAKE_SOURCE_DIR}/cli/anim.c ${CMAKE_SOURCE_DIR}/cli/lazy_lib.c)
target_include_directories(fuzz_cli PRIVATE ${SNDFILE_INCLUDE_DIRS})
target_compile_definitions(fuzz_cli PRIVATE ${DSP_SONAMES})
