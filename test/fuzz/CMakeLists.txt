# libFuzzer targets (make fuzz): built by clang in the fuzz preset, where every library is
# compiled with AddressSanitizer, UndefinedBehaviorSanitizer and the fuzzer's coverage.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ZENITH_FUZZ needs clang (cmake --preset fuzz)")
endif()
foreach(target detector yaml messages stargazer)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  zenith_target_defaults(fuzz_${target})
endforeach()
target_link_libraries(fuzz_detector PRIVATE zenith::core)
target_link_libraries(fuzz_yaml PRIVATE zenith::core zenith::camera zenith::runtime)
target_link_libraries(fuzz_messages PRIVATE zenith::messages)
target_link_libraries(fuzz_stargazer PRIVATE zenith::core)

# The seed corpus of fuzz_messages (committed; rerun by hand when the types change).
add_executable(write_seeds write_seeds.cpp)
target_link_libraries(write_seeds PRIVATE zenith::messages)
zenith_target_defaults(write_seeds)
