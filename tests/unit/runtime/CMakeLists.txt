daisy_test(runtime_test SOURCES runtime_test.cpp LIBS daisy_runtime LABELS unit TIMEOUT 60)
daisy_test(runtime_dds_test SOURCES runtime_dds_test.cpp LIBS daisy_runtime LABELS integration TIMEOUT 60)
