# libFuzzer harnesses (RISPA_FUZZ=ON, clang): one executable fuzz_<name> per input format, each with a seed
# corpus in corpus/<name>/. scripts/fuzz builds the `fuzz` target and runs every harness that has a corpus
# folder, so a new harness is a source file, one line here and its corpus folder.

add_custom_target(fuzz)

function(rispa_add_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} rispa_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE RISPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(fuzz fuzz_${name})
endfunction()

rispa_add_fuzzer(config rispa::daemon)          # the whole configuration file with the daemon's schema
rispa_add_fuzzer(program_json rispa::daemon)    # a `program` request line (socket, rispad --program)
rispa_add_fuzzer(trajectory_csv rispa::model)   # a trajectory file (CSV t,z1..zN)
# The experiment protocol file (issue 13) gets its harness here once it exists:
#   rispa_add_fuzzer(protocol <its library>), fuzz_protocol.cpp, corpus/protocol/.
