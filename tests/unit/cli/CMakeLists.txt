granrheo_add_test(test_cli unit SOURCES cli_test.cpp LIBS granrheo::io)
target_compile_definitions(test_cli PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_cli granrheo)

granrheo_add_test(test_cli_models unit SOURCES model_fit_test.cpp LIBS granrheo::io)
target_compile_definitions(test_cli_models PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_cli_models granrheo)

granrheo_add_test(test_restart_cli unit SOURCES restart_cli_test.cpp LIBS granrheo::io)
target_compile_definitions(test_restart_cli PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_restart_cli granrheo)

granrheo_add_test(test_cli_bad_input unit SOURCES bad_input_test.cpp)
target_compile_definitions(test_cli_bad_input PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_cli_bad_input granrheo)

granrheo_add_test(test_cli_protocols unit SOURCES protocols_test.cpp)
target_compile_definitions(test_cli_protocols PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_cli_protocols granrheo)

granrheo_add_test(test_cli_flow_fit unit SOURCES flow_fit_test.cpp)
target_compile_definitions(test_cli_flow_fit PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
add_dependencies(test_cli_flow_fit granrheo)

granrheo_add_test(test_cli_prepare unit SOURCES prepare_cli_test.cpp)
target_compile_definitions(test_cli_prepare PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
target_link_libraries(test_cli_prepare PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli_prepare granrheo)

granrheo_add_test(test_child_process unit SOURCES child_process_test.cpp LIBS granrheo::cli)
