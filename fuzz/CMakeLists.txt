# libFuzzer targets (clang only; scripts/fuzz.sh configures build-fuzz/ with them). core is
# compiled with -fsanitize=fuzzer-no-link plus ASan/UBSan by the configure flags, and
# each target links -fsanitize=fuzzer.
foreach(target fuzz_gltf fuzz_export fuzz_image fuzz_strokes)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE microsculpt_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
