daisy_test(mapping_target_map_test SOURCES target_map_test.cpp LIBS daisy_mapping LABELS unit)
daisy_test(mapping_map_file_test SOURCES map_file_test.cpp LIBS daisy_mapping LABELS unit)
daisy_test(mapping_fused_map_test SOURCES fused_map_test.cpp LIBS daisy_mapping LABELS unit)
daisy_test(mapping_pose_graph_test SOURCES pose_graph_test.cpp LIBS daisy_mapping LABELS unit)
