# libFuzzer targets (clang only; scripts/fuzz.sh and the CI lane scripts/fuzz_ci.sh configure
# build-fuzz/ with them). core (and, for fuzz_serve_request, the tracer and cli/serve's
# session library) is compiled with -fsanitize=fuzzer-no-link plus ASan/UBSan by the
# configure flags, and each target links -fsanitize=fuzzer.
foreach(target fuzz_gltf fuzz_export fuzz_image fuzz_strokes fuzz_pickle)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE microsculpt_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_serve_request fuzz_serve_request.cpp)
target_link_libraries(fuzz_serve_request PRIVATE microsculpt_serve microsculpt_core)
target_link_options(fuzz_serve_request PRIVATE -fsanitize=fuzzer)
# The lane's self-test (crashes on purpose; never run by scripts/fuzz.sh).
add_executable(fuzz_selftest fuzz_selftest.cpp)
target_link_options(fuzz_selftest PRIVATE -fsanitize=fuzzer)
