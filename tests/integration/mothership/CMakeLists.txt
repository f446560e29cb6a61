# The mothership closed loop: `daisy demo mothership` with every service its own process, on
# each backend and with the goal given as a file. DDS domains 176-179. RUN_SERIAL: the run fills the two
# cores, so the drones' convergence and the command latency would measure other tests.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/mothership.json)
set(script ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py)
set(domain 176)
foreach(backend fastdds cyclonedds)
  add_test(NAME mothership_closed_loop_${backend}
           COMMAND ${Python3_EXECUTABLE} -B ${script} --daisy $<TARGET_FILE:daisy> --scenario ${scenario}
                   --dds ${backend} --domain ${domain})
  set_tests_properties(mothership_closed_loop_${backend} PROPERTIES TIMEOUT 400 LABELS "integration;heavy" RUN_SERIAL TRUE)
  math(EXPR domain "${domain} + 1")
endforeach()
add_test(NAME mothership_closed_loop_goal_file
         COMMAND ${Python3_EXECUTABLE} -B ${script} --daisy $<TARGET_FILE:daisy> --scenario ${scenario}
                 --dds fastdds --domain 178 --goal-file)
set_tests_properties(mothership_closed_loop_goal_file PROPERTIES TIMEOUT 400 LABELS "integration;heavy" RUN_SERIAL TRUE)
# Drones that are not level (1 degree of roll and pitch noise): what it does to the errors, reported.
add_test(NAME mothership_closed_loop_tilt_noise
         COMMAND ${Python3_EXECUTABLE} -B ${script} --daisy $<TARGET_FILE:daisy> --scenario ${scenario}
                 --dds fastdds --domain 179 --tilt-noise-deg 1)
set_tests_properties(mothership_closed_loop_tilt_noise PROPERTIES TIMEOUT 400 LABELS "integration;heavy" RUN_SERIAL TRUE)
