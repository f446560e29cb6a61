daisy_test(runtime_test SOURCES runtime_test.cpp LIBS daisy_runtime LABELS unit TIMEOUT 60)
