# base: what every stage needs and nothing EdgeP4-specific — errors with file/field/value,
# byte order, strict JSON and CSV input, the output layer (docs/outputs.md), child processes, SHA-256,
# portable random numbers, fixed-point scales, histograms and SVG plots. Uses no other stage.
find_package(Threads REQUIRED)  # write_behind: large output files written and hashed behind the command
edgep4_stage(base USES nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
target_compile_definitions(edgep4_base PUBLIC EDGEP4_VERSION="${PROJECT_VERSION}")
