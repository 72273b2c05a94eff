# The README's main job, end to end on the tiny scene, and its outputs checked.
add_test(NAME pipelines.demo_tiny_scene
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_demo.py
          ${CMAKE_SOURCE_DIR}/pipelines ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}/scenes/tiny.toml
          ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(pipelines.demo_tiny_scene PROPERTIES LABELS "unit" TIMEOUT 600 RUN_SERIAL TRUE)
